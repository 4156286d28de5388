"""The robot inside a :class:`~pipeline.sim.world.World`: load, find by name, command, read back.

:class:`Robot` hands the validated description (:mod:`pipeline.robot.description`, URDF with absolute
mesh paths) to PyBullet with a fixed base at the world origin (the world frame *is* the robot base
frame), looks every link and joint up by name, applies the finger contact settings, and offers
the few commands the later stages build on: teleport to a configuration, position-controlled
moves stepped to convergence, finger opening, and a force-controlled grip whose force is read back.

Both fingers are always commanded: PyBullet ignores ``<mimic>``.
"""

from __future__ import annotations

import functools
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..settings import RobotSettings
from ..sim.world import T_from_pose, World
from .description import Description
from .gripper import GripperGeometry, gripper_geometry
from .kinematics import Kinematics


REST_SPEED_PER_S = 10.0
"""A settling move is at rest when every joint moves slower than this many tolerances per second."""


@dataclass(frozen=True)
class JointIndex:
    """PyBullet indices of named joints and links of one body (built once, from names)."""

    joints: dict[str, int]
    links: dict[str, int]
    movable: tuple[str, ...]

    @classmethod
    def of(cls, world: World, body: int) -> "JointIndex":
        b = world.bullet
        joints: dict[str, int] = {}
        links: dict[str, int] = {b.getBodyInfo(body)[0].decode(): -1}
        movable = []
        for i in range(b.getNumJoints(body)):
            info = b.getJointInfo(body, i)
            name, kind, child = info[1].decode(), info[2], info[12].decode()
            joints[name] = i
            links[child] = i
            if kind != b.JOINT_FIXED:
                movable.append(name)
        return cls(joints=joints, links=links, movable=tuple(movable))


class Robot:
    """A robot arm with a parallel gripper, loaded into ``world``.

    Args:
        world: the world to load into (its client is used for every call).
        description: the validated description (see :func:`pipeline.robot.description.load_robot_description`).
        settings: IK and motion settings.
        visuals: load the visual meshes (for the GUI and videos); without them the robot is invisible
            to cameras, which is harmless where it is out of view anyway (the capture at home).

    Attributes:
        body: PyBullet body id.
        spec: the robot YAML.
        gripper: gripper geometry measured from the URDF.
        index: joint and link indices by name.
        kinematics: FK, Jacobian and IK of the arm (:class:`~pipeline.robot.kinematics.Kinematics`).
    """

    def __init__(self, world: World, description: Description, settings: RobotSettings, visuals: bool = True):
        self.world = world
        self.visuals = visuals
        self.description = description
        self.spec = description.spec
        self.settings = settings
        self.gripper: GripperGeometry = gripper_geometry(description)
        self.body = self._load()
        self.index = JointIndex.of(world, self.body)
        self.arm = tuple(self.index.joints[j] for j in self.spec.arm_joints)
        self.fingers = tuple(self.index.joints[j] for j in self.spec.finger_joints)
        self.tcp_link = self.index.links[self.spec.tcp_link]
        self._arm_force = [self.spec.max_arm_force_scale * self.world.bullet.getJointInfo(self.body, j)[10]
                           for j in self.arm]
        self._apply_contact_settings()
        self.reset(self.spec.home_rad, opening_m=self.gripper.max_opening_m)

    def _load(self) -> int:
        b = self.world.bullet
        with tempfile.TemporaryDirectory(prefix="pickdemo_urdf_") as tmp:
            path = Path(tmp) / f"{self.spec.name}.urdf"
            path.write_text(self.description.urdf_xml)
            flags = b.URDF_USE_SELF_COLLISION | b.URDF_USE_SELF_COLLISION_EXCLUDE_PARENT
            if not self.visuals:  # loading the visual meshes is most of the load time
                flags |= b.URDF_IGNORE_VISUAL_SHAPES
            return self.world.load_urdf(path, fixed=True, flags=flags)

    def _apply_contact_settings(self) -> None:
        b, s = self.world.bullet, self.spec
        links = self.index.links
        for a, c in self.description.disabled_collision_pairs():
            if a in links and c in links:
                b.setCollisionFilterPair(self.body, self.body, links[a], links[c], 0)
        for j in self.fingers:
            b.changeDynamics(self.body, j, lateralFriction=s.finger_lateral_friction,
                             rollingFriction=s.finger_rolling_friction, spinningFriction=s.finger_spinning_friction)

    @functools.cached_property
    def kinematics(self) -> Kinematics:
        """The arm's FK, Jacobian and IK (Pinocchio, from the same URDF; built on first use, once)."""
        return Kinematics(self.description)

    # --- state ------------------------------------------------------------------------------------

    @property
    def n_arm(self) -> int:
        """Number of arm joints."""
        return len(self.arm)

    def movable_positions(self) -> np.ndarray:
        """Positions of every movable joint in PyBullet's IK order (arm and fingers)."""
        b = self.world.bullet
        return np.array([b.getJointState(self.body, self.index.joints[n])[0] for n in self.index.movable])

    def q(self) -> np.ndarray:
        """(n_arm,) arm joint positions, radians."""
        return np.array([self.world.bullet.getJointState(self.body, j)[0] for j in self.arm])

    def finger_q(self) -> np.ndarray:
        """(2,) finger joint positions, metres."""
        return np.array([self.world.bullet.getJointState(self.body, j)[0] for j in self.fingers])

    def opening_m(self) -> float:
        """Current gap between the pads, metres."""
        return float(self.gripper.opening_from(self.finger_q()))

    def tcp_pose(self) -> np.ndarray:
        """(4, 4) ``T_world_tcp`` from PyBullet's link state (forward kinematics of the current state)."""
        state = self.world.bullet.getLinkState(self.body, self.tcp_link, computeForwardKinematics=True)
        return T_from_pose(state[4], state[5])

    def finger_forces_n(self) -> np.ndarray:
        """(2,) force each finger motor applied in the last step, newtons (>= 0 when squeezing)."""
        b = self.world.bullet
        return np.array([-b.getJointState(self.body, j)[3] for j in self.fingers])

    # --- commands ---------------------------------------------------------------------------------

    def reset(self, q_arm: np.ndarray, opening_m: float | None = None) -> None:
        """Teleport the arm (and fingers) to a configuration and hold it there (no physics step)."""
        b = self.world.bullet
        for j, q in zip(self.arm, np.asarray(q_arm, dtype=float)):
            b.resetJointState(self.body, j, float(q), 0.0)
        self.hold_arm(q_arm)
        if opening_m is not None:
            for j, q in zip(self.fingers, self.gripper.finger_positions(opening_m)):
                b.resetJointState(self.body, j, q, 0.0)
            self.set_opening(opening_m)

    def hold_arm(self, q_arm: np.ndarray, qd_arm: np.ndarray | None = None) -> None:
        """Position-control targets (and optional velocity targets) for the arm joints."""
        b = self.world.bullet
        q_arm = np.asarray(q_arm, dtype=float)
        qd = np.zeros(self.n_arm) if qd_arm is None else np.asarray(qd_arm, dtype=float)
        b.setJointMotorControlArray(self.body, list(self.arm), b.POSITION_CONTROL, targetPositions=list(q_arm),
                                    targetVelocities=list(qd), forces=self._arm_force)

    def move_to(self, q_arm: np.ndarray, tolerance_rad: float = 1e-4) -> int:
        """Hold ``q_arm`` and step physics until the arm is within ``tolerance_rad`` and at rest.

        A plain settle, not a planned trajectory (issue 5 plans with ruckig). Returns the steps used
        (at most ``robot.settle_steps``).
        """
        self.hold_arm(q_arm)
        target = np.asarray(q_arm, dtype=float)
        b = self.world.bullet
        for n in range(1, self.settings.settle_steps + 1):
            self.world.step()
            qd = np.array([b.getJointState(self.body, j)[1] for j in self.arm])
            if np.max(np.abs(self.q() - target)) < tolerance_rad and np.max(np.abs(qd)) < REST_SPEED_PER_S * tolerance_rad:
                return n
        return self.settings.settle_steps

    def set_opening(self, opening_m: float) -> None:
        """Position-control both fingers to a pad gap of ``opening_m`` (clipped to the travel)."""
        b = self.world.bullet
        targets = self.gripper.finger_positions(opening_m)
        b.setJointMotorControlArray(self.body, list(self.fingers), b.POSITION_CONTROL, targetPositions=list(targets),
                                    forces=[self.spec.grip_force_n] * 2)

    def grip(self, force_n: float | None = None) -> None:
        """Close both fingers at ``finger_speed_m_s`` with at most ``force_n`` each (velocity control).

        Blocked by an object, each finger motor saturates at exactly ``force_n`` (default
        ``grip_force_n``): the force is reached, unlike position control with a low ``maxVelocity``.
        Read it back with :meth:`finger_forces_n` after a step.
        """
        b = self.world.bullet
        force = self.spec.grip_force_n if force_n is None else float(force_n)
        b.setJointMotorControlArray(self.body, list(self.fingers), b.VELOCITY_CONTROL,
                                    targetVelocities=[-self.spec.finger_speed_m_s] * 2, forces=[force] * 2)
