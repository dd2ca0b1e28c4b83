"""Options over a pool of timelines (``Option.timeline`` a tuple of names).

A pool option must behave like the option listed once per timeline of the
pool, in the pool's order: the same status and an equally good plan on random
small problems (every plan checked by :func:`plan_checker.check_solution`);
the token and the decision name the timeline chosen; a hint may name any
timeline of the pool; a bad pool is a :class:`timelines.ModelError`.
"""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from plan_checker import check_solution

from timelines import Goal, ModelError, Option, Problem, Status, Transitions, Value, solve

HORIZON = (0, 60)
SETTINGS = settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
POS = {"a": 0, "b": 2, "c": 5}


def fleet(n: int, resource: bool = False) -> Problem:
    """``n`` robots ``r0..`` (state variables over a, b, c with metric travel)."""
    p = Problem(HORIZON)
    for i in range(n):
        name = f"r{i}"
        p.state_variable(
            name, initial_state="a", transitions=Transitions(lambda x, y: abs(POS[x] - POS[y]))
        )
        p.fact(f"{name}-anchor", name, Value.of("parked"), 0, 1, state="a")
    if resource:
        p.resource("desk", 1)
    return p


@st.composite
def pooled(draw: Any) -> tuple[int, bool, list[Goal]]:
    """A fleet size, whether there is a desk, and goals whose options are
    pools of robots (sometimes one robot, sometimes the desk)."""
    n = draw(st.integers(2, 3))
    desk = draw(st.booleans())
    goals = []
    for gi in range(draw(st.integers(1, 7))):
        opts = []
        for _ in range(draw(st.integers(1, 2))):
            lo = draw(st.integers(2, 8))
            wlo = draw(st.integers(0, 40))
            window = (wlo, min(HORIZON[1], wlo + draw(st.integers(lo, 25))))
            if desk and draw(st.integers(0, 4)) == 0:
                opts.append(Option("desk", Value.of("job", g=gi), (lo, lo), window=window))
                continue
            pool = tuple(draw(st.permutations([f"r{i}" for i in range(n)])))
            pool = pool[: draw(st.integers(1, n))]
            opts.append(
                Option(
                    pool if len(pool) > 1 else pool[0],
                    Value.of("job", g=gi),
                    (lo, lo + draw(st.sampled_from([0, 2]))),
                    state=draw(st.sampled_from(sorted(POS))),
                    window=window,
                )
            )
        goals.append(Goal(f"g{gi}", tuple(opts), optional=draw(st.booleans())))
    return n, desk, goals


def unpooled(goal: Goal) -> Goal:
    """``goal`` with each pool option listed once per timeline, in the pool's order."""
    opts = tuple(
        Option(t, o.value, o.duration, state=o.state, window=o.window)
        for o in goal.options
        for t in o.timelines
    )
    return Goal(goal.name, opts, optional=goal.optional)


def build(n: int, desk: bool, goals: list[Goal]) -> Problem:
    p = fleet(n, desk)
    for g in goals:
        p.goal(g)
    return p


def travel(res: Any) -> float:
    return sum(t.end - t.start for t in res.solution.tokens() if t.transition)


@SETTINGS
@given(pooled())
def test_a_pool_is_like_its_option_once_per_timeline(case: tuple[int, bool, list[Goal]]) -> None:
    n, desk, goals = case
    a, b = build(n, desk, goals), build(n, desk, [unpooled(g) for g in goals])
    ra = solve(a, node_limit=3000, time_limit=5.0, check=True)
    rb = solve(b, node_limit=3000, time_limit=5.0, check=True)
    assert ra.status is rb.status
    if ra.status is not Status.SOLVED:
        return
    assert not check_solution(a, ra.solution)
    assert not check_solution(b, rb.solution)
    assert len(ra.solution.drops) == len(rb.solution.drops)
    assert math.isclose(travel(ra), travel(rb), abs_tol=1e-6)
    for g in goals:
        dec = ra.solution.decisions.get(g.name)
        if isinstance(dec, tuple) and len(dec) == 4:
            (tok,) = [t for t in ra.solution.tokens() if t.name == g.name]
            assert dec[1] == tok.timeline in g.options[dec[0]].timelines


def test_the_planner_picks_a_free_timeline_of_the_pool() -> None:
    p = fleet(2)
    p.goal(Goal("busy", (Option("r0", Value.of("job", g=0), (20, 20), state="a", window=(0, 25)),)))
    p.goal(
        Goal(
            "any",
            (Option(("r0", "r1"), Value.of("job", g=1), (10, 10), state="a", window=(2, 14)),),
        )
    )
    res = solve(p, check=True)
    assert res.status is Status.SOLVED and not check_solution(p, res.solution)
    (tok,) = [t for t in res.solution.tokens() if t.name == "any"]
    assert tok.timeline == "r1"
    assert res.solution.decisions["any"][:3] == (0, "r1", 0)


def test_a_hint_may_name_any_timeline_of_the_pool() -> None:
    p = fleet(3)
    p.goal(Goal("any", (Option(("r0", "r1", "r2"), Value.of("job", g=0), (5, 5), state="b"),)))
    first = solve(p)
    (tok,) = [t for t in first.solution.tokens() if t.name == "any"]
    assert tok.timeline == "r0"  # the pool's order breaks the tie
    res = solve(p, hints={"any": (0, "r2", 0, 10.0)})
    assert res.status is Status.SOLVED and not check_solution(p, res.solution)
    (tok,) = [t for t in res.solution.tokens() if t.name == "any"]
    assert tok.timeline == "r2"
    stale = solve(p, hints={"any": (0, "r9", 0, 10.0)})  # names no timeline of the pool
    assert stale.status is Status.SOLVED


@pytest.mark.parametrize("pool", [(), ("r0", "r0"), ("r0", "nowhere"), ("r0", 3)])
def test_a_bad_pool_is_a_model_error(pool: tuple[Any, ...]) -> None:
    p = fleet(1)
    with pytest.raises(ModelError):
        p.goal(Goal("g", (Option(pool, Value.of("job"), (1, 1), state="a"),)))


@pytest.mark.parametrize("seed", [None, 0, 7])
def test_a_stale_hint_on_a_pool_leaves_the_other_timelines_open(seed: int | None) -> None:
    """The hint names a timeline of the pool that is full: the pool's other
    timelines are still tried, with ties broken at random too (``seed``)."""
    p = fleet(2)
    p.goal(Goal("busy", (Option("r1", Value.of("job", g=0), (30, 30), state="a", window=(0, 31)),)))
    p.goal(
        Goal(
            "any",
            (Option(("r0", "r1"), Value.of("job", g=1), (10, 10), state="a", window=(2, 14)),),
        )
    )
    res = solve(p, hints={"any": (0, "r1", 0, 2.0)}, seed=seed, check=True)
    assert res.status is Status.SOLVED and not check_solution(p, res.solution)
    (tok,) = [t for t in res.solution.tokens() if t.name == "any"]
    assert tok.timeline == "r0"


def test_pool_lead_counts_the_facts_every_member_starts_with() -> None:
    """A placement on any member starting at or after ``lo`` comes after the
    facts every member's lane begins with before ``lo``: r0 starts with facts
    at 0 and 30, r1 with one at 10 (then a goal's token), r2 with facts at 5
    and 20 (two lanes: the second starts with one at 25)."""
    from timelines.plan import PlanDB
    from timelines.resolvers import pool_lead

    p = Problem((0, 100))
    p.resource("r0")
    p.resource("r1")
    p.resource("r2", capacity=2)
    for name, tl, a in [("a", "r0", 0), ("b", "r0", 30), ("c", "r1", 10), ("d", "r2", 5)]:
        p.fact(name, tl, Value.of("f"), a, a + 5)
    p.fact("e", "r2", Value.of("f"), 20, 24)
    p.fact("g", "r2", Value.of("f"), 22, 27)  # overlaps e: the second lane
    db = PlanDB(p)
    for fact in p.facts:
        db.add_fact(fact)
    pool = ("r0", "r1", "r2")
    # lanes begin with facts starting at: r0 (0, 30), r1 (10), r2 (5, 20) and (22):
    # every lane has one fact before lo once lo > 22, none has two
    assert [pool_lead(db, pool, lo) for lo in (0, 10, 11, 22, 23, 100)] == [0, 0, 0, 0, 1, 1]
    assert [pool_lead(db, ("r0",), lo) for lo in (0, 1, 30, 31)] == [0, 1, 1, 2]
    assert [pool_lead(db, ("r2",), lo) for lo in (5, 6, 22, 23)] == [0, 0, 0, 1]
    tok = db.new_token("x", "r1", Value.of("w"), (1, 1), None)
    db.insert(tok, 0, 0)  # r1 now starts with a goal's token: no fact leads there
    assert pool_lead(db, pool, 100) == 0 and pool_lead(db, ("r0",), 100) == 2


def test_pool_ready_is_the_soonest_any_member_gets_there_after_its_leading_facts() -> None:
    """Two rovers start with a fact at their own place (a at 0-10, b at 0-4);
    driving costs |x - y| x 3.  After the first fact, a token at place 6 can
    start at 10 + 0 on the one at 6, or 4 + 3 x 6 on the one at 0: 10."""
    from timelines.plan import PlanDB
    from timelines.resolvers import pool_lead, pool_ready

    p = Problem((0, 100))
    for name, at in (("a", 6), ("b", 0)):
        p.state_variable(
            name, initial_state=at, transitions=Transitions(lambda x, y: 3 * abs(x - y))
        )
    p.fact("a0", "a", Value.of("f"), 0, 10, state=6)
    p.fact("b0", "b", Value.of("f"), 0, 4, state=0)
    db = PlanDB(p)
    for fact in p.facts:
        db.add_fact(fact)
    pool = ("a", "b")
    assert pool_lead(db, pool, 0) == 0 and pool_lead(db, pool, 0, shortest=1) == 1
    assert pool_ready(db, pool, 1, 6) == 10
    assert pool_ready(db, pool, 1, 0) == 4  # b is there when its fact ends
    assert pool_ready(db, pool, 1, 2) == min(10 + 12, 4 + 6)
