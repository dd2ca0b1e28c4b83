"""The plan database: timelines with their token sequences, on one STN.

Every token has a start and an end timepoint.  A timeline keeps its tokens in
``capacity`` *lanes*; inside a lane tokens are totally ordered by STN
constraints (``a.end + setup <= b.start``), so a lane never overlaps and a
resource of capacity k never holds more than k tokens at any time of any
schedule the STN allows — the flexible windows handed to an executive are safe.

Beside the tokens the database keeps the search's bookkeeping: the *agenda* of
open goals (:class:`Agenda`, sorted so that the next goal to work on is found in
O(log n)), the open choices, the dropped goals with their reasons, the goals
settled so far (placed or dropped: relations to a goal wait until it is placed),
and the decisions a re-solve replays.

Every change is recorded on a trail of small typed records beside the STN's
own; :meth:`PlanDB.mark` / :meth:`PlanDB.undo` give the search cheap
chronological backtracking (O(changes undone)).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple

from sortedcontainers import SortedList  # type: ignore[import-untyped]

from .errors import DeadMark, DoesNotFit
from .problem import INF, Fact, Goal, Option, Problem, Relate, TimelineSpec, Value
from .reasons import Dropped
from .stn import STN, Mark


@dataclass(eq=False, slots=True)
class Token:
    """A value held over ``[t(start), t(end)]`` on a timeline lane.

    ``duration`` is ``(min, max)``; a refill's minimum grows when the search
    extends it (:meth:`PlanDB.extend`).  ``refill`` marks a producer token the
    planner inserted for a reservoir.
    """

    id: int
    name: str
    timeline: str
    value: Value
    start: int
    end: int
    duration: tuple[int, float]
    state: Hashable | None
    fixed: bool = False
    goal: str | None = None
    option: Option | None = None
    lane: int = 0
    refill: bool = False

    def __repr__(self) -> str:
        return f"Token({self.name}: {self.value} on {self.timeline})"


@dataclass
class Lane:
    """One sequence of non-overlapping tokens."""

    tokens: list[Token] = field(default_factory=list)


@dataclass
class TimelineState:
    """A timeline's spec with its lanes."""

    spec: TimelineSpec
    lanes: list[Lane]
    stamp: int = 0  # changes whenever a lane or a duration changes; unique per content

    @property
    def name(self) -> str:
        return self.spec.name


def relation_edges(
    kind: str, a: Token, b: Token, lo: int, hi: float
) -> list[tuple[int, int, float, float]]:
    """STN constraints ``(u, v, lo, hi)`` meaning ``a KIND b`` (see :class:`Relate`).

    before: ``b.start - a.end in [lo, hi]``; after: ``a.start - b.end in [lo, hi]``;
    meets/met_by: the gap is 0; equals: same start and end; during: ``a`` inside
    ``b``; contains: ``b`` inside ``a``; starts/ends: same start/end and ``a``
    inside ``b``; overlaps: ``a`` starts first and ends inside ``b``.  Every
    inequality is non-strict (``during`` allows shared endpoints).
    """
    table: dict[str, list[tuple[int, int, float, float]]] = {
        "before": [(a.end, b.start, lo, hi)],
        "after": [(b.end, a.start, lo, hi)],
        "meets": [(a.end, b.start, 0, 0)],
        "met_by": [(b.end, a.start, 0, 0)],
        "equals": [(a.start, b.start, 0, 0), (a.end, b.end, 0, 0)],
        "during": [(b.start, a.start, 0, INF), (a.end, b.end, 0, INF)],
        "contains": [(a.start, b.start, 0, INF), (b.end, a.end, 0, INF)],
        "starts": [(a.start, b.start, 0, 0), (a.end, b.end, 0, INF)],
        "ends": [(a.end, b.end, 0, 0), (b.start, a.start, 0, INF)],
        "overlaps": [(a.start, b.start, 0, INF), (b.start, a.end, 0, INF), (a.end, b.end, 0, INF)],
    }
    return table[kind]


@dataclass(frozen=True, slots=True)
class OpenGoal:
    """An agenda entry: a goal waiting to be placed, with its master token."""

    goal: Goal
    master: Token | None
    required: bool


@dataclass(frozen=True, slots=True)
class OpenChoice:
    """An agenda entry: a choice with the candidates taken so far."""

    name: str
    candidates: tuple[tuple[str, tuple[Goal, ...]], ...]
    lo: int
    hi: int
    master: Token
    next_index: int = 0
    taken: tuple[str, ...] = ()


# ------------------------------------------------------------------ the agenda
#: Agenda classes, in the order the search works on them (see flaws.select_flaw).
SLAVE, REQUIRED, OPTIONAL = 0, 1, 2

#: A goal's rank in its agenda class (lower first; ties: the order goals were opened).
Rank = Callable[[Goal], tuple[Any, ...]]


def _unranked(goal: Goal) -> tuple[Any, ...]:
    return ()


class _Entry(NamedTuple):
    rank: tuple[Any, ...]
    seq: int
    open: OpenGoal


def agenda_class(og: OpenGoal) -> int:
    """SLAVE (required, posted by a token), REQUIRED (top level) or OPTIONAL."""
    if not og.required:
        return OPTIONAL
    return SLAVE if og.master is not None else REQUIRED


class Agenda:
    """The open goals, split in the three classes of :func:`agenda_class`, each a
    sorted list of ``(rank(goal), seq, open goal)``: the first goal of a class is
    found in O(1), an add or remove costs O(log n).  ``seq`` counts openings, so
    ties keep the order goals were opened in."""

    def __init__(self, rank: Rank = _unranked):
        self._rank = rank
        self._classes: tuple[SortedList, SortedList, SortedList] = (
            SortedList(),
            SortedList(),
            SortedList(),
        )
        self._entries: dict[int, _Entry] = {}  # id(open goal) -> its entry
        self._seq = 0

    def new_entry(self, og: OpenGoal) -> _Entry:
        self._seq += 1
        return _Entry(self._rank(og.goal), self._seq, og)

    def add(self, entry: _Entry) -> None:
        self._classes[agenda_class(entry.open)].add(entry)
        self._entries[id(entry.open)] = entry

    def remove(self, entry: _Entry) -> None:
        self._classes[agenda_class(entry.open)].remove(entry)
        del self._entries[id(entry.open)]

    def entry(self, og: OpenGoal) -> _Entry:
        """The entry of an open goal; ``KeyError`` when it is not open."""
        return self._entries[id(og)]

    def first(self, cls: int) -> OpenGoal | None:
        """The first open goal of class ``cls`` (``None`` if the class is empty)."""
        entries = self._classes[cls]
        return entries[0].open if entries else None

    def goals(self) -> tuple[OpenGoal, ...]:
        """Every open goal in the order it was opened. O(n log n)."""
        return tuple(e.open for e in sorted(self._entries.values(), key=lambda e: e.seq))

    def __len__(self) -> int:
        return len(self._entries)

    def _check(self) -> None:
        assert sum(len(c) for c in self._classes) == len(self._entries)
        for cls, entries in enumerate(self._classes):
            for e in entries:
                assert agenda_class(e.open) == cls and self._entries[id(e.open)] is e


# ------------------------------------------------------------- trail records
class _NewToken(NamedTuple):
    """A token was appended to ``PlanDB.tokens``."""


_NEW_TOKEN = _NewToken()


class _Inserted(NamedTuple):
    tokens: list[Token]
    pos: int
    timeline: TimelineState
    stamp: int


class _Extended(NamedTuple):
    token: Token
    duration: tuple[int, float]
    timeline: TimelineState
    stamp: int


class _Opened(NamedTuple):
    entry: _Entry


class _Closed(NamedTuple):
    entry: _Entry


class _Choices(NamedTuple):
    old: tuple[OpenChoice, ...]


class _Dropped(NamedTuple):
    """A drop was appended to ``PlanDB.drops``."""


_DROPPED = _Dropped()


class _Item(NamedTuple):
    """``store[key]`` was set; ``had``/``old`` say what it was."""

    store: dict[str, Any]
    key: str
    had: bool
    old: Any


_Record = _NewToken | _Inserted | _Extended | _Opened | _Closed | _Choices | _Dropped | _Item


@dataclass(frozen=True, slots=True)
class DBMark:
    """A checkpoint of the database and its STN."""

    stn: Mark
    trail: int


class PlanDB:
    """Timelines, tokens, agenda and the STN, with undo.

    ``pins`` maps goal names to the start time they must keep (re-solving);
    ``rank`` orders the agenda (see :class:`Agenda`; the search passes the flaw
    order's key).
    """

    def __init__(
        self, problem: Problem, *, pins: Mapping[str, int] | None = None, rank: Rank | None = None
    ):
        self.problem = problem
        self.stn = STN()
        self.h0, self.h1 = problem.horizon
        self.timelines: dict[str, TimelineState] = {
            name: TimelineState(spec, [Lane() for _ in range(spec.capacity)])
            for name, spec in problem.timelines.items()
        }
        self.tokens: list[Token] = []
        self.facts: dict[str, Token] = {}
        self.pins: Mapping[str, int] = dict(pins or {})
        self.hints: Mapping[str, Any] = {}  # the run's hints (placements read their order)
        self.prefer = False  # also offer placements keeping options' preferred relations
        self.agenda = Agenda(rank or _unranked)
        self.choices: tuple[OpenChoice, ...] = ()
        self.drops: list[Dropped] = []  # in the order the goals were dropped
        self.decisions: dict[str, Any] = {}
        self.taken: dict[str, tuple[str, ...]] = {}  # choice name -> candidates taken
        self.unpreferred: dict[str, int] = {}  # goal -> preferred relations it does not keep
        self.settled: dict[str, Token | None] = {}  # top-level goal -> its token (None: dropped)
        self.waiting: dict[str, tuple[tuple[Token, Relate], ...]] = {}  # goal -> relations to it
        self.refill_counts: dict[str, int] = {}  # timeline -> refills inserted (for names)
        self._trail: list[_Record] = []
        self._stamps = 0
        self.reservoirs = [tl for tl in self.timelines.values() if tl.spec.reservoir is not None]

    def rerank(self, rank: Rank) -> None:
        """Rank the goals opened from now on by ``rank``; the agenda must be empty
        (a database reused for another search, undone to before its goals)."""
        if len(self.agenda):
            raise ValueError("rerank: the agenda still holds open goals; undo to before them")
        self.agenda = Agenda(rank)

    @property
    def stamp_clock(self) -> int:
        """A counter that moves whenever some timeline's stamp may have changed
        (an insertion, an extension, or undoing one) and never repeats: a value
        kept under it is valid while it stands. O(1)."""
        return self._stamps

    # ------------------------------------------------------------------ undo
    def mark(self) -> DBMark:
        """A checkpoint. O(1)."""
        return DBMark(self.stn.checkpoint(), len(self._trail))

    def undo(self, mark: DBMark) -> None:
        """Return to ``mark`` (which stays valid). O(changes undone).

        Raises :class:`DeadMark` (changing nothing) for a mark that no longer exists.
        """
        try:  # the STN checks the mark before it changes anything (O(1) for the newest)
            self.stn.rollback(mark.stn)
        except ValueError as err:
            raise DeadMark(f"mark {mark!r} does not exist any more (rolled back past)") from err
        trail = self._trail  # plan records never read the STN: their order does not matter
        while len(trail) > mark.trail:
            self._revert(trail.pop())

    def _revert(self, rec: _Record) -> None:
        if isinstance(rec, _Item):
            if rec.had:
                rec.store[rec.key] = rec.old
            else:
                del rec.store[rec.key]
        elif isinstance(rec, _Opened):
            self.agenda.remove(rec.entry)
        elif isinstance(rec, _Closed):
            self.agenda.add(rec.entry)
        elif isinstance(rec, _Inserted):
            rec.tokens.pop(rec.pos)
            rec.timeline.stamp = rec.stamp
            self._stamps += 1  # the clock moves on (stamps stay unique)
        elif isinstance(rec, _NewToken):
            self.tokens.pop()
        elif isinstance(rec, _Choices):
            self.choices = rec.old
        elif isinstance(rec, _Dropped):
            self.drops.pop()
        else:
            rec.token.duration = rec.duration
            rec.timeline.stamp = rec.stamp
            self._stamps += 1

    # ------------------------------------------------------ typed setters
    @property
    def open_goals(self) -> tuple[OpenGoal, ...]:
        """The open goals in the order they were opened. O(n log n)."""
        return self.agenda.goals()

    def open(self, og: OpenGoal) -> None:
        """Put ``og`` on the agenda, undoably. O(log n)."""
        entry = self.agenda.new_entry(og)
        self.agenda.add(entry)
        self._trail.append(_Opened(entry))

    def close(self, og: OpenGoal) -> None:
        """Take ``og`` off the agenda, undoably. O(log n)."""
        entry = self.agenda.entry(og)
        self.agenda.remove(entry)
        self._trail.append(_Closed(entry))

    def set_open_goals(self, goals: Iterable[OpenGoal]) -> None:
        """Replace the whole agenda (in this order), undoably. O(n log n)."""
        for og in self.open_goals:
            self.close(og)
        for og in goals:
            self.open(og)

    def set_choices(self, choices: tuple[OpenChoice, ...]) -> None:
        """Replace the open choices, undoably."""
        self._trail.append(_Choices(self.choices))
        self.choices = choices

    def add_drop(self, drop: Dropped) -> None:
        """Record a dropped goal with its reasons, undoably."""
        self.drops.append(drop)
        self._trail.append(_DROPPED)

    def _set_item(self, store: dict[str, Any], key: str, value: Any) -> None:
        had = key in store
        self._trail.append(_Item(store, key, had, store.get(key)))
        store[key] = value

    def set_decision(self, key: str, value: Any) -> None:
        """Record a decision (read back by re-solving), undoably."""
        self._set_item(self.decisions, key, value)

    def count_refill(self, timeline: str) -> int:
        """Count one more refill on ``timeline`` (undoably) and return the count."""
        k = self.refill_counts.get(timeline, 0) + 1
        self._set_item(self.refill_counts, timeline, k)
        return k

    def set_taken(self, choice: str, labels: tuple[str, ...]) -> None:
        """Record the candidates taken so far for ``choice``, undoably."""
        self._set_item(self.taken, choice, labels)

    def set_unpreferred(self, goal: str, unkept: int) -> None:
        """Record that ``goal`` was placed without ``unkept`` of its option's
        preferred relations, undoably."""
        self._set_item(self.unpreferred, goal, unkept)

    # ---------------------------------------------------------------- tokens
    def new_token(
        self,
        name: str,
        timeline: str,
        value: Value,
        duration: tuple[int, float],
        state: Hashable | None,
        *,
        fixed: bool = False,
        goal: str | None = None,
        option: Option | None = None,
        refill: bool = False,
    ) -> Token:
        """Create a token (two timepoints inside the horizon, duration bounds).

        Raises :class:`timelines.stn.Inconsistent` if the bounds cannot hold;
        the caller undoes to its mark.
        """
        stn = self.stn
        s = stn.add_timepoint(f"{name}.start")
        e = stn.add_timepoint(f"{name}.end")
        tok = Token(
            len(self.tokens),
            name,
            timeline,
            value,
            s,
            e,
            duration,
            state,
            fixed=fixed,
            goal=goal,
            option=option,
            refill=refill,
        )
        self.tokens.append(tok)
        self._trail.append(_NEW_TOKEN)
        stn.add_constraint(stn.origin, s, self.h0, self.h1)
        stn.add_constraint(stn.origin, e, self.h0, self.h1)
        stn.add_constraint(s, e, duration[0], duration[1])
        return tok

    def insert(self, tok: Token, lane: int, pos: int) -> None:
        """Put ``tok`` at ``pos`` of ``lane`` and order it with its neighbours.

        Posts ``prev.end + setup <= tok.start`` and ``tok.end + setup <= next.start``
        where ``setup`` is the transition time between their states (the first
        token of a lane is also kept ``setup`` after the horizon start, leaving
        the initial state).  When stateless tokens follow, the transition to the
        next token *with* a state is posted in the gap just before it.  Raises
        ``Inconsistent`` or :class:`DoesNotFit` if a transition is not allowed
        (the caller undoes).  O(lane length) for the list insertion plus a few
        STN adds.
        """
        tl = self.timelines[tok.timeline]
        seq = tl.lanes[lane].tokens
        prev = seq[pos - 1] if pos > 0 else None
        nxt = seq[pos] if pos < len(seq) else None
        before = prev_state(seq, pos, tl)
        into = self.setup(tl, before, tok.state)
        if prev is not None:
            self.order(prev, tok, into)
        elif into:
            self.stn.add_constraint(self.stn.origin, tok.start, self.h0 + into, INF)
        out_state = tok.state if tok.state is not None else before
        if nxt is not None:
            self.order(tok, nxt, self.setup(tl, out_state, nxt.state))
            if nxt.state is None and tok.state is not None:
                j = next((k for k in range(pos + 1, len(seq)) if seq[k].state is not None), None)
                if j is not None:
                    self.order(seq[j - 1], seq[j], self.setup(tl, out_state, seq[j].state))
        seq.insert(pos, tok)
        tok.lane = lane
        self._trail.append(_Inserted(seq, pos, tl, tl.stamp))
        self._stamps += 1
        tl.stamp = self._stamps

    def extend(self, tok: Token, duration: int) -> None:
        """Raise ``tok``'s minimum duration to ``duration`` (a refill lasting longer).

        Raises ``Inconsistent`` (nothing changed) if the STN cannot take it.
        """
        self.stn.add_constraint(tok.start, tok.end, duration, INF)
        tl = self.timelines[tok.timeline]
        self._trail.append(_Extended(tok, tok.duration, tl, tl.stamp))
        tok.duration = (duration, tok.duration[1])
        self._stamps += 1
        tl.stamp = self._stamps

    def order(self, a: Token, b: Token, gap: int) -> None:
        """Post ``a.end + gap <= b.start``."""
        self.stn.add_constraint(a.end, b.start, gap, INF)

    @staticmethod
    def setup(tl: TimelineState, a: Hashable | None, b: Hashable | None) -> int:
        """Least time between a token ending in state ``a`` and one needing ``b``.

        Raises :class:`DoesNotFit` when the transition is not allowed.
        """
        if tl.spec.transitions is None or a is None or b is None or a == b:
            return 0
        d = tl.spec.transitions.duration(a, b)
        if d is None:
            raise DoesNotFit(f"timeline {tl.name}: no transition from {a!r} to {b!r}")
        return d

    # ------------------------------------------------------------- relations
    def target(self, rel: Relate, master: Token | None) -> Token | None:
        """The token ``rel`` refers to, when it is in the plan: the master, a fact,
        or a placed top-level goal (``None`` if that goal is open or dropped).

        Raises :class:`DoesNotFit` for ``"master"`` on a goal that has none.
        """
        if rel.target == "master":
            if master is None:
                raise DoesNotFit(f"relation to 'master' but the goal has no master ({rel})")
            return master
        fact = self.facts.get(rel.target)
        return fact if fact is not None else self.settled.get(rel.target)

    def relate(self, tok: Token, rel: Relate, master: Token | None) -> None:
        """Compile ``tok rel.kind target`` into STN constraints.

        A relation to a goal that is not placed yet waits until it is (see
        :meth:`settle`); one to a dropped goal is vacuous.
        """
        target = self.target(rel, master)
        if target is not None:
            self._post(tok, rel, target)
        elif rel.target not in self.settled:
            waiting = self.waiting.get(rel.target, ())
            self._set_item(self.waiting, rel.target, waiting + ((tok, rel),))

    def _post(self, tok: Token, rel: Relate, target: Token) -> None:
        for u, v, lo, hi in relation_edges(rel.kind, tok, target, rel.lo, rel.hi):
            self.stn.add_constraint(u, v, lo, hi)

    def settle(self, goal: str, tok: Token | None) -> None:
        """Record that top-level ``goal`` was placed as ``tok`` (or dropped: ``None``)
        and post the relations that waited for it. Raises ``Inconsistent``."""
        self._set_item(self.settled, goal, tok)
        waiting = self.waiting.get(goal)
        if waiting is None:
            return
        self._set_item(self.waiting, goal, ())
        if tok is not None:
            for other, rel in waiting:
                self._post(other, rel, tok)

    # ----------------------------------------------------------------- facts
    def add_fact(self, fact: Fact) -> Token:
        """Place a fact: a fixed token at its times, sequenced on its timeline."""
        tl = self.timelines[fact.timeline]
        tok = self.new_token(
            fact.name,
            fact.timeline,
            fact.value,
            (fact.end - fact.start, fact.end - fact.start),
            fact.state,
            fixed=True,
        )
        self.stn.add_constraint(self.stn.origin, tok.start, fact.start, fact.start)
        lane, pos = self._fact_slot(tl, fact)
        self.insert(tok, lane, pos)
        self.facts[fact.name] = tok
        return tok

    def _fact_slot(self, tl: TimelineState, fact: Fact) -> tuple[int, int]:
        """The first lane where the fact fits between fixed tokens, by start time."""
        for li, lane in enumerate(tl.lanes):
            seq = lane.tokens
            pos = 0
            while pos < len(seq) and self.stn.earliest(seq[pos].start) < fact.start:
                pos += 1
            prev_ok = pos == 0 or self.stn.latest(seq[pos - 1].end) <= fact.start
            next_ok = pos == len(seq) or self.stn.earliest(seq[pos].start) >= fact.end
            if prev_ok and next_ok:
                return li, pos
        raise DoesNotFit(
            f"fact {fact.name!r} overlaps other facts on {tl.name} beyond its capacity "
            f"{tl.spec.capacity}"
        )

    # ------------------------------------------------------------------ views
    def earliest(self, tp: int) -> float:
        return self.stn.earliest(tp)

    def latest(self, tp: int) -> float:
        return self.stn.latest(tp)

    def _check(self) -> None:
        """Assert invariants: every lane ordered in the STN with room for the
        transition into each token, tokens inside the horizon, the agenda sorted
        into its classes. O(tokens x Dijkstra)."""
        self.stn._check()
        self.agenda._check()
        for tl in self.timelines.values():
            for lane in tl.lanes:
                seq = lane.tokens
                for i, tok in enumerate(seq):
                    assert (
                        self.h0
                        <= self.stn.earliest(tok.start)
                        <= self.stn.latest(tok.end)
                        <= self.h1
                    )
                    gap = self.setup(tl, prev_state(seq, i, tl), tok.state)
                    if i == 0:
                        assert self.stn.earliest(tok.start) >= self.h0 + gap, (
                            f"{tok} leaves too early"
                        )
                    else:
                        assert self.stn.distance(tok.start, seq[i - 1].end) <= -gap, (
                            f"{seq[i - 1]} not {gap} before {tok}"
                        )


def prev_state(seq: list[Token], pos: int, tl: TimelineState) -> Hashable | None:
    """The state a lane is in just before position ``pos``."""
    for i in range(pos - 1, -1, -1):
        if seq[i].state is not None:
            return seq[i].state
    return tl.spec.initial_state
