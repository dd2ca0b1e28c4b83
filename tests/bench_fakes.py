"""Fake contenders for the benchmark runner's tests (``py:bench_fakes:NAME``): one that
finds no plan, one whose plan breaks the rules of the day, one that crashes."""

from __future__ import annotations

from typing import Any

from domain.planning.planner import plan_day
from domain.scenario import parse_scenario


def failing(raw: dict[str, Any], time_limit: float) -> dict[str, Any] | None:
    """Never finds a plan."""
    return None


def invalid(raw: dict[str, Any], time_limit: float) -> dict[str, Any]:
    """Our plan with every telepresence session moved to the start of the day (the
    resident is at breakfast then): a plan the validator must reject."""
    plan = plan_day(parse_scenario(raw), time_limit=time_limit).plan
    h0 = float(parse_scenario(raw).horizon.start)
    for a in plan["activities"]:
        if a["kind"] == "telepresence":
            length = a["end"] - a["start"]
            a["start"], a["end"] = h0, h0 + length
    plan["planner"] = {"engine": "invalid-fake"}
    return plan


def crashing(raw: dict[str, Any], time_limit: float) -> dict[str, Any]:
    raise RuntimeError("the fake planner fell over")
