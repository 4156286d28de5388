"""Round objects a user brings (objects/examples): found by their URDF, and they stop rolling."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.objects import resolve, spawn
from pipeline.objects.placement import TablePose
from pipeline.objects.spawn import centroid_pose
from pipeline.objects.urdf import rolls_freely
from pipeline.resources import data_root
from pipeline.settings import load_settings
from pipeline.sim.world import World

EXAMPLES = data_root() / "objects" / "examples"
ROUND = ("rod_12mm", "roll_36mm", "bottle_lying")


@pytest.mark.parametrize("name", ROUND)
def test_the_examples_are_plain_round_urdfs(name):
    assert rolls_freely(EXAMPLES / f"{name}.urdf")


def test_a_file_that_gives_rolling_friction_or_has_only_boxes_is_left_alone(tmp_path):
    rolling = tmp_path / "rolling.urdf"
    text = (EXAMPLES / "rod_12mm.urdf").read_text()
    rolling.write_text(text.replace("</link>", '<contact><rolling_friction value="0.002"/></contact></link>'))
    assert not rolls_freely(rolling)
    boxy = tmp_path / "box.urdf"
    boxy.write_text(text.replace('<cylinder radius="0.006" length="0.15"/>', '<box size="0.15 0.012 0.012"/>'))
    assert not rolls_freely(boxy)
    meshy = tmp_path / "mesh.urdf"
    meshy.write_text(text.replace('<cylinder radius="0.006" length="0.15"/>', '<mesh filename="fruit.obj"/>'))
    assert rolls_freely(meshy)  # its hull may be as round as a fruit
    broken = tmp_path / "broken.urdf"
    broken.write_text("<robot")
    assert not rolls_freely(broken)


@pytest.mark.slow
def test_a_nudged_user_rod_stops_rolling():
    """In Bullet a faceted <cylinder> with no rolling friction on a table with none gains speed
    once it rolls (nudged at 1 cm/s it rolled 12 cm in 2 s); loaded by the cell it stops."""
    settings = load_settings()
    world = World(settings.scene, np.random.default_rng(0))
    try:
        asset = resolve(str(EXAMPLES / "rod_12mm.urdf"), settings.objects)
        obj = spawn(world, asset, settings.objects, TablePose(0.5, 0.0, 0.0))
        world.step(world.steps_for(1.0))
        start = centroid_pose(world, obj.body_id)[:3, 3]
        world.bullet.resetBaseVelocity(obj.body_id, [0.0, 0.05, 0.0], [-0.05 / 0.006, 0.0, 0.0])
        world.step(world.steps_for(2.0))
        moved = np.linalg.norm(centroid_pose(world, obj.body_id)[:2, 3] - start[:2])
        assert moved < 0.02
        assert world.slower_than(obj.body_id, 0.002, 0.05)
    finally:
        world.close()
