"""A spec never needs an absolute path: URDFs and meshes found inside installed distributions
(example-robot-data's cmeel share folder), by ``package://``, ``<distribution>:`` or the distribution alone."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from pipeline.errors import ConfigError
from pipeline.resources import installed_file, package_folders, split_installed
from pipeline.robot.description import load_robot_description

UR3 = "robots/ur_description/urdf/ur3_robot.urdf"
JOINTS = ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint", "wrist_3_joint"]


def _spec(tmp_path: Path, arm: dict) -> Path:
    data = {
        "name": "ur3",
        "arm": {
            "base_link": "base_link",
            "flange_link": "tool0",
            "joints": JOINTS,
            "home_deg": [0, -90, 90, -90, -90, 0],
            "max_velocity_rad_s": [2.0] * 6,
            "max_acceleration_rad_s2": [8.0] * 6,
            "max_jerk_rad_s3": [4000.0] * 6,
            **arm,
        },
        "gripper": {"kind": "parallel"},
    }
    path = tmp_path / "ur3.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _mesh_paths(xml: str) -> list[str]:
    import re

    return re.findall(r'filename="([^"]+)"', xml)


def test_references_split_and_resolve_in_the_cmeel_share_folder():
    assert split_installed(f"example-robot-data:{UR3}") == ("example-robot-data", UR3)
    assert split_installed(f"package://example-robot-data/{UR3}") == ("example-robot-data", UR3)
    assert split_installed("arm/my.urdf") is None and split_installed("C:/arm/my.urdf") is None
    share = package_folders("example-robot-data")[0]
    assert share.parts[-3:] == ("cmeel.prefix", "share", "example-robot-data")
    assert installed_file(f"example-robot-data:{UR3}") == share / UR3
    # A ROS package kept inside another distribution's tree, by its own name.
    mesh = installed_file("package://ur_description/meshes/ur3/collision/base.stl")
    assert mesh is not None and mesh.is_file() and share in mesh.parents


def test_no_reference_leaves_its_package():
    assert installed_file("package://example-robot-data/../../../../../../etc/passwd") is None
    assert installed_file("example-robot-data:/etc/passwd") is None
    assert installed_file("no-such-distribution-xyz:a/b.urdf") is None


@pytest.mark.parametrize(
    "arm",
    [
        {"urdf": f"example-robot-data:{UR3}"},
        {"urdf": f"package://example-robot-data/{UR3}"},
        {"distribution": "example-robot-data", "urdf": UR3},  # no share_dir: found
    ],
)
def test_a_spec_names_an_installed_urdf_without_an_absolute_path(tmp_path, arm):
    desc = load_robot_description(_spec(tmp_path, arm))
    meshes = _mesh_paths(desc.urdf_xml)
    assert meshes and all(Path(m).is_absolute() and Path(m).is_file() for m in meshes)


def test_a_copied_urdf_finds_its_package_meshes_installed(tmp_path):
    share = package_folders("example-robot-data")[0]
    (tmp_path / "arm").mkdir()
    (tmp_path / "arm" / "ur3.urdf").write_text((share / UR3).read_text())  # package:// meshes inside
    desc = load_robot_description(_spec(tmp_path, {"urdf": "arm/ur3.urdf"}))
    assert all(share in Path(m).parents for m in _mesh_paths(desc.urdf_xml))


def test_an_unknown_package_is_one_line(tmp_path):
    with pytest.raises(ConfigError, match="package 'no-such-dist-xyz' is not installed"):
        load_robot_description(_spec(tmp_path, {"urdf": "no-such-dist-xyz:robots/a.urdf"}))
    with pytest.raises(ConfigError, match="does not hold it"):
        load_robot_description(_spec(tmp_path, {"urdf": "example-robot-data:robots/none.urdf"}))
