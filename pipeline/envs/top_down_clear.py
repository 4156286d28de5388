"""``pickdemo/TopDownClear-v0``: clear a table into the bin, one top-down grasp per step.

* ``reset(seed=N)`` builds the clearing scene of the bench trial of seed N (``bench --task clear``:
  ``count`` objects drawn from ``source`` in ``layout``; :func:`~pipeline.task.clear.open_clear`)
  and looks at it.
* Observations and actions are those of ``pickdemo/TopDownGrasp-v0``
  (:mod:`pipeline.envs.top_down`): the capture as rgb, depth (0 invalid) and mask; a grasp as
  ``(u, v, angle_deg, opening_m)``.
* ``step`` picks with that grasp as a clearing run would with a detector's best grasp: located from
  the camera image, the object under it, planned into the bin, executed, the bin checked. Reward
  1.0 when the object ends in the bin. The episode ends (``terminated``) when the view is clear; it
  is cut (``truncated``) after ``clear.max_attempts`` steps. ``info`` holds the pick (its target,
  outcome, reason) and the objects cleared so far.
"""

from __future__ import annotations

import contextlib
from typing import Any

import gymnasium as gym
import numpy as np

from ..detector.seam import takes_view
from ..errors import InputError
from ..objects.scene import draw_assets
from ..settings import Settings, check_scene_count, load_settings
from ..task.clear import ClearCell, ClearView, look, open_clear, pick_candidate
from ..task.pick_candidates import seam_candidates
from .top_down import observation, spaces_for

ACTION_DETECTOR = "action"
"""The detector name a step's grasp is recorded under."""


class TopDownClearEnv(gym.Env):
    """A clearing scene, one pick per step (module notes).

    Args:
        count: objects per scene (``MIN_SCENE_OBJECTS``-``MAX_SCENE_OBJECTS``; default ``clear.count``).
        source: where they are drawn from (``catalog`` or ``household``, as ``bench --from``).
        layout: ``scattered``, ``packed`` or ``pile`` (default ``clear.layout``).
        settings, overrides: as for ``pickdemo/TopDownGrasp-v0``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(
        self,
        count: int | None = None,
        source: str = "household",
        layout: str | None = None,
        settings: Settings | None = None,
        overrides: tuple[str, ...] | list[str] = (),
        render_mode: str | None = None,
    ):
        self.settings = settings if settings is not None else load_settings(overrides=list(overrides))
        c = self.settings.clear
        self.count = c.count if count is None else int(count)
        self.source = source
        self.layout = layout or c.layout
        check_scene_count(self.count, f"TopDownClear: count {self.count}")
        if render_mode not in (None, "rgb_array"):
            raise InputError(f"TopDownClear: render_mode {render_mode!r}: None or 'rgb_array'")
        self.render_mode = render_mode
        self.observation_space, self.action_space, self._shape = spaces_for(self.settings)
        self._stack: contextlib.ExitStack | None = None
        self._cell: ClearCell | None = None
        self._view: ClearView | None = None
        self._steps = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.close()
        trial_seed = int(seed) if seed is not None else int(self.np_random.integers(2**31 - 1))
        refs = draw_assets(
            self.count, self.source, self.settings, np.random.default_rng(trial_seed)
        )  # as bench draws them
        self._stack = contextlib.ExitStack()
        self._cell = self._stack.enter_context(open_clear(self.settings, refs, trial_seed, self.layout))
        self._steps = 0
        self._view = look(self._cell, list(self._cell.bodies), self.settings, {})
        info = {"seed": trial_seed, "objects": list(self._cell.result.objects)}
        return self._observation(), info

    def step(self, action):
        cell = self._require_cell()
        a = np.asarray(action, dtype=float).reshape(-1)
        if a.shape != (4,) or not np.all(np.isfinite(a)):
            raise InputError(f"TopDownClear: an action is (u, v, angle_deg, opening_m), finite; got {action!r}")
        if self._view is None:
            raise RuntimeError("TopDownClear: the view is clear; call reset()")
        self._steps += 1
        grasp = [(float(a[0]), float(a[1]), float(a[2]), max(float(a[3]), 1e-4), 1.0)]
        detector = takes_view(lambda view: grasp)
        t: dict[str, float] = {}
        view, settings = self._view, self.settings
        candidates, _ = seam_candidates(
            detector, view.scene, view.labels, cell.robot, view.frame, settings, np.zeros((0, 2)), t
        )
        left = list(cell.bodies)
        pick = pick_candidate(self._steps, cell, left, view, candidates, settings, t)
        cell.result.picks.append(pick)
        if pick.success:
            cell.result.cleared.append(str(pick.target))
        self._view = look(cell, list(cell.bodies), settings, {})
        terminated = self._view is None
        truncated = not terminated and self._steps >= settings.clear.max_attempts
        info = {
            "success": pick.success,
            "target": pick.target,
            "failure_reason": pick.failure_reason,
            "objects_seen": pick.n_objects_seen,
            "cleared": list(cell.result.cleared),
            "objects": list(cell.result.objects),
        }
        return self._observation(), 1.0 if pick.success else 0.0, terminated, truncated, info

    def render(self):
        if self.render_mode == "rgb_array" and self._view is not None:
            return self._view.frame.rgb.copy()
        return None

    def close(self):
        if self._stack is not None:
            self._stack.close()
        self._stack, self._cell, self._view = None, None, None

    def _observation(self) -> dict[str, np.ndarray]:
        view = self._view
        return observation(None if view is None else view.frame, None if view is None else view.scene, self._shape)

    def _require_cell(self) -> ClearCell:
        if self._cell is None:
            raise RuntimeError("TopDownClear: call reset() first")
        return self._cell


__all__ = ["TopDownClearEnv"]
