"""Tests for domain.generate: presets load, have their sizes, are deterministic and feasible."""

from __future__ import annotations

import itertools
import json
import math

import pytest

from domain.generate import PRESETS, generate
from domain.scenario import Bingo, Scenario, User, Window, parse_scenario

SEEDS = (0, 1, 7, 2024)


def _busy(user: User, only_fixed: bool) -> list[tuple[float, float]]:
    return [(e.start, e.end) for e in user.schedule if not (only_fixed and e.interruptible)]


def _free_for(user: User, start: float, end: float, only_fixed: bool) -> bool:
    return all(e <= start or s >= end for s, e in _busy(user, only_fixed))


@pytest.mark.parametrize("preset", sorted(PRESETS))
@pytest.mark.parametrize("seed", SEEDS)
def test_preset_loads_with_its_counts(preset: str, seed: int) -> None:
    p = PRESETS[preset]
    s = parse_scenario(generate(preset, seed), file=f"{preset}-{seed}")
    assert len(s.users) == p.residents
    assert len(s.robots) == p.robots
    assert len(s.telepresence) == p.sessions
    assert len(s.bingo) == p.games
    assert len(s.stations) == p.stations
    games_rooms = {g.location for g in s.bingo} | {s.games_room}
    assert len(games_rooms) == p.games_rooms
    assert s.horizon == Window(7 * 60, 19 * 60)
    for game in s.bingo:
        assert len(game.interested) == p.interested
        assert game.min_participants == game.max_participants == p.players


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_same_seed_same_day(preset: str) -> None:
    assert generate(preset, 3) == generate(preset, 3)
    assert json.dumps(generate(preset, 3)) == json.dumps(generate(preset, 3))


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_different_seeds_differ(preset: str) -> None:
    days = [json.dumps(generate(preset, seed)) for seed in SEEDS]
    assert len(set(days)) == len(SEEDS)


def test_unknown_preset() -> None:
    with pytest.raises(ValueError, match="paper"):
        generate("huge", 0)


@pytest.fixture(
    scope="module",
    params=[(p, seed) for p in sorted(PRESETS) for seed in SEEDS],
    ids=lambda ps: f"{ps[0]}-{ps[1]}",
)
def day(request: pytest.FixtureRequest) -> Scenario:
    preset, seed = request.param
    return parse_scenario(generate(preset, seed))


def test_floor_shape(day: Scenario) -> None:
    assert {st.location for st in day.stations} == {"charging_room"}
    for robot in day.robots:
        assert robot.location == "charging_room"
        assert 10 <= robot.battery <= 20 and robot.battery_max == 20
        assert (robot.speed, robot.recharge_rate) == (12, 0.5)
    for a in day.locations:
        assert day.travel_distance("charging_room", a) < math.inf
    per_room: dict[str, int] = {}
    for user in day.users:
        per_room[user.room] = per_room.get(user.room, 0) + 1
    assert set(per_room.values()) <= {1, 2}
    cleaning = day.room_info(day.games_room or "")
    assert cleaning is not None and cleaning.unavailable[0][0] == Window(16 * 60, 17 * 60)


def test_schedules_are_realistic(day: Scenario) -> None:
    for user in day.users:
        meal_names = ("breakfast", "lunch", "dinner")
        meals = {e.activity: e for e in user.schedule if e.activity in meal_names}
        assert [(m.start, m.end) for m in meals.values()] == [(480, 540), (720, 780), (1020, 1080)]
        assert all(m.location == "common_room" and not m.interruptible for m in meals.values())
        others = [e for e in user.schedule if e.activity not in meals]
        fixed = [e for e in others if not e.interruptible]
        loose = [e for e in others if e.interruptible]
        assert 1 <= len(fixed) <= 2 and len(loose) <= 2
        assert all(e.end - e.start == 60 and e.location in (user.room, None) for e in fixed)
        assert all(30 <= e.end - e.start <= 90 and e.location is not None for e in loose)


def test_sessions_are_feasible_for_residents(day: Scenario) -> None:
    for session in day.telepresence:
        assert session.duration == 30
        (window,) = session.windows
        assert 120 <= window.duration <= 240
        user = day.user(session.user)
        starts = range(int(window.start), int(window.end - session.duration) + 1)
        assert any(_free_for(user, t, t + session.duration, only_fixed=False) for t in starts)
        assert "telepresence" in user.interests


def _game_starts(day: Scenario, game: Bingo) -> list[float]:
    """Grid starts at which the room is open and enough interested residents are free."""
    (window,) = game.windows
    room = day.room_info(game.location)
    closed = [w for w, _ in room.unavailable] if room else []
    users = [day.user(uid) for uid in game.interested]
    starts = []
    for t in range(int(window.start), int(window.end - game.duration) + 1, 30):
        end = t + game.duration
        if any(w.start < end and t < w.end for w in closed):
            continue
        if sum(_free_for(u, t, end, only_fixed=True) for u in users) >= game.max_participants:
            starts.append(float(t))
    return starts


def test_games_are_feasible_for_residents(day: Scenario) -> None:
    meals = [(480, 540), (720, 780), (1020, 1080)]
    by_room: dict[str, list[Bingo]] = {}
    for game in day.bingo:
        (window,) = game.windows
        assert game.duration == 60 and 120 <= window.duration <= 180
        assert all(window.end <= a or window.start >= b for a, b in meals)
        by_room.setdefault(game.location, []).append(game)
    for games in by_room.values():  # one game at a time per room: a joint choice of starts
        options = [_game_starts(day, g) for g in games]
        assert any(
            all(abs(a - b) >= 60 for a, b in itertools.combinations(choice, 2))
            for choice in itertools.product(*options)
        )
