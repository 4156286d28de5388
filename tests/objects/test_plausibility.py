"""A user's URDF judged for plausible physics, and the copy loaded with its shape's inertia."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from pipeline.objects.plausibility import read_physics, urdf_flags, with_mesh_inertia
from pipeline.objects.source import resolve

BOX = (0.1, 0.03, 0.02)  # m
MASS = 0.05  # kg: 833 kg/m^3


def box_inertia(m: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    return (m * (y * y + z * z) / 12, m * (x * x + z * z) / 12, m * (x * x + y * y) / 12)


def write_urdf(folder, name="part", mass=MASS, inertia=None, contact='<lateral_friction value="0.8"/>', size=BOX):
    ixx, iyy, izz = box_inertia(mass, *size) if inertia is None else inertia
    path = folder / f"{name}.urdf"
    path.write_text(f"""<robot name="{name}"><link name="body">
  <contact>{contact}</contact>
  <inertial><origin xyz="0 0 0"/><mass value="{mass}"/>
    <inertia ixx="{ixx}" ixy="0" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"/></inertial>
  <visual><geometry><box size="{size[0]} {size[1]} {size[2]}"/></geometry></visual>
  <collision><geometry><box size="{size[0]} {size[1]} {size[2]}"/></geometry></collision>
</link></robot>""")
    return path


def names(path, settings):
    return sorted({f.name for f in urdf_flags(path, settings.objects)})


def test_a_plausible_box_raises_no_flag(tmp_path, settings):
    assert names(write_urdf(tmp_path), settings) == []


def test_the_public_collections_placeholder_inertia_is_flagged_with_its_numbers(tmp_path, settings):
    # pybullet_data's random_urdfs: 1, 1, 0 kg m^2 for 0.1 kg, and <inertia_scaling> 3 on top.
    path = write_urdf(
        tmp_path, mass=0.1, inertia=(1, 1, 0), contact='<lateral_friction value="1"/><inertia_scaling value="3"/>'
    )
    flags = urdf_flags(path, settings.objects)
    assert sorted({f.name for f in flags}) == ["gyration", "inertia_zero"]
    zero = next(f for f in flags if f.name == "inertia_zero")
    assert "0, 3, 3 kg m^2" in zero.detail  # scaled as PyBullet takes it
    gyration = next(f for f in flags if f.name == "gyration")
    assert "5.48e+03 mm" in gyration.detail  # sqrt(3 / 0.1) m


def test_moments_that_break_the_triangle_inequality_are_flagged(tmp_path, settings):
    ixx, iyy, _ = box_inertia(MASS, *BOX)
    assert "inertia_triangle" in names(write_urdf(tmp_path, inertia=(ixx, iyy, 3 * (ixx + iyy))), settings)


def test_a_radius_of_gyration_far_from_the_shape_is_flagged_either_way(tmp_path, settings):
    I = np.array(box_inertia(MASS, *BOX))
    ratio = settings.objects.check_gyration_ratio_max
    big = write_urdf(tmp_path, name="big", inertia=tuple(I * (1.1 * ratio) ** 2))
    small = write_urdf(tmp_path, name="small", inertia=tuple(I / (1.1 * ratio) ** 2))
    near = write_urdf(tmp_path, name="near", inertia=tuple(I * (0.9 * ratio) ** 2))
    assert names(big, settings) == names(small, settings) == ["gyration"]
    assert names(near, settings) == []


def test_a_mass_no_material_has_in_that_volume_is_flagged(tmp_path, settings):
    lo, hi = settings.objects.check_density_range_kg_m3
    volume = float(np.prod(BOX))
    heavy = write_urdf(tmp_path, name="heavy", mass=1.2 * hi * volume)
    light = write_urdf(tmp_path, name="light", mass=0.8 * lo * volume)
    assert "density" in names(heavy, settings) and "density" in names(light, settings)
    flag = next(f for f in urdf_flags(heavy, settings.objects) if f.name == "density")
    assert f"{1.2 * hi:.3g} kg/m^3" in flag.detail


@pytest.mark.parametrize(
    "contact, needle",
    [
        ("", "no lateral friction"),
        ('<lateral_friction value="5"/>', "lateral friction 5"),
        ('<lateral_friction value="0.02"/>', "lateral friction 0.02"),
        ('<lateral_friction value="0.8"/><rolling_friction value="0.2"/>', "rolling friction 0.2"),
    ],
)
def test_missing_or_extreme_friction_is_flagged(tmp_path, settings, contact, needle):
    flags = urdf_flags(write_urdf(tmp_path, contact=contact), settings.objects)
    assert [f.name for f in flags] == ["friction"] and needle in flags[0].detail


def test_the_copy_has_the_shapes_inertia_at_the_files_mass_and_the_file_is_left_alone(tmp_path, settings):
    path = write_urdf(
        tmp_path, mass=0.1, inertia=(1, 1, 0), contact='<lateral_friction value="1"/><inertia_scaling value="3"/>'
    )
    before = path.read_text()
    copy = with_mesh_inertia(path, tmp_path / "build")
    assert path.read_text() == before and copy != path
    (link,) = read_physics(copy)
    assert link.mass_kg == pytest.approx(0.1)
    assert np.diag(link.inertia_kg_m2) == pytest.approx(box_inertia(0.1, *BOX), rel=1e-6)
    assert ET.parse(copy).getroot().find(".//inertia_scaling") is None
    assert urdf_flags(copy, settings.objects) == []
    assert with_mesh_inertia(path, tmp_path / "build") == copy  # cached by the file's bytes


def test_resolve_loads_the_copy_with_from_mesh_and_the_file_as_given(tmp_path, settings):
    path = write_urdf(tmp_path, mass=0.1, inertia=(1, 1, 0))
    meshed = resolve(str(path), settings.objects, build_root=tmp_path / "build")
    given = resolve(
        str(path), settings.objects.model_copy(update={"inertia": "as_given"}), build_root=tmp_path / "build"
    )
    assert meshed.inertia == "from_mesh" and meshed.urdf_path != path.resolve()
    assert given.inertia == "as_given" and given.urdf_path == path.resolve()
    assert meshed.physics_flags == given.physics_flags and any("inertia_zero" in f for f in given.physics_flags)


def test_a_mesh_collision_is_measured_with_its_scale(tmp_path, settings):
    import trimesh

    trimesh.creation.box(extents=[10.0, 3.0, 2.0]).export(tmp_path / "part.obj")  # centimetres
    path = tmp_path / "mesh.urdf"
    path.write_text("""<robot name="mesh"><link name="body">
  <contact><lateral_friction value="0.8"/></contact>
  <inertial><mass value="0.05"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="0"/></inertial>
  <collision><geometry><mesh filename="part.obj" scale="0.01 0.01 0.01"/></geometry></collision>
</link></robot>""")
    (link,) = read_physics(path)
    assert link.volume_m3 == pytest.approx(np.prod(BOX), rel=1e-6)
    assert np.diag(link.solid_inertia_kg_m2()) == pytest.approx(box_inertia(0.05, *BOX), rel=1e-6)


def test_objects_check_fails_a_flagged_file_and_names_the_inertia_it_loads(tmp_path, capsys):
    from pipeline.cli import main

    path = write_urdf(tmp_path, mass=0.1, inertia=(1, 1, 0))
    assert main(["objects", "check", str(path), "--json"]) == 1
    out = capsys.readouterr().out
    assert "physics_inertia_zero" in out and "loaded with its collision shape's inertia" in out
    assert main(["objects", "check", str(write_urdf(tmp_path, name="fine")), "--json"]) == 0
    assert "inertia, density and friction plausible" in capsys.readouterr().out


@pytest.mark.slow
def test_a_run_on_a_flagged_file_prints_one_warning_and_reports_the_flags(tmp_path, capsys):
    import json

    from pipeline.cli import main

    path = write_urdf(tmp_path, mass=0.1, inertia=(1, 1, 0))
    code = main(["run", "--object", str(path), "--seed", "25000", "--out", str(tmp_path / "runs")])
    err = capsys.readouterr().err
    warnings = [line for line in err.splitlines() if line.startswith("warning:")]
    assert len(warnings) == 1 and "implausible physics (gyration, inertia_zero)" in warnings[0]
    (report,) = (tmp_path / "runs").glob("*/report.json")
    physics = json.loads(report.read_text())["object_physics"]
    assert physics["inertia"] == "from_mesh" and any("inertia_zero" in f for f in physics["flags"])
    assert code == 0  # placed: the copy's inertia is a box's


def test_a_centre_of_mass_outside_the_shape_is_flagged_and_kept_by_the_copy(tmp_path, settings):
    path = tmp_path / "lopsided.urdf"
    path.write_text(
        "<robot name='lopsided'><link name='bar'><contact><lateral_friction value='0.8'/></contact>"
        "<inertial><origin xyz='0.12 0 0'/><mass value='0.1'/>"
        "<inertia ixx='1e-5' iyy='1e-4' izz='1e-4' ixy='0' ixz='0' iyz='0'/></inertial>"
        "<collision><geometry><box size='0.1 0.02 0.01'/></geometry></collision></link></robot>"
    )
    flags = urdf_flags(path, settings.objects)
    assert [f.name for f in flags] == ["com"] and "70 mm outside" in flags[0].detail
    (link,) = read_physics(with_mesh_inertia(path, tmp_path / "build"))
    assert link.com_m == pytest.approx([0.12, 0.0, 0.0])  # the file's centre of mass, the shape's inertia about it
    ixx, iyy, izz = box_inertia(0.1, 0.1, 0.02, 0.01)
    assert np.diag(link.inertia_kg_m2) == pytest.approx([ixx, iyy + 0.1 * 0.12**2, izz + 0.1 * 0.12**2])
