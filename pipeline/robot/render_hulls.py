"""A robot URDF whose visuals are its collision shapes' convex hulls: what a recorded episode's
cameras draw (:mod:`pipeline.episodes.cameras`).

TinyRenderer's cost grows with the triangles drawn. Loaded without visuals, PyBullet draws the
collision shapes as they are: the SO-101's collision meshes are its detailed servo models, 265,000
triangles, 65 ms a 256 px frame. Their convex hulls (what the physics collides with anyway: PyBullet
takes a moving link's mesh as its hull) draw in a fraction of that. Boxes, cylinders and spheres
are kept. Each hull is written once as an OBJ under :func:`pipeline.resources.robot_cache_root`
``/hulls``, named by the mesh file's path, size and time and the scale.
"""

from __future__ import annotations

import hashlib
import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import cast

from ..resources import robot_cache_root

GREY = "0.75 0.75 0.78 1"
"""The hulls' colour."""


def _hull_obj(filename: str) -> str | None:
    """The cached hull OBJ of the mesh file ``filename`` (absolute path), or None if unreadable."""
    path = Path(filename.removeprefix("file://"))
    try:
        st = path.stat()
    except OSError:
        return None
    digest = hashlib.sha256(f"{path.resolve()}|{st.st_size}|{st.st_mtime_ns}".encode()).hexdigest()[:24]
    out = robot_cache_root() / "hulls" / f"{digest}.obj"
    if out.is_file():
        return str(out)
    import trimesh

    try:
        mesh = cast("trimesh.Trimesh", trimesh.load(str(path), force="mesh"))
        hull = mesh.convex_hull
    except Exception:  # noqa: BLE001 - a mesh trimesh cannot hull is drawn as it is
        return None
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        tmp = out.with_name(f".{out.stem}.{os.getpid()}.obj")
        hull.export(str(tmp))
        os.replace(tmp, out)
    except OSError:
        return None
    return str(out)


def hull_visual_urdf(urdf_xml: str) -> str:
    """``urdf_xml`` with each link's visuals replaced by its collision elements, meshes as their
    convex hulls (module notes)."""
    root = ET.fromstring(urdf_xml)
    for link in root.iter("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
        for collision in link.findall("collision"):
            visual = ET.SubElement(link, "visual")
            for child in collision:
                visual.append(_copy(child))
            for mesh in visual.iter("mesh"):
                hull = _hull_obj(mesh.get("filename", ""))
                if hull is not None:
                    mesh.set("filename", hull)
            material = ET.SubElement(visual, "material", {"name": "hull"})
            ET.SubElement(material, "color", {"rgba": GREY})
    return ET.tostring(root, encoding="unicode")


def _copy(element: ET.Element) -> ET.Element:
    out = ET.Element(element.tag, dict(element.attrib))
    out.text, out.tail = element.text, element.tail
    for child in element:
        out.append(_copy(child))
    return out


__all__ = ["hull_visual_urdf"]
