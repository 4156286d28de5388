"""Several objects in one view: regions, candidates given to the object they squeeze, and a grasp
per object whose tips stay off the neighbours (the paper's step 8 on the whole-scene mask)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from pipeline.camera import rig_camera
from pipeline.perception.segmentation import SceneMask
from pipeline.robot.description import load_robot_description
from pipeline.robot.gripper import gripper_geometry
from pipeline.settings import load_settings
from pipeline.task.clutter import candidate_labels, grasps_per_object, split_objects

SIZE = 480


@pytest.fixture(scope="module")
def cell():
    settings = load_settings()
    gripper = gripper_geometry(load_robot_description(settings.robot.description))
    return settings, gripper, rig_camera(settings.scene.camera)


def _scene(mask: np.ndarray) -> SceneMask:
    return SceneMask(
        mask=mask.astype(np.uint8),
        height_m=np.where(mask, np.float32(0.005), np.float32(0.0)),
        table_z=0.0,
        table_rgb=None,
        table_spread=0.0,
        n_depth_px=int(mask.sum()),
        n_colour_px=0,
        colour_used=False,
    )


def _bar_and_block() -> tuple[np.ndarray, np.ndarray]:
    """A 200 x 12 px bar across the middle, and a 24 px block 10 px beside its middle: a grasp at
    the bar's centre would bring a jaw down on the block."""
    bar = np.zeros((SIZE, SIZE), dtype=bool)
    bar[234:246, 140:340] = True
    block = np.zeros_like(bar)
    block[256:280, 228:252] = True
    return bar, block


def test_split_objects_labels_each_region_and_drops_specks():
    bar, block = _bar_and_block()
    mask = bar | block
    mask[10, 10] = True  # a speck
    labels, regions = split_objects(_scene(mask), min_px=20)
    assert [r.area_px for r in regions] == [int(bar.sum()), int(block.sum())]
    assert labels[10, 10] == 0
    assert set(np.unique(labels[bar])) == {regions[0].label} and set(np.unique(labels[block])) == {regions[1].label}
    assert np.allclose(regions[0].centroid_uv, [239.5, 239.5])


def test_a_grasp_per_object_keeps_its_jaws_off_the_neighbour(cell):
    settings, gripper, camera = cell
    bar, block = _bar_and_block()
    none = np.zeros((0, 2))
    # The bar alone: the cell's choice grasps it near its centroid, where the block would be.
    alone_scene = _scene(bar)
    alone_labels, alone_regions = split_objects(alone_scene, 20)
    (alone,) = grasps_per_object(alone_scene.gray, alone_labels, alone_regions, gripper, camera, settings, none)
    # Both: each object gets a grasp, and the bar's is one whose section holds the bar only.
    scene = _scene(bar | block)
    labels, regions = split_objects(scene, 20)
    found = {g.region.label: g for g in grasps_per_object(scene.gray, labels, regions, gripper, camera, settings, none)}
    bar_label = regions[0].label
    assert set(found) == {r.label for r in regions}
    mine = found[bar_label].grasp
    assert candidate_labels(mine, labels)[mine.winner] == bar_label
    # The bar-alone grasp, seen in the two-object scene, squeezes the block too (or lands on it) ...
    g = alone.grasp
    assert candidate_labels(g, labels)[g.winner] != bar_label
    # ... and the two-object grasp on the bar moved away from the block along the bar.
    assert abs(mine.u - 239.5) > abs(g.u - 239.5) + 10


def test_touching_objects_are_split_into_regions_when_asked():
    import cv2

    mask = np.zeros((SIZE, SIZE), dtype=np.uint8)
    cv2.circle(mask, (200, 240), 33, 1, -1)
    cv2.circle(mask, (266, 240), 33, 1, -1)
    mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, np.ones((3, 3), np.uint8))
    _, whole = split_objects(_scene(mask), 20)
    labels, parts = split_objects(_scene(mask), 20, touching=(8.0, 0.6))
    assert len(whole) == 1 and len(parts) == 2
    assert {labels[240, 200], labels[240, 266]} == {r.label for r in parts}
    for r in parts:  # each centroid on its own disc
        assert min(np.hypot(*(r.centroid_uv - c)) for c in ((200, 240), (266, 240))) < 1.0


def test_a_section_that_runs_off_the_image_belongs_to_no_object(cell):
    settings, gripper, camera = cell
    none = np.zeros((0, 2))
    found = {}
    for where, cols in (("inside", slice(420, 432)), ("at the edge", slice(SIZE - 12, SIZE))):
        bar = np.zeros((SIZE, SIZE), dtype=bool)
        bar[140:340, cols] = True  # 12 px wide, along v: the jaws close along u
        scene = _scene(bar)
        labels, regions = split_objects(scene, 20)
        found[where] = grasps_per_object(scene.gray, labels, regions, gripper, camera, settings, none)
    # Cut by the image's edge, the bar may be wider than it looks: no section across it is trusted.
    assert len(found["inside"]) == 1 and found["at the edge"] == []


# --- the clearing loop -------------------------------------------------------------------------


def test_pick_order_rules():
    from types import SimpleNamespace as NS

    from pipeline.task.clear import pick_order

    a = NS(cost=3.0, region=NS(top_m=0.01, area_px=500))
    b = NS(cost=1.0, region=NS(top_m=0.002, area_px=900))
    c = NS(cost=2.0, region=NS(top_m=0.03, area_px=100))
    assert pick_order([a, b, c], "cheapest") == [b, c, a]
    assert pick_order([a, b, c], "highest") == [c, a, b]
    assert pick_order([a, b, c], "largest") == [b, a, c]


def test_the_body_a_grasp_is_on_is_the_top_of_a_stack_however_tall():
    from pipeline.frames import make_T
    from pipeline.perception.locate import GraspPose
    from pipeline.sim.world import World
    from pipeline.task.clear import _body_under

    settings = load_settings()
    with World(settings.scene, np.random.default_rng(0)) as world:
        # Three 15 cm boxes stacked: 45 cm, taller than a ray from a fixed height would start.
        ids = [world.add_box([0.03, 0.03, 0.075], make_T(t=[0.5, 0.0, 0.075 + 0.15 * k])) for k in range(3)]
        names = {b: f"box {k}" for k, b in enumerate(ids)}

        def pose_on(top_m):
            return GraspPose(make_T(t=[0.5, 0.0, top_m - 0.02]), 0.06, 0.0, np.array([0.5, 0.0, top_m]), np.zeros(2))

        assert _body_under(world, pose_on(0.45), names) == ids[2]


def test_a_last_look_without_a_grasp_is_no_failed_grasp():
    from pipeline.task.clear_result import NO_GRASP, ClearResult, Pick

    def pick(i, ok, reason=None):
        return Pick(i, "x", ok, reason, 1, None, None, {})

    r = ClearResult(settings=load_settings(), seed=0, layout="pile", objects=["a", "b", "c"])
    r.picks = [pick(1, True), pick(2, False, "object not in the bin"), pick(3, True), pick(4, False, NO_GRASP)]
    assert len(r.grasp_attempts) == 3 and r.grasp_success_rate == pytest.approx(2 / 3)


@pytest.mark.slow
def test_a_short_clear_of_three_objects_and_its_end_conditions():
    from pipeline.task.clear import MAX_ATTEMPTS, TOO_MANY_FAILURES, VIEW_CLEAR, run_clear

    settings = load_settings()
    r = run_clear(settings, ["pliers", "key", "spatula"], seed=3)
    assert r.end_reason == VIEW_CLEAR
    assert sorted(r.cleared) == ["key", "pliers", "spatula"] and r.percent_cleared == 100.0
    assert len(r.picks) >= 3 and r.grasp_success_rate == pytest.approx(3 / len(r.picks))
    assert not r.knocked_off and not r.out_of_view and not r.left_in_view
    # One attempt allowed: the loop stops at the limit with objects left in view.
    once = run_clear(
        settings.model_copy(update={"clear": settings.clear.model_copy(update={"max_attempts": 1})}),
        ["pliers", "key"],
        seed=3,
    )
    assert once.end_reason == MAX_ATTEMPTS and len(once.picks) == 1 and len(once.left_in_view) >= 1
    # A grip too weak to lift anything: two failed picks in a row end the loop.
    weak = settings.model_copy(update={"faults": settings.faults.model_copy(update={"grip_force_scale": 0.001})})
    stuck = run_clear(weak, ["pliers", "key"], seed=3)
    assert stuck.end_reason == TOO_MANY_FAILURES and len(stuck.picks) == weak.clear.max_consecutive_failures
    assert stuck.cleared == []


def test_the_hand_must_clear_a_tall_neighbour_but_not_a_flat_one(cell):
    """The hand's footprint (about 6 x 21 cm on the Panda) around a grasp: a neighbour 6 cm from
    the TCP along the closing axis, rising above the hand's bottom, blocks it, touching or not; the
    same neighbour flat on the table, or the object's own top between the jaws, does not."""
    from pipeline.frames import make_T
    from pipeline.perception.locate import R_WORLD_TCP_DOWN, GraspPose
    from pipeline.task.clutter import hand_clear

    settings, gripper, camera = cell
    centre = np.array([0.5, 0.0])
    pose = GraspPose(
        T_world_tcp=make_T(R_WORLD_TCP_DOWN, [centre[0], centre[1], 0.06]),
        opening_m=0.05,
        yaw_rad=0.0,
        surface_world=np.array([centre[0], centre[1], 0.1]),
        uv=np.zeros(2),
        object_height_m=0.1,
        pad_end_height_m=0.05,
    )
    labels = np.zeros((SIZE, SIZE), np.int32)
    height = np.zeros((SIZE, SIZE), np.float32)
    own = camera.project(np.array([[centre[0], centre[1], 0.0]]))[0].astype(int)
    labels[own[1] - 5 : own[1] + 5, own[0] - 5 : own[0] + 5] = 1
    height[labels == 1] = 0.1
    side = camera.project(np.array([[centre[0], centre[1] + 0.06, 0.0]]))[0].astype(int)  # along the closing axis
    labels[side[1] - 5 : side[1] + 5, side[0] - 5 : side[0] + 5] = 2
    neighbour = labels == 2
    clearance = settings.clear.hand_clearance_m
    hand_bottom = pose.pad_end_height_m + gripper.finger_reach_m

    def scene_with(neighbour_height: float) -> SceneMask:
        h = height.copy()
        h[neighbour] = neighbour_height
        return dataclasses.replace(_scene(labels > 0), height_m=h)

    assert hand_clear(scene_with(0.01), camera, pose, gripper, clearance)
    assert not hand_clear(scene_with(hand_bottom + 0.01), camera, pose, gripper, clearance)
    assert hand_clear(scene_with(hand_bottom - clearance - 0.005), camera, pose, gripper, clearance)
    # Touching (one mask region): the same answer, from the heights alone.
    labels[labels == 2] = 1
    assert not hand_clear(scene_with(hand_bottom + 0.01), camera, pose, gripper, clearance)
    # Turned a quarter (the closing axis along world x), the hand's narrow side faces the neighbour.
    turned = dataclasses.replace(pose, yaw_rad=np.pi / 2)
    assert hand_clear(scene_with(hand_bottom + 0.01), camera, turned, gripper, clearance)


@pytest.mark.slow
def test_a_short_clear_of_three_tall_objects():
    """A standing 158 mm can, a 147 mm bottle and a 137 mm carton (generated household objects,
    all taller than the bin's 4 cm walls) are cleared into the bin, each scored in it."""
    from pipeline.task.clear import VIEW_CLEAR, run_clear

    settings = load_settings()
    tall = ["primitive_4", "primitive_31", "primitive_26"]
    r = run_clear(settings, tall, seed=5)
    assert r.end_reason == VIEW_CLEAR, [(p.target, p.failure_reason) for p in r.picks]
    assert sorted(r.cleared) == sorted(tall) and r.percent_cleared == 100.0
    assert not r.knocked_off and not r.out_of_view and not r.left_in_view
