"""Flaw-selection and resolver-ordering heuristics, chosen by name.

``FLAW_ORDERS[name](db, goal_flaws)`` returns the goal flaw to work on among the
open goals of one class (required goals with a master, required goals without,
optional goals); reservoir and choice flaws always come first (see
:func:`timelines.search.select_flaw`).  ``RESOLVER_ORDERS[name](resolvers, hints)``
sorts resolvers in the order the search tries them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from .flaws import GoalFlaw
from .plan import PlanDB
from .resolvers import Place, Resolver


def _window_slack(flaw: GoalFlaw, db: PlanDB) -> float:
    """Total room the goal's options leave: sum over options of (window - duration).

    Depends only on the goal: computed once per goal and cached on the database.
    """
    goal = flaw.open.goal
    hit = db.goal_slack.get(id(goal))
    if hit is not None:
        return hit[1]
    total = 0.0
    for opt in goal.options:
        lo, hi = opt.window if opt.window is not None else (db.h0, db.h1)
        total += max(0.0, min(hi, db.h1) - max(lo, db.h0) - opt.duration[0])
    db.goal_slack[id(goal)] = (goal, total)  # holding the goal keeps its id unique
    return total


def _deadline(flaw: GoalFlaw, db: PlanDB) -> float:
    return min(
        (opt.window[1] if opt.window is not None else db.h1) for opt in flaw.open.goal.options
    )


def most_constrained(db: PlanDB, flaws: Sequence[GoalFlaw]) -> GoalFlaw:
    """Fewest options, then least window slack (ties: agenda order)."""
    return min(
        flaws, key=lambda f: (f.open.goal.priority, len(f.open.goal.options), _window_slack(f, db))
    )


def least_slack(db: PlanDB, flaws: Sequence[GoalFlaw]) -> GoalFlaw:
    """Least total window slack over the options."""
    return min(flaws, key=lambda f: (f.open.goal.priority, _window_slack(f, db)))


def earliest_deadline(db: PlanDB, flaws: Sequence[GoalFlaw]) -> GoalFlaw:
    """The goal whose latest possible end comes first."""
    return min(flaws, key=lambda f: (f.open.goal.priority, _deadline(f, db)))


def fifo(db: PlanDB, flaws: Sequence[GoalFlaw]) -> GoalFlaw:
    """Agenda order: the order goals were added in."""
    return flaws[0]


FLAW_ORDERS: dict[str, Callable[[PlanDB, Sequence[GoalFlaw]], GoalFlaw]] = {
    "least-slack": least_slack,
    "most-constrained": most_constrained,
    "earliest-deadline": earliest_deadline,
    "fifo": fifo,
}


def _hint_rank(res: Resolver, hints: dict[str, Any] | None) -> int:
    """0 when the resolver repeats the hinted decision for its goal, else 1."""
    if not hints or not isinstance(res, Place):
        return 1
    h = hints.get(res.open.goal.name)
    if h is None:
        return 1
    oi, timeline, lane, _start = h
    return 0 if (res.option_index, res.option.timeline, res.lane) == (oi, timeline, lane) else 1


def _hint_gap(res: Resolver, hints: dict[str, Any] | None) -> float:
    if not hints or not isinstance(res, Place):
        return 0.0
    h = hints.get(res.open.goal.name)
    return abs(res.est - h[3]) if h is not None else 0.0


def earliest_finish(resolvers: list[Resolver], hints: dict[str, Any] | None) -> list[Resolver]:
    """Hinted decisions first, then the placement that can finish first; a
    Drop always last (a request is given up only when nothing else works)."""
    return sorted(
        resolvers,
        key=lambda r: (r.kind == "drop", _hint_rank(r, hints), _hint_gap(r, hints), r.score),
    )


def as_generated(resolvers: list[Resolver], hints: dict[str, Any] | None) -> list[Resolver]:
    """Hinted decisions first, then generation order (options as given)."""
    return sorted(resolvers, key=lambda r: (r.kind == "drop", _hint_rank(r, hints)))


def balance(resolvers: list[Resolver], hints: dict[str, Any] | None) -> list[Resolver]:
    """Earliest finish plus 60 time units (a minute, in seconds) per unit of load:
    one per token already on the lane, ten for a fully spent reservoir (battery).
    Spreads work over timelines and away from drained ones."""

    def key(r: Resolver) -> float:
        return r.score + 60 * r.load if isinstance(r, Place) else r.score

    return sorted(
        resolvers,
        key=lambda r: (r.kind == "drop", _hint_rank(r, hints), _hint_gap(r, hints), key(r)),
    )


RESOLVER_ORDERS: dict[str, Callable[[list[Resolver], dict[str, Any] | None], list[Resolver]]] = {
    "earliest-finish": earliest_finish,
    "balance": balance,
    "as-generated": as_generated,
}
