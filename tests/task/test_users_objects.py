"""Objects as users bring them, end to end: a box the colour of the table, a plain-URDF cylinder."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.settings import load_settings
from pipeline.task.cycle import run_cycle

pytestmark = pytest.mark.slow


def plain_box(folder, rgba="1 1 1 1", size=(0.1, 0.03, 0.02), mass=0.042):
    path = folder / "white_box.urdf"
    x, y, z = size
    path.write_text(f"""<robot name="white_box"><link name="box">
  <contact><lateral_friction value="0.8"/></contact>
  <inertial><mass value="{mass}"/><inertia ixx="{mass * (y * y + z * z) / 12}" ixy="0" ixz="0"
    iyy="{mass * (x * x + z * z) / 12}" iyz="0" izz="{mass * (x * x + y * y) / 12}"/></inertial>
  <visual><geometry><box size="{x} {y} {z}"/></geometry><material name="w"><color rgba="{rgba}"/></material></visual>
  <collision><geometry><box size="{x} {y} {z}"/></geometry></collision>
</link></robot>""")
    return str(path)


@pytest.mark.parametrize("sensor", ["ideal", "d435"])
def test_a_white_box_on_the_white_table_is_seen_whole_by_depth_and_placed(tmp_path, sensor):
    # The colour image shows only its shaded edge; the detector's work image comes from the depth
    # mask, so the grasp closes across the whole 30 mm section (not a 1-pixel line) and the hand
    # touches nothing but the pads.
    settings = load_settings(None, [f"scene.camera.sensor={sensor}"])
    r = run_cycle(settings, plain_box(tmp_path), seed=25010)
    assert r.success, r.failure_reason
    scene = r.attempts[0].scene
    camera = r.frame.camera
    area_m2 = scene.mask.sum() * camera.metres_per_pixel(camera.T_world_cam[2, 3] - scene.table_z) ** 2
    assert area_m2 == pytest.approx(0.1 * 0.03, rel=0.2)
    assert r.grasp.opening_m > 0.03 and r.score.unwanted_contacts == []
    assert r.score.place_error_mm < 10.0


def plain_cylinder(folder, name, radius, length, density, rgba="0.3 0.3 0.35 1"):
    mass = density * np.pi * radius**2 * length
    ia, it = mass * radius**2 / 2, mass * (3 * radius**2 + length**2) / 12
    path = folder / f"{name}.urdf"
    path.write_text(f"""<robot name="{name}"><link name="c">
  <contact><lateral_friction value="0.6"/></contact>
  <inertial><mass value="{mass}"/><inertia ixx="{ia}" ixy="0" ixz="0" iyy="{it}" iyz="0" izz="{it}"/></inertial>
  <visual><origin rpy="0 1.5708 0"/><geometry><cylinder radius="{radius}" length="{length}"/></geometry>
    <material name="m"><color rgba="{rgba}"/></material></visual>
  <collision><origin rpy="0 1.5708 0"/><geometry><cylinder radius="{radius}" length="{length}"/></geometry></collision>
</link></robot>""")
    return str(path)


@pytest.mark.parametrize("name, radius, length, density", [("rod", 0.0055, 0.13, 7800.0), ("roll", 0.019, 0.09, 350.0)])
def test_a_lying_cylinder_from_a_plain_urdf_is_placed_and_comes_to_rest(tmp_path, name, radius, length, density):
    settings = load_settings()
    r = run_cycle(settings, plain_cylinder(tmp_path, name, radius, length, density), seed=25011)
    assert r.success, r.failure_reason
    assert r.score.at_rest and r.score.place_error_mm < 10.0


def standing_can(folder, radius=0.026, height=0.18, mass=0.015):
    ia, it = mass * radius**2 / 2, mass * (3 * radius**2 + height**2) / 12
    path = folder / "tall_can.urdf"
    path.write_text(f"""<robot name="tall_can"><link name="c">
  <contact><lateral_friction value="0.8"/></contact>
  <inertial><mass value="{mass}"/><inertia ixx="{it}" ixy="0" ixz="0" iyy="{it}" iyz="0" izz="{ia}"/></inertial>
  <visual><geometry><cylinder radius="{radius}" length="{height}"/></geometry>
    <material name="m"><color rgba="0.3 0.6 0.9 1"/></material></visual>
  <collision><geometry><cylinder radius="{radius}" length="{height}"/></geometry></collision>
</link></robot>""")
    return str(path)


@pytest.mark.parametrize("seed", [25012, 25013])
def test_a_tall_light_can_turned_in_the_hand_does_not_swing_out_of_line(tmp_path, seed):
    # Held by its top 2 cm, 15 g, 18 cm tall: once the hand has turned it to the place yaw, Bullet's
    # cached pad contacts keep their old normals and would tilt it 10 degrees in the transport (16-18
    # mm off at the place). The executor finds them afresh (motion.contact_refresh_deg).
    r = run_cycle(load_settings(), standing_can(tmp_path), seed=seed)
    assert r.success, r.failure_reason
    assert r.score.slip_mm < 3.0 and r.score.place_error_mm < 5.0
