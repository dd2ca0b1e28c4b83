"""The quality of a plan, from its plan JSON (formats.md) and the day it plans.

Written once here, for every planner alike (ours, the CP-SAT baseline, the peers):

* :func:`travel_minutes` -- total travel: the sum of the moves' durations;
* :func:`idle_minutes` -- idle robot time: per robot, the horizon minus the time it
  is busy with any activity (moves and recharges included), summed over the robots;
* :func:`min_slack_minutes` -- the smallest slack before a fixed-time activity: the
  least ``latest_start - start`` over the activities whose request the scenario ties
  to fixed time windows (a telepresence session or a game with ``windows``), i.e. how
  late the executive may let the day run before such an activity must be moved.

All are minutes, computed in O(A) for A activities; nothing of the planner is used.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ..scenario import Scenario

__all__ = ["idle_minutes", "min_slack_minutes", "plan_metrics", "travel_minutes"]


def _duration(activity: Mapping[str, Any]) -> float:
    return float(activity["end"]) - float(activity["start"])


def travel_minutes(plan: Mapping[str, Any]) -> float:
    """The sum of the durations of the plan's moves (minutes)."""
    return sum(_duration(a) for a in plan.get("activities") or [] if a.get("kind") == "move")


def idle_minutes(plan: Mapping[str, Any], scenario: Scenario) -> float:
    """The robots' idle time: for each robot of ``scenario``, the horizon's length minus
    the time its activities take, summed (minutes).  Busy time is clipped to the
    horizon, so a plan can never show a negative idle time."""
    h0, h1 = scenario.horizon.start, scenario.horizon.end
    busy: dict[str, float] = {r.id: 0.0 for r in scenario.robots}
    for a in plan.get("activities") or []:
        if a.get("robot") in busy:
            start, end = max(h0, float(a["start"])), min(h1, float(a["end"]))
            busy[a["robot"]] += max(0.0, end - start)
    return sum(max(0.0, (h1 - h0) - b) for b in busy.values())


def _fixed_requests(scenario: Scenario) -> tuple[set[str], set[str]]:
    """The sessions and the games that the scenario ties to fixed windows."""
    sessions = {t.id for t in scenario.telepresence if t.windows}
    games = {g.id for g in scenario.bingo if g.windows}
    return sessions, games


def min_slack_minutes(plan: Mapping[str, Any], scenario: Scenario) -> float | None:
    """The least ``latest_start - start`` over the fixed-time activities (sessions and
    games with windows) of ``plan``; ``None`` when it has none or gives no
    ``latest_start`` for them (a plan without dispatch windows)."""
    sessions, games = _fixed_requests(scenario)
    slacks = [
        float(a["latest_start"]) - float(a["start"])
        for a in plan.get("activities") or []
        if a.get("latest_start") is not None
        and (
            (a.get("kind") == "telepresence" and a.get("session") in sessions)
            or (a.get("kind") == "bingo" and a.get("game") in games)
        )
    ]
    return min(slacks) if slacks else None


def plan_metrics(plan: Mapping[str, Any], scenario: Scenario) -> dict[str, float | None]:
    """The three figures as a record's fields, rounded to a hundredth of a minute."""
    slack = min_slack_minutes(plan, scenario)
    return {
        "travel_min": round(travel_minutes(plan), 2),
        "idle_min": round(idle_minutes(plan, scenario), 2),
        "min_slack_min": None if slack is None else round(slack, 2),
    }
