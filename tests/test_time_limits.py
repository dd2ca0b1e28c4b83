"""Honest time limits (issue 9, item 2).

A search that runs out of time goes on greedily from where it is (a node budget
proportional to the goals, a bounded overrun) and drops what it has not reached
with :class:`timelines.NotTried`; the plan says ``Status.LIMIT``.  In the
retirement home: ``plan.json`` says ``"status": "limit"`` and every request the
planner did not reach says "not reached before the time limit"; a plan made
under any limit is valid.  The command's clock starts once its options are
parsed.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from plan_checker import assert_valid

import domain.cli
import domain.cli.plan
import timelines.search
from domain.cli import main
from domain.cli.budget import Budget as CommandBudget
from domain.cli.budget import OutOfTime
from domain.planning.planner import plan_day
from domain.scenario import parse_scenario
from domain.validate import validate
from timelines import (
    Goal,
    NotTried,
    Option,
    Problem,
    SettingError,
    Status,
    Value,
    solve,
)

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper-day.json"
TIME_REASON = "before the time limit"


def machines(n: int) -> Problem:
    """``n`` optional jobs, each on a machine of its own, and one required job."""
    p = Problem((0, 100))
    p.resource("main")
    p.goal(Goal("must", (Option("main", Value.of("must"), (5, 5)),)))
    for i in range(n):
        p.resource(f"m{i}")
        p.goal(Goal(f"j{i}", (Option(f"m{i}", Value.of("job"), (5, 5)),), optional=True))
    return p


def paper() -> dict[str, Any]:
    data: dict[str, Any] = json.loads(PAPER.read_text())
    return data


def small_greedy_budget(monkeypatch: pytest.MonkeyPatch, nodes: int) -> None:
    monkeypatch.setattr(timelines.search, "GREEDY_NODES_PER_GOAL", 0)
    monkeypatch.setattr(timelines.search, "GREEDY_NODES_BASE", nodes)


# ------------------------------------------------------------------ the engine
def test_out_of_time_the_search_goes_on_greedily_and_serves_what_it_reaches() -> None:
    p = machines(30)
    res = solve(p, time_limit=0.0, fallback=True, fallback_overrun=30.0)
    assert res.status is Status.LIMIT and res.solution is not None
    assert res.stats.fallback == "greedy" and res.stats.stopped == "time"
    assert res.solution.drops == []  # the greedy budget covers every goal
    assert "greedy fallback" in res.explanation and "time limit" in res.explanation
    assert_valid(p, res.solution)


def test_past_the_greedy_budget_the_goals_left_are_dropped_untried(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    small_greedy_budget(monkeypatch, 10)
    p = machines(30)
    res = solve(p, time_limit=0.0, fallback=True, fallback_overrun=30.0)
    assert res.status is Status.LIMIT and res.solution is not None
    served = 30 - len(res.solution.drops)
    assert 1 <= served < 30
    assert all(d.reasons == (NotTried("time"),) for d in res.solution.drops)
    assert res.solution.token("must").start == 0  # the required goal is placed
    assert_valid(p, res.solution)


def test_no_overrun_drops_every_optional_goal_untried_but_places_the_required() -> None:
    p = machines(5)
    res = solve(p, time_limit=0.0, fallback=True, fallback_overrun=0.0)
    assert res.status is Status.LIMIT and res.solution is not None
    assert len(res.solution.drops) == 5
    assert {d.reasons for d in res.solution.drops} == {(NotTried("time"),)}
    assert_valid(p, res.solution)


def test_the_overrun_defaults_to_the_smaller_of_half_a_second_and_the_limit() -> None:
    assert timelines.Settings(time_limit=0.01).overrun == 0.01
    assert timelines.Settings(time_limit=10).overrun == timelines.search.MAX_OVERRUN == 0.5
    assert timelines.Settings(fallback_overrun=2.0).overrun == 2.0
    with pytest.raises(SettingError, match="fallback_overrun"):
        timelines.Settings(fallback_overrun=-1.0)


def test_a_fallback_plan_stays_within_its_overrun() -> None:
    p = machines(400)
    began = time.perf_counter()
    res = solve(p, time_limit=0.01, fallback=True, fallback_overrun=0.05)
    took = time.perf_counter() - began
    assert res.solution is not None
    assert took < 0.01 + 0.05 + 1.0, took  # a second for dropping the rest, on a loaded box


def test_not_tried_names_its_limit() -> None:
    assert NotTried("time").describe() == "not tried: the time limit was reached first"
    assert NotTried().describe() == "not tried: the search limit was reached first"


# ------------------------------------------------------------------ the day
def test_the_paper_day_at_a_tiny_limit_serves_something_and_says_limit(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """The search is out of time at once; its greedy continuation has a budget
    of 30 nodes: some requests are served, the others not reached."""
    small_greedy_budget(monkeypatch, 30)
    data = paper()
    outcome = plan_day(parse_scenario(data), time_limit=0.0001, fallback_overrun=30.0)
    plan = outcome.plan
    assert plan["planner"]["status"] == "limit"
    assert plan["planner"]["fallback"] == "greedy" and plan["planner"]["stopped"] == "time"
    requests = len(data["telepresence"]) + len(data["bingo"])
    assert 0 < len(plan["unscheduled"]) < requests
    for u in plan["unscheduled"]:
        assert u["reason"].startswith("not reached before the time limit"), u
        assert "the planner served" in u["reason"]
        assert "busy" not in u["reason"]
    assert validate(data, plan) == []


def test_the_paper_day_with_a_greedy_budget_serves_it_all_within_the_overrun() -> None:
    data = paper()
    outcome = plan_day(parse_scenario(data), time_limit=0.001, fallback_overrun=30.0)
    plan = outcome.plan
    assert plan["planner"]["status"] == "limit"
    assert plan["unscheduled"] == []
    assert validate(data, plan) == []


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    limit=st.floats(min_value=1e-4, max_value=0.05),
    overrun=st.one_of(st.none(), st.floats(min_value=0.0, max_value=0.05)),
)
def test_a_plan_under_any_limit_is_valid(limit: float, overrun: float | None) -> None:
    data = paper()
    plan = plan_day(parse_scenario(data), time_limit=limit, fallback_overrun=overrun).plan
    assert validate(data, plan) == []
    if plan["planner"]["status"] == "limit":
        assert all(TIME_REASON in u["reason"] for u in plan["unscheduled"])


# ------------------------------------------------------------------ the command
def test_the_command_at_a_short_limit_writes_a_limit_plan_or_gives_up(tmp_path: Path) -> None:
    """Out of time in the search, the plan is written, valid, and says so;
    out of time while loading or building there is none (exit 5)."""
    for limit in ("0.02", "0.05", "0.2"):
        out = tmp_path / f"plan-{limit}.json"
        code = main(["plan", str(PAPER), "-o", str(out), "--time-limit", limit])
        assert code in (0, 1, 5), code
        if code == 5:
            assert not out.exists()
            continue
        plan = json.loads(out.read_text())
        assert validate(paper(), plan) == []
        assert (code == 0) == (plan["unscheduled"] == [])
        if plan["planner"]["status"] == "limit":
            assert all(TIME_REASON in u["reason"] for u in plan["unscheduled"])
        else:
            assert plan["planner"]["status"] == "solved"


def test_the_command_clock_starts_once_the_options_are_parsed(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    seen: dict[str, float] = {}
    real_parser, real_budget = domain.cli.build_parser, domain.cli.plan.Budget

    def parser(*command: str | None) -> Any:  # built with the command's module imported
        built = real_parser(*command)
        seen["parser built"] = time.monotonic()
        return built

    class Budget(real_budget):  # type: ignore[misc, valid-type]
        def __init__(self, seconds: float, started: float | None = None) -> None:
            seen["started"] = started if started is not None else -1.0
            super().__init__(seconds, started)

    monkeypatch.setattr(domain.cli, "build_parser", parser)
    monkeypatch.setattr(domain.cli.plan, "Budget", Budget)
    assert main(["plan", str(PAPER)]) == 0
    assert seen["started"] >= seen["parser built"]


def test_help_says_when_the_clock_starts_and_how_far_the_fallback_may_overrun(
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert main(["plan", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert "counted from when its work starts (reading the scenario" in text
    assert "min(0.5 s, S)" in text and "status limit" in text


def test_the_time_limit_fires_again_when_its_exception_was_swallowed() -> None:
    """Raised inside a garbage-collector callback (hypothesis installs one) or a
    ``__del__``, OutOfTime is only reported and lost: the timer fires again shortly,
    until one gets through.  The first one is swallowed here by hand."""
    began = time.monotonic()
    swallowed = 0
    with pytest.raises(OutOfTime), CommandBudget(0.2).enforced():
        try:
            while time.monotonic() - began < 10:
                time.sleep(0.001)
        except OutOfTime:
            swallowed += 1  # as a gc callback would
        while time.monotonic() - began < 10:
            time.sleep(0.001)
    assert swallowed == 1 and time.monotonic() - began < 5
