"""Tests for the independent plan validator ``domain.validate``.

The fixture is a small hand-made day (tests/data/validate/): two robots, three
residents, two stations in one charging room, one telepresence session and one
two-player Bingo game, with every time and battery level of the valid plan
worked out by hand (speed 10 m/min, every rate 0.1 V/min, recharge 0.5 V/min):

    A  09:50-09:55 move charging_room -> room_a (50 m)   8.0 -> 7.5
       10:00-10:30 telepresence s1 with u1 in room_a      7.5 -> 4.5
       10:30-10:35 move room_a -> charging_room           4.5 -> 4.0
       10:40-11:00 recharge cs1 (+10 V, capped at 10)     4.0 -> 10.0
       13:00-13:05 move charging_room -> room_a          10.0 -> 9.5
       13:10-13:12 remind u1 of g1 in room_a              9.5 -> 9.3
       13:12-13:17 move room_a -> charging_room           9.3 -> 8.8
       15:05-15:07 recharge cs1                           8.8 -> 9.8
    B  13:00-13:02 move charging_room -> common_room      9.0 -> 8.8
       13:05-13:07 remind u2 of g1 (u2 walks there)       8.8 -> 8.6
       13:07-13:08 move common_room -> games_room         8.6 -> 8.5
       14:00-15:00 bingo g1 with u1 and u2                8.5 -> 2.5
       15:00-15:03 move games_room -> charging_room (30 m) 2.5 -> 2.2
       15:03-15:13 recharge cs2                           2.2 -> 7.2

Each broken case deep-copies the pair, makes one small mutation and states the
exact set of rule codes it must produce (so false alarms fail too).
"""

from __future__ import annotations

import ast
import copy
import dataclasses
import json
import re
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from domain.validate import Violation, format_clock, parse_time, validate, validate_files

DATA = Path(__file__).parent / "data" / "validate"
SCENARIO_FILE = DATA / "small-scenario.json"
PLAN_FILE = DATA / "small-plan.json"
PAPER_DAY = Path(__file__).parent.parent / "examples" / "paper-day.json"
PACKAGE = Path(__file__).parent.parent / "src" / "domain" / "validate"

Json = dict[str, Any]
Mutation = Callable[[Json, Json], None]


def load(path: Path) -> Json:
    """Read one JSON file."""
    return json.loads(path.read_text(encoding="utf-8"))


SCENARIO = load(SCENARIO_FILE)
PLAN = load(PLAN_FILE)


def hm(text: str) -> int:
    """``"14:05"`` -> 845 minutes since midnight."""
    hours, minutes = text.split(":")
    return int(hours) * 60 + int(minutes)


def rules(violations: list[Violation]) -> set[str]:
    """The set of rule codes reported."""
    return {v.rule for v in violations}


# -- small helpers to write mutations readably --------------------------------


def act(plan: Json, ident: str) -> Json:
    """The plan activity with this id."""
    return next(a for a in plan["activities"] if a["id"] == ident)


def drop(plan: Json, *idents: str) -> None:
    """Remove activities by id."""
    plan["activities"] = [a for a in plan["activities"] if a["id"] not in idents]


def add(plan: Json, **fields: Any) -> None:
    """Append an activity."""
    plan["activities"].append(dict(fields))


def strip_battery(plan: Json, robot: str) -> None:
    """Forget the stated battery levels of one robot (for mutations that change them)."""
    for item in plan["activities"]:
        if item["robot"] == robot:
            item.pop("battery_before", None)
            item.pop("battery_after", None)


def retime(plan: Json, ident: str, start: str, end: str) -> None:
    """Move an activity to ``start``-``end``."""
    act(plan, ident).update(start=hm(start), end=hm(end))


def user(scenario: Json, ident: str) -> Json:
    """The scenario resident with this id."""
    return next(u for u in scenario["users"] if u["id"] == ident)


def robot(scenario: Json, ident: str) -> Json:
    """The scenario robot with this id."""
    return next(r for r in scenario["robots"] if r["id"] == ident)


def session(scenario: Json) -> Json:
    """The scenario's telepresence session s1."""
    return scenario["telepresence"][0]


def bingo(scenario: Json) -> Json:
    """The scenario's Bingo request g1."""
    return scenario["bingo"][0]


def game(plan: Json) -> Json:
    """The plan's games entry for g1."""
    return plan["games"][0]


def entry(start: str, end: str, what: str, where: str | None, interruptible: bool) -> Json:
    """A schedule entry."""
    return {
        "start": start,
        "end": end,
        "activity": what,
        "location": where,
        "interruptible": interruptible,
    }


def add_session(scenario: Json) -> None:
    """A second telepresence request, s2 for u3, that the plan does not serve."""
    scenario["telepresence"].append({"id": "s2", "user": "u3", "duration": 30})


def add_game(scenario: Json) -> None:
    """A second Bingo request g2 in the games room, for u3 alone."""
    scenario["bingo"].append(
        {
            "id": "g2",
            "location": "games_room",
            "duration": 30,
            "reminder_duration": 2,
            "interested": ["u3"],
            "min_participants": 1,
            "max_participants": 1,
        }
    )


def unscheduled(plan: Json, request: str, reason: str = "no slot") -> None:
    """List a request as unscheduled."""
    plan["unscheduled"].append({"request": request, "reason": reason})


# -- the broken plans ----------------------------------------------------------


def robot_overlap(sc: Json, plan: Json) -> None:
    retime(plan, "a2", "09:54", "10:24")  # A is still driving until 09:55


def teleport(sc: Json, plan: Json) -> None:
    act(plan, "a5")["to"] = "room_b"  # same 50 m, but a6 then happens in room_a


def move_too_fast(sc: Json, plan: Json) -> None:
    act(plan, "a1")["end"] = hm("09:54")  # 50 m at 10 m/min needs 5 min


def move_to_itself(sc: Json, plan: Json) -> None:
    add(
        plan,
        id="a9",
        robot="A",
        kind="move",
        start=hm("17:00"),
        end=hm("17:01"),
        **{"from": "charging_room", "to": "charging_room"},
    )


def move_unreachable(sc: Json, plan: Json) -> None:
    add(
        plan,
        id="a9",
        robot="A",
        kind="move",
        start=hm("17:00"),
        end=hm("17:10"),
        **{"from": "charging_room", "to": "storage"},
    )  # storage has no corridor


def move_to_unknown_place(sc: Json, plan: Json) -> None:
    add(
        plan,
        id="a9",
        robot="A",
        kind="move",
        start=hm("17:00"),
        end=hm("17:10"),
        **{"from": "charging_room", "to": "attic"},
    )


def battery_below_min(sc: Json, plan: Json) -> None:
    robot(sc, "B")["battery"] = 6.5  # 0.0 V after the game, min is 1.0
    strip_battery(plan, "B")


def cannot_reach_charger(sc: Json, plan: Json) -> None:
    robot(sc, "B")["battery"] = 7.6  # 1.1 V after the game; 30 m home needs 1.3 V
    strip_battery(plan, "B")


def recharge_gain_misreported(sc: Json, plan: Json) -> None:
    act(plan, "a4")["battery_after"] = 14.0  # ignores the 10 V cap


def two_robots_one_station(sc: Json, plan: Json) -> None:
    act(plan, "b6")["station"] = "cs1"  # A uses cs1 15:05-15:07


def unknown_station(sc: Json, plan: Json) -> None:
    act(plan, "a4")["station"] = "cs9"


def station_elsewhere(sc: Json, plan: Json) -> None:
    sc["charging_stations"].append({"id": "cs3", "location": "common_room"})
    act(plan, "a4")["station"] = "cs3"


def not_ending_at_charger(sc: Json, plan: Json) -> None:
    drop(plan, "a7", "a8")  # A stays in room_a


def telepresence_outside_window(sc: Json, plan: Json) -> None:
    session(sc)["windows"] = [{"start": "09:00", "end": "10:15"}]


def telepresence_during_breakfast(sc: Json, plan: Json) -> None:
    user(sc, "u1")["schedule"][0].update(start="09:45", end="10:15")  # a late breakfast


def telepresence_wrong_room(sc: Json, plan: Json) -> None:
    act(plan, "a1")["to"] = "room_b"  # also 50 m from the charging room
    act(plan, "a2")["location"] = "room_b"
    act(plan, "a3")["from"] = "room_b"


def telepresence_too_short(sc: Json, plan: Json) -> None:
    session(sc)["duration"] = 40


def telepresence_wrong_user(sc: Json, plan: Json) -> None:
    act(plan, "a2")["user"] = "u2"


def telepresence_unknown_session(sc: Json, plan: Json) -> None:
    act(plan, "a2")["session"] = "s9"


def session_served_twice(sc: Json, plan: Json) -> None:
    session(sc)["duration"] = 15
    act(plan, "a2")["end"] = hm("10:15")
    del act(plan, "a2")["battery_after"]
    add(
        plan,
        id="a2b",
        robot="A",
        kind="telepresence",
        start=hm("10:15"),
        end=hm("10:30"),
        location="room_a",
        session="s1",
        user="u1",
        battery_after=4.5,
    )


def remind_after_game_start(sc: Json, plan: Json) -> None:
    retime(plan, "a6", "14:10", "14:12")
    retime(plan, "a7", "14:12", "14:17")


def remind_where_user_is_not(sc: Json, plan: Json) -> None:
    retime(plan, "b2", "13:35", "13:37")  # u2's walk ended at 13:30: back in room_b
    retime(plan, "b3", "13:37", "13:38")


def participant_not_reminded(sc: Json, plan: Json) -> None:
    drop(plan, "b2")
    strip_battery(plan, "B")


def remind_non_player(sc: Json, plan: Json) -> None:
    user(sc, "u3")["schedule"].append(entry("13:00", "13:30", "walk", "common_room", True))
    act(plan, "b2")["user"] = "u3"


def remind_unknown_game(sc: Json, plan: Json) -> None:
    act(plan, "b2")["game"] = "g7"


def remind_unknown_user(sc: Json, plan: Json) -> None:
    act(plan, "b2")["user"] = "u9"


def reminder_too_short(sc: Json, plan: Json) -> None:
    bingo(sc)["reminder_duration"] = 3


def reminder_lead_too_far_ahead(sc: Json, plan: Json) -> None:
    bingo(sc)["reminder_lead"] = {"min": 0, "max": 45}  # a6 ends 48 min, b2 53 min before 14:00


def reminder_lead_too_close(sc: Json, plan: Json) -> None:
    bingo(sc)["reminder_lead"] = {"min": 50}  # no max; a6 ends only 48 min before


def default_reminder_too_short(sc: Json, plan: Json) -> None:
    del bingo(sc)["reminder_duration"]  # 2 min by default
    act(plan, "a6")["end"] = hm("13:11")
    strip_battery(plan, "A")


def player_not_interested(sc: Json, plan: Json) -> None:
    bingo(sc)["interested"] = ["u2", "u3"]


def too_few_players(sc: Json, plan: Json) -> None:
    bingo(sc).update(min_participants=3, max_participants=3)


def player_busy(sc: Json, plan: Json) -> None:
    user(sc, "u2")["schedule"].append(entry("14:30", "15:00", "doctor", "room_b", False))


def duplicate_player(sc: Json, plan: Json) -> None:
    game(plan)["participants"] = ["u1", "u1"]


def game_in_closed_room(sc: Json, plan: Json) -> None:
    sc["rooms"][0]["unavailable"][0].update(start="14:30", end="15:30")


def two_games_one_room(sc: Json, plan: Json) -> None:
    add_game(sc)
    plan["games"].append(
        {
            "id": "g2",
            "start": hm("14:30"),
            "end": hm("15:00"),
            "facilitator": "B",
            "participants": ["u3"],
        }
    )


def facilitator_mismatch(sc: Json, plan: Json) -> None:
    game(plan)["facilitator"] = "A"


def bingo_times_differ(sc: Json, plan: Json) -> None:
    game(plan).update(start=hm("14:10"), end=hm("15:10"))


def game_wrong_location(sc: Json, plan: Json) -> None:
    bingo(sc)["location"] = "common_room"


def game_too_short(sc: Json, plan: Json) -> None:
    bingo(sc)["duration"] = 90


def game_outside_window(sc: Json, plan: Json) -> None:
    bingo(sc)["windows"] = [{"start": "15:00", "end": "17:30"}]


def bingo_activity_missing(sc: Json, plan: Json) -> None:
    drop(plan, "b4")
    strip_battery(plan, "B")


def bingo_for_unplayed_game(sc: Json, plan: Json) -> None:
    add_game(sc)
    unscheduled(plan, "g2")
    add(
        plan,
        id="a9",
        robot="A",
        kind="bingo",
        start=hm("17:00"),
        end=hm("17:10"),
        location="charging_room",
        game="g2",
    )


def second_bingo_activity(sc: Json, plan: Json) -> None:
    add(
        plan,
        id="a9",
        robot="A",
        kind="bingo",
        start=hm("14:00"),
        end=hm("15:00"),
        location="charging_room",
        game="g1",
    )
    strip_battery(plan, "A")


def game_listed_twice(sc: Json, plan: Json) -> None:
    plan["games"].append(copy.deepcopy(game(plan)))


def session_neither_served_nor_unscheduled(sc: Json, plan: Json) -> None:
    add_session(sc)


def served_and_unscheduled(sc: Json, plan: Json) -> None:
    unscheduled(plan, "s1")


def unknown_request(sc: Json, plan: Json) -> None:
    unscheduled(plan, "s9")


def unscheduled_without_reason(sc: Json, plan: Json) -> None:
    add_session(sc)
    unscheduled(plan, "s2", reason="")


def unscheduled_twice(sc: Json, plan: Json) -> None:
    add_session(sc)
    unscheduled(plan, "s2")
    unscheduled(plan, "s2")


def user_interaction_overlap(sc: Json, plan: Json) -> None:
    # B drops by room_a to remind u1 while A's telepresence call with u1 runs.
    add(
        plan,
        id="b0a",
        robot="B",
        kind="move",
        start=hm("10:00"),
        end=hm("10:05"),
        **{"from": "charging_room", "to": "room_a"},
    )
    add(
        plan,
        id="b0b",
        robot="B",
        kind="remind",
        start=hm("10:10"),
        end=hm("10:12"),
        location="room_a",
        user="u1",
        game="g1",
    )
    add(
        plan,
        id="b0c",
        robot="B",
        kind="move",
        start=hm("10:12"),
        end=hm("10:17"),
        **{"from": "room_a", "to": "charging_room"},
    )
    strip_battery(plan, "B")


def duplicate_id(sc: Json, plan: Json) -> None:
    act(plan, "b6")["id"] = "a8"


def unknown_kind(sc: Json, plan: Json) -> None:
    act(plan, "a8")["kind"] = "dance"


def unknown_robot(sc: Json, plan: Json) -> None:
    act(plan, "a8")["robot"] = "Z"


def negative_duration(sc: Json, plan: Json) -> None:
    act(plan, "a8").update(start=hm("15:07"), end=hm("15:05"))  # so no charge is gained


def outside_horizon(sc: Json, plan: Json) -> None:
    sc["horizon"]["end"] = "15:04"


def outside_flex_window(sc: Json, plan: Json) -> None:
    act(plan, "a1")["latest_start"] = hm("09:45")


def missing_location(sc: Json, plan: Json) -> None:
    del act(plan, "a6")["location"]


BROKEN: list[tuple[Mutation, set[str]]] = [
    (robot_overlap, {"robot-overlap"}),
    (teleport, {"location-discontinuity"}),
    (move_too_fast, {"move-too-fast"}),
    (move_to_itself, {"move-same-location"}),
    (move_unreachable, {"unreachable", "battery-reserve", "end-not-at-charger"}),
    (move_to_unknown_place, {"unknown-location", "battery-reserve", "end-not-at-charger"}),
    (battery_below_min, {"battery-below-min"}),
    (cannot_reach_charger, {"battery-reserve", "battery-below-min"}),
    (recharge_gain_misreported, {"battery-report"}),
    (two_robots_one_station, {"station-overlap"}),
    (unknown_station, {"unknown-station"}),
    (station_elsewhere, {"station-location"}),
    (not_ending_at_charger, {"end-not-at-charger"}),
    (telepresence_outside_window, {"outside-window"}),
    (telepresence_during_breakfast, {"user-unavailable"}),
    (telepresence_wrong_room, {"telepresence-room"}),
    (telepresence_too_short, {"telepresence-duration"}),
    (telepresence_wrong_user, {"session-user"}),
    (telepresence_unknown_session, {"unknown-session", "request-missing"}),
    (session_served_twice, {"session-served-twice"}),
    (remind_after_game_start, {"remind-late", "user-overlap"}),
    (remind_where_user_is_not, {"user-elsewhere"}),
    (participant_not_reminded, {"not-reminded"}),
    (remind_non_player, {"remind-not-participant", "not-reminded"}),
    (remind_unknown_game, {"unknown-game", "not-reminded"}),
    (remind_unknown_user, {"unknown-user", "not-reminded"}),
    (reminder_too_short, {"remind-duration"}),
    (reminder_lead_too_far_ahead, {"remind-lead"}),
    (reminder_lead_too_close, {"remind-lead"}),
    (default_reminder_too_short, {"remind-duration"}),
    (player_not_interested, {"participant-not-interested"}),
    (too_few_players, {"participant-count"}),
    (player_busy, {"participant-busy"}),
    (duplicate_player, {"participant-duplicate", "participant-count", "remind-not-participant"}),
    (game_in_closed_room, {"room-unavailable"}),
    (two_games_one_room, {"room-overlap", "bingo-missing", "not-reminded", "participant-busy"}),
    (facilitator_mismatch, {"facilitator-mismatch"}),
    (bingo_times_differ, {"bingo-times"}),
    (game_wrong_location, {"game-location"}),
    (game_too_short, {"game-duration"}),
    (game_outside_window, {"outside-window"}),
    (bingo_activity_missing, {"bingo-missing"}),
    (bingo_for_unplayed_game, {"bingo-orphan"}),
    (second_bingo_activity, {"bingo-duplicate"}),
    (game_listed_twice, {"game-played-twice"}),
    (session_neither_served_nor_unscheduled, {"request-missing"}),
    (served_and_unscheduled, {"request-both"}),
    (unknown_request, {"unknown-request"}),
    (unscheduled_without_reason, {"unscheduled-reason"}),
    (unscheduled_twice, {"unscheduled-duplicate"}),
    (user_interaction_overlap, {"user-overlap"}),
    (duplicate_id, {"duplicate-id"}),
    (unknown_kind, {"unknown-kind"}),
    (unknown_robot, {"unknown-robot"}),
    (negative_duration, {"negative-duration", "battery-report"}),
    (outside_horizon, {"outside-horizon"}),
    (outside_flex_window, {"flex-window"}),
    (missing_location, {"bad-field"}),
]


def broken(mutation: Mutation) -> list[Violation]:
    """Validate a mutated deep copy of the valid pair."""
    scenario, plan = copy.deepcopy(SCENARIO), copy.deepcopy(PLAN)
    mutation(scenario, plan)
    return validate(scenario, plan)


# -- tests -----------------------------------------------------------------------


def test_hand_written_plan_is_valid() -> None:
    assert validate(SCENARIO, PLAN) == []


def test_validate_files_reads_the_fixture() -> None:
    assert validate_files(SCENARIO_FILE, PLAN_FILE) == []
    assert validate_files(str(SCENARIO_FILE), str(PLAN_FILE)) == []


@pytest.mark.parametrize(("mutation", "expected"), BROKEN, ids=[m.__name__ for m, _ in BROKEN])
def test_broken_plan_reports_exactly_its_rules(mutation: Mutation, expected: set[str]) -> None:
    violations = broken(mutation)
    assert rules(violations) == expected, "\n".join(map(str, violations))
    for violation in violations:
        assert re.fullmatch(r"[a-z]+(-[a-z]+)*", violation.rule)
        assert violation.message


def test_mutations_do_not_touch_the_fixture() -> None:
    for mutation, _ in BROKEN:
        broken(mutation)
    assert SCENARIO == load(SCENARIO_FILE) and PLAN == load(PLAN_FILE)


def test_violations_name_the_activity_robot_and_times() -> None:
    [violation] = broken(robot_overlap)
    assert violation.activity == "a2"
    assert "robot A" in violation.message
    assert "09:54" in violation.message and "09:55" in violation.message


def test_game_level_violations_name_the_game() -> None:
    [violation] = broken(participant_not_reminded)
    assert violation.activity == "g1" and "u2" in violation.message


def test_end_of_day_names_the_robot() -> None:
    [violation] = broken(not_ending_at_charger)
    assert violation.activity == "A" and "room_a" in violation.message


def test_violation_is_frozen() -> None:
    violation = Violation("a1", "robot-overlap", "x")
    with pytest.raises(dataclasses.FrozenInstanceError):
        violation.rule = "other"  # type: ignore[misc]


def test_clock_times_in_the_plan_are_accepted() -> None:
    plan = copy.deepcopy(PLAN)
    for item in plan["activities"] + plan["games"]:
        for key in ("start", "end", "earliest_start", "latest_start"):
            if key in item:
                item[key] = format_clock(item[key])
    assert validate(SCENARIO, plan) == []


def test_reminder_lead_that_fits_is_valid() -> None:
    scenario = copy.deepcopy(SCENARIO)
    bingo(scenario)["reminder_lead"] = {"min": 45, "max": 60}  # a6 48, b2 53 min ahead
    assert validate(scenario, PLAN) == []
    bingo(scenario)["reminder_lead"] = {"min": "00:48", "max": "00:53"}  # bounds are inclusive
    assert validate(scenario, PLAN) == []


def test_reminder_lead_violations_name_the_reminder_and_the_lead() -> None:
    violations = broken(reminder_lead_too_far_ahead)
    assert [v.activity for v in violations] == ["a6", "b2"]
    assert "48 min before" in violations[0].message and "0 to 45 min" in violations[0].message
    [violation] = broken(reminder_lead_too_close)
    assert violation.activity == "a6" and "at least 50 min" in violation.message


def test_a_late_reminder_is_late_not_also_outside_its_lead() -> None:
    def late(sc: Json, plan: Json) -> None:
        remind_after_game_start(sc, plan)
        bingo(sc)["reminder_lead"] = {"min": 0, "max": 60}

    assert rules(broken(late)) == {"remind-late", "user-overlap"}


def test_default_reminder_duration_is_two_minutes() -> None:
    scenario = copy.deepcopy(SCENARIO)
    del bingo(scenario)["reminder_duration"]
    assert validate(scenario, PLAN) == []  # the plan's reminders last 2 min
    [violation] = broken(default_reminder_too_short)
    assert violation.activity == "a6" and "needs 2 min" in violation.message


def test_no_windows_means_the_whole_horizon() -> None:
    scenario = copy.deepcopy(SCENARIO)
    del session(scenario)["windows"]
    bingo(scenario)["windows"] = []
    assert validate(scenario, PLAN) == []


def test_interruptible_entry_elsewhere_blocks_a_call_in_the_room() -> None:
    scenario = copy.deepcopy(SCENARIO)
    user(scenario, "u1")["schedule"][1]["location"] = "common_room"  # reads in the common room
    assert rules(validate(scenario, PLAN)) == {"user-elsewhere"}


def test_touching_intervals_do_not_overlap() -> None:
    scenario = copy.deepcopy(SCENARIO)
    # A non-interruptible entry ending exactly when the call starts is fine.
    user(scenario, "u1")["schedule"].append(entry("09:30", "10:00", "doctor", "room_a", False))
    assert validate(scenario, PLAN) == []


def test_tolerance_absorbs_rounding() -> None:
    plan = copy.deepcopy(PLAN)
    act(plan, "a1")["end"] = hm("09:55") - 1e-7
    act(plan, "a2")["start"] = hm("10:00") - 1e-7
    assert validate(SCENARIO, plan) == []


def test_paper_day_with_an_empty_plan_reports_every_request() -> None:
    scenario = load(PAPER_DAY)
    requests = {s["id"] for s in scenario["telepresence"]} | {g["id"] for g in scenario["bingo"]}
    for plan in ({"activities": [], "games": [], "unscheduled": []}, {}):
        violations = validate(scenario, plan)
        assert rules(violations) == {"request-missing"}
        assert {v.activity for v in violations} == requests
        assert len(violations) == len(requests)


@pytest.mark.parametrize(
    ("plan", "rule"),
    [
        ([], "bad-field"),
        ({"activities": "nope", "games": 3, "unscheduled": {}}, "bad-field"),
        ({"activities": [None, 5, {"id": "x"}, {"start": "soon", "end": 10}]}, "bad-field"),
        (
            {"activities": [{"id": "x", "robot": "A", "kind": "move", "start": 500, "end": 510}]},
            "bad-field",
        ),
        (
            {
                "games": [{"id": "g1", "start": 500, "end": 560, "participants": "u1"}],
                "unscheduled": [7],
            },
            "bad-field",
        ),
        ({"unscheduled": [{"request": "s1", "reason": None}]}, "unscheduled-reason"),
    ],
)
def test_malformed_plans_are_reported_not_raised(plan: Any, rule: str) -> None:
    assert rule in rules(validate(SCENARIO, plan))


def _scenario_field_paths() -> list[tuple[str, ...]]:
    """Every top-level key, and every key of the first item of each list section."""
    paths: list[tuple[str, ...]] = []
    for key, value in SCENARIO.items():
        paths.append((key,))
        if isinstance(value, list) and value and isinstance(value[0], dict):
            paths.extend((key, "0", inner) for inner in value[0])
    first_entry = SCENARIO["users"][0]["schedule"][0]
    paths.extend(("users", "0", "schedule", "0", inner) for inner in first_entry)
    return paths


@pytest.mark.parametrize("path", _scenario_field_paths(), ids="/".join)
def test_scenario_with_a_field_missing_does_not_crash(path: tuple[str, ...]) -> None:
    scenario: Any = copy.deepcopy(SCENARIO)
    holder = scenario
    for step in path[:-1]:
        holder = holder[int(step)] if isinstance(holder, list) else holder[step]
    del holder[path[-1]]
    violations = validate(scenario, PLAN)
    assert all(isinstance(v, Violation) for v in violations)


JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-2000, 2000),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6),
    st.sampled_from(["room_a", "storage", "cs1", "g1", "s1", "u1", "A", "12:00"]),
    st.lists(st.integers(), max_size=2),
    st.dictionaries(st.text(max_size=2), st.integers(), max_size=2),
)
KEYS = st.sampled_from(
    [
        "id",
        "robot",
        "kind",
        "start",
        "end",
        "from",
        "to",
        "location",
        "session",
        "user",
        "game",
        "station",
        "battery_before",
        "earliest_start",
        "latest_start",
    ]
)


@settings(max_examples=200, deadline=None)
@given(index=st.integers(0, len(PLAN["activities"]) - 1), key=KEYS, value=JUNK)
def test_any_corrupted_field_yields_violations_not_exceptions(
    index: int, key: str, value: Any
) -> None:
    plan = copy.deepcopy(PLAN)
    plan["activities"][index][key] = value
    violations = validate(SCENARIO, plan)
    assert all(isinstance(v, Violation) for v in violations)


@pytest.mark.parametrize(
    ("text", "minutes"),
    [
        ("07:00", 420.0),
        ("9:05", 545.0),
        ("09:02:30", 542.5),
        (540, 540.0),
        (542.5, 542.5),
    ],
)
def test_parse_time(text: Any, minutes: float) -> None:
    assert parse_time(text) == pytest.approx(minutes)


@pytest.mark.parametrize("junk", [None, True, "noon", "12h", "12:60", [], float("nan")])
def test_parse_time_rejects_junk(junk: Any) -> None:
    assert parse_time(junk) is None


def test_format_clock() -> None:
    assert format_clock(545) == "09:05"
    assert format_clock(542.5) == "09:02:30"


def test_format_clock_of_a_huge_time_does_not_overflow() -> None:
    # found by test_any_corrupted_field_yields_violations_not_exceptions: 3e306 * 60 is inf
    assert format_clock(2.9961552247705265e306) == str(2.9961552247705265e306)


def test_validator_imports_only_the_standard_library() -> None:
    modules = sorted(PACKAGE.glob("*.py"))
    assert len(modules) > 1
    imported = set()
    for module in modules:
        tree = ast.parse(module.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                imported.update(alias.name.split(".")[0] for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                # relative imports only between the validator's own modules
                assert node.level in (0, 1), f"{module.name}: no imports from outside the package"
                if node.level == 0:
                    imported.add((node.module or "").split(".")[0])
    assert imported <= set(sys.stdlib_module_names) | {"__future__"}, imported
