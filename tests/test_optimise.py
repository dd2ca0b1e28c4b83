"""The optimiser (issue 11, part 3): plans a home would choose.

Properties: the improvement stage never returns a plan that serves fewer goals
(it never drops a goal the first plan served), that the checker or the
validator rejects, or that costs more than the first plan — on random small
engine problems (robots on a line of places) and on tiny retirement-home days.
Then: a cost given with the problem, preferred relations, the reuse of one
database across rounds, the reminders' preference, and the command's option.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from plan_checker import assert_valid
from test_day_properties import tiny_days

import timelines.optimise
from domain.cli import main
from domain.planning.model import REMINDER_LEADS
from domain.planning.planner import plan_day
from domain.scenario import parse_scenario
from domain.validate import validate
from timelines import (
    Goal,
    Option,
    Problem,
    Relate,
    SettingError,
    Solution,
    Status,
    Transitions,
    Value,
    solve,
    transition_time,
)
from timelines.optimise import lane_transition_time

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper-day.json"
PROPERTY = settings(
    max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)


# ------------------------------------------------------------------ engine problems
@st.composite
def rovers(draw: st.DrawFn) -> Problem:
    """1-3 robots on a line of places (travel = distance, so the triangle
    inequality holds), 2-7 optional jobs at random places with random windows."""
    places = {f"p{i}": draw(st.integers(0, 30)) for i in range(4)}
    places["base"] = 0

    def travel(a: Any, b: Any) -> int:
        return abs(places[a] - places[b])

    p = Problem((0, 200))
    robots = [f"r{i}" for i in range(draw(st.integers(1, 3)))]
    for r in robots:
        p.state_variable(r, initial_state="base", transitions=Transitions(travel))
    for j in range(draw(st.integers(2, 7))):
        at = draw(st.sampled_from(sorted(places)))
        lo = draw(st.integers(0, 150))
        hi = lo + draw(st.integers(5, 120))
        dur = draw(st.integers(1, 20))
        options = tuple(
            Option(r, Value.of("job", n=j), (dur, dur), state=at, window=(lo, hi)) for r in robots
        )
        p.goal(Goal(f"j{j}", options, optional=True))
    return p


def dropped(sol: Solution) -> set[str]:
    return {d.goal for d in sol.drops}


@PROPERTY
@given(rovers())
def test_optimising_never_serves_less_nor_costs_more(p: Problem) -> None:
    first = solve(p, seed=1)
    best = solve(p, optimise=0.05, seed=1)
    assert first.solved and best.solved
    assert_valid(p, best.solution)
    assert dropped(best.solution) <= dropped(first.solution)
    assert transition_time(best.solution) <= transition_time(first.solution)
    assert best.stats.cost == transition_time(best.solution)
    assert best.stats.cost_first == transition_time(first.solution)


def two_robot_day() -> Problem:
    """Two robots and three jobs at one far place, two of them due early: the
    earliest-finish order sends both robots; one could go, once."""
    spots = {"base": 0, "far": 20}
    p = Problem((0, 300))
    for r in ("a", "b"):
        p.state_variable(
            r, initial_state="base", transitions=Transitions(lambda x, y: abs(spots[x] - spots[y]))
        )
    for j, due in enumerate((40, 40, 300)):
        p.goal(
            Goal(
                f"j{j}",
                tuple(
                    Option(r, Value.of("job", n=j), (10, 10), state="far", window=(0, due))
                    for r in ("a", "b")
                ),
                optional=True,
            )
        )
    return p


# The tests that expect a gain give the optimiser a generous budget: it stops
# by itself once a cycle of rounds brings nothing, so a loaded machine cannot
# cut it short of the gain (its speed is measured in benchmarks/quality.py).


def test_the_optimiser_gathers_the_travel_and_says_what_it_did() -> None:
    p = two_robot_day()
    first = solve(p)
    best = solve(p, optimise=5.0)
    assert transition_time(first.solution) == 40
    assert transition_time(best.solution) == 20  # one robot goes there, and stays
    assert best.stats.optimise_gains >= 1 and best.stats.optimise_rounds >= 1
    assert best.status is Status.SOLVED and not best.solution.drops
    assert lane_transition_time(best.solution.db) == transition_time(best.solution)
    assert_valid(p, best.solution)


def test_a_cost_given_with_the_problem_is_what_is_lowered() -> None:
    p = two_robot_day()

    def on_b(sol: Solution) -> float:  # every job done by robot b is expensive
        return sum(100.0 for t in sol.timelines["b"] if t.goal is not None)

    p.cost = on_b
    first = solve(p)
    best = solve(p, optimise=5.0)
    assert on_b(first.solution) > 0
    assert on_b(best.solution) == 0 == best.stats.cost
    assert not best.solution.drops


def test_preferred_relations_are_kept_when_they_cost_nothing() -> None:
    """A job that may run any time after the meeting, preferably within 20 of it."""
    p = Problem((0, 300))
    p.state_variable("r", initial_state="base", transitions=Transitions(lambda a, b: 5))
    p.goal(
        Goal("meeting", (Option("r", Value.of("meet"), (10, 10), state="base", window=(100, 110)),))
    )
    p.goal(
        Goal(
            "note",
            (
                Option(
                    "r",
                    Value.of("note"),
                    (5, 5),
                    state="base",
                    relations=(Relate("after", "meeting"),),
                    prefer=(Relate("after", "meeting", 0, 20),),
                ),
            ),
            optional=True,
        )
    )
    first = solve(p)
    assert first.solution.unpreferred == {"note": 1}
    best = solve(p, optimise=5.0)
    assert best.solution.unpreferred == {}
    note, meeting = best.solution.token("note"), best.solution.token("meeting")
    assert note.start - meeting.end <= 20
    assert_valid(p, best.solution)


def test_one_database_reused_across_rounds_gives_the_rounds_a_fresh_one_gives(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """With the rounds stopping on staleness (not the clock) both ways are the
    same search: the same plan, the same number of rounds."""
    data = json.loads(PAPER.read_text())
    s = parse_scenario(data)
    got = []
    for reuse in (True, False):
        monkeypatch.setattr(timelines.optimise, "REUSE_DATABASE", reuse)
        monkeypatch.setattr(timelines.optimise, "MIN_STALE_ROUNDS", 6)
        monkeypatch.setattr(timelines.optimise, "STALE_PER_NEIGHBOURHOOD", 0)
        outcome = plan_day(s, optimise=60.0, seed=2)
        got.append((outcome.result.stats.optimise_rounds, outcome.plan["activities"]))
    assert got[0] == got[1]


def test_optimise_must_not_be_negative() -> None:
    with pytest.raises(SettingError, match="optimise"):
        solve(two_robot_day(), optimise=-1)


# ------------------------------------------------------------------ days
def travel(plan: dict[str, Any]) -> float:
    return sum(a["end"] - a["start"] for a in plan["activities"] if a["kind"] == "move")


def served(plan: dict[str, Any]) -> set[str]:
    acts = plan["activities"]
    return {a["session"] for a in acts if a["kind"] == "telepresence"} | {
        g["id"] for g in plan["games"]
    }


@PROPERTY
@given(tiny_days())
def test_an_optimised_day_is_valid_serves_as_much_and_travels_no_more(
    data: dict[str, Any],
) -> None:
    s = parse_scenario(data)
    first = plan_day(s).plan
    best = plan_day(s, optimise=0.1).plan
    assert validate(data, best) == []
    assert served(best) >= served(first)
    assert travel(best) <= travel(first) + 1e-6


def test_the_paper_day_travels_less_optimised() -> None:
    data = json.loads(PAPER.read_text())
    s = parse_scenario(data)
    first, best = plan_day(s).plan, plan_day(s, optimise=5.0).plan
    assert validate(data, best) == [] and best["unscheduled"] == []
    assert travel(best) < 0.8 * travel(first)
    assert best["planner"]["cost"] <= best["planner"]["cost_first"]


def test_reminders_prefer_to_end_close_to_their_game() -> None:
    """Without a reminder_lead a reminder may end any time before its game and
    prefers within 90 min, else 3 h: the first plan keeps no preference (they
    are the optimiser's), the optimised one keeps them where travel allows, and
    a kept one holds."""
    assert REMINDER_LEADS == (90 * 60, 3 * 60 * 60)
    data = json.loads(PAPER.read_text())
    s = parse_scenario(data)
    first, best = plan_day(s), plan_day(s, optimise=5.0)
    assert first.result.solution is not None and best.result.solution is not None
    unkept_first = first.result.solution.unpreferred
    unkept = best.result.solution.unpreferred
    assert sum(unkept.values()) < sum(unkept_first.values())
    games = {g["id"]: g["start"] for g in best.plan["games"]}
    for a in best.plan["activities"]:
        if a["kind"] == "remind":
            lead = games[a["game"]] - a["end"]
            left_out = unkept.get(f"{a['game']}:remind:{a['user']}", 0)
            limit = (90, 180, float("inf"))[left_out]
            assert 0 <= lead <= limit + 1e-6, (a, lead, left_out)


def test_the_command_optimises_by_default_and_can_be_told_not_to(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "plan.json"
    assert main(["plan", str(PAPER), "-o", str(out)]) == 0
    plan = json.loads(out.read_text())
    assert plan["planner"]["optimise_rounds"] > 0
    assert plan["planner"]["cost"] <= plan["planner"]["cost_first"]
    assert main(["plan", str(PAPER), "-o", str(out), "--optimise", "0"]) == 0
    assert json.loads(out.read_text())["planner"]["optimise_rounds"] == 0
    assert main(["plan", str(PAPER), "--optimise", "-1"]) == 2
    assert "--optimise" in capsys.readouterr().err
    assert main(["plan", "--help"]) == 0
    assert "--optimise SECONDS" in capsys.readouterr().out
