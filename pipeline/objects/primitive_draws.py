"""The ranges of the generated primitives and the seeded draws of their kind, sizes, mass and
colour (:func:`pipeline.objects.primitives.generate` makes the draws, in a fixed order, from one
``numpy.random.Generator``). Every range of the brief is a constant here, in one place; the kitchen
counter's families draw from :mod:`.household`."""

from __future__ import annotations

import colorsys
import math
from collections.abc import Callable
from typing import Literal

import numpy as np

from .household import (
    HOUSEHOLD_KINDS,
    REVOLVED_KINDS,
    bottle_dims,
    can_dims,
    carton_dims,
    frustum_volume_m3,
    household_mass_range_kg,
    profile_rz,
    tub_dims,
)

# --- the brief: every range in one place ----------------------------------------------------------
#: Narrowest graspable section seen from above (box width, diameter, the narrower plate arm), metres.
SECTION_RANGE_M = (0.008, 0.060)
#: Longest extent seen from above of the lying kinds, metres (standing kinds: within SECTION_RANGE_M).
LENGTH_RANGE_M = (0.030, 0.180)
#: Height above the table, metres.
HEIGHT_RANGE_M = (0.003, 0.060)
#: Mass, kg, drawn log-uniform within this range and DENSITY_RANGE_KG_M3 x volume.
MASS_RANGE_KG = (0.020, 0.800)
DENSITY_RANGE_KG_M3 = (150.0, 8000.0)
#: Lateral friction coefficient, uniform (dimensionless).
FRICTION_RANGE = (0.6, 1.0)
#: L and T plates: thickness, arm widths and arm lengths, metres.
PLATE_THICKNESS_RANGE_M = (0.003, 0.020)
ARM_WIDTH_RANGE_M = (0.008, 0.040)
ARM_LENGTH_RANGE_M = (0.030, 0.120)
#: Each plate arm reaches at least this far beyond the width of the other (a T's bar on both sides), m.
ARM_OVERHANG_MIN_M = 0.008
#: Standing kinds: height at most this times the smaller footprint side or the diameter (stable).
STANDING_HEIGHT_MAX_PER_SIDE = 1.5
#: Lying cylinders and capsules: length (capsule: tip to tip) at least this times the diameter.
LYING_LENGTH_MIN_PER_DIAMETER = 1.5
#: Colours: one of COLOUR_CASES cases each for white, light grey and black; the rest random hues,
#: saturated or muted with equal chance (HSV saturation and value ranges).
COLOUR_CASES = 6
WHITE_CASE, LIGHT_GREY_CASE, BLACK_CASE = 0, 1, 2
LIGHT_GREY_RANGE = (0.75, 0.85)
BLACK_RANGE = (0.02, 0.08)
SATURATED_SHARE = 0.5
SATURATED_S_RANGE, SATURATED_V_RANGE = (0.6, 1.0), (0.5, 1.0)
MUTED_S_RANGE, MUTED_V_RANGE = (0.1, 0.4), (0.3, 0.7)

#: Dimension draws allowed to find a volume whose mass range is not empty (at most about 1 in 6
#: draws is refused: small standing cylinders).
DRAWS_MAX = 1000

Kind = Literal["box", "cylinder", "capsule", "l_plate", "t_plate", "bottle", "can", "carton", "tub"]
Pose = Literal["lying", "standing"]
CHOICES: tuple[tuple[Kind, Pose], ...] = (
    ("box", "lying"),
    ("box", "standing"),
    ("cylinder", "lying"),
    ("cylinder", "standing"),
    ("capsule", "lying"),
    ("l_plate", "lying"),
    ("t_plate", "lying"),
    ("bottle", "standing"),
    ("bottle", "lying"),
    ("can", "standing"),
    ("can", "lying"),
    ("carton", "standing"),
    ("tub", "standing"),
)


def extents(kind: Kind, pose: Pose, d: dict[str, float]) -> tuple[float, float, float]:
    """(section, length, height) of a primitive, metres."""
    if kind in ("box", "carton"):
        sx, sy = sorted((d["size_x_m"], d["size_y_m"]))
        return sx, sy, d["size_z_m"]
    if kind in ("cylinder", "capsule", "bottle", "can", "tub"):
        dia, axial = d.get("diameter_m", d.get("rim_diameter_m", 0.0)), d["length_m"]
        return (dia, dia, axial) if pose == "standing" else (dia, axial, dia)
    widths = (d["arm1_width_m"], d["arm2_width_m"])
    return min(widths), max(d["arm1_length_m"], d["arm2_length_m"]), d["thickness_m"]


def ideal_volume_m3(kind: Kind, d: dict[str, float]) -> float:
    """Volume of the ideal shape, m^3 (a plate: both arms, their overlap counted once)."""
    if kind in ("box", "carton"):
        return d["size_x_m"] * d["size_y_m"] * d["size_z_m"]
    if kind in REVOLVED_KINDS:
        return frustum_volume_m3(profile_rz(kind, d))
    if kind in ("cylinder", "capsule", "can"):
        r = d["diameter_m"] / 2
        straight = d["length_m"] - (2 * r if kind == "capsule" else 0.0)
        return math.pi * r * r * straight + (4 / 3 * math.pi * r**3 if kind == "capsule" else 0.0)
    area = d["arm1_width_m"] * d["arm1_length_m"] + d["arm2_width_m"] * (d["arm2_length_m"] - d["arm1_width_m"])
    return d["thickness_m"] * area


def mass_range_kg(volume_m3: float, kind: Kind = "box") -> tuple[float, float]:
    """(low, high) masses allowed for ``volume_m3``, kg: MASS_RANGE_KG within DENSITY_RANGE_KG_M3 x
    volume, a household kind's own ranges for it (empty when low > high)."""
    if kind in HOUSEHOLD_KINDS:
        return household_mass_range_kg(volume_m3)
    return (
        max(MASS_RANGE_KG[0], DENSITY_RANGE_KG_M3[0] * volume_m3),
        min(MASS_RANGE_KG[1], DENSITY_RANGE_KG_M3[1] * volume_m3),
    )


# --- drawing ---------------------------------------------------------------------------------------
def _u(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _box_lying(rng: np.random.Generator) -> dict[str, float]:
    w = _u(rng, *SECTION_RANGE_M)
    length = _u(rng, max(LENGTH_RANGE_M[0], w), LENGTH_RANGE_M[1])
    h = _u(rng, HEIGHT_RANGE_M[0], min(HEIGHT_RANGE_M[1], w))  # on its largest face
    return {"size_x_m": length, "size_y_m": w, "size_z_m": h}


def _box_standing(rng: np.random.Generator) -> dict[str, float]:
    w = _u(rng, *SECTION_RANGE_M)
    top = min(SECTION_RANGE_M[1], HEIGHT_RANGE_M[1], STANDING_HEIGHT_MAX_PER_SIDE * w)
    length = _u(rng, w, top)
    h = _u(rng, length, top)  # on its smallest face
    return {"size_x_m": length, "size_y_m": w, "size_z_m": h}


def _round_lying(rng: np.random.Generator) -> dict[str, float]:
    dia = _u(rng, *SECTION_RANGE_M)
    shortest = max(LENGTH_RANGE_M[0], LYING_LENGTH_MIN_PER_DIAMETER * dia)
    return {"diameter_m": dia, "length_m": _u(rng, shortest, LENGTH_RANGE_M[1])}


def _cylinder_standing(rng: np.random.Generator) -> dict[str, float]:
    dia = _u(rng, *SECTION_RANGE_M)
    tallest = min(HEIGHT_RANGE_M[1], STANDING_HEIGHT_MAX_PER_SIDE * dia)
    return {"diameter_m": dia, "length_m": _u(rng, HEIGHT_RANGE_M[0], tallest)}


def _plate(rng: np.random.Generator, bar_sides: int) -> dict[str, float]:
    """Plate sizes; arm 1 overhangs arm 2 on ``bar_sides`` sides (1: an L, 2: a T's bar)."""
    t = _u(rng, *PLATE_THICKNESS_RANGE_M)
    w1, w2 = _u(rng, *ARM_WIDTH_RANGE_M), _u(rng, *ARM_WIDTH_RANGE_M)
    a1 = _u(rng, max(ARM_LENGTH_RANGE_M[0], w2 + bar_sides * ARM_OVERHANG_MIN_M), ARM_LENGTH_RANGE_M[1])
    a2 = _u(rng, max(ARM_LENGTH_RANGE_M[0], w1 + ARM_OVERHANG_MIN_M), ARM_LENGTH_RANGE_M[1])
    return {"thickness_m": t, "arm1_width_m": w1, "arm1_length_m": a1, "arm2_width_m": w2, "arm2_length_m": a2}


_SAMPLERS: dict[tuple[Kind, Pose], Callable[[np.random.Generator], dict[str, float]]] = {
    ("box", "lying"): _box_lying,
    ("box", "standing"): _box_standing,
    ("cylinder", "lying"): _round_lying,
    ("cylinder", "standing"): _cylinder_standing,
    ("capsule", "lying"): _round_lying,
    ("l_plate", "lying"): lambda rng: _plate(rng, 1),
    ("t_plate", "lying"): lambda rng: _plate(rng, 2),
    ("bottle", "standing"): bottle_dims,
    ("bottle", "lying"): bottle_dims,
    ("can", "standing"): can_dims,
    ("can", "lying"): can_dims,
    ("carton", "standing"): carton_dims,
    ("tub", "standing"): tub_dims,
}


def draw_dimensions(kind: Kind, pose: Pose, rng: np.random.Generator) -> dict[str, float]:
    """Sizes whose volume admits a mass in range (drawn again, from ``rng``, until one does)."""
    for _ in range(DRAWS_MAX):
        dims = _SAMPLERS[(kind, pose)](rng)
        lo, hi = mass_range_kg(ideal_volume_m3(kind, dims), kind)
        if lo <= hi:
            return dims
    raise RuntimeError(f"no {pose} {kind} in {DRAWS_MAX} draws fits the mass range")  # pragma: no cover


def draw_mass(volume_m3: float, kind: Kind, rng: np.random.Generator) -> float:
    """Mass, kg, log-uniform within :func:`mass_range_kg`."""
    lo, hi = mass_range_kg(volume_m3, kind)
    return float(np.clip(math.exp(_u(rng, math.log(lo), math.log(hi))), lo, hi))


def draw_colour(rng: np.random.Generator) -> tuple[float, float, float, float]:
    """RGBA: white, light grey, black (one in COLOUR_CASES each), else a saturated or muted hue."""
    case = int(rng.integers(COLOUR_CASES))
    if case == WHITE_CASE:
        return (1.0, 1.0, 1.0, 1.0)
    if case in (LIGHT_GREY_CASE, BLACK_CASE):
        g = _u(rng, *(LIGHT_GREY_RANGE if case == LIGHT_GREY_CASE else BLACK_RANGE))
        return (g, g, g, 1.0)
    saturated = rng.random() < SATURATED_SHARE
    s_range, v_range = (SATURATED_S_RANGE, SATURATED_V_RANGE) if saturated else (MUTED_S_RANGE, MUTED_V_RANGE)
    r, g, b = colorsys.hsv_to_rgb(float(rng.random()), _u(rng, *s_range), _u(rng, *v_range))
    return (r, g, b, 1.0)


def colour_class(rgba: tuple[float, ...]) -> str:
    """``white``, ``light grey``, ``black``, ``grey``, ``saturated`` or ``muted``."""
    r, g, b = rgba[:3]
    if r == g == b:
        if r == 1.0:
            return "white"
        lo_g, hi_g = LIGHT_GREY_RANGE
        return "light grey" if lo_g <= r <= hi_g else "black" if r <= BLACK_RANGE[1] else "grey"
    return "saturated" if colorsys.rgb_to_hsv(r, g, b)[1] >= SATURATED_S_RANGE[0] else "muted"


__all__ = [
    "CHOICES",
    "FRICTION_RANGE",
    "Kind",
    "Pose",
    "colour_class",
    "draw_colour",
    "draw_dimensions",
    "draw_mass",
    "extents",
    "ideal_volume_m3",
    "mass_range_kg",
]
