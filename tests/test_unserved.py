"""The engine-domain contract for dropped requests and chosen players (issue 7).

The engine says why it dropped a goal with records (``timelines.reasons``) and
what a choice took with ``Solution.taken``; the domain builds the text of
``unscheduled`` from the records alone (never parsing engine text) and the
players of a game from ``taken`` (never from a ``#taken`` decision).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

import timelines.reasons
from domain.planning.names import players_choice
from domain.planning.planner import plan_day
from domain.planning.readback import read_plan
from domain.planning.unserved import details
from domain.scenario import parse_scenario
from domain.validate import validate
from timelines import Failed, NoOption, NoSlot, WindowTooShort

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper-day.json"


def paper(**changes: Any) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(PAPER.read_text())
    data.update(changes)
    return data


def test_the_robots_without_room_are_named_once_with_their_windows() -> None:
    reasons = [
        NoSlot("robot:A", 1800, 34200, 36000),
        NoSlot("robot:B", 1800, 34200, 36000),
        NoSlot("robot:A", 1800, 46800, 48600),
        NoSlot("robot:B", 1800, 46800, 48600),
        NoSlot("robot:C", 1800, 46800, 48600),
        NoSlot("robot:C", 1800, 46800, 48600),  # said once
    ]
    assert details(reasons, [], "telepresence") == (
        "robots A and B have no free 30 min in 09:30-10:00 or 13:00-13:30; "
        "robot C has no free 30 min in 13:00-13:30"
    )


def test_robots_that_had_room_are_named_when_the_placement_failed_further_on() -> None:
    reasons = [Failed(), WindowTooShort("robot:C", 3600, 36000, 37800)]
    text = details(reasons, ["A", "B"], "bingo")
    assert text.startswith("robot C has no free 60 min in 10:00-10:30; ")
    assert "robots A and B had room, but each placement failed further on" in text
    assert "players" in text
    assert details([NoOption()], [], "bingo") == "no way of serving it was left to try"


def test_one_robot_day_says_which_robot_had_no_room_and_when() -> None:
    data = paper()
    data["robots"] = data["robots"][:1]
    # the first plan (tp_4 and tp_6 dropped): which one request the improvement
    # round leaves out depends on its order (since growth3, tp_2), not the text
    plan = plan_day(parse_scenario(data), improve=False).plan
    assert validate(data, plan) == []
    reasons = {u["request"]: u["reason"] for u in plan["unscheduled"]}
    assert reasons["tp_4"] == (
        "no robot can be with user_15 in their room for 30 min inside 09:30-13:30 while "
        "they are free: robot A has no free 30 min in 09:30-10:00 or 13:00-13:30"
    )


def test_reasons_come_from_the_records_not_from_their_text(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    data = paper()
    data["robots"] = data["robots"][:1]
    monkeypatch.setattr(timelines.reasons.NoSlot, "describe", lambda self: "garbled")
    plan = plan_day(parse_scenario(data), improve=False).plan  # tp_4 dropped, as above
    reasons = {u["request"]: u["reason"] for u in plan["unscheduled"]}
    assert "robot A has no free 30 min in 09:30-10:00 or 13:00-13:30" in reasons["tp_4"]


def test_drained_robots_had_room_but_failed_further_on() -> None:
    data = paper()
    for r, level in zip(data["robots"], (1.0, 1.5, 1.5), strict=True):
        r["battery"], r["recharge_rate"] = level, 0.01
    plan = plan_day(parse_scenario(data)).plan
    assert validate(data, plan) == []
    assert plan["unscheduled"]
    for u in plan["unscheduled"]:
        assert "had room, but each placement failed further on" in u["reason"], u
        assert "battery" in u["reason"]


def test_players_come_from_solution_taken_not_from_a_decision() -> None:
    data = paper()
    outcome = plan_day(parse_scenario(data))
    sol = outcome.result.solution
    assert sol is not None
    for game in outcome.plan["games"]:
        assert game["participants"] == list(sol.taken(players_choice(game["id"])))
    for key in [k for k in sol.decisions if k.endswith("#taken")]:
        del sol.decisions[key]  # no reader of the domain needs them
    again, _ = read_plan(outcome.model, outcome.result, outcome.plan["planner"])
    assert again["games"] == outcome.plan["games"]


def test_the_domain_never_reads_engine_text_or_taken_decisions() -> None:
    for path in (ROOT / "src" / "domain").rglob("*.py"):
        text = path.read_text()
        assert "#taken" not in text, path
        if path.parent.name == "planning":
            assert "has no free slot" not in text, path  # the engine's NoSlot text
