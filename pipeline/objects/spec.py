"""The declarative object spec: a 2-D profile made of shapely primitives, extruded to a rigid plate.

A spec is read from ``objects/specs/<name>.yaml`` and validated here; :mod:`.profiles` turns its
parts into a shapely polygon, :mod:`.mesh` extrudes it, :mod:`.urdf` writes the URDF.

Frames and units
    Profile coordinates are metres in the *spec frame*: the tool lies in the x-y plane, seen from
    above (z up); x usually runs along the tool. The origin may be anywhere convenient (e.g. the
    pivot); the builder later moves the origin to the centre of mass (the *object frame* ``obj``).
    Angles are degrees in the file (keys ``*_deg``) and radians inside.

Parts
    Every part has ``op: add`` (default, union) or ``op: cut`` (difference, applied after all adds,
    e.g. a slot or a hole). Kinds:

    * ``disc``: ``center_m``, ``radius_m`` (a pivot boss, a round head).
    * ``ring``: ``center_m``, ``radii_m`` [rx, ry] of the outer ellipse, ``wall_m``, ``angle_deg``
      (a finger hole with its rim; the hole is the inner ellipse).
    * ``taper``: ``start_m``, ``end_m``, ``start_width_m``, ``end_width_m``, ``round_ends`` (a bar,
      a tapered blade or handle; equal widths make a rectangle).
    * ``arc``: ``center_m``, ``radius_m``, ``start_deg``, ``end_deg``, ``start_width_m``,
      ``end_width_m`` (a curved blade or handle along a circular arc, tapering).
    * ``ellipse``: ``center_m``, ``radii_m``, ``angle_deg`` (a spoon bowl).
    * ``polygon``: ``points_m`` [[x, y], ...] (anything else; must not self-intersect).
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from ..errors import InputError
from ..settings import parse_yaml, read_text_file, yaml_problem

MAX_EXTENT_M = 1.0
"""Every coordinate, radius and width of a spec within this many metres of the spec's origin: a
hand-held object; far larger numbers only overflow the geometry (a 1e308 centre)."""

MAX_ARC_SPAN_DEG = 360.0
"""An arc turns at most once round its centre (its samples grow with the span)."""


def _within_extent(v: float) -> float:
    if abs(v) > MAX_EXTENT_M:
        raise ValueError(f"must be within {MAX_EXTENT_M:g} m of the spec's origin")
    return v


Length = Annotated[float, AfterValidator(_within_extent)]
Vec2 = tuple[Length, Length]


def _positive_radii(v: Vec2) -> Vec2:
    if min(v) <= 0:
        raise ValueError("radii must be positive")
    return v


Radii = Annotated[Vec2, AfterValidator(_positive_radii)]

#: Builder version: bump when a change to profiles/mesh/urdf code changes the generated files.
BUILDER_VERSION = "5"

#: Default contact coefficients of an object (dimensionless) unless its spec says otherwise.
#: Rolling friction is 0: Bullet combines it as ``roll_a * lateral_b + roll_b * lateral_a``, so an
#: object's own share hardly changes a Panda finger contact, while on the table it puts a
#: rolling-friction row into every resting piece's manifold, which keeps the solver of a resting
#: plate running all ``scene.solver_iterations`` and makes each step much slower.
DEFAULT_LATERAL_FRICTION = 0.8
DEFAULT_ROLLING_FRICTION = 0.0
DEFAULT_SPINNING_FRICTION = 0.001
DEFAULT_RESTITUTION = 0.0

#: Plausible range of extrusion thickness and density for a hand tool. The lower bound leaves a
#: 0.5 mm collision core inside PyBullet's 1 mm mesh margin on both faces (see :mod:`.mesh`).
MIN_THICKNESS_M = 0.0025
MAX_THICKNESS_M = 0.1
MAX_DENSITY_KG_M3 = 25000.0


class _Model(BaseModel):
    """Frozen, unknown keys refused, every number finite (NaN and infinity refused)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class _Part(_Model):
    op: Literal["add", "cut"] = "add"


class Disc(_Part):
    kind: Literal["disc"]
    center_m: Vec2
    radius_m: Length = Field(gt=0)


class Ring(_Part):
    kind: Literal["ring"]
    center_m: Vec2
    radii_m: Radii
    wall_m: Length = Field(gt=0)
    angle_deg: float = 0.0


class Ellipse(_Part):
    kind: Literal["ellipse"]
    center_m: Vec2
    radii_m: Radii
    angle_deg: float = 0.0


class Taper(_Part):
    kind: Literal["taper"]
    start_m: Vec2
    end_m: Vec2
    start_width_m: Length = Field(ge=0)
    end_width_m: Length = Field(ge=0)
    round_ends: bool = False


class Arc(_Part):
    kind: Literal["arc"]
    center_m: Vec2
    radius_m: Length = Field(gt=0)
    start_deg: float
    end_deg: float
    start_width_m: Length = Field(ge=0)
    end_width_m: Length = Field(ge=0)

    @model_validator(mode="after")
    def _span(self) -> Arc:
        if abs(self.end_deg - self.start_deg) > MAX_ARC_SPAN_DEG:
            raise ValueError(f"end_deg - start_deg: an arc spans at most {MAX_ARC_SPAN_DEG:g} deg")
        return self


class PolygonPart(_Part):
    kind: Literal["polygon"]
    points_m: tuple[Vec2, ...] = Field(min_length=3)


Part = Annotated[Disc | Ring | Ellipse | Taper | Arc | PolygonPart, Field(discriminator="kind")]


class ObjectSpec(_Model):
    """One registered object: profile parts, extrusion and material.

    Attributes:
        name: registry name (lowercase, ``[a-z0-9_]``), equal to the file's stem.
        description: one line, what the object is.
        parts: profile primitives in the spec frame, metres.
        thickness_m: extrusion thickness along z, metres.
        density_kg_m3: uniform density, kg/m^3.
        color_rgba: visual colour, each in [0, 1].
        lateral_friction, rolling_friction, spinning_friction, restitution: PyBullet contact values.
    """

    name: str = Field(pattern=r"^[a-z][a-z0-9_]*$")
    description: str = ""
    parts: tuple[Part, ...] = Field(min_length=1)
    thickness_m: float
    density_kg_m3: float = Field(gt=0, le=MAX_DENSITY_KG_M3)
    color_rgba: tuple[float, float, float, float] = (0.5, 0.5, 0.5, 1.0)
    lateral_friction: float = Field(DEFAULT_LATERAL_FRICTION, ge=0)
    rolling_friction: float = Field(DEFAULT_ROLLING_FRICTION, ge=0)
    spinning_friction: float = Field(DEFAULT_SPINNING_FRICTION, ge=0)
    restitution: float = Field(DEFAULT_RESTITUTION, ge=0, le=1)

    @field_validator("thickness_m")
    @classmethod
    def _thickness(cls, v: float) -> float:
        if not MIN_THICKNESS_M <= v <= MAX_THICKNESS_M:
            raise ValueError(f"must be between {MIN_THICKNESS_M} and {MAX_THICKNESS_M} m")
        return v

    @field_validator("color_rgba")
    @classmethod
    def _color(cls, v: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
        if not all(0.0 <= c <= 1.0 for c in v):
            raise ValueError("each component must be in [0, 1]")
        return v

    def content_hash(self) -> str:
        """Hex SHA-256 of the canonical spec and the builder version: the cache key."""
        payload = json.dumps({"builder": BUILDER_VERSION, "spec": self.model_dump(mode="json")}, sort_keys=True)
        return hashlib.sha256(payload.encode()).hexdigest()


def _format(err: ValidationError) -> str:
    first = err.errors()[0]
    loc = ".".join(str(p) for p in first["loc"])
    msg = first["msg"].removeprefix("Value error, ")
    if first["type"] == "extra_forbidden":
        msg = "unknown key"
    value = first.get("input")
    shown = f" = {value!r}" if isinstance(value, (int, float, str)) and first["type"] != "extra_forbidden" else ""
    return f"{loc}{shown}: {msg}"


def parse_spec(data: object, source: str) -> ObjectSpec:
    """Validate a mapping into an :class:`ObjectSpec` (``InputError`` with one line on failure)."""
    if not isinstance(data, dict):
        raise InputError(f"object spec {source}: must be a mapping")
    try:
        return ObjectSpec.model_validate(data)
    except ValidationError as err:
        raise InputError(f"object spec {source}: {_format(err)}") from None


def load_spec(path: Path) -> ObjectSpec:
    """Read and validate one spec YAML file; its ``name`` must equal the file's stem."""
    text = read_text_file(path, "object spec", InputError)
    try:
        data = parse_yaml(text)
    except yaml.YAMLError as exc:
        raise InputError(f"object spec {path} {yaml_problem(exc)}") from None
    spec = parse_spec(data, str(path))
    if spec.name != path.stem:
        raise InputError(f"object spec {path}: name {spec.name!r} differs from the file name {path.stem!r}")
    return spec
