"""The improvement round (``improve=True``): retry each goal the first plan dropped.

A hand-made problem where the first plan drops a goal the round can serve (the
first goal takes the only machine the second can use; placed first, the second
leaves the first the other machine), and properties on random small problems:
the round never serves fewer goals than the plan without it, and its plans
pass the checker.  Then the round's order: the goals the dropped one
displaces are decided right after it (:mod:`timelines.displace`).
"""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from plan_checker import assert_valid
from test_optimise import rovers

import timelines.search
from domain.generate import generate
from domain.planning.planner import plan_day
from domain.scenario import parse_scenario
from timelines import Goal, Option, Problem, Status, Value, solve
from timelines.displace import displaced

PROPERTY = settings(
    max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)


def machines() -> Problem:
    """Two machines; ``any`` fits on either, ``only`` on ``m1`` alone; each
    fills the whole horizon.  Decided in order (``fifo``), ``any`` takes
    ``m1`` first and ``only`` is dropped."""
    p = Problem((0, 30))
    for m in ("m1", "m2"):
        p.state_variable(m, initial_state="idle")
    p.goal(
        Goal(
            "any",
            tuple(Option(m, Value.of("job", n=1), (30, 30)) for m in ("m1", "m2")),
            optional=True,
        )
    )
    p.goal(Goal("only", (Option("m1", Value.of("job", n=2), (30, 30)),), optional=True))
    return p


def test_first_plan_drops_what_the_round_serves() -> None:
    first = solve(machines(), flaw_order="fifo")
    assert first.status is Status.SOLVED and first.solution is not None
    assert [d.goal for d in first.solution.drops] == ["only"]
    better = solve(machines(), flaw_order="fifo", improve=True)
    assert better.status is Status.SOLVED and better.solution is not None
    assert better.solution.drops == []
    assert better.stats.improvements == 1
    placed = {t.name: t.timeline for t in better.solution.tokens() if not t.transition}
    assert placed == {"only": "m1", "any": "m2"}
    assert_valid(machines(), better.solution)


@PROPERTY
@given(problem=rovers(), order=st.sampled_from(["fifo", "most-constrained"]))
def test_improve_never_serves_fewer(problem: Problem, order: str) -> None:
    without = solve(problem, flaw_order=order)
    with_round = solve(problem, flaw_order=order, improve=True)
    assert without.solution is not None and with_round.solution is not None
    assert len(with_round.solution.drops) <= len(without.solution.drops)
    assert_valid(problem, with_round.solution)


def test_displaced_are_the_goals_on_what_the_dropped_one_needs() -> None:
    p = machines()
    first = solve(p, flaw_order="fifo")
    assert first.solution is not None
    assert displaced(p, first.solution, "only") == {"any"}  # it holds m1, which only needs
    assert displaced(p, first.solution, "any") == frozenset()  # a pool of two: neither for sure
    assert displaced(p, first.solution, "nobody") == frozenset()


def test_a_round_that_cannot_gain_ends_early_with_the_displaced_next(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """s400 seed 3: the round for the game its first plan drops fails either
    way (another game in the same room is dropped), but deciding the goals
    that game displaces right after it ends the round within a few hundred
    nodes instead of after most of a day's; the plan is the same."""
    scenario = parse_scenario(generate("s400", 3))
    first = plan_day(scenario, time_limit=60, improve=False).result.stats.nodes
    fast = plan_day(scenario, time_limit=60)
    monkeypatch.setattr(timelines.search, "FOLLOW_DISPLACED", False)
    slow = plan_day(scenario, time_limit=60)
    assert fast.result.solution is not None and slow.result.solution is not None
    assert fast.result.solution.dropped == slow.result.solution.dropped
    assert len(fast.result.solution.dropped) == 1
    assert fast.result.stats.nodes - first < (slow.result.stats.nodes - first) / 2
