"""The robot inside a :class:`~pipeline.sim.world.World`: load, find by name, command, read back.

:class:`Robot` hands the validated description (:mod:`pipeline.robot.description`, URDF with absolute
mesh paths) to PyBullet with a fixed base at the world origin (the world frame *is* the robot base
frame), looks every link and joint up by name, applies the finger contact settings, and offers
the few commands the later stages build on: teleport to a configuration, position-controlled
moves stepped to convergence, finger opening, and a force-controlled grip whose force is read back.
Reads after a step come back as small frozen records (:class:`JointStates`, :class:`Contact`) of
plain floats and ints, cheap enough for the executor's every-step log.

PyBullet ignores ``<mimic>``. Where the URDF makes one finger mimic the other (the Panda hand: one
motor drives both), :class:`Robot` adds that coupling as a gear constraint while an object is held
(:meth:`Robot.set_coupled`): the fingers then move as one, as on the hardware. Without it two
force-limited fingers squeezing from both sides let a held object slide along the closing axis
under any side load (the transport's swing carried objects 10-20 mm off centre). It is made once
the object is gripped, at the offset the fingers closed with: a coupled close pushed a thin plate
across the jaws (the pads chattered 2-3 mm open and shut against the gear) and out of them. While
coupled, each finger's motor still squeezes with the grip force (one motor and a passive finger
hold the same, but the solver then runs 30 % dearer per step), and an opening is driven by the
leading finger alone, with the force of both, as the hand's one motor does (two position motors
aiming at mirrored targets fight the gear when the fingers closed off centre); its force then
reads as each pad's share. Each finger joint also carries a force
sensor, read as the vertical load the fingers carry (:meth:`Robot.finger_support_n`).
"""

from __future__ import annotations

import functools
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..frames import T_from_pose
from ..settings import RobotSettings
from ..sim.world import World
from .clearance import keepout
from .description import Description
from .gripper import GripperGeometry, gripper_geometry
from .kinematics import Kinematics
from .readings import Contact, JointStates

FINGER_GEAR_MAX_FORCE_N = 1000.0
"""Largest force the finger coupling (:meth:`Robot.set_coupled`) applies: far above the grip force."""
FINGER_GEAR_ERP = 1.0
"""Share of the fingers' position mismatch the coupling corrects each step: all of it (with none,
the solver's early stop let a grip drift 2-5 mm apart; 0.2 still 1-2 mm)."""


@dataclass(frozen=True)
class JointIndex:
    """PyBullet indices of named joints and links of one body (built once, from names)."""

    joints: dict[str, int]
    links: dict[str, int]

    @classmethod
    def of(cls, world: World, body: int) -> JointIndex:
        b = world.bullet
        joints: dict[str, int] = {}
        links: dict[str, int] = {b.getBodyInfo(body)[0].decode(): -1}
        for i in range(b.getNumJoints(body)):
            info = b.getJointInfo(body, i)
            name, child = info[1].decode(), info[12].decode()
            joints[name] = i
            links[child] = i
        return cls(joints=joints, links=links)


class Robot:
    """A robot arm with a parallel gripper, loaded into ``world``.

    Args:
        world: the world to load into (its client is used for every call).
        description: the validated description (see :func:`pipeline.robot.description.load_robot_description`).
        settings: IK and motion settings.
        visuals: load the visual meshes (for the GUI and videos); without them cameras see the
            collision shapes as they are (harmless where the robot is out of view: the capture at
            home); ``"hulls"``: the collision shapes' convex hulls as visuals, quick to draw
            (:mod:`pipeline.robot.render_hulls`; a recorded episode).

    Attributes:
        body: PyBullet body id.
        spec: the robot YAML.
        gripper: gripper geometry measured from the URDF.
        index: joint and link indices by name.
        kinematics: FK, Jacobian and IK of the arm (:class:`~pipeline.robot.kinematics.Kinematics`).
    """

    def __init__(self, world: World, description: Description, settings: RobotSettings, visuals: bool | str = True):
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
        self._arm_list, self._finger_list = list(self.arm), list(self.fingers)
        # The executor's every-step calls, bound once (each attribute read of a BulletClient builds a
        # new functools.partial).
        b = self.world.bullet
        self._get_joint_states, self._get_contacts, self._get_aabb = b.getJointStates, b.getContactPoints, b.getAABB
        self._gripper_links = [self.index.links[self.spec.hand_link], *self.fingers]
        self._motor_control, self._position_control = b.setJointMotorControlArray, b.POSITION_CONTROL
        self._arm_force = [
            self.spec.max_arm_force_scale * self.world.bullet.getJointInfo(self.body, j)[10] for j in self.arm
        ]
        self.grip_force_n = self.spec.grip_force_n  # what :meth:`grip` pushes with (a fault may scale it)
        # The last commands the controllers took (what a recorded episode's action is): arm joint
        # targets, rad, and the pad gap asked for, m (0: a grip, closing on whatever is there).
        self.commanded_q: np.ndarray = np.zeros(len(self.spec.arm_joints))
        self.commanded_opening_m = 0.0
        self._apply_contact_settings()
        self._mimic_joints = self._mimic()
        self._coupled, self._sensing, self._gear = False, False, None
        self._leader_alone = False  # coupled and opening: only the leading finger's motor drives
        # While coupled: which finger's motor drives (index into self.fingers), and the share of
        # its force that each pad pushes with (the follower's reaction comes through the gear).
        if self._mimic_joints is not None:
            leader, _, multiplier = self._mimic_joints
            self._leader = list(self.spec.finger_joints).index(leader)
            self._per_pad = 1.0 / (1.0 + abs(multiplier))
        # What finger_support_n reads with nothing held, the fingers hanging below the hand.
        self._load_joints = self._load_sensing_joints()
        self.finger_weight_n = world.scene.gravity_mps2 * self._mass_below(self._load_joints)
        self.reset(self.spec.home_rad, opening_m=self.gripper.max_opening_m)

    def _load(self) -> int:
        b = self.world.bullet
        with tempfile.TemporaryDirectory(prefix="pickdemo_urdf_") as tmp:
            path = Path(tmp) / f"{self.spec.name}.urdf"
            xml = self.description.urdf_xml
            if self.visuals == "hulls":  # drawn by the collision shapes' hulls (a recorded episode)
                from .render_hulls import hull_visual_urdf

                xml = hull_visual_urdf(xml)
            path.write_text(xml)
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
        # The base is mounted on the table: its mesh may dip a few millimetres into the top (the
        # UR5's by 3 mm), which is no contact the cycle made.
        for link in self._mounted_links():
            b.setCollisionFilterPair(self.body, self.world.table_id, link, -1, 0)
        for j in self.fingers:
            b.changeDynamics(
                self.body,
                j,
                lateralFriction=s.finger_lateral_friction,
                rollingFriction=s.finger_rolling_friction,
                spinningFriction=s.finger_spinning_friction,
            )

    def _mounted_links(self) -> list[int]:
        """PyBullet indices of the links fixed rigidly to the base (the base itself is -1)."""
        b, out = self.world.bullet, [-1]
        fixed = {-1}
        for j in range(b.getNumJoints(self.body)):
            info = b.getJointInfo(self.body, j)
            if info[2] == b.JOINT_FIXED and info[16] in fixed:
                fixed.add(j)
                out.append(j)
        return out

    def _load_sensing_joints(self) -> tuple[int, ...]:
        """The joints whose force sensors weigh what the gripper holds: the two fingers, or for a jaw
        (whose fixed pad is on the hand) the hand's own joint to the arm."""
        if not self.gripper.is_jaw:
            return self.fingers
        return (self.index.links[self.spec.hand_link],)  # a PyBullet joint index is its child link's

    def _mass_below(self, joints: tuple[int, ...]) -> float:
        """Mass of the links the ``joints`` carry (their child links and everything beyond), kg."""
        b, body = self.world.bullet, self.body
        parent = {j: b.getJointInfo(body, j)[16] for j in range(b.getNumJoints(body))}
        carried = set(joints)
        changed = True
        while changed:
            changed = False
            for j, p in parent.items():
                if p in carried and j not in carried:
                    carried.add(j)
                    changed = True
        return float(sum(b.getDynamicsInfo(body, j)[0] for j in carried))

    def _mimic(self) -> tuple[str, str, float] | None:
        """(leader, follower, multiplier) when the URDF makes one finger joint ``<mimic>`` the other."""
        if len(self.spec.finger_joints) != 2:
            return None
        first, second = self.spec.finger_joints
        joints = self.description.joints
        for follower, leader in ((second, first), (first, second)):
            mimic = joints[follower].mimic
            if mimic is not None and mimic[0] == leader:
                return leader, follower, mimic[1]
        return None

    def set_coupled(self, on: bool) -> None:
        """While an object is held (``on``, from the end of the close to the end of the release):
        the fingers' ``<mimic>`` coupling as a gear constraint, at the offset between them it finds
        (velocities in the mimic's ratio: the fingers keep where they closed on the object, nothing
        snaps); an opening is then driven by the leading finger alone (module notes; from the next
        finger command on). Off for the close, where each finger stops where it meets the object, and for the
        retreat and the way home, where it is not needed and costs about 5 % of a physics step."""
        if on == self._coupled:
            return
        self._coupled = on
        if self._mimic_joints is None:
            return
        b = self.world.bullet
        if not on:
            if self._gear is not None:
                b.removeConstraint(self._gear)
                self._gear = None
            self._leader_alone = False  # (both motors again from the next finger command)
            return
        leader, follower, multiplier = self._mimic_joints
        ids = self.index.joints
        q_leader, q_follower = (b.getJointState(self.body, ids[name])[0] for name in (leader, follower))
        self._gear = b.createConstraint(
            self.body,
            ids[leader],
            self.body,
            ids[follower],
            jointType=b.JOINT_GEAR,
            jointAxis=[0, 1, 0],
            parentFramePosition=[0, 0, 0],
            childFramePosition=[0, 0, 0],
        )
        b.changeConstraint(
            self._gear,
            gearRatio=-multiplier,
            maxForce=FINGER_GEAR_MAX_FORCE_N,
            erp=FINGER_GEAR_ERP,
            relativePositionTarget=multiplier * q_leader - q_follower,
        )

    def set_load_sensing(self, on: bool) -> None:
        """The finger joints' force sensors that :meth:`finger_support_n` reads, on or off. A
        sensor costs about 5 % of a physics step, so the executor has them on only for the steps
        whose load it reads (the end of the hold, the guarded set-down); a reading is that of the
        last step taken with them on."""
        if on == self._sensing:
            return
        self._sensing = on
        for j in self._load_joints:
            self.world.bullet.enableJointForceTorqueSensor(self.body, j, on)

    @property
    def pad_links(self) -> tuple[int, ...]:
        """PyBullet indices of the links that carry the pads: the two fingers, or a jaw's hand (its
        fixed pad, beside its body boxes) and jaw."""
        if self.gripper.is_jaw:
            return (self.index.links[self.spec.hand_link], *self.fingers)
        return self.fingers

    @functools.cached_property
    def kinematics(self) -> Kinematics:
        """The arm's FK, Jacobian and IK (Pinocchio, from the same URDF; built on first use, once),
        its isolated IK targets kept clear of this world's table and camera
        (:meth:`Kinematics.keep_clear`)."""
        kinematics = Kinematics(self.description, self.settings)
        kinematics.keep_clear(keepout(self.world.scene, self.settings))
        return kinematics

    # --- state ------------------------------------------------------------------------------------

    @property
    def n_arm(self) -> int:
        """Number of arm joints."""
        return len(self.arm)

    def joint_states(self) -> JointStates:
        """The arm joints' measured positions, velocities and motor torques (``spec.arm_joints`` order)."""
        q, qd, _, effort = zip(*self._get_joint_states(self.body, self._arm_list), strict=False)
        return JointStates(q, qd, effort)

    def finger_states(self) -> JointStates:
        """The two finger joints' measured positions (m), velocities and motor forces (coupled: each
        the leading motor's share per pad, module notes)."""
        q, qd, _, effort = zip(*self._get_joint_states(self.body, self._finger_list), strict=False)
        return JointStates(q, qd, self._pad_efforts(effort))

    def _pad_efforts(self, effort: tuple[float, ...]) -> tuple[float, ...]:
        if not self._leader_alone:
            lever = self.gripper.effort_per_n  # a jaw's torque -> the force at its pad
            return tuple(e / lever for e in effort)
        share = effort[self._leader] * self._per_pad
        return (share, share)

    def _opening_forces(self, force_n: float) -> list[float]:
        """Motor force limits of the two fingers for an opening at a per-pad ``force_n``: coupled,
        the leader's motor pushes for both and the follower's is off (module notes)."""
        self._leader_alone = self._coupled and self._gear is not None
        if not self._leader_alone:
            return [force_n * self.gripper.effort_per_n] * len(self.fingers)
        out = [0.0, 0.0]
        out[self._leader] = force_n / self._per_pad
        return out

    def step_states(self) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...]]:
        """(arm q rad, finger q m, finger motor forces N) after the last step, in one simulator read
        (what the executor logs every step)."""
        states = self._get_joint_states(self.body, self._arm_list + self._finger_list)
        q = tuple(s[0] for s in states)
        n = self.n_arm
        return q[:n], q[n:], self._pad_efforts(tuple(s[3] for s in states[n:]))

    def gripper_aabb(self) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """(lower, upper) corners of the box around the hand and both fingers, world frame, m
        (PyBullet's padded link boxes: conservative)."""
        get, body = self._get_aabb, self.body
        boxes = [get(body, link) for link in self._gripper_links]
        lo = tuple(min(b[0][k] for b in boxes) for k in range(3))
        hi = tuple(max(b[1][k] for b in boxes) for k in range(3))
        return lo, hi

    def link_aabbs(self) -> dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]]:
        """Each link's collision box, (lower, upper) corners, world frame, m, by link name."""
        get, body = self._get_aabb, self.body
        return {name: tuple(map(tuple, get(body, index))) for name, index in self.index.links.items()}  # type: ignore[misc]

    def touching(self) -> set[tuple[int, int]]:
        """Distinct (robot link, other body) pairs in contact after the last step (cheaper than
        :meth:`contacts` when only who touches whom matters)."""
        return {(c[3], c[2]) for c in self._get_contacts(bodyA=self.body)}

    def contacts(self) -> tuple[Contact, ...]:
        """Every contact point of the robot after the last step (several per touching pair)."""
        return tuple(Contact(c[3], c[2], c[4]) for c in self._get_contacts(bodyA=self.body))

    def finger_support_n(self) -> float:
        """Upward force (world z) the hand exerts on both fingers together after the last step, N:
        their own weight plus the load of what they hold (each finger joint's force sensor, turned
        from its link frame into the world; the sensors on, :meth:`set_load_sensing`)."""
        b, total = self.world.bullet, 0.0
        for j, state in zip(self._load_joints, self._get_joint_states(self.body, list(self._load_joints)), strict=True):
            quat = b.getLinkState(self.body, j)[5]
            R = np.asarray(b.getMatrixFromQuaternion(quat)).reshape(3, 3)
            total += float(R[2] @ np.asarray(state[2][:3]))
        return total

    def tool_twist_nm(self) -> float:
        """Torque about the TCP's z axis (the tool axis) that the hand exerts on what the load
        sensors carry (the fingers, or a jaw gripper's hand) after the last step, N m: each sensed
        joint's reaction wrench taken to the TCP (the sensors on, :meth:`set_load_sensing`). Turning
        an object that turns with the tool takes only its inertia's torque, whose integral over a
        turn from rest to rest is zero; one the pads rub round leaves a net impulse."""
        b, total = self.world.bullet, 0.0
        tcp = b.getLinkState(self.body, self.tcp_link)
        p_tcp = np.asarray(tcp[4])
        z_tcp = np.asarray(b.getMatrixFromQuaternion(tcp[5])).reshape(3, 3)[:, 2]
        for j, state in zip(self._load_joints, self._get_joint_states(self.body, list(self._load_joints)), strict=True):
            link = b.getLinkState(self.body, j)
            R = np.asarray(b.getMatrixFromQuaternion(link[5])).reshape(3, 3)
            wrench = np.asarray(state[2])
            force, moment = R @ wrench[:3], R @ wrench[3:]
            total += float(z_tcp @ (moment + np.cross(np.asarray(link[4]) - p_tcp, force)))
        return total

    def q(self) -> np.ndarray:
        """(n_arm,) arm joint positions, radians."""
        return np.array(self.joint_states().q)

    def finger_q(self) -> np.ndarray:
        """(2,) finger joint positions, metres."""
        return np.array(self.finger_states().q)

    def opening_m(self) -> float:
        """Current gap between the pads, metres."""
        return float(self.gripper.opening_from(self.finger_q()))

    def tcp_pose(self) -> np.ndarray:
        """(4, 4) ``T_world_tcp`` from PyBullet's link state (forward kinematics of the current state)."""
        state = self.world.bullet.getLinkState(self.body, self.tcp_link, computeForwardKinematics=True)
        return T_from_pose(state[4], state[5])

    def finger_forces_n(self) -> np.ndarray:
        """(n_fingers,) force each finger motor applied at its pad in the last step, newtons (>= 0 when squeezing)."""
        return -np.array(self.finger_states().effort)

    # --- commands ---------------------------------------------------------------------------------

    def reset(self, q_arm: np.ndarray, opening_m: float | None = None) -> None:
        """Teleport the arm (and fingers) to a configuration and hold it there (no physics step)."""
        b = self.world.bullet
        for j, q in zip(self.arm, np.asarray(q_arm, dtype=float), strict=False):
            b.resetJointState(self.body, j, float(q), 0.0)
        self.hold_arm(q_arm)
        if opening_m is not None:
            for j, q in zip(self.fingers, self.gripper.finger_positions(opening_m), strict=False):
                b.resetJointState(self.body, j, q, 0.0)
            self.set_opening(opening_m)

    def hold_arm(self, q_arm: np.ndarray, qd_arm: np.ndarray | None = None) -> None:
        """Position-control targets (and optional velocity targets) for the arm joints."""
        self.commanded_q = q_arm
        q = np.asarray(q_arm, dtype=float).tolist()
        qd = [0.0] * self.n_arm if qd_arm is None else np.asarray(qd_arm, dtype=float).tolist()
        self._motor_control(
            self.body,
            self._arm_list,
            self._position_control,
            targetPositions=q,
            targetVelocities=qd,
            forces=self._arm_force,
        )

    def move_to(self, q_arm: np.ndarray) -> int:
        """Hold ``q_arm`` and step physics until every arm joint is within ``robot.settle_tolerance_rad``
        of it and slower than ``robot.settle_rest_speed_per_s`` tolerances per second.

        A plain settle, not a planned trajectory (the pick cycle plans with ruckig), with the solver
        run to ``robot.settle_solver_residual`` (the cycle's early stop would leave the motors short
        of so tight a tolerance). Returns the steps used (at most ``robot.settle_steps``).
        """
        self.hold_arm(q_arm)
        target = np.asarray(q_arm, dtype=float)
        tolerance_rad = self.settings.settle_tolerance_rad
        rest_speed = self.settings.settle_rest_speed_per_s * tolerance_rad
        b = self.world.bullet
        with self.world.solver_residual(self.settings.settle_solver_residual):
            for n in range(1, self.settings.settle_steps + 1):
                self.world.step()
                qd = np.array([b.getJointState(self.body, j)[1] for j in self.arm])
                if np.max(np.abs(self.q() - target)) < tolerance_rad and np.max(np.abs(qd)) < rest_speed:
                    return n
        return self.settings.settle_steps

    def set_opening(self, opening_m: float, speed_m_s: float | None = None) -> None:
        """Position-control both fingers to a pad gap of ``opening_m`` (clipped to the travel),
        each at most ``speed_m_s`` fast (None: as fast as the motors go)."""
        self.commanded_opening_m = float(opening_m)
        b = self.world.bullet
        targets = self.gripper.finger_positions(opening_m)
        forces = self._opening_forces(self.spec.grip_force_n)
        if speed_m_s is None:
            b.setJointMotorControlArray(
                self.body, list(self.fingers), b.POSITION_CONTROL, targetPositions=list(targets), forces=forces
            )
            return
        joint_speed = speed_m_s / self.gripper.effort_per_n  # a jaw: the pad's speed over its lever
        for j, q, f in zip(self.fingers, targets, forces, strict=True):
            b.setJointMotorControl2(
                self.body, j, b.POSITION_CONTROL, targetPosition=q, force=f, maxVelocity=joint_speed
            )

    def grip(self, force_n: float | None = None) -> None:
        """Close both fingers at ``finger_speed_m_s`` with at most ``force_n`` each (velocity control).

        Blocked by an object, each pad pushes with exactly ``force_n`` (default
        :attr:`grip_force_n`: the spec's ``grip_force_n`` unless a fault scaled it): the force is
        reached, unlike position control with a low ``maxVelocity``.
        Read it back with :meth:`finger_forces_n` after a step.
        """
        b = self.world.bullet
        self.commanded_opening_m = 0.0
        force = self.grip_force_n if force_n is None else float(force_n)
        self._leader_alone = False
        b.setJointMotorControlArray(
            self.body,
            list(self.fingers),
            b.VELOCITY_CONTROL,
            targetVelocities=[-self.spec.finger_speed_m_s / self.gripper.effort_per_n] * len(self.fingers),
            forces=[force * self.gripper.effort_per_n] * len(self.fingers),
        )
