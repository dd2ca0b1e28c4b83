"""Reading a finished plan back: tokens per timeline with times and windows.

Transitions (e.g. moves) are implicit during search — a setup time between two
tokens.  :func:`extract` materialises each as a token with its own timepoints
(``a.end <= t.start``, ``t.end - t.start = setup``, ``t.end <= b.start``) so the
executive can dispatch it; by the triangle inequality the STN stays consistent.
Planned times are the earliest consistent times; ``latest_start`` is the STN's
upper bound, so ``[earliest_start, latest_start]`` is the dispatch window.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass, field
from typing import Any

from .plan import INF, PlanDB, TimelineState, Token, prev_state
from .problem import Value
from .reservoir import steps


@dataclass(frozen=True)
class PlannedToken:
    """One token of the finished plan."""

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


@dataclass
class Solution:
    """A plan: tokens per timeline, dropped optional goals and the decisions."""

    timelines: dict[str, list[PlannedToken]]
    dropped: list[tuple[str, str]]
    decisions: dict[str, Any]
    db: PlanDB = field(repr=False)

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
        raise KeyError(f"no token named {name!r} in the plan")

    def hints(self) -> dict[str, Any]:
        """The decisions, to guide a later re-solve toward this plan."""
        return dict(self.decisions)


def extract(db: PlanDB) -> Solution:
    """Materialise transitions and read every token's times. O(tokens)."""
    out: dict[str, list[PlannedToken]] = {}
    for name, tl in db.timelines.items():
        levels = _levels(tl)
        toks: list[PlannedToken] = []
        for lane in tl.lanes:
            seq = lane.tokens
            for i, tok in enumerate(seq):
                trans = _transition(db, tl, seq, i)
                if trans is not None:
                    toks.append(_planned_transition(db, tl, trans, levels.get(("t", tok.id))))
                toks.append(_planned(db, tok, levels.get(("k", tok.id))))
        toks.sort(key=lambda t: (t.start, t.end))
        out[name] = toks
    return Solution(out, list(db.dropped), dict(db.decisions), db)


def _levels(tl: TimelineState) -> dict[tuple[str, int], tuple[float, float]]:
    if tl.spec.reservoir is None:
        return {}
    seq = tl.lanes[0].tokens
    got: dict[tuple[str, int], tuple[float, float]] = {}
    for st in steps(tl):
        key = ("k", st.token.id) if st.token is not None else ("t", seq[st.index].id)
        got[key] = (st.before, st.after)
    return got


def _transition(db: PlanDB, tl: TimelineState, seq: list[Token], i: int):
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
    return (frm, tok.state, s, e)


def _planned_transition(db: PlanDB, tl: TimelineState, trans, level) -> PlannedToken:
    frm, to, s, e = trans
    assert tl.spec.transitions is not None
    value = tl.spec.transitions.value(frm, to)
    before, after = level if level is not None else (None, None)
    return PlannedToken(
        f"{tl.name}:{frm}->{to}@{int(db.earliest(s))}",
        tl.name,
        value,
        to,
        db.earliest(s),
        db.earliest(e),
        db.earliest(s),
        db.latest(s),
        db.latest(e),
        False,
        None,
        True,
        frm,
        to,
        before,
        after,
        s,
        e,
    )


def _planned(db: PlanDB, tok: Token, level) -> PlannedToken:
    before, after = level if level is not None else (None, None)
    return PlannedToken(
        tok.name,
        tok.timeline,
        tok.value,
        tok.state,
        db.earliest(tok.start),
        db.earliest(tok.end),
        db.earliest(tok.start),
        db.latest(tok.start),
        db.latest(tok.end),
        tok.fixed,
        tok.goal,
        False,
        None,
        None,
        before,
        after,
        tok.start,
        tok.end,
    )
