"""What the fingers sense of the held object, and the cycle's four checks on it.

A real cell knows its finger encoders (the pad gap) and the load its finger joints carry; it does
not know the object's pose. The checks read only those, never the simulator's truth:

* :class:`DescentCheck`, on the way down: open fingers pushed off their opening by more than
  ``motion.bump_gap_m`` came down on the object (a part the image showed beside the jaws, or under
  them); the descent stops there, the hand rises and goes home, and the cycle looks again and grasps
  elsewhere, as after a failed grasp.
* :class:`TurnCheck`, the place turn made right after the lift. An object that turns with the pads
  leaves their gap as it was (the grip is rigid); one the pads rub round pushes them apart or lets
  them close, by the change of its section's width with the angle. In Bullet this is what a file
  whose inertia about the vertical is zero or huge does (public collections: ``izz = 0``): it cannot
  turn, the pads slide round it. Over ``motion.turn_slip_gap_m`` the object is set back down where
  it was lifted, to be seen again and placed without the turn.
* :class:`CarryCheck`, after the transport: pads that closed by more than ``motion.drop_gap_m``
  and no longer carry its weight (the load rule of the release check) lost the object on the way
  (its swing pulled it out of the grip), and pads nearer than ``motion.empty_gap_m`` hold nothing
  between their faces (a sliver pinched at their edges falls on the way); the arm goes home and the cycle looks and grasps again, as after a failed grasp.
* :class:`ReleaseCheck`, after the release. The retreat's first ``motion.release_check_m`` ends with
  the fingers' vertical load read: still above ``motion.release_load_fraction`` of the weight they
  held, or ``motion.release_load_min_n``, the object has not left them (pinched or wedged). The hand goes back down, opens to its full
  width, turns ``motion.release_shake_deg`` each way and checks again, up to
  ``motion.release_retries`` times; an object that never leaves is reported, not carried off unseen.

They are filled in by the plan's tails as the executor reaches them
(:mod:`pipeline.task.cycle_tails`) and reported in the score (``place_turn``, ``carry``,
``release``; :class:`HandChecks`). Gaps in metres, loads in newtons, angles in radians inside, degrees in ``to_json``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

BUMPED = "the open fingers came down on the object"
TURNED = "turned in the pads at the lift"
DROPPED = "dropped in the transport"
EMPTY = "nothing between the pads after the transport"
"""How the failure reason of an attempt a check stopped starts (:func:`check_failure`): after each
the cycle looks again; after ``BUMPED`` it grasps elsewhere (away from that grasp, as after a failed
grasp). The bench's table and summary count set-backs (``TURNED``) and drops by them."""


def carries(load_n: float, held_n: float | None, fraction: float, min_n: float) -> bool:
    """Whether fingers that read ``load_n`` (their vertical load less their own weight, N) still carry
    the object that weighed ``held_n`` at the hold: above ``fraction`` of it, or ``min_n``, whatever
    it weighed (a weight read as none, an object hanging off a pad, still has the least load)."""
    share = fraction * held_n if held_n is not None and held_n > 0.0 else 0.0
    return load_n > max(share, min_n)


@dataclass
class DescentCheck:
    """Whether the open fingers came down on the object, from the pad gap on the way down.

    Attributes:
        gap_change_m: the gap at the descent's end less at its start, m (None until it ran).
        bumped: the descent stopped on the fingers being pushed (``motion.bump_gap_m``).
    """

    gap_change_m: float | None = None
    bumped: bool = False

    def judge(self, gap_change_m: float | None, bumped: bool) -> bool:
        """Record the gap change over the descent and whether it stopped on a bump; that verdict."""
        self.gap_change_m, self.bumped = gap_change_m, bumped
        return bumped

    def to_json(self) -> dict:
        return {"gap_change_mm": None if self.gap_change_m is None else self.gap_change_m * 1000, "bumped": self.bumped}


@dataclass
class TurnCheck:
    """The place turn made at the lift, and what the finger encoders said of it.

    Attributes:
        turn_rad: the tool's turn about the vertical, rad.
        slip_gap_m: a pad gap change over the turn and the hold larger than this says the object
            turned in the pads instead of with them (``motion.turn_slip_gap_m``).
        gap_change_m: the change measured (None until the hold has run).
        slipped: whether it exceeded ``slip_gap_m``: the object was then set back down where it was
            lifted, to be grasped again and placed without the turn.
    """

    turn_rad: float
    slip_gap_m: float
    gap_change_m: float | None = None
    slipped: bool = False

    def judge(self, gap_change_m: float | None) -> bool:
        """Record the gap change over the turn and the hold; whether the object turned in the pads."""
        self.gap_change_m = gap_change_m
        self.slipped = gap_change_m is not None and abs(gap_change_m) > self.slip_gap_m
        return self.slipped

    def to_json(self) -> dict:
        return {
            "turn_deg": math.degrees(self.turn_rad),
            "gap_change_mm": None if self.gap_change_m is None else self.gap_change_m * 1000,
            "slipped": self.slipped,
        }


@dataclass
class CarryCheck:
    """Whether the transport lost the object, from the pad gap.

    Attributes:
        drop_gap_m: pads that closed by more than this over the transport dropped it (``motion.drop_gap_m``).
        empty_gap_m: pads nearer than this at its end hold nothing (``motion.empty_gap_m``).
        load_fraction, load_min_n: the fingers still carry it above this share of the weight held
            or this many newtons (``motion.release_load_fraction``, ``release_load_min_n``).
        gap_change_m: the change measured (None until the transport has run).
        gap_m: the gap at its end.
        dropped: whether it was lost.
    """

    drop_gap_m: float
    empty_gap_m: float
    load_fraction: float
    load_min_n: float
    gap_change_m: float | None = None
    gap_m: float | None = None
    load_n: float | None = None
    dropped: bool = False

    def judge(self, gap_change_m: float | None, gap_m: float, load_n: float | None, held_n: float | None) -> bool:
        """Record the gap change over the transport, the gap and the fingers' load at its end;
        whether the object was lost: the pads met, or they closed and no longer carry its weight
        (at most ``load_fraction`` of the weight held, or ``load_min_n``: an object that turned in
        the pads on the way closes them too, and is still there)."""
        self.gap_change_m, self.gap_m, self.load_n = gap_change_m, gap_m, load_n
        carrying = load_n is None or carries(load_n, held_n, self.load_fraction, self.load_min_n)
        closed = gap_change_m is not None and gap_change_m < -self.drop_gap_m
        self.dropped = gap_m < self.empty_gap_m or (closed and not carrying)
        return self.dropped

    def to_json(self) -> dict:
        return {
            "gap_change_mm": None if self.gap_change_m is None else self.gap_change_m * 1000,
            "gap_mm": None if self.gap_m is None else self.gap_m * 1000,
            "load_n": self.load_n,
            "dropped": self.dropped,
        }


@dataclass
class ReleaseCheck:
    """Whether the object left the fingers after the release, from their load on the way up.

    Attributes:
        load_fraction: a load above this share of the weight held means it is still in the hand
            (``motion.release_load_fraction``) ...
        load_min_n: ... or above this many newtons, whatever was held (``motion.release_load_min_n``:
            the held weight is read at the end of a move, and an object hanging off a pad can read
            as none; an empty hand reads well under a millinewton).
        retries: how often the hand may go back down, open wide and shake (``motion.release_retries``).
        loads_n: the load read at each check, N (the fingers' vertical load less their own weight).
        held_n: the weight held at the end of the carry, N (None: not known).
        verdicts: at each check, whether the object was still in the hand.
    """

    load_fraction: float
    load_min_n: float
    retries: int
    loads_n: list[float] = field(default_factory=list)
    held_n: float | None = None
    verdicts: list[bool] = field(default_factory=list)

    def still_held(self, load_n: float | None, held_n: float | None) -> bool:
        """Record one reading; whether the object is still in the hand (False without a reading)."""
        if load_n is None:
            return False
        self.loads_n.append(load_n)
        self.held_n = held_n
        self.verdicts.append(carries(load_n, held_n, self.load_fraction, self.load_min_n))
        return self.verdicts[-1]

    @property
    def held_after_release(self) -> bool:
        """The first check found the object still in the hand."""
        return bool(self.verdicts) and self.verdicts[0]

    @property
    def freed(self) -> bool:
        """The last check found the hand empty."""
        return bool(self.verdicts) and not self.verdicts[-1]

    def to_json(self) -> dict:
        return {
            "held_after_release": self.held_after_release,
            "freed": self.freed,
            "shakes": max(len(self.loads_n) - 1, 0),
            "loads_n": list(self.loads_n),
            "held_n": self.held_n,
        }


def check_failure(descent: DescentCheck | None, turn: TurnCheck | None, carry: CarryCheck | None) -> str | None:
    """The failure reason of an attempt that one of the checks stopped (None: none did)."""
    if descent is not None and descent.bumped:
        return (
            f"{BUMPED} (pushed {1000 * abs(descent.gap_change_m or 0.0):.0f} mm off their opening): up, to look again"
        )
    if turn is not None and turn.slipped:
        gap = 1000 * (turn.gap_change_m or 0.0)
        return f"{TURNED} (gap {gap:+.1f} mm): set back down, to be grasped again and placed without the turn"
    if carry is not None and carry.dropped:
        closed = -(carry.gap_change_m or 0.0)
        if closed > carry.drop_gap_m:
            return f"{DROPPED} (the pads closed {1000 * closed:.0f} mm)"
        return f"{EMPTY} (gap {1000 * (carry.gap_m or 0.0):.1f} mm)"
    return None


@dataclass(frozen=True)
class HandChecks:
    """What a cycle's checks found, JSON-ready (None: that check was not reached or not made)."""

    place_turn: dict | None = None
    carry: dict | None = None
    release: dict | None = None

    @classmethod
    def of(cls, turn: TurnCheck | None, carry: CarryCheck | None, release: ReleaseCheck | None) -> HandChecks:
        return cls(
            None if turn is None else turn.to_json(),
            None if carry is None or carry.gap_change_m is None else carry.to_json(),
            None if release is None or not release.loads_n else release.to_json(),
        )
