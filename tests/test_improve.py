"""The improvement round (``improve=True``): retry each goal the first plan dropped.

A hand-made problem where the first plan drops a goal the round can serve (the
first goal takes the only machine the second can use; placed first, the second
leaves the first the other machine), and properties on random small problems:
the round never serves fewer goals than the plan without it, and its plans
pass the checker.
"""

from __future__ import annotations

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from plan_checker import assert_valid
from test_optimise import rovers

from timelines import Goal, Option, Problem, Status, Value, solve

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
