"""Resolvers: the ways of fixing each kind of flaw, as a registry.

``RESOLVERS[flaw.kind](db, flaw)`` yields candidate resolvers; each has
``apply(db)`` (raising :class:`timelines.stn.Inconsistent` or
:class:`timelines.errors.DoesNotFit` when it turns out not to fit — the search
then undoes to its mark), a ``score`` used by the resolver-ordering heuristics
and ``timeline``, the timeline whose sequence it changes (``None`` for
bookkeeping resolvers; back-jumping reads it).

* goal -> :class:`Place` (option x lane x position), or :class:`Drop` for an
  optional goal (always last: a request is given up only when nothing fits).
* choice -> :class:`Take` the next candidate, or :class:`Stop` once enough.
* reservoir -> :class:`Extend` a refill already before the shortfall (raise
  its minimum duration), or :class:`Produce`: insert a refill in a gap before
  the shortfall, long enough to fill up or to cover the deficit.
"""

from __future__ import annotations

import dataclasses
import math
from bisect import bisect_left
from collections.abc import Callable, Hashable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any
from weakref import WeakKeyDictionary

from .errors import DoesNotFit
from .flaws import ChoiceFlaw, Flaw, GoalFlaw, ReservoirFlaw
from .plan import INF, OpenChoice, OpenGoal, PlanDB, TimelineState, Token, prev_state
from .problem import Goal, Option, Relate, Reservoir
from .reasons import Dropped, Failed, NoOption, NoSlot, Reason, WindowTooShort
from .reservoir import EPS, Step, Violation, cached_steps, shortfall


def _bound(db: PlanDB, tok: Token, opt: Option) -> None:
    """Post the option's window on ``tok``: ``start >= lo``, ``end <= hi``."""
    if opt.window is not None:
        lo, hi = opt.window
        db.stn.add_constraint(db.stn.origin, tok.start, lo, INF)
        if hi != INF:
            db.stn.add_constraint(db.stn.origin, tok.end, -INF, hi)


@dataclass(slots=True)
class Place:
    """Put the open goal's token, as ``option``, at ``pos`` of ``lane``.

    ``detour``: the transition time the placement adds on its lane (into and
    out of the token, less the direct transition it replaces); ``lft``: the
    latest it can finish there; ``squeeze``: how tightly it would sit before a
    token whose time is fixed (0: not before one, towards 1: no room left);
    ``unkept``: how many of the option's preferred relations (``prefer``, the
    most wanted first) the placement leaves out — it keeps ``prefer[unkept:]``;
    ``disorder``: for a hinted goal, how many tokens of the lane the position
    puts on the wrong side of the hinted start (hinted tokens by their hinted
    starts, facts by theirs), so a replay keeps the hinted order whatever order
    it places the goals in.
    """

    open: OpenGoal
    option: Option
    option_index: int
    timeline: str  # the option's timeline, or the one of its pool
    lane: int
    pos: int
    est: float
    score: float
    load: float = 0.0  # how busy the lane is: tokens before pos, plus spent reservoir share
    kind: str = "place"
    detour: float = 0.0
    squeeze: float = 0.0
    unkept: int = 0
    disorder: int = 0
    lft: float = INF  # the latest it can finish there (as the plan stands)

    def apply(self, db: PlanDB) -> None:
        goal, opt = self.open.goal, self.option
        blocked = _subgoal_without_room(db, opt, self.est, self.lft)
        if blocked is not None:
            raise DoesNotFit(
                f"{blocked.name} would find no room on its timelines while {goal.name} "
                f"runs on {self.timeline} (between {self.est:g} and {self.lft:g})"
            )
        tok = db.new_token(
            goal.name, self.timeline, opt.value, opt.duration, opt.state, goal=goal.name, option=opt
        )
        _bound(db, tok, opt)
        for rel in (*opt.relations, *opt.prefer[self.unkept :]):
            db.relate(tok, rel, self.open.master)
        pin = db.pins.get(goal.name)
        if pin is not None:
            db.stn.add_constraint(db.stn.origin, tok.start, pin, pin)
        db.insert(tok, self.lane, self.pos)
        if self.unkept:
            db.set_unpreferred(goal.name, self.unkept)
        finish_goal(db, self.open, tok)
        db.set_decision(
            goal.name, (self.option_index, self.timeline, self.lane, db.stn.earliest(tok.start))
        )

    def describe(self) -> str:
        return f"place {self.open.goal.name} on {self.timeline} at position {self.pos}"


#: Relations that hold a token inside its target's interval.
_INSIDE = frozenset({"equals", "during", "starts", "ends"})


def _subgoal_without_room(db: PlanDB, opt: Option, lo: float, hi: float) -> Goal | None:
    """A subgoal of ``opt`` that could not be placed whatever the search does
    next, were ``opt`` placed to start at or after ``lo`` and end by ``hi``:
    each of its options is held inside its master (``equals``, ``during``,
    ``starts``, ``ends``), and no lane of its timelines has a gap there long
    enough (the neighbours' bounds only tighten deeper in the search).  An
    option tied to its master otherwise may fit anywhere: it is not ruled out.
    O(subgoals x options x lanes x (log n + the gaps between lo and hi))."""
    for sub in opt.subgoals:
        if sub.options and not any(_may_fit(db, o, lo, hi, opt.duration[0]) for o in sub.options):
            return sub
    return None


def _may_fit(db: PlanDB, opt: Option, lo: float, hi: float, master_min: float) -> bool:
    """Whether ``opt`` (a subgoal's option) may still fit inside a master
    that starts at or after ``lo`` and ends by ``hi`` (and lasts at least
    ``master_min``): True unless it is held inside the master and no lane of
    its timelines has room for it there."""
    kinds = {r.kind for r in opt.relations if r.target == "master"}
    if not kinds & _INSIDE:
        return True
    need = max(opt.duration[0], master_min) if "equals" in kinds else opt.duration[0]
    if opt.window is not None:
        lo, hi = max(lo, opt.window[0]), min(hi, opt.window[1])
    if lo + need > hi:
        return False
    for name in opt.timelines:
        tl = db.timelines[name]
        for li in range(tl.spec.capacity):
            if _lane_has_room(db, tl, li, opt.state, lo, hi, need):
                return True
    return False


def _lane_has_room(
    db: PlanDB,
    tl: TimelineState,
    lane: int,
    state: Hashable | None,
    lo: float,
    hi: float,
    need: float,
) -> bool:
    """Whether some position of ``lane`` leaves ``need`` between ``lo`` and
    ``hi`` (the neighbours' bounds and transitions, as :func:`expand` reads them)."""
    seq = tl.lanes[lane].tokens
    earliest = db.stn.earliest
    for pos in range(_first_position(db, seq, lo), len(seq) + 1):
        if pos > 0 and earliest(seq[pos - 1].end) + need > hi:
            return False  # earliest ends never fall along a lane
        span = _gap_span(db, tl, seq, pos, state)
        if span is not None and max(span[0], lo) + need <= min(span[1], hi):
            return True
    return False


def finish_goal(db: PlanDB, open_goal: OpenGoal, tok: Token) -> None:
    """Take ``open_goal`` off the agenda, post what its option brings, and
    settle a top-level goal (relations waiting for it are posted)."""
    opt = tok.option
    assert opt is not None
    db.close(open_goal)
    for sub in opt.subgoals:
        db.open(OpenGoal(sub, tok, True))
    if opt.choose is not None:
        ch = opt.choose
        db.set_choices(db.choices + (OpenChoice(ch.name, ch.candidates, ch.min, ch.max, tok),))
        db.set_taken(ch.name, ())
    if open_goal.master is None:
        db.settle(open_goal.goal.name, tok)


@dataclass(slots=True)
class Drop:
    """Give up an optional goal, keeping why."""

    open: OpenGoal
    reasons: tuple[Reason, ...]
    score: float = math.inf
    kind: str = "drop"
    timeline: None = None

    def apply(self, db: PlanDB) -> None:
        db.close(self.open)
        db.add_drop(Dropped(self.open.goal.name, self.reasons))
        if self.open.master is None:
            db.settle(self.open.goal.name, None)

    def describe(self) -> str:
        return f"drop {self.open.goal.name}"


def taken_key(choice: str) -> str:
    """The decision (and hint) key of the candidates ``choice`` took: what a
    re-solve tries first (:func:`timelines.heuristics.earliest_finish` and the
    other orders); :meth:`timelines.Solution.taken` is how to read it."""
    return f"{choice}#taken"


@dataclass(slots=True)
class Take:
    """Take candidate ``index`` of a choice (skipping those before it)."""

    choice: OpenChoice
    index: int
    score: float = 0.0
    kind: str = "take"
    timeline: None = None

    def apply(self, db: PlanDB) -> None:
        ch = self.choice
        label, bundle = ch.candidates[self.index]
        new = OpenChoice(
            ch.name, ch.candidates, ch.lo, ch.hi, ch.master, self.index + 1, ch.taken + (label,)
        )
        keep = len(new.taken) < ch.hi and new.next_index < len(ch.candidates)
        others = tuple(c for c in db.choices if c is not ch)
        db.set_choices(others + ((new,) if keep else ()))
        for g in bundle:
            db.open(OpenGoal(g, ch.master, True))
        db.set_taken(ch.name, new.taken)
        db.set_decision(taken_key(ch.name), new.taken)  # a re-solve replays it (a hint)

    def describe(self) -> str:
        return f"take {self.choice.candidates[self.index][0]} for {self.choice.name}"


@dataclass(slots=True)
class Stop:
    """Close a choice that already has enough candidates."""

    choice: OpenChoice
    score: float = 1.0
    kind: str = "stop"
    timeline: None = None

    def apply(self, db: PlanDB) -> None:
        db.set_choices(tuple(c for c in db.choices if c is not self.choice))

    def describe(self) -> str:
        return f"stop choosing for {self.choice.name}"


@dataclass(slots=True)
class Produce:
    """Insert a refill (a producer token) at ``pos`` of a reservoir's state variable,
    lasting at least ``duration``."""

    timeline: str
    option: Option
    pos: int
    duration: int
    score: float
    kind: str = "produce"
    detour: float = 0.0  # the transition time the refill adds (the way there and back)
    violation: Violation | None = None  # the shortfall it is for (checked to rise)

    def apply(self, db: PlanDB) -> None:
        opt = self.option
        tl = db.timelines[self.timeline]
        short = _shortfall_at(tl, self.violation) if self.violation is not None else None
        name = f"{opt.value.name}@{self.timeline}#{db.count_refill(self.timeline)}"
        longest = opt.duration[1]
        tok = db.new_token(
            name,
            self.timeline,
            opt.value,
            (self.duration, longest),
            opt.state,
            option=opt,
            refill=True,
        )
        _bound(db, tok, opt)
        for rel in opt.relations:
            db.relate(tok, rel, None)
        db.insert(tok, 0, self.pos)
        _check_useful(db, tl, tok)
        if short is not None and self.violation is not None:
            _check_rises(db, tl, short, self.violation)
        # each refill's subgoals get names of their own (a template serves many refills)
        for sub in opt.subgoals:
            db.open(OpenGoal(dataclasses.replace(sub, name=f"{name}/{sub.name}"), tok, True))

    def describe(self) -> str:
        return f"insert {self.option.value} for {self.duration} on {self.timeline} at {self.pos}"


@dataclass(slots=True)
class Extend:
    """Make a refill already in the plan last at least ``duration``."""

    timeline: str
    token: Token
    duration: int
    violation: Violation
    score: float
    kind: str = "extend"

    def apply(self, db: PlanDB) -> None:
        db.extend(self.token, self.duration)
        tl = db.timelines[self.timeline]
        all_steps = cached_steps(db, tl)
        i = self.violation.steps.index(self.violation.step)  # extending adds no step
        if all_steps[i].after <= self.violation.step.after + EPS:
            raise DoesNotFit(
                f"extending {self.token.name} gains nothing where the level runs short"
            )

    def describe(self) -> str:
        return f"extend {self.token.name} to {self.duration} on {self.timeline}"


def _shortfall_at(tl: TimelineState, v: Violation) -> tuple[Token, bool] | None:
    """Where ``v`` runs short, in a form an insertion does not shift: the token
    (``False``) or the token the transition leads to (``True``)."""
    if v.step.token is not None:
        return v.step.token, False
    seq = tl.lanes[0].tokens
    return (seq[v.step.index], True) if v.step.index < len(seq) else None


def _check_rises(db: PlanDB, tl: TimelineState, at: tuple[Token, bool], v: Violation) -> None:
    """Reject a refill that leaves the level where ``v`` ran short no higher
    (e.g. one squeezed before a full refill, which then gains that much less)."""
    tok, transition = at
    for st in cached_steps(db, tl):
        if (st.token is None) == transition and (
            st.token is tok if not transition else tl.lanes[0].tokens[st.index] is tok
        ):
            if st.after <= v.step.after + EPS:
                raise DoesNotFit(f"a refill there leaves {v.describe()}")
            return


def _check_useful(db: PlanDB, tl: TimelineState, tok: Token) -> None:
    """Reject a refill that gains nothing or leaves a shortfall before itself —
    except on the drive to it: the next node then covers that drive with a
    refill (extended or inserted) at a strictly earlier position, so this
    converges; a shortfall further back means the refill comes too late.
    O(timeline length)."""
    all_steps = cached_steps(db, tl)
    k = next(i for i, st in enumerate(all_steps) if st.token is tok)
    if all_steps[k].after <= all_steps[k].before:
        raise DoesNotFit(f"{tok.name} would gain nothing (the level is already at its maximum)")
    bad = shortfall(all_steps)
    if bad is None or bad > k or (bad == k - 1 and all_steps[bad].token is None):
        return
    raise DoesNotFit(f"{tok.name} comes too late to cover the shortfall before it")


Resolver = Place | Drop | Take | Stop | Produce | Extend


# ------------------------------------------------------------------ goals
@dataclass(slots=True)
class Source:
    """Where some of a goal's placements may come from: one lane of one
    timeline (of the option's pool) for one option (keeping ``prefer[unkept:]``), inside the window
    ``[lo, hi]`` (the option's, cut to the horizon and to what its relations
    imply).  ``plain``: the variant whose failure is a reason to give
    (``unkept`` = all of ``prefer``).

    The rest is read off the plan when the ordering heuristics need it
    (:func:`source_floor`), before any placement is generated: ``first``, the
    first position that may fit (the next token of an earlier one must start
    before the window opens: latest starts never fall along a lane), ``est``,
    a lower bound on any placement's earliest start there, and ``load``, a
    lower bound on any placement's load there (``first`` plus the spent
    reservoir share, see :class:`Place`).
    """

    option_index: int
    option: Option
    timeline: str
    lane: int
    unkept: int
    lo: float
    hi: float
    plain: bool
    first: int = -1  # -1: not read yet
    est: float = -INF
    load: float = 0.0
    lead: int = 0  # facts every lane of the pool starts with before it can (see pool_lead)
    ready: float = -INF  # when any lane of the pool can start it after them (pool_ready)

    @property
    def key(self) -> tuple[int, str, int, int]:
        """What tells two sources of one goal apart."""
        return self.option_index, self.timeline, self.lane, self.unkept


#: An entry of a goal's enumeration: a source, or the reason an option (one
#: variant of its preferred relations) has none, with its ``plain`` flag.
Entry = Source | tuple[Reason, bool]


def goal_entries(db: PlanDB, og: OpenGoal) -> Iterator[Entry]:
    """The sources of ``og``'s placements in generation order (options as
    given, the timelines of a pool in its order; for an option with preferred
    relations, when the run weighs them, ``db.prefer``, every variant keeping
    ``prefer[k:]``, then the plain one; lanes in order), and in their place the
    reason of an option variant whose window is too short.
    O(options x timelines x variants x lanes); no position is read, and an
    option's window is worked out once for its whole pool."""
    for oi, opt in enumerate(og.goal.options):
        windows = _variant_windows(db, og, opt)
        for timeline in opt.timelines:
            for unkept, plain, lo_w, hi_w in windows:
                yield from _entries(db, oi, opt, timeline, unkept, plain, lo_w, hi_w)


def _variant_windows(db: PlanDB, og: OpenGoal, opt: Option) -> list[tuple[int, bool, float, float]]:
    """``(unkept, plain, lo, hi)`` of each variant of ``opt`` the run weighs."""
    first = 0 if db.prefer else len(opt.prefer)
    out = []
    for unkept in range(first, len(opt.prefer) + 1):
        lo_w, hi_w = _window(db, og, opt, unkept)
        out.append((unkept, unkept == len(opt.prefer), lo_w, hi_w))
    return out


def _entries(
    db: PlanDB,
    oi: int,
    opt: Option,
    timeline: str,
    unkept: int,
    plain: bool,
    lo_w: float,
    hi_w: float,
    lane: int | None = None,
) -> Iterator[Entry]:
    dmin = opt.duration[0]
    if lo_w + dmin > hi_w:
        yield WindowTooShort(timeline, dmin, lo_w, hi_w), plain
        return
    lanes = range(db.timelines[timeline].spec.capacity) if lane is None else (lane,)
    for li in lanes:
        yield Source(oi, opt, timeline, li, unkept, lo_w, hi_w, plain)


#: A fact a lane begins with: its start, its end, and the lane's state after it.
_Lead = tuple[float, float, Hashable | None]


@dataclass(slots=True)
class _SpentOrder:
    """A pool's order by spent share as last read: the stamp clock and the
    timelines' stamps it was read at, their shares, the order, and the facts
    its lanes lead with (:func:`pool_lead`, :func:`pool_ready`)."""

    clock: int
    stamps: tuple[int, ...]
    shares: list[float]
    order: list[int]
    facts: list[tuple[tuple[_Lead, ...], ...]]  # per timeline, per lane: its leading facts
    leads: list[float]  # see :func:`pool_lead`
    ready: dict[tuple[int, Hashable | None], float] = field(default_factory=dict)


#: Per plan database: a pool (tuple of timeline names) -> its :class:`_SpentOrder`.
_SPENT_ORDERS: WeakKeyDictionary[PlanDB, dict[tuple[str, ...], _SpentOrder]]
_SPENT_ORDERS = WeakKeyDictionary()


def spent_order(db: PlanDB, pool: tuple[str, ...]) -> list[int]:
    """The indices of ``pool``'s timelines by :func:`spent_share`, ties in pool
    order (the order of their sources' rough floors, :func:`rough_floor`).
    Kept per plan database and pool: O(1) while the database's stamp clock
    stands (the option groups of one goal), O(pool) to check the stamps when
    it moved, and when some changed, their shares read again and a sort."""
    return _pool_state(db, pool).order


def pool_lead(db: PlanDB, pool: tuple[str, ...], lo: float, shortest: float = 0) -> int:
    """How many facts every lane of ``pool`` begins with that start before
    ``lo + shortest``: a token starting at or after ``lo`` and lasting at
    least ``shortest`` cannot end before them, so on any member it comes
    after them (a robot's first token, its start, is a fact).  Kept with the
    spent order. O(log facts)."""
    return bisect_left(_pool_state(db, pool).leads, lo + shortest)


def pool_ready(db: PlanDB, pool: tuple[str, ...], lead: int, state: Hashable | None) -> float:
    """The earliest a token needing ``state`` can start after the first
    ``lead`` facts of any lane of ``pool`` (``lead >= 1``): the least, over
    the lanes, of the ``lead``-th fact's end plus the transition from the
    lane's state then (transitions obey the triangle inequality, so no way
    through other tokens is shorter); ``inf`` if no lane can get there.
    Kept with the spent order per ``(lead, state)``: O(lanes) the first time,
    over the lanes' distinct facts, O(1) after."""
    hit = _pool_state(db, pool)
    key = (lead, state)
    got = hit.ready.get(key)
    if got is None:
        got = hit.ready[key] = _ready(db, pool, hit.facts, lead, state)
    return got


def _ready(
    db: PlanDB,
    pool: tuple[str, ...],
    facts: list[tuple[tuple[_Lead, ...], ...]],
    lead: int,
    state: Hashable | None,
) -> float:
    best, seen = INF, set()
    for name, lanes in zip(pool, facts, strict=True):
        tl = db.timelines[name]
        for lane in lanes:
            _start, end, after = lane[lead - 1]
            alike = (end, after, id(tl.spec.transitions))
            if alike in seen:
                continue
            seen.add(alike)
            try:
                best = min(best, end + db.setup(tl, after, state))
            except DoesNotFit:
                continue  # this lane cannot get there at all
    return best


def _pool_state(db: PlanDB, pool: tuple[str, ...]) -> _SpentOrder:
    per_db = _SPENT_ORDERS.get(db)
    if per_db is None:
        per_db = _SPENT_ORDERS[db] = {}
    clock = db.stamp_clock
    hit = per_db.get(pool)
    if hit is not None and hit.clock == clock:
        return hit
    states = [db.timelines[name] for name in pool]
    stamps = tuple(tl.stamp for tl in states)
    if hit is None:
        shares = [spent_share(db, tl) for tl in states]
        facts = [_leading_facts(db, tl) for tl in states]
        hit = _SpentOrder(clock, stamps, shares, _by_share(shares), facts, _leads(facts))
        per_db[pool] = hit
    elif hit.stamps != stamps:
        shares, facts, moved = hit.shares, hit.facts, False
        for k, (old, new) in enumerate(zip(hit.stamps, stamps, strict=True)):
            if old != new:
                shares[k] = spent_share(db, states[k])
                got = _leading_facts(db, states[k])
                moved, facts[k] = moved or got != facts[k], got
        hit.stamps, hit.order = stamps, _by_share(shares)
        if moved:
            hit.leads, hit.ready = _leads(facts), {}
    hit.clock = clock
    return hit


def _leading_facts(db: PlanDB, tl: TimelineState) -> tuple[tuple[_Lead, ...], ...]:
    """Per lane of ``tl``: the facts it begins with (start, end, the lane's
    state after each). O(leading facts)."""
    out = []
    for lane in tl.lanes:
        facts: list[_Lead] = []
        for pos, tok in enumerate(lane.tokens):
            if not tok.fixed:
                break
            after = prev_state(lane.tokens, pos + 1, tl)
            facts.append((db.stn.earliest(tok.start), db.stn.earliest(tok.end), after))
        out.append(tuple(facts))
    return tuple(out)


def _leads(facts: list[tuple[tuple[_Lead, ...], ...]]) -> list[float]:
    """``t[j]``: the latest start of the ``j+1``-th leading fact over every
    lane (as far as every lane has one): a token that cannot end by
    ``t[j]`` comes after ``j+1`` facts on any of them. O(lanes x leading facts)."""
    lanes = [lane for per_timeline in facts for lane in per_timeline]
    if not lanes:
        return []
    return [max(f[0] for f in column) for column in zip(*lanes, strict=False)]


def _by_share(shares: list[float]) -> list[int]:
    """Indices by share, ties in index order (the sort is stable)."""
    return sorted(range(len(shares)), key=shares.__getitem__)


@dataclass(slots=True)
class SourceGroup:
    """The sources of one option variant (``unkept``) of a goal over its whole
    pool: one per timeline and lane, the same window.  Their rough floors
    (:func:`rough_floor`) differ only by the timeline's spent share (the
    facts they lead with, :func:`pool_lead`, are the pool's), so
    :meth:`members` gives them in that order (see :func:`spent_order`)."""

    option_index: int
    option: Option
    unkept: int
    plain: bool
    lo: float
    hi: float

    def members(
        self, db: PlanDB, skip: Mapping[tuple[int, str, int, int], bool]
    ) -> Iterator[tuple[tuple[int, int, int, int], Source]]:
        """``(generation rank, source)`` of each source not in ``skip``, by
        spent share of the timeline (ties in pool order), lanes in order; the
        rank sorts as :func:`goal_entries` generates.  O(1) per source, after
        the pool's order (:func:`spent_order`)."""
        pool, oi, unkept = self.option.timelines, self.option_index, self.unkept
        lead = pool_lead(db, pool, self.lo, self.option.duration[0])
        ready = pool_ready(db, pool, lead, self.option.state) if lead else -INF
        for k in spent_order(db, pool):
            name = pool[k]
            for li in range(db.timelines[name].spec.capacity):
                src = Source(oi, self.option, name, li, unkept, self.lo, self.hi, self.plain)
                src.lead, src.ready = lead, ready
                if src.key not in skip:
                    yield (oi, k, unkept, li), src


def source_groups(db: PlanDB, og: OpenGoal) -> list[SourceGroup]:
    """What :func:`goal_entries` enumerates, one group per option variant
    whose window is long enough (the others have no source). O(options x
    variants): no timeline of a pool is read."""
    out = []
    for oi, opt in enumerate(og.goal.options):
        for unkept, plain, lo_w, hi_w in _variant_windows(db, og, opt):
            if lo_w + opt.duration[0] <= hi_w:
                out.append(SourceGroup(oi, opt, unkept, plain, lo_w, hi_w))
    return out


def hinted_sources(db: PlanDB, og: OpenGoal, oi: int, timeline: str, lane: int) -> list[Source]:
    """The sources of option ``oi`` on ``timeline``'s lane ``lane`` alone
    (every variant of its preferred relations the run weighs), in generation
    order: what a hint names. O(variants)."""
    opt = og.goal.options[oi]
    if timeline not in opt.timelines or not 0 <= lane < db.timelines[timeline].spec.capacity:
        return []
    return [
        e
        for unkept, plain, lo_w, hi_w in _variant_windows(db, og, opt)
        for e in _entries(db, oi, opt, timeline, unkept, plain, lo_w, hi_w, lane)
        if isinstance(e, Source)
    ]


def goal_resolvers(db: PlanDB, flaw: GoalFlaw) -> Iterator[Resolver]:
    """Every (option, lane, position) that survives a bounds pre-check — for an
    option with preferred relations, when the run weighs them (``db.prefer``:
    the optimiser's), once keeping ``prefer[k:]`` for each k — then Drop
    (:func:`drop_of`)."""
    og = flaw.open
    entries = list(goal_entries(db, og))
    fitted: dict[tuple[int, str, int, int], bool] = {}
    for e in entries:
        if isinstance(e, Source):
            places = expand(db, og, e)
            fitted[e.key] = bool(places)
            yield from places
    if og.goal.optional:
        yield drop_of(og, entries, fitted)


def drop_of(
    og: OpenGoal, entries: list[Entry], fitted: Mapping[tuple[int, str, int, int], bool]
) -> Drop:
    """The Drop of an optional goal once all its ``entries`` are expanded
    (``fitted``: source key -> whether it gave a placement): ``Failed`` when
    some placement fitted, and the plain variants' reasons in generation order
    (a source with no room: ``NoSlot``)."""
    reasons: list[Reason] = []
    for e in entries:
        if isinstance(e, Source):
            if e.plain and not fitted[e.key]:
                reasons.append(NoSlot(e.timeline, e.option.duration[0], e.lo, e.hi))
        elif e[1]:
            reasons.append(e[0])
    found = any(fitted.values())
    why: tuple[Reason, ...] = ((Failed(),) if found else ()) + tuple(dict.fromkeys(reasons))
    return Drop(og, why or (NoOption(),))


def _window(db: PlanDB, og: OpenGoal, opt: Option, unkept: int = 0) -> tuple[float, float]:
    """The option's window, cut to the horizon and to what its relations (and
    the preferred relations kept, ``prefer[unkept:]``) imply."""
    lo_w: float
    hi_w: float
    lo_w, hi_w = opt.window if opt.window is not None else (db.h0, db.h1)
    lo_w, hi_w = max(lo_w, db.h0), min(hi_w, db.h1)
    relations = (*opt.relations, *opt.prefer[unkept:])
    lo_r, hi_r = _relation_bounds(db, og.master, relations, opt.duration[1])
    return max(lo_w, lo_r), min(hi_w, hi_r)


def _first_position(db: PlanDB, seq: list[Token], lo: float) -> int:
    """The first position of ``seq`` whose next token may start at or after
    ``lo`` (latest starts never fall along a lane). O(log n)."""
    latest = db.stn.latest
    return bisect_left(seq, lo, key=lambda t: latest(t.start)) if seq else 0


#: How many positions :func:`source_floor` bounds one by one (with the transition in).
FLOOR_POSITIONS = 2


def _floor_at(
    db: PlanDB, tl: TimelineState, seq: list[Token], first: int, src: Source
) -> tuple[float, int]:
    """Floors on the earliest start and on the position of any placement of
    ``src`` at a position ``>= first`` of ``seq`` (see :func:`source_floor`).
    A position is passed over when even without the transition out the token
    cannot fit before the next one (as :func:`expand` would find). O(1)."""
    earliest, latest = db.stn.earliest, db.stn.latest
    moves, state, dmin = tl.spec.transitions is not None, src.option.state, src.option.duration[0]
    best, alive, n = INF, -1, len(seq)
    for pos in range(first, min(first + FLOOR_POSITIONS, n + 1)):
        est = earliest(seq[pos - 1].end) if pos > 0 else db.h0
        if moves:
            try:
                est += db.setup(tl, prev_state(seq, pos, tl), state)
            except DoesNotFit:
                continue  # no placement at pos
        lft = min(latest(seq[pos].start), src.hi) if pos < n else src.hi
        if max(est, src.lo) + dmin > lft:
            continue
        best, alive = min(best, est), pos if alive < 0 else alive
    last = first + FLOOR_POSITIONS  # positions from here on: after seq[last - 1]
    if last <= n:
        best, alive = min(best, earliest(seq[last - 1].end)), last if alive < 0 else alive
    return best, (alive if alive >= 0 else first)


def rough_floor(db: PlanDB, src: Source) -> Source:
    """Fill in ``src``'s ``est`` and ``load`` with bounds read without its lane
    (the window's start; the spent share and the facts every lane of its
    pool starts with, ``src.lead``), at or below what :func:`source_floor`
    reads: a floor of the floor. O(1)."""
    src.est = max(src.lo, src.ready)
    src.load = src.lead + 10 * spent_share(db, db.timelines[src.timeline])
    return src


def source_floor(db: PlanDB, src: Source) -> Source:
    """Fill in ``src``'s ``first``, ``est`` and ``load`` (see :class:`Source`):
    every placement :func:`expand` can give has ``pos >= first``, an earliest
    start ``>= est`` and a load ``>= load``. O(log lane length).

    ``est``: the window's start, and the least of what each of the first
    :data:`FLOOR_POSITIONS` positions from ``first`` allows (the earliest end
    of the token before it, plus the transition from its state) and what any
    later position does (at least the earliest end of the token before it:
    earliest ends never fall along a lane); ``load``: from the first of those
    positions where the token may fit.  The transitions matter: a
    robot's first slot of the day is right after its start, so without them
    every idle robot of a pool would look as good as the nearest one."""
    tl = db.timelines[src.timeline]
    seq = tl.lanes[src.lane].tokens
    first = _first_position(db, seq, src.lo)
    est, pos = _floor_at(db, tl, seq, first, src)
    # the pool's leading facts bound it too (a position before them cannot fit)
    src.first, src.est = first, max(est, src.lo, src.ready)
    src.load = max(pos, src.lead) + 10 * spent_share(db, tl)
    return src


def expand(db: PlanDB, og: OpenGoal, src: Source) -> list[Place]:
    """Each position of ``src``'s lane where its option fits between the
    neighbours' bounds (with the transitions into and out of it) inside the
    window, in lane order (none for a source whose floor, :func:`source_floor`,
    found no position). O(lane length)."""
    if src.est == INF:
        return []
    opt, unkept, lo_w, hi_w = src.option, src.unkept, src.lo, src.hi
    tl = db.timelines[src.timeline]
    dmin = opt.duration[0]
    spent = spent_share(db, tl)
    earliest, latest = db.stn.earliest, db.stn.latest
    moves = tl.spec.transitions is not None
    state = opt.state
    hinted = _hinted_start(db.hints.get(og.goal.name))
    oi, li = src.option_index, src.lane
    seq = tl.lanes[li].tokens
    n = len(seq)
    misses = _misses(db, seq, hinted) if hinted is not None else None
    first = src.first if src.first >= 0 else _first_position(db, seq, lo_w)
    out: list[Place] = []
    for pos in range(first, n + 1):
        prev = seq[pos - 1] if pos > 0 else None
        nxt = seq[pos] if pos < n else None
        if nxt is not None and latest(nxt.start) < lo_w:
            continue
        if prev is not None and earliest(prev.end) > hi_w:
            break
        est = earliest(prev.end) if prev is not None else db.h0
        next_latest = lft = latest(nxt.start) if nxt is not None else hi_w
        into, out_, detour = 0, 0, 0.0
        if moves:  # the transitions into and out of the new token
            got = _moves(db, tl, seq, pos, state, nxt)
            if got is None:
                continue
            into, out_, detour = got
        est, lft = max(est + into, lo_w), min(lft - out_, hi_w)
        if est + dmin <= lft:
            # room before a token whose time is fixed: the executive absorbs delays there
            fixed = nxt is not None and next_latest <= earliest(nxt.start)
            squeeze = 1.0 / (1.0 + max(lft - est - dmin, 0.0)) if fixed else 0.0
            disorder = misses[pos] if misses is not None else 0
            load = pos + 10 * spent
            out.append(Place(og, opt, oi, src.timeline, li, pos, est, est + dmin, load, "place",
                             detour, squeeze, unkept, disorder, lft))  # fmt: skip
    return out


def _moves(
    db: PlanDB,
    tl: TimelineState,
    seq: list[Token],
    pos: int,
    state: Hashable | None,
    nxt: Token | None,
) -> tuple[int, int, float] | None:
    """The transition times into and out of a token needing ``state`` at ``pos``
    of ``seq``, and the transition time it adds there (``None``: a transition it
    needs is not allowed)."""
    try:
        before = prev_state(seq, pos, tl)
        into = db.setup(tl, before, state)
        if nxt is None:
            return into, 0, float(into)
        out = db.setup(tl, state if state is not None else before, nxt.state)
    except DoesNotFit:
        return None
    return into, out, into + out - _direct(db, tl, before, nxt.state)


def _hinted_start(hint: object) -> float | None:
    """The start of a placement hint ``(option, timeline, lane, start)``, if it is one."""
    if isinstance(hint, tuple) and len(hint) == 4 and isinstance(hint[3], int | float):
        return float(hint[3])
    return None


def _misses(db: PlanDB, seq: list[Token], start: float) -> list[int]:
    """For each position 0..n of ``seq``: how many of its tokens with a known
    time (a hinted goal: its hinted start; a fact: its start) would lie on the
    wrong side of a token hinted to start at ``start``. O(len(seq))."""
    known: list[float | None] = []
    for tok in seq:
        hint = _hinted_start(db.hints.get(tok.goal)) if tok.goal is not None else None
        known.append(db.earliest(tok.start) if tok.fixed else hint)
    later = sum(1 for k in known if k is not None and k < start)  # after pos, should be before
    out = [later]
    earlier = 0  # before pos, should be after
    for k in known:
        if k is not None and k < start:
            later -= 1
        elif k is not None and k > start:
            earlier += 1
        out.append(earlier + later)
    return out


def _direct(db: PlanDB, tl: TimelineState, a: Hashable | None, b: Hashable | None) -> float:
    """The transition time from ``a`` to ``b`` a placement between them replaces."""
    try:
        return db.setup(tl, a, b)
    except DoesNotFit:
        return 0.0


def spent_share(db: PlanDB, tl: TimelineState) -> float:
    """How much of a timeline's reservoir its plan has used, 0..1 (0 without one).

    The level at the end of the sequence (levels cached under the timeline's stamp).
    """
    res = tl.spec.reservoir
    if res is None or res.hi <= res.lo:
        return 0.0
    all_steps = cached_steps(db, tl)
    final = all_steps[-1].after if all_steps else res.initial
    return (res.hi - final) / (res.hi - res.lo)


def _relation_bounds(
    db: PlanDB, master: Token | None, relations: tuple[Relate, ...], longest: float
) -> tuple[float, float]:
    """Cheap bounds on the new token (``lo`` on its start, ``hi`` on its end)
    that its relations to tokens already in the plan imply (the master, facts,
    placed goals); ``longest``: its longest duration."""
    lo, hi = -INF, INF
    for rel in relations:
        if rel.target == "master" and master is None:
            continue  # reported when the placement is applied
        target = db.target(rel, master)
        if target is None:
            continue
        if rel.kind in ("equals", "during", "starts", "ends"):
            lo = max(lo, db.earliest(target.start))
            hi = min(hi, db.latest(target.end))
        elif rel.kind == "before":
            hi = min(hi, db.latest(target.start) - rel.lo)
            lo = max(lo, db.earliest(target.start) - rel.hi - longest)  # the gap's upper end
        elif rel.kind == "after":
            lo = max(lo, db.earliest(target.end) + rel.lo)
            hi = min(hi, db.latest(target.end) + rel.hi + longest)
    return lo, hi


# ------------------------------------------------------------------ choices
def choice_resolvers(db: PlanDB, flaw: ChoiceFlaw) -> Iterator[Resolver]:
    """Take each remaining candidate in order; Stop once ``min`` are taken."""
    ch = flaw.choice
    for i in range(ch.next_index, len(ch.candidates) if len(ch.taken) < ch.hi else 0):
        # taking i skips the ones before it: enough must remain to reach min
        if len(ch.taken) + (len(ch.candidates) - i) < ch.lo:
            break
        yield Take(ch, i, float(i))
    if len(ch.taken) >= ch.lo:
        yield Stop(ch)


# ------------------------------------------------------------------ reservoirs
def reservoir_resolvers(db: PlanDB, flaw: ReservoirFlaw) -> Iterator[Resolver]:
    """Extend a refill before the shortfall (latest first), then insert a new one
    in a gap at or before it (latest gap first).

    An extension raises the refill's minimum duration by what the deficit needs,
    capped by what it can still gain below the maximum (and by its option's
    longest duration).  A new refill is offered with two lengths: long enough to
    fill up from the level it starts at (after travelling to it) — but not so
    much that the next refill would then overflow — and just long enough to
    cover the deficit plus the detour.  Never right next to a refill of the same
    producer (that one is extended instead), nor where it has no time.  Refills
    whose drive there runs short come last: they need another refill (or an
    extension) before them.  O(gaps x producers x lane length), the work of a
    gap done once per kind of producer alike there (same state, duration
    bounds and rate).  In generation order: :func:`reservoir_blocks` flattened.
    """
    for head, rest in reservoir_blocks(db, flaw):
        yield head
        yield from rest


#: Resolvers of one flaw that every order sorts alike, in generation order:
#: the first, made at once, and an iterator over the others, made as read.
Block = tuple[Resolver, Iterator[Resolver]]


def reservoir_blocks(db: PlanDB, flaw: ReservoirFlaw) -> Iterator[Block]:
    """:func:`reservoir_resolvers` in blocks: each extension alone, and the
    new refills of one gap by a run of producers alike (consecutive in the
    reservoir's list: same state, duration bounds and rate, e.g. the stations
    of one charging room) together.  A block's refills differ only by producer
    and length, so every order gives them one key (the gap's score and
    detour): the search sorts the blocks by their first and makes a block's
    others only if it reads on (:func:`~timelines.heuristics.ordered_reservoir_resolvers`).
    O(extensions + gaps x runs) to make the blocks."""
    v = flaw.violation
    tl = db.timelines[v.timeline]
    res = tl.spec.reservoir
    assert res is not None
    seq = tl.lanes[0].tokens
    n = len(seq)
    for ext in _extensions(db, v, res, seq, n):
        yield ext, iter(())
    runs = _alike_runs(res)
    later: list[Block] = []  # refills whose drive runs short: they need another before them
    for pos in range(v.step.index, -1, -1):
        gap = _Gap(
            _level_before(v, pos), prev_state(seq, pos, tl), seq[pos].state if pos < n else None
        )
        headroom = _headroom(res, v, pos)
        alike: dict[tuple[Any, ...], tuple[bool, float, tuple[int, ...]]] = {}
        spans: dict[Hashable | None, tuple[float, float] | None] = {}
        for like, opts in runs:
            state = opts[0].state
            if state not in spans:
                spans[state] = _gap_span(db, tl, seq, pos, state)
            span = spans[state]
            if span is None:
                continue  # a transition it needs is not allowed
            got = alike.get(like)
            if got is None:
                got = alike[like] = _refill_here(db, tl, res, opts[0], v, gap, headroom)
            members = _run_refills(v, seq, pos, opts, span, got)
            head = next(members, None)
            if head is not None:
                if got[0]:
                    later.append((head, members))
                else:
                    yield head, members
    yield from later


def _alike_runs(res: Reservoir) -> list[tuple[tuple[Any, ...], list[Option]]]:
    """The reservoir's producers in runs of consecutive ones alike (state,
    duration bounds, rate), each with that shared kind. O(producers)."""
    runs: list[tuple[tuple[Any, ...], list[Option]]] = []
    for opt in res.producers:
        like = (opt.state, opt.duration, res.rate(opt.value))
        if runs and runs[-1][0] == like:
            runs[-1][1].append(opt)
        else:
            runs.append((like, [opt]))
    return runs


def _run_refills(
    v: Violation,
    seq: list[Token],
    pos: int,
    opts: list[Option],
    span: tuple[float, float],
    got: tuple[bool, float, tuple[int, ...]],
) -> Iterator[Produce]:
    """The new refills at ``pos`` by a run of alike producers ``opts`` (the
    gap's ``span`` and their shared :func:`_refill_here`), producers in order,
    each with its lengths."""
    short, detour, lengths = got
    score: float = 1.0 + len(seq) - pos if short else -pos
    for opt in opts:
        if _next_to_refill(seq, pos, opt):
            continue
        lo, hi = _in_window(span, opt)
        for dur in lengths:
            if lo + dur <= hi:  # else no time for it there: it would be inconsistent
                yield Produce(v.timeline, opt, pos, dur, score, detour=detour, violation=v)


def _gap_span(
    db: PlanDB, tl: TimelineState, seq: list[Token], pos: int, state: Hashable | None
) -> tuple[float, float] | None:
    """Bounds on a token needing ``state`` inserted at ``pos`` of ``seq``: its
    earliest start and latest end as the plan stands (the neighbours' bounds
    and the transitions into and out of it), ``None`` if a transition it needs
    is not allowed.  Any duration above ``latest - earliest`` would close a
    negative cycle through the neighbours, so it need not be tried. O(1)."""
    nxt = seq[pos] if pos < len(seq) else None
    into, out = 0, 0
    if tl.spec.transitions is not None:
        got = _moves(db, tl, seq, pos, state, nxt)
        if got is None:
            return None
        into, out, _detour = got
    est = (db.stn.earliest(seq[pos - 1].end) if pos > 0 else db.h0) + into
    lft = (db.stn.latest(nxt.start) if nxt is not None else db.h1) - out
    return est, lft


def _in_window(span: tuple[float, float], opt: Option) -> tuple[float, float]:
    """``span`` cut to ``opt``'s window (start at or after its start, end at
    or before its end)."""
    lo, hi = span
    if opt.window is not None:
        lo, hi = max(lo, opt.window[0]), min(hi, opt.window[1])
    return lo, hi


def _refill_here(
    db: PlanDB,
    tl: TimelineState,
    res: Reservoir,
    opt: Option,
    v: Violation,
    gap: _Gap,
    headroom: float,
) -> tuple[bool, float, tuple[int, ...]]:
    """A refill by ``opt`` in ``gap``: whether the drive there runs short, its
    detour, and its lengths (:func:`_refill_lengths`)."""
    arrive = gap.level + _move(res, gap.state, opt.state)
    short = arrive < res.lo + res.reserve(opt.state) - EPS and arrive < gap.level
    detour = (
        _direct(db, tl, gap.state, opt.state)
        + _direct(db, tl, opt.state, gap.nxt)
        - _direct(db, tl, gap.state, gap.nxt)
    )
    return short, detour, tuple(_refill_lengths(res, opt, v, gap, headroom))


def _extensions(
    db: PlanDB, v: Violation, res: Reservoir, seq: list[Token], n: int
) -> Iterator[Extend]:
    """The refills before the shortfall lengthened by what the deficit needs,
    latest first; not one that has no time to last that long as the plan
    stands (its latest end less its earliest start)."""
    after = {id(st.token): st.after for st in v.steps if st.token is not None}
    for p in range(v.step.index - 1, -1, -1):
        tok = seq[p]
        rate = res.rate(tok.value)
        if not tok.refill or rate <= 0:
            continue
        room = res.hi - after[id(tok)]
        if room <= EPS:
            continue
        extra = max(math.ceil(min(v.deficit, room) / rate - 1e-9), 1)
        longest = tok.option.duration[1] if tok.option is not None else INF
        duration = min(int(tok.duration[0]) + extra, longest)
        if tok.duration[0] < duration <= _longest_in_time(db, tok):
            yield Extend(v.timeline, tok, int(duration), v, score=-(n + 1 + p))


def _longest_in_time(db: PlanDB, tok: Token) -> float:
    """A bound on how long ``tok`` can last as the plan stands: its latest end
    less its earliest start (any longer closes a negative cycle through the
    origin). O(1)."""
    return db.stn.latest(tok.end) - db.stn.earliest(tok.start)


def _next_to_refill(seq: list[Token], pos: int, opt: Option) -> bool:
    return any(0 <= i < len(seq) and seq[i].refill and seq[i].option is opt for i in (pos - 1, pos))


def _headroom(res: Reservoir, v: Violation, pos: int) -> float:
    """How much the level before the first refill at or after ``pos`` may rise
    before that refill overflows (gains more than fills it up): ``inf`` if none."""
    for st in v.steps:
        tok = st.token
        if tok is not None and tok.refill and st.index >= pos:
            return res.hi - (st.before + res.usage(tok.value, int(tok.duration[0])))
    return INF


@dataclass(frozen=True, slots=True)
class _Gap:
    """Where a refill would go: the level there, the state before and after."""

    level: float
    state: Hashable | None
    nxt: Hashable | None


def _refill_lengths(
    res: Reservoir, opt: Option, v: Violation, gap: _Gap, headroom: float
) -> Iterator[int]:
    """Fill up (within the headroom of the next refill), then just enough (the
    deficit plus the detour to the producer), inside the option's duration bounds."""
    rate = res.rate(opt.value)
    if rate <= 0:
        return
    to, back = _move(res, gap.state, opt.state), _move(res, opt.state, gap.nxt)
    detour = to + back - _move(res, gap.state, gap.nxt)  # <= 0: the way there and back
    need = v.deficit - detour
    fill = min(res.hi - (gap.level + to), max(need, headroom - detour))
    full = max(math.ceil(fill / rate), 1)
    enough = max(math.ceil(need / rate - 1e-9), 1)  # the level tolerates EPS
    lo, hi = opt.duration
    for dur in dict.fromkeys(max(d, int(lo)) for d in (full, min(enough, full))):
        if dur <= hi:
            yield dur


def _move(res: Reservoir, a: Hashable | None, b: Hashable | None) -> float:
    """The reservoir change of a transition from ``a`` to ``b`` (0 if none)."""
    return res.transition_usage(a, b) if a is not None and b is not None and a != b else 0.0


def _level_before(v: Violation, pos: int) -> float:
    """The level at the gap before lane position ``pos`` (after the token at pos-1)."""
    level = None
    st: Step
    for st in v.steps:
        if st.index < pos:
            level = st.after
    return level if level is not None else v.steps[0].before


RESOLVERS: dict[str, Callable[[PlanDB, Flaw], Iterator[Resolver]]] = {
    "goal": goal_resolvers,  # type: ignore[dict-item]
    "choice": choice_resolvers,  # type: ignore[dict-item]
    "reservoir": reservoir_resolvers,  # type: ignore[dict-item]
}
