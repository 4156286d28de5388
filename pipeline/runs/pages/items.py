"""The trials of a bench page as (trial key, report) items: by kind, grouped, and their two
success rates (final, first attempt) with 95 % Wilson intervals (:mod:`.rates`)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from ..trial_report import ClearTrialReport, PickTrialReport, TrialReport
from .rates import Rate, rate

Item = tuple[str, TrialReport]
"""(trial key, trial report)."""
PickItem = tuple[str, PickTrialReport]
"""(trial key, a pick trial's report)."""
ClearItem = tuple[str, ClearTrialReport]
"""(trial key, a clearing scene's report)."""
I = TypeVar("I", bound=Item)  # noqa: E741 - the item type a grouping keeps


def pick_items(items: Sequence[Item]) -> list[PickItem]:
    """The pick trials of ``items``, in order."""
    return [(k, r) for k, r in items if r["kind"] == "pick"]


def clear_items(items: Sequence[Item]) -> list[ClearItem]:
    """The clearing scenes of ``items``, in order."""
    return [(k, r) for k, r in items if r["kind"] == "clear"]


def group(items: Sequence[I], key: Callable[[Any], str]) -> dict[str, list[I]]:
    out: dict[str, list[I]] = {}
    for item in items:
        out.setdefault(key(item[1]), []).append(item)
    return out


def final_rate(items: Sequence[Item]) -> Rate:
    return rate(sum(bool(r.get("success")) for _, r in items), len(items))


def first_rate(items: Sequence[Item]) -> Rate:
    return rate(sum(bool(r.get("first_attempt_success", r.get("success"))) for _, r in items), len(items))


__all__ = ["ClearItem", "I", "Item", "PickItem", "clear_items", "final_rate", "first_rate", "group", "pick_items"]
