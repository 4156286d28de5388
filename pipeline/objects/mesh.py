"""Extrude a profile into a visual mesh and a compound of convex collision prisms; mass properties.

Object frame ``obj``: origin at the centre of mass, z up through the thickness, the plate spanning
z in [-thickness/2, +thickness/2]; x-y are the profile's axes. All lengths in metres.

The visual mesh (what the camera sees) and the mass properties use the profile itself. Collision
uses its own, coarser *collision outline* (:func:`collision_outline`): an exact convex decomposition
needs at least one piece per vertex of a convex hole, so each round hole (a 32-gon) is redrawn with
a few of its own edges, extended until they meet. That outline's holes contain the true holes (a
finger that fits a ring fits its collision ring) and lie within :data:`COLLISION_HOLE_TOLERANCE_M`
of them. That takes many convex pieces, and their contact points, off every ringed tool.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon

from .decompose import convex_pieces
from .profiles import PRECISION_M, Profile

if TYPE_CHECKING:  # trimesh (0.5 s to import) loads only when an object is built
    import trimesh

#: PyBullet pads every convex hull it loads from a URDF mesh by this collision margin, metres
#: (``gUrdfDefaultCollisionMargin``: an unshrunk plate would rest that far above the table, and
#: ``changeDynamics(collisionMargin=...)`` does not reach the children of a compound). The collision
#: pieces are therefore built from the profile shrunk by this much, and thinner by twice this much,
#: so that the padded shape PyBullet collides with is the profile itself (convex corners rounded).
BULLET_MESH_MARGIN_M = 0.001
#: The collision core may deviate from the exact offset profile by this much, metres: sampled arcs
#: are thinned to fewer, longer chords, which halves the convex pieces (and the contact points).
COLLISION_TOLERANCE_M = 0.0002
#: Each hole of the collision outline contains its hole of the profile and reaches at most this far
#: beyond it, metres (the corners of the coarser polygon). Where the outline would lose more than
#: :data:`COLLISION_AREA_LOSS_MAX` of the profile's area, or a rim is too thin for it (its
#: collision core would break), the tolerance is halved, down to
#: :data:`COLLISION_HOLE_TOLERANCE_MIN_M`, below which the hole is kept as it is.
COLLISION_HOLE_TOLERANCE_M = 0.0008
COLLISION_HOLE_TOLERANCE_MIN_M = 0.0002
#: Largest share of the profile's area the collision outline may lose to coarser holes (the
#: ``collision_iou`` check asks for 0.98 of the effective outline against the profile).
COLLISION_AREA_LOSS_MAX = 0.012
#: Cross products above minus this (relative to the squared edge lengths) count as convex corners
#: when testing whether a hole is convex (straight runs from rounding are allowed).
_CONVEX_REL_EPS = 1e-9


@dataclass(frozen=True)
class MassProperties:
    """Rigid-body properties of a uniform solid, object frame.

    Attributes:
        mass_kg: mass, kg.
        volume_m3: volume, m^3.
        com_m: (3,) centre of mass, metres (zero for a built object).
        inertia_kg_m2: (3, 3) inertia tensor about the centre of mass, axes of the object frame.
    """

    mass_kg: float
    volume_m3: float
    com_m: np.ndarray
    inertia_kg_m2: np.ndarray

    def to_json(self) -> dict:
        return {
            "mass_kg": self.mass_kg,
            "volume_m3": self.volume_m3,
            "com_m": self.com_m.tolist(),
            "inertia_kg_m2": self.inertia_kg_m2.tolist(),
        }


@dataclass(frozen=True)
class ObjectMeshes:
    """The two meshes of a built object (object frame, metres).

    Attributes:
        visual: the extruded profile, one watertight mesh with its holes.
        pieces: convex prisms whose union is the *collision core*: the profile shrunk by
            ``margin_m`` (mitred) and extruded ``2 * margin_m`` thinner. Padded by PyBullet's margin,
            the core becomes the visual shape with its convex edges rounded by ``margin_m``.
        core: the shrunk 2-D collision outline the pieces tile (object frame, metres).
        margin_m: the collision margin compensated, metres.
        outline: the collision outline (:func:`collision_outline` of the profile), metres.
    """

    visual: trimesh.Trimesh
    pieces: tuple[trimesh.Trimesh, ...]
    core: Polygon | MultiPolygon
    margin_m: float
    outline: Polygon | None = None


def _prism(poly: Polygon, thickness_m: float) -> trimesh.Trimesh:
    import trimesh

    mesh = trimesh.creation.extrude_polygon(poly, thickness_m)
    mesh.apply_translation((0.0, 0.0, -thickness_m / 2))
    return mesh


def _convex_ccw(hole: Polygon) -> np.ndarray | None:
    """(n, 2) the vertices of ``hole`` counter-clockwise if it is convex, else None."""
    xy = np.asarray(shapely.orient_polygons(Polygon(hole.exterior.coords)).exterior.coords)[:-1]
    e = np.roll(xy, -1, axis=0) - xy
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    scale = np.einsum("ij,ij->i", e, e)
    return xy if len(xy) >= 3 and np.all(cross > -_CONVEX_REL_EPS * scale) else None


def coarse_hole(hole: Polygon, tolerance_m: float) -> Polygon:
    """A polygon with fewer vertices that contains the convex ``hole`` and lies within
    ``tolerance_m`` of it.

    Its edges are some of the hole's own edges, extended until neighbouring ones meet, so it is the
    intersection of half-planes that each contain the hole. The edges are chosen greedily (from
    each edge in turn, reach the farthest edge whose meeting point stays within the tolerance) and
    the start that needs the fewest is kept. A hole that is not convex is returned as is.
    """
    xy = _convex_ccw(hole)
    if xy is None:
        return hole
    n = len(xy)
    e = np.roll(xy, -1, axis=0) - xy
    heading = np.unwrap(np.arctan2(e[:, 1], e[:, 0]))
    nrm = np.column_stack([e[:, 1], -e[:, 0]]) / np.hypot(e[:, 0], e[:, 1])[:, None]  # outward
    off = np.einsum("ij,ij->i", nrm, xy)
    cache: dict[tuple[int, int], np.ndarray | None] = {}

    def meet(i: int, m: int) -> np.ndarray | None:
        """Where the line of edge i meets that of edge i + m, if within the tolerance, else None."""
        key = (i, m)
        if key not in cache:
            j = (i + m) % n
            turn = heading[j] - heading[i] + (2 * np.pi if j < i else 0.0)
            point = None
            if m == 1:
                point = xy[j]  # the hole's own vertex
            elif 1e-9 < turn < np.pi * (1 - 1e-6):
                x = np.linalg.solve(np.array([nrm[i], nrm[j]]), np.array([off[i], off[j]]))
                chain = xy[[(i + k) % n for k in range(1, m + 1)]]  # vertices cut away
                a, b = np.vstack([chain[:1], chain])[:-1], chain
                seg = b - a
                t = np.clip(
                    np.einsum("ij,ij->i", x - a, seg) / np.maximum(np.einsum("ij,ij->i", seg, seg), 1e-30), 0, 1
                )
                if np.min(np.hypot(*(a + seg * t[:, None] - x).T)) <= tolerance_m:
                    point = x
            cache[key] = point
        return cache[key]

    best: list[np.ndarray] | None = None
    for start in range(n):
        corners: list[np.ndarray] = []
        pos = start
        while pos < start + n:
            m = 1
            while pos + m < start + n and meet(pos % n, m + 1) is not None:
                m += 1
            corner = meet(pos % n, m)
            assert corner is not None  # m == 1 is the hole's own vertex, larger m were tested above
            corners.append(corner)
            pos += m
        if best is None or len(corners) < len(best):
            best = corners
    if best is None or len(best) < 3 or len(best) >= n:
        return hole
    return Polygon(best)


def _topology(shape) -> tuple[int, int]:
    parts = [shape] if isinstance(shape, Polygon) else list(getattr(shape, "geoms", []))
    return len(parts), sum(len(p.interiors) for p in parts)


def collision_outline(
    polygon: Polygon, margin_m: float = BULLET_MESH_MARGIN_M, tolerance_m: float = COLLISION_HOLE_TOLERANCE_M
) -> Polygon:
    """``polygon`` with each convex hole replaced by a :func:`coarse_hole` (fewer convex pieces).

    The outline is a subset of ``polygon`` (holes only grow) with the same exterior and holes. One
    tolerance serves all holes (symmetric objects stay symmetric), halved until the outline loses
    at most :data:`COLLISION_AREA_LOSS_MAX` of the area; a hole whose rim is too thin for it (the
    collision core would change topology) takes a smaller one, or stays as it is.
    """
    holes = [Polygon(r.coords) for r in polygon.interiors]
    if not holes:
        return polygon
    target = _topology(collision_core(polygon, margin_m))
    shell = polygon.exterior.coords
    steps = []
    tol = tolerance_m
    while tol >= COLLISION_HOLE_TOLERANCE_MIN_M * (1 - 1e-9):
        steps.append(tol)
        tol /= 2

    def with_holes(hs: list[Polygon]) -> Polygon:
        return Polygon(shell, [h.exterior.coords for h in hs])

    def keeps_topology(cand: Polygon) -> bool:
        return cand.is_valid and _topology(collision_core(cand, margin_m)) == target

    for k, _tol in enumerate(steps):
        coarse = []
        for i, hole in enumerate(holes):
            pick = hole
            for t in steps[k:]:
                trial = coarse_hole(hole, t)
                if keeps_topology(with_holes(holes[:i] + [trial] + holes[i + 1 :])):
                    pick = trial
                    break
            coarse.append(pick)
        cand = with_holes(coarse)
        if polygon.area - cand.area <= COLLISION_AREA_LOSS_MAX * polygon.area and keeps_topology(cand):
            return cand
    return polygon


def collision_core(polygon: Polygon, margin_m: float) -> Polygon | MultiPolygon:
    """``polygon`` shrunk by ``margin_m`` with mitred corners (holes grow by the same amount),
    simplified within :data:`COLLISION_TOLERANCE_M`."""
    core = shapely.set_precision(polygon.buffer(-margin_m, join_style="mitre"), PRECISION_M)
    return shapely.simplify(core, COLLISION_TOLERANCE_M, preserve_topology=True)


def extrude(profile: Profile, thickness_m: float, margin_m: float = BULLET_MESH_MARGIN_M) -> ObjectMeshes:
    """Extrude ``profile`` by ``thickness_m`` centred on z = 0 (the visual mesh); decompose the core
    of its :func:`collision_outline` for collision.

    Raises:
        ValueError: the plate is too thin, or the profile too narrow everywhere, for the margin.
    """
    import trimesh

    core_thickness = thickness_m - 2 * margin_m
    if core_thickness <= 0:
        raise ValueError(f"thickness {thickness_m} m leaves no collision core inside the {margin_m} m margin")
    visual = _prism(profile.polygon, thickness_m)
    outline = collision_outline(profile.polygon, margin_m)
    core = collision_core(outline, margin_m)
    parts = [core] if isinstance(core, Polygon) else list(core.geoms)
    polys = [piece for part in parts if not part.is_empty for piece in convex_pieces(part)]
    if not polys:
        raise ValueError(f"profile is nowhere wider than twice the {margin_m} m collision margin")
    pieces = tuple(trimesh.convex.convex_hull(_prism(p, core_thickness).vertices) for p in polys)
    return ObjectMeshes(visual=visual, pieces=pieces, core=core, margin_m=margin_m, outline=outline)


def mass_properties(mesh: trimesh.Trimesh, density_kg_m3: float) -> MassProperties:
    """Mass, centre of mass and inertia about it of a watertight mesh of uniform density."""
    import trimesh

    props = trimesh.triangles.mass_properties(mesh.triangles, density=density_kg_m3)
    return MassProperties(
        mass_kg=float(props.mass),
        volume_m3=float(props.volume),
        com_m=np.asarray(props.center_mass, dtype=float),
        inertia_kg_m2=np.asarray(props.inertia, dtype=float),
    )


def obj_text(meshes: tuple[trimesh.Trimesh, ...], names: tuple[str, ...] | None = None) -> str:
    """Wavefront OBJ text with one ``o`` group per mesh (PyBullet makes each group a convex hull)."""
    lines = ["# generated by pipeline.objects.mesh"]
    base = 1
    for k, mesh in enumerate(meshes):
        lines.append(f"o {names[k] if names else f'piece_{k}'}")
        lines.extend(f"v {x:.9g} {y:.9g} {z:.9g}" for x, y, z in mesh.vertices)
        lines.extend(f"f {a + base} {b + base} {c + base}" for a, b, c in mesh.faces)
        base += len(mesh.vertices)
    return "\n".join(lines) + "\n"


def read_obj_groups(text: str) -> list[trimesh.Trimesh]:
    """Parse OBJ text written by :func:`obj_text` back into one mesh per ``o`` group."""
    import trimesh

    vertices: list[tuple[float, float, float]] = []
    groups: list[list[tuple[int, int, int]]] = []
    for line in text.splitlines():
        head, _, rest = line.partition(" ")
        if head == "o":
            groups.append([])
        elif head == "v":
            x, y, z = (float(c) for c in rest.split()[:3])
            vertices.append((x, y, z))
        elif head == "f":
            if not groups:
                groups.append([])
            a, b, c = (int(tok.split("/")[0]) - 1 for tok in rest.split()[:3])
            groups[-1].append((a, b, c))
    v = np.array(vertices, dtype=float).reshape(-1, 3)
    out = []
    for faces in groups:
        f = np.array(faces, dtype=int).reshape(-1, 3)
        used = np.unique(f)
        remap = np.full(len(v), -1)
        remap[used] = np.arange(len(used))
        out.append(trimesh.Trimesh(vertices=v[used], faces=remap[f], process=False))
    return out
