"""Arm kinematics on Pinocchio: forward kinematics, the TCP Jacobian and the one IK solver.

The model is built from the URDF text the simulator loads (:attr:`Description.urdf_xml`,
``package://`` paths resolved), so PyBullet, yourdfpy and this module read the same file. Every
joint that is not an arm joint (the two fingers) is locked at 0 with ``buildReducedModel``; the
remaining joints are checked by name against the spec's ``arm_joints``, in that order.

Conventions: ``q`` is (7,) arm joint positions in radians, in the order of ``spec.arm_joints``.
World = robot base = the URDF root (``spec.base_link``), as in PyBullet, where the root sits at the
world origin. ``T_world_tcp`` is a (4, 4) homogeneous transform; the TCP is the frame of
``spec.tcp_link`` (``panda_hand_tcp``). Jacobian rows are (linear m/rad; angular rad/rad), world
-aligned, about the TCP origin (Pinocchio's ``LOCAL_WORLD_ALIGNED``).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from ..errors import ConfigError
from ..settings import RobotSettings
from .clearance import Clearance, Keepout
from .description import Description

HALTON_BASES = (2, 3, 5, 7, 11, 13, 17, 19, 23)
"""One prime per joint: the restart offsets follow a Halton sequence (deterministic, well spread)."""


def _halton(index: int, base: int) -> float:
    """The ``index``-th element (index >= 1) of the van der Corput sequence in ``base``, in (0, 1)."""
    f, out = 1.0, 0.0
    while index > 0:
        f /= base
        out += f * (index % base)
        index //= base
    return out


def _reduced_model(description: Description) -> pin.Model:
    """Pinocchio model of the URDF with every non-arm joint locked at 0; its joints checked by name."""
    spec = description.spec
    full = pin.buildModelFromXML(description.urdf_xml)
    keep = set(spec.arm_joints)
    locked = [j for j in range(1, full.njoints) if full.names[j] not in keep]
    q_ref = pin.neutral(full)
    for j in locked:
        q_ref[full.joints[j].idx_q : full.joints[j].idx_q + full.joints[j].nq] = 0.0
    model = pin.buildReducedModel(full, locked, q_ref)
    names = tuple(model.names[j] for j in range(1, model.njoints))
    if names == tuple(spec.arm_joints) and model.nq != len(spec.arm_joints):
        several = [model.names[j] for j in range(1, model.njoints) if model.joints[j].nq != 1]
        raise ConfigError(
            f"robot {spec.name}: joints {several} take {model.nq - len(names) + len(several)} coordinates in "
            f"Pinocchio, not one each (a planar, spherical or free joint is no arm joint)"
        )
    if names != tuple(spec.arm_joints):
        raise ConfigError(f"robot {spec.name}: Pinocchio joints {names} are not the arm joints {spec.arm_joints}")
    return model


def _frame_id(model: pin.Model, link: str, robot: str) -> int:
    """Id of the BODY frame of ``link`` (raises ConfigError if the URDF has no such link)."""
    if not model.existFrame(link, pin.BODY):
        raise ConfigError(f"robot {robot}: link {link!r} not in the Pinocchio model")
    return model.getFrameId(link, pin.BODY)


class Kinematics:
    """FK, Jacobian and damped-least-squares IK of the arm, base -> TCP.

    Args:
        description: the validated robot description (URDF text and spec).
        settings: the ``robot`` section; the solver's step clip (``ik_max_step``), damping
            (``ik_damping_min``, ``ik_damping_gain``) and restart spread (``ik_restart_spread``).

    Attributes:
        lower, upper: (7,) joint limits from the URDF, rad.
        home: (7,) the spec's home pose, rad (a cold-restart point of :meth:`ik`).
    """

    def __init__(self, description: Description, settings: RobotSettings):
        spec = description.spec
        self.max_step = settings.ik_max_step
        self.damping_min2 = settings.ik_damping_min**2
        self.damping_gain = settings.ik_damping_gain
        self.restart_spread = settings.ik_restart_spread
        self.model = _reduced_model(description)
        self.data = self.model.createData()
        self.tcp = _frame_id(self.model, spec.tcp_link, spec.name)
        base = self.model.frames[_frame_id(self.model, spec.base_link, spec.name)]
        if base.parentJoint != 0 or not base.placement.isIdentity(1e-12):
            raise ConfigError(f"robot {spec.name}: base link {spec.base_link!r} is not the URDF root")
        self.lower = np.array(self.model.lowerPositionLimit, dtype=float)
        self.upper = np.array(self.model.upperPositionLimit, dtype=float)
        self.home = np.clip(spec.home_rad, self.lower, self.upper)
        self.n = self.model.nq
        self.shapes = description.shapes
        self.revolute = np.array(
            [not self.model.joints[j].shortname().startswith("JointModelP") for j in range(1, self.model.njoints)]
        )
        self.clearance: Clearance | None = None
        self.refusal: str | None = None
        """Why the last :meth:`reach` found no clear solution (None: it found one, or none reached)."""
        self.branch_switches = 0
        """How often :meth:`reach` refused its first solution and found a clear one on another branch."""

    def keep_clear(self, keepout: Keepout | None) -> None:
        """From now on :meth:`reach` accepts only solutions whose arm links keep clear of the table
        and the camera (:class:`~pipeline.robot.clearance.Clearance`); None: any solution."""
        self.clearance = None if keepout is None else Clearance(self.model, self.shapes, keepout)

    # --- forward kinematics -------------------------------------------------------------------------

    def fk(self, q: np.ndarray) -> np.ndarray:
        """(4, 4) ``T_world_tcp`` at arm joints ``q`` (7,), rad."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, dtype=float))
        return self.data.oMf[self.tcp].homogeneous.copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """(6, 7) geometric Jacobian at ``q``: rows (v_x, v_y, v_z m/rad; w_x, w_y, w_z rad/rad),
        world-aligned, about the TCP origin."""
        return pin.computeFrameJacobian(
            self.model, self.data, np.asarray(q, dtype=float), self.tcp, pin.LOCAL_WORLD_ALIGNED
        )

    # --- inverse kinematics -------------------------------------------------------------------------

    def ik(
        self,
        T_target: np.ndarray,
        q_seed: np.ndarray,
        tol_m: float,
        tol_rad: float,
        max_iterations: int,
        restarts: int = 0,
    ) -> tuple[np.ndarray, float, float]:
        """Arm joints that put the TCP at ``T_target``: Levenberg-Marquardt from ``q_seed``.

        Each step solves ``(J J^T + lambda^2 I) y = e``, ``dq = J^T y``, with ``e`` (6,) = (position
        error m; ``log3(R_target R^T)`` rad), both in the world frame, clipped to ``robot.ik_max_step``;
        ``lambda^2 = ik_damping_min^2 + ik_damping_gain |e|^2``; joints held at a
        limit drop out of the step and ``q`` is clipped to the joint limits after every step.
        Deterministic.

        Args:
            T_target: (4, 4) target ``T_world_tcp``.
            q_seed: (7,) warm start, rad.
            tol_m, tol_rad: stop when the position error <= tol_m (m) and the rotation error <=
                tol_rad (rad).
            max_iterations: most steps per start.
            restarts: when the warm start does not converge, this many further starts from home and
                from the seed, in turn, offset by a fixed Halton pattern (see :meth:`starts`).

        Returns:
            (q (7,) rad within the limits, position error m, rotation error rad) of the first start
            that converged, else of the start that came closest (errors relative to the tolerances).
            An unreachable target returns its (large) errors; it never raises.
        """
        if restarts == 0:  # the path's case, once per control sample: no list of starts
            return self._descend(T_target, q_seed, tol_m, tol_rad, max_iterations)
        best: tuple[np.ndarray, float, float] | None = None
        best_score = math.inf
        for q0 in self.starts(q_seed, restarts):
            q, dp, dr = self._descend(T_target, q0, tol_m, tol_rad, max_iterations)
            if dp <= tol_m and dr <= tol_rad:
                return q, dp, dr
            score = max(dp / tol_m, dr / tol_rad)
            if score < best_score:
                best, best_score = (q, dp, dr), score
        assert best is not None
        return best

    def starts(self, q_seed: np.ndarray, restarts: int) -> list[np.ndarray]:
        """(1 + restarts) start configurations (7,), rad, within the limits: the seed, home, then
        home and the seed in turn, each offset by the k-th point of a Halton sequence scaled to
        +-``robot.ik_restart_spread`` of the joint half ranges."""
        seed = np.clip(np.asarray(q_seed, dtype=float), self.lower, self.upper)
        out = [seed, self.home][: 1 + restarts]
        half_range = (self.upper - self.lower) / 2.0
        for k in range(1, restarts):
            h = np.array([_halton((k + 1) // 2, b) for b in HALTON_BASES[: self.n]])
            centre = self.home if k % 2 else seed
            out.append(np.clip(centre + self.restart_spread * half_range * (2.0 * h - 1.0), self.lower, self.upper))
        return out

    def _descend(
        self, T_target: np.ndarray, q0: np.ndarray, tol_m: float, tol_rad: float, max_iterations: int
    ) -> tuple[np.ndarray, float, float]:
        """One damped-least-squares run from ``q0``: (q, position error m, rotation error rad)."""
        p_target, R_target = T_target[:3, 3], T_target[:3, :3]
        lower, upper = self.lower, self.upper
        q = np.minimum(np.maximum(np.asarray(q0, dtype=float), lower), upper)
        dp = dr = math.inf
        for it in range(max_iterations + 1):
            J = pin.computeFrameJacobian(self.model, self.data, q, self.tcp, pin.LOCAL_WORLD_ALIGNED)
            M = self.data.oMf[self.tcp]  # updated by computeFrameJacobian
            e = np.concatenate((p_target - M.translation, pin.log3(R_target @ M.rotation.T)))
            dp, dr = math.hypot(e[0], e[1], e[2]), math.hypot(e[3], e[4], e[5])
            if (dp <= tol_m and dr <= tol_rad) or it == max_iterations:
                break
            norm2 = dp * dp + dr * dr
            if norm2 > self.max_step**2:
                e *= self.max_step / math.sqrt(norm2)
            q = np.minimum(
                np.maximum(q + self._step(J, e, self.damping_min2 + self.damping_gain * norm2, q), lower), upper
            )
        return q, dp, dr

    def _step(self, J: np.ndarray, e: np.ndarray, damping2: float, q: np.ndarray) -> np.ndarray:
        """(7,) damped least-squares step ``J^T (J J^T + damping2 I)^-1 e``, rad. Joints at a limit that
        the step would push beyond are taken out (their Jacobian columns zeroed) and the step solved
        again, so the other joints make up for them instead of the clip eating the correction."""
        A = J @ J.T
        A.flat[::7] += damping2  # the diagonal of the (6, 6) matrix
        dq = J.T @ np.linalg.solve(A, e)
        if (q > self.lower).all() and (q < self.upper).all():
            return dq
        blocked = ((q <= self.lower) & (dq < 0.0)) | ((q >= self.upper) & (dq > 0.0))
        if blocked.any():
            J = J.copy()
            J[:, blocked] = 0.0
            A = J @ J.T
            A.flat[::7] += damping2
            dq = J.T @ np.linalg.solve(A, e)
        return dq

    def reach(
        self, T_target: np.ndarray, q_seed: np.ndarray, settings: RobotSettings, from_seed: bool = True
    ) -> np.ndarray | None:
        """(7,) joints reaching ``T_target`` within ``robot.ik_tolerance_m`` / ``ik_tolerance_deg``
        (with ``robot.ik_restarts`` cold restarts), or None when no start gets there.

        Kept clear (:meth:`keep_clear`): a solution whose joint move from ``q_seed`` (``from_seed``;
        else the solution alone) runs an arm link into the table or near the camera is refused,
        and ``robot.ik_branch_starts`` further starts give the clear solution nearest the seed
        (None and :attr:`refusal` when there is none). A clear first solution is returned as it is."""
        tol_rad = math.radians(settings.ik_tolerance_deg)
        q, dp, dr = self.ik(
            T_target, q_seed, settings.ik_tolerance_m, tol_rad, settings.ik_max_iterations, settings.ik_restarts
        )
        self.refusal = None
        if self.clearance is None:
            return q if dp <= settings.ik_tolerance_m and dr <= tol_rad else None
        if dp > settings.ik_tolerance_m or dr > tol_rad:  # no start converged: the further starts too
            return self._clear_branch(T_target, q_seed, settings, None, from_seed)
        samples = settings.ik_move_samples if from_seed else 0
        why = self.clearance.move_problem(q_seed, q, samples) if from_seed else self.clearance.problem(q)
        if why is None:
            return q  # the first solution keeps clear: as without the check, to the last bit
        return self._clear_branch(T_target, q_seed, settings, why, from_seed)

    def _clear_branch(
        self,
        T_target: np.ndarray,
        q_seed: np.ndarray,
        settings: RobotSettings,
        why: str | None,
        from_seed: bool = True,
    ) -> np.ndarray | None:
        """The solution nearest ``q_seed`` (joint distance, rad) among ``robot.ik_branch_starts``
        further starts (past the ``robot.ik_restarts`` already tried) whose move from the seed keeps
        clear; None (and :attr:`refusal`: ``why`` the first was refused) if none does."""
        best = self._nearest_branch(T_target, np.asarray(q_seed, dtype=float), settings, from_seed, None)
        if best is None:
            self.refusal = why
        else:
            self.branch_switches += 1
        return best

    def _nearest_branch(
        self, T_target: np.ndarray, ref: np.ndarray, settings: RobotSettings, from_ref: bool, best: np.ndarray | None
    ) -> np.ndarray | None:
        """Among ``robot.ik_branch_starts`` starts past the ``robot.ik_restarts`` (about ``ref``), the
        solution nearest ``ref`` whose move from it (``from_ref``; else the solution alone) keeps clear
        (any, without :meth:`keep_clear`), if nearer than ``best``; else ``best``."""
        tol_m, tol_rad = settings.ik_tolerance_m, math.radians(settings.ik_tolerance_deg)
        best_d = math.inf if best is None else float(np.linalg.norm(best - ref))
        for q0 in self.starts(ref, settings.ik_restarts + settings.ik_branch_starts)[settings.ik_restarts + 1 :]:
            q, dp, dr = self._descend(T_target, q0, tol_m, tol_rad, settings.ik_max_iterations)
            if dp > tol_m or dr > tol_rad:
                continue
            q = self.nearest_turn(q, ref)
            d = float(np.linalg.norm(q - ref))
            if d >= best_d:
                continue
            if self.clearance is None:
                refused = None
            elif from_ref:
                refused = self.clearance.move_problem(ref, q, settings.ik_move_samples)
            else:
                refused = self.clearance.problem(q)
            if refused is None:
                best, best_d = q, d
        return best

    def reach_nearest(self, T_target: np.ndarray, q_ref: np.ndarray, settings: RobotSettings) -> np.ndarray | None:
        """Like :meth:`reach` from ``q_ref``, but the solution nearest ``q_ref`` (joint distance, rad)
        among the first and ``robot.ik_branch_starts`` further starts, each kept clear as there.

        A six-joint arm has up to eight branches for one pose; the first start's may turn the wrist
        half round from ``q_ref`` (the UR10's far calibration markers: the straight move there folds
        the wrist into the forearm), where a neighbouring branch needs a few degrees."""
        first = self.reach(T_target, q_ref, settings)
        if first is None:
            return None
        ref = np.asarray(q_ref, dtype=float)
        return self._nearest_branch(T_target, ref, settings, True, self.nearest_turn(first, ref))

    def nearest_turn(self, q: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """``q`` with each revolute joint turned by whole turns (2 pi) to lie nearest ``ref``, within
        the limits: the same pose, the shortest move (a joint of +-360 deg has two angles for one pose)."""
        turns = np.round((np.asarray(ref, dtype=float) - q) / (2.0 * math.pi))
        moved = q + 2.0 * math.pi * turns
        ok = self.revolute & (moved >= self.lower) & (moved <= self.upper)
        return np.where(ok, moved, q)


__all__ = ["Kinematics"]
