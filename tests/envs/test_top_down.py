"""pickdemo/TopDownGrasp-v0: gymnasium's checker, the scene of a bench trial, and the paper's
detector as a policy giving what bench gives."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pipeline.envs  # noqa: F401 - registers the environments
from pipeline.envs.top_down import TopDownGraspEnv
from pipeline.errors import InputError
from tools.env_agreement import agreement

pytestmark = pytest.mark.slow


def test_the_environment_passes_gymnasiums_checker():
    env = gym.make("pickdemo/TopDownGrasp-v0", objects="pliers")
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_a_reset_is_the_bench_trials_scene_and_a_step_ends_the_episode():
    env = TopDownGraspEnv("paper")
    obs, info = env.reset(seed=15007, options={"object": "scissors_open"})
    assert info["object"] == "scissors_open" and info["seed"] == 15007 and info["object_in_view"]
    assert obs["rgb"].dtype == np.uint8 and obs["depth"].dtype == np.float32 and obs["mask"].any()
    again, _ = env.reset(seed=15007, options={"object": "scissors_open"})
    np.testing.assert_array_equal(obs["rgb"], again["rgb"])  # the same seed: the same scene
    np.testing.assert_array_equal(obs["depth"], again["depth"])
    u, v = np.argwhere(obs["mask"] == 0)[0][::-1]
    _, reward, terminated, truncated, info = env.step(np.array([u, v, 0.0, 0.05]))  # a grasp on the bare table
    assert reward == 0.0 and terminated and not truncated and not info["success"]
    assert info["failure_reason"] and info["object"] == "scissors_open"
    with pytest.raises(RuntimeError, match="the episode is over"):
        env.step(np.array([u, v, 0.0, 0.05]))
    env.reset(seed=1)
    with pytest.raises(InputError, match="an action is"):
        env.step(np.array([np.nan, 0.0, 0.0, 0.05]))
    env.close()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(4))


def test_the_papers_detector_as_a_policy_gives_what_bench_gives():
    rows = agreement(["pliers", "scalpel", "scissors_curved"], 2, 15100, [])
    for r in rows:
        assert (r["bench"], r["bench_reason"]) == (r["env"], r["env_reason"]), r
        # The same outcome; the pose agrees to ~1e-12 m, the physics after it to within a millimetre.
        assert r["place_error_diff_mm"] is None or r["place_error_diff_mm"] < 1.0, r


def test_the_clear_variant_passes_the_checker_and_clears_a_scene_with_a_detector_as_policy():
    from pipeline.detector import baselines
    from pipeline.task.seam_pick import detector_view

    env = gym.make("pickdemo/TopDownClear-v0", count=3)
    check_env(env.unwrapped, skip_render_check=True)
    clear = env.unwrapped
    _, info = env.reset(seed=15000)
    assert len(info["objects"]) == 3
    rewards, terminated, truncated = [], False, False
    while not (terminated or truncated):
        view = clear._view
        grasp = baselines.pca(detector_view(view.frame, view.scene, clear._cell.robot.gripper))[0]
        _, reward, terminated, truncated, info = env.step(np.array(grasp[:4]))
        rewards.append(reward)
    assert terminated and sum(rewards) == len(info["cleared"]) == 3  # every pick landed in the bin
    with pytest.raises(RuntimeError, match="the view is clear"):
        env.step(np.zeros(4))
    env.close()
