"""``pickdemo objects check``: every check of an object's files, geometry, mass and behaviour.

- :mod:`.geometry`: the generated files read back (meshes watertight, the collision compound
  within tolerance of the profile, holes open), mass and inertia, the grip the Panda's hand gets;
  each check a :class:`CheckItem`, an object's an :class:`ObjectReport`.
- :mod:`.physics`: the checks in the simulator (settling, rays through holes, a finger through
  each finger-sized hole, the rendered mask against the profile).
- :mod:`.suite`: :func:`verify`, all of them on one object, with the hand from the robot
  description.
"""

from __future__ import annotations

from .geometry import CheckItem, ObjectReport
from .suite import new_world, robot_hand, verify

__all__ = ["CheckItem", "ObjectReport", "new_world", "robot_hand", "verify"]
