"""``ObjectAsset``: a loadable object, whatever it came from (a registered spec, a URDF, a mesh).

This is what other stages hand to the World. Its frame ``obj`` is the URDF link frame; for objects
built here (specs and meshes) that frame sits at the centre of mass, so PyBullet's base pose is the
true centroid pose. The record round-trips through ``meta.json`` in the object's build folder.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import shapely
from shapely.geometry import Polygon

from .. import atomic

Source = Literal["catalog", "urdf", "mesh", "primitive"]


@dataclass(frozen=True)
class ObjectAsset:
    """A built or user-supplied object ready to load.

    Attributes:
        name: registry name, or the file stem of a user object.
        source: "catalog" (a spec in objects/specs), "urdf" (a user URDF), "mesh" (a user OBJ/STL) or
            "primitive" (a seeded random box, cylinder, capsule or L/T plate, :mod:`.primitives`).
        urdf_path: the URDF to load.
        mass_kg: mass, kg (None for a user URDF: PyBullet reads it from the file).
        inertia_kg_m2: (3, 3) inertia about the COM in the ``obj`` frame, or None.
        rest_height_m: height of the ``obj`` origin above the table when the object lies as built
            (half the thickness for a plate); None if unknown until loaded (user URDF).
        radius_m: largest x-y distance of the object from the ``obj`` origin, metres (placement margin);
            None if unknown until loaded.
        thickness_m: plate thickness, metres (a primitive: its height above the table; None unless
            built from a spec or generated).
        profile: the 2-D outline in the ``obj`` frame (metres), seen from above; None unless from a
            spec or generated.
        hole_points_m: (H, 2) a point deep inside each hole of the profile, ``obj`` frame, metres.
        hole_clearance_m: (H,) radius of the largest circle that fits each hole, metres.
        n_collision_pieces: convex pieces in the collision compound (0 if unknown).
        content_hash: cache key of the generated files ("" for a user URDF).
        physics_flags: a user URDF's implausible physics, one line each (:mod:`.plausibility`).
        inertia: ``as_given`` (the file's inertial is loaded) or ``from_mesh`` (a copy with its
            collision shape's, :func:`~.plausibility.with_mesh_inertia`).
    """

    name: str
    source: Source
    urdf_path: Path
    mass_kg: float | None = None
    inertia_kg_m2: np.ndarray | None = field(default=None, repr=False)
    rest_height_m: float | None = None
    radius_m: float | None = None
    thickness_m: float | None = None
    profile: Polygon | None = field(default=None, repr=False)
    hole_points_m: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)), repr=False)
    hole_clearance_m: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)
    n_collision_pieces: int = 0
    content_hash: str = ""
    physics_flags: tuple[str, ...] = ()
    inertia: Literal["as_given", "from_mesh"] = "as_given"

    @property
    def n_holes(self) -> int:
        return int(len(self.hole_points_m))

    def summary(self) -> dict[str, Any]:
        """JSON-ready description (no geometry)."""
        return {
            "name": self.name,
            "source": self.source,
            "urdf": str(self.urdf_path),
            "mass_kg": self.mass_kg,
            "thickness_m": self.thickness_m,
            "radius_m": self.radius_m,
            "area_m2": float(self.profile.area) if self.profile is not None else None,
            "holes": self.n_holes,
            "hole_clearance_m": self.hole_clearance_m.tolist(),
            "collision_pieces": self.n_collision_pieces,
            "hash": self.content_hash[:12],
            "inertia": self.inertia,
            "physics_flags": list(self.physics_flags),
        }

    def write_meta(self, path: Path) -> None:
        """Save this record (geometry included, paths relative to ``path``'s folder)."""
        data = {
            "name": self.name,
            "source": self.source,
            "urdf": self.urdf_path.name,
            "mass_kg": self.mass_kg,
            "inertia_kg_m2": None if self.inertia_kg_m2 is None else self.inertia_kg_m2.tolist(),
            "rest_height_m": self.rest_height_m,
            "radius_m": self.radius_m,
            "thickness_m": self.thickness_m,
            "profile_wkt": None if self.profile is None else shapely.to_wkt(self.profile, rounding_precision=-1),
            "hole_points_m": self.hole_points_m.tolist(),
            "hole_clearance_m": self.hole_clearance_m.tolist(),
            "n_collision_pieces": self.n_collision_pieces,
            "content_hash": self.content_hash,
        }
        atomic.write_json(path, data)

    @classmethod
    def read_meta(cls, path: Path) -> ObjectAsset:
        """Load a record written by :meth:`write_meta` (``ValueError``/``OSError`` if unreadable)."""
        d = json.loads(path.read_text())
        inertia = d.get("inertia_kg_m2")
        wkt = d.get("profile_wkt")
        return cls(
            name=d["name"],
            source=d["source"],
            urdf_path=path.parent / d["urdf"],
            mass_kg=d["mass_kg"],
            inertia_kg_m2=None if inertia is None else np.array(inertia, dtype=float),
            rest_height_m=d["rest_height_m"],
            radius_m=d["radius_m"],
            thickness_m=d["thickness_m"],
            profile=None if wkt is None else shapely.from_wkt(wkt),
            hole_points_m=np.array(d["hole_points_m"], dtype=float).reshape(-1, 2),
            hole_clearance_m=np.array(d["hole_clearance_m"], dtype=float).reshape(-1),
            n_collision_pieces=int(d["n_collision_pieces"]),
            content_hash=d["content_hash"],
        )
