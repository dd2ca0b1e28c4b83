"""The executive end to end: dispatch from the STN, delays absorbed, each
disturbance repaired with the outcome the published system showed, changes,
every request ending with a status, every executed day valid."""

from __future__ import annotations

import copy
import json
from collections import Counter
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from domain.execution.disturbances import (
    BlockedCorridor,
    Cancel,
    Delays,
    DockingFailure,
    NewTelepresence,
    ResidentAbsent,
    RobotFailure,
    ScheduleChange,
)
from domain.execution.environment import Environment
from domain.execution.simulate import simulate_day
from domain.generate import generate
from domain.planning.planner import plan_day
from domain.scenario import load_scenario, parse_scenario
from domain.validate import validate

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper-day.json"
TINY = ROOT / "tests" / "data" / "tiny-day.json"


def raw(path: Path) -> dict[str, Any]:
    return json.loads(path.read_text())


def hm(text: str) -> int:
    h, m = text.split(":")
    return int(h) * 3600 + int(m) * 60


def run(data: dict[str, Any], **kw: Any) -> dict[str, Any]:
    """Simulate ``data`` and check what every run must satisfy."""
    trace = simulate_day(parse_scenario(data), **kw).trace
    assert validate(data, trace) == []
    requests = [t["id"] for t in data["telepresence"]] + [g["id"] for g in data["bingo"]]
    requests += [c.id for c in kw.get("changes", ()) if isinstance(c, NewTelepresence)]
    ends = {r["request"]: r for r in trace["requests"]}
    assert sorted(ends) == sorted(requests)  # every request ends with a status
    for r in ends.values():
        assert r["status"] in ("done", "failed")
        assert r["status"] == "done" or r["reason"]
    return trace


def done(trace: dict[str, Any]) -> set[str]:
    return {r["request"] for r in trace["requests"] if r["status"] == "done"}


def by_id(trace: dict[str, Any]) -> dict[str, dict[str, Any]]:
    return {a["id"]: a for a in trace["executed"]["activities"]}


# ------------------------------------------------------------------ nominal
def test_a_nominal_day_runs_exactly_as_planned():
    data = raw(PAPER)
    trace = run(data)
    assert trace["replans"] == []
    assert done(trace) == {"tp_1", "tp_2", "tp_3", "tp_4", "tp_5", "tp_6", "bingo_1", "bingo_2"}
    planned = {a["id"]: a for a in trace["plan"]["activities"]}
    executed = by_id(trace)
    assert set(executed) == set(planned)
    for aid, act in executed.items():
        assert act["start"] == pytest.approx(planned[aid]["start"], abs=1e-6)
        assert act["end"] == pytest.approx(planned[aid]["end"], abs=1e-6)
        assert act["battery_after"] == pytest.approx(planned[aid]["battery_after"], abs=1e-6)
    assert trace["summary"]["delays_absorbed"] == 0
    statuses = {(e["activity"], e["status"]) for e in trace["events"]}
    assert all((aid, "finished") in statuses for aid in planned)


# ------------------------------------------------------------------ delays
def one_session_day(slack_s: int) -> dict[str, Any]:
    """One robot, one move (charging room to room_2: 08:00-08:04) and a session
    whose window leaves ``slack_s`` seconds after its earliest start."""
    data = raw(TINY)
    data["robots"] = data["robots"][:1]
    data["bingo"] = []
    start = 8 * 60 + 4
    end = start + 30 + slack_s / 60
    data["telepresence"] = [
        {"id": "s1", "user": "user_2", "duration": 30, "windows": [{"start": start, "end": end}]}
    ]
    data["users"][1]["schedule"] = []  # user_2 free all morning in room_2
    return data


def slipping_seed(max_min: float) -> tuple[int, int]:
    """A seed and the slip (s) of the first move a1 under ``Delays(max_min, 1)``."""
    s = parse_scenario(one_session_day(0))
    for seed in range(50):
        slip = Environment(s, (), Delays(max_min, 1.0), seed).delay("a1", "move")
        if slip >= 20:
            return seed, slip
    raise AssertionError("no seed slips the first move")


def test_a_delay_inside_the_slack_needs_no_replan():
    seed, slip = slipping_seed(1.0)
    data = one_session_day(slip + 1)
    trace = run(data, delays=Delays(1.0, 1.0), seed=seed)
    assert trace["replans"] == []
    assert done(trace) == {"s1"}
    move = by_id(trace)["a1"]
    assert (move["end"] - move["start"]) * 60 == pytest.approx(240 + slip, abs=0.01)
    assert trace["summary"]["delays_absorbed"] >= 1


def test_a_delay_beyond_the_slack_gives_exactly_one_replan():
    seed, slip = slipping_seed(1.0)
    data = one_session_day(slip - 10)
    trace = run(data, delays=Delays(1.0, 1.0), seed=seed)
    assert len(trace["replans"]) == 1
    assert "overdue" in trace["replans"][0]["trigger"] or "late" in trace["replans"][0]["trigger"]
    [end] = trace["requests"]
    assert end["status"] == "failed" and end["reason"]


def test_delays_on_the_paper_day_are_absorbed():
    data = raw(PAPER)
    day = plan_day(parse_scenario(data))
    for seed in range(5):
        trace = run(data, plan=day, delays=Delays(5, 0.3), seed=seed)
        assert len(done(trace)) == 8
        assert trace["replans"] == []


# ------------------------------------------------------------ disturbances
def test_a_blocked_corridor_is_found_on_arrival_and_the_day_goes_round_it():
    data = raw(PAPER)
    trace = run(data, disturbances=[BlockedCorridor("room_1", "common_room", hm("07:00"))])
    assert trace["replans"], "the blocked robots must replan"
    assert all("blocked" in r["trigger"] for r in trace["replans"])
    assert len(done(trace)) == 8
    assert any(e["status"] == "failed" for e in trace["events"])
    stopped = [a for a in trace["executed"]["activities"] if a.get("stopped")]
    assert stopped and all(a["kind"] == "move" for a in stopped)


def test_a_resident_not_found_is_reminded_later():
    data = raw(PAPER)
    absent = ResidentAbsent("user_1", hm("07:00"), hm("08:00"))
    trace = run(data, disturbances=[absent])
    failed = [e for e in trace["events"] if e["status"] == "failed"]
    assert failed and all("user_1" in e["reason"] for e in failed)
    reminders = [
        a
        for a in trace["executed"]["activities"]
        if a["kind"] == "remind" and a["user"] == "user_1"
    ]
    assert reminders and all(a["start"] >= 8 * 60 for a in reminders)
    assert {"bingo_1", "bingo_2"} <= done(trace)


def test_a_recharge_that_gains_too_little_is_made_up_for():
    data = raw(PAPER)
    trace = run(data, disturbances=[DockingFailure("C", hm("11:00"), 0.05)])
    [replan] = [r for r in trace["replans"] if "docks badly" in r["trigger"]]
    assert replan["method"] in ("repaired", "replanned")
    assert len(done(trace)) == 8
    after = [a for a in trace["executed"]["activities"] if a["start"] * 60 > replan["time"] * 60]
    keeps_charging = any(a["robot"] == "C" and a["kind"] == "recharge" for a in after)
    planned_c = {
        a["session"] for a in trace["plan"]["activities"] if a.get("session") and a["robot"] == "C"
    }
    done_c = {a["session"] for a in after if a.get("session") and a["robot"] == "C"}
    assert keeps_charging or planned_c - done_c


def test_a_robot_that_fails_is_out_and_the_others_take_over():
    data = raw(PAPER)
    trace = run(data, disturbances=[RobotFailure("C", hm("09:10"))])
    assert any("robot C" in r["trigger"] for r in trace["replans"])
    late = [a for a in trace["executed"]["activities"] if a["robot"] == "C" and a["start"] >= 550]
    assert late == []
    assert len(done(trace)) >= 6


def test_an_idle_robot_that_fails_is_noticed_at_once():
    data = raw(PAPER)
    trace = run(data, disturbances=[RobotFailure("A", hm("11:00"))])
    [first] = trace["replans"][:1]
    assert first["time"] == pytest.approx(11 * 60)
    assert "robot A is out of order" in first["trigger"]


# ------------------------------------------------------------------ changes
def test_a_new_session_is_served_and_a_cancelled_one_is_not():
    data = raw(PAPER)
    new = NewTelepresence("user_7", 1800, (hm("10:00"), hm("12:00")), hm("09:30"), id="tp_new")
    cancel = Cancel("tp_5", hm("09:00"))
    trace = run(data, changes=[new, cancel])
    ends = {r["request"]: r for r in trace["requests"]}
    assert ends["tp_new"]["status"] == "done"
    assert ends["tp_5"]["status"] == "failed" and "cancel" in ends["tp_5"]["reason"]
    assert not any(a.get("session") == "tp_5" for a in trace["executed"]["activities"])
    assert len(trace["replans"]) == 2


def test_a_schedule_change_moves_what_it_collides_with():
    data = raw(PAPER)
    plan = plan_day(parse_scenario(data)).plan
    [tp5] = [a for a in plan["activities"] if a.get("session") == "tp_5"]
    start, end = int(tp5["start"] * 60), int(tp5["end"] * 60)
    change = ScheduleChange(
        tp5["user"], start - 600, end + 600, None, hm("09:00"), activity="outing"
    )
    trace = run(data, changes=[change])
    served = [a for a in trace["executed"]["activities"] if a.get("session") == "tp_5"]
    for a in served:
        assert a["end"] * 60 <= start - 600 or a["start"] * 60 >= end + 600


# ----------------------------------------------------------------- property
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(1, 10_000), st.sampled_from([None, 2.0, 5.0]), st.integers(0, 3))
def test_every_executed_day_is_valid(seed: int, delay: float | None, kind: int):
    data = generate("paper", seed)
    s = parse_scenario(data)
    robot = s.robots[seed % len(s.robots)].id
    t = hm("07:00") + (seed * 97) % (8 * 3600)
    a, b, _ = s.distances[seed % len(s.distances)]
    disturbances = [
        [],
        [BlockedCorridor(a, b, t)],
        [DockingFailure(robot, hm("07:00"), 0.3)],
        [RobotFailure(robot, t)],
    ][kind]
    delays = Delays(delay, 0.3) if delay else None
    run(data, disturbances=disturbances, delays=delays, seed=seed)


def test_the_executive_does_not_change_the_plan_it_was_given():
    s = load_scenario(PAPER)
    day = plan_day(s)
    before = copy.deepcopy(day.plan)
    simulate_day(s, plan=day, disturbances=[BlockedCorridor("room_1", "common_room", hm("07:00"))])
    assert day.plan == before


def test_a_robot_stranded_by_a_closed_corridor_is_taken_out_and_said_so():
    """Generated day 10000: robot C plans home on its last volts through the
    corridor room_1-room_2; closed, the way round is too long for its battery."""
    data = generate("paper", 10000)
    closure = BlockedCorridor("room_1", "room_2", hm("12:26") + 40)
    trace = run(data, disturbances=[closure])
    [out] = trace["out_of_service"]
    assert out["robot"] == "C" and "stranded" in out["reason"]
    broken = copy.deepcopy(trace)
    broken["disturbances"] = []  # with the corridor open it could have gone home
    rules = {v.rule for v in validate(data, broken)}
    assert "out-of-service-unfounded" in rules


def test_a_plan_that_meets_the_same_trouble_at_once_is_not_replanned_forever(monkeypatch):
    """Precondition checks that keep failing at one second (the world has not
    moved yet) give at most three replans then; dispatch retries a minute later."""
    from domain.execution import executive

    def always_busy(world, act, now):
        return "station taken" if act["kind"] == "recharge" else ""

    monkeypatch.setattr(executive, "precondition", always_busy)
    data = raw(PAPER)
    trace = simulate_day(parse_scenario(data)).trace
    per_second = Counter(round(r["time"] * 60) for r in trace["replans"])
    assert per_second and max(per_second.values()) <= executive.MAX_REPLANS_AT_ONCE
    assert len(set(per_second)) >= 2  # it did come back later
