"""Run every check of ``pickdemo objects check`` on one object or on all of them.

Geometry and mass checks come from :mod:`.geometry`, simulator checks from :mod:`.physics`;
the gripper's opening and pad size come from the robot description (:mod:`pipeline.robot.gripper`), so
the grip and finger checks test the real Panda hand.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...settings import Settings
from ...sim.world import World
from ..asset import ObjectAsset
from ..spec import ObjectSpec
from .geometry import CheckItem, ObjectReport, check_decomposition_exact, check_grip, check_mass, check_meshes
from .physics import physics_checks


@dataclass(frozen=True)
class Hand:
    """What the checks need of the gripper, metres.

    Attributes:
        opening_m: largest gap between the finger pads.
        pad_width_m: pad size across the closing axis.
        pad_thickness_m: pad size along the closing axis.
    """

    opening_m: float
    pad_width_m: float
    pad_thickness_m: float


def robot_hand(settings: Settings) -> Hand:
    """The configured robot's hand, measured from its description."""
    from ...robot.description import load_robot_description
    from ...robot.gripper import gripper_geometry

    g = gripper_geometry(load_robot_description(settings.robot.description))
    return Hand(opening_m=g.max_opening_m, pad_width_m=g.finger_width_m, pad_thickness_m=g.tip_thickness_m)


def verify(asset: ObjectAsset, spec: ObjectSpec | None, settings: Settings, world: World, hand: Hand) -> ObjectReport:
    """All checks of one object; the world is left as it was (the object is removed again)."""
    o = settings.objects
    if asset.source == "primitive":
        return _verify_primitive(asset, settings, world, hand)
    items = []
    if asset.source == "urdf":
        items += physics_items(asset)
    else:
        items += check_meshes(asset, o)
    items += check_mass(asset, o, spec)
    items += check_decomposition_exact(asset)
    items += check_grip(asset, hand.opening_m, hand.pad_width_m, o)
    items += physics_checks(world, asset, o, (hand.pad_width_m, hand.pad_thickness_m))
    summary = asset.summary()
    grip = next((i for i in items if i.name == "grip_section"), None)
    summary["narrowest_section_m"] = grip.value if grip is not None else None
    return ObjectReport(name=asset.name, items=tuple(items), summary=summary)


def physics_items(asset: ObjectAsset) -> list[CheckItem]:
    """A user URDF's plausibility flags (:mod:`..plausibility`) as failed checks, one per flag, or
    one passed ``physics`` check; the inertia the cell loads is named either way."""
    loaded = f"loaded with {'its collision shape' if asset.inertia == 'from_mesh' else 'the file'}'s inertia"
    if not asset.physics_flags:
        return [CheckItem("physics", True, None, f"inertia, density and friction plausible; {loaded}")]
    return [
        CheckItem(f"physics_{line.split(' ', 1)[0]}", False, None, f"{line}; {loaded}") for line in asset.physics_flags
    ]


def _verify_primitive(asset: ObjectAsset, settings: Settings, world: World, hand: Hand) -> ObjectReport:
    """The checks that fit a generated primitive (:mod:`..primitives`): mass and inertia, the grip
    section of its footprint, and how it settles with its resting height measured by PyBullet. Its
    profile is a footprint, not an extruded outline, so the plate checks (volume, tiling, collision
    outline, Ixx + Iyy - Izz = m t^2 / 6, rendered mask) do not apply."""
    unplated = replace(asset, thickness_m=None)
    items = [
        *check_mass(unplated, settings.objects, None),
        *check_grip(asset, hand.opening_m, hand.pad_width_m, settings.objects),
        *physics_checks(world, unplated, settings.objects, (hand.pad_width_m, hand.pad_thickness_m)),
    ]
    grip = next((i for i in items if i.name == "grip_section"), None)
    summary = asset.summary() | {"narrowest_section_m": grip.value if grip is not None else None}
    return ObjectReport(name=asset.name, items=tuple(items), summary=summary)


def new_world(settings: Settings, supersample: int | None = None) -> World:
    """A fresh headless cell (its generator is unused: poses are fixed).

    ``supersample`` overrides ``scene.camera.supersample``: the checks read only segmentation and
    depth, which come from the sample at each pixel's centre whatever the factor, so they use 1.
    """
    scene = settings.scene
    if supersample is not None:
        scene = scene.model_copy(update={"camera": scene.camera.model_copy(update={"supersample": supersample})})
    return World(scene, np.random.default_rng(0))
