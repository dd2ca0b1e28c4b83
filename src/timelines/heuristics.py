"""Flaw-selection and resolver-ordering heuristics, chosen by name.

``FLAW_ORDERS[name](goal, horizon)`` is a goal's *rank*: inside each class of
open goals (required goals posted by a token, other required goals, optional
goals; see :func:`timelines.flaws.select_flaw`) the goal with the lowest rank is
worked on first, ties going to the goal opened first.  A rank depends only on
the goal, so the agenda keeps goals sorted by it and finds the next one in
O(1) (:class:`timelines.plan.Agenda`).

``RESOLVER_ORDERS[name](resolvers, hints)`` sorts the resolvers of one flaw in
the order the search tries them.  Every order puts hinted decisions first (a
previous plan's placement, or the candidates a choice took, hinted under
``"<choice>#taken"``) and a Drop last; among otherwise equal placements, one
that leaves more room before a token whose time is fixed comes first, then
one keeping more of its option's preferred relations (``Option.prefer``; in
``least-travel``, among placements adding the same travel: before the score).
``least-travel`` is the cost-aware order the optimiser re-inserts with: the
placement that adds the least transition time first (cheapest insertion).
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Iterator, Mapping
from typing import Any

from .flaws import GoalFlaw, ReservoirFlaw
from .plan import OpenGoal, PlanDB
from .problem import Goal
from .resolvers import (
    Place,
    Produce,
    Resolver,
    Source,
    SourceGroup,
    Stop,
    Take,
    drop_of,
    expand,
    goal_entries,
    hinted_sources,
    reservoir_blocks,
    rough_floor,
    source_floor,
    source_groups,
    taken_key,
)

#: The flaw order :class:`timelines.Solver` uses unless told otherwise.
DEFAULT_FLAW_ORDER = "most-constrained"
#: The resolver order :class:`timelines.Solver` uses unless told otherwise.  Not
#: ``"balance"``: that one weighs load in fixed time units (60 per token, a minute
#: when times are seconds), right for the retirement-home day but not unit-free;
#: on the engine benchmark and the test suite both give the same results.
DEFAULT_RESOLVER_ORDER = "earliest-finish"

Hints = Mapping[str, Any]
ResolverOrder = Callable[[list[Resolver], Hints | None], list[Resolver]]


def window_slack(goal: Goal, horizon: tuple[int, int]) -> float:
    """Total room the goal's options leave: sum over options of (window -
    duration), an option counted once per timeline of its pool."""
    h0, h1 = horizon
    total = 0.0
    for opt in goal.options:
        lo, hi = opt.window if opt.window is not None else (h0, h1)
        total += max(0.0, min(hi, h1) - max(lo, h0) - opt.duration[0]) * len(opt.timelines)
    return total


def ways(goal: Goal) -> int:
    """How many options the goal has, an option counted once per timeline of its pool."""
    return sum(len(opt.timelines) for opt in goal.options)


def deadline(goal: Goal, horizon: tuple[int, int]) -> float:
    """The latest end any option allows."""
    return min((opt.window[1] if opt.window is not None else horizon[1]) for opt in goal.options)


def most_constrained(goal: Goal, horizon: tuple[int, int]) -> tuple[float, ...]:
    """Priority, then fewest options (:func:`ways`), then least window slack."""
    return (goal.priority, ways(goal), window_slack(goal, horizon))


def least_slack(goal: Goal, horizon: tuple[int, int]) -> tuple[float, ...]:
    """Priority, then least total window slack over the options."""
    return (goal.priority, window_slack(goal, horizon))


def earliest_deadline(goal: Goal, horizon: tuple[int, int]) -> tuple[float, ...]:
    """Priority, then the goal whose latest possible end comes first."""
    return (goal.priority, deadline(goal, horizon))


def by_priority(goal: Goal, horizon: tuple[int, int]) -> tuple[float, ...]:
    """``Goal.priority`` alone (lower first; ties: the order goals were opened)."""
    return (goal.priority,)


def fifo(goal: Goal, horizon: tuple[int, int]) -> tuple[float, ...]:
    """Agenda order: the order goals were opened in (priority ignored)."""
    return ()


FlawOrder = Callable[[Goal, tuple[int, int]], tuple[float, ...]]

FLAW_ORDERS: dict[str, FlawOrder] = {
    "least-slack": least_slack,
    "most-constrained": most_constrained,
    "earliest-deadline": earliest_deadline,
    "priority": by_priority,
    "fifo": fifo,
}


def _choice_rank(res: Take | Stop, hints: Hints) -> int:
    """0 for taking a candidate the hinted choice took, or for stopping once
    every hinted candidate is taken; else 1."""
    hinted = hints.get(taken_key(res.choice.name))
    if not hinted:
        return 1
    if isinstance(res, Take):
        return 0 if res.choice.candidates[res.index][0] in hinted else 1
    return 0 if set(hinted) <= set(res.choice.taken) else 1


def _hint_rank(res: Resolver, hints: Hints | None) -> int:
    """0 when the resolver repeats the hinted decision for its goal (or choice), else 1."""
    if hints and isinstance(res, Take | Stop):
        return _choice_rank(res, hints)
    if not hints or not isinstance(res, Place):
        return 1
    h = hints.get(res.open.goal.name)
    if h is None:
        return 1
    oi, timeline, lane, _start = h
    return 0 if (res.option_index, res.timeline, res.lane) == (oi, timeline, lane) else 1


def _hint_gap(res: Resolver, hints: Hints | None) -> tuple[int, float]:
    """For a hinted placement: the lane order it breaks (:attr:`Place.disorder`),
    then how far its earliest start is from the hinted one."""
    if not hints or not isinstance(res, Place):
        return 0, 0.0
    h = hints.get(res.open.goal.name)
    return (res.disorder, abs(res.est - h[3])) if h is not None else (0, 0.0)


def _unkept(res: Resolver) -> int:
    """How many preferred relations the placement leaves out (0 for the others)."""
    return res.unkept if isinstance(res, Place) else 0


def _squeeze(res: Resolver) -> float:
    """The tie-break of every order: room before a token whose time is fixed."""
    return res.squeeze if isinstance(res, Place) else 0.0


Key = Callable[[Resolver], tuple[Any, ...]]


def earliest_finish_key(hints: Hints | None) -> Key:
    """Hinted decisions first, then the placement that can finish first; a
    Drop always last (a request is given up only when nothing else works)."""
    return lambda r: (
        r.kind == "drop",
        _hint_rank(r, hints),
        _hint_gap(r, hints),
        r.score,
        _squeeze(r),
        _unkept(r),
    )


def least_travel_key(hints: Hints | None) -> Key:
    """Hinted decisions first, then the placement (or refill) that adds the
    least transition time (cheapest insertion), then one that keeps more of its
    preferred relations, then the score (earliest finish; for refills, the
    latest gap); a Drop always last."""

    def detour(r: Resolver) -> float:
        return r.detour if isinstance(r, Place | Produce) else 0.0

    return lambda r: (
        r.kind == "drop",
        _hint_rank(r, hints),
        _hint_gap(r, hints),
        detour(r),
        _unkept(r),
        r.score,
        _squeeze(r),
    )


def as_generated_key(hints: Hints | None) -> Key:
    """Hinted decisions first, then generation order (options as given)."""
    return lambda r: (r.kind == "drop", _hint_rank(r, hints))


def balance_key(hints: Hints | None) -> Key:
    """Earliest finish plus 60 time units (a minute, in seconds) per unit of load:
    one per token already on the lane, ten for a fully spent reservoir (battery).
    Spreads work over timelines and away from drained ones."""

    def key(r: Resolver) -> float:
        return r.score + 60 * r.load if isinstance(r, Place) else r.score

    return lambda r: (
        r.kind == "drop",
        _hint_rank(r, hints),
        _hint_gap(r, hints),
        key(r),
        _squeeze(r),
        _unkept(r),
    )


def _sorter(make_key: Callable[[Hints | None], Key]) -> ResolverOrder:
    def order(resolvers: list[Resolver], hints: Hints | None) -> list[Resolver]:
        return sorted(resolvers, key=make_key(hints))

    order.__doc__ = make_key.__doc__
    return order


earliest_finish = _sorter(earliest_finish_key)
least_travel = _sorter(least_travel_key)
as_generated = _sorter(as_generated_key)
balance = _sorter(balance_key)

#: Each order's sort key (given the run's hints): ``RESOLVER_ORDERS[name]``
#: is ``sorted(resolvers, key=ORDER_KEYS[name](hints))``.
ORDER_KEYS: dict[str, Callable[[Hints | None], Key]] = {
    "earliest-finish": earliest_finish_key,
    "balance": balance_key,
    "as-generated": as_generated_key,
    "least-travel": least_travel_key,
}

#: A floor for each order: ``floor(source, hint_rank)`` is a tuple that sorts
#: at or before the key of every placement the source (:class:`Source`, its
#: bounds read by ``source_floor``) can give, so placements are generated
#: lazily, best first (:func:`ordered_goal_resolvers`).  A prefix sorts before
#: every key that extends it: ``least-travel`` (whose detours have no cheap
#: floor) thus expands every source of a hint rank before it yields one.
#: Given a source's option, variant and hint rank, a floor never falls as the
#: source's ``load`` rises with ``est`` fixed (its rough floor's timeline
#: spent share, over the facts the whole pool leads with, :func:`rough_floor`):
#: a pool's sources enter the merge in that order (:func:`_merge_groups`).
Floor = Callable[[Source, int], tuple[Any, ...]]
ORDER_FLOORS: dict[str, Floor] = {
    "earliest-finish": lambda s, hr: (False, hr, (0, 0.0), s.est + s.option.duration[0]),
    "balance": lambda s, hr: (
        False,
        hr,
        (0, 0.0),
        s.est + s.option.duration[0] + 60 * s.load,
    ),
    "as-generated": lambda s, hr: (False, hr),
    "least-travel": lambda s, hr: (False, hr, (0, 0.0)),
}


def _source_hint_rank(src: Source, hint: Any) -> int:
    """:func:`_hint_rank` of every placement of ``src``: 0 when the hint names
    its option, timeline and lane."""
    if hint is None:
        return 1
    oi, timeline, lane, _start = hint
    return 0 if (src.option_index, src.timeline, src.lane) == (oi, timeline, lane) else 1


def _names_placement(hint: Any, og: OpenGoal) -> bool:
    """Whether ``hint`` names one of ``og``'s options by index (with a timeline
    and a lane): ``(option, timeline, lane, start)``."""
    return (
        isinstance(hint, tuple)
        and len(hint) == 4
        and isinstance(hint[0], int)
        and 0 <= hint[0] < len(og.goal.options)
    )


def ordered_goal_resolvers(
    db: PlanDB, flaw: GoalFlaw, order: str, hints: Hints | None
) -> Iterator[Resolver]:
    """The resolvers of a goal flaw in exactly the order of
    ``RESOLVER_ORDERS[order]`` over ``goal_resolvers`` (the same keys, ties in
    generation order), generated lazily, best first.

    Each source (option x timeline x lane, :class:`Source`) gets a floor on
    its placements' keys (:data:`ORDER_FLOORS`), O(log lane length) each; a
    source is expanded (its positions scanned) only once no placement found so
    far sorts before its floor.  The first placement tried almost always fits,
    so a goal costs its floors and a lane or two, not every lane of every
    option.  The sources of one option variant over a pool enter the merge
    by their timelines' spent shares (:class:`SourceGroup`), so a goal open
    to a fleet makes and bounds the sources of the few timelines that may
    beat the placements found, not one per timeline.  A goal whose hint names
    its placement (option, timeline, lane)
    first reads that source alone, and the others only if those placements
    all fail.  The Drop of an optional goal comes last, once every source is
    expanded (its reasons are all of theirs).

    Like any resolver generator it reads the plan as it is: the search
    advances it only at the state of the node that made it.
    """
    og = flaw.open
    key = ORDER_KEYS[order](hints)
    floor = ORDER_FLOORS[order]
    hint = hints.get(og.goal.name) if hints else None
    fitted: dict[tuple[int, str, int, int], bool] = {}
    if _names_placement(hint, og):
        oi, timeline, lane, _start = hint
        first = hinted_sources(db, og, oi, timeline, lane)
        yield from _merge(db, og, first, key, floor, hint, fitted)
    yield from _merge_groups(db, og, source_groups(db, og), key, floor, hint, fitted)
    if og.goal.optional:
        yield drop_of(og, list(goal_entries(db, og)), fitted)


def _merge(
    db: PlanDB,
    og: OpenGoal,
    sources: list[Source],
    key: Key,
    floor: Floor,
    hint: Any,
    fitted: dict[tuple[int, str, int, int], bool],
) -> Iterator[Place]:
    """Placements of ``sources`` (in generation order) by ``key``, ties in
    generation order: a source is expanded once the best placement waiting
    does not sort before its floor.  Records in ``fitted`` which sources gave
    a placement.

    A source's floor is read off its lane (:func:`source_floor`, O(log lane
    length)) only once its rough floor (:func:`rough_floor`, O(1), never
    above it) reaches the top of the heap: a goal open to a whole fleet reads
    the lanes of the few timelines that may beat the placements found, not of
    every one.  The order is that of the floors themselves (a source's rough
    entry sorts at or before its exact one)."""
    floors = [
        (floor(rough_floor(db, s), _source_hint_rank(s, hint)), i, False)
        for i, s in enumerate(sources)
    ]
    heapq.heapify(floors)
    waiting: list[tuple[tuple[Any, ...], int, int, Place]] = []
    while True:
        while floors and (not waiting or floors[0][:2] < waiting[0][:2]):
            _f, i, exact = heapq.heappop(floors)
            src = sources[i]
            if not exact:
                f = floor(source_floor(db, src), _source_hint_rank(src, hint))
                heapq.heappush(floors, (f, i, True))
                continue
            places = expand(db, og, src)
            fitted[src.key] = bool(places)
            for k, p in enumerate(places):
                heapq.heappush(waiting, (key(p), i, k, p))
        if not waiting:
            return
        yield heapq.heappop(waiting)[3]


#: A floor entry of :func:`_merge_groups`: the floor, the source's generation
#: rank, whether the floor is exact, the source, its group and the run it came in.
_GroupEntry = tuple[tuple[Any, ...], tuple[int, ...], bool, Source, "_Feed", int]


class _Feed:
    """A :class:`SourceGroup`'s sources entering a merge, in runs of equal rough
    floors: every source of the latest run pushed is in the heap and every
    source not pushed yet has a higher rough floor (the floors never fall
    along a group, see :data:`ORDER_FLOORS`), so the heap's top is the least
    floor of all sources not expanded."""

    __slots__ = ("members", "peek", "run")

    def __init__(self, members: Iterator[tuple[tuple[int, int, int, int], Source]]):
        self.members = members
        self.peek: tuple[tuple[Any, ...], tuple[int, ...], Source] | None = None
        self.run = 0

    def push_run(self, heap: list[_GroupEntry], floor: Floor, db: PlanDB, hint: Any) -> None:
        """Push the next run of sources of equal rough floor (none left: nothing).
        O(run x log heap), and one source read ahead."""
        self.run += 1
        first = self.peek if self.peek is not None else self._next(floor, db, hint)
        self.peek = None
        while first is not None:
            f, rank, src = first
            heapq.heappush(heap, (f, rank, False, src, self, self.run))
            nxt = self._next(floor, db, hint)
            if nxt is not None and nxt[0] != f:
                self.peek = nxt
                return
            first = nxt

    def _next(
        self, floor: Floor, db: PlanDB, hint: Any
    ) -> tuple[tuple[Any, ...], tuple[int, ...], Source] | None:
        got = next(self.members, None)
        if got is None:
            return None
        rank, src = got
        return floor(rough_floor(db, src), _source_hint_rank(src, hint)), rank, src


def _merge_groups(
    db: PlanDB,
    og: OpenGoal,
    groups: list[SourceGroup],
    key: Key,
    floor: Floor,
    hint: Any,
    fitted: dict[tuple[int, str, int, int], bool],
) -> Iterator[Place]:
    """:func:`_merge` over the sources of ``groups`` not in ``fitted``, the same
    sequence, but a group's sources are made and bounded only as the merge
    reaches their rough floors (:class:`_Feed`): O(groups + sources read) per
    goal, not O(options x pool x lanes), plus the pool's spent order
    (:func:`~timelines.resolvers.spent_order`, kept per stamps)."""
    heap: list[_GroupEntry] = []
    for g in groups:
        _Feed(g.members(db, fitted)).push_run(heap, floor, db, hint)
    waiting: list[tuple[tuple[Any, ...], tuple[int, ...], int, Place]] = []
    while True:
        while heap and (not waiting or heap[0][:2] < waiting[0][:2]):
            _f, rank, exact, src, feed, run = heapq.heappop(heap)
            if not exact:
                if run == feed.run:  # the latest run is being read: the next one enters
                    feed.push_run(heap, floor, db, hint)
                f = floor(source_floor(db, src), _source_hint_rank(src, hint))
                heapq.heappush(heap, (f, rank, True, src, feed, run))
                continue
            places = expand(db, og, src)
            fitted[src.key] = bool(places)
            for k, p in enumerate(places):
                heapq.heappush(waiting, (key(p), rank, k, p))
        if not waiting:
            return
        yield heapq.heappop(waiting)[3]


def ordered_reservoir_resolvers(
    db: PlanDB, flaw: ReservoirFlaw, order: str, hints: Hints | None
) -> Iterator[Resolver]:
    """The resolvers of a reservoir flaw in exactly the order of
    ``RESOLVER_ORDERS[order]`` over ``reservoir_resolvers`` (ties in
    generation order), the refills of a block made only once the search reads
    past its first (:func:`~timelines.resolvers.reservoir_blocks`): a robot
    short of battery costs a refill per gap and kind of station, not one per
    station.  O(blocks log blocks) to order."""
    key = ORDER_KEYS[order](hints)
    blocks = sorted(reservoir_blocks(db, flaw), key=lambda b: key(b[0]))
    for head, rest in blocks:
        yield head
        yield from rest


RESOLVER_ORDERS: dict[str, ResolverOrder] = {
    "earliest-finish": earliest_finish,
    "balance": balance,
    "as-generated": as_generated,
    "least-travel": least_travel,
}
