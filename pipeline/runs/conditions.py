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

from dataclasses import dataclass

from pydantic import ValidationError

from ..errors import InputError
from ..settings import FaultSettings

CLEAN = "none"
ALL = "all"


@dataclass(frozen=True)
class Condition:
    """A named set of fault levels: ``overrides`` are (fault key, value) pairs."""

    name: str
    overrides: tuple[tuple[str, float], ...]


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
            out += [Condition(n, tuple(v.items())) for n, v in faults.presets.items()]
        elif "=" in item:
            key, _, levels = item.partition("=")
            key = key.strip().removeprefix("faults.")
            if key not in keys:
                raise InputError(f"--faults {item}: unknown fault {key!r} (faults: {', '.join(keys)})")
            for level in levels.split("/"):
                value = _number(level.strip(), item)
                out.append(Condition(f"{key}={value:g}", ((key, value),)))
        elif item in faults.presets:
            out.append(Condition(item, tuple(faults.presets[item].items())))
        else:
            names = ", ".join([*faults.presets, ALL, CLEAN])
            raise InputError(f"--faults {item}: no such preset (presets: {names}; or KEY=LEVEL)")
    seen: set[str] = set()
    for c in out:
        if c.name in seen:
            raise InputError(f"--faults: condition {c.name!r} given twice")
        seen.add(c.name)
        try:
            FaultSettings.model_validate(faults.model_dump() | dict(c.overrides))
        except ValidationError as exc:
            err = exc.errors()[0]
            where = ".".join(str(p) for p in err["loc"])
            raise InputError(f"--faults {c.name}: {where}: {err['msg']}") from None
    return out


__all__ = ["ALL", "CLEAN", "Condition", "parse_conditions"]
