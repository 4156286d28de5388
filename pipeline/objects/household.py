"""Household-like generated objects (kitchen-counter shapes) for :mod:`.primitives`.

Four families, drawn with the primitives' one Generator and built by the same code:

* **bottle**, standing or lying: a revolved profile (body, a conical shoulder, a neck);
* **can**, standing or lying: a cylinder of a can's sizes;
* **carton**, standing: a box taller than wide (juice, milk, cereal);
* **tub**, standing: a truncated cone, wider at the rim (yoghurt, spreads).

Sizes are those of real containers that a parallel gripper opening 80 mm can take (every section
seen from above at most :data:`GRASPABLE_MAX_M`), up to :data:`HEIGHT_MAX_M` tall; the mass is the
volume times a container's overall density (:data:`DENSITY_RANGE_KG_M3`: an empty plastic bottle to a
full can), at most :data:`MASS_MAX_KG`.

Geometry. Object frame ``obj`` as for every primitive: origin at the centre of mass, z up as the
object rests, x along a lying object's axis. A revolved shape is not symmetric about its
mid-height, so the meshes are moved to put the centre of mass at the origin and
:func:`revolved_shape` reports how high it sits (``rest_height_m``). The collision is one convex hull
per profile segment (body, shoulder, neck: each a frustum, convex), shrunk by Bullet's margin like
the primitive cylinders, a flat side facing down when lying.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from shapely.geometry import Point, Polygon

from .mesh import BULLET_MESH_MARGIN_M
from .primitive_shapes import COLLISION_SEGMENTS, LYING_RPY_RAD, VISUAL_SEGMENTS, ring_hull
from .profiles import QUAD_SEGS

if TYPE_CHECKING:
    import trimesh

# --- sizes of real containers, metres and kilograms --------------------------------------------------
#: Widest section seen from above that the Panda's 80 mm opening still takes with clearance, m.
GRASPABLE_MAX_M = 0.07
HEIGHT_MAX_M = 0.16
MASS_MAX_KG = 0.8
MASS_MIN_KG = 0.02
#: Overall density of a container and its contents: an empty PET bottle (~150) to a full can (~1100).
DENSITY_RANGE_KG_M3 = (150.0, 1100.0)
#: Bottles: body diameter, overall length, neck diameter (share of the body), neck and shoulder
#: lengths (shares of the overall length).
BOTTLE_DIAMETER_RANGE_M = (0.045, 0.07)
BOTTLE_LENGTH_RANGE_M = (0.12, 0.16)
BOTTLE_NECK_SHARE_RANGE = (0.35, 0.5)
BOTTLE_NECK_LENGTH_SHARE_RANGE = (0.12, 0.2)
BOTTLE_SHOULDER_SHARE_RANGE = (0.1, 0.2)
#: Cans: diameter and height (tomato paste 53 x 83 mm to a 66 x 115 mm drinks can, up to 160 mm).
CAN_DIAMETER_RANGE_M = (0.05, 0.068)
CAN_LENGTH_RANGE_M = (0.06, 0.16)
#: Cartons: the narrow side, the wide side (at most GRASPABLE_MAX_M: taken across it), the height.
CARTON_NARROW_RANGE_M = (0.035, 0.06)
CARTON_WIDE_RANGE_M = (0.05, 0.07)
CARTON_HEIGHT_RANGE_M = (0.08, 0.16)
#: Tubs: rim diameter, bottom share of it, height.
TUB_RIM_RANGE_M = (0.05, 0.07)
TUB_BOTTOM_SHARE_RANGE = (0.75, 0.9)
TUB_HEIGHT_RANGE_M = (0.04, 0.09)

HOUSEHOLD_KINDS = ("bottle", "can", "carton", "tub")
REVOLVED_KINDS = ("bottle", "tub")


def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def bottle_dims(rng: np.random.Generator) -> dict[str, float]:
    dia = _u(rng, *BOTTLE_DIAMETER_RANGE_M)
    length = _u(rng, *BOTTLE_LENGTH_RANGE_M)
    return {
        "diameter_m": dia,
        "length_m": length,
        "neck_diameter_m": dia * _u(rng, *BOTTLE_NECK_SHARE_RANGE),
        "neck_length_m": length * _u(rng, *BOTTLE_NECK_LENGTH_SHARE_RANGE),
        "shoulder_length_m": length * _u(rng, *BOTTLE_SHOULDER_SHARE_RANGE),
    }


def can_dims(rng: np.random.Generator) -> dict[str, float]:
    return {"diameter_m": _u(rng, *CAN_DIAMETER_RANGE_M), "length_m": _u(rng, *CAN_LENGTH_RANGE_M)}


def carton_dims(rng: np.random.Generator) -> dict[str, float]:
    return {
        "size_x_m": _u(rng, *CARTON_WIDE_RANGE_M),
        "size_y_m": _u(rng, *CARTON_NARROW_RANGE_M),
        "size_z_m": _u(rng, *CARTON_HEIGHT_RANGE_M),
    }


def tub_dims(rng: np.random.Generator) -> dict[str, float]:
    rim = _u(rng, *TUB_RIM_RANGE_M)
    return {
        "rim_diameter_m": rim,
        "bottom_diameter_m": rim * _u(rng, *TUB_BOTTOM_SHARE_RANGE),
        "length_m": _u(rng, *TUB_HEIGHT_RANGE_M),
    }


def profile_rz(kind: str, d: dict[str, float]) -> list[tuple[float, float]]:
    """The revolved outline of a bottle or tub: (radius, height) from the base (z = 0) up, metres."""
    if kind == "tub":
        return [(d["bottom_diameter_m"] / 2, 0.0), (d["rim_diameter_m"] / 2, d["length_m"])]
    r, rn, length = d["diameter_m"] / 2, d["neck_diameter_m"] / 2, d["length_m"]
    neck, shoulder = d["neck_length_m"], d["shoulder_length_m"]
    body = length - neck - shoulder
    return [(r, 0.0), (r, body), (rn, body + shoulder), (rn, length)]


def frustum_volume_m3(rz: list[tuple[float, float]]) -> float:
    """Volume of the solid of revolution of ``rz`` (radius, height) pieces, m^3."""
    total = 0.0
    for (r0, z0), (r1, z1) in zip(rz, rz[1:], strict=False):
        total += math.pi * (z1 - z0) * (r0 * r0 + r0 * r1 + r1 * r1) / 3.0
    return total


def household_mass_range_kg(volume_m3: float) -> tuple[float, float]:
    """(low, high) masses of a container of ``volume_m3``: its density range, within the mass range."""
    return (
        max(MASS_MIN_KG, DENSITY_RANGE_KG_M3[0] * volume_m3),
        min(MASS_MAX_KG, DENSITY_RANGE_KG_M3[1] * volume_m3),
    )


@dataclass(frozen=True)
class RevolvedShape:
    """A revolved primitive's geometry, object frame (origin at the centre of mass), metres.

    Attributes:
        visual: watertight visual mesh. pieces: convex collision pieces (margin-shrunk).
        profile: footprint seen from above. rest_height_m: the centre of mass above the table.
    """

    visual: trimesh.Trimesh
    pieces: tuple[trimesh.Trimesh, ...]
    profile: Polygon
    rest_height_m: float


def _revolved_visual(rz: list[tuple[float, float]]) -> trimesh.Trimesh:
    import trimesh

    line = np.array([(0.0, rz[0][1]), *rz, (0.0, rz[-1][1])])
    return trimesh.creation.revolve(line, sections=VISUAL_SEGMENTS)


def _pieces(rz: list[tuple[float, float]]) -> tuple[trimesh.Trimesh, ...]:
    """One convex hull per (non-degenerate) profile segment, shrunk by the margin: Bullet pads each
    hull by it, so the padded union is the shape (its ends inset as the cylinders' are)."""
    m, n = BULLET_MESH_MARGIN_M, COLLISION_SEGMENTS
    grow = 1 / math.cos(math.pi / n)
    out = []
    top = rz[-1][1]
    for (r0, z0), (r1, z1) in zip(rz, rz[1:], strict=False):
        if z1 - z0 <= 2 * m:
            continue
        lo = z0 + (m if z0 == rz[0][1] else 0.0)
        hi = z1 - (m if z1 == top else 0.0)
        z = np.array([lo, hi])
        radius = max(r0, r1) - m
        scale = np.array([(r0 - m) / radius, (r1 - m) / radius])
        out.append(ring_hull(radius * grow, z, scale, n))
    return tuple(out)


def revolved_shape(kind: str, d: dict[str, float], lying: bool) -> RevolvedShape:
    """The geometry of a bottle or tub (``lying``: axis along x, else standing on its base)."""
    import trimesh

    rz = profile_rz(kind, d)
    visual, pieces = _revolved_visual(rz), _pieces(rz)
    zc = float(visual.center_mass[2])  # on the axis
    move = trimesh.transformations.translation_matrix([0.0, 0.0, -zc])
    r_max = max(r for r, _ in rz)
    if lying:  # turned by LYING_RPY_RAD: the axis (z) becomes +x, the base at x = -zc
        move = trimesh.transformations.euler_matrix(*LYING_RPY_RAD, axes="sxyz") @ move
        upper = [(z - zc, r) for r, z in rz]
        profile = Polygon(upper + [(x, -r) for x, r in reversed(upper)])
        rest = r_max
    else:
        profile = Point(0.0, 0.0).buffer(r_max, quad_segs=QUAD_SEGS)
        rest = zc - rz[0][1]
    visual.apply_transform(move)
    for p in pieces:
        p.apply_transform(move)
    return RevolvedShape(visual, pieces, profile, rest)
