"""The engine's public API beyond solving: relations between goals, changing a
problem, the priority order, structured drop reasons, choices, the planned
tokens and the STN behind a solution, settings and errors, and problem sizes
the recursion limit once capped.

Every plan goes through the independent checker (:mod:`plan_checker`).
"""

from __future__ import annotations

import math
import sys
from typing import Any

import pytest
from plan_checker import assert_valid

import timelines
from timelines import (
    DEFAULT_FLAW_ORDER,
    DEFAULT_RESOLVER_ORDER,
    Choose,
    Dropped,
    Failed,
    Goal,
    ModelError,
    NoSlot,
    NotTried,
    Option,
    Problem,
    Relate,
    Result,
    SettingError,
    Settings,
    Solver,
    Status,
    TimelinesError,
    Transitions,
    UnknownName,
    Value,
    WindowTooShort,
    resolve,
    solve,
    stn_edges,
)

INF = math.inf


def job(name: str, timeline: str, dur: tuple[int, float], **kw: Any) -> Goal:
    optional = kw.pop("optional", False)
    priority = kw.pop("priority", 0.0)
    return Goal(
        name, (Option(timeline, Value.of(name), dur, **kw),), optional=optional, priority=priority
    )


def solved(problem: Problem, **options: Any) -> Result:
    res = solve(problem, **options)
    assert res.status is Status.SOLVED, res.explanation
    assert_valid(problem, res.solution)
    return res


def span(res: Result, name: str) -> tuple[float, float]:
    t = res.solution.token(name)
    return t.start, t.end


# ============================================================ goal relations
def two_machines() -> Problem:
    p = Problem((0, 100))
    p.resource("m1")
    p.resource("m2")
    return p


@pytest.mark.parametrize("flaw_order", ["fifo", "most-constrained", "earliest-deadline"])
def test_relation_to_another_goal_is_posted_whoever_comes_first(flaw_order: str) -> None:
    p = two_machines()
    p.goal(job("cut", "m1", (10, 10), window=(5, 100)))
    p.goal(job("weld", "m2", (5, 5), window=(0, 30), relations=(Relate("after", "cut", 2),)))
    res = solved(p, flaw_order=flaw_order)
    assert span(res, "cut") == (5, 15) and span(res, "weld") == (17, 22)


def test_relation_waits_for_a_goal_placed_later() -> None:
    """The target comes later in the agenda (priority): the relation is posted when it is placed."""
    p = two_machines()
    p.goal(job("cut", "m1", (10, 10), priority=5))
    p.goal(job("weld", "m2", (5, 5), relations=(Relate("after", "cut"),)))
    res = solved(p, flaw_order="priority")
    assert res.solution.token("weld").start >= res.solution.token("cut").end
    assert res.solution.decisions.keys() >= {"cut", "weld"}


def test_relation_to_a_dropped_goal_is_vacuous() -> None:
    p = two_machines()
    p.goal(job("cut", "m1", (10, 10), window=(0, 5), optional=True))  # cannot fit
    p.goal(job("weld", "m2", (5, 5), relations=(Relate("after", "cut"),)))
    res = solved(p)
    assert [d.goal for d in res.solution.drops] == ["cut"]
    assert span(res, "weld") == (0, 5)


def test_relation_to_a_goal_can_make_it_infeasible() -> None:
    p = two_machines()
    p.goal(job("cut", "m1", (10, 10), window=(50, 100)))
    p.goal(job("weld", "m2", (5, 5), window=(0, 40), relations=(Relate("after", "cut"),)))
    res = solve(p)
    assert res.status is Status.INFEASIBLE and res.explanation


def test_relation_target_must_exist_and_not_be_the_goal_itself() -> None:
    p = two_machines()
    with pytest.raises(ModelError, match="relation target 'later'.*add that fact or goal first"):
        p.goal(job("weld", "m2", (5, 5), relations=(Relate("after", "later"),)))
    with pytest.raises(ModelError, match="targets its own goal 'self'"):
        p.goal(job("self", "m2", (5, 5), relations=(Relate("after", "self"),)))
    p.fact("f", "m1", Value.of("busy"), 0, 1)
    with pytest.raises(ModelError, match="goal name 'f' is a fact's name"):
        p.goal(job("f", "m2", (5, 5)))


def test_subgoal_may_relate_to_a_top_level_goal() -> None:
    p = two_machines()
    p.resource("crew", 1)
    p.goal(job("first", "m1", (5, 5)))
    helper = job("helper", "crew", (3, 3), relations=(Relate("after", "first"),))
    p.goal(job("second", "m2", (5, 5), subgoals=(helper,)))
    res = solved(p)
    assert res.solution.token("helper").start >= res.solution.token("first").end


# ========================================================= changing a problem
def test_remove_and_replace_goals_and_facts() -> None:
    p = two_machines()
    p.fact("maintenance", "m1", Value.of("busy"), 0, 20)
    p.goal(job("a", "m1", (5, 5)))
    p.goal(job("b", "m2", (5, 5)))
    assert span(solved(p), "a") == (20, 25)
    old = p.replace_fact("maintenance", "m1", Value.of("busy"), 0, 10)
    assert old.end == 20 and span(solved(p), "a") == (10, 15)
    p.replace_goal(job("a", "m1", (7, 7)))
    assert span(solved(p), "a") == (10, 17)
    assert [g.name for g in p.goals] == ["a", "b"]  # replacing keeps the order
    removed = p.remove_goal("b")
    assert removed.name == "b" and [g.name for g in p.goals] == ["a"]
    p.goal(job("b", "m2", (1, 1)))  # the name is free again
    p.remove_fact("maintenance")
    assert span(solved(p), "a") == (0, 7)


def test_goal_named_follows_additions_removals_and_replacements() -> None:
    """The name index behind ``goal_named`` is kept by goal/remove_goal/replace_goal."""
    p = two_machines()
    a = p.goal(job("a", "m1", (5, 5)))
    assert p.goal_named("a") is a
    new_a = job("a", "m1", (7, 7))
    p.replace_goal(new_a)
    assert p.goal_named("a") is new_a
    p.remove_goal("a")
    with pytest.raises(UnknownName, match="no goal named 'a'"):
        p.goal_named("a")
    again = p.goal(job("a", "m2", (1, 1)))
    assert p.goal_named("a") is again


def test_removing_what_a_relation_names_is_refused() -> None:
    p = two_machines()
    p.fact("f", "m1", Value.of("busy"), 0, 1)
    p.goal(job("a", "m1", (5, 5)))
    p.goal(job("b", "m2", (5, 5), relations=(Relate("after", "a"), Relate("after", "f"))))
    with pytest.raises(ModelError, match="goal 'a' is named by a relation of 'b'"):
        p.remove_goal("a")
    with pytest.raises(ModelError, match="fact 'f' is named by a relation of 'b'"):
        p.remove_fact("f")
    p.remove_goal("b")
    p.remove_goal("a")
    p.remove_fact("f")


def test_unknown_names_are_reported() -> None:
    p = two_machines()
    p.goal(job("a", "m1", (5, 5)))
    with pytest.raises(UnknownName, match="no goal named 'x' in the problem; its goals: 'a'"):
        p.remove_goal("x")
    with pytest.raises(UnknownName, match="no fact named 'x'"):
        p.replace_fact("x", "m1", Value.of("v"), 0, 1)
    with pytest.raises(KeyError):  # UnknownName is also a KeyError
        p.replace_goal(job("x", "m1", (1, 1)))
    assert issubclass(UnknownName, TimelinesError)


# ============================================================== flaw orders
def test_priority_order_places_lower_priority_first() -> None:
    p = Problem((0, 100))
    p.resource("m")
    for name, prio in (("c", 2.0), ("a", 0.0), ("b", 1.0)):  # room for one of them
        p.goal(job(name, "m", (5, 5), window=(0, 5), priority=prio, optional=True))
    res = solved(p, flaw_order="priority")
    assert [t.name for t in res.solution.tokens()] == ["a"]
    assert [d.goal for d in res.solution.drops] == ["b", "c"]
    res = solved(p, flaw_order="fifo")  # fifo ignores priorities
    assert [t.name for t in res.solution.tokens()] == ["c"]
    assert "priority" in timelines.FLAW_ORDERS


def test_default_orders_are_one_definition() -> None:
    assert Settings().flaw_order == DEFAULT_FLAW_ORDER
    assert Settings().resolver_order == DEFAULT_RESOLVER_ORDER
    assert Solver(Problem((0, 1))).settings == Settings()


# ============================================================ drop reasons
def test_drop_reasons_are_structured_records() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.goal(job("must", "m", (10, 10), window=(0, 10)))
    p.goal(job("nice", "m", (5, 5), window=(0, 12), optional=True))
    p.goal(job("tiny", "m", (5, 5), window=(50, 52), optional=True))
    res = solved(p)
    drops = {d.goal: d for d in res.solution.drops}
    assert drops["tiny"] == Dropped("tiny", (WindowTooShort("m", 5, 50, 52),))
    assert drops["nice"].reasons == (NoSlot("m", 5, 0, 12),)
    assert drops["nice"].describe() == "m has no free slot of 5 inside [0, 12]"
    # the text form is what it always was
    assert dict(res.solution.dropped) == {d.goal: d.describe() for d in drops.values()}
    assert dict(res.solution.dropped)["tiny"] == "m: window too short"


def test_failed_and_not_tried_reasons() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.resource("cam", 1)
    p.fact("cam-busy", "cam", Value.of("busy"), 0, 100)
    p.goal(
        job(
            "photo",
            "m",
            (5, 5),
            optional=True,
            subgoals=(job("shutter", "cam", (5, 5), relations=(Relate("equals"),)),),
        )
    )
    res = solved(p)
    assert res.solution.drops == [Dropped("photo", (Failed(),))]
    assert NotTried().describe() == "not tried: the search limit was reached first"


# =================================================================== choices
def test_taken_candidates_of_a_choice() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.resource("n", 1)
    cands = tuple(
        (label, (job(f"extra-{label}", "n", (3, 3), relations=(Relate("after", "master"),)),))
        for label in "xyz"
    )
    p.goal(job("main", "m", (5, 5), choose=Choose("extras", cands, 2, 2)))
    res = solved(p)
    assert res.solution.taken("extras") == ("x", "y")
    assert res.solution.decisions["extras#taken"] == ("x", "y")  # still there for old readers
    with pytest.raises(UnknownName, match="no choice named 'nope'"):
        res.solution.taken("nope")


def test_taken_of_a_choice_whose_option_was_dropped_is_empty() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    cands = (("x", (job("extra-x", "m", (3, 3)),)),)
    p.goal(
        job("main", "m", (5, 5), window=(0, 4), optional=True, choose=Choose("extras", cands, 1, 1))
    )
    assert solved(p).solution.taken("extras") == ()


# ====================================================== planned tokens, STN
def test_planned_tokens_carry_bounds_lane_and_timepoints() -> None:
    p = Problem((0, 100))
    p.state_variable("r", initial_state="a", transitions=Transitions(lambda a, b: 3))
    p.resource("crew", 2)
    p.fact("park", "r", Value.of("park"), 0, 1, state="a")
    p.goal(job("visit", "r", (4, 9), state="b", window=(0, 50)))
    for n in ("p", "q"):
        p.goal(job(n, "crew", (5, 5), window=(0, 6)))  # they must overlap
    res = solved(p)
    sol = res.solution
    stn = sol.stn
    assert stn is sol.db.stn
    visit = sol.token("visit")
    assert visit.duration == (4, 9) and visit.lane == 0 and not visit.refill
    assert (visit.earliest_start, visit.earliest_end) == (4, 8)
    assert visit.latest_end == 50 and visit.latest_start == 46
    assert sorted(sol.token(n).lane for n in "pq") == [0, 1]
    [move] = [t for t in sol.timelines["r"] if t.transition]
    assert move.duration == (3, 3) and move.end_tp != move.start_tp
    for t in sol.tokens():
        assert stn.earliest(t.start_tp) == t.start == t.earliest_start
        assert stn.latest(t.start_tp) == t.latest_start
        assert stn.earliest(t.end_tp) == t.earliest_end
        assert stn.latest(t.end_tp) == t.latest_end
    edges = set(sol.edges())
    assert edges == set(stn_edges(stn))
    # the duration of 'visit' is two edges: end - start <= 9 and start - end <= -4
    assert (visit.start_tp, visit.end_tp, 9) in edges
    assert (visit.end_tp, visit.start_tp, -4) in edges
    # every edge holds in the planned (earliest) schedule
    when = {0: 0.0}
    for t in sol.tokens():
        when[t.start_tp], when[t.end_tp] = t.start, t.end
    for u, v, w in edges:
        if u in when and v in when:
            assert when[v] - when[u] <= w


# =========================================================== settings, errors
def test_settings_are_frozen_and_checked() -> None:
    s = Settings(time_limit=3.0)
    with pytest.raises(AttributeError):
        s.time_limit = 4.0  # type: ignore[misc]
    with pytest.raises(SettingError, match="unknown solver option.*'time_limt'"):
        Solver(Problem((0, 1)), time_limt=3)
    with pytest.raises(ValueError, match="flaw_order 'random'"):
        Settings(flaw_order="random")


def test_resolve_keep_unknown_names_the_goal_and_the_fix() -> None:
    p = two_machines()
    p.goal(job("a", "m1", (5, 5)))
    first = solved(p)
    with pytest.raises(UnknownName, match=r"keep=.*'unknown' is not a token of the previous plan"):
        resolve(p, first.solution, keep=["unknown"])
    with pytest.raises(TimelinesError):
        resolve(p, first.solution, keep=["unknown"])
    assert resolve(p, first.solution, keep=["a"]).solved


def test_out_of_memory_is_a_limit_with_the_fallback_plan(monkeypatch: pytest.MonkeyPatch) -> None:
    """MemoryError in the search ends that run with LIMIT; with fallback on, the
    greedy pass still gives a plan."""
    from timelines import search

    calls = {"n": 0}
    real = search.select_flaw

    def flaky(db: Any) -> Any:
        calls["n"] += 1
        if calls["n"] == 2:
            raise MemoryError
        return real(db)

    monkeypatch.setattr(search, "select_flaw", flaky)
    p = two_machines()
    p.goal(job("a", "m1", (5, 5), optional=True))
    p.goal(job("b", "m2", (5, 5), optional=True))
    res = solve(p)
    assert res.status is Status.LIMIT and "memory" in res.explanation
    calls["n"] = 0
    res = solve(p, fallback=True)
    assert res.status is Status.LIMIT and res.solution is not None
    assert res.stats.fallback == "greedy" and "greedy fallback" in res.explanation
    assert_valid(p, res.solution)


# =============================================================== problem size
def many_goals(machines: int, per: int) -> Problem:
    p = Problem((0, per * 10 + 50))
    for m in range(machines):
        p.resource(f"m{m}")
        for k in range(per):
            p.goal(job(f"g{m}.{k}", f"m{m}", (5, 5), window=(k * 10, k * 10 + 20)))
    return p


def test_thousands_of_goals_do_not_exhaust_the_stack() -> None:
    """The search is iterative: 3000 decisions deep, three times the recursion
    limit (its speed is the benchmarks' business)."""
    p = many_goals(300, 10)
    res = solve(p, time_limit=60)
    assert res.solved, res.explanation
    assert res.stats.nodes > 3 * sys.getrecursionlimit()
    assert_valid(p, res.solution)


def test_deep_nesting_of_subgoals_is_checked_without_recursion() -> None:
    p = Problem((0, 10_000))
    p.resource("m")
    goal = job("op0", "m", (1, 1))
    for k in range(1, 3 * sys.getrecursionlimit()):
        goal = job(f"op{k}", "m", (1, 1), subgoals=(goal,))
    p.goal(goal)  # validation walks 3000 levels
