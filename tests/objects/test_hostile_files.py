"""Files the cell refuses (issue 35): each hostile file is one line and exit 2, before PyBullet,
trimesh, shapely or OpenCV sees it. Each case was a traceback or a signal before (a URDF with two
root links segfaulted PyBullet, exit 139).

The command-line cases run :func:`pipeline.cli.main` in-process: a segfault would end the suite,
which is the point. The lower-level cases call the checks the commands call.
"""

from __future__ import annotations

import os
import struct
import zlib
from pathlib import Path

import cv2
import numpy as np
import pytest

from pipeline.cli import main
from pipeline.detector import load_image
from pipeline.detector.image_file import image_size
from pipeline.errors import ImageError, InputError
from pipeline.objects.mesh_file import check_vertices
from pipeline.settings import load_settings
from pipeline.urdf_check import UrdfLimits, check_urdf

REPO = Path(__file__).resolve().parents[2]
IMG = str(REPO / "objects" / "images" / "pliers.png")
LIMITS = UrdfLimits(max_mb=10, max_length_m=1000.0, max_value=1e6)

INERTIAL = '<inertial><mass value="0.1"/><inertia ixx="1e-5" iyy="1e-5" izz="1e-5" ixy="0" ixz="0" iyz="0"/></inertial>'
BOX = '<collision><geometry><box size="0.05 0.03 0.02"/></geometry></collision>'


def urdf(body: str) -> str:
    return f'<?xml version="1.0"?>\n<robot name="t">\n{body}\n</robot>\n'


def link(name: str, extra: str = "") -> str:
    return f'<link name="{name}">{INERTIAL}{BOX}{extra}</link>'


def joint(name: str, parent: str, child: str, kind: str = "fixed") -> str:
    return f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/></joint>'


def one_line_exit_2(argv: list[str], capsys) -> str:
    """Run the command line; assert exit 2 and exactly one stderr line, no traceback; the line."""
    code = main(argv)
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert "Traceback" not in err
    assert code == 2, err
    assert len(lines) == 1, err
    return lines[0]


# --- 1. the URDF's tree ------------------------------------------------------------------------


def test_two_root_links_are_one_line_not_a_segfault(tmp_path, capsys):
    path = tmp_path / "two_roots.urdf"
    path.write_text(urdf(link("a") + link("b")))
    line = one_line_exit_2(["objects", "check", str(path)], capsys)
    assert "2 root links ('a', 'b')" in line and str(path) in line


@pytest.mark.parametrize(
    ("body", "needle"),
    [
        (link("a") + link("b") + link("c") + joint("j", "a", "b"), "2 root links ('a', 'c')"),
        (link("a") + link("b") + joint("j1", "a", "b") + joint("j2", "b", "a"), "cycle"),
        (
            link("a") + link("b") + link("c") + joint("j1", "b", "c") + joint("j2", "c", "b") + joint("j0", "a", "a"),
            "cycle",
        ),
        (link("a") + joint("j", "a", "ghost"), "child link 'ghost', which is not a link"),
        (link("a") + link("b") + joint("j", "nowhere", "b"), "parent link 'nowhere'"),
        (link("a") + link("b") + link("c") + joint("j1", "a", "c") + joint("j2", "b", "c"), "child of two joints"),
        (link("a") + link("a"), "link 'a' is defined twice"),
        (link("a") + link("b") + joint("j", "a", "b", "hinge"), "type 'hinge'"),
        (link("a") + link("b") + '<joint name="j" type="fixed"><child link="b"/></joint>', "no <parent link"),
        ("", "no <link>"),
    ],
)
def test_a_tree_that_is_not_one_tree_is_named(tmp_path, body, needle):
    path = tmp_path / "t.urdf"
    path.write_text(urdf(body))
    with pytest.raises(InputError, match=None) as exc:
        check_urdf(path, LIMITS)
    assert needle in str(exc.value) and "\n" not in str(exc.value)


def test_a_chain_with_one_root_passes(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(urdf(link("a") + link("b") + link("c") + joint("j1", "a", "b", "revolute") + joint("j2", "b", "c")))
    assert check_urdf(path, LIMITS).tag == "robot"


# --- 2. the URDF's numbers ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        ('<contact><rolling_friction value="abc"/></contact>', "<rolling_friction value='abc'>: needs 1 finite number"),
        ('<contact><lateral_friction value="nan"/></contact>', "lateral_friction"),
        ('<contact><spinning_friction value="-0.1"/></contact>', "negative"),
        ('<visual><origin xyz="0 0"/><geometry><sphere radius="0.01"/></geometry></visual>', "needs 3 finite numbers"),
        ('<visual><origin xyz="1e308 0 0"/><geometry><sphere radius="0.01"/></geometry></visual>', "beyond the 1000 m"),
        ('<visual><origin rpy="0 inf 0"/><geometry><sphere radius="0.01"/></geometry></visual>', "rpy"),
        ('<visual><geometry><box size="-1 1 1"/></geometry></visual>', "negative"),
        ('<visual><geometry><cylinder radius="0.1" length="x"/></geometry></visual>', "length='x'"),
        ('<visual><geometry><mesh filename="m.obj" scale="0 0 0"/></geometry></visual>', "zero"),
        (
            '<visual><material name="m"><color rgba="1 0 0"/></material><geometry><sphere radius="1"/></geometry></visual>',
            "rgba",
        ),
    ],
)
def test_a_number_that_is_not_one_is_named(tmp_path, extra, needle):
    path = tmp_path / "n.urdf"
    path.write_text(urdf(link("a", extra)))
    with pytest.raises(InputError) as exc:
        check_urdf(path, LIMITS)
    assert needle in str(exc.value) and "link 'a'" in str(exc.value)


@pytest.mark.parametrize(("tag", "value"), [("mass", "1e308"), ("mass", "-1"), ("mass", "heavy")])
def test_the_inertial_numbers_too(tmp_path, tag, value):
    path = tmp_path / "m.urdf"
    path.write_text(urdf(link("a").replace('<mass value="0.1"/>', f'<mass value="{value}"/>')))
    with pytest.raises(InputError, match="<mass value="):
        check_urdf(path, LIMITS)


def test_a_non_numeric_rolling_friction_is_one_line_at_the_command_line(tmp_path, capsys):
    path = tmp_path / "rolling.urdf"
    path.write_text(urdf(link("a", '<contact><rolling_friction value="abc"/></contact>')))
    assert "rolling_friction" in one_line_exit_2(["objects", "check", str(path)], capsys)


# --- 3. and 4. mesh files: vertices, type, size -------------------------------------------------


def write_obj(path: Path, vertices: list[tuple[str, str, str]]) -> Path:
    faces = [(1, 2, 3), (1, 3, 4), (1, 4, 2), (2, 4, 3)]
    path.write_text(
        "".join(f"v {x} {y} {z}\n" for x, y, z in vertices) + "".join(f"f {a} {b} {c}\n" for a, b, c in faces)
    )
    return path


TETRA = [("0", "0", "0"), ("0.05", "0", "0"), ("0", "0.05", "0"), ("0", "0", "0.05")]


@pytest.mark.parametrize(("bad", "needle"), [(("nan", "0", "0"), "not finite"), (("1e308", "0", "0"), "beyond 1000 m")])
def test_a_mesh_vertex_of_nan_or_1e308_is_one_line(tmp_path, capsys, bad, needle):
    path = write_obj(tmp_path / "bad.obj", [*TETRA[:3], bad])
    line = one_line_exit_2(["objects", "check", str(path)], capsys)
    assert needle in line and "vertex 3" in line


def test_a_urdf_naming_a_bad_mesh_is_refused_before_pybullet(tmp_path, capsys):
    write_obj(tmp_path / "bad.obj", [*TETRA[:3], ("nan", "0", "0")])
    path = tmp_path / "meshy.urdf"
    path.write_text(
        urdf(f'<link name="a">{INERTIAL}<collision><geometry><mesh filename="bad.obj"/></geometry></collision></link>')
    )
    assert "not finite" in one_line_exit_2(["objects", "check", str(path)], capsys)


def test_the_vertex_limit_applies_after_the_scale_without_overflow():
    check_vertices(np.array([[900.0, 0, 0]]), 1.0, "m", 1000.0)
    with pytest.raises(InputError, match="beyond"):
        check_vertices(np.array([[900.0, 0, 0]]), 2.0, "m", 1000.0)
    with pytest.raises(InputError, match="beyond"):
        check_vertices(np.array([[1e308, 0, 0]]), 1e10, "m", 1000.0)  # 1e318 is no float


def test_a_5_gb_sparse_stl_is_refused_unread(tmp_path, capsys):
    path = tmp_path / "x.stl"
    with open(path, "wb") as f:
        f.truncate(5 * 1024**3)  # sparse: no disk used
    assert "larger than the limit of 256 MB" in one_line_exit_2(["objects", "check", str(path)], capsys)


def test_a_fifo_or_a_device_is_not_a_file(tmp_path, capsys):
    fifo = tmp_path / "pipe.stl"
    os.mkfifo(fifo)
    assert "a FIFO, not a regular file" in one_line_exit_2(["objects", "check", str(fifo)], capsys)
    device = tmp_path / "zero.urdf"
    device.symlink_to("/dev/zero")
    assert "a character device" in one_line_exit_2(["objects", "check", str(device)], capsys)


def test_a_urdf_over_its_size_cap_is_refused_unread(tmp_path, capsys):
    path = tmp_path / "big.urdf"
    path.write_text(urdf(link("a")) + "<!--" + "x" * 2_000_000 + "-->\n")
    line = one_line_exit_2(["objects", "check", str(path), "--set", "objects.max_urdf_mb=1"], capsys)
    assert "larger than the limit of 1 MB" in line


# --- 5. object specs ----------------------------------------------------------------------------

SPEC = "name: {name}\nthickness_m: 0.005\ndensity_kg_m3: 7800\nparts:\n  - {part}\n"


@pytest.mark.parametrize(
    ("part", "needle"),
    [
        ("{kind: disc, center_m: [.nan, 0], radius_m: 0.02}", "finite number"),
        ("{kind: ring, center_m: [0, 0], radii_m: [0.02, .nan], wall_m: 0.005}", "finite number"),
        ("{kind: taper, start_m: [0, 0], end_m: [0.1, .inf], start_width_m: 0.01, end_width_m: 0.01}", "finite"),
        ("{kind: disc, center_m: [1.0e308, 0], radius_m: 0.02}", "within 1 m"),
        (
            "{kind: arc, center_m: [0, 0], radius_m: 0.05, start_deg: 0, end_deg: 1.0e9, start_width_m: 0.01, end_width_m: 0.01}",
            "at most 360 deg",
        ),
        ("{kind: polygon, points_m: [[0, 0], [0.1, 0.05], [0.1, 0], [0, 0.05]]}", "self-intersection"),
    ],
)
def test_a_spec_with_nan_or_crossing_parts_is_one_line(tmp_path, capsys, part, needle):
    path = tmp_path / "hostile.yaml"
    path.write_text(SPEC.format(name="hostile", part=part))
    assert needle in one_line_exit_2(["objects", "check", str(path)], capsys)


# --- 6. images ----------------------------------------------------------------------------------


def png_claiming(width: int, height: int) -> bytes:
    """A PNG whose header declares ``width`` x ``height`` gray pixels and whose data holds a few
    rows of zeros (the header is all the check reads: a real 1.6 MB bomb is refused the same way)."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    rows = zlib.compress(b"\x00" * (width + 1) * 4)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", rows) + chunk(b"IEND", b"")


def test_a_decompression_bomb_is_refused_before_decoding(tmp_path, capsys):
    bomb = tmp_path / "bomb.png"
    bomb.write_bytes(png_claiming(40_000, 40_000))
    line = one_line_exit_2(["detect", str(bomb)], capsys)
    assert "40000 x 40000 px" in line and "detector.image_max_pixels" in line


def test_a_jpeg_declaring_too_many_pixels_is_refused(tmp_path, capsys):
    ok, buf = cv2.imencode(".jpg", np.full((8, 8), 255, np.uint8))
    data = bytearray(buf.tobytes())
    sof = data.index(b"\xff\xc0")
    data[sof + 5 : sof + 9] = struct.pack(">HH", 60000, 60000)
    path = tmp_path / "big.jpg"
    path.write_bytes(bytes(data))
    assert "60000 x 60000 px" in one_line_exit_2(["detect", str(path)], capsys)


@pytest.mark.parametrize(
    ("ext", "params"), [(".png", []), (".jpg", []), (".bmp", []), (".tiff", []), (".webp", []), (".pgm", [])]
)
def test_every_header_read_gives_the_true_size(ext, params):
    ok, buf = cv2.imencode(ext, np.zeros((37, 53), np.uint8), params)
    assert ok and image_size(buf.tobytes()) == (53, 37)


def test_an_image_file_that_is_a_fifo_or_too_large_is_one_line(tmp_path, capsys):
    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    assert "not a regular file" in one_line_exit_2(["detect", str(fifo)], capsys)
    assert "detector.image_max_mb" in one_line_exit_2(["detect", IMG, "--set", "detector.image_max_mb=0.001"], capsys)


def test_a_normal_image_still_loads_within_the_caps():
    settings = load_settings().detector
    gray = load_image(IMG, settings.image_max_pixels, settings.image_max_mb)
    assert gray.dtype == np.float32 and gray.ndim == 2 and 0.0 <= gray.min() <= gray.max() <= 1.0
    with pytest.raises(ImageError, match="image_max_pixels"):
        load_image(IMG, max_pixels=100)


# --- 7. renders and derived quantities ----------------------------------------------------------


def test_a_32768_px_render_is_refused_before_pybullet(capsys):
    sets = ["scene.camera.width=4096", "scene.camera.height=4096", "scene.camera.supersample=8"]
    line = one_line_exit_2(["detect", IMG, *[a for s in sets for a in ("--set", s)]], capsys)
    assert "32768 x 32768 px" in line and "scene.render_max_pixels" in line


def test_the_world_refuses_a_render_too_large_for_memory():
    from pipeline.sim.world import World

    settings = load_settings(overrides=["scene.render_max_mb=50"])
    with World(settings.scene, np.random.default_rng(0)) as world:
        with pytest.raises(InputError, match="render_max_mb"):
            world.render(world.camera.supersampled(4))  # 1920 x 1920 px: about 225 MB
        with pytest.raises(InputError, match="render_max_mb"):
            world.render_view([0.0] * 16, [0.0] * 16, 2000, 2000)
        rgb, depth, seg = world.render()  # the camera as configured: 480 x 480
        assert rgb.shape == (480, 480, 3)


def test_a_1e308_view_margin_is_one_line(capsys):
    assert "objects.view_margin_m" in one_line_exit_2(["run", "--set", "objects.view_margin_m=1e308"], capsys)
