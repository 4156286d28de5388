"""Seeded random primitive objects: a test and bench set that cannot be tuned to one instance.

``generate(seed)`` draws one :class:`PrimitiveSpec` from ``numpy.random.default_rng(seed)``, every
value from that one Generator in a fixed order (kind, dimensions, mass, friction, colour), so the
same seed gives the same spec and the same content hash. Its name is ``primitive_<seed>``.
:func:`build` writes it under ``objects/build/primitives/<name>-<hash12>/`` with the conventions
of :mod:`.cache` (hash of the spec and the builder versions, atomic install, ``meta.json``).

Kinds, one in thirteen each: a box lying on its largest face, a box standing on its smallest face,
a cylinder lying (axis horizontal) or standing (axis vertical), a capsule lying, an L plate and a T
plate (extruded polygons); and the kitchen counter's (:mod:`.household`): a bottle standing or
lying, a can standing or lying, a carton and a tub. Ranges, colours and their shares are the
constants of :mod:`.primitive_draws` and :mod:`.household`.

Object frame ``obj``: origin at the centre of mass, z up as the object rests, x along its long
axis (a lying cylinder's or capsule's axis), so :func:`~.spawn.spawn` (z up, random yaw) lays it as
generated. Every kind is symmetric about its mid-height plane: the COM is at half its height, which
is what spawn assumes of an asset with a profile and a thickness. The meshes, the collision shapes
and the footprints are made in :mod:`.primitive_shapes`; the inertia comes from the visual mesh at
the density that gives the drawn mass.
"""

from __future__ import annotations

import hashlib
import json
import math
import operator
import re
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from .asset import ObjectAsset
from .cache import COLLISION_FILE, HASH_CHARS, VISUAL_FILE, install_build, prune_builds, read_cached
from .catalog import build_dir
from .household import (
    HOUSEHOLD_KINDS,
)
from .mesh import mass_properties, obj_text
from .primitive_draws import (
    CHOICES,
    FRICTION_RANGE,
    PLATE_THICKNESS_RANGE_M,
    Kind,
    Pose,
    colour_class,
    draw_colour,
    draw_dimensions,
    draw_mass,
    extents,
    ideal_volume_m3,
)
from .primitive_shapes import shape
from .spec import BUILDER_VERSION, DEFAULT_RESTITUTION, DEFAULT_ROLLING_FRICTION, DEFAULT_SPINNING_FRICTION
from .urdf import Contact, Geometry, link_urdf_text, mesh_geometry

# --- building ------------------------------------------------------------------------------------
#: Bump when a change here or in primitive_shapes changes the generated files (the hash also
#: covers spec.BUILDER_VERSION).
PRIMITIVE_BUILDER_VERSION = "4"
#: Rolling friction of a lying cylinder or capsule: real round parts stop rolling; with Bullet's 0
#: a nudged one rolls off the table.
ROUND_ROLLING_FRICTION = 0.002
ROUND_KINDS = ("cylinder", "capsule", "bottle", "can", "tub")
NAME_PREFIX = "primitive_"
SCALE_MARK = "_x"
SCALE_STEP = 0.01
"""A scale fitted under a height cap (:func:`fitted_scale`) is a multiple of this (names stay short)."""
SCALE_MIN = 0.2
"""The smallest fitted scale (``objects.primitive_scale``'s own lower bound)."""
"""Separates a scaled primitive's seed from its scale in its name (``primitive_14000_x0.5``)."""
BUILD_SUBDIR = "primitives"

_NAME_RE = re.compile(rf"{NAME_PREFIX}(\d+)")


@dataclass(frozen=True)
class PrimitiveSpec:
    """One generated object. Lengths in metres, object frame (z up as it rests, x its long axis).

    Attributes:
        seed: the seed it was drawn from (its name is ``primitive_<seed>``).
        kind: box, cylinder, capsule, l_plate or t_plate.
        pose: lying or standing (plates lie).
        dimensions_m: named sizes, metres: a box ``size_x_m``, ``size_y_m``, ``size_z_m``; a cylinder
            or capsule ``diameter_m`` and ``length_m`` along its axis (a capsule tip to tip); a plate
            ``thickness_m``, ``arm1_width_m``, ``arm1_length_m`` (along x), ``arm2_width_m``,
            ``arm2_length_m`` (along y; a T's stem, measured from the bar's far edge).
        mass_kg: mass, kg.
        lateral_friction: PyBullet lateral friction (dimensionless).
        rgba: visual colour, each in [0, 1].
        scale: the lengths' factor over the drawn object (``objects.primitive_scale``); its name
            then ends in ``_x<scale>``.
    """

    seed: int
    kind: Kind
    pose: Pose
    dimensions_m: tuple[tuple[str, float], ...]
    mass_kg: float
    lateral_friction: float
    rgba: tuple[float, float, float, float]
    scale: float = 1.0

    @property
    def name(self) -> str:
        return f"{NAME_PREFIX}{self.seed}" + ("" if self.scale == 1.0 else f"{SCALE_MARK}{self.scale:g}")

    def dim(self, key: str) -> float:
        """One of :attr:`dimensions_m`, metres (``KeyError`` if this kind has no such size)."""
        return dict(self.dimensions_m)[key]

    @property
    def section_m(self) -> float:
        """Narrowest graspable section seen from above, metres."""
        return extents(self.kind, self.pose, dict(self.dimensions_m))[0]

    @property
    def length_m(self) -> float:
        """Longest extent seen from above (the bounding box's longer side), metres."""
        return extents(self.kind, self.pose, dict(self.dimensions_m))[1]

    @property
    def height_m(self) -> float:
        """Height above the table as it rests, metres."""
        return extents(self.kind, self.pose, dict(self.dimensions_m))[2]

    @property
    def volume_m3(self) -> float:
        """Volume of the ideal shape, m^3."""
        return ideal_volume_m3(self.kind, dict(self.dimensions_m))

    @property
    def density_kg_m3(self) -> float:
        return self.mass_kg / self.volume_m3

    def content_hash(self) -> str:
        """Hex SHA-256 of the spec and the builder versions: the cache key."""
        spec = asdict(self)
        if self.scale == 1.0:  # as drawn: the key it always had
            del spec["scale"]
        payload = {"builder": BUILDER_VERSION, "primitives": PRIMITIVE_BUILDER_VERSION, "spec": spec}
        return hashlib.sha256(json.dumps(payload, sort_keys=True).encode()).hexdigest()

    def to_json(self) -> dict:
        """JSON-ready description (SI units, plus the derived sizes and the colour's class)."""
        return {
            "name": self.name,
            "seed": self.seed,
            "kind": self.kind,
            "pose": self.pose,
            "section_m": self.section_m,
            "length_m": self.length_m,
            "height_m": self.height_m,
            "dimensions_m": dict(self.dimensions_m),
            "mass_kg": self.mass_kg,
            "density_kg_m3": self.density_kg_m3,
            "lateral_friction": self.lateral_friction,
            "rgba": list(self.rgba),
            "colour": colour_class(self.rgba),
        }


def generate(seed: int, scale: float = 1.0) -> PrimitiveSpec:
    """The primitive of ``seed`` (a non-negative integer; 0 is a seed like any other), its lengths
    times ``scale`` and its mass times the cube (the same density; the same draws from the seed)."""
    seed = operator.index(seed)
    if seed < 0:
        raise ValueError(f"seed {seed}: must be a non-negative integer")
    rng = np.random.default_rng(seed)
    kind, pose = CHOICES[int(rng.integers(len(CHOICES)))]
    dims = draw_dimensions(kind, pose, rng)
    mass = draw_mass(ideal_volume_m3(kind, dims), kind, rng)
    friction = float(rng.uniform(*FRICTION_RANGE))
    return PrimitiveSpec(
        seed=seed,
        kind=kind,
        pose=pose,
        # A plate keeps the drawn range's least thickness at any scale (3 mm: below 2 mm its
        # collision core vanishes inside Bullet's 1 mm mesh margin on either face).
        dimensions_m=tuple(
            (k, max(v * scale, PLATE_THICKNESS_RANGE_M[0]) if k == "thickness_m" else v * scale)
            for k, v in dims.items()
        ),
        mass_kg=mass * scale**3,
        lateral_friction=friction,
        rgba=draw_colour(rng),
        scale=float(scale),
    )


def primitive_names(count: int, first_seed: int = 0) -> list[str]:
    """``primitive_<s>`` for the ``count`` seeds from ``first_seed`` on."""
    if count < 0 or first_seed < 0:
        raise ValueError(f"count {count} and first_seed {first_seed}: must be non-negative")
    return [f"{NAME_PREFIX}{s}" for s in range(first_seed, first_seed + count)]


def household_seeds(first: int, stop: int) -> list[int]:
    """The seeds in ``[first, stop)`` whose primitive is of a kitchen counter's family (bottle,
    can, carton, tub: :mod:`.household`), in order."""
    return [k for k in range(first, stop) if generate(k).kind in HOUSEHOLD_KINDS]


def seed_of(name: str) -> int:
    """The seed of ``primitive_<N>`` (``InputError`` with one line for any other name)."""
    match = _NAME_RE.fullmatch(name)
    if match is None:
        raise InputError(f"object {name!r}: a generated primitive is named {NAME_PREFIX}<N>, N a non-negative integer")
    return int(match.group(1))


# --- files -----------------------------------------------------------------------------------------
def primitives_dir() -> Path:
    """``<object cache>/primitives/``, where generated primitives are built."""
    return build_dir() / BUILD_SUBDIR


def build(spec: PrimitiveSpec, root: Path | None = None, force: bool = False) -> tuple[ObjectAsset, bool]:
    """Build (or reuse) ``<root>/<name>-<hash12>/`` (default root :func:`primitives_dir`) for
    ``spec``; returns (asset, built).

    Raises:
        InputError: the folder cannot be written.
    """
    root = root or primitives_dir()
    key = spec.content_hash()
    target = root / f"{spec.name}-{key[:HASH_CHARS]}"
    if not force and (hit := read_cached(target, key)) is not None:
        return hit, False
    geo = shape(spec)
    props = mass_properties(geo.visual, spec.mass_kg / geo.visual.volume)
    pieces = () if isinstance(geo.collision, Geometry) else geo.collision
    asset = ObjectAsset(
        name=spec.name,
        source="primitive",
        urdf_path=target / f"{spec.name}.urdf",
        mass_kg=spec.mass_kg,
        inertia_kg_m2=props.inertia_kg_m2,
        rest_height_m=geo.rest_height_m if geo.rest_height_m is not None else spec.height_m / 2,
        radius_m=float(np.hypot(*np.asarray(geo.profile.exterior.coords).T).max()),
        thickness_m=spec.height_m,
        profile=geo.profile,
        n_collision_pieces=max(len(pieces), 1),
        content_hash=key,
    )
    # Round kinds roll when lying, and a standing can or bottle knocked over lies: all of them get it.
    rolling = ROUND_ROLLING_FRICTION if spec.kind in ROUND_KINDS else DEFAULT_ROLLING_FRICTION
    contact = Contact(spec.lateral_friction, rolling, DEFAULT_SPINNING_FRICTION, DEFAULT_RESTITUTION)
    collision = geo.collision if isinstance(geo.collision, Geometry) else mesh_geometry(COLLISION_FILE)
    files = {VISUAL_FILE: obj_text((geo.visual,), (spec.name,))}
    if pieces:
        files[COLLISION_FILE] = obj_text(pieces)
    files[asset.urdf_path.name] = link_urdf_text(
        spec.name, mesh_geometry(VISUAL_FILE), collision, spec.mass_kg, props.inertia_kg_m2, spec.rgba, contact
    )
    install_build(asset, target, files, replace=force)
    prune_builds(spec.name, root, keep=target)
    return asset, True


def fitted_scale(seed: int, scale: float, height_max_m: float | None) -> float:
    """``scale``, or less where the primitive of ``seed`` would stand taller than ``height_max_m``
    (None: no cap): then the largest multiple of :data:`SCALE_STEP` that keeps it within, at least
    :data:`SCALE_MIN`. A small arm's cell sets the cap to what it can lift top-down."""
    if height_max_m is None:
        return float(scale)
    height = generate(seed).height_m
    if height * scale <= height_max_m:
        return float(scale)
    fitted = math.floor(height_max_m / height / SCALE_STEP + 1e-9) * SCALE_STEP  # 1e-9: 0.37 / 0.01 is 36.999...
    return round(max(SCALE_MIN, fitted), 6)


def get(seed: int, root: Path | None = None, scale: float = 1.0) -> ObjectAsset:
    """The built asset of ``primitive_<seed>`` (scaled by ``scale``), building it if its cache is missing or stale."""
    return build(generate(seed, scale), root)[0]
