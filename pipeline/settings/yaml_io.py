"""Reading YAML within limits: a user's file (size, encoding) and its document (size, aliases, depth).

Used for configs, object specs and robot descriptions alike; a limit broken is a
:class:`YamlLimitError` (a ``yaml.YAMLError``), and :func:`yaml_problem` words either for one line.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ..errors import ConfigError

_YAML_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml's parser when built in: ~10x faster

MAX_YAML_BYTES = 1_000_000
"""The largest YAML file (config, object spec, robot description) or ``--set`` value read, bytes."""
MAX_YAML_VALUES = 100_000
"""The most values (mappings, lists, scalars) a YAML document may hold once its aliases are expanded."""
MAX_YAML_DEPTH = 64
"""The deepest nesting of mappings and lists in a YAML document."""


class YamlLimitError(yaml.YAMLError):
    """A YAML document over one of the limits above (size, alias expansion, nesting)."""


def _expanded_size(root: yaml.Node) -> int:
    """How many values ``root`` holds with every alias expanded, without expanding anything:
    each distinct node is counted once and its size reused where an alias repeats it."""
    sizes: dict[int, int] = {}
    active: set[int] = set()

    def size(node: yaml.Node, depth: int) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in active:
            raise YamlLimitError("a recursive alias (an anchor used inside itself)")
        if depth > MAX_YAML_DEPTH:
            raise YamlLimitError(f"nested deeper than {MAX_YAML_DEPTH} levels")
        active.add(key)
        total = 1
        if isinstance(node, yaml.MappingNode):
            total += sum(size(k, depth + 1) + size(v, depth + 1) for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            total += sum(size(c, depth + 1) for c in node.value)
        active.discard(key)
        if total > MAX_YAML_VALUES:
            raise YamlLimitError(f"aliases expand it to more than {MAX_YAML_VALUES} values")
        sizes[key] = total
        return total

    return size(root, 0)


def parse_yaml(text: str) -> Any:
    """``yaml.safe_load`` with libyaml's C parser where available, within limits: at most
    :data:`MAX_YAML_BYTES` characters, :data:`MAX_YAML_VALUES` values with aliases expanded (no
    "billion laughs"), :data:`MAX_YAML_DEPTH` levels, no recursive alias.

    Raises:
        YamlLimitError: over a limit (a ``yaml.YAMLError``).
        yaml.YAMLError: not valid YAML.
    """
    if len(text) > MAX_YAML_BYTES:
        raise YamlLimitError(f"larger than {MAX_YAML_BYTES // 1_000_000} MB")
    loader = _YAML_LOADER(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        _expanded_size(node)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def read_text_file(path: Path, what: str, error: type[Exception] = ConfigError) -> str:
    """The UTF-8 text of a user's file of at most :data:`MAX_YAML_BYTES` bytes; ``error`` (exit 2)
    when it is missing, a folder, unreadable, too large or not UTF-8. ``what`` names it in the message."""
    if path.is_dir():
        raise error(f"{what} {path} is a folder, not a file")
    if not path.is_file():
        raise error(f"{what} not found: {path}")
    try:
        with path.open("rb") as f:
            raw = f.read(MAX_YAML_BYTES + 1)
    except OSError as exc:
        raise error(f"cannot read {what} {path}: {exc.strerror}") from None
    if len(raw) > MAX_YAML_BYTES:
        raise error(f"{what} {path} is larger than {MAX_YAML_BYTES // 1_000_000} MB")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{what} {path} is not UTF-8 text (byte {exc.start})") from None


def yaml_problem(exc: yaml.YAMLError) -> str:
    """What is wrong with a YAML text, for a one-line message: the limit it breaks, or
    ``not valid YAML`` with the line of the problem."""
    if isinstance(exc, YamlLimitError):
        return f"refused: {exc}"
    mark = getattr(exc, "problem_mark", None)
    return "is not valid YAML" + (f" (line {mark.line + 1})" if mark is not None else "")


def _read_yaml(path: Path) -> dict[str, Any]:
    text = read_text_file(path, "config file")
    try:
        data = parse_yaml(text) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} {yaml_problem(exc)}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path} must hold a mapping of sections")
    return data
