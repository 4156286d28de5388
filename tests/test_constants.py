"""Every tunable number lives in configs/default.yaml; what stays a named constant in the code says
why beside it (docs/configuration.md): a docstring after it or after its group, or a comment on it
or over its group (a group: assignments on consecutive lines)."""

from __future__ import annotations

import ast
from pathlib import Path

import pipeline

ROOT = Path(pipeline.__file__).resolve().parent


def _numeric(node: ast.expr | None) -> bool:
    """A number, a sum or product of numbers, or a tuple of them."""
    if isinstance(node, ast.Constant):
        return isinstance(node.value, int | float) and not isinstance(node.value, bool)
    if isinstance(node, ast.UnaryOp):
        return _numeric(node.operand)
    if isinstance(node, ast.BinOp):
        return _numeric(node.left) and _numeric(node.right)
    if isinstance(node, ast.Tuple | ast.List):
        return bool(node.elts) and all(_numeric(e) for e in node.elts)
    return False


def _is_docstring(node: ast.stmt) -> bool:
    return isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant) and isinstance(node.value.value, str)


def _unexplained(path: Path) -> list[str]:
    """``NAME (line N)`` of each module-level numeric constant in ``path`` with no reason beside it."""
    lines = path.read_text(encoding="utf-8").splitlines()
    body = ast.parse("\n".join(lines)).body
    out = []
    for i, node in enumerate(body):
        if not isinstance(node, ast.Assign | ast.AnnAssign) or not _numeric(node.value):
            continue
        targets = node.targets if isinstance(node, ast.Assign) else [node.target]
        names = [t.id for t in targets if isinstance(t, ast.Name)]
        if not names or not all(n.lstrip("_").isupper() for n in names):
            continue
        own = any("#" in lines[k - 1] for k in range(node.lineno, (node.end_lineno or node.lineno) + 1))
        block = []  # the lines above it, up to a blank line
        for k in range(node.lineno - 2, -1, -1):
            if not lines[k].strip():
                break
            block.append(lines[k])
        above = any(line.lstrip().startswith("#") for line in block)
        after = i + 1
        while after < len(body) and isinstance(body[after], ast.Assign | ast.AnnAssign):
            if body[after].lineno != body[after - 1].end_lineno + 1:  # type: ignore[operator]
                break
            after += 1
        group_doc = (
            after < len(body) and _is_docstring(body[after]) and body[after].lineno == body[after - 1].end_lineno + 1
        )  # type: ignore[operator]
        doc = i + 1 < len(body) and _is_docstring(body[i + 1])
        if not (own or doc or group_doc or above):
            out.append(f"{names[0]} (line {node.lineno})")
    return out


def test_every_named_number_says_why_it_is_not_a_setting():
    missing = {
        path.relative_to(ROOT.parent).as_posix(): bad
        for path in sorted(ROOT.rglob("*.py"))
        if (bad := _unexplained(path))
    }
    assert not missing, f"named numbers without a reason (a docstring or a comment beside them): {missing}"


def test_the_check_finds_an_unexplained_number(tmp_path):
    module = tmp_path / "m.py"
    module.write_text(
        'A_M = 0.1\n"""Why."""\n\n# why both\nB = 1\nC = 2\n\nD = 3\n\nE = (1, 2)  # why\nF = 4\nG = 5\n"""why F and G"""\n'
    )
    assert _unexplained(module) == ["D (line 8)"]
