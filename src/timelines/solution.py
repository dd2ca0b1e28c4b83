"""Reading a finished plan back: tokens per timeline with times and windows.

Transitions (e.g. moves) are implicit during search — a setup time between two
tokens.  :func:`extract` materialises each as a token with its own timepoints
(``a.end <= t.start``, ``t.end - t.start = setup``, ``t.end <= b.start``) so the
executive can dispatch it; by the triangle inequality the STN stays consistent.
Planned times are the earliest consistent times; ``latest_start`` is the STN's
upper bound, so ``[earliest_start, latest_start]`` is the dispatch window.

The plan's STN is :attr:`Solution.stn`: each :class:`PlannedToken` names its
``start_tp``/``end_tp`` timepoints in it, and :func:`stn_edges` lists its
constraints — what a dispatcher needs to build its execution network.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterator
from dataclasses import dataclass, field
from typing import Any

from .errors import UnknownName
from .plan import INF, PlanDB, TimelineState, Token, prev_state
from .problem import Problem, Value
from .reasons import Dropped
from .reservoir import steps
from .stn import STN


@dataclass(frozen=True, slots=True)
class PlannedToken:
    """One token of the finished plan.

    Times are the earliest consistent schedule (``start``/``end``); the STN
    allows ``start`` in ``[earliest_start, latest_start]`` and ``end`` in
    ``[earliest_end, latest_end]``, with ``end - start`` in ``duration``
    (``(min, max)``; a refill's maximum is ``inf``).  ``start_tp``/``end_tp``
    are the token's timepoints in :attr:`Solution.stn`.  ``fixed``: a fact.
    ``transition``: a materialised move from ``frm`` to ``to``.  ``refill``: a
    producer the planner inserted (named ``{value}@{timeline}#{k}``).  ``lane``:
    which of a resource's ``capacity`` lanes holds it (0 on a state variable).
    ``level_before``/``level_after``: the reservoir level around the token at
    the planned durations (``None`` without a reservoir).  A refill ends when it
    stops gaining: if the plan keeps it longer (full before its minimum
    duration), ``end``/``end_tp`` are when it is full (a timepoint added to the
    STN) and the rest until the next token is waiting, not charging.
    """

    name: str
    timeline: str
    value: Value
    state: Hashable | None
    start: float
    end: float
    earliest_start: float
    latest_start: float
    latest_end: float
    fixed: bool
    goal: str | None
    transition: bool = False
    frm: Hashable | None = None
    to: Hashable | None = None
    level_before: float | None = None
    level_after: float | None = None
    start_tp: int = -1
    end_tp: int = -1
    earliest_end: float = -INF
    duration: tuple[float, float] = (0, INF)
    lane: int = 0
    refill: bool = False


def stn_edges(stn: STN) -> Iterator[tuple[int, int, float]]:
    """The constraints of ``stn`` as distance-graph edges ``(u, v, w)``, each
    meaning ``t(v) - t(u) <= w`` (a constraint ``lo <= t(v) - t(u) <= hi`` is
    the two edges ``(u, v, hi)`` and ``(v, u, -lo)``). Read-only. O(edges).
    """
    yield from stn.edges()


@dataclass
class Solution:
    """A plan: tokens per timeline, dropped optional goals and the decisions.

    ``drops`` lists each dropped optional goal with structured reasons
    (:mod:`timelines.reasons`); ``dropped`` is the same as ``(goal, text)``
    pairs.  ``decisions`` is what a re-solve replays (:meth:`hints`).
    ``unpreferred``: goal -> how many of its option's preferred relations
    (``Option.prefer``) the plan does not keep (goals keeping all are absent).
    """

    timelines: dict[str, list[PlannedToken]]
    drops: list[Dropped]
    decisions: dict[str, Any]
    db: PlanDB = field(repr=False)
    choices: dict[str, tuple[str, ...]] = field(default_factory=dict)
    unpreferred: dict[str, int] = field(default_factory=dict)

    @property
    def dropped(self) -> list[tuple[str, str]]:
        """``(goal name, reason text)`` per dropped optional goal."""
        return [(d.goal, d.describe()) for d in self.drops]

    @property
    def stn(self) -> STN:
        """The plan's simple temporal network (transitions included); read it, do
        not change it (the solution's times were read from it)."""
        return self.db.stn

    def edges(self) -> Iterator[tuple[int, int, float]]:
        """The STN's constraints as ``(u, v, w)``: ``t(v) - t(u) <= w`` (:func:`stn_edges`)."""
        return stn_edges(self.db.stn)

    def tokens(self) -> list[PlannedToken]:
        """All tokens, by start time."""
        out = [t for toks in self.timelines.values() for t in toks]
        return sorted(out, key=lambda t: (t.start, t.timeline))

    def token(self, name: str) -> PlannedToken:
        """The token placed for goal or fact ``name``."""
        for toks in self.timelines.values():
            for t in toks:
                if t.name == name:
                    return t
        raise UnknownName(f"no token named {name!r} in the plan")

    def taken(self, choice: str) -> tuple[str, ...]:
        """The candidate labels taken for ``choice`` (``()`` if its option was not
        placed).  Raises :class:`UnknownName` for a name that is no choice of the
        problem."""
        if choice in self.choices:
            return self.choices[choice]
        if choice not in _choice_names(self.db.problem):
            raise UnknownName(f"no choice named {choice!r} in the problem")
        return ()

    def hints(self) -> dict[str, Any]:
        """The decisions, to guide a later re-solve toward this plan: each
        placement with its token's final start (a decision records the start
        when it was made, before later placements pushed the token)."""
        final = {t.name: t.start for toks in self.timelines.values() for t in toks if t.goal}
        out = dict(self.decisions)
        for name, dec in out.items():
            if name in final and isinstance(dec, tuple) and len(dec) == 4:
                out[name] = (*dec[:3], final[name])
        return out


def _choice_names(problem: Problem) -> set[str]:
    """The names of every choice the problem's goals may open. O(goal tree)."""
    return {
        opt.choose.name for g in problem.goal_tree() for opt in g.options if opt.choose is not None
    }


def extract(db: PlanDB) -> Solution:
    """Materialise transitions and read every token's times. O(tokens)."""
    out: dict[str, list[PlannedToken]] = {}
    for name, tl in db.timelines.items():
        levels = _levels(db, tl)
        toks: list[PlannedToken] = []
        for lane in tl.lanes:
            seq = lane.tokens
            for i, tok in enumerate(seq):
                trans = _transition(db, tl, seq, i)
                if trans is not None:
                    toks.append(_planned_transition(db, tl, trans, levels.get(("t", tok.id))))
                level = levels.get(("k", tok.id))
                full = _gain_stop(db, tl, tok, level) if tok.refill and level else None
                toks.append(_planned(db, tok, level, full))
        toks.sort(key=lambda t: (t.start, t.end))
        out[name] = toks
    return Solution(
        out, list(db.drops), dict(db.decisions), db, dict(db.taken), dict(db.unpreferred)
    )


Level = tuple[float, float]


def _levels(db: PlanDB, tl: TimelineState) -> dict[tuple[str, int], Level]:
    """Levels at the planned durations (a refill may be planned longer than the
    minimum its gain was counted at during search)."""
    if tl.spec.reservoir is None:
        return {}
    seq = tl.lanes[0].tokens
    got: dict[tuple[str, int], Level] = {}

    def planned(tok: Token) -> int:
        return int(db.earliest(tok.end) - db.earliest(tok.start))

    for st in steps(tl, planned):
        key = ("k", st.token.id) if st.token is not None else ("t", seq[st.index].id)
        got[key] = (st.before, st.after)
    return got


@dataclass(frozen=True, slots=True)
class _Transition:
    frm: Hashable
    to: Hashable
    start: int
    end: int
    lane: int
    setup: int


def _transition(db: PlanDB, tl: TimelineState, seq: list[Token], i: int) -> _Transition | None:
    """A transition token needed before ``seq[i]``, as timepoints, or None."""
    tok = seq[i]
    frm = prev_state(seq, i, tl)
    if tl.spec.transitions is None or frm is None or tok.state is None or frm == tok.state:
        return None
    d = db.setup(tl, frm, tok.state)
    stn = db.stn
    s = stn.add_timepoint(f"{tl.name}:{frm}->{tok.state}.start")
    e = stn.add_timepoint(f"{tl.name}:{frm}->{tok.state}.end")
    stn.add_constraint(s, e, d, d)
    if i > 0:
        stn.add_constraint(seq[i - 1].end, s, 0, INF)
    else:
        stn.add_constraint(stn.origin, s, db.h0, INF)
    stn.add_constraint(e, tok.start, 0, INF)
    return _Transition(frm, tok.state, s, e, tok.lane, d)


def _planned_transition(
    db: PlanDB, tl: TimelineState, tr: _Transition, level: Level | None
) -> PlannedToken:
    assert tl.spec.transitions is not None
    before, after = level if level is not None else (None, None)
    return PlannedToken(
        f"{tl.name}:{tr.frm}->{tr.to}@{int(db.earliest(tr.start))}",
        tl.name,
        tl.spec.transitions.value(tr.frm, tr.to),
        tr.to,
        db.earliest(tr.start),
        db.earliest(tr.end),
        db.earliest(tr.start),
        db.latest(tr.start),
        db.latest(tr.end),
        False,  # fixed
        None,
        True,  # transition
        tr.frm,
        tr.to,
        before,
        after,
        tr.start,
        tr.end,
        db.earliest(tr.end),
        (tr.setup, tr.setup),
        tr.lane,
    )


def _gain_stop(db: PlanDB, tl: TimelineState, tok: Token, level: Level) -> tuple[int, int] | None:
    """When a refill is planned longer than it takes to fill up, the timepoint
    where it is full and the time that takes (added to the STN): the rest of
    its interval is waiting (docked), not gaining.  ``None`` otherwise."""
    res = tl.spec.reservoir
    assert res is not None
    rate = res.rate(tok.value)
    before = level[0]
    planned = int(db.earliest(tok.end) - db.earliest(tok.start))
    shortest = int(tok.option.duration[0]) if tok.option is not None else 0
    if rate <= 0 or before >= res.hi:
        return None
    d_full = max(math.ceil((res.hi - before) / rate - 1e-9), shortest)
    if d_full >= planned or before + res.usage(tok.value, d_full) < res.hi - 1e-9:
        return None
    stn = db.stn
    full = stn.add_timepoint(f"{tok.name}.full")
    stn.add_constraint(tok.start, full, d_full, d_full)  # end - start >= need > d_full
    stn.add_constraint(full, tok.end, 0, INF)
    return full, d_full


def _planned(
    db: PlanDB, tok: Token, level: Level | None, full: tuple[int, int] | None = None
) -> PlannedToken:
    """A token as planned (fields in PlannedToken's order: positional is faster)."""
    before, after = level if level is not None else (None, None)
    end_tp, duration = (tok.end, tok.duration) if full is None else (full[0], (full[1], full[1]))
    return PlannedToken(
        tok.name,
        tok.timeline,
        tok.value,
        tok.state,
        db.earliest(tok.start),
        db.earliest(end_tp),
        db.earliest(tok.start),
        db.latest(tok.start),
        db.latest(end_tp),
        tok.fixed,
        tok.goal,
        False,  # transition
        None,
        None,
        before,
        after,
        tok.start,
        end_tp,
        db.earliest(end_tp),
        duration,
        tok.lane,
        tok.refill,
    )
