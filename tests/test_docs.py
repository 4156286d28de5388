"""The documentation matches the code: the module map in docs/layout.md lists every module and no
other, every path and module the README and docs/ name exists, and the README's commands run."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from pipeline.cli import main

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
DOCS = sorted((REPO / "docs").glob("*.md"))
MAP_ROOTS = ("pipeline/", "tools/")
"""The trees docs/layout.md maps module by module."""


def _module_map() -> set[str]:
    """The files docs/layout.md's map names under :data:`MAP_ROOTS`, as repository paths."""
    text = (REPO / "docs" / "layout.md").read_text()
    block = text.split("```\n", 2)[1]
    stack: list[tuple[int, str]] = []
    out: set[str] = set()
    for line in block.splitlines():
        if not line.strip():
            continue
        indent = len(line) - len(line.lstrip())
        name = line.split()[0]
        if indent == 0 and not line.startswith(MAP_ROOTS):
            stack = []
            if name.endswith(".py"):
                out.add(name)
            continue
        while stack and stack[-1][0] >= indent:
            stack.pop()
        if name.endswith("/"):
            stack.append((indent, name))
        elif name.endswith(".py") and stack:
            out.add("".join(folder for _, folder in stack) + name)
    return out


def _modules() -> set[str]:
    return {p.relative_to(REPO).as_posix() for root in MAP_ROOTS for p in (REPO / root).rglob("*.py")}


def test_the_module_map_lists_every_module_and_no_other():
    mapped = {m for m in _module_map() if m.startswith(MAP_ROOTS)}
    actual = {m for m in _modules() if not m.endswith("__init__.py") or m.count("/") == 1}
    missing = sorted(actual - mapped - {"tools/__init__.py"})
    stale = sorted(mapped - _modules())
    assert not missing, f"modules docs/layout.md does not list: {missing}"
    assert not stale, f"docs/layout.md lists modules that do not exist: {stale}"


PATH_PATTERN = re.compile(
    r"(?<![\w/.-])((?:docs|configs|robots|objects|examples|tools|tests|pipeline)/[\w./-]*\w)(?![\w/-])"
)
MODULE_PATTERN = re.compile(r"\b(pipeline(?:\.\w+)+|tools\.\w+)\b")


@pytest.mark.parametrize("doc", [README, *DOCS], ids=lambda p: p.name)
def test_every_path_and_module_a_page_names_exists(doc: Path):
    text = doc.read_text()
    missing = []
    for path in set(PATH_PATTERN.findall(text)):
        if "<" in path or "*" in path or path.startswith(("objects/build", "robots/build")) or path.endswith("/_data"):
            continue
        if re.match(r"robots/\w+_description/", path):  # inside example-robot-data's share, not this repository
            continue
        if not (REPO / path).exists() and not (REPO / path.rstrip(".")).exists():
            missing.append(path)
    for dotted in set(MODULE_PATTERN.findall(text)):
        parts = dotted.split(".")
        found = any(
            (REPO / Path(*parts[:k])).with_suffix(".py").is_file()
            or (REPO / Path(*parts[:k]) / "__init__.py").is_file()
            for k in range(len(parts), 0, -1)
        )
        if not found:
            missing.append(dotted)
    assert not missing, f"{doc.name} names what does not exist: {sorted(missing)}"


def _readme_commands() -> list[str]:
    """The ``pickdemo`` lines of the README's bash blocks."""
    blocks = re.findall(r"```bash\n(.*?)```", README.read_text(), re.S)
    return [line.split("#")[0].strip() for b in blocks for line in b.splitlines() if line.startswith("pickdemo ")]


def _tiny(command: str, out: Path) -> list[str]:
    """``command`` at the smallest size that still runs it, its output under ``out``."""
    args = shlex.split(command)[1:]
    for flag, small in (("--trials", "1"), ("--objects", "pliers")):
        if flag in args:
            args[args.index(flag) + 1] = small
    if "--out" in args:
        args[args.index("--out") + 1] = str(out)
    elif args[0] in ("run", "bench", "calibrate"):
        args += ["--out", str(out)]
    return args


@pytest.mark.slow
@pytest.mark.parametrize("command", _readme_commands())
def test_every_command_the_readme_shows_runs(command: str, tmp_path: Path, monkeypatch):
    monkeypatch.chdir(REPO)
    code = main(_tiny(command, tmp_path / "out"))
    assert code in (0, 1), command  # 1: the task failed (a tiny bench can); never bad input
