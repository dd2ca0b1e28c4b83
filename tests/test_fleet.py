"""The domain model's fleet pool: one option per request over every robot, and
a request no robot is left to serve (the fleet out) unservable with that reason."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from domain.planning.model import build, fleet
from domain.planning.names import robot_timeline
from domain.scenario import load_scenario

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper-day.json"


def test_every_robot_activity_is_one_option_over_the_fleet() -> None:
    s = load_scenario(PAPER)
    model = build(s)
    pool = fleet(s)
    assert pool == tuple(robot_timeline(r.id) for r in s.robots)
    for req in s.telepresence:
        goal = next(g for g in model.problem.goals if g.name == req.id)
        assert goal.options and all(o.timeline == pool for o in goal.options)


def test_with_the_fleet_out_every_request_is_unservable() -> None:
    s = dataclasses.replace(load_scenario(PAPER), robots=())
    model = build(s)
    requests = [r.id for r in s.telepresence] + [g.id for g in s.bingo]
    assert sorted(model.unservable) == sorted(requests)
    assert all(r.id not in {g.name for g in model.problem.goals} for r in s.telepresence)
