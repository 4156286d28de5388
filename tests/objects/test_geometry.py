"""Specs, profiles, the convex decomposition, meshes, mass properties and the cache."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
import yaml
from shapely.geometry import Point, Polygon

from pipeline.errors import InputError
from pipeline.objects import PAPER_OBJECTS, catalog
from pipeline.objects.cache import build, build_dir
from pipeline.objects.checks.geometry import check_decomposition_exact, check_grip, check_mass, check_meshes
from pipeline.objects.decompose import convex_pieces
from pipeline.objects.mesh import BULLET_MESH_MARGIN_M, extrude, mass_properties
from pipeline.objects.profiles import build_profile, ring
from pipeline.objects.spec import parse_spec

OPENING_M = 0.08  # the Panda's opening, for the size sanity tests below


def _spec(**over):
    data = {
        "name": "plate",
        "thickness_m": 0.004,
        "density_kg_m3": 2700.0,
        "parts": [{"kind": "polygon", "points_m": [[0, 0], [0.06, 0], [0.06, 0.02], [0, 0.02]]}],
    }
    data.update(over)
    return parse_spec(data, "test")


def test_registry_holds_the_papers_five_and_seven_more():
    names = catalog.names()
    assert set(PAPER_OBJECTS) <= set(names)
    assert len(set(names) - set(PAPER_OBJECTS)) >= 7


@pytest.mark.parametrize("name", catalog.names())
def test_each_object_is_sized_like_a_hand_tool(name, assets, hand, settings):
    a = assets[name]
    x0, y0, x1, y1 = a.profile.bounds
    length = max(x1 - x0, y1 - y0)
    assert 0.04 <= length <= 0.30, f"{name} is {length * 1000:.0f} mm long"
    assert 0.002 <= a.mass_kg <= 0.5
    # At least one finger-wide section narrower than the opening, with the real Panda pad width.
    (grip,) = check_grip(a, hand.opening_m, hand.pad_width_m, settings.objects)
    assert grip.passed and grip.value < OPENING_M


@pytest.mark.parametrize("name", catalog.names())
def test_each_object_builds_with_sound_files_and_mass(name, assets, settings):
    a = assets[name]
    items = (
        check_meshes(a, settings.objects)
        + check_mass(a, settings.objects, catalog.spec(name))
        + check_decomposition_exact(a)
    )
    assert {i.name for i in items} >= {
        "watertight",
        "convex_pieces",
        "volume",
        "tiling",
        "collision_iou",
        "mass",
        "mass_density",
        "inertia",
        "urdf_inertial",
        "profile_tiling",
    }
    failed = [f"{i.name}: {i.detail}" for i in items if not i.passed]
    assert not failed


def test_scissors_rings_are_holes_a_panda_finger_fits(assets, hand):
    for name in ("scissors_open", "scissors_closed", "scissors_curved"):
        a = assets[name]
        assert a.n_holes == 2
        # The largest inscribed circle is a lower bound; the rings are elliptical and larger along one axis.
        assert np.all(a.hole_clearance_m * 2 > hand.pad_thickness_m), name


def test_decomposition_tiles_a_ring_exactly_with_convex_pieces():
    r = ring((0.0, 0.0), (0.018, 0.014), 0.0035)
    pieces = convex_pieces(r)
    assert len(pieces) > 4  # a ring cannot be one convex piece
    assert all(abs(p.convex_hull.area - p.area) < 1e-15 for p in pieces)
    assert math.isclose(sum(p.area for p in pieces), r.area, rel_tol=1e-12)
    assert shapely.union_all(pieces).symmetric_difference(r).area < 1e-12
    assert not any(p.intersects(Point(0, 0).buffer(0.005)) for p in pieces)  # the hole stays empty


def test_decomposition_of_random_star_polygons_is_exact():
    rng = np.random.default_rng(3)
    for _ in range(20):
        n = int(rng.integers(5, 30))
        a = np.sort(rng.uniform(0, 2 * np.pi, n))
        rad = rng.uniform(0.3, 1.0, n)
        poly = Polygon(np.column_stack([rad * np.cos(a), rad * np.sin(a)]))
        if not poly.is_valid:
            continue
        pieces = convex_pieces(poly)
        assert all(abs(p.convex_hull.area - p.area) < 1e-12 for p in pieces)
        assert math.isclose(sum(p.area for p in pieces), poly.area, rel_tol=1e-9)
        assert len(pieces) <= n - 2


def test_plate_inertia_matches_the_textbook_formula():
    a, b, t, rho = 0.06, 0.02, 0.004, 2700.0
    profile = build_profile(_spec())
    meshes = extrude(profile, t)
    props = mass_properties(meshes.visual, rho)
    m = rho * a * b * t
    assert math.isclose(props.mass_kg, m, rel_tol=1e-9)
    assert np.allclose(props.com_m, 0.0, atol=1e-12)  # object frame = centre of mass
    expected = np.diag([m * (b**2 + t**2) / 12, m * (a**2 + t**2) / 12, m * (a**2 + b**2) / 12])
    assert np.allclose(props.inertia_kg_m2, expected, rtol=1e-9, atol=1e-15)


def test_collision_core_is_the_profile_shrunk_by_the_margin():
    profile = build_profile(_spec())
    meshes = extrude(profile, 0.004)
    z = np.concatenate([p.vertices[:, 2] for p in meshes.pieces])
    assert np.isclose(z.max(), 0.002 - BULLET_MESH_MARGIN_M) and np.isclose(z.min(), -0.002 + BULLET_MESH_MARGIN_M)
    assert math.isclose(meshes.core.area, (0.06 - 0.002) * (0.02 - 0.002), rel_tol=1e-9)


@pytest.mark.parametrize(
    "over, message",
    [
        (
            {"parts": [{"kind": "polygon", "points_m": [[0, 0], [0.05, 0.05], [0.05, 0], [0, 0.05]]}]},
            "self-intersection",
        ),
        ({"thickness_m": 0.0}, "thickness_m = 0.0"),
        ({"density_kg_m3": -1.0}, "density_kg_m3"),
        (
            {
                "parts": [
                    {"kind": "disc", "center_m": [0, 0], "radius_m": 0.01},
                    {"kind": "disc", "center_m": [0.1, 0], "radius_m": 0.01},
                ]
            },
            "not one connected piece",
        ),
        ({"parts": [{"kind": "ring", "center_m": [0, 0], "radii_m": [0.01, 0.01], "wall_m": 0.02}]}, "leaves no hole"),
        ({"parts": [{"kind": "blob"}]}, "parts.0"),
        ({"colour": [1, 0, 0, 1]}, "unknown key"),
    ],
)
def test_bad_specs_fail_with_one_line(over, message):
    with pytest.raises(InputError) as exc:
        build_profile(_spec(**over))
    text = str(exc.value)
    assert message in text and "\n" not in text


def test_cache_reuses_rebuilds_on_change_and_prunes(tmp_path):
    spec = _spec()
    first, built = build(spec, tmp_path)
    assert built and first.urdf_path.is_file()
    again, built = build(spec, tmp_path)
    assert not built and again.content_hash == first.content_hash
    thicker = _spec(thickness_m=0.005)
    assert thicker.content_hash() != spec.content_hash()
    changed, built = build(thicker, tmp_path)
    assert built and changed.mass_kg > first.mass_kg
    assert not build_dir(spec, tmp_path).exists()  # the stale build is gone
    assert [p.name for p in tmp_path.iterdir()] == [build_dir(thicker, tmp_path).name]


def test_builder_version_is_part_of_the_cache_key(monkeypatch):
    from pipeline.objects import spec as spec_module

    before = _spec().content_hash()
    monkeypatch.setattr(spec_module, "BUILDER_VERSION", spec_module.BUILDER_VERSION + "-next")
    assert _spec().content_hash() != before


def test_building_every_object_is_fast(tmp_path):
    import time

    t0 = time.perf_counter()
    for name in catalog.names():
        build(catalog.spec(name), tmp_path)
    assert time.perf_counter() - t0 < 10.0


def test_spec_files_are_plain_yaml_named_after_their_object():
    for path in catalog.specs_dir().glob("*.yaml"):
        data = yaml.safe_load(path.read_text())
        assert data["name"] == path.stem


def test_coarse_hole_contains_the_hole_within_the_tolerance_with_fewer_edges():
    from pipeline.objects.mesh import coarse_hole

    r = ring((0.0, 0.0), (0.018, 0.014), 0.0035, math.radians(25))
    hole = Polygon(r.interiors[0].coords)
    counts = []
    for tol in (0.0002, 0.0005, 0.001):
        coarse = coarse_hole(hole, tol)
        assert coarse.is_valid and coarse.convex_hull.area - coarse.area < 1e-15
        assert coarse.buffer(1e-9).contains(hole)  # holes only grow
        assert coarse.hausdorff_distance(hole) <= tol + 1e-9
        counts.append(len(coarse.exterior.coords) - 1)
    # 32 edges; coarser with a larger tolerance (a regular 8-gon around a circle is 8 % out).
    assert 32 >= counts[0] > counts[1] > counts[2] >= 8, counts
    # A non-convex hole is left as it is.
    notch = Polygon([(0, 0), (0.02, 0), (0.02, 0.02), (0.01, 0.005), (0, 0.02)])
    assert coarse_hole(notch, 0.001).equals(notch)


@pytest.mark.parametrize("name", ["scissors_open", "scissors_closed", "scissors_curved", "pliers", "key", "l_bracket"])
def test_collision_outline_is_coarser_only_at_holes_and_keeps_them_open(name, assets):
    from pipeline.objects.mesh import COLLISION_AREA_LOSS_MAX, COLLISION_HOLE_TOLERANCE_M, collision_outline

    profile = build_profile(catalog.spec(name))
    outline = collision_outline(profile.polygon)
    assert outline.is_valid and len(outline.interiors) == len(profile.polygon.interiors)
    assert outline.exterior.equals(profile.polygon.exterior)
    assert profile.polygon.buffer(1e-9).contains(outline)  # material only removed, at holes
    loss = profile.polygon.area - outline.area
    assert 0 < loss <= COLLISION_AREA_LOSS_MAX * profile.polygon.area
    assert outline.hausdorff_distance(profile.polygon) <= COLLISION_HOLE_TOLERANCE_M + 1e-9
    fine = sum(len(r.coords) - 1 for r in profile.polygon.interiors)
    assert sum(len(r.coords) - 1 for r in outline.interiors) < fine
    # The asset's mass is still that of the true (fine) profile, and its collision has fewer pieces.
    a = assets[name]
    assert math.isclose(
        a.mass_kg, catalog.spec(name).density_kg_m3 * profile.area_m2 * catalog.spec(name).thickness_m, rel_tol=1e-6
    )
    assert a.n_collision_pieces < len(convex_pieces(profile.polygon))


def test_scissors_collision_has_a_few_dozen_pieces(assets):
    # 69-72 with the fine holes and merging in edge order; the coarse holes and largest-merge-first
    # merging bring them to about one piece per collision-hole vertex plus the blades.
    for name in ("scissors_open", "scissors_closed"):
        assert assets[name].n_collision_pieces <= 30, name
    assert assets["scissors_curved"].n_collision_pieces <= 58  # thin 2.5 mm rims keep finer holes
