"""The labelled grasp dataset: a scene labelled, written and read back; resume; a scene that fails."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pipeline.dataset import read_dataset, read_jacquard_grasps, read_scene
from pipeline.dataset.scene import candidates, label_scene
from pipeline.dataset.writer import load_scene, run_dataset, scene_dir, write_scene
from pipeline.runs.trial import Trial
from pipeline.settings import load_settings
from pipeline.task.cycle import open_pick, perceive

pytestmark = pytest.mark.slow


def test_a_labelled_scene_round_trips_through_its_files(tmp_path):
    settings = load_settings(overrides=["dataset.grasps_per_scene=3"])
    trial = Trial("pliers", 15004)
    report = label_scene(settings.model_dump(mode="json"), trial)
    files = report["files"]
    assert len(report["grasps"]) == 3 and report["in_view"]
    assert [g["source"] for g in report["grasps"]][:2] == ["paper", "pca"]
    written = write_scene(tmp_path, dict(report))
    assert "files" not in written
    scene = read_scene(scene_dir(tmp_path, trial.key))
    with open_pick(settings, "pliers", 15004) as pick:  # the same seed: the same capture
        perceive(pick, {})
        frame = pick.result.frame
        np.testing.assert_array_equal(scene.rgb, frame.rgb)
        np.testing.assert_array_equal(scene.depth_m, frame.depth_m.astype(np.float32))
        np.testing.assert_array_equal(scene.K, frame.camera.K)
        np.testing.assert_allclose(scene.T_world_cam, frame.camera.T_world_cam)
        np.testing.assert_array_equal(scene.mask, pick.result.scene.seen)
    assert files["camera"]["depth_unit"] == "m"
    for g, row in zip(scene.grasps, report["grasps"], strict=True):
        assert (g.source, g.grasp_success, g.failure_reason) == (
            row["source"],
            row["grasp_success"],
            row["failure_reason"],
        )
        assert g.u == pytest.approx(row["u"]) and g.theta_deg == pytest.approx((row["angle_deg"] + 90) % 180)
    jacquard = read_jacquard_grasps(scene_dir(tmp_path, trial.key) / f"{trial.key}_grasps.txt")
    held = [g for g in scene.grasps if g.grasp_success]
    assert jacquard.shape == (len(held), 5)
    if held:
        np.testing.assert_allclose(jacquard[:, :3], [[g.u, g.v, g.theta_deg] for g in held], atol=0.01)
    assert [s.key for s in read_dataset(tmp_path)] == [trial.key]


def test_random_candidates_lie_on_the_object_and_come_from_the_scenes_seed():
    settings = load_settings()
    with open_pick(settings, "scissors_open", 15005) as pick:
        perceive(pick, {})
        a = candidates(pick, 8, np.random.default_rng([15005, 1]), 5.0, 1000)
        b = candidates(pick, 8, np.random.default_rng([15005, 1]), 5.0, 1000)
        mask = pick.result.scene.seen
    assert a == b and len(a) == 8
    for source, g in a:
        if source == "random":
            assert mask[int(g.v), int(g.u)] and 0.0 < g.opening_m <= 0.08 + 1e-9


def test_a_dataset_resumes_and_a_bad_scene_is_recorded(tmp_path):
    settings = load_settings(overrides=["dataset.grasps_per_scene=2"])
    trials = [Trial("pliers", 15006), Trial("no_such_object", 1)]
    first = run_dataset(settings, trials[:1], tmp_path, workers=1)
    assert first["scenes"] == 1 and first["grasps"] == 2
    before = (scene_dir(tmp_path, "pliers_15006") / "pliers_15006.json").stat().st_mtime_ns
    second = run_dataset(settings, trials, tmp_path, workers=1, resume=True)
    assert (scene_dir(tmp_path, "pliers_15006") / "pliers_15006.json").stat().st_mtime_ns == before  # not redone
    assert second["scenes"] == 2 and second["scenes_failed"] == 1 and second["grasps"] == 2
    bad = load_scene(tmp_path, trials[1])
    assert bad is not None and bad["error"].startswith("error: InputError")
    summary = json.loads((tmp_path / "dataset.json").read_text())
    assert summary["grasp_success"] + summary["grasp_failure"] == 2
    with pytest.raises(Exception, match="already holds a dataset"):
        run_dataset(settings, trials, tmp_path, workers=1)
