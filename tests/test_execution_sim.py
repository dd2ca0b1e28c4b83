"""The simulated robots, driven with hand-made commands on a discrete-event clock.

Nominal runs are checked against the planner's formulas (formats.md): a move
takes ceil(metres / speed * 60) seconds over the shortest path and costs
metres / speed x consumption.move; other activities cost minutes x their rate;
a recharge adds minutes x recharge_rate up to battery_max.  A whole planned day
(paper and tiny), run activity by activity, ends every activity at the plan's
second with the plan's battery.  Then each disturbance, preemption, the delay
model and the paced clock.
"""

from __future__ import annotations

import itertools
import math
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from sim_rig import Rig, hm, plan_for, with_robot

from domain.execution.bus import INTERRUPTIBLE, Fluents, Status
from domain.execution.clock import PacedClock
from domain.execution.disturbances import (
    BlockedCorridor,
    Delays,
    DockingFailure,
    ResidentAbsent,
    RobotFailure,
)
from domain.execution.lowlevel import lay_out
from domain.execution.robots import MODULES
from domain.scenario import Scenario, load_scenario

ROOT = Path(__file__).resolve().parents[1]
PAPER_PATH = ROOT / "examples" / "paper-day.json"
TINY_PATH = ROOT / "tests" / "data" / "tiny-day.json"
T0 = hm(7, 0)  # the paper day's start


@pytest.fixture(scope="module")
def paper() -> Scenario:
    return load_scenario(PAPER_PATH)


@pytest.fixture(scope="module")
def tiny() -> Scenario:
    return load_scenario(TINY_PATH)


def nominal_seconds(metres: float, speed: float) -> int:
    return math.ceil(metres / speed * 60 - 1e-9)


def move_volts(s: Scenario, robot: str, metres: float) -> float:
    r = s.robot(robot)
    return metres / r.speed * r.consumption["move"]


# --------------------------------------------------------------------------- nominal moves


def test_a_move_reaches_each_node_at_its_share_of_the_nominal_time(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "m1", "move", T0, **{"from": "charging_room", "to": "room_1"})
    rig.run()
    assert rig.names("m1") == ["dispatched", "started", "finished"]
    end = rig.end("m1")
    assert end.stamp == T0 + 190 and end.location == "room_1"  # 38 m at 12 m/min
    assert end.battery == pytest.approx(10 - 38 / 12 * 0.04)
    assert end.detail["path"] == ("charging_room", "common_room", "room_1")
    moves = [f for f in rig.fluents_of("A") if f.stamp > T0 or f.edge]
    assert [(f.stamp, f.location, f.edge) for f in moves] == [
        (T0, "charging_room", ("charging_room", "common_room")),
        (T0 + 100, "common_room", ("common_room", "room_1")),  # floor(20 / 38 * 190)
        (T0 + 190, "room_1", None),
    ]
    assert moves[1].battery == pytest.approx(10 - 20 / 12 * 0.04)


def test_every_nominal_move_matches_the_planner_formula(paper: Scenario) -> None:
    for a, b in itertools.product(paper.locations, repeat=2):
        rig = Rig(with_robot(paper, "A", location=a, battery=20.0))
        rig.command("A", "m", "move", T0, to=b)
        rig.run()
        metres = paper.travel_distance(a, b)
        end = rig.end("m")
        assert (end.status, end.location) == ("finished", b)
        assert end.stamp == T0 + nominal_seconds(metres, 12), (a, b)
        assert end.battery == pytest.approx(20 - move_volts(paper, "A", metres)), (a, b)


@pytest.mark.parametrize("path", [PAPER_PATH, TINY_PATH], ids=["paper", "tiny"])
def test_a_planned_day_runs_nominally_to_the_second(path: Path, tmp_path: Path) -> None:
    scenario = load_scenario(path)
    plan = plan_for(path, tmp_path)
    rig = Rig(scenario)
    rig.run_plan(plan)
    for act in plan["activities"]:
        end = rig.end(act["id"])
        assert end.status == "finished", (act, end)
        assert end.stamp == round(act["end"] * 60), act
        assert end.battery == pytest.approx(act["battery_after"], abs=1e-5), act
        if act["kind"] == "move":
            assert end.location == act["to"]
    kinds = {a["kind"] for a in plan["activities"]}
    assert kinds >= {"move", "telepresence", "remind", "bingo"}
    last = {a["robot"]: a for a in plan["activities"]}
    for rid, act in last.items():
        assert rig.world.battery(rid) == pytest.approx(act["battery_after"], abs=1e-5)


def test_fluents_are_published_before_the_status_that_ends_an_activity(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "m1", "move", T0, to="room_1")
    rig.run()
    log = rig.bus.log
    assert log is not None
    i = next(i for i, m in enumerate(log) if isinstance(m, Status) and m.status == "finished")
    assert isinstance(log[i - 1], Fluents) and log[i - 1].location == "room_1"
    assert rig.world.location("A") == "room_1"


def test_a_move_from_elsewhere_goes_from_where_the_robot_is(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "m1", "move", T0, **{"from": "room_3", "to": "room_1"})
    rig.run()
    end = rig.end("m1")
    assert end.status == "finished" and end.stamp == T0 + 190
    assert end.detail["from"] == "charging_room" and end.detail["planned_from"] == "room_3"
    assert rig.of("m1")[1].detail["planned_from"] == "room_3"  # said when it started too


# --------------------------------------------------------------------------- blocked corridors


def test_a_blocked_corridor_is_found_at_the_node_before_it(paper: Scenario) -> None:
    rig = Rig(paper, [BlockedCorridor("room_1", "common_room", T0)])
    rig.command("A", "m1", "move", T0, to="room_1")
    rig.command("A", "m2", "move", T0 + 200, to="room_1")  # it remembers and goes round
    rig.command("A", "m3", "move", T0 + 1000, to="common_room")
    rig.command("A", "m4", "move", T0 + 2000, to="room_1", avoid=[])  # told to forget
    rig.run()
    fail = rig.end("m1")
    assert rig.names("m1") == ["dispatched", "started", "failed"]
    assert (fail.stamp, fail.location) == (T0 + 100, "common_room")
    assert fail.detail["blocked"] == ("common_room", "room_1")
    assert "corridor common_room-room_1 is blocked" in fail.reason
    assert fail.battery == pytest.approx(10 - move_volts(paper, "A", 20))
    around = rig.end("m2")
    assert around.detail["path"] == (
        "common_room",
        "games_room",
        "room_4",
        "room_3",
        "room_2",
        "room_1",
    )
    assert around.stamp == T0 + 200 + nominal_seconds(70, 12)
    assert rig.end("m3").status == "finished"
    again = rig.end("m4")
    assert again.status == "failed" and again.stamp == T0 + 2000  # the first corridor is shut
    assert rig.names("m4") == ["dispatched", "started", "failed"]


def test_a_blockage_is_noticed_only_on_reaching_it(paper: Scenario) -> None:
    # the robot is on common_room-room_1 from T0+100 to T0+190: closing it then is too late
    late = Rig(paper, [BlockedCorridor("room_1", "common_room", T0 + 150)])
    late.command("A", "m1", "move", T0, to="room_1")
    late.run()
    assert late.end("m1").status == "finished"
    # reopened before the robot gets there
    over = Rig(paper, [BlockedCorridor("room_1", "common_room", T0, T0 + 100)])
    over.command("A", "m1", "move", T0, to="room_1")
    over.run()
    assert over.end("m1").status == "finished" and over.end("m1").stamp == T0 + 190


def test_no_path_fails_at_once(paper: Scenario) -> None:
    rig = Rig(paper)
    shut = [
        ["charging_room", "common_room"],
        ["charging_room", "games_room"],
        ["charging_room", "room_4"],
    ]
    rig.command("A", "m1", "move", T0, to="room_1", avoid=shut)
    rig.run()
    assert rig.names("m1") == ["dispatched", "failed"]
    assert rig.end("m1").reason.startswith("no path from charging_room to room_1 avoiding")


# --------------------------------------------------------------------------- preemption


def test_a_preempted_move_stops_at_the_next_node(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "m1", "move", T0, to="room_2")  # nodes at +0, +100, +190, +240
    rig.preempt("A", "m1", T0 + 120)
    rig.run()
    end = rig.end("m1")
    assert rig.names("m1") == ["dispatched", "started", "preempted"]
    assert (end.stamp, end.location) == (T0 + 190, "room_1")
    assert end.battery == pytest.approx(10 - move_volts(paper, "A", 38))
    assert rig.world.location("A") == "room_1" and rig.world.edge("A") is None


def test_a_move_preempted_at_a_node_stops_there_at_once(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "m1", "move", T0, to="room_2")
    rig.preempt("A", "m1", T0 + 100)
    rig.command("B", "m2", "move", T0, to="room_2")
    rig.preempt("B", "m2", T0)  # before it has left
    rig.run()
    assert (rig.end("m1").stamp, rig.end("m1").location) == (T0 + 100, "common_room")
    assert (rig.end("m2").stamp, rig.end("m2").location) == (T0, "charging_room")
    assert rig.end("m2").battery == 14.0


def test_preempting_what_cannot_stop_is_ignored(tiny: Scenario) -> None:
    rig = Rig(with_robot(tiny, "A", location="room_1"))
    rig.command(
        "A", "t1", "telepresence", hm(9, 0), location="room_1", user="user_1", duration=1800
    )
    rig.preempt("A", "t1", hm(9, 10))
    rig.preempt("A", "other", hm(9, 11))
    rig.run()
    assert rig.names("t1") == ["dispatched", "started", "finished"]
    assert rig.end("t1").stamp == hm(9, 30)
    assert rig.of("other") == []
    assert set(MODULES) == {"move", "telepresence", "remind", "bingo", "recharge"}
    assert {k for k, cls in MODULES.items() if cls.interruptible} == INTERRUPTIBLE


def test_a_command_while_busy_fails_with_the_reason(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "m1", "move", T0, to="room_2")
    rig.command("A", "m2", "move", T0 + 10, to="room_3")
    rig.command("A", "x", "dance", T0 + 300)
    rig.command("B", "r", "recharge", T0 + 400, station="station_1")
    rig.run()
    assert rig.names("m2") == ["dispatched", "failed"]
    assert rig.end("m2").reason == "robot A is busy with m1"
    assert rig.end("m1").status == "finished"
    assert "unknown activity kind 'dance'" in rig.end("x").reason
    assert "needs params['duration']" in rig.end("r").reason


# --------------------------------------------------------------------------- residents


def test_telepresence_runs_its_length_and_costs_its_minutes(tiny: Scenario) -> None:
    rig = Rig(tiny)
    rig.command("A", "m1", "move", hm(8, 0), to="room_1")
    rig.command(
        "A",
        "t1",
        "telepresence",
        hm(9, 0),
        location="room_1",
        user="user_1",
        session="tp_1",
        duration=1800,
    )
    rig.run()
    end = rig.end("t1")
    assert (end.status, end.stamp) == ("finished", hm(9, 30))
    assert end.battery == pytest.approx(15 - move_volts(tiny, "A", 38) - 30 * 0.1)


def test_an_absent_resident_fails_a_reminder_at_once(tiny: Scenario) -> None:
    rig = Rig(
        with_robot(tiny, "A", location="room_1"), [ResidentAbsent("user_1", hm(9, 0), hm(9, 30))]
    )
    rig.command(
        "A",
        "r1",
        "remind",
        hm(9, 10),
        location="room_1",
        user="user_1",
        game="bingo_1",
        duration=120,
    )
    rig.command(
        "A",
        "r2",
        "remind",
        hm(9, 30),
        location="room_1",
        user="user_1",
        game="bingo_1",
        duration=120,
    )
    rig.run()
    fail = rig.end("r1")
    assert rig.names("r1") == ["dispatched", "failed"]
    assert fail.reason == "user_1 not found in room_1"
    assert fail.detail["absent"] == "user_1" and fail.stamp == hm(9, 10)
    assert fail.battery == 15.0
    assert rig.end("r2").status == "finished"  # back at 9:30


def test_a_busy_or_elsewhere_resident_is_not_found(tiny: Scenario) -> None:
    rig = Rig(with_robot(tiny, "B", location="common_room"))
    rig.command(
        "B", "r1", "remind", hm(8, 30), location="common_room", user="user_1", duration=120
    )  # breakfast, not interruptible
    rig.command(
        "B", "r2", "remind", hm(9, 30), location="common_room", user="user_1", duration=120
    )  # she is in her room
    rig.command(
        "B", "r3", "remind", hm(10, 30), location="room_1", user="user_1", duration=120
    )  # the robot is not there
    rig.run()
    assert rig.end("r1").reason == "user_1 is in common_room but busy (breakfast)"
    assert rig.end("r1").detail["absent"] == "user_1"
    assert rig.end("r2").reason == "user_1 not found in common_room"
    assert rig.end("r3").reason == "robot B is at common_room, not at room_1"
    assert rig.end("r3").detail == {"not_at": "room_1"}


def test_bingo_is_played_with_whoever_comes(tiny: Scenario) -> None:
    rig = Rig(tiny, [ResidentAbsent("user_3", hm(10, 0), hm(10, 30))])
    rig.command("B", "m1", "move", hm(9, 50), to="games_room")
    rig.command(
        "B",
        "g1",
        "bingo",
        hm(10, 0),
        location="games_room",
        game="bingo_1",
        duration=3600,
        players=["user_2", "user_3"],
    )
    rig.run()
    end = rig.end("g1")
    assert (end.status, end.stamp) == ("finished", hm(11, 0))
    assert end.detail["missing"] == ("user_3",) and end.detail["players"] == ("user_2",)
    assert end.battery == pytest.approx(20 - move_volts(tiny, "B", 35) - 60 * 0.1)


# --------------------------------------------------------------------------- recharging


def test_a_recharge_gains_its_minutes_up_to_the_maximum(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "c1", "recharge", T0, station="station_1", duration=600)
    rig.command("C", "c2", "recharge", T0, station="station_2", duration=600)
    rig.run(T0 + 300)
    assert (
        rig.env.station_holder("station_1") == "A" and rig.world.station_holder("station_1") == "A"
    )
    assert rig.world.docked("A") == "station_1" and rig.world.idle_stations() == ()
    rig.run()
    a, c = rig.end("c1"), rig.end("c2")
    assert (a.stamp, a.battery, a.detail["gained"]) == (T0 + 600, pytest.approx(15.0), 5.0)
    assert (c.battery, c.detail["gained"]) == (20.0, 2.0)  # capped at battery_max
    assert rig.env.station_holder("station_1") is None and rig.world.station_idle("station_1")
    assert rig.world.docked("A") is None


def test_a_docking_failure_gains_only_its_share(paper: Scenario) -> None:
    rig = Rig(paper, [DockingFailure("A", T0, 0.4), DockingFailure("B", T0 + 300, 0.5)])
    rig.command("A", "c1", "recharge", T0, station="station_1", duration=600)
    rig.command("B", "c2", "recharge", T0, station="station_2", duration=600)
    rig.run()
    assert rig.end("c1").detail["gained"] == pytest.approx(5.0 * 0.4)
    assert rig.end("c2").detail["gained"] == pytest.approx(2.5 + 2.5 * 0.5)  # fails half-way


def test_a_preempted_recharge_keeps_what_it_gained(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "c1", "recharge", T0, station="station_1", duration=1200)
    rig.preempt("A", "c1", T0 + 240)
    rig.command("A", "m1", "move", T0 + 300, to="common_room")
    rig.run()
    end = rig.end("c1")
    assert rig.names("c1") == ["dispatched", "started", "preempted"]
    assert (end.stamp, end.detail["gained"]) == (T0 + 240, pytest.approx(2.0))
    assert rig.env.station_holder("station_1") is None
    assert rig.end("m1").status == "finished"


def test_a_station_holds_one_robot_and_the_robot_must_be_there(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "c1", "recharge", T0, station="station_1", duration=600)
    rig.command("B", "c2", "recharge", T0 + 60, station="station_1", duration=600)
    rig.command("C", "m1", "move", T0, to="common_room")
    rig.command("C", "c3", "recharge", T0 + 200, station="station_2", duration=600)
    rig.run()
    assert rig.end("c2").reason == "station station_1 is busy: robot A is docked there"
    assert rig.names("c2") == ["dispatched", "failed"]
    assert rig.end("c3").reason == "robot C is at common_room, not at charging_room"


# --------------------------------------------------------------------------- breakdowns


def test_a_failed_robot_fails_its_activity_and_everything_after(paper: Scenario) -> None:
    rig = Rig(paper, [RobotFailure("A", T0 + 145)])
    rig.command("A", "m1", "move", T0, to="room_1")  # on common_room-room_1 at +145
    rig.command("A", "m2", "move", T0 + 200, to="charging_room")
    rig.run()
    fail = rig.end("m1")
    assert (fail.status, fail.stamp, fail.reason) == ("failed", T0 + 145, "robot A failed")
    assert fail.detail["robot_failed"] == "A"
    assert fail.battery == pytest.approx(10 - move_volts(paper, "A", 20 + 18 * 45 / 90))
    last = rig.fluents_of("A")[-1]
    assert (last.alive, last.location, last.edge) == (
        False,
        "common_room",
        ("common_room", "room_1"),
    )
    assert rig.names("m2") == ["dispatched", "failed"]
    assert rig.end("m2").reason == "robot A failed at 07:02:25"
    assert not rig.world.alive("A") and rig.world.robots_alive() == ("B", "C")


def test_a_robot_failing_while_idle_or_docked(paper: Scenario) -> None:
    rig = Rig(paper, [RobotFailure("B", T0 + 60), RobotFailure("A", T0 + 120)])
    rig.command("A", "c1", "recharge", T0, station="station_1", duration=600)
    rig.run()
    assert [s for s in rig.statuses if s.robot == "B"] == []
    assert rig.fluents_of("B")[-1] == Fluents("B", T0 + 60, "charging_room", 14.0, alive=False)
    assert rig.end("c1").status == "failed" and rig.end("c1").battery == pytest.approx(11.0)
    assert rig.env.station_holder("station_1") == "A"  # a broken robot blocks its station
    assert rig.world.station_holder("station_1") == "A"


def test_a_robot_whose_battery_runs_out_stops_and_is_out(tiny: Scenario) -> None:
    low = with_robot(tiny, "A", location="room_1", battery=1.0)
    rig = Rig(low)
    rig.command(
        "A", "t1", "telepresence", hm(9, 0), location="room_1", user="user_1", duration=1800
    )  # 1 V at 0.1 V/min lasts 10 min
    rig.command("A", "m1", "move", hm(9, 30), to="room_2")
    rig.run()
    out = rig.end("t1")
    assert (out.status, out.stamp, out.battery) == ("failed", hm(9, 10), 0.0)
    assert out.reason.startswith("battery ran out at room_1")
    assert rig.end("m1").reason.startswith("robot A is out for the day: battery ran out")
    assert not rig.world.alive("A")


def test_a_robot_running_out_on_a_corridor_stops_on_it(paper: Scenario) -> None:
    rig = Rig(with_robot(paper, "A", battery=0.05))  # 15 m of range
    rig.command("A", "m1", "move", T0, to="room_1")
    rig.run()
    out = rig.end("m1")
    assert (out.status, out.stamp, out.battery) == ("failed", T0 + 75, 0.0)  # 15/20 of 100 s
    last = rig.fluents_of("A")[-1]
    assert last.edge == ("charging_room", "common_room") and not last.alive


# --------------------------------------------------------------------------- delays


def test_an_activity_running_long_stops_where_the_robot_can_still_reach_a_charger(
    tiny: Scenario,
) -> None:
    """The robot's own safety: a reminder that slips is cut when the battery is down to
    what the way to a charger needs (found by the executive's property test: a slip
    drained a robot the plan had left exactly at that reserve)."""
    reserve = move_volts(tiny, "A", 38)  # room_1 -> common_room -> charging_room
    spare = 10  # seconds of reminding beyond the planned 120 s
    battery = 0.1 * (120 + spare) / 60 + reserve
    rig = Rig(with_robot(tiny, "A", location="room_1", battery=battery), delays=Delays(5, 1.0))
    assert rig.env.delay("r1", "remind") > spare
    rig.command("A", "r1", "remind", hm(10, 0), location="room_1", user="user_1", duration=120)
    rig.run()
    end = rig.end("r1")
    assert (end.status, end.stamp) == ("finished", hm(10, 0) + 120 + spare)
    assert end.battery == pytest.approx(reserve, abs=1e-6)


def test_delays_slow_moves_and_reminders_only(tiny: Scenario) -> None:
    rig = Rig(with_robot(tiny, "A", location="room_1"), delays=Delays(5, 1.0), seed=3)
    slip_m, slip_r = rig.env.delay("m1", "move"), rig.env.delay("r1", "remind")
    assert slip_m > 0 and slip_r > 0
    rig.command(
        "A", "t1", "telepresence", hm(9, 0), location="room_1", user="user_1", duration=1800
    )
    rig.command("A", "m1", "move", hm(9, 40), to="room_2")
    rig.command("A", "r1", "remind", hm(10, 0), location="room_2", user="user_2", duration=120)
    rig.command("B", "g1", "bingo", hm(10, 0), location="charging_room", duration=600)
    rig.run()
    assert rig.end("t1").stamp == hm(9, 30)  # telepresence keeps its length
    assert rig.end("g1").stamp == hm(10, 10)  # and so does Bingo
    move = rig.end("m1")
    assert move.stamp == hm(9, 40) + nominal_seconds(10, 12) + slip_m
    before = 15 - 3.0
    assert move.battery == pytest.approx(before - move_volts(tiny, "A", 10))  # not the delay
    remind = rig.end("r1")
    assert remind.stamp == hm(10, 0) + 120 + slip_r
    assert remind.battery == pytest.approx(move.battery - 0.1 * (120 + slip_r) / 60)


def _day_log(scenario: Scenario, plan: dict[str, Any], seed: int) -> list[Any]:
    rig = Rig(scenario, delays=Delays(5, 0.3), seed=seed)
    rig.run_plan(plan)
    assert rig.bus.log is not None
    return rig.bus.log


def test_two_runs_with_the_same_seed_agree(tmp_path: Path) -> None:
    scenario, plan = load_scenario(PAPER_PATH), plan_for(PAPER_PATH, tmp_path)
    one, two = _day_log(scenario, plan, 11), _day_log(scenario, plan, 11)
    assert one == two
    assert _day_log(scenario, plan, 12) != one


# --------------------------------------------------------------------------- the paced clock


def test_the_paced_clock_waits_for_the_wall_clock() -> None:
    now = [100.0]
    sleeps: list[float] = []

    def sleep(seconds: float) -> None:
        sleeps.append(seconds)
        now[0] += seconds

    clock = PacedClock(T0, 60, sleep=sleep, monotonic=lambda: now[0])
    seen: list[tuple[int, float]] = []
    clock.at(T0 + 60, lambda: seen.append((clock.now, now[0])))
    clock.at(T0 + 180, lambda: seen.append((clock.now, now[0])))
    clock.run()
    assert seen == [(T0 + 60, 101.0), (T0 + 180, 103.0)]
    assert sleeps == [pytest.approx(1.0), pytest.approx(2.0)]
    now[0] += 5  # the wall clock ran ahead: no wait for an event already due
    clock.at(T0 + 240, lambda: seen.append((clock.now, now[0])))
    clock.run()
    assert len(sleeps) == 2 and seen[-1][0] == T0 + 240
    with pytest.raises(ValueError, match="positive"):
        PacedClock(T0, 0)


def test_robots_run_on_the_paced_clock(paper: Scenario) -> None:
    now = [0.0]
    sleeps: list[float] = []

    def sleep(seconds: float) -> None:
        sleeps.append(seconds)
        now[0] += seconds

    rig = Rig(paper, clock=lambda bus: PacedClock(T0, 60, bus, sleep, lambda: now[0]))
    rig.command("A", "m1", "move", T0, to="room_1")
    rig.clock.run()
    assert rig.end("m1").stamp == T0 + 190
    assert sum(sleeps) == pytest.approx(190 / 60)


def test_a_bad_avoid_list_is_refused(paper: Scenario) -> None:
    rig = Rig(paper)
    rig.command("A", "m1", "move", T0, to="room_1", avoid=[["common_room"]])
    rig.command("A", "m2", "move", T0, to="room_1", avoid=7)
    rig.command("A", "m3", "move", T0, to="room_1", avoid=["ab"])
    rig.run()
    assert "must list [a, b] corridors" in rig.end("m1").reason
    assert "must list [a, b] corridors" in rig.end("m2").reason
    assert "must list [a, b] corridors" in rig.end("m3").reason


# --------------------------------------------------------------------------- properties

LOCATIONS = sorted(load_scenario(PAPER_PATH).locations)


@settings(max_examples=300, deadline=None)
@given(
    st.sampled_from(LOCATIONS),
    st.sampled_from(LOCATIONS),
    st.integers(0, 400),
    st.sampled_from(["preempt", "fail"]),
    st.integers(0, 300),
)
def test_a_stopped_move_is_where_its_route_says(paper, a, b, when, how, slip) -> None:
    """A move preempted (or broken down) at any second ends on its path: preempted at
    the first node reached at or after that second, broken down exactly then; the
    battery is the start's minus the metres covered, whatever the slip."""
    scenario = with_robot(paper, "A", location=a, battery=20.0)
    failures = [RobotFailure("A", T0 + when)] if how == "fail" else []
    rig = Rig(scenario, failures, delays=Delays(slip / 60, 1.0))
    rig.command("A", "m", "move", T0, to=b)
    if how == "preempt":
        rig.preempt("A", "m", T0 + when)
    rig.run()
    end = rig.end("m")
    if how == "fail" and when == 0:  # broken before the command came
        assert rig.names("m") == ["dispatched", "failed"] and end.location == a
        return
    path = end.detail["path"]
    assert path[0] == a and path[-1] == b
    graph = rig.env.corridor_graph()
    layout = lay_out(list(path), graph, 12, T0, rig.env.delay("m", "move"))
    if end.status == "finished":
        assert end.stamp == layout.times[-1] and end.location == b
        if how == "fail":
            assert end.stamp < T0 + when
        else:  # the preempt came on the last corridor or later: the next node is the goal
            assert len(path) == 1 or layout.times[-2] < T0 + when
    elif end.status == "preempted":
        i = path.index(end.location)
        assert end.stamp == layout.times[i] and end.stamp >= T0 + when
        assert i == 0 or layout.times[i - 1] < T0 + when
    else:
        assert end.status == "failed" and end.stamp == T0 + when
        assert end.location == path[layout.leg(T0 + when)]
    metres = layout.metres_at(end.stamp)
    assert end.battery == pytest.approx(20 - move_volts(paper, "A", metres))
