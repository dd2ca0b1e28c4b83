"""Flaws: what is still wrong or open in a partial plan, and which comes next.

* :class:`ReservoirFlaw` — a reservoir level falls short on a state variable.
* :class:`ChoiceFlaw` — a "pick k of n" choice still open.
* :class:`GoalFlaw` — an open goal (a token not yet placed).

Overlaps and unsupported transitions never stay in the database: a token is
placed *into a lane position* and the transition time to and from its
neighbours is posted in the same step (those flaws have exactly one resolver,
so resolving them at once loses nothing), and a transition that is not allowed
makes the placement fail.

Detection is incremental where it matters: goals are kept on a sorted agenda
(:class:`timelines.plan.Agenda`) and choices in a tuple; only reservoirs are
re-evaluated, O(tokens on the timeline) each, and only when their timeline
changed (levels and the first shortfall are cached under its stamp).
"""

from __future__ import annotations

from dataclasses import dataclass

from .plan import OPTIONAL, REQUIRED, SLAVE, OpenChoice, OpenGoal, PlanDB
from .reservoir import Violation, cached_violation, level_cache


@dataclass(frozen=True, slots=True)
class ReservoirFlaw:
    violation: Violation
    kind: str = "reservoir"


@dataclass(frozen=True, slots=True)
class ChoiceFlaw:
    choice: OpenChoice
    kind: str = "choice"


@dataclass(frozen=True, slots=True)
class GoalFlaw:
    open: OpenGoal
    kind: str = "goal"


Flaw = ReservoirFlaw | ChoiceFlaw | GoalFlaw


def reservoir_flaws(db: PlanDB) -> list[ReservoirFlaw]:
    """The first violation on each timeline that carries a reservoir.

    O(timelines with reservoirs) when nothing changed; a node re-evaluates only
    the timelines it changed.
    """
    out = []
    cache = level_cache(db)
    for tl in db.reservoirs:
        v = cached_violation(db, tl, cache)
        if v is not None:
            out.append(ReservoirFlaw(v))
    return out


def first_reservoir_flaw(db: PlanDB) -> ReservoirFlaw | None:
    """The first of :func:`reservoir_flaws` (``None``: no shortfall anywhere).
    O(timelines with reservoirs): each timeline's violation is computed once
    per lane content."""
    cache = level_cache(db)
    for tl in db.reservoirs:
        v = cached_violation(db, tl, cache)
        if v is not None:
            return ReservoirFlaw(v)
    return None


def select_flaw(db: PlanDB) -> Flaw | None:
    """The next flaw to work on, or ``None`` when the plan is complete.

    The classes are fixed: goals posted by a placed token (slaves: they fail
    fast), then reservoir shortfalls, then open choices, then other required
    goals, then optional goals; inside a goal class the agenda's rank (the flaw
    order's key) decides.  O(timelines with reservoirs + log open goals).
    """
    og = db.agenda.first(SLAVE)
    if og is not None:
        return GoalFlaw(og)
    res = first_reservoir_flaw(db)
    if res is not None:
        return res
    if db.choices:
        return ChoiceFlaw(db.choices[0])
    for cls in (REQUIRED, OPTIONAL):
        og = db.agenda.first(cls)
        if og is not None:
            return GoalFlaw(og)
    return None
