"""Shapely building blocks of a 2-D tool profile, and the validated profile they make.

Every function returns a shapely ``Polygon`` in the spec frame (metres, x-y plane seen from above,
counter-clockwise angles in radians). :func:`build_profile` unions the ``add`` parts, subtracts the
``cut`` parts and checks the result is one valid piece; :class:`Profile` then holds it moved to the
object frame (origin at the area centroid, which is the centre of mass of a uniform extrusion).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
from shapely import affinity
from shapely.errors import GEOSException
from shapely.geometry import Point, Polygon
from shapely.ops import polylabel
from shapely.validation import explain_validity

from ..errors import InputError
from .spec import Arc, Disc, Ellipse, ObjectSpec, PolygonPart, Ring, Taper

#: Segments per quarter circle of every round primitive (a circle becomes a 4 x QUAD_SEGS-gon).
QUAD_SEGS = 8
#: Chord length of arcs, metres: arcs are sampled at least this finely.
ARC_STEP_M = 0.004
#: Smallest area a profile may have, m^2 (1 mm^2).
MIN_AREA_M2 = 1e-6
#: Grid that boolean results are snapped to, metres (drops near-duplicate vertices).
PRECISION_M = 1e-7
#: Tolerance of polylabel when finding a point deep inside a hole, metres.
POLYLABEL_TOL_M = 1e-5


def disc(center: tuple[float, float], radius: float) -> Polygon:
    """Filled circle of ``radius`` m at ``center``."""
    return Point(center).buffer(radius, quad_segs=QUAD_SEGS)


def ellipse(center: tuple[float, float], radii: tuple[float, float], angle_rad: float = 0.0) -> Polygon:
    """Filled ellipse with semi-axes ``radii`` = (rx, ry) m, rotated by ``angle_rad`` about its centre."""
    unit = Point(0.0, 0.0).buffer(1.0, quad_segs=QUAD_SEGS)
    shape = affinity.scale(unit, radii[0], radii[1], origin=(0, 0))
    shape = affinity.rotate(shape, angle_rad, origin=(0, 0), use_radians=True)
    return affinity.translate(shape, *center)


def ring(center: tuple[float, float], radii: tuple[float, float], wall: float, angle_rad: float = 0.0) -> Polygon:
    """Elliptical ring (a finger hole and its rim): outer semi-axes ``radii``, rim ``wall`` m thick."""
    inner = (radii[0] - wall, radii[1] - wall)
    if min(inner) <= 0:
        raise ValueError(f"wall {wall} m leaves no hole inside radii {radii} m")
    outer = ellipse(center, radii, angle_rad)
    return Polygon(outer.exterior.coords, [ellipse(center, inner, angle_rad).exterior.coords])


def taper(
    start: tuple[float, float], end: tuple[float, float], w0: float, w1: float, round_ends: bool = False
) -> Polygon:
    """A bar from ``start`` to ``end`` whose width goes linearly from ``w0`` to ``w1`` m.

    With ``round_ends`` each end gets a half-disc of its width (a stadium when ``w0 == w1``).
    """
    p0, p1 = np.asarray(start, float), np.asarray(end, float)
    d = p1 - p0
    length = float(np.hypot(*d))
    if length <= 0:
        raise ValueError("start and end coincide")
    n = np.array([-d[1], d[0]]) / length
    quad = Polygon([p0 + n * w0 / 2, p1 + n * w1 / 2, p1 - n * w1 / 2, p0 - n * w0 / 2])
    if quad.area <= 0:
        raise ValueError("both widths are zero")
    if round_ends:
        caps = [disc(tuple(p), w / 2) for p, w in ((p0, w0), (p1, w1)) if w > 0]
        quad = shapely.union_all([quad, *caps])
    return quad


def arc(center: tuple[float, float], radius: float, a0: float, a1: float, w0: float, w1: float) -> Polygon:
    """A band along the circular arc of ``radius`` m about ``center`` from angle ``a0`` to ``a1`` rad.

    The band is ``w0`` m wide at ``a0`` and ``w1`` m at ``a1`` (linear in angle), centred on the arc.
    """
    if a0 == a1:
        raise ValueError("start and end angles coincide")
    n = max(4, math.ceil(abs(a1 - a0) * radius / ARC_STEP_M))
    t = np.linspace(0.0, 1.0, n + 1)
    a = a0 + (a1 - a0) * t
    w = w0 + (w1 - w0) * t
    radial = np.stack([np.cos(a), np.sin(a)], axis=1)
    c = np.asarray(center, float)
    outer = c + radial * (radius + w / 2)[:, None]
    inner = c + radial * (radius - w / 2)[:, None]
    if np.any(radius - w / 2 < 0):
        raise ValueError("width exceeds twice the radius")
    return shapely.make_valid(Polygon(np.vstack([outer, inner[::-1]])))


def part_geometry(part) -> Polygon:
    """The shapely polygon of one spec part (spec frame, metres)."""
    if isinstance(part, Disc):
        return disc(part.center_m, part.radius_m)
    if isinstance(part, Ring):
        return ring(part.center_m, part.radii_m, part.wall_m, math.radians(part.angle_deg))
    if isinstance(part, Ellipse):
        return ellipse(part.center_m, part.radii_m, math.radians(part.angle_deg))
    if isinstance(part, Taper):
        return taper(part.start_m, part.end_m, part.start_width_m, part.end_width_m, part.round_ends)
    if isinstance(part, Arc):
        return arc(
            part.center_m,
            part.radius_m,
            math.radians(part.start_deg),
            math.radians(part.end_deg),
            part.start_width_m,
            part.end_width_m,
        )
    if isinstance(part, PolygonPart):
        poly = Polygon(part.points_m)
        if not poly.is_valid:
            raise ValueError(f"invalid polygon: {_explain(poly)}")
        return poly
    raise TypeError(f"unknown part {type(part).__name__}")  # pragma: no cover - the spec union is closed


def _geos_reason(exc: Exception) -> str:
    """One line of a shapely/GEOS error ("IllegalArgumentException: ..." -> its message)."""
    return str(exc).partition(": ")[2].strip() or str(exc) if isinstance(exc, GEOSException) else str(exc)


def _explain(geom) -> str:
    """shapely's reason, e.g. "Self-intersection[0.025 0.025]" -> "self-intersection at (0.025, 0.025)"."""
    reason = explain_validity(geom)
    head, _, rest = reason.partition("[")
    if not rest:
        return reason.lower()
    coords = ", ".join(f"{float(c):.4g}" for c in rest.rstrip("]").split())
    return f"{head.lower()} at ({coords}) m"


@dataclass(frozen=True)
class Profile:
    """A validated 2-D tool outline in the object frame.

    Attributes:
        polygon: one shapely Polygon (may have holes), metres, origin at its area centroid.
        offset_m: (2,) spec-frame position of the object-frame origin (the centroid), metres.
    """

    polygon: Polygon
    offset_m: tuple[float, float]

    @property
    def area_m2(self) -> float:
        return float(self.polygon.area)

    @property
    def holes(self) -> tuple[Polygon, ...]:
        """Each hole (interior ring) as a filled polygon, object frame."""
        return tuple(Polygon(r.coords) for r in self.polygon.interiors)

    def hole_points(self) -> np.ndarray:
        """(H, 2) one point per hole, as far from the hole's rim as possible (object frame, m)."""
        pts = [polylabel(h, tolerance=POLYLABEL_TOL_M).coords[0] for h in self.holes]
        return np.array(pts, dtype=float).reshape(-1, 2)

    def hole_clearance_m(self) -> np.ndarray:
        """(H,) radius of the largest circle inside each hole, metres (what a finger can pass)."""
        return np.array(
            [h.exterior.distance(Point(p)) for h, p in zip(self.holes, self.hole_points(), strict=False)], dtype=float
        )


def build_profile(spec: ObjectSpec) -> Profile:
    """Union the ``add`` parts, subtract the ``cut`` parts, check and centre the result.

    Raises:
        InputError: a part is degenerate or self-intersecting, the result is empty, tiny, split
            into several pieces, or invalid.
    """
    adds: list[Polygon] = []
    cuts: list[Polygon] = []
    for i, part in enumerate(spec.parts):
        try:
            geom = part_geometry(part)
        except (ValueError, GEOSException) as exc:
            raise InputError(f"object {spec.name}: part {i + 1} ({part.kind}): {_geos_reason(exc)}") from None
        if not geom.is_valid:  # e.g. an arc band crossing itself
            raise InputError(f"object {spec.name}: part {i + 1} ({part.kind}): invalid shape: {_explain(geom)}")
        (cuts if part.op == "cut" else adds).append(geom)
    if not adds:
        raise InputError(f"object {spec.name}: profile has no 'add' part")
    try:
        shape = shapely.union_all(adds)
        if cuts:
            shape = shape.difference(shapely.union_all(cuts))
        shape = shapely.set_precision(shape, PRECISION_M)
    except GEOSException as exc:
        raise InputError(f"object {spec.name}: its parts cannot be combined: {_geos_reason(exc)}") from None
    if shape.is_empty or shape.area < MIN_AREA_M2:
        raise InputError(f"object {spec.name}: profile is empty (area below {MIN_AREA_M2 * 1e6:g} mm^2)")
    if shape.geom_type != "Polygon":
        count = len(getattr(shape, "geoms", [])) or 0
        raise InputError(f"object {spec.name}: profile is not one connected piece ({count} pieces)")
    if not shape.is_valid:
        raise InputError(f"object {spec.name}: invalid profile: {_explain(shape)}")
    shape = shapely.simplify(shape, 0.0)  # drop collinear vertices left by unions
    c = shape.centroid
    return Profile(polygon=affinity.translate(shape, -c.x, -c.y), offset_m=(float(c.x), float(c.y)))
