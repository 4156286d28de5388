"""The trials of a bench, made as they are needed: ``objects x conditions x seeds`` in the order
that covers every object and condition early (all objects and conditions at one seed, then the
next seed), with a length, an index and a membership test, so a bench of ten million trials
starts at once and a resume looks at a trial's file only when its turn comes.

Every trial of a plan has its own file name (:attr:`Trial.key`): a plan whose objects or conditions
would share one (the same object given twice, two values that parse the same) is refused when it
is made, with one line naming both.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import overload

from ..errors import InputError
from .conditions import Condition
from .trial import Trial
from .trial_report import TrialKind


class TrialPlan(Sequence[Trial]):
    """``n`` seeds from ``first_seed`` for each object (a scene reference for ``kind="clear"``) under
    each condition (none: the configuration as it is), interleaved: index ``i`` is seed
    ``first_seed + i // (objects x conditions)``, then condition, then object."""

    def __init__(
        self,
        objects: Iterable[str],
        n: int,
        first_seed: int = 0,
        conditions: Sequence[Condition] = (),
        kind: TrialKind = "pick",
    ) -> None:
        self.objects = tuple(objects)
        self.n = max(0, int(n))
        self.first_seed = int(first_seed)
        self.conditions = tuple(conditions) or (None,)
        self.kind = kind
        self.per_seed = len(self.objects) * len(self.conditions)  # trials at each seed
        self._object_index = {o: k for k, o in enumerate(self.objects)}
        self._condition_index = {("" if c is None else c.name): k for k, c in enumerate(self.conditions)}
        _check_distinct(self)

    def __len__(self) -> int:
        return self.n * self.per_seed

    @overload
    def __getitem__(self, index: int) -> Trial: ...

    @overload
    def __getitem__(self, index: slice) -> list[Trial]: ...

    def __getitem__(self, index: int | slice) -> Trial | list[Trial]:
        if isinstance(index, slice):
            return [self[i] for i in range(*index.indices(len(self)))]
        i = index + len(self) if index < 0 else index
        if not 0 <= i < len(self):
            raise IndexError(f"trial {index} of {len(self)}")
        seed, rest = divmod(i, self.per_seed)
        c, o = divmod(rest, len(self.objects))
        return self._trial(self.objects[o], self.first_seed + seed, self.conditions[c])

    def __iter__(self) -> Iterator[Trial]:
        for k in range(self.n):
            for c in self.conditions:
                for o in self.objects:
                    yield self._trial(o, self.first_seed + k, c)

    def _trial(self, object_ref: str, seed: int, condition: Condition | None) -> Trial:
        if condition is None:
            return Trial(object_ref, seed, kind=self.kind)
        return Trial(object_ref, seed, condition.name, condition.overrides, self.kind)

    def index_of(self, trial: Trial) -> int | None:
        """The plan's index of ``trial`` (its object, seed, condition and kind; overrides are the
        condition's), or None if the plan does not hold it."""
        o = self._object_index.get(trial.object_ref)
        c = self._condition_index.get(trial.condition)
        k = trial.seed - self.first_seed
        if o is None or c is None or trial.kind != self.kind or not 0 <= k < self.n:
            return None
        return k * self.per_seed + c * len(self.objects) + o

    def find(self, trial: Trial) -> Trial | None:
        """The plan's own trial equal to ``trial`` but for overrides (a trial read back from its
        file has none), or None."""
        i = self.index_of(trial)
        return None if i is None else self[i]


class TrialList(Sequence[Trial]):
    """Trials given one by one (a list), with a plan's index and membership test; refused, as a
    plan is, when two of them would write one file."""

    def __init__(self, trials: Iterable[Trial]) -> None:
        self._trials = list(trials)
        self._index: dict[tuple[str, int, str, str], int] = {}
        keys: dict[str, Trial] = {}
        for k, t in enumerate(self._trials):
            other = keys.get(t.key)
            if other is not None:
                what = "is given twice" if other == t else f"and {other!r} would write the same file"
                raise InputError(f"trial {t!r} {what} ({t.key}.json): each trial needs its own file")
            keys[t.key] = t
            self._index[_identity(t)] = k

    def __len__(self) -> int:
        return len(self._trials)

    @overload
    def __getitem__(self, index: int) -> Trial: ...

    @overload
    def __getitem__(self, index: slice) -> list[Trial]: ...

    def __getitem__(self, index: int | slice) -> Trial | list[Trial]:
        return self._trials[index]

    def index_of(self, trial: Trial) -> int | None:
        """The index of ``trial`` (overrides aside), or None."""
        return self._index.get(_identity(trial))

    def find(self, trial: Trial) -> Trial | None:
        """The list's own trial equal to ``trial`` but for overrides, or None."""
        i = self.index_of(trial)
        return None if i is None else self._trials[i]


def _identity(t: Trial) -> tuple[str, int, str, str]:
    return (t.object_ref, t.seed, t.condition, t.kind)


Plan = TrialPlan | TrialList
"""What a bench runs: trials made as needed, or given one by one."""


def as_plan(trials: Plan | Iterable[Trial]) -> Plan:
    """``trials`` as a plan (a list becomes a :class:`TrialList`, checked)."""
    return trials if isinstance(trials, (TrialPlan, TrialList)) else TrialList(trials)


def trials_for(
    objects: Iterable[str],
    n: int,
    first_seed: int = 0,
    conditions: Sequence[Condition] = (),
    kind: TrialKind = "pick",
) -> TrialPlan:
    """``n`` seeds per object (per condition, if any), interleaved so partial results cover every
    object and condition (:class:`TrialPlan`); ``objects`` are scene references for ``kind="clear"``.

    Raises:
        InputError: two trials would write one file (module notes).
    """
    return TrialPlan(objects, n, first_seed, conditions, kind)


def _check_distinct(plan: TrialPlan) -> None:
    """Refuse a plan in which two trials would write one file: the same object file given twice
    (under two spellings), or two objects or conditions whose file names are the same."""
    if not plan.objects:
        return
    same_file: dict[str, str] = {}
    for ref in plan.objects:
        if plan.kind != "pick" or not Path(ref).suffix:
            continue
        real = os.path.realpath(ref)
        if real in same_file and same_file[real] != ref:
            raise InputError(f"objects {same_file[real]!r} and {ref!r} are the same file: give it once")
        same_file[real] = ref
    seen: dict[str, tuple[str, str]] = {}
    for c in plan.conditions:
        for ref in plan.objects:
            trial = plan._trial(ref, plan.first_seed, c)
            name = "" if c is None else c.name
            other = seen.get(trial.key)
            if other is not None:
                what = (
                    f"object {ref!r} is given twice"
                    if other == (ref, name)
                    else f"{_shown(other)} and {_shown((ref, name))} would write the same trial files ({trial.key}.json)"
                )
                raise InputError(f"{what}: each trial needs its own file")
            seen[trial.key] = (ref, name)


def _shown(pair: tuple[str, str]) -> str:
    ref, condition = pair
    return f"{ref!r} under {condition!r}" if condition else repr(ref)


__all__ = ["Plan", "TrialList", "TrialPlan", "as_plan", "trials_for"]
