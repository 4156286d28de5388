"""``pickdemo objects check``: verify each object's files, geometry and mass properties.

The geometric checks read the *generated files* back (not the in-memory meshes), so they test what
PyBullet will load. The physical checks (settling, rays through holes, a finger through each
finger-sized hole, the rendered mask) are in :mod:`.physics`. Each check is a
:class:`CheckItem`; an :class:`ObjectReport` passes when all of its items pass.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
import trimesh
from shapely.geometry import MultiPoint, Polygon

from ...settings import ObjectsSettings
from ..asset import ObjectAsset
from ..cache import COLLISION_FILE, VISUAL_FILE
from ..decompose import convex_pieces
from ..mesh import BULLET_MESH_MARGIN_M, COLLISION_TOLERANCE_M, read_obj_groups
from ..profiles import QUAD_SEGS
from ..sections import graspable
from ..spec import ObjectSpec

#: Relative tolerance of identities that hold exactly up to rounding (volumes, masses, inertia).
REL_TOL = 1e-6
#: Rounding allowance of the ``holes_open`` check, metres.
HOLE_SLACK_M = 1e-6


@dataclass(frozen=True)
class CheckItem:
    """One verified property.

    Attributes:
        name: short key (``watertight``, ``mass``, ``settle``, ...).
        passed: whether it holds.
        value: the measured number (unit in ``detail``), or None.
        detail: one line for humans.
    """

    name: str
    passed: bool
    value: float | None = None
    detail: str = ""

    def to_json(self) -> dict[str, Any]:
        return {"name": self.name, "passed": self.passed, "value": self.value, "detail": self.detail}


@dataclass(frozen=True)
class ObjectReport:
    """All checks of one object."""

    name: str
    items: tuple[CheckItem, ...]
    summary: dict[str, Any] = field(default_factory=dict)

    @property
    def passed(self) -> bool:
        return all(i.passed for i in self.items)

    def item(self, name: str) -> CheckItem | None:
        return next((i for i in self.items if i.name == name), None)

    @property
    def failures(self) -> list[str]:
        return [f"{i.name}: {i.detail}" for i in self.items if not i.passed]

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "passed": self.passed,
            "summary": self.summary,
            "checks": [i.to_json() for i in self.items],
        }


def _iou(a, b) -> float:
    union = a.union(b).area
    return float(a.intersection(b).area / union) if union > 0 else 0.0


def check_meshes(asset: ObjectAsset, settings: ObjectsSettings) -> list[CheckItem]:
    """Watertight visual mesh; convex, watertight collision pieces that tile the core exactly; the
    effective collision outline (core grown by the margin) close to the profile and its holes open.

    The outline's IoU with the profile (at least ``check_collision_iou_min``) is below 1 by the
    rounded convex corners, the core's simplification and the coarser holes (see :mod:`..mesh`).
    """
    folder = asset.urdf_path.parent
    visual = trimesh.load(folder / VISUAL_FILE, force="mesh", process=False)
    assert isinstance(visual, trimesh.Trimesh)
    pieces = read_obj_groups((folder / COLLISION_FILE).read_text())
    bad = [k for k, p in enumerate(pieces) if not (p.is_watertight and p.is_convex and p.volume > 0)]
    items = [
        CheckItem(
            "watertight",
            bool(visual.is_watertight and visual.is_winding_consistent and visual.volume > 0),
            float(visual.volume),
            f"visual mesh volume {visual.volume * 1e6:.3f} cm^3",
        ),
        CheckItem(
            "convex_pieces",
            not bad and len(pieces) == asset.n_collision_pieces,
            float(len(pieces)),
            f"{len(pieces)} convex watertight pieces" if not bad else f"pieces {bad[:5]} not convex/watertight",
        ),
    ]
    if asset.profile is not None and asset.thickness_m is not None:
        t = asset.thickness_m
        expected = asset.profile.area * t
        items.append(
            CheckItem(
                "volume",
                abs(visual.volume - expected) <= REL_TOL * expected,
                float(visual.volume),
                f"extrusion {visual.volume * 1e6:.4f} vs area x thickness {expected * 1e6:.4f} cm^3",
            )
        )
        core_t = t - 2 * BULLET_MESH_MARGIN_M
        slabs = [_footprint(p) for p in pieces]
        tiled = sum(s.area for s in slabs) * core_t
        union = shapely.union_all(slabs)
        overlap = sum(s.area for s in slabs) - union.area
        vol = sum(p.volume for p in pieces)
        items.append(
            CheckItem(
                "tiling",
                abs(vol - tiled) <= REL_TOL * tiled and overlap <= REL_TOL * union.area,
                float(overlap),
                f"pieces overlap by {overlap * 1e6:.2e} mm^2",
            )
        )
        footprint = union.buffer(BULLET_MESH_MARGIN_M, quad_segs=QUAD_SEGS)
        iou = _iou(footprint, asset.profile)
        iou_min = settings.check_collision_iou_min
        items.append(
            CheckItem(
                "collision_iou", iou >= iou_min, iou, f"collision outline vs profile IoU {iou:.4f} (min {iou_min:g})"
            )
        )
        if asset.profile.interiors:
            # The collision holes are coarser polygons around the true ones; only the core's own
            # simplification may reach into a hole, by at most COLLISION_TOLERANCE_M.
            deep = [Polygon(r.coords).buffer(-(COLLISION_TOLERANCE_M + HOLE_SLACK_M)) for r in asset.profile.interiors]
            inside = sum(footprint.intersection(d).area for d in deep if not d.is_empty)
            items.append(
                CheckItem(
                    "holes_open",
                    inside <= 0.0,
                    float(inside),
                    f"collision reaches {inside * 1e6:.3f} mm^2 deeper than "
                    f"{COLLISION_TOLERANCE_M * 1000:g} mm into the {len(deep)} holes",
                )
            )
    return items


def _footprint(piece: trimesh.Trimesh) -> Polygon:
    """Top view of a convex prism: the convex hull of its vertices' x-y."""
    return MultiPoint(piece.vertices[:, :2]).convex_hull


def check_mass(asset: ObjectAsset, settings: ObjectsSettings, spec: ObjectSpec | None) -> list[CheckItem]:
    """Mass in range and equal to density x volume; inertia symmetric, positive, physical, and as in the URDF."""
    if asset.mass_kg is None or asset.inertia_kg_m2 is None:
        return []
    lo, hi = settings.check_mass_range_kg
    m, I = asset.mass_kg, asset.inertia_kg_m2
    items = [CheckItem("mass", lo <= m <= hi, m, f"{m * 1000:.1f} g (allowed {lo * 1000:g}-{hi * 1000:g} g)")]
    if spec is not None and asset.profile is not None:
        expected = spec.density_kg_m3 * asset.profile.area * spec.thickness_m
        items.append(
            CheckItem(
                "mass_density",
                abs(m - expected) <= REL_TOL * expected,
                m,
                f"{m * 1000:.3f} g vs density x volume {expected * 1000:.3f} g",
            )
        )
    eig = np.linalg.eigvalsh(I)
    triangle = eig[0] + eig[1] >= eig[2] * (1 - REL_TOL)
    ok = bool(np.allclose(I, I.T) and eig[0] > 0 and triangle)
    detail = f"principal moments {', '.join(f'{e:.3e}' for e in eig)} kg m^2"
    if asset.thickness_m is not None:
        # A plate of thickness t: Ixx + Iyy - Izz = 2 * integral of z^2 dm = m t^2 / 6, exactly.
        plate = I[0, 0] + I[1, 1] - I[2, 2]
        expected = m * asset.thickness_m**2 / 6
        ok = ok and abs(plate - expected) <= REL_TOL * max(expected, I[2, 2] * REL_TOL)
        detail += f"; Ixx+Iyy-Izz = {plate:.3e} vs m t^2/6 = {expected:.3e}"
    items.append(CheckItem("inertia", ok, float(eig[2]), detail))
    items.append(_check_urdf_inertial(asset))
    return items


def _check_urdf_inertial(asset: ObjectAsset) -> CheckItem:
    link = ET.parse(asset.urdf_path).getroot().find("link")
    inertial = link.find("inertial") if link is not None else None
    if inertial is None:
        return CheckItem("urdf_inertial", False, None, "no <inertial> in the URDF")
    mass_el = inertial.find("mass")
    inertia_el = inertial.find("inertia")
    assert mass_el is not None and inertia_el is not None, "<inertial> without <mass> or <inertia>"
    assert asset.mass_kg is not None and asset.inertia_kg_m2 is not None  # check_mass returns early otherwise
    mass = float(mass_el.attrib["value"])
    i = inertia_el.attrib
    I = np.array(
        [[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]], dtype=float
    )
    ok = math.isclose(mass, asset.mass_kg, rel_tol=REL_TOL) and np.allclose(
        I, asset.inertia_kg_m2, rtol=REL_TOL, atol=1e-15
    )
    return CheckItem(
        "urdf_inertial",
        bool(ok),
        mass,
        "URDF mass and inertia match the mesh" if ok else "URDF inertial differs from the mesh",
    )


def check_grip(
    asset: ObjectAsset, opening_m: float, finger_width_m: float, settings: ObjectsSettings
) -> list[CheckItem]:
    """At least one finger-wide section of the profile is narrower than the gripper's opening
    (sections sampled as ``check_section_*`` say)."""
    if asset.profile is None:
        return []
    ok = graspable(
        asset.profile,
        opening_m,
        finger_width_m,
        settings.check_section_step_deg,
        settings.check_section_stride_m,
        settings.check_section_pad_fill,
    )
    narrowest = min((s.width_m for s in ok), default=float("nan"))
    return [
        CheckItem(
            "grip_section",
            bool(ok),
            narrowest,
            f"{len(ok)} sections fit the {opening_m * 1000:.1f} mm opening, narrowest {narrowest * 1000:.1f} mm"
            if ok
            else f"no {finger_width_m * 1000:.1f} mm wide section is narrower than {opening_m * 1000:.1f} mm",
        )
    ]


def check_decomposition_exact(asset: ObjectAsset) -> list[CheckItem]:
    """The 2-D decomposition of the profile itself tiles it exactly (what the renderer check uses)."""
    if asset.profile is None:
        return []
    pieces = convex_pieces(asset.profile)
    total = sum(p.area for p in pieces)
    ok = abs(total - asset.profile.area) <= REL_TOL * asset.profile.area
    return [
        CheckItem(
            "profile_tiling",
            ok,
            float(len(pieces)),
            f"{len(pieces)} convex pieces, area error {abs(total - asset.profile.area):.2e} m^2",
        )
    ]
