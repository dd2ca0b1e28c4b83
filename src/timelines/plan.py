"""The plan database: timelines with their token sequences, on one STN.

Every token has a start and an end timepoint.  A timeline keeps its tokens in
``capacity`` *lanes*; inside a lane tokens are totally ordered by STN
constraints (``a.end + setup <= b.start``), so a lane never overlaps and a
resource of capacity k never holds more than k tokens at any time of any
schedule the STN allows — the flexible windows handed to an executive are safe.

Changes to the database (tokens, lane insertions, agenda entries) are recorded on
a trail beside the STN's own; :meth:`PlanDB.mark` / :meth:`PlanDB.undo` give the
search cheap chronological backtracking.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass, field
from typing import Any

from .problem import INF, Fact, Goal, Option, Problem, Relate, TimelineSpec, Value
from .stn import STN, Mark


@dataclass(eq=False)
class Token:
    """A value held over ``[t(start), t(end)]`` on a timeline lane."""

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
    stamp: int = 0  # changes whenever a lane changes; unique per content (see PlanDB.insert)

    @property
    def name(self) -> str:
        return self.spec.name


def relation_edges(
    kind: str, a: Token, b: Token, lo: int, hi: float
) -> list[tuple[int, int, float, float]]:
    """STN constraints ``(u, v, lo, hi)`` meaning ``a KIND b``.

    before: ``b.start - a.end in [lo, hi]``; after: ``a.start - b.end in [lo, hi]``;
    meets/met_by: the gap is 0; equals: same start and end; during: ``a`` inside
    ``b``; contains: ``b`` inside ``a``; starts/ends: same start/end and ``a``
    inside ``b``; overlaps: ``a`` starts first and ends inside ``b``.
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


@dataclass(frozen=True)
class OpenGoal:
    """An agenda entry: a goal waiting to be placed, with its master token."""

    goal: Goal
    master: Token | None
    required: bool


@dataclass(frozen=True)
class OpenChoice:
    """An agenda entry: a choice with the candidates taken so far."""

    name: str
    candidates: tuple[tuple[str, tuple[Goal, ...]], ...]
    lo: int
    hi: int
    master: Token
    next_index: int = 0
    taken: tuple[str, ...] = ()


@dataclass(frozen=True)
class DBMark:
    """A checkpoint of the database and its STN."""

    stn: Mark
    trail: int


class PlanDB:
    """Timelines, tokens, agenda and the STN, with undo."""

    def __init__(self, problem: Problem):
        self.problem = problem
        self.stn = STN()
        self.h0, self.h1 = problem.horizon
        self.timelines: dict[str, TimelineState] = {
            name: TimelineState(spec, [Lane() for _ in range(spec.capacity)])
            for name, spec in problem.timelines.items()
        }
        self.tokens: list[Token] = []
        self.facts: dict[str, Token] = {}
        self.open_goals: tuple[OpenGoal, ...] = ()
        self.choices: tuple[OpenChoice, ...] = ()
        self.dropped: tuple[tuple[str, str], ...] = ()
        self.decisions: dict[str, Any] = {}
        self.pins: dict[str, int] = {}  # goal name -> start time it must keep (re-solving)
        self._trail: list[Callable[[], None]] = []
        self._stamps = 0
        self.cache: dict[str, tuple[int, Any]] = {}  # timeline -> (stamp, derived data)
        self.goal_slack: dict[int, tuple[Goal, float]] = {}  # id(goal) -> (goal, window slack)
        self.reservoirs = [tl for tl in self.timelines.values() if tl.spec.reservoir is not None]

    # ------------------------------------------------------------------ undo
    def mark(self) -> DBMark:
        """A checkpoint. O(1)."""
        return DBMark(self.stn.checkpoint(), len(self._trail))

    def undo(self, mark: DBMark) -> None:
        """Return to ``mark`` (which stays valid). O(changes undone).

        Raises ``ValueError`` (changing nothing) for a mark that no longer exists.
        """
        if not self.stn.alive(mark.stn):
            raise ValueError(f"mark {mark!r} does not exist any more (rolled back past)")
        trail = self._trail
        while len(trail) > mark.trail:
            trail.pop()()
        self.stn.rollback(mark.stn)

    def set_attr(self, name: str, value: Any) -> None:
        """Set a database attribute, recording the old value on the trail."""
        old = getattr(self, name)
        setattr(self, name, value)
        self._trail.append(lambda: setattr(self, name, old))

    def set_decision(self, key: str, value: Any) -> None:
        """Record a decision (read back by re-solving), undoably."""
        had = key in self.decisions
        old = self.decisions.get(key)
        self.decisions[key] = value

        def back() -> None:
            if had:
                self.decisions[key] = old
            else:
                del self.decisions[key]

        self._trail.append(back)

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
        )
        self.tokens.append(tok)
        self._trail.append(lambda: self._pop_token())
        stn.add_constraint(stn.origin, s, self.h0, self.h1)
        stn.add_constraint(stn.origin, e, self.h0, self.h1)
        stn.add_constraint(s, e, duration[0], duration[1])
        return tok

    def _pop_token(self) -> None:
        self.tokens.pop()

    def insert(self, tok: Token, lane: int, pos: int) -> None:
        """Put ``tok`` at ``pos`` of ``lane`` and order it with its neighbours.

        Posts ``prev.end + setup <= tok.start`` and ``tok.end + setup <= next.start``
        where ``setup`` is the transition time between their states (the first
        token of a lane is also kept ``setup`` after the horizon start, leaving
        the initial state).  When stateless tokens follow, the transition to the
        next token *with* a state is posted in the gap just before it.  Raises
        ``Inconsistent`` (caller undoes) or ``ValueError`` if a transition is not
        allowed.  O(lane length) for the list insertion plus a few STN adds.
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
        old_stamp = tl.stamp
        self._stamps += 1
        tl.stamp = self._stamps

        def back() -> None:
            seq.pop(pos)
            tl.stamp = old_stamp

        self._trail.append(back)

    def order(self, a: Token, b: Token, gap: int) -> None:
        """Post ``a.end + gap <= b.start``."""
        self.stn.add_constraint(a.end, b.start, gap, INF)

    @staticmethod
    def setup(tl: TimelineState, a: Hashable | None, b: Hashable | None) -> int:
        """Least time between a token ending in state ``a`` and one needing ``b``."""
        if tl.spec.transitions is None or a is None or b is None or a == b:
            return 0
        d = tl.spec.transitions.duration(a, b)
        if d is None:
            raise ValueError(f"timeline {tl.name}: no transition from {a!r} to {b!r}")
        return d

    def relate(self, tok: Token, rel: Relate, master: Token | None) -> None:
        """Compile ``tok rel.kind target`` into STN constraints."""
        if rel.target == "master":
            if master is None:
                raise ValueError(f"{tok.name}: relation to 'master' but the goal has no master")
            target = master
        else:
            target = self.facts[rel.target]
        for u, v, lo, hi in relation_edges(rel.kind, tok, target, rel.lo, rel.hi):
            self.stn.add_constraint(u, v, lo, hi)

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
        raise ValueError(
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
        transition into each token, tokens inside the horizon. O(tokens x Dijkstra)."""
        self.stn._check()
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
