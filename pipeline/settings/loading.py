"""Loading: the defaults, a user's config merged over them, ``--set`` overrides, validation, and the
one-line message a validation error becomes.
"""

from __future__ import annotations

import copy
import reprlib
from pathlib import Path
from typing import Any

import yaml
from pydantic import AliasChoices, BaseModel, ValidationError

from .. import resources
from ..errors import ConfigError
from .model import Settings
from .yaml_io import YamlLimitError, _read_yaml, parse_yaml, read_text_file

DEFAULT_CONFIG_PARTS = ("configs", "default.yaml")
"""The default config inside the shipped data (:mod:`pipeline.resources`)."""


def default_config() -> Path:
    """The shipped ``configs/default.yaml`` (``ConfigError`` if the install lacks its data)."""
    try:
        return resources.data_path(*DEFAULT_CONFIG_PARTS)
    except resources.DataNotFound as exc:
        raise ConfigError(str(exc)) from None


_SHOWN = reprlib.Repr()
_SHOWN.maxstring = _SHOWN.maxother = 60
_SHOWN.maxlist = _SHOWN.maxtuple = 6
_SHOWN.maxdict = 4
_SHOWN.maxlevel = 2
MAX_MESSAGE_CHARS = 300
"""A config error's one line is cut to this many characters (a value shown in it is already short)."""


def shown(value: Any) -> str:
    """A short repr of a user's value for a one-line message: long strings and big or deep
    containers are cut (``...``), never expanded."""
    return _SHOWN.repr(value)


def _did_you_mean(loc: tuple[Any, ...]) -> str:
    """``" (did you mean detector.grade_deg?)"``: the closest key of the section an unknown key was
    given in, if one is close; else ``""``."""
    import difflib

    model: Any = Settings
    for part in loc[:-1]:
        field = getattr(model, "model_fields", {}).get(part)
        if field is None or not isinstance(field.annotation, type) or not issubclass(field.annotation, BaseModel):
            return ""
        model = field.annotation
    close = difflib.get_close_matches(str(loc[-1]), list(getattr(model, "model_fields", {})), n=1, cutoff=0.6)
    return (
        f" (did you mean {'.'.join(str(p) for p in loc[:-1]) + '.' if len(loc) > 1 else ''}{close[0]}?)"
        if close
        else ""
    )


def _format_error(err: ValidationError) -> str:
    first = err.errors(include_url=False, include_context=False)[0]
    loc = ".".join(str(p)[:60] for p in first["loc"])
    text = _format_first(first, loc)
    return text if len(text) <= MAX_MESSAGE_CHARS else text[: MAX_MESSAGE_CHARS - 3] + "..."


def _format_first(first: Any, loc: str) -> str:
    if first["type"] == "extra_forbidden":
        return f"{loc}: unknown key" + _did_you_mean(first["loc"])
    if first["type"] == "missing":
        if first["loc"] and isinstance(first["loc"][-1], int):  # a tuple short of values
            parent = ".".join(str(p) for p in first["loc"][:-1])
            return f"{parent}: too few values (no item {first['loc'][-1]}; values count from 0)"
        return f"{loc}: missing key"
    msg = first["msg"].removeprefix("Value error, ")
    if first["type"] in ("value_error", "assertion_error"):
        # Cross-field checks name their own key first: "pmin_pct = 95: must be ...".
        return f"{loc}.{msg}" if loc else msg
    value = first.get("input")
    value_text = f" = {shown(value)}" if not isinstance(value, dict) else ""
    return f"{loc}{value_text}: {msg}"


def _aliases(model: type[BaseModel]) -> dict[str, str]:
    """Alternative key -> field name for one section model (e.g. the paper's ``grade``)."""
    out: dict[str, str] = {}
    for name, info in model.model_fields.items():
        alias = info.validation_alias
        if isinstance(alias, AliasChoices):
            out.update({a: name for a in alias.choices if isinstance(a, str) and a != name})
    return out


def _section_model(parts: list[str]) -> type[BaseModel] | None:
    model: type[BaseModel] = Settings
    for part in parts:
        info = model.model_fields.get(part)
        ann = info.annotation if info is not None else None
        if not (isinstance(ann, type) and issubclass(ann, BaseModel)):
            return None
        model = ann
    return model


def _canonical_keys(data: dict[str, Any], parts: list[str] | None = None) -> None:
    """Rename alias keys to field names in place, section by section."""
    parts = parts or []
    model = _section_model(parts)
    if model is None:
        return
    aliases = _aliases(model)
    for key in list(data):
        if key in aliases:
            data[aliases[key]] = data.pop(key)
    for key, value in data.items():
        if isinstance(value, dict):
            _canonical_keys(value, parts + [key])


def _apply_override(data: dict[str, Any], item: str) -> None:
    key, sep, raw = item.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {shown(item)}: expected section.key=value")
    if len(item) > 10_000:
        raise ConfigError(f"--set {shown(key)}: value too long ({len(raw)} characters; at most 10000)")
    parts = [p.strip() for p in key.strip().split(".")]
    if not all(parts):
        raise ConfigError(f"--set {shown(key)}: empty key between dots")
    node = data
    for part in parts[:-1]:
        child = node.setdefault(part, {})
        if child is None:  # a null entry (e.g. objects.pose) set key by key
            child = node[part] = {}
        if not isinstance(child, dict):
            raise ConfigError(f"--set {key}: {part} is not a section")
        node = child
    model = _section_model(parts[:-1])
    leaf = _aliases(model).get(parts[-1], parts[-1]) if model is not None else parts[-1]
    try:
        node[leaf] = parse_yaml(raw) if raw.strip() else None
    except YamlLimitError as exc:
        raise ConfigError(f"--set {key}: value refused: {exc}") from None
    except yaml.YAMLError:
        raise ConfigError(f"--set {key}: cannot parse value {shown(raw)}") from None


def _merge(base: dict[str, Any], user: dict[str, Any]) -> None:
    """Merge ``user`` into ``base`` in place, key by key: mappings recursively, any other value replaces."""
    for key, value in user.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            _merge(base[key], value)
        else:
            base[key] = value


def load_settings(
    path: str | Path | None = None, overrides: list[str] | tuple[str, ...] = (), defaults: str | Path | None = None
) -> Settings:
    """The defaults (``configs/default.yaml``), a user config ``path`` merged over them key by key,
    then the ``--set`` overrides; validated.

    A user config needs only the keys it changes (``detector: {grade_deg: 10}`` is a whole file);
    ``defaults`` (the shipped ``configs/default.yaml`` unless given) must set every key.

    Raises:
        ConfigError: missing or unreadable file, unknown or missing key, value out of range.
    """
    defaults = default_config() if defaults is None else Path(defaults)
    data = _read_yaml(defaults)
    _canonical_keys(data)
    user: dict[str, Any] = {}
    if path is not None:
        path = resources.user_or_shipped(path)  # a shipped config (configs/...) from anywhere
    if path is not None and Path(path).resolve() != defaults.resolve():
        user = _read_yaml(Path(path))
        _canonical_keys(user)
    merged = copy.deepcopy(data)
    _merge(merged, user)
    for item in overrides:
        _apply_override(merged, item)
    cell = _robot_cell(merged)
    if not cell:
        return validate_settings(merged)
    # The robot's own cell (its table, camera, place spot) sits between the defaults and the user's.
    _merge(data, cell)
    _merge(data, user)
    for item in overrides:
        _apply_override(data, item)
    return validate_settings(data)


def _robot_cell(data: dict[str, Any]) -> dict[str, Any]:
    """The ``cell`` overrides of the robot spec that ``data`` names (``robot.description``), as a
    nested mapping (dotted keys split); empty when there are none or the spec cannot be read (the
    robot's loader, :mod:`pipeline.robot.spec`, reports a bad spec when the robot is built)."""
    robot = data.get("robot")
    description = robot.get("description") if isinstance(robot, dict) else None
    if not isinstance(description, str):
        return {}
    path = resources.locate(description)
    try:
        spec = parse_yaml(read_text_file(path, "robot description")) if path.is_file() else None
    except (ConfigError, yaml.YAMLError):
        return {}
    cell = spec.get("cell") if isinstance(spec, dict) else None
    if not isinstance(cell, dict):
        return {}
    nested: dict[str, Any] = {}
    for key, value in cell.items():
        *parts, last = str(key).split(".")
        node = nested
        for part in parts:
            child = node.setdefault(part, {})
            if not isinstance(child, dict):
                raise ConfigError(f"robot description {path.name}: cell.{key}: {part} is not a section")
            node = child
        node[last] = copy.deepcopy(value)
    return nested


def validate_settings(data: dict[str, Any]) -> Settings:
    """Validate a plain mapping into :class:`Settings` (``ConfigError`` on failure)."""
    try:
        return Settings.model_validate(data)
    except ValidationError as err:
        raise ConfigError(_format_error(err)) from None
