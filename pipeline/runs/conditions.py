"""Fault conditions of a bench: ``pickdemo bench --faults SPEC``.

``SPEC`` is a comma-separated list; each item gives one or more conditions:

* ``none``: no fault (the clean cycle, for comparison);
* ``NAME``: a preset of ``faults.presets`` (e.g. ``camera_pose``: 3 mm and 0.5 deg);
* ``all``: every preset, in the config's order;
* ``KEY=V``: one fault key of the ``faults`` section at that level (e.g. ``rgb_noise_sigma=8``);
* ``KEY=V1/V2/...``: a grid, one condition per level.

Each condition runs every (object, seed) of the bench with its faults set over the configuration's
own ``faults`` section; a condition's name is the preset's or ``KEY=V``.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

from pydantic import ValidationError

from ..errors import ConfigError, InputError
from ..settings import FaultSettings, Settings, parse_yaml, validate_settings

CLEAN = "none"
ALL = "all"


@dataclass(frozen=True)
class Condition:
    """A named set of settings: ``overrides`` are (dotted settings key, value) pairs."""

    name: str
    overrides: tuple[tuple[str, Any], ...]


def _faults(values: dict[str, float]) -> tuple[tuple[str, Any], ...]:
    return tuple((f"faults.{k}", v) for k, v in values.items())


def parse_grid(spec: str, settings: Settings) -> list[Condition]:
    """``KEY=V1,V2,...`` (``bench --grid``): one condition per value of one setting, each value read
    as YAML and the settings validated with it.

    Raises:
        InputError: no ``=``, no value, a repeated value, or a value the settings refuse.
    """
    key, sep, values = spec.partition("=")
    key = key.strip()
    if not sep or not key or not values.strip():
        raise InputError(f"--grid {spec!r}: give KEY=V1,V2,... (e.g. detector.grade_deg=1,2,5,10,20)")
    data = settings.model_dump(mode="json")
    out: list[Condition] = []
    for text in (v.strip() for v in values.split(",")):
        if not text:
            raise InputError(f"--grid {spec!r}: an empty value between commas")
        if key == ROBOT_KEY:
            out.append(_robot_condition(data, text, out))
            continue
        try:
            trial = validate_settings(with_values(data, [(key, parse_yaml(text))]))
        except (ConfigError, KeyError, TypeError) as exc:
            raise InputError(f"--grid {key}={text}: {exc}") from None
        value = _get(trial.model_dump(mode="json"), key)
        if key == DETECTOR_KEY:
            from ..detector.seam import load_detector

            load_detector(value)  # a detector that cannot be loaded: exit 2 before any trial
        name = f"{key}={_shown(value)}"  # the value as parsed: 5 and +5 are one value
        if any(c.name == name for c in out):
            raise InputError(f"--grid {key}: {text!r} is a value given before ({name}): each value once")
        out.append(Condition(name, ((key, value),)))
    return out


DETECTOR_KEY = "task.detector"
"""``--grid task.detector=paper,pca,...``: each detector is loaded once at the start (a bad one exits 2)."""
ROBOT_KEY = "robot"
"""``--grid robot=panda,ur5,...``: one condition per robot (a shipped name or a spec path)."""


def _robot_condition(data: dict, text: str, before: list[Condition]) -> Condition:
    """The condition of one robot of ``--grid robot=...``: its spec file and its cell's overrides
    (in a grid the robot's cell is set over the configuration, ``--set`` included)."""
    from ..robot.spec import load_spec, robot_path

    try:
        path = robot_path(text)
        pairs: list[tuple[str, Any]] = [("robot.description", path), *load_spec(path).cell.items()]
        validate_settings(with_values(data, pairs))
    except (ConfigError, KeyError, TypeError) as exc:
        raise InputError(f"--grid robot={text}: {exc}") from None
    name = f"{ROBOT_KEY}={text}"
    if any(c.name == name for c in before):
        raise InputError(f"--grid: {name} given twice")
    return Condition(name, tuple(pairs))


def with_values(data: dict, pairs: Iterable[tuple[str, Any]]) -> dict:
    """A deep copy of settings ``data`` with each (dotted key, value) of ``pairs`` set; KeyError
    for a key that is not a setting."""
    out = copy.deepcopy(data)
    for key, value in pairs:
        *path, last = key.split(".")
        node = out
        for part in path:
            if not isinstance(node.get(part), dict):
                raise KeyError(f"no setting {key!r}")
            node = node[part]
        if last not in node:
            raise KeyError(f"no setting {key!r}")
        node[last] = value
    return out


def _shown(value: Any) -> str:
    """A setting's value as a condition names it: a number as ``%g`` would print it unless that
    loses digits (``5.0`` is ``5``, ``0.1`` is ``0.1``), a string as it is, else compact JSON."""
    if isinstance(value, bool) or value is None:
        return json.dumps(value)
    if isinstance(value, (int, float)):
        short = f"{value:g}"
        return short if float(short) == value else repr(value)
    if isinstance(value, str):
        return value
    return json.dumps(value, separators=(",", ":"), sort_keys=True)


def _get(data: dict, key: str) -> Any:
    node: Any = data
    for part in key.split("."):
        node = node[part]
    return node


def _number(text: str, where: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise InputError(f"--faults {where}: {text!r} is not a number") from None


def parse_conditions(spec: str, faults: FaultSettings) -> list[Condition]:
    """The conditions ``spec`` names (module notes), each checked against ``faults``' ranges.

    Raises:
        InputError: an unknown preset or key, a bad number, a level out of range, or a repeat.
    """
    keys = [k for k in type(faults).model_fields if k != "presets"]
    out: list[Condition] = []
    items = [s.strip() for s in spec.split(",")]
    if not any(items):
        raise InputError("--faults: give at least one condition (a preset, KEY=LEVEL, all or none)")
    for item in items:
        if not item:
            raise InputError(f"--faults {spec!r}: an empty item between commas")
        if item == CLEAN:
            out.append(Condition(CLEAN, ()))
        elif item == ALL:
            out += [Condition(n, _faults(v)) for n, v in faults.presets.items()]
        elif "=" in item:
            key, _, levels = item.partition("=")
            key = key.strip().removeprefix("faults.")
            if key not in keys:
                raise InputError(f"--faults {item}: unknown fault {key!r} (faults: {', '.join(keys)})")
            for level in levels.split("/"):
                value = _number(level.strip(), item)
                out.append(Condition(f"{key}={value:g}", ((f"faults.{key}", value),)))
        elif item in faults.presets:
            out.append(Condition(item, _faults(faults.presets[item])))
        else:
            names = ", ".join([*faults.presets, ALL, CLEAN])
            raise InputError(f"--faults {item}: no such preset (presets: {names}; or KEY=LEVEL)")
    seen: set[str] = set()
    for c in out:
        if c.name in seen:
            raise InputError(f"--faults: condition {c.name!r} given twice")
        seen.add(c.name)
        try:
            FaultSettings.model_validate(faults.model_dump() | {k.removeprefix("faults."): v for k, v in c.overrides})
        except ValidationError as exc:
            err = exc.errors()[0]
            where = ".".join(str(p) for p in err["loc"])
            raise InputError(f"--faults {c.name}: {where}: {err['msg']}") from None
    return out


__all__ = ["ALL", "CLEAN", "Condition", "parse_conditions", "parse_grid", "with_values"]
