"""The seeded primitive generator: determinism, the brief's ranges, colours, files, physics, names, CLI."""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from pipeline.cli import main
from pipeline.errors import InputError
from pipeline.objects import centroid_pose, primitive_names, primitives, resolve, spawn
from pipeline.objects.asset import ObjectAsset
from pipeline.objects.cache import COLLISION_FILE, META_FILE
from pipeline.objects.checks import verify
from pipeline.objects.mesh import BULLET_MESH_MARGIN_M, read_obj_groups
from pipeline.objects.primitive_shapes import CAP_CLEARANCE_M
from pipeline.objects.primitives import CHOICES, build, colour_class, generate

SEEDS = range(200)
MM = 1e-3
#: The brief's limits, restated here (not read from the module) so that retuning the generator
#: cannot loosen the test.
SECTION_MM, LENGTH_MM, HEIGHT_MM = (8, 60), (30, 180), (3, 60)
MASS_G, DENSITY_KG_M3, FRICTION = (20, 800), (150, 8000), (0.6, 1.0)
PLATE_THICKNESS_MM, ARM_WIDTH_MM, ARM_LENGTH_MM = (3, 20), (8, 40), (30, 120)
STANDING_ASPECT_MAX = 1.5
#: Household families (issue 19's brief): up to 160 mm tall and 800 g at a container's density,
#: every section within the Panda's 80 mm opening.
HOUSEHOLD = ("bottle", "can", "carton", "tub")
HH_SECTION_MM, HH_HEIGHT_MM, HH_MASS_G, HH_DENSITY_KG_M3 = (35, 70), (40, 160), (20, 800), (150, 1100)
REVOLVED = ("bottle", "tub")
REST_TOL_M = DRIFT_MAX_M = 0.002
SETTLE_S = 0.5
EPS = 1e-12


def _within(value: float, lo_hi: tuple[float, float], scale: float = 1.0) -> bool:
    return lo_hi[0] * scale - EPS <= value <= lo_hi[1] * scale + EPS


def _first_seed(kind: str, pose: str) -> int:
    return next(s for s in SEEDS if (generate(s).kind, generate(s).pose) == (kind, pose))


@pytest.fixture(scope="module")
def specs():
    return [generate(s) for s in SEEDS]


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """One built primitive of each kind and pose, in a private folder."""
    root = tmp_path_factory.mktemp("primitives")
    return {choice: build(generate(_first_seed(*choice)), root)[0] for choice in CHOICES}


def test_same_seed_same_spec_and_hash_different_seeds_differ(specs):
    assert generate(17) == generate(17) and generate(17).content_hash() == generate(17).content_hash()
    assert generate(0) == specs[0] and generate(0).seed == 0  # seed 0 is a seed, not "no seed"
    assert len({s.content_hash() for s in specs}) == len(specs)
    assert len({s.dimensions_m for s in specs}) == len(specs)
    assert generate(np.int64(5)) == generate(5)
    with pytest.raises(ValueError):
        generate(-1)
    with pytest.raises(TypeError):
        generate(2.5)


def test_every_kind_and_pose_occurs(specs):
    assert {(s.kind, s.pose) for s in specs} == set(CHOICES)


def test_the_household_seeds_respect_their_ranges(specs):
    household = [s for s in specs if s.kind in HOUSEHOLD]
    assert len(household) >= 60  # six families of thirteen
    for s in household:
        d = dict(s.dimensions_m)
        assert _within(s.section_m, HH_SECTION_MM, MM) and _within(s.length_m, (35, 160), MM), s
        assert _within(
            s.height_m if s.pose == "standing" else s.section_m,
            HH_HEIGHT_MM if s.pose == "standing" else HH_SECTION_MM,
            MM,
        ), s
        assert _within(s.mass_kg, HH_MASS_G, 1e-3) and _within(s.density_kg_m3, HH_DENSITY_KG_M3), s
        if s.kind == "bottle":
            assert (
                d["neck_diameter_m"] < d["diameter_m"] and d["neck_length_m"] + d["shoulder_length_m"] < d["length_m"]
            )
        if s.kind == "tub":
            assert d["bottom_diameter_m"] < d["rim_diameter_m"]
        if s.kind == "carton":
            assert d["size_z_m"] > max(d["size_x_m"], d["size_y_m"])  # standing, taller than wide


def test_all_200_seeds_respect_the_ranges(specs):
    for s in specs:
        if s.kind in HOUSEHOLD:
            continue  # their own ranges, above
        d = dict(s.dimensions_m)
        assert _within(s.section_m, SECTION_MM, MM), s
        assert _within(s.height_m, HEIGHT_MM, MM), s
        if s.pose == "lying":
            assert _within(s.length_m, LENGTH_MM, MM), s
        else:
            assert _within(s.length_m, SECTION_MM, MM), s
        assert s.section_m <= s.length_m + EPS
        assert _within(s.mass_kg, MASS_G, 1e-3), s
        assert _within(s.mass_kg / s.volume_m3, DENSITY_KG_M3), s
        assert _within(s.lateral_friction, FRICTION), s
        assert all(0.0 <= c <= 1.0 for c in s.rgba) and s.rgba[3] == 1.0
        if s.kind in ("l_plate", "t_plate"):
            assert _within(d["thickness_m"], PLATE_THICKNESS_MM, MM)
            assert all(_within(d[k], ARM_WIDTH_MM, MM) for k in ("arm1_width_m", "arm2_width_m"))
            assert all(_within(d[k], ARM_LENGTH_MM, MM) for k in ("arm1_length_m", "arm2_length_m"))
        if s.kind == "box":
            x, y, z = d["size_x_m"], d["size_y_m"], d["size_z_m"]
            if s.pose == "lying":  # on its largest face
                assert z <= min(x, y) + EPS
            else:  # on its smallest face, stable
                assert max(x, y) <= z + EPS and z <= STANDING_ASPECT_MAX * min(x, y) + EPS
        if (s.kind, s.pose) == ("cylinder", "standing"):
            assert d["length_m"] <= STANDING_ASPECT_MAX * d["diameter_m"] + EPS


def test_the_volume_is_the_ideal_shapes(specs):
    cap = next(s for s in specs if s.kind == "capsule")
    r, length = cap.dim("diameter_m") / 2, cap.dim("length_m")
    assert math.isclose(cap.volume_m3, math.pi * r * r * (length - 2 * r) + 4 / 3 * math.pi * r**3)
    box = next(s for s in specs if s.kind == "box")
    assert math.isclose(box.volume_m3, math.prod(v for _, v in box.dimensions_m))


def test_the_colours_include_the_hard_cases(specs):
    rgb = [s.rgba[:3] for s in specs]
    white = [c for c in rgb if c == (1.0, 1.0, 1.0)]
    grey = [c for c in rgb if c[0] == c[1] == c[2] and 0.75 <= c[0] <= 0.85]
    black = [c for c in rgb if c[0] == c[1] == c[2] and 0.02 <= c[0] <= 0.08]
    coloured = [c for c in rgb if not c[0] == c[1] == c[2]]
    for share in (white, grey, black):
        assert 15 <= len(share) <= 55  # about 1 in 6 of 200
    assert len(white) + len(grey) + len(black) + len(coloured) == len(specs)
    assert {colour_class(s.rgba) for s in specs} == {"white", "light grey", "black", "saturated", "muted"}


def test_built_assets_carry_frame_sizes_and_mass(built):
    for (kind, _pose), a in built.items():
        s = generate(int(a.name.removeprefix("primitive_")))
        assert a.source == "primitive" and a.name == s.name and a.urdf_path.is_file()
        assert a.thickness_m == pytest.approx(s.height_m)
        if kind in REVOLVED and _pose == "standing":  # the centre of mass is not at mid-height
            assert 0.3 * s.height_m < a.rest_height_m < 0.7 * s.height_m
        else:
            assert a.rest_height_m == pytest.approx(s.height_m / 2)
        assert a.mass_kg == pytest.approx(s.mass_kg)
        assert np.all(np.linalg.eigvalsh(a.inertia_kg_m2) > 0)
        c = a.profile.centroid
        if kind in REVOLVED and _pose == "lying":  # the neck's side: the footprint centroid is off the COM
            assert abs(c.y) < 1e-9 and 0.0 < abs(c.x) < s.length_m / 4
        else:
            assert abs(c.x) < 1e-9 and abs(c.y) < 1e-9  # profile centred on the COM
        minx, miny, maxx, maxy = a.profile.bounds
        assert max(maxx - minx, maxy - miny) == pytest.approx(s.length_m, rel=1e-6)
        if kind not in ("l_plate", "t_plate"):  # a plate's section is an arm's width
            assert min(maxx - minx, maxy - miny) == pytest.approx(s.section_m, rel=1e-6)
        assert a.radius_m == pytest.approx(np.hypot(*np.asarray(a.profile.exterior.coords).T).max())
        back = ObjectAsset.read_meta(a.urdf_path.parent / META_FILE)
        assert back.source == "primitive" and back.profile.equals_exact(a.profile, 1e-12)


def test_footprints_are_a_rectangle_a_circle_and_a_stadium(built):
    box = built[("box", "lying")]
    s = generate(int(box.name.removeprefix("primitive_")))
    assert box.profile.area == pytest.approx(s.dim("size_x_m") * s.dim("size_y_m"))
    cyl = built[("cylinder", "standing")]
    r = generate(int(cyl.name.removeprefix("primitive_"))).dim("diameter_m") / 2
    assert cyl.profile.area == pytest.approx(math.pi * r * r, rel=0.01)
    cap = built[("capsule", "lying")]
    s = generate(int(cap.name.removeprefix("primitive_")))
    r, length = s.dim("diameter_m") / 2, s.dim("length_m")
    assert cap.profile.area == pytest.approx((length - 2 * r) * 2 * r + math.pi * r * r, rel=0.01)


def test_a_box_inertia_is_the_closed_form_and_its_collision_a_urdf_box(built):
    a = built[("box", "lying")]
    s = generate(int(a.name.removeprefix("primitive_")))
    x, y, z = (s.dim(k) for k in ("size_x_m", "size_y_m", "size_z_m"))
    expected = s.mass_kg / 12 * np.diag([y * y + z * z, x * x + z * z, x * x + y * y])
    assert np.allclose(a.inertia_kg_m2, expected, rtol=1e-9, atol=1e-15)
    size = ET.parse(a.urdf_path).getroot().find("link/collision/geometry/box").get("size")
    assert np.allclose([float(v) for v in size.split()], [x, y, z])


def test_round_collision_hulls_padded_by_the_margin_are_the_shape(built):
    for choice in (("cylinder", "lying"), ("cylinder", "standing"), ("capsule", "lying")):
        a = built[choice]
        s = generate(int(a.name.removeprefix("primitive_")))
        pieces = read_obj_groups((a.urdf_path.parent / COLLISION_FILE).read_text())
        lo = np.min([p.bounds[0] for p in pieces], axis=0) - BULLET_MESH_MARGIN_M
        hi = np.max([p.bounds[1] for p in pieces], axis=0) + BULLET_MESH_MARGIN_M
        assert all(p.is_convex for p in pieces)
        assert lo[2] == pytest.approx(-s.height_m / 2, abs=1e-9) and hi[2] == pytest.approx(s.height_m / 2, abs=1e-9)
        axis = 2 if s.pose == "standing" else 0
        assert hi[axis] - lo[axis] == pytest.approx(
            s.dim("length_m"), abs=2 * CAP_CLEARANCE_M + 1e-9
        )  # caps hang clear


@pytest.mark.parametrize("choice", CHOICES, ids=lambda c: f"{c[1]}_{c[0]}")
def test_spawned_primitives_settle_at_their_rest_height(choice, built, settings, world):
    a = built[choice]
    obj = spawn(world, a, settings.objects)  # random pose from world.rng
    try:
        T0 = centroid_pose(world, obj.body_id)
        world.step(world.steps_for(SETTLE_S))
        T = centroid_pose(world, obj.body_id)
        v, w = (np.linalg.norm(x) for x in world.bullet.getBaseVelocity(obj.body_id))
        assert abs(T[2, 3] - world.table_top_z - a.rest_height_m) < REST_TOL_M
        assert np.hypot(*(T[:2, 3] - T0[:2, 3])) < DRIFT_MAX_M
        assert v + w * a.radius_m < settings.objects.check_rest_speed_max_m_s  # at rest
        assert T[2, 2] > math.cos(math.radians(1.0))  # still lying as generated
    finally:
        world.remove_body(obj.body_id)


def test_objects_check_passes_for_each_kind(built, settings, world, hand):
    for a in built.values():
        report = verify(a, None, settings, world, hand)
        assert report.passed, (a.name, report.failures)
        assert {"settle", "drift", "bounce", "mass", "inertia", "grip_section"} <= {i.name for i in report.items}


def test_resolve_builds_a_primitive_on_demand_and_refuses_a_bad_name(tmp_path, settings):
    a = resolve("primitive_3", settings.objects, build_root=tmp_path)
    assert a.name == "primitive_3" and a.source == "primitive"
    assert a.urdf_path.parent.parent == tmp_path / primitives.BUILD_SUBDIR
    assert a.urdf_path.parent.name == f"primitive_3-{generate(3).content_hash()[:12]}"
    again, fresh = build(generate(3), tmp_path / primitives.BUILD_SUBDIR)
    assert not fresh and again.content_hash == a.content_hash
    for bad in ("primitive_x", "primitive_-1", "primitive_"):
        with pytest.raises(InputError) as err:
            resolve(bad, settings.objects, build_root=tmp_path)
        assert "\n" not in str(err.value) and "primitive_<N>" in str(err.value)


def test_primitive_names():
    assert primitive_names(3) == ["primitive_0", "primitive_1", "primitive_2"]
    assert primitive_names(2, first_seed=10) == ["primitive_10", "primitive_11"]
    assert primitive_names(0) == []
    with pytest.raises(ValueError):
        primitive_names(-1)


def _run(capsys, *argv):
    code = main(["objects", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_generate_json_is_one_object_and_the_table_has_a_row_each(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("PICKDEMO_CACHE_DIR", str(tmp_path))
    code, out, _ = _run(capsys, "generate", "--count", "3", "--seed", "4", "--json")
    data = json.loads(out)
    assert code == 0 and [o["name"] for o in data["objects"]] == ["primitive_4", "primitive_5", "primitive_6"]
    assert data["objects"][0] | {"urdf": None, "hash": None, "rebuilt": None} == generate(4).to_json() | {
        "urdf": None,
        "hash": None,
        "rebuilt": None,
    }
    assert all(o["rebuilt"] for o in data["objects"]) and len(list((tmp_path / "primitives").iterdir())) == 3
    code, out, _ = _run(capsys, "generate", "--count", "2")
    lines = out.strip().splitlines()
    assert code == 0 and len(lines) == 3 and lines[1].startswith("primitive_0") and "mass g" in lines[0]


@pytest.mark.parametrize("argv", [("--count", "0"), ("--count", "-2"), ("--seed", "-1"), ("pliers",)])
def test_generate_bad_input_exits_2_with_one_line(capsys, argv):
    code, out, err = _run(capsys, "generate", *argv)
    lines = [ln for ln in err.splitlines() if ln.startswith("pickdemo objects: error:")]
    assert code == 2 and out == "" and len(lines) == 1 and "Traceback" not in err


def test_a_scaled_primitive_is_the_same_draw_at_another_size_under_its_own_name():
    from pipeline.objects.primitives import generate

    full, half = generate(123), generate(123, 0.5)
    assert half.name == "primitive_123_x0.5" and full.name == "primitive_123"
    assert (half.kind, half.pose, half.rgba) == (full.kind, full.pose, full.rgba)
    for (key, a), (_, b) in zip(full.dimensions_m, half.dimensions_m, strict=True):
        assert b == pytest.approx(a / 2), key
    assert half.mass_kg == pytest.approx(full.mass_kg / 8)  # the same density
    assert half.content_hash() != full.content_hash()
    assert generate(123, 1.0).content_hash() == full.content_hash()  # as drawn: the key it always had


def test_a_height_cap_scales_down_only_the_primitives_taller_than_it():
    from pipeline.objects.primitives import SCALE_MIN, fitted_scale, generate

    heights = {seed: generate(seed).height_m for seed in range(40)}
    tall = max(heights, key=heights.get)
    low = min(heights, key=heights.get)
    assert fitted_scale(tall, 0.5, None) == 0.5  # no cap: the scale as given
    assert fitted_scale(low, 0.5, 0.05) == 0.5  # short enough already
    cap = heights[tall] * 0.37  # 15.8 cm tall: a 5.8 cm cap
    s = fitted_scale(tall, 0.5, cap)
    assert s == pytest.approx(0.37) and heights[tall] * s <= cap + 1e-12  # the largest 0.01 step under it
    assert generate(tall, s).name == f"primitive_{tall}_x0.37"
    assert fitted_scale(tall, 0.5, 1e-4) == SCALE_MIN  # never below the scale's own floor


def test_a_plate_keeps_a_collision_core_at_any_scale():
    # At half scale (the SO-101's cell) a 3 mm plate would be 1.5 mm: no core inside Bullet's 1 mm
    # margin on either face, and building it raised. Its thickness stays at the range's least.
    from pipeline.objects.primitive_draws import PLATE_THICKNESS_RANGE_M
    from pipeline.objects.primitives import SCALE_MIN, generate

    plates = [s for s in range(300) if generate(s).kind in ("l_plate", "t_plate")][:20]
    assert plates
    for seed in plates:
        for scale in (SCALE_MIN, 0.5, 1.0):
            spec = generate(seed, scale)
            assert spec.dim("thickness_m") >= PLATE_THICKNESS_RANGE_M[0]
            assert spec.dim("arm1_width_m") == generate(seed).dim("arm1_width_m") * scale
