"""Extrude a profile into a visual mesh and a compound of convex collision prisms; mass properties.

Object frame ``obj``: origin at the centre of mass, z up through the thickness, the plate spanning
z in [-thickness/2, +thickness/2]; x-y are the profile's axes. All lengths in metres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely
import trimesh
from shapely.geometry import MultiPolygon, Polygon

from .decompose import convex_pieces
from .profiles import PRECISION_M, QUAD_SEGS, Profile

#: PyBullet pads every convex hull it loads from a URDF mesh by this collision margin, metres
#: (``gUrdfDefaultCollisionMargin``; measured: a plate rests 1.0 mm above the table, and
#: ``changeDynamics(collisionMargin=...)`` does not reach the children of a compound). The collision
#: pieces are therefore built from the profile shrunk by this much, and thinner by twice this much,
#: so that the padded shape PyBullet collides with is the profile itself (convex corners rounded).
BULLET_MESH_MARGIN_M = 0.001
#: The collision core may deviate from the exact offset profile by this much, metres: sampled arcs
#: are thinned to fewer, longer chords, which halves the convex pieces (and the contact points).
COLLISION_TOLERANCE_M = 0.0002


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

    @property
    def principal_moments_kg_m2(self) -> np.ndarray:
        """(3,) eigenvalues of the inertia tensor, ascending."""
        return np.linalg.eigvalsh(self.inertia_kg_m2)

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
        core: the shrunk 2-D profile the pieces tile (object frame, metres).
        margin_m: the collision margin compensated, metres.
    """

    visual: trimesh.Trimesh
    pieces: tuple[trimesh.Trimesh, ...]
    core: Polygon | MultiPolygon
    margin_m: float

    def collision_footprint(self) -> Polygon | MultiPolygon:
        """The outline PyBullet collides with, seen from above: the core grown by the margin."""
        return self.core.buffer(self.margin_m, quad_segs=QUAD_SEGS)


def _prism(poly: Polygon, thickness_m: float) -> trimesh.Trimesh:
    mesh = trimesh.creation.extrude_polygon(poly, thickness_m)
    mesh.apply_translation((0.0, 0.0, -thickness_m / 2))
    return mesh


def collision_core(polygon: Polygon, margin_m: float) -> Polygon | MultiPolygon:
    """``polygon`` shrunk by ``margin_m`` with mitred corners (holes grow by the same amount),
    simplified within :data:`COLLISION_TOLERANCE_M`."""
    core = shapely.set_precision(polygon.buffer(-margin_m, join_style="mitre"), PRECISION_M)
    return shapely.simplify(core, COLLISION_TOLERANCE_M, preserve_topology=True)


def extrude(profile: Profile, thickness_m: float, margin_m: float = BULLET_MESH_MARGIN_M) -> ObjectMeshes:
    """Extrude ``profile`` by ``thickness_m`` centred on z = 0; decompose its core for collision.

    Raises:
        ValueError: the plate is too thin, or the profile too narrow everywhere, for the margin.
    """
    core_thickness = thickness_m - 2 * margin_m
    if core_thickness <= 0:
        raise ValueError(f"thickness {thickness_m} m leaves no collision core inside the {margin_m} m margin")
    visual = _prism(profile.polygon, thickness_m)
    core = collision_core(profile.polygon, margin_m)
    parts = [core] if isinstance(core, Polygon) else list(core.geoms)
    polys = [piece for part in parts if not part.is_empty for piece in convex_pieces(part)]
    if not polys:
        raise ValueError(f"profile is nowhere wider than twice the {margin_m} m collision margin")
    pieces = tuple(trimesh.convex.convex_hull(_prism(p, core_thickness).vertices) for p in polys)
    return ObjectMeshes(visual=visual, pieces=pieces, core=core, margin_m=margin_m)


def mass_properties(mesh: trimesh.Trimesh, density_kg_m3: float) -> MassProperties:
    """Mass, centre of mass and inertia about it of a watertight mesh of uniform density."""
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
