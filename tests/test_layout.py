"""The package layout: subpackages follow the flow and import each other without cycles.

The graph is built from the ``ast`` of every module under ``pipeline/``: every ``import`` and
``from ... import`` counts, at module level or inside a function (lazy), including type-only ones.
A node is a subpackage (``sim``, ``perception``, ``detector``, ...) or a top-level module
(``settings``, ``frames``, ``errors``, ``atomic``, ``resources``, ``cli``).
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

import pipeline

ROOT = Path(pipeline.__file__).resolve().parent
BASE = {"settings", "frames", "errors", "resources"}  # resources: where the shipped data lives
# Top-level utilities any subpackage may use: atomic file writes, files read back within limits,
# CSV cells a spreadsheet will not run, a URDF checked before any reader.
SHARED = BASE | {"atomic", "input_files", "csv_cells", "urdf_check"}
STAGES = ("sim", "perception", "detector", "robot", "motion", "task", "calibration", "runs")

# Edges out of ``objects/`` that point up the flow would close a cycle (task/cycle.py needs objects:
# resolve, spawn). None is left: the atomic writes objects/asset.py needs live in pipeline/atomic.py,
# and the contact sheet, which detects as the cell does, is runs/sheet.py. An edge listed here would
# be left out of the cycle check; keep it empty.
UPWARD_EDGES_TODO: dict[tuple[str, str], set[str]] = {}

# The two doors to PyBullet: only sim/world.py (World) and robot/arm.py (Robot) import pybullet /
# pybullet_utils or use a World's ``.bullet`` client (attribute access, or ``getattr(x, "bullet")``);
# everything else calls their typed methods. The test fails if another module reaches PyBullet.
PYBULLET_DOORS = {"pipeline.sim.world", "pipeline.robot.arm"}
PYBULLET_DOORS_TODO: set[str] = set()


def _module_name(path: Path) -> str:
    parts = ("pipeline",) + path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_module(dotted: str) -> bool:
    rel = Path(*dotted.split(".")[1:])
    return (ROOT / rel).with_suffix(".py").is_file() or (ROOT / rel / "__init__.py").is_file()


def _scan() -> dict[str, tuple[set[str], set[str], bool]]:
    """Module -> (pipeline modules it imports, other top-level packages it imports, uses ``.bullet``)."""
    out = {}
    for path in sorted(ROOT.rglob("*.py")):
        name = _module_name(path)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        tree = ast.parse(path.read_text(), str(path))
        inner, outer, bullet = set(), set(), False
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                for a in node.names:
                    top = a.name.split(".")[0]
                    if top == "pipeline":
                        inner.add(a.name)
                    else:
                        outer.add(top)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")
                    base = base[: len(base) - (node.level - 1)]
                    target = ".".join(base + ([node.module] if node.module else []))
                else:
                    target = node.module or ""
                if target.split(".")[0] != "pipeline":
                    outer.add(target.split(".")[0])
                    continue
                subs = [f"{target}.{a.name}" for a in node.names if _is_module(f"{target}.{a.name}")]
                inner.update(subs or [target])
                if len(subs) < len(node.names):
                    inner.add(target)
            elif isinstance(node, ast.Attribute) and node.attr == "bullet":
                bullet = True
            elif (
                isinstance(node, ast.Call)
                and isinstance(node.func, ast.Name)
                and node.func.id == "getattr"
                and any(isinstance(a, ast.Constant) and a.value == "bullet" for a in node.args)
            ):
                bullet = True
        out[name] = (inner, outer, bullet)
    return out


def _node(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "pipeline"


def _graph(scan) -> dict[str, dict[str, set[str]]]:
    """Node -> node it imports -> the modules that import it."""
    g: dict[str, dict[str, set[str]]] = {}
    for mod, (inner, _, _) in scan.items():
        src = _node(mod)
        g.setdefault(src, {})
        for t in inner:
            dst = _node(t)
            if dst != src and dst != "pipeline":
                g[src].setdefault(dst, set()).add(mod)
    return g


SCAN = _scan()
GRAPH = _graph(SCAN)


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one node (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return out


def test_every_stage_is_a_package_with_a_docstring_and_no_imports():
    for stage in STAGES:
        init = ROOT / stage / "__init__.py"
        assert init.is_file(), f"pipeline/{stage}/ has no __init__.py"
        tree = ast.parse(init.read_text())
        assert ast.get_docstring(tree), f"pipeline/{stage}/__init__.py has no docstring"
        if stage != "detector":  # the detector's package is its API (numpy/OpenCV only)
            imports = [
                n
                for n in ast.walk(tree)
                if isinstance(n, (ast.Import, ast.ImportFrom))
                and not (isinstance(n, ast.ImportFrom) and n.module == "__future__")
            ]
            assert not imports, f"pipeline/{stage}/__init__.py imports at package import time"


def test_no_cycles_between_subpackages():
    edges = {src: {dst for dst in dsts if (src, dst) not in UPWARD_EDGES_TODO} for src, dsts in GRAPH.items()}
    cycles = _cycles(edges)
    detail = [{a: {b: sorted(GRAPH[a][b]) for b in c if b in GRAPH.get(a, {})} for a in c} for c in cycles]
    assert not cycles, f"import cycles between subpackages: {detail}"


def test_known_upward_edges_are_still_there_and_no_others_from_objects():
    for (src, dst), mods in UPWARD_EDGES_TODO.items():
        assert GRAPH[src].get(dst) == mods, (
            f"{src} -> {dst}: now {sorted(GRAPH[src].get(dst, ()))}; update UPWARD_EDGES_TODO"
        )
    below = SHARED | {"camera", "detector", "sim", "perception", "robot"}
    assert set(GRAPH["objects"]) - {dst for _, dst in UPWARD_EDGES_TODO} <= below, {
        k: sorted(v) for k, v in GRAPH["objects"].items() if k not in below
    }


def _module_level_imports(tree: ast.Module) -> list[ast.Import | ast.ImportFrom]:
    """The imports a module runs when it is imported: its top-level statements (inside ``try``
    and ``if`` too), not those in functions or under ``if TYPE_CHECKING``."""
    out: list[ast.Import | ast.ImportFrom] = []

    def walk(body: list[ast.stmt]) -> None:
        for node in body:
            if isinstance(node, ast.Import | ast.ImportFrom):
                out.append(node)
            elif isinstance(node, ast.If):
                if isinstance(node.test, ast.Name) and node.test.id == "TYPE_CHECKING":
                    continue
                walk(node.body)
                walk(node.orelse)
            elif isinstance(node, ast.Try):
                walk(node.body)
                for handler in node.handlers:
                    walk(handler.body)

    walk(tree.body)
    return out


def _module_graph() -> dict[str, set[str]]:
    """Module -> the pipeline modules its module-level imports load."""
    edges: dict[str, set[str]] = {}
    for path in sorted(ROOT.rglob("*.py")):
        name = _module_name(path)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        targets: set[str] = set()
        for node in _module_level_imports(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                targets.update(a.name for a in node.names if a.name.split(".")[0] == "pipeline")
                continue
            base = package.split(".")
            base = base[: len(base) - (node.level - 1)] if node.level else []
            target = ".".join(base + ([node.module] if node.module else [])) if node.level else node.module or ""
            if target.split(".")[0] != "pipeline":
                continue
            subs = [f"{target}.{a.name}" for a in node.names if _is_module(f"{target}.{a.name}")]
            targets.update(subs)
            if len(subs) < len(node.names):
                targets.add(target)
        edges[name] = targets - {name}
    return edges


def test_no_module_level_import_cycles():
    cycles = _cycles(_module_graph())
    assert not cycles, f"modules that import each other when loaded: {cycles}"


def test_detector_imports_only_settings_frames_errors():
    assert set(GRAPH["detector"]) <= BASE, {k: sorted(v) for k, v in GRAPH["detector"].items()}


@pytest.mark.parametrize("stage", ["sim", "perception"])
def test_capture_and_perception_do_not_import_the_task(stage):
    assert not set(GRAPH[stage]) & {"task", "motion", "calibration", "runs", "commands", "cli", "objects"}, {
        k: sorted(v) for k, v in GRAPH[stage].items()
    }


def test_perception_does_not_import_the_simulator_or_the_robot():
    assert not set(GRAPH["perception"]) & {"sim", "robot"}, {k: sorted(v) for k, v in GRAPH["perception"].items()}


def test_only_the_world_and_the_arm_reach_pybullet():
    reach = {m for m, (_, outer, bullet) in SCAN.items() if bullet or outer & {"pybullet", "pybullet_utils"}}
    importers = {m for m, (_, outer, _) in SCAN.items() if outer & {"pybullet", "pybullet_utils"}}
    assert importers <= PYBULLET_DOORS, sorted(importers - PYBULLET_DOORS)
    assert reach - PYBULLET_DOORS == PYBULLET_DOORS_TODO, (
        f"new: {sorted(reach - PYBULLET_DOORS - PYBULLET_DOORS_TODO)}, "
        f"gone (drop from PYBULLET_DOORS_TODO): {sorted(PYBULLET_DOORS_TODO - reach)}"
    )


def test_the_detector_and_the_stage_packages_load_without_pybullet():
    code = (
        "import sys, pipeline.detector, "
        + ", ".join(f"pipeline.{s}" for s in STAGES if s != "detector")
        + "; print(sorted(m for m in ('pybullet', 'pinocchio', 'ruckig') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_the_camera_model_is_a_base_module_below_sim_and_perception():
    """sim/ renders through the camera model and perception/ deprojects with it; neither reaches into
    the other for it (the model imports only the base modules and the device presets)."""
    camera = SCAN["pipeline.camera"][0]
    assert {_node(m) for m in camera} <= BASE | {"devices"}, sorted(camera)
    assert "perception" not in GRAPH["sim"], {k: sorted(v) for k, v in GRAPH["sim"].items()}


MAX_MODULE_LINES = 400
"""Past this, a module is split by concept or docs/layout.md says why it is not."""


def _long_modules_with_a_reason() -> set[str]:
    """The modules docs/layout.md's "Modules over 400 lines" section lists (``- `pipeline/...`: why``)."""
    text = (ROOT.parent / "docs" / "layout.md").read_text(encoding="utf-8")
    section = text.split(f"## Modules over {MAX_MODULE_LINES} lines", 1)[1].split("\n## ", 1)[0]
    return {line.split("`")[1] for line in section.splitlines() if line.startswith("- `pipeline/")}


def test_no_module_is_over_400_lines_without_a_stated_reason():
    lines = {
        path.relative_to(ROOT.parent).as_posix(): len(path.read_text(encoding="utf-8").splitlines())
        for path in ROOT.rglob("*.py")
    }
    long = {p for p, n in lines.items() if n > MAX_MODULE_LINES}
    stated = _long_modules_with_a_reason()
    assert stated, "docs/layout.md lists no long module: the section's format changed?"
    assert long <= stated, f"over {MAX_MODULE_LINES} lines, no reason in docs/layout.md: {sorted(long - stated)}"
    assert stated <= long, f"docs/layout.md gives a reason for modules no longer long: {sorted(stated - long)}"
