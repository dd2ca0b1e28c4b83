"""A placement whose subgoal could never be placed is refused up front.

A goal's option with a subgoal held inside it (``equals``, ``during``, ...)
on timelines with no gap where the placement can run is refused when it is
tried (``DoesNotFit``), before it is posted: the search would only find out
after placing it, and again for every placement with the same bounds.  The
checks here: the refusal is sound (the subgoal, placed every way after the
master, indeed fails), the plans found are the same, and the message names
the subgoal.
"""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from plan_checker import assert_valid

from timelines import Goal, Option, Problem, Relate, Status, Value, solve
from timelines.errors import DoesNotFit
from timelines.plan import OpenGoal, PlanDB
from timelines.resolvers import Place, _subgoal_without_room, expand, goal_entries
from timelines.stn import Inconsistent

H1 = 200


def problem(
    busy: list[tuple[int, int]], kind: str, dur: int, window: tuple[int, int], sub_min: int
) -> Problem:
    """A robot lane ``r`` and a resident ``u`` busy at ``busy`` (facts); one
    goal ``g`` of ``dur`` on ``r`` in ``window`` whose subgoal holds ``u``
    (``kind`` of the master, at least ``sub_min`` long)."""
    p = Problem((0, H1))
    p.resource("r")
    p.resource("u")
    for i, (a, b) in enumerate(busy):
        p.fact(f"busy{i}", "u", Value.of("busy"), a, b)
    hold = Goal(
        "g:hold", (Option("u", Value.of("hold"), (sub_min, H1), relations=(Relate(kind),)),)
    )
    p.goal(
        Goal(
            "g",
            (Option("r", Value.of("work"), (dur, dur), window=window, subgoals=(hold,)),),
            optional=True,
        )
    )
    return p


def facts_db(p: Problem) -> PlanDB:
    db = PlanDB(p)
    for fact in p.facts:
        db.add_fact(fact)
    return db


busy_lists = st.lists(
    st.tuples(st.integers(0, H1 - 10), st.integers(1, 60)).map(
        lambda t: (t[0], min(t[0] + t[1], H1))
    ),
    max_size=4,
).map(lambda xs: sorted(set(xs)))


def disjoint(busy: list[tuple[int, int]]) -> list[tuple[int, int]]:
    out: list[tuple[int, int]] = []
    for a, b in busy:
        if not out or a >= out[-1][1]:
            out.append((a, b))
    return out


@settings(max_examples=200, deadline=None)
@given(
    busy=busy_lists,
    kind=st.sampled_from(["equals", "during", "starts", "ends"]),
    dur=st.integers(1, 60),
    lo=st.integers(0, 150),
    width=st.integers(0, 120),
    sub_min=st.integers(0, 40),
)
def test_a_refused_placement_would_leave_its_subgoal_without_room(
    busy: list[tuple[int, int]], kind: str, dur: int, lo: int, width: int, sub_min: int
) -> None:
    """Whenever the check refuses, placing the master anyway and then its
    subgoal at every position of the resident's lane fails."""
    p = problem(disjoint(busy), kind, dur, (lo, min(lo + dur + width, H1)), sub_min)
    db = facts_db(p)
    goal = p.goal_named("g")
    og = OpenGoal(goal, None, False)
    places = [
        pl
        for src in goal_entries(db, og)
        if not isinstance(src, tuple)
        for pl in expand(db, og, src)
    ]
    for pl in places:
        if _subgoal_without_room(db, pl.option, pl.est, pl.lft) is None:
            continue
        mark = db.mark()
        tok = db.new_token(
            "g", "r", pl.option.value, pl.option.duration, None, goal="g", option=pl.option
        )
        lo_w, hi_w = pl.option.window
        db.stn.add_constraint(db.stn.origin, tok.start, lo_w, float("inf"))
        db.stn.add_constraint(db.stn.origin, tok.end, float("-inf"), hi_w)
        db.insert(tok, pl.lane, pl.pos)
        sub = goal.options[0].subgoals[0]
        hold_opt = sub.options[0]
        for pos in range(len(db.timelines["u"].lanes[0].tokens) + 1):
            inner = db.mark()
            with pytest.raises((Inconsistent, DoesNotFit)):
                hold = db.new_token(
                    "h", "u", hold_opt.value, hold_opt.duration, None, option=hold_opt
                )
                db.relate(hold, hold_opt.relations[0], tok)
                db.insert(hold, 0, pos)
            db.undo(inner)
        db.undo(mark)


def test_the_refusal_names_the_subgoal_and_changes_nothing() -> None:
    """The resident is busy all through the goal's window: the one placement
    is refused before anything is posted, and the goal is dropped."""
    p = problem([(0, 100)], "equals", 20, (10, 90), 0)
    db = facts_db(p)
    goal = p.goal_named("g")
    og = OpenGoal(goal, None, False)
    [src] = [s for s in goal_entries(db, og) if not isinstance(s, tuple)]
    [place] = expand(db, og, src)
    assert isinstance(place, Place)
    tokens = len(db.tokens)
    with pytest.raises(DoesNotFit, match="g:hold would find no room"):
        place.apply(db)
    assert len(db.tokens) == tokens
    res = solve(p)
    assert res.status is Status.SOLVED
    assert [d.goal for d in res.solution.drops] == ["g"]


@settings(max_examples=60, deadline=None)
@given(busy=busy_lists, dur=st.integers(5, 40), lo=st.integers(0, 120), width=st.integers(0, 80))
def test_the_plans_found_are_valid_and_serve_what_fits(
    busy: list[tuple[int, int]], dur: int, lo: int, width: int
) -> None:
    """Solved with the check on, the plan is valid, and the goal is served
    exactly when the resident has a free gap of its length in its window."""
    free = disjoint(busy)
    hi = min(lo + dur + width, H1)
    p = problem(free, "equals", dur, (lo, hi), 0)
    res = solve(p)
    assert res.status is Status.SOLVED
    assert_valid(p, res.solution)
    gaps, cursor = [], lo
    for a, b in free:
        gaps.append((cursor, min(a, hi)))
        cursor = max(cursor, b)
    gaps.append((cursor, hi))
    fits = any(b - a >= dur for a, b in gaps)
    served = any(t.goal == "g" for t in res.solution.timelines["r"])
    assert served == fits
