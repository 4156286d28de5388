"""What the robot reads back from the simulator after a step: small frozen records.

:class:`JointStates` and :class:`Contact` are plain floats and ints, cheap enough for the
executor's every-step log (:class:`~pipeline.robot.arm.Robot` makes them).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class JointStates:
    """Measured state of some joints after the last physics step, one entry per joint, in order.

    Attributes:
        q: positions (rad for revolute joints, m for the fingers).
        qd: velocities (rad/s or m/s).
        effort: torque or force the motor applied in the last step (N m or N), PyBullet's sign: a
            finger squeezing an object reports a negative force.
    """

    q: tuple[float, ...]
    qd: tuple[float, ...]
    effort: tuple[float, ...]


@dataclass(frozen=True, slots=True)
class Contact:
    """A contact point of the robot with a body (itself included) after the last physics step.

    Attributes:
        link: the robot's link index (-1 the base; a joint's index is its child link's).
        other_body: the body touched (a PyBullet body id, e.g. ``world.table_id``).
        other_link: the link of ``other_body`` touched (-1 its base).
    """

    link: int
    other_body: int
    other_link: int


__all__ = ["Contact", "JointStates"]
