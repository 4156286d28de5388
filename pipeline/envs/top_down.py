"""``pickdemo/TopDownGrasp-v0``: one top-down grasp of one object, scored as a bench trial.

* ``reset(seed=N, options={"object": ref})`` builds the scene of the bench trial ``(ref, N)``
  (:func:`~pipeline.task.cycle.open_pick`: the same generator, the same pose, the same faults),
  lets it rest and captures it. Without ``options`` the object is drawn from ``objects`` with the
  environment's own generator; without a seed, so is the trial's seed.
* The observation is a dict: ``rgb`` (H, W, 3) uint8; ``depth`` (H, W) float32 metres along the
  optical axis, 0 where the sensor gives none (a depth camera's convention; the seam's NaN does not
  fit a Box); ``mask`` (H, W) uint8, 1 on the camera pixels perception called object.
* The action is ``Box(u, v, angle_deg, opening_m)``: a grasp as a seam detector gives it
  (:mod:`pipeline.detector.seam`: camera pixels, the section's direction, the opening to approach
  with). ``step`` locates it from the camera image, plans it either way round, executes the grasp
  and the place and scores the cycle: reward 1.0 for a success, else 0.0; the episode ends
  (``terminated``); ``info`` holds the full score (:class:`~pipeline.task.scoring.Score`), the
  failure reason and the grasp's world pose.

:meth:`TopDownGraspEnv.paper_action` is the paper's detector as a policy: the cell's own detection
of the current capture, given as an action. Through the environment it gives, trial by trial, what
``bench`` gives with ``task.max_attempts: 1`` (the environment has one grasp per episode).
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..camera import RGBDFrame, model_camera
from ..errors import InputError
from ..perception.locate import locate_uv
from ..perception.segmentation import SceneMask
from ..robot.description import load_robot_description
from ..robot.gripper import gripper_geometry
from ..settings import Settings, load_settings
from ..task.cycle import PickCell, execute_grasp, open_pick, perceive
from ..task.paper_pixel import paper_seam_grasp
from ..task.timing import add_timings

DEPTH_HIGH_M = 10.0
"""Upper bound of the depth observation, metres (beyond any camera of the cell)."""


def spaces_for(settings: Settings) -> tuple[spaces.Dict, spaces.Box, tuple[int, int]]:
    """The observation space (rgb, depth, mask), the action space (u, v, angle_deg, opening_m) and
    the image's (H, W) of the cell ``settings`` describe."""
    camera = model_camera(settings)
    gripper = gripper_geometry(load_robot_description(settings.robot.description))
    h, w = camera.height, camera.width
    observation = spaces.Dict(
        {
            "rgb": spaces.Box(0, 255, (h, w, 3), np.uint8),
            "depth": spaces.Box(0.0, DEPTH_HIGH_M, (h, w), np.float32),
            "mask": spaces.Box(0, 1, (h, w), np.uint8),
        }
    )
    low = np.array([-0.5, -0.5, 0.0, 0.0])
    high = np.array([w - 0.5, h - 0.5, 180.0, gripper.max_opening_m])
    action = spaces.Box(low, high, dtype=np.float64)  # float64: a detector's grasp as it gave it
    return observation, action, (h, w)


def observation(frame: RGBDFrame | None, scene: SceneMask | None, shape: tuple[int, int]) -> dict[str, np.ndarray]:
    """The observation of a capture (module notes), new arrays each time; all zeros without one."""
    h, w = shape
    if frame is None or scene is None:
        return {
            "rgb": np.zeros((h, w, 3), np.uint8),
            "depth": np.zeros((h, w), np.float32),
            "mask": np.zeros((h, w), np.uint8),
        }
    depth = np.nan_to_num(np.asarray(frame.depth_m, dtype=np.float32), nan=0.0, posinf=0.0, neginf=0.0)
    seen = scene.seen if scene.seen is not None else scene.mask > 0
    return {
        "rgb": np.array(frame.rgb, dtype=np.uint8, copy=True),
        "depth": np.clip(depth, 0.0, DEPTH_HIGH_M),
        "mask": np.array(seen, dtype=np.uint8, copy=True),
    }


def _objects(objects: str | Sequence[str]) -> list[str]:
    from ..commands.common import expand_objects

    return expand_objects(objects if isinstance(objects, str) else ",".join(objects))


class TopDownGraspEnv(gym.Env):
    """One object, one top-down grasp per episode (module notes).

    Args:
        objects: the objects to draw from (``--objects`` spelling: ``paper``, ``primitives:0-99``,
            names, paths).
        settings: the cell's settings (default ``configs/default.yaml`` with ``overrides``).
        overrides: ``--set``-style ``KEY=VALUE`` strings.
        render_mode: ``"rgb_array"`` (the last capture's colour image) or None.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        objects: str | Sequence[str] = "paper",
        settings: Settings | None = None,
        overrides: Sequence[str] = (),
        render_mode: str | None = None,
    ):
        self.settings = settings if settings is not None else load_settings(overrides=list(overrides))
        self.objects = _objects(objects)
        if not self.objects:
            raise InputError("TopDownGrasp: no objects to draw from")
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise InputError(f"TopDownGrasp: render_mode {render_mode!r}: None or 'rgb_array'")
        self.render_mode = render_mode
        self.observation_space, self.action_space, self._shape = spaces_for(self.settings)
        self._stack: contextlib.ExitStack | None = None
        self._pick: PickCell | None = None

    # --- the episode ----------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.close()
        options = options or {}
        trial_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31 - 1))
        ref = options.get("object") or self.objects[int(self.np_random.integers(len(self.objects)))]
        self._stack = contextlib.ExitStack()
        self._pick = self._stack.enter_context(open_pick(self.settings, str(ref), trial_seed))
        t: dict[str, float] = {}
        seen = perceive(self._pick, t)
        info = {"object": self._pick.result.object_name, "seed": trial_seed, "object_in_view": seen}
        return self._observation(), info

    def step(self, action):
        pick = self._require_pick()
        result = pick.result
        if result.score is not None or result.failure_reason is not None and result.grasp is not None:
            raise RuntimeError("TopDownGrasp: the episode is over; call reset()")
        a = np.asarray(action, dtype=float).reshape(-1)
        if a.shape != (4,) or not np.all(np.isfinite(a)):
            raise InputError(f"TopDownGrasp: an action is (u, v, angle_deg, opening_m), finite; got {action!r}")
        u, v, angle, opening = (float(x) for x in a)
        t: dict[str, float] = {}
        if result.failure_reason is None:  # something in view
            assert result.frame is not None and result.scene is not None
            try:
                result.grasp = locate_uv(
                    np.array([u, v]),
                    angle,
                    result.frame,
                    result.scene,
                    pick.robot.gripper,
                    self.settings.locate,
                    max(opening, 1e-4),
                    flattened=False,
                )
            except InputError as exc:
                result.failure_reason = f"locate: {exc}"
            else:
                execute_grasp(pick, t)
        add_timings(result.timings_s, t)
        score = result.score
        reward = 1.0 if score is not None and score.success else 0.0
        info: dict[str, Any] = {
            "success": bool(reward),
            "failure_reason": result.failure_reason,
            "score": score.to_json() if score is not None else None,
            "object": result.object_name,
            "seed": result.seed,
        }
        if result.grasp is not None:
            T = result.grasp.T_world_tcp
            info["grasp"] = {
                "xyz_m": [float(x) for x in T[:3, 3]],
                "yaw_deg": math.degrees(result.grasp.yaw_rad),
                "opening_m": result.grasp.opening_m,
            }
        if result.failure_reason is None and score is None:  # stopped before any failure was named
            info["failure_reason"] = "no score"
        return self._observation(), reward, True, False, info

    def render(self):
        if self.render_mode == "rgb_array" and self._pick is not None and self._pick.result.frame is not None:
            return self._pick.result.frame.rgb.copy()
        return None

    def close(self):
        if self._stack is not None:
            self._stack.close()
        self._stack, self._pick = None, None

    # --- the paper's detector as a policy --------------------------------------------------------

    def paper_action(self) -> np.ndarray:
        """The cell's own detection of the current capture (the paper's detector, its choice of
        candidate and the hand's clearance check, as ``bench`` runs them) as an action
        (:func:`~pipeline.task.paper_pixel.paper_seam_grasp`). No grip zone (or nothing in view):
        an action at the image centre with zero opening."""
        g = paper_seam_grasp(self._require_pick())
        space = self.action_space
        assert isinstance(space, spaces.Box)
        if g is None:
            return np.array([(space.high[0] + space.low[0]) / 2, (space.high[1] + space.low[1]) / 2, 0.0, 0.0])
        return np.array([g.u, g.v, g.angle_deg, g.opening_m])

    # --- helpers ----------------------------------------------------------------------------------

    def _observation(self) -> dict[str, np.ndarray]:
        result = self._require_pick().result
        return observation(result.frame, result.scene, self._shape)

    def _require_pick(self) -> PickCell:
        if self._pick is None:
            raise RuntimeError("TopDownGrasp: call reset() first")
        return self._pick


__all__ = ["TopDownGraspEnv"]
