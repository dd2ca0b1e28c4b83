"""The refills a reservoir flaw leaves out for want of time would all fail.

``reservoir_resolvers`` does not offer a refill (insert or extension) whose
duration cannot fit in the time the plan leaves it (a new refill: between its
neighbours' bounds, with the transitions; an extension: the refill's latest
end less its earliest start).  Applying one anyway must raise
``Inconsistent``: the prune only saves the search work, it never loses a plan.
Random lanes of a rover (work at fixed or loose times, two places) check it.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from timelines.errors import DoesNotFit
from timelines.plan import PlanDB
from timelines.problem import Option, Problem, Reservoir, Transitions, Value
from timelines.resolvers import Produce, _gap_span, _in_window, _longest_in_time
from timelines.stn import Inconsistent

INF = math.inf
H1 = 200


def drive(a: str, b: str) -> int:
    return 0 if a == b else 10


def rover(window: tuple[int, float] | None) -> Problem:
    p = Problem((0, H1))
    charge = Option("rv", Value.of("charge"), (1, 100), state="base", window=window)

    def usage(v: Value, d: int) -> float:
        return {"charge": 2.0 * d, "work": -10.0}.get(v.name, 0.0)

    p.state_variable(
        "rv",
        initial_state="base",
        transitions=Transitions(drive),
        reservoir=Reservoir(
            initial=30.0,
            lo=0.0,
            hi=100.0,
            usage=usage,
            transition_usage=lambda a, b: -float(drive(a, b)),
            producers=(charge,),
            rate=lambda v: 2.0,
        ),
    )
    return p


works = st.lists(
    st.tuples(
        st.integers(0, H1 - 20),  # earliest start
        st.integers(0, 40),  # slack on the start
        st.integers(1, 15),  # duration
        st.sampled_from(["base", "far"]),
    ),
    min_size=1,
    max_size=6,
)


def lane_of(problem: Problem, spec: list[tuple[int, int, int, str]]) -> PlanDB:
    """A plan database with the works that fit inserted in order of start."""
    db = PlanDB(problem)
    for i, (lo, slack, d, state) in enumerate(sorted(spec)):
        mark = db.mark()
        try:
            tok = db.new_token(f"w{i}", "rv", Value.of("work"), (d, d), state)
            db.stn.add_constraint(db.stn.origin, tok.start, lo, lo + slack)
            seq = db.timelines["rv"].lanes[0].tokens
            db.insert(tok, 0, len(seq))
        except Inconsistent:
            db.undo(mark)
    return db


@settings(max_examples=150, deadline=None)
@given(
    spec=works,
    window=st.one_of(st.none(), st.tuples(st.integers(0, 100), st.integers(100, H1))),
    duration=st.integers(1, 60),
)
def test_a_new_refill_left_out_for_time_would_not_fit(
    spec: list[tuple[int, int, int, str]], window: tuple[int, int] | None, duration: int
) -> None:
    problem = rover(window)
    db = lane_of(problem, spec)
    tl = db.timelines["rv"]
    opt = tl.spec.reservoir.producers[0]
    seq = tl.lanes[0].tokens
    for pos in range(len(seq) + 1):
        span = _gap_span(db, tl, seq, pos, opt.state)
        assert span is not None  # every drive is allowed here
        lo, hi = _in_window(span, opt)
        if lo + duration <= hi:
            continue  # offered: whether it fits is the search's business
        mark = db.mark()
        with pytest.raises(Inconsistent):
            Produce("rv", opt, pos, duration, 0.0).apply(db)
        db.undo(mark)


@settings(max_examples=150, deadline=None)
@given(spec=works, at=st.integers(0, 6), extra=st.integers(1, 80))
def test_an_extension_left_out_for_time_would_not_fit(
    spec: list[tuple[int, int, int, str]], at: int, extra: int
) -> None:
    """A refill put in the lane, then lengthened past what
    ``_longest_in_time`` allows: the database refuses it."""
    problem = rover(None)
    db = lane_of(problem, spec)
    tl = db.timelines["rv"]
    opt = tl.spec.reservoir.producers[0]
    seq = tl.lanes[0].tokens
    pos = min(at, len(seq))
    mark = db.mark()
    try:
        Produce("rv", opt, pos, 1, 0.0).apply(db)
    except (Inconsistent, DoesNotFit):  # no refill there to lengthen
        db.undo(mark)
        return
    refill = next(t for t in seq if t.refill)
    duration = int(_longest_in_time(db, refill)) + extra
    with pytest.raises(Inconsistent):
        db.extend(refill, duration)
