"""A peer in the executive's seat (``timelines simulate --engine``): its replans are
adopted into our model and dispatched, where it has no plan ours stands in, and the
executed day is valid either way.

The plumbing is tested with stand-in peers (no unified-planning needed): one that is
our own planner run on the rest of the day as a peer sees it (plain scenario data,
planned from scratch), one that never finds a plan.  A real peer runs end to end
through the CLI when the ``[peers]`` extra is installed."""

from __future__ import annotations

import importlib.util
import json
from functools import partial
from pathlib import Path
from typing import Any

import pytest

from domain.cli import main
from domain.execution.disturbances import RobotFailure
from domain.execution.executive import Settings
from domain.execution.simulate import simulate_day
from domain.peers import PeerError, PeerFailed, PeerInfo
from domain.peers import replan as peer_replan
from domain.planning.planner import plan_day
from domain.planning.state import DayState, RobotNow
from domain.scenario import Scenario, parse_scenario
from domain.validate import validate

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper-day.json"
MICRO = ROOT / "tests" / "data" / "micro-day.json"


def _ours_as_a_peer(name: str) -> Any:
    """A stand-in peer: our planner, from scratch on the scenario it is given."""

    def plan(scenario: Scenario, *, time_limit: float = 10.0, **_: Any) -> dict[str, Any]:
        return plan_day(scenario, time_limit=time_limit).plan

    return plan


def _never(name: str) -> Any:
    def plan(scenario: Scenario, *, time_limit: float = 10.0, **_: Any) -> dict[str, Any]:
        raise PeerFailed(PeerInfo(name, "faithful", "TIMEOUT", False, None, time_limit))

    return plan


def _simulate(data: dict[str, Any]) -> dict[str, Any]:
    planner = partial(peer_replan.replan_with_peer, "stand-in")
    sim = simulate_day(
        parse_scenario(data),
        disturbances=[RobotFailure("C", 10 * 3600 + 30 * 60)],
        settings=Settings(time_limit=5.0, planner=planner),
    )
    assert validate(data, sim.trace) == []
    return sim.trace


def test_the_peers_replan_is_adopted_and_dispatched(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(peer_replan, "planner_for", _ours_as_a_peer)
    data = json.loads(PAPER.read_text())
    trace = _simulate(data)
    methods = [r["method"] for r in trace["replans"]]
    assert methods and set(methods) == {peer_replan.PEER_METHOD}
    done = [r for r in trace["requests"] if r["status"] == "done"]
    assert len(done) >= len(data["telepresence"])  # two robots still serve the sessions


def test_without_a_peer_plan_ours_stands_in_and_says_why(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(peer_replan, "planner_for", _never)
    trace = _simulate(json.loads(PAPER.read_text()))
    assert trace["replans"]
    for r in trace["replans"]:
        assert r["method"].split()[0] in ("repaired", "replanned")
        assert "found no plan (TIMEOUT)" in r["method"]


def test_the_peer_starts_when_every_robot_is_free() -> None:
    """A robot in the middle of a session has no "busy until" in PDDL: the rest of the day
    a peer sees starts when it is free; a station held to the end of the day is gone."""
    scenario = parse_scenario(json.loads(PAPER.read_text()))
    robots = {r.id: RobotNow(r.location, r.battery) for r in scenario.robots}
    first = scenario.robots[0]
    robots[first.id] = RobotNow(first.location, first.battery, busy_until=600.0)
    station = scenario.stations[0].id
    end = scenario.horizon.end
    state = DayState(time=570.0, robots=robots, stations_busy=((station, 570.0, end, "X"),))
    rest = peer_replan.scenario_for_peer(scenario, state)
    assert rest.horizon.start == 600.0 and rest.horizon.end == end
    assert station not in {st.id for st in rest.stations}


def test_an_unknown_peer_is_refused_before_the_day_starts(capsys: pytest.CaptureFixture) -> None:
    with pytest.raises(PeerError, match="unknown engine"):
        peer_replan.peer_replanner("nosuchplanner")
    assert main(["simulate", str(MICRO), "--engine", "nosuchplanner"]) == 2
    assert "--engine nosuchplanner" in capsys.readouterr().err


@pytest.mark.skipif(
    importlib.util.find_spec("up_kairos") is None,
    reason="needs the [peers] extra: pip install 'timelines-planner[peers]'",
)
def test_a_real_peer_plans_the_day_it_executes(tmp_path: Path, capsys) -> None:
    out = tmp_path / "trace.json"
    code = main(
        ["simulate", str(MICRO), "--engine", "kairos", "--time-limit", "20", "-o", str(out)]
    )
    text = capsys.readouterr().out
    assert "the day as peer kairos (faithful encoding) planned it" in text
    assert code == 0
    assert validate(json.loads(MICRO.read_text()), json.loads(out.read_text())) == []
