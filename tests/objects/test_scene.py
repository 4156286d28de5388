"""Several objects on the table (scattered, packed, pile) and the bin beside it."""

from __future__ import annotations

import math
from itertools import combinations

import numpy as np
import pytest
import shapely

from pipeline.errors import ConfigError, InputError
from pipeline.frames import make_T
from pipeline.objects import catalog, centroid_pose, resolve, spawn
from pipeline.objects.bin import Bin, add_bin, bin_outline
from pipeline.objects.placement import Placer, TablePose, footprint_world, table_polygon, view_polygon
from pipeline.objects.scene import draw_assets, spawn_scene
from pipeline.settings import load_settings
from pipeline.sim.world import World

#: Five catalogue objects of different shapes (the scissors' rings, a long spatula, a small key).
FIVE = ("scissors_open", "pliers", "wrench", "spatula", "key")
#: How far a settling object may slide, or sink into another (PyBullet's margins), metres.
DRIFT_M = 0.003
PENETRATION_M = 0.003


def _world(settings, seed: int) -> World:
    return World(settings.scene, np.random.default_rng(seed))


def _rest_pose(world: World, body_id: int) -> TablePose:
    T = centroid_pose(world, body_id)
    return TablePose(float(T[0, 3]), float(T[1, 3]), math.atan2(T[1, 0], T[0, 0]))


def _footprints(world, scene):
    return [footprint_world(o.footprint, _rest_pose(world, o.body_id)) for o in scene.objects]


def _assert_in_view_on_table_apart(world, scene, settings):
    table = table_polygon(settings.scene)
    for o, fp in zip(scene.objects, _footprints(world, scene), strict=True):
        view = view_polygon(world.camera, world.table_top_z + o.height_m)
        assert view.contains(fp), o.asset.name
        assert table.contains(fp), o.asset.name
        assert not fp.intersects(bin_outline(settings.clear)), o.asset.name
    for a, b in combinations(scene.objects, 2):
        gaps = world.closest_distances(a.body_id, b.body_id, 0.05)
        assert gaps.size == 0 or gaps.min() > -PENETRATION_M, (a.asset.name, b.asset.name, gaps.min())


def _scene(settings, assets, names, layout, seed, **clear):
    world = _world(settings, seed)
    c = settings.clear.model_copy(update=clear)
    add_bin(world, c)
    return world, spawn_scene(world, [assets[n] for n in names], layout, settings.objects, c)


def test_scattered_objects_lie_apart_in_view_and_reproducibly(assets, settings):
    world, scene = _scene(settings, assets, FIVE, "scattered", 3)
    try:
        assert scene.layout == "scattered" and [o.asset.name for o in scene.objects] == list(FIVE)
        _assert_in_view_on_table_apart(world, scene, settings)
        placed = [footprint_world(o.footprint, o.pose) for o in scene.objects]
        for a, b in combinations(placed, 2):
            assert shapely.distance(a, b) >= settings.clear.scatter_gap_m
        for a, b in combinations(_footprints(world, scene), 2):
            assert shapely.distance(a, b) >= settings.clear.scatter_gap_m - 2 * DRIFT_M
        first = [o.pose for o in scene.objects]
    finally:
        world.close()
    world, again = _scene(settings, assets, FIVE, "scattered", 3)
    try:
        assert [o.pose for o in again.objects] == first
    finally:
        world.close()
    world, other = _scene(settings, assets, FIVE, "scattered", 4)
    try:
        assert [o.pose for o in other.objects] != first
    finally:
        world.close()


def test_packed_objects_touch_or_nearly_without_overlap(assets, settings):
    gap = settings.clear.pack_gap_m
    world, scene = _scene(settings, assets, FIVE, "packed", 5)
    try:
        placed = [footprint_world(o.footprint, o.pose) for o in scene.objects]
        for i, fp in enumerate(placed[1:], start=1):
            assert min(shapely.distance(fp, p) for p in placed[:i]) <= gap
        for a, b in combinations(placed, 2):
            assert not a.intersects(b)
        _assert_in_view_on_table_apart(world, scene, settings)
        rest = _footprints(world, scene)
        for i, fp in enumerate(rest):
            assert min(shapely.distance(fp, p) for j, p in enumerate(rest) if j != i) <= gap + DRIFT_M
        first = [o.pose for o in scene.objects]
    finally:
        world.close()
    world, again = _scene(settings, assets, FIVE, "packed", 5)
    try:
        assert [o.pose for o in again.objects] == first
    finally:
        world.close()


def _assert_pile(world, scene, settings):
    c = settings.clear
    xy = np.array([[o.pose.x_m, o.pose.y_m] for o in scene.objects])
    centre = xy.mean(axis=0)
    assert np.linalg.norm(xy - centre, axis=1).max() <= 2 * c.pile_radius_m
    table = table_polygon(settings.scene)
    view = view_polygon(world.camera, world.table_top_z)
    for o in scene.objects:
        T = centroid_pose(world, o.body_id)
        assert world.slower_than(o.body_id, 10 * settings.scene.sleep_speed_m_s, 10 * settings.scene.sleep_spin_rad_s)
        assert table.contains(shapely.Point(T[0, 3], T[1, 3])) and view.contains(shapely.Point(T[0, 3], T[1, 3]))
        assert T[2, 3] > world.table_top_z
    for a, b in combinations(scene.objects, 2):
        gaps = world.closest_distances(a.body_id, b.body_id, 0.05)
        assert gaps.size == 0 or gaps.min() > -PENETRATION_M
    tops = [centroid_pose(world, o.body_id)[2, 3] - world.table_top_z - o.rest_height_m for o in scene.objects]
    assert max(tops) > 0.002  # something lies on something


def test_a_pile_of_catalogue_objects(assets, settings):
    world, scene = _scene(settings, assets, FIVE, "pile", 11)
    try:
        _assert_pile(world, scene, settings)
        first = [o.pose for o in scene.objects]
    finally:
        world.close()
    world, again = _scene(settings, assets, FIVE, "pile", 11)
    try:
        assert [o.pose for o in again.objects] == first
    finally:
        world.close()


def test_a_pile_of_primitives(build_root, settings):
    refs = draw_assets(5, "primitives", settings, np.random.default_rng(2))
    prims = {r: resolve(r, settings.objects, build_root=build_root) for r in refs}
    world, scene = _scene(settings, prims, refs, "pile", 12)
    try:
        _assert_pile(world, scene, settings)
    finally:
        world.close()


@pytest.mark.parametrize(("layout", "copies"), [("scattered", 2), ("packed", 6)])
def test_too_many_objects_is_one_line_of_input_error_and_leaves_nothing(assets, settings, layout, copies):
    world = _world(settings, 0)
    try:
        before = world.bullet.getNumBodies()
        big = ["spatula", "wrench", "scissors_open", "pliers", "screwdriver"] * copies
        clear = settings.clear.model_copy(update={"tries_per_object": 200, "scene_restarts": 1, "scatter_gap_m": 0.08})
        with pytest.raises(InputError) as exc:
            spawn_scene(world, [assets[n] for n in big], layout, settings.objects, clear)
        msg = str(exc.value)
        assert "\n" not in msg and msg.startswith(f"cannot place {len(big)} objects")
        assert world.bullet.getNumBodies() == before
    finally:
        world.close()


def test_unknown_layout_is_refused(assets, settings):
    world = _world(settings, 0)
    try:
        with pytest.raises(InputError, match="layout 'heap'"):
            spawn_scene(world, [assets["key"]], "heap", settings.objects, settings.clear)
    finally:
        world.close()


def test_the_bin_is_out_of_view_in_reach_and_holds_a_dropped_box(assets, settings):
    c = settings.clear
    world = _world(settings, 0)
    try:
        bin_ = add_bin(world, c)
        assert isinstance(bin_, Bin) and len(bin_.body_ids) == 5
        outline = bin_outline(c)
        assert not outline.intersects(view_polygon(world.camera, world.table_top_z))
        assert table_polygon(settings.scene).contains(outline)
        (cx, cy), (sx, sy) = bin_.centre_xy_m, bin_.inner_size_m
        assert math.hypot(abs(cx) + sx / 2, abs(cy) + sy / 2) <= settings.objects.reach_max_m
        # The camera sees none of it.
        seg = world.capture().seg
        assert not np.isin(seg, bin_.body_ids).any()
        half = 0.02
        z = world.table_top_z + c.bin_wall_height_m + 0.05
        inside = world.add_box([half] * 3, _T(cx, cy, z), mass=0.1)
        on_table = world.add_box([half] * 3, _T(0.5, 0.0, world.table_top_z + half + 0.001), mass=0.1)
        world.step(world.steps_for(1.0))
        rest = settings.task.rest_speed_m_s
        assert bin_.contains(world, inside, rest)
        assert not bin_.contains(world, on_table, rest)
        assert world.aabb(inside)[0][2] > world.table_top_z  # on the floor, not through it
    finally:
        world.close()


def _T(x, y, z):
    return make_T(t=[x, y, z])


def test_a_bin_in_the_view_or_off_the_table_is_refused(settings):
    world = _world(settings, 0)
    try:
        with pytest.raises(InputError, match="camera's view"):
            add_bin(world, settings.clear.model_copy(update={"bin_centre_xy_m": (0.45, -0.25)}))
        with pytest.raises(InputError, match="on the table"):
            add_bin(world, settings.clear.model_copy(update={"bin_centre_xy_m": (0.45, -0.45)}))
        with pytest.raises(InputError, match="robot base"):
            add_bin(world, settings.clear.model_copy(update={"bin_centre_xy_m": (0.75, -0.4)}))
    finally:
        world.close()


def test_draw_assets_is_seeded_and_distinct(settings):
    a = draw_assets(5, "catalog", settings, np.random.default_rng(1))
    assert a == draw_assets(5, "catalog", settings, np.random.default_rng(1))
    assert len(set(a)) == 5 and set(a) <= set(catalog.names())
    excl = settings.model_copy(update={"clear": settings.clear.model_copy(update={"catalog_exclude": ("key",)})})
    assert "key" not in draw_assets(len(catalog.names()) - 1, "catalog", excl, np.random.default_rng(1))
    p = draw_assets(10, "primitives", settings, np.random.default_rng(1))
    lo, hi = settings.clear.primitive_seed_range
    assert len(set(p)) == 10 and all(lo <= int(r.split("_")[1]) < hi for r in p)
    with pytest.raises(InputError, match="--count"):
        draw_assets(len(catalog.names()) + 1, "catalog", settings, np.random.default_rng(1))
    with pytest.raises(InputError, match="--from"):
        draw_assets(2, "shelf", settings, np.random.default_rng(1))


def test_a_single_spawn_draws_as_before(assets, settings):
    """``spawn`` still takes its pose from Placer.sample's draws: x, y over the view's bounds, then yaw."""
    world = _world(settings, 9)
    try:
        obj = spawn(world, assets["pliers"], settings.objects)
        rng = np.random.default_rng(9)
        view = view_polygon(world.camera, world.table_top_z + obj.height_m)
        x0, y0, x1, y1 = view.bounds
        first = TablePose(float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)), float(rng.uniform(0, 2 * math.pi)))
        # The first acceptable draw of the same generator is the spawned pose.
        placer = Placer(obj.footprint, world.table_top_z + obj.height_m, world.camera, settings.scene, settings.objects)
        while True:
            if placer.why_not(first) is None:
                break
            first = TablePose(
                float(rng.uniform(x0, x1)), float(rng.uniform(y0, y1)), float(rng.uniform(0, 2 * math.pi))
            )
        assert obj.pose == first
    finally:
        world.close()


@pytest.mark.parametrize(
    ("override", "needle"),
    [
        ("clear.layout=heap", "clear.layout"),
        ("clear.count=11", "clear.count"),
        ("clear.count=1", "clear.count"),
        ("clear.source=shelf", "clear.source"),
        ("clear.primitive_seed_range=[5,7]", "primitive_seed_range"),
        ("clear.bin_wall_height_m=0.004", "bin_wall_height_m"),
    ],
)
def test_bad_clear_settings_are_one_line_config_errors(override, needle):
    with pytest.raises(ConfigError) as exc:
        load_settings(overrides=[override])
    assert needle in str(exc.value) and "\n" not in str(exc.value)


def _cylinder_urdf(path, radius_m: float, length_m: float, mass_kg: float, neck=None) -> str:
    """A plain URDF cylinder along its z (no rolling friction), with an optional neck ``(radius,
    length)`` on top: a can or a bottle as a user would write it."""
    neck_xml = ""
    if neck is not None:
        r, h = neck
        neck_xml = (
            f'<collision><origin xyz="0 0 {length_m / 2 + h / 2}"/>'
            f'<geometry><cylinder radius="{r}" length="{h}"/></geometry></collision>'
        )
    i = mass_kg * (3 * radius_m**2 + length_m**2) / 12
    path.write_text(
        f"""<robot name="{path.stem}"><link name="base">
<inertial><mass value="{mass_kg}"/><inertia ixx="{i}" iyy="{i}" izz="{mass_kg * radius_m**2 / 2}" ixy="0" ixz="0" iyz="0"/></inertial>
<collision><geometry><cylinder radius="{radius_m}" length="{length_m}"/></geometry></collision>{neck_xml}
</link></robot>"""
    )
    return str(path)


def test_the_bin_check_counts_what_rests_inside_however_tall(settings, tmp_path):
    """A standing can taller than the walls and a lying bottle are in the bin; a plank bridging the
    walls (its centre over the inner area, its lowest point on the wall tops), a box on the table
    and a box still falling into the bin are not."""
    c, rest = settings.clear, settings.task.rest_speed_m_s
    world = _world(settings, 0)
    try:
        bin_ = add_bin(world, c)
        (cx, cy), sy = bin_.centre_xy_m, bin_.inner_size_m[1]
        floor = bin_.floor_z_m
        can_path = _cylinder_urdf(tmp_path / "can.urdf", 0.033, 0.083, 0.35)
        can = world.load_urdf(can_path, make_T(t=[cx - 0.08, cy, floor + 0.0415 + 0.001]), inertia_from_file=True)
        bottle_path = _cylinder_urdf(tmp_path / "bottle.urdf", 0.03, 0.16, 0.5, neck=(0.012, 0.05))
        lying = make_T(np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]), [cx + 0.03, cy, floor + 0.031])
        bottle = world.load_urdf(bottle_path, lying, inertia_from_file=True)
        wall_top = world.table_top_z + c.bin_wall_height_m
        plank = world.add_box([0.02, sy / 2 + 0.03, 0.004], make_T(t=[cx + 0.11, cy, wall_top + 0.0045]), mass=0.05)
        on_table = world.add_box([0.02] * 3, make_T(t=[0.5, 0.0, world.table_top_z + 0.021]), mass=0.1)
        world.step(world.steps_for(1.5))
        assert world.aabb(can)[1][2] - world.table_top_z > c.bin_wall_height_m  # taller than the walls
        assert bin_.contains(world, can, rest)
        assert bin_.contains(world, bottle, rest)
        assert world.aabb(plank)[0][2] > wall_top - 0.005  # it rests on the walls ...
        assert not bin_.contains(world, plank, rest)  # ... so it is not in the bin
        assert not bin_.contains(world, on_table, rest)
        falling = world.add_box([0.02] * 3, make_T(t=[cx, cy, wall_top - 0.022]), mass=0.1)
        world.step(8)  # over the inner area and below the wall top, but still falling
        assert not bin_.contains(world, falling, rest)
        world.step(world.steps_for(1.0))
        assert bin_.contains(world, falling, rest)
    finally:
        world.close()
