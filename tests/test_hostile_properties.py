"""Property-based tests (``hypothesis``) of the cell's input checks (issue 35): generated URDFs
(random trees, two roots and cycles among them, numbers that are not numbers), meshes (random
vertices, NaN and huge ones among them), object specs and ``--set`` values go through the public
entry points the commands call, and only the documented outcomes may come out: exit 0, 1 or 2 (an
``InputError``), never another exception, a signal or a hang.

What is loaded is loaded for real: a URDF or mesh the checks let through is spawned in a PyBullet
world in this process, so a file that would segfault PyBullet ends the suite.

The budget is fixed (:data:`BUDGET`, ``derandomize=True``: the same examples every run), so CI
time stays small: 194 examples in about 20 s on a busy two-core machine.
"""

from __future__ import annotations

import json
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from pipeline.cli import main
from pipeline.errors import InputError
from pipeline.objects import resolve, spawn
from pipeline.objects.placement import TablePose
from pipeline.settings import load_settings
from pipeline.sim.world import World
from pipeline.urdf_check import JOINT_TYPES

REPO = Path(__file__).resolve().parent.parent
IMG = str(REPO / "objects" / "images" / "pliers.png")


def budget(n: int):
    """``n`` examples, the same ones every run, no per-example deadline (a busy machine)."""
    return settings(
        max_examples=n,
        deadline=None,
        derandomize=True,
        suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
        database=None,
    )


BUDGET = {"urdf": 64, "mesh": 40, "spec": 30, "set": 40, "render": 20}
"""Examples per property (194 in all; the 64 URDFs split evenly over the faults)."""

# --- numbers as a file writes them: good ones, and every kind of bad one ---------------------------

GOOD = st.floats(min_value=0.005, max_value=0.1).map(lambda v: f"{v:.6g}")
BAD = st.sampled_from(["nan", "inf", "-inf", "1e308", "-1e308", "-1", "abc", "", "1 2", "1e-320", "0x10", "5e3"])
BAD_FLOAT = st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, -1.0, 0.0, 5e3, 2.0])


@pytest.fixture(scope="module")
def objects_settings():
    return load_settings().objects


@pytest.fixture(scope="module")
def world():
    w = World(load_settings().scene, np.random.default_rng(0))
    yield w
    w.close()


def loads_or_refuses(ref: str, objects_settings, world, build_root: Path) -> bool:
    """Resolve ``ref`` as ``--object`` does and, if that passes, spawn it in ``world`` (then remove
    it). True when it loaded, False when it was refused with an ``InputError`` (one line)."""
    try:
        asset = resolve(ref, objects_settings, build_root=build_root)
        obj = spawn(world, asset, objects_settings, TablePose(0.5, 0.0, 0.0))
    except InputError as exc:
        assert "\n" not in str(exc) and str(exc)
        event("refused")
        return False
    world.remove_body(obj.body_id)
    event("loaded")
    return True


# --- URDFs: a random tree of good links, then at most one thing made wrong ----------------------

TREE_FAULTS = ("none", "number", "second_root", "cycle", "ghost_link", "duplicate_link", "bad_type", "two_parents")


@st.composite
def urdf_documents(draw, fault: str) -> tuple[str, str]:
    """A URDF text (1-4 links, each a box, sphere or cylinder with an inertial and contact values,
    joined as a random tree) with ``fault`` put in it (:data:`TREE_FAULTS`), and the fault it has
    ("none" when the tree was too small for it)."""
    n = draw(st.integers(1, 4))
    names = [f"l{k}" for k in range(n)]
    robot = ET.Element("robot", name="gen")
    numbers: list[tuple[ET.Element, str]] = []
    for name in names:
        link = ET.SubElement(robot, "link", name=name)
        inertial = ET.SubElement(link, "inertial")
        numbers.append((ET.SubElement(inertial, "mass", value=draw(GOOD)), "value"))
        m = 1e-5 * draw(st.floats(0.5, 2.0))
        inertia = ET.SubElement(
            inertial, "inertia", ixx=f"{m:.3g}", iyy=f"{m:.3g}", izz=f"{m:.3g}", ixy="0", ixz="0", iyz="0"
        )
        numbers += [(inertia, k) for k in ("ixx", "iyy", "izz")]
        collision = ET.SubElement(link, "collision")
        origin = ET.SubElement(collision, "origin", xyz=" ".join(draw(GOOD) for _ in range(3)), rpy="0 0 0")
        numbers += [(origin, "xyz"), (origin, "rpy")]
        geometry = ET.SubElement(collision, "geometry")
        kind = draw(st.sampled_from(["box", "sphere", "cylinder"]))
        if kind == "box":
            numbers.append((ET.SubElement(geometry, "box", size=" ".join(draw(GOOD) for _ in range(3))), "size"))
        else:
            shape = ET.SubElement(geometry, kind, radius=draw(GOOD), length=draw(GOOD))
            numbers += [(shape, "radius"), (shape, "length")]
        contact = ET.SubElement(link, "contact")
        numbers.append((ET.SubElement(contact, "lateral_friction", value=draw(GOOD)), "value"))
        numbers.append((ET.SubElement(contact, "rolling_friction", value=draw(GOOD)), "value"))
    edges = [(names[draw(st.integers(0, k - 1))], names[k]) for k in range(1, n)]
    kinds = [draw(st.sampled_from(JOINT_TYPES[:4])) for _ in edges]
    if fault == "second_root" and edges:
        edges.pop(draw(st.integers(0, len(edges) - 1)))
        kinds.pop()
    elif fault == "cycle" and n >= 2:
        edges.append((names[-1], names[0]))
        kinds.append("fixed")
    elif fault == "ghost_link":
        edges.append((names[0], "ghost"))
        kinds.append("fixed")
    elif fault == "duplicate_link":
        ET.SubElement(robot, "link", name=names[0])
    elif fault == "bad_type" and edges:
        kinds[0] = "hinge"
    elif fault == "two_parents" and n >= 3:
        edges.append((names[0], names[-1]) if edges[-1][0] != names[0] else (names[1], names[-1]))
        kinds.append("fixed")
    elif fault == "number":
        element, attr = numbers[draw(st.integers(0, len(numbers) - 1))]
        element.set(attr, draw(BAD))
    else:
        fault = "none"
    for k, ((parent, child), kind) in enumerate(zip(edges, kinds, strict=True)):
        joint = ET.SubElement(robot, "joint", name=f"j{k}", type=kind)
        ET.SubElement(joint, "parent", link=parent)
        ET.SubElement(joint, "child", link=child)
        ET.SubElement(joint, "origin", xyz=f"0 0 {draw(GOOD)}")
        if kind in ("revolute", "prismatic"):
            ET.SubElement(joint, "limit", lower="-1", upper="1", effort="10", velocity="1")
        ET.SubElement(joint, "axis", xyz="0 0 1")
    return ET.tostring(robot, encoding="unicode"), fault


@pytest.mark.parametrize("planted", TREE_FAULTS)
def test_generated_urdfs_load_or_are_refused_in_one_line(planted, objects_settings, world, tmp_path_factory):
    @budget(BUDGET["urdf"] // len(TREE_FAULTS))
    @given(doc=urdf_documents(planted))
    def check(doc):
        _load_urdf(doc, objects_settings, world, tmp_path_factory)

    check()


def _load_urdf(doc: tuple[str, str], objects_settings, world, tmp_path_factory) -> None:
    text, fault = doc
    event(f"fault: {fault}")
    folder = tmp_path_factory.mktemp("urdf")
    path = folder / "gen.urdf"
    path.write_text(text)
    loaded = loads_or_refuses(str(path), objects_settings, world, folder / "build")
    if fault in ("second_root", "cycle", "ghost_link", "duplicate_link", "bad_type", "two_parents"):
        assert not loaded, f"a URDF with the fault {fault} was loaded"
    elif fault == "none":
        assert loaded, "a good URDF was refused"


# --- meshes: random vertices and faces, some vertices made bad ------------------------------------


@st.composite
def obj_meshes(draw) -> tuple[str, bool]:
    """OBJ text with 4-10 random vertices (within 5 cm) and 1-16 random faces, perhaps one vertex
    coordinate made NaN, infinite or huge; and whether every vertex a face uses is finite and within 1 km."""
    n = draw(st.integers(4, 10))
    coordinate = st.floats(min_value=-0.05, max_value=0.05)
    vertices = [list(v) for v in draw(st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=n, max_size=n))]
    if draw(st.booleans()):
        vertices[draw(st.integers(0, n - 1))][draw(st.integers(0, 2))] = draw(BAD_FLOAT)
    faces = draw(st.lists(st.tuples(*[st.integers(1, n)] * 3), min_size=1, max_size=16))
    text = "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in vertices) + "".join(f"f {a} {b} {c}\n" for a, b, c in faces)
    used = {i - 1 for face in faces for i in face}  # a vertex no face names is not read
    sane = all(math.isfinite(c) and abs(c) <= 1000 for i in used for c in vertices[i])
    return text, sane


@budget(BUDGET["mesh"])
@given(mesh=obj_meshes())
def test_generated_meshes_load_or_are_refused_in_one_line(mesh, objects_settings, world, tmp_path_factory):
    text, sane = mesh
    folder = tmp_path_factory.mktemp("mesh")
    path = folder / "gen.obj"
    path.write_text(text)
    loaded = loads_or_refuses(str(path), objects_settings, world, folder / "build")
    if not sane:
        assert not loaded, "a mesh with a NaN, infinite or 1e308 vertex was loaded"


# --- object specs: random parts, perhaps one number made bad --------------------------------------

COORD = st.floats(min_value=-0.06, max_value=0.06)
SIZE = st.floats(min_value=0.004, max_value=0.03)
POINT = st.tuples(COORD, COORD).map(list)
PARTS = st.one_of(
    st.fixed_dictionaries({"kind": st.just("disc"), "center_m": POINT, "radius_m": SIZE}),
    st.fixed_dictionaries(
        {
            "kind": st.just("ring"),
            "center_m": POINT,
            "radii_m": st.tuples(SIZE, SIZE).map(list),
            "wall_m": st.floats(0.001, 0.004),
            "angle_deg": st.floats(-180, 180),
        }
    ),
    st.fixed_dictionaries({"kind": st.just("ellipse"), "center_m": POINT, "radii_m": st.tuples(SIZE, SIZE).map(list)}),
    st.fixed_dictionaries(
        {
            "kind": st.just("taper"),
            "start_m": POINT,
            "end_m": POINT,
            "start_width_m": SIZE,
            "end_width_m": SIZE,
            "round_ends": st.booleans(),
        }
    ),
    st.fixed_dictionaries(
        {
            "kind": st.just("arc"),
            "center_m": POINT,
            "radius_m": st.floats(0.02, 0.06),
            "start_deg": st.floats(-400, 400),
            "end_deg": st.floats(-400, 400),
            "start_width_m": SIZE,
            "end_width_m": SIZE,
        }
    ),
    st.fixed_dictionaries({"kind": st.just("polygon"), "points_m": st.lists(POINT, min_size=3, max_size=6)}),
)


@st.composite
def specs(draw) -> tuple[dict, bool]:
    """A spec of 1-3 random parts (a cut among them now and then), perhaps one number made NaN,
    infinite, huge or negative; and whether every number is finite."""
    parts = [
        p | {"op": draw(st.sampled_from(["add", "add", "cut"]))} for p in draw(st.lists(PARTS, min_size=1, max_size=3))
    ]
    spec = {"name": "gen", "thickness_m": 0.005, "density_kg_m3": 7800, "parts": parts}
    leaves = _leaves(spec["parts"])
    if draw(st.booleans()) and leaves:
        container, key = leaves[draw(st.integers(0, len(leaves) - 1))]
        container[key] = draw(BAD_FLOAT)
    return spec, all(math.isfinite(x) for x in _floats(spec))


def _leaves(value) -> list[tuple[dict | list, str | int]]:
    """(container, key) of every float in a nested spec."""
    items = (
        list(value.items()) if isinstance(value, dict) else list(enumerate(value)) if isinstance(value, list) else []
    )
    out: list[tuple[dict | list, str | int]] = []
    for key, v in items:
        if isinstance(v, float):
            out.append((value, key))
        else:
            out += _leaves(v)
    return out


def _floats(value) -> list[float]:
    """Every float in a nested spec mapping."""
    if isinstance(value, dict):
        return [x for v in value.values() for x in _floats(v)]
    if isinstance(value, list | tuple):
        return [x for v in value for x in _floats(v)]
    return [value] if isinstance(value, float) else []


@budget(BUDGET["spec"])
@given(generated=specs())
def test_generated_specs_build_or_are_refused_in_one_line(generated, objects_settings, world, tmp_path_factory):
    spec, finite = generated
    folder = tmp_path_factory.mktemp("spec")
    path = folder / "gen.yaml"
    path.write_text(yaml.safe_dump(spec))
    loaded = loads_or_refuses(str(path), objects_settings, world, folder / "build")
    if not finite:
        assert not loaded, "a spec with a NaN or infinite number was built"


# --- --set values -------------------------------------------------------------------------------

NUMERIC_KEYS = (
    "detector.work_size",
    "detector.threshold",
    "detector.A",
    "detector.B",
    "detector.stride",
    "detector.grade_deg",
    "detector.top_k_area",
    "detector.image_max_pixels",
    "detector.image_max_mb",
    "scene.camera.width",
    "scene.camera.height",
    "scene.camera.supersample",
    "scene.camera.fov_deg",
    "scene.camera.near_m",
    "scene.camera.far_m",
    "scene.render_max_pixels",
    "scene.render_max_mb",
    "objects.view_margin_m",
    "objects.mesh_scale",
    "objects.max_length_m",
    "objects.placement_tries",
    "objects.reach_max_m",
)
VALUES = st.one_of(
    st.integers(-(10**6), 10**6).map(str),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["1e308", "-1e308", "10" * 200, "1e-320", ".nan", "abc", "[1, 2]", "", "null", "4096", "32768"]),
)


@budget(BUDGET["set"])
@given(sets=st.lists(st.tuples(st.sampled_from(NUMERIC_KEYS), VALUES).map("=".join), min_size=1, max_size=3))
def test_set_values_give_a_documented_exit_code(sets, capsys):
    argv = ["detect", IMG, "--json", *[a for s in sets for a in ("--set", s)]]
    code = main(argv)
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    assert code in (0, 1, 2), err
    if code == 2:
        lines = [line for line in err.splitlines() if line.strip()]
        assert len(lines) == 1 and out == "", err
    else:
        assert isinstance(json.loads(out), dict)


@budget(BUDGET["render"])
@given(
    width=st.sampled_from([16, 480, 1024, 4096, 5000]),
    height=st.sampled_from([16, 480, 1024, 4096, 5000]),
    supersample=st.integers(1, 9),
)
def test_a_render_of_any_size_is_made_or_refused_before_pybullet(width, height, supersample):
    """Sizes in range, products absurd: a render within the caps (here 1 Mpx, to keep it quick)
    is made, any other is one line before PyBullet is asked."""
    overrides = [
        f"scene.camera.width={width}",
        f"scene.camera.height={height}",
        f"scene.camera.supersample={supersample}",
    ]
    cap = ["scene.render_max_pixels=1000000"]
    try:
        s = load_settings(overrides=overrides + cap)
    except InputError as exc:
        assert "\n" not in str(exc)
        assert (
            width <= 4096
            and height <= 4096
            and supersample <= 8
            and width * height * supersample**2 > 1e6
            or (width > 4096 or height > 4096 or supersample > 8)
        )
        return
    with World(s.scene, np.random.default_rng(0)) as w:
        rgb, _, _ = w.render()
    assert rgb.shape == (height, width, 3)
