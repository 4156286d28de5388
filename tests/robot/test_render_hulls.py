"""The recorded episode's robot: visuals replaced by the collision shapes, meshes by their hulls."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import trimesh

from pipeline.robot.render_hulls import hull_visual_urdf


def test_visuals_become_the_collision_shapes_and_meshes_their_hulls(tmp_path, monkeypatch):
    monkeypatch.setenv("PICKDEMO_CACHE_DIR", str(tmp_path / "cache"))
    sphere = trimesh.creation.icosphere(subdivisions=4, radius=0.05)  # 5120 faces
    detailed = trimesh.util.concatenate([sphere, trimesh.creation.icosphere(subdivisions=4, radius=0.02)])
    mesh = tmp_path / "ball.stl"
    detailed.export(mesh)  # a ball with a ball inside: its hull is the outer one
    urdf = f"""<robot name="r">
  <link name="a">
    <visual><geometry><mesh filename="{mesh}"/></geometry></visual>
    <visual><geometry><box size="1 1 1"/></geometry></visual>
    <collision><origin xyz="0 0 0.1"/><geometry><mesh filename="{mesh}" scale="2 2 2"/></geometry></collision>
    <collision><geometry><box size="0.1 0.2 0.3"/></geometry></collision>
  </link>
  <link name="b"/>
</robot>"""
    root = ET.fromstring(hull_visual_urdf(urdf))
    visuals = root.find("link").findall("visual")
    assert len(visuals) == 2  # one per collision element, the old ones gone
    hull_file = visuals[0].find("geometry/mesh").get("filename")
    assert hull_file != str(mesh) and hull_file.endswith(".obj")
    assert visuals[0].find("geometry/mesh").get("scale") == "2 2 2"
    assert visuals[0].find("origin").get("xyz") == "0 0 0.1"
    hull = trimesh.load(hull_file, force="mesh")
    assert len(hull.faces) <= len(sphere.faces) < len(detailed.faces) and hull.is_convex
    np.testing.assert_allclose(hull.bounds, sphere.bounds, atol=1e-6)
    assert visuals[1].find("geometry/box").get("size") == "0.1 0.2 0.3"
    assert root.findall("link")[1].find("visual") is None
    # A second call reuses the cached hull.
    again = ET.fromstring(hull_visual_urdf(urdf)).find("link").find("visual/geometry/mesh").get("filename")
    assert again == hull_file
