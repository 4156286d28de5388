"""Shared fixtures and builders used by more than one test package.

* ``detector_params`` / :func:`with_params`: the detector's settings (detector tests).
* ``settings``, ``robot_description``, ``cell``: the default config, the Panda's description and a
  headless World with the Panda in it (robot, motion tests).
* :func:`execution_log`, :func:`segment`, :func:`limits`: synthetic execution logs, planned segments
  and joint limits for scoring and reporting without any physics (task, runs tests).
"""

from __future__ import annotations

import signal

import numpy as np
import pytest

from pipeline.motion.execution_log import ExecutionLog, Phase, UnwantedContact
from pipeline.motion.planning import Limits, Segment
from pipeline.settings import DetectorSettings, Settings, TaskSettings, load_settings

# A suite started in the background (``make test &``, ``nohup``, some CI runners) inherits SIGINT
# ignored, and so would every process it starts: the Ctrl-C tests need Python's own handler, which
# a child then gets too (a handler, unlike "ignore", is reset to the default across exec).
if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def detector_params() -> DetectorSettings:
    """The default detector settings (the paper's Table 1, A = 50, B = 30, stride 10)."""
    return load_settings().detector


def with_params(base: DetectorSettings, **changes) -> DetectorSettings:
    """A validated copy of ``base`` with some values changed."""
    return DetectorSettings.model_validate(base.model_dump() | changes)


# --- the default config and the robot in a world ---------------------------------------------------


@pytest.fixture(scope="session")
def settings() -> Settings:
    """``configs/default.yaml`` as validated settings (frozen, so one copy serves every test)."""
    return load_settings()


@pytest.fixture(scope="session")
def robot_description(settings):
    """The Panda's validated description (URDF from the installed package)."""
    from pipeline.robot.description import load_robot_description

    return load_robot_description(settings.robot.description)


@pytest.fixture
def cell(settings, robot_description):
    """A fresh headless World (seed 0) with the Panda at home, fingers open; closed afterwards."""
    from pipeline.robot.arm import Robot
    from pipeline.sim.world import World

    world = World(settings.scene, np.random.default_rng(0))
    robot = Robot(world, robot_description, settings.robot, visuals=False)
    yield world, robot
    world.close()


# --- synthetic cycles (no physics) -----------------------------------------------------------------

DT_S = 1.0 / 240.0
DOF = 7
PHASES = ("approach", "descend", "close", "lift", "hold", "transport", "set_down", "release", "retreat", "home")
CARTESIAN = {"descend", "lift", "set_down", "retreat"}
TABLE_Z = 0.0
#: Place target of :func:`synthetic_task`. x = 0 keeps distances along x exact in floating point,
#: so a threshold can be tested exactly at its value.
PLACE_XY = (0.0, -0.4)
GRASP_TCP = np.array([0.5, 0.1, 0.02])  # the planned grasp: TCP 2 cm above the table
OBJ_HALF_HEIGHT = 0.01  # the object's centroid is this far above its lowest point
OBJ_BELOW_TCP = 0.01  # while held, the centroid is this far below the TCP
LIFT_TCP_Z = 0.12  # lifted and held: lowest object point 0.10 m above the table
PLACE_TCP = np.array([*PLACE_XY, TABLE_Z + OBJ_HALF_HEIGHT + OBJ_BELOW_TCP])

#: TCP at the end of each phase of a clean cycle.
TCP_END = {
    "approach": GRASP_TCP + [0, 0, 0.1],
    "descend": GRASP_TCP,
    "close": GRASP_TCP,
    "lift": np.array([*GRASP_TCP[:2], LIFT_TCP_Z]),
    "hold": np.array([*GRASP_TCP[:2], LIFT_TCP_Z]),
    "transport": np.array([*PLACE_XY, LIFT_TCP_Z]),
    "set_down": PLACE_TCP,
    "release": PLACE_TCP,
    "retreat": PLACE_TCP + [0, 0, 0.1],
    "home": np.array([0.3, 0.0, 0.49]),
}
_RESTING_AT_PICK = np.array([*GRASP_TCP[:2], TABLE_Z + OBJ_HALF_HEIGHT])
_RESTING_AT_PLACE = np.array([*PLACE_XY, TABLE_Z + OBJ_HALF_HEIGHT])
#: Object centroid during each phase of a clean cycle (constant over the phase's rows).
OBJ_POS = {
    "approach": _RESTING_AT_PICK,
    "descend": _RESTING_AT_PICK,
    "close": _RESTING_AT_PICK,
    "lift": TCP_END["lift"] - [0, 0, OBJ_BELOW_TCP],
    "hold": TCP_END["hold"] - [0, 0, OBJ_BELOW_TCP],
    "transport": TCP_END["transport"] - [0, 0, OBJ_BELOW_TCP],
    "set_down": PLACE_TCP - [0, 0, OBJ_BELOW_TCP],
    "release": _RESTING_AT_PLACE,
    "retreat": _RESTING_AT_PLACE,
    "home": _RESTING_AT_PLACE,
}
HELD = {"close", "lift", "hold", "transport", "set_down"}


def synthetic_task(task: TaskSettings) -> TaskSettings:
    """``task`` (the configured thresholds) with the place target moved to :data:`PLACE_XY`."""
    return TaskSettings.model_validate(
        task.model_dump() | {"place_pose": {"x_m": PLACE_XY[0], "y_m": PLACE_XY[1], "yaw_deg": 0.0}}
    )


def execution_log(
    steps: int = 3,
    tcp_end: dict | None = None,
    obj_pos: dict | None = None,
    min_z_end: dict | None = None,
    final_obj_pos=None,
    unwanted: tuple[UnwantedContact, ...] = (),
    q_error_rad: float = 0.0,
) -> ExecutionLog:
    """A synthetic :class:`ExecutionLog` of a clean pick and place, ``steps`` rows per phase.

    Args:
        tcp_end: phase -> TCP position at its end, over :data:`TCP_END`.
        obj_pos: phase -> object centroid on all its rows, over :data:`OBJ_POS`.
        min_z_end: phase -> lowest object point at its end (default: centroid z - half height).
        final_obj_pos: the object's centroid on the very last row (default: as ``obj_pos["home"]``).
        unwanted: the log's unwanted contacts.
        q_error_rad: measured minus commanded position of joint 0 on the hold's first row.
    Rows of ``pads_on_object`` are True while the object is held (close to place) and can be
    edited in place afterwards (the arrays are the test's own).
    """
    tcp = TCP_END | {k: np.asarray(v, float) for k, v in (tcp_end or {}).items()}
    pos = OBJ_POS | {k: np.asarray(v, float) for k, v in (obj_pos or {}).items()}
    n = steps * len(PHASES)
    phases = tuple(
        Phase(name, "cartesian" if name in CARTESIAN else "joint", k * steps, (k + 1) * steps)
        for k, name in enumerate(PHASES)
    )
    obj = np.concatenate([np.repeat(pos[p][None], steps, axis=0) for p in PHASES])
    if final_obj_pos is not None:
        obj[-1] = final_obj_pos
    pads = np.concatenate([np.full((steps, 2), p in HELD) for p in PHASES])
    min_z = {p: obj[ph.end - 1, 2] - OBJ_HALF_HEIGHT for p, ph in zip(PHASES, phases, strict=True)} | (min_z_end or {})
    q_cmd = np.tile(np.linspace(-0.5, 0.5, DOF), (n, 1))
    q_meas = q_cmd.copy()
    q_meas[phases[PHASES.index("hold")].start, 0] += q_error_rad
    return ExecutionLog(
        dt_s=DT_S,
        t_s=np.arange(1, n + 1) * DT_S,
        q_cmd=q_cmd,
        qd_cmd=np.zeros((n, DOF)),
        qdd_cmd=np.zeros((n, DOF)),
        q_meas=q_meas,
        obj_pos=obj,
        obj_quat=np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)),
        opening_m=np.full(n, 0.02),
        finger_force_n=np.zeros((n, 2)),
        pads_on_object=pads,
        phases=phases,
        tcp_pos_end=np.array([tcp[p] for p in PHASES]),
        obj_min_z_end=np.array([min_z[p] for p in PHASES]),
        unwanted=tuple(unwanted),
        segments=tuple(cycle_segments()),
        touchdown_index=phases[PHASES.index("set_down")].end - 1,
    )


def limits(velocity: float = 2.0, acceleration: float = 10.0, jerk: float = 1000.0) -> Limits:
    """The same allowed |velocity|, |acceleration|, |jerk| on every joint."""
    return Limits(np.full(DOF, velocity), np.full(DOF, acceleration), np.full(DOF, jerk))


def segment(
    name: str = "approach",
    steps: int = 5,
    qd: float | np.ndarray = 0.0,
    qdd: float | np.ndarray = 0.0,
    gripper_opening_m: float | None = 0.08,
) -> Segment:
    """A sampled segment of ``steps`` samples with constant commanded velocity and acceleration
    (per joint if arrays are given); its finite-difference jerk is zero."""
    t = np.arange(steps) * DT_S
    qd_rows = np.tile(np.broadcast_to(np.asarray(qd, float), (DOF,)), (steps, 1))
    qdd_rows = np.tile(np.broadcast_to(np.asarray(qdd, float), (DOF,)), (steps, 1))
    q = np.cumsum(qd_rows, axis=0) * DT_S
    kind = "cartesian" if name in CARTESIAN else "joint"
    return Segment(name, kind, t, q, qd_rows, qdd_rows, gripper_opening_m)


def cycle_segments(steps: int = 5, qd: float = 1.0) -> list[Segment]:
    """One :func:`segment` per phase of the cycle, all at commanded velocity ``qd``."""
    return [segment(name, steps, qd=qd, gripper_opening_m=None if name in HELD else 0.08) for name in PHASES]


__all__ = ["with_params", "synthetic_task", "execution_log", "limits", "segment", "cycle_segments"]


#: The keys every run report carries (pipeline/runs/report.py), beside the score, config and versions.
REPORT_KEYS = {
    "success",
    "grasp_success",
    "place_success",
    "failure_reason",
    "object",
    "seed",
    "grasp",
    "timings_s",
    "limits",
    "log_dir",
}
