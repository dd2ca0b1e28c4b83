"""Tests for domain.scenario: loading the paper day, the broken-file corpus, round trips."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from domain.scenario import (
    Bingo,
    Scenario,
    ScenarioError,
    Window,
    format_time,
    load_scenario,
    parse_scenario,
    parse_time,
    scenario_to_dict,
)

DATA = Path(__file__).parent / "data"
TINY = DATA / "tiny-day.json"
BAD = DATA / "bad"
PAPER = Path(__file__).parents[1] / "examples" / "paper-day.json"

# Sidecar: each broken file in tests/data/bad/ (tiny-day.json with one defect) and the
# JSON path its ScenarioError must name ("" = a whole-file problem).
EXPECTED_PATHS: dict[str, str] = {
    "robot-cannot-reach-charger": "robots[0].battery",
    "missing-horizon-end": "horizon.end",
    "missing-users": "users",
    "bad-time-string": "users[1].schedule[1].start",
    "bad-time-minutes": "horizon.start",
    "end-before-start": "users[2].schedule[1].end",
    "horizon-empty": "horizon.end",
    "unavailable-end-equals-start": "rooms[0].unavailable[0].end",
    "window-outside-horizon": "telepresence[0].windows[0].end",
    "window-before-horizon": "bingo[0].windows[0].start",
    "unknown-robot-location": "robots[1].location",
    "unknown-user-room": "users[0].room",
    "unknown-schedule-location": "users[1].schedule[1].location",
    "unknown-distance-endpoint": "distances[3].to",
    "unknown-station-location": "charging_stations[1].location",
    "unknown-bingo-location": "bingo[0].location",
    "unknown-room-id": "rooms[0].id",
    "unknown-games-room": "games_room",
    "duplicate-robot-id": "robots[1].id",
    "duplicate-user-id": "users[2].id",
    "duplicate-station-id": "charging_stations[1].id",
    "duplicate-location": "locations[5]",
    "duplicate-request-id": "bingo[0].id",
    "battery-above-max": "robots[0].battery",
    "battery-min-above-max": "robots[1].battery_min",
    "battery-wrong-type": "robots[0].battery",
    "zero-speed": "robots[0].speed",
    "negative-recharge-rate": "robots[1].recharge_rate",
    "missing-consumption-rate": "robots[1].consumption.remind",
    "negative-consumption": "robots[0].consumption.move",
    "no-charging-station": "charging_stations",
    "negative-distance": "distances[0].meters",
    "unreachable-location": "distances",
    "unknown-telepresence-user": "telepresence[0].user",
    "zero-duration": "telepresence[0].duration",
    "unknown-interested": "bingo[0].interested[1]",
    "min-above-max-participants": "bingo[0].min_participants",
    "zero-min-participants": "bingo[0].min_participants",
    "bingo-without-location": "bingo[0].location",
    "overlapping-schedule": "users[1].schedule[1]",
    "interruptible-wrong-type": "users[0].schedule[0].interruptible",
    "not-json": "",
}


def tiny_dict() -> dict[str, Any]:
    """A fresh copy of the tiny valid day as a JSON dict."""
    with open(TINY, encoding="utf-8") as handle:
        data: dict[str, Any] = json.load(handle)
    return data


# --------------------------------------------------------------------------- valid days


@pytest.fixture(scope="module")
def paper() -> Scenario:
    return load_scenario(PAPER)


def test_paper_day_counts(paper: Scenario) -> None:
    assert paper.name == "paper-day"
    assert len(paper.robots) == 3
    assert len(paper.users) == 20
    assert len(paper.telepresence) == 6
    assert len(paper.bingo) == 2
    assert len(paper.stations) == 2
    assert paper.games_room == "games_room"
    assert paper.horizon == Window(420.0, 1140.0)


def test_requests_by_id(paper: Scenario) -> None:
    for t in paper.telepresence:
        assert paper.session(t.id) is t and paper.request(t.id) is t
    for g in paper.bingo:
        assert paper.game(g.id) is g and paper.request(g.id) is g
    assert paper.request("no such request") is None
    with pytest.raises(KeyError):
        paper.game(paper.telepresence[0].id)  # a session is not a game


def test_paper_day_values(paper: Scenario) -> None:
    robot_a = paper.robot("A")
    assert robot_a.battery == 10.0 and robot_a.battery_max == 20.0
    rates = {"move": 0.04, "telepresence": 0.1, "bingo": 0.1, "remind": 0.1}
    assert dict(robot_a.consumption) == rates
    user_1 = paper.user("user_1")
    assert user_1.room == "room_1"
    assert user_1.interests == ("bingo",)
    assert user_1.schedule[0].activity == "breakfast"
    assert (user_1.schedule[0].start, user_1.schedule[0].end) == (480.0, 540.0)
    games = paper.room_info("games_room")
    assert games is not None and games.unavailable == ((Window(960.0, 1020.0), "cleaning"),)
    assert paper.room_info("room_1") is None
    game = paper.bingo[0]
    assert (game.min_participants, game.max_participants, len(game.interested)) == (4, 4, 8)
    assert game.reminder_duration == 2


def test_paper_day_travel_distances(paper: Scenario) -> None:
    # By hand from the file: room_1 -18- common_room -15- games_room = 33, shorter than
    # room_1 -10- room_2 -10- room_3 -10- room_4 -25- games_room = 55.
    assert paper.travel_distance("room_1", "games_room") == 33.0
    assert paper.travel_distance("games_room", "room_1") == 33.0
    # room_1 -18- common_room -20- charging_room = 38 (via room_4: 30 + 30 = 60).
    assert paper.travel_distance("room_1", "charging_room") == 38.0
    assert paper.travel_distance("room_3", "room_3") == 0.0
    with pytest.raises(KeyError):
        paper.travel_distance("room_1", "attic")


def test_schedules_are_sorted_without_overlap(paper: Scenario) -> None:
    for user in paper.users:
        for prev, cur in zip(user.schedule, user.schedule[1:]):
            assert prev.start <= cur.start and prev.end <= cur.start


def test_without_corridor(paper: Scenario) -> None:
    blocked = paper.without_corridor("room_1", "common_room")  # either direction
    assert blocked.travel_distance("room_1", "games_room") == 55.0
    assert paper.travel_distance("room_1", "games_room") == 33.0  # original untouched
    assert len(blocked.distances) == len(paper.distances) - 1
    with pytest.raises(KeyError):
        paper.without_corridor("room_1", "room_4")


def test_disconnected_is_infinite() -> None:
    s = load_scenario(TINY)
    cut = s.without_corridor("room_1", "room_2")
    assert math.isinf(cut.travel_distance("room_2", "charging_room"))


def test_windows_or_horizon() -> None:
    s = load_scenario(TINY)
    assert s.windows_or_horizon(()) == (s.horizon,)
    assert s.windows_or_horizon(s.telepresence[0].windows) == (Window(540.0, 660.0),)


def test_defaults_and_notes() -> None:
    data = tiny_dict()
    data["notes"] = {"anything": [1, "two"]}
    data["robots"][0]["notes"] = "the blue one"
    data["robots"][0]["consumption"]["notes"] = None
    del data["users"][0]["interests"]
    game = data["bingo"][0]
    del game["location"], game["reminder_duration"], game["windows"]
    del data["rooms"], data["telepresence"]
    s = parse_scenario(data)
    assert s.user("user_1").interests == ()
    assert s.bingo[0].location == "games_room"
    assert s.bingo[0].reminder_duration == 2.0
    assert s.bingo[0].windows == ()
    assert s.rooms == () and s.telepresence == ()


def test_unsatisfiable_min_participants_is_allowed() -> None:
    data = tiny_dict()
    data["bingo"][0]["min_participants"] = 3
    data["bingo"][0]["max_participants"] = 5
    game: Bingo = parse_scenario(data).bingo[0]
    assert game.min_participants > len(game.interested)


def test_numeric_times_and_null_location() -> None:
    data = tiny_dict()
    data["horizon"] = {"start": 480, "end": "13:00:00"}
    s = parse_scenario(data)
    assert s.horizon == Window(480.0, 780.0)
    assert s.user("user_3").schedule[1].location is None


def test_schedule_is_sorted_on_load() -> None:
    data = tiny_dict()
    data["users"][1]["schedule"].reverse()
    starts = [e.start for e in parse_scenario(data).user("user_2").schedule]
    assert starts == sorted(starts)


def test_objects_are_frozen_and_hashable() -> None:
    s = load_scenario(TINY)
    with pytest.raises(AttributeError):
        s.name = "other"  # type: ignore[misc]
    assert hash(s) == hash(load_scenario(TINY))
    assert len({s.robots[0], s.robots[1]}) == 2


# --------------------------------------------------------------------------- round trip


@pytest.mark.parametrize("path", [TINY, PAPER], ids=["tiny", "paper"])
def test_round_trip(path: Path) -> None:
    s = load_scenario(path)
    as_dict = scenario_to_dict(s)
    json.dumps(as_dict)  # plain JSON
    assert parse_scenario(as_dict) == s
    assert as_dict["horizon"]["start"] == format_time(s.horizon.start)


def test_round_trip_keeps_odd_times() -> None:
    data = tiny_dict()
    data["telepresence"][0]["windows"][0]["start"] = 540.123
    data["telepresence"][0]["windows"][0]["end"] = "10:59:30"
    s = parse_scenario(data)
    assert parse_scenario(scenario_to_dict(s)) == s


# --------------------------------------------------------------------------- broken files


def test_corpus_is_complete() -> None:
    on_disk = {p.stem for p in BAD.glob("*.json")}
    assert on_disk == set(EXPECTED_PATHS)
    assert len(on_disk) >= 15


@pytest.mark.parametrize("name", sorted(EXPECTED_PATHS))
def test_bad_file_is_rejected(name: str) -> None:
    file = BAD / f"{name}.json"
    with pytest.raises(ScenarioError) as info:
        load_scenario(file)
    err = info.value
    message = str(err)
    assert err.path == EXPECTED_PATHS[name]
    assert f"{file.name}: {err.path}" in message if err.path else file.name in message
    assert err.file is not None and err.file.endswith(file.name)
    assert err.problem and err.fix
    assert f"; fix: {err.fix}" in message


def test_not_json_gives_line_and_column() -> None:
    with pytest.raises(ScenarioError, match=r"line 3:\d+"):
        load_scenario(BAD / "not-json.json")


def test_missing_file() -> None:
    with pytest.raises(ScenarioError, match="file not found"):
        load_scenario(DATA / "no-such-day.json")


def test_top_level_must_be_object() -> None:
    with pytest.raises(ScenarioError, match="expected a JSON object"):
        parse_scenario([1, 2, 3])  # type: ignore[arg-type]


def test_message_format_without_file() -> None:
    data = tiny_dict()
    data["users"][1]["schedule"][0]["end"] = "07:30"
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    assert str(info.value) == (
        "users[1].schedule[0].end: end 07:30 is before start 08:00; fix: make end later than start"
    )
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data, file="day.json")
    assert str(info.value).startswith("day.json: users[1].schedule[0].end: ")


def test_several_shape_errors_are_counted() -> None:
    data = tiny_dict()
    data["robots"][0]["speed"] = "fast"
    data["robots"][1]["battery"] = "full"
    with pytest.raises(ScenarioError) as info:
        parse_scenario(data)
    assert info.value.path == "robots[0].speed"
    assert "1 more problem" in info.value.problem


def test_input_is_not_mutated() -> None:
    data = tiny_dict()
    before = copy.deepcopy(data)
    parse_scenario(data)
    assert data == before


# --------------------------------------------------------------------------- times


@pytest.mark.parametrize(
    ("value", "minutes"),
    [
        ("07:00", 420.0),
        ("7:05", 425.0),
        ("09:30:30", 570.5),
        (600, 600.0),
        (12.5, 12.5),
        ("24:00", 1440.0),
    ],
)
def test_parse_time(value: Any, minutes: float) -> None:
    assert parse_time(value, "x") == minutes


@pytest.mark.parametrize(
    "value", ["9h30", "09:60", "12:00:61", "", "-01:00", True, None, [1], -5, math.nan]
)
def test_parse_time_rejects(value: Any) -> None:
    with pytest.raises(ScenarioError) as info:
        parse_time(value, "horizon.start")
    assert info.value.path == "horizon.start"


def test_format_time() -> None:
    assert format_time(420) == "07:00"
    assert format_time(570.5) == "09:30:30"
    assert format_time(1439.999) == "24:00"  # rounded to the second
    assert format_time(0) == "00:00"


@given(st.integers(min_value=0, max_value=24 * 3600))
def test_format_parse_round_trip(seconds: int) -> None:
    minutes = seconds / 60
    assert parse_time(format_time(minutes), "t") == pytest.approx(minutes, abs=1e-9)
