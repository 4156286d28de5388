"""Gymnasium environments of the cell (``pip install 'pickdemo[gym]'``).

``import pipeline.envs`` registers them::

    import gymnasium as gym
    import pipeline.envs  # noqa: F401

    env = gym.make("pickdemo/TopDownGrasp-v0", objects="paper")
    obs, info = env.reset(seed=15000)
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())

* ``pickdemo/TopDownGrasp-v0`` (:class:`~pipeline.envs.top_down.TopDownGraspEnv`): one object, one
  grasp per episode, scored as a bench trial.
* ``pickdemo/TopDownClear-v0`` (:class:`~pipeline.envs.top_down_clear.TopDownClearEnv`): a clearing
  scene, one pick into the bin per step, until the view is clear.
"""

from __future__ import annotations

GRASP_ID = "pickdemo/TopDownGrasp-v0"
CLEAR_ID = "pickdemo/TopDownClear-v0"


def register_envs() -> None:
    """Register the environments with gymnasium (once)."""
    from gymnasium.envs.registration import register, registry

    if GRASP_ID not in registry:
        register(id=GRASP_ID, entry_point="pipeline.envs.top_down:TopDownGraspEnv")
    if CLEAR_ID not in registry:
        register(id=CLEAR_ID, entry_point="pipeline.envs.top_down_clear:TopDownClearEnv")


register_envs()

__all__ = ["CLEAR_ID", "GRASP_ID", "register_envs"]
