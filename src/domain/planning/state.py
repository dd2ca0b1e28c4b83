"""The day as of now: what the executive knows when it must plan again.

A :class:`DayState` says, at minute ``time``, where every robot is and with how
much battery (:class:`RobotNow`), which requests need no more planning, which
reminders have been given, and what holds residents, rooms and stations right
now.  :func:`scenario_as_of` folds what is plain scenario data into a new
:class:`~domain.scenario.Scenario` (the horizon starts now, robots where they
are, corridors found blocked taken out, residents held or not found as
non-interruptible entries); :func:`domain.planning.model.build` adds the rest
(activities under way as facts, reminded players).  :func:`planned_state` is
the state a plan would leave at a given minute had it run exactly as planned
(for tests, benchmarks and simulations).

Times are minutes since midnight, like the formats.

Robots out of the day.  A robot with ``alive=False`` is out.  So is a robot
that cannot reach a charger with the battery it has (the engine's dock goal
is required, so keeping it would make the whole day infeasible): it is
*stranded*, someone has to fetch it, and it does nothing more.  Both are left
out of the scenario as of now; :func:`out_robots` says which and why, and the
model keeps the charging station an out robot sits at busy for the rest of
the day.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..scenario import (
    CONSUMPTION_KEYS,
    Bingo,
    Robot,
    RoomInfo,
    Scenario,
    ScheduleEntry,
    User,
    Window,
    format_time,
)

EPS = 1e-9
"""Minutes or volts below which two values are the same."""

#: What ``DayState.closed`` says of a request that went well or is going on.
DONE, UNDER_WAY, CANCELLED = "done", "under way", "cancelled"


def snap(minutes: float) -> float:
    """``minutes`` on the whole second it lies within a millisecond of, else as it
    is.  Plan times are written to six decimals (``453.166667`` for 27190 s):
    snapped, a time read back from a plan means the second it was planned at,
    and rounding it up to seconds does not add one."""
    seconds = round(minutes * 60)
    return seconds / 60 if abs(minutes * 60 - seconds) < 1e-3 else minutes


class StateError(ValueError):
    """A :class:`DayState` that does not fit its scenario; the message names the culprit."""


@dataclass(frozen=True)
class RobotNow:
    """Where a robot is now, at a node of the floor, and its battery (V).

    A robot caught mid-corridor is given at the next node, with ``busy_until``
    the time it gets there.  ``busy_until``: a non-interruptible activity under
    way ends then, and the robot can do nothing else before.  ``busy_with``
    names it as ``"<kind> <subject>"`` (``"telepresence s1"``, ``"move"``,
    ``"remind u07 g1"``); a kind with a consumption rate (move, telepresence,
    bingo, remind) is charged for the rest of the activity, so planning starts
    from the battery the robot will have when it is free.  ``alive=False``: out
    for the day.
    """

    location: str
    battery: float
    busy_until: float | None = None
    busy_with: str = ""
    alive: bool = True


@dataclass(frozen=True)
class DayState:
    """The day at minute ``time``.

    * ``robots``: every robot of the scenario, by id;
    * ``closed``: request id -> why it needs no more planning (``"done"``,
      ``"under way"``, ``"cancelled"``, ``"failed: ..."``);
    * ``reminded``: game -> player -> minute their reminder ended (reminders
      given count; a reminder under way counts with its planned end);
    * ``busy_users``: ``(user, start, end, what)``, residents held by an activity
      under way;
    * ``absent``: ``(user, start, end)``, residents reported not found, treated
      as unavailable until ``end`` (the executive picks it);
    * ``rooms_busy``: ``(location, start, end, what)``, a game under way;
    * ``stations_busy``: ``(station, start, end, what)``; ``what`` is the holder
      (a robot id, for a station an out robot sits at);
    * ``blocked``: ``(a, b)`` corridors found blocked, closed for the rest of the day;
    * ``fixed_games``: game -> start minute, games whose players have been
      reminded (they keep their start).
    """

    time: float
    robots: Mapping[str, RobotNow]
    closed: Mapping[str, str] = field(default_factory=dict)
    reminded: Mapping[str, Mapping[str, float]] = field(default_factory=dict)
    busy_users: tuple[tuple[str, float, float, str], ...] = ()
    absent: tuple[tuple[str, float, float], ...] = ()
    rooms_busy: tuple[tuple[str, float, float, str], ...] = ()
    stations_busy: tuple[tuple[str, float, float, str], ...] = ()
    blocked: tuple[tuple[str, str], ...] = ()
    fixed_games: Mapping[str, float] = field(default_factory=dict)


# ---------------------------------------------------------------- schedules
def with_entry(user: User, entry: ScheduleEntry) -> User:
    """``user`` with ``entry`` in their schedule, replacing whatever the schedule
    had over ``[entry.start, entry.end]``: entries inside it go, entries across
    its ends are cut there (an entry spanning it is split in two).  The schedule
    stays sorted and non-overlapping.  O(entries).

    Raises :class:`StateError` for an entry that ends before it starts.
    """
    if entry.end < entry.start:
        raise StateError(
            f"schedule entry {entry.activity!r} for {user.id} ends at {format_time(entry.end)} "
            f"before it starts at {format_time(entry.start)}; give start <= end"
        )
    kept: list[ScheduleEntry] = []
    for e in user.schedule:
        if e.end <= entry.start or e.start >= entry.end:
            kept.append(e)
            continue
        if e.start < entry.start:
            kept.append(dataclasses.replace(e, end=entry.start))
        if e.end > entry.end:
            kept.append(dataclasses.replace(e, start=entry.end))
    if entry.end > entry.start:
        kept.append(entry)
    kept.sort(key=lambda e: (e.start, e.end))
    return dataclasses.replace(user, schedule=tuple(kept))


def _with_closure(info: RoomInfo, w: Window, reason: str) -> RoomInfo:
    """``info`` with the room unavailable over ``w``, replacing what it listed there."""
    kept: list[tuple[Window, str]] = []
    for old, why in info.unavailable:
        if old.end <= w.start or old.start >= w.end:
            kept.append((old, why))
            continue
        if old.start < w.start:
            kept.append((Window(old.start, w.start), why))
        if old.end > w.end:
            kept.append((Window(w.end, old.end), why))
    kept.append((w, reason))
    kept.sort(key=lambda x: (x[0].start, x[0].end))
    return dataclasses.replace(info, unavailable=tuple(kept))


# ---------------------------------------------------------------- robots
def busy_kind(busy_with: str) -> str:
    """The kind of activity ``busy_with`` names (its first word), or ``""``."""
    words = busy_with.split()
    return words[0] if words else ""


def free_battery(robot: Robot, now: RobotNow, time: float) -> float:
    """The battery ``robot`` will have when its activity under way ends (now, if none)."""
    if now.busy_until is None or now.busy_until <= time:
        return now.battery
    kind = busy_kind(now.busy_with)
    rate = robot.consumption.get(kind, 0.0) if kind in CONSUMPTION_KEYS else 0.0
    return now.battery - rate * (now.busy_until - time)


def out_robots(scenario: Scenario, state: DayState) -> dict[str, str]:
    """Robot id -> why it is out of the rest of the day: not alive, or stranded
    (it cannot reach a charger with its battery).  ``scenario`` should already
    be without the blocked corridors (:func:`scenario_as_of` does that)."""
    out: dict[str, str] = {}
    for r in scenario.robots:
        now = state.robots[r.id]
        if not now.alive:
            out[r.id] = f"robot {r.id} is out for the day"
            continue
        battery = free_battery(r, now, state.time)
        need = r.battery_min + scenario.charger_reserve(r, now.location)
        if math.isinf(need):
            out[r.id] = f"robot {r.id} at {now.location}: no open corridor leads to a charger"
        elif battery < need - EPS:
            out[r.id] = (
                f"robot {r.id} at {now.location} has {battery:.3g} V, needs {need:.3g} V "
                "to reach a charger: stranded"
            )
    return out


def _robot_as_of(r: Robot, now: RobotNow, time: float) -> Robot:
    battery = min(r.battery_max, max(r.battery_min, free_battery(r, now, time)))
    return dataclasses.replace(r, location=now.location, battery=battery)


# ---------------------------------------------------------------- checking
def check_state(scenario: Scenario, state: DayState) -> None:
    """Raise :class:`StateError` naming the first part of ``state`` that does not
    fit ``scenario`` (unknown ids, a time outside the horizon, a robot missing)."""
    h = scenario.horizon
    if not h.start - EPS <= state.time < h.end:
        raise StateError(
            f"state time {format_time(state.time)} is outside the horizon "
            f"{format_time(h.start)}-{format_time(h.end)}; replan inside the day"
        )
    robots = {r.id for r in scenario.robots}
    for r in scenario.robots:
        if r.id not in state.robots:
            raise StateError(
                f"state.robots has no entry for robot {r.id}; give every robot's RobotNow"
            )
    for rid, now in state.robots.items():
        _known(rid, robots, "state.robots", "robot")
        _known(now.location, set(scenario.locations), f"state.robots[{rid!r}].location", "location")
    users = {u.id for u in scenario.users}
    for i, (uid, *_rest) in enumerate(state.busy_users):
        _known(uid, users, f"state.busy_users[{i}]", "user")
    for i, (uid, *_rest) in enumerate(state.absent):
        _known(uid, users, f"state.absent[{i}]", "user")
    for i, (loc, *_rest) in enumerate(state.rooms_busy):
        _known(loc, set(scenario.locations), f"state.rooms_busy[{i}]", "location")
    for i, (sid, *_rest) in enumerate(state.stations_busy):
        _known(sid, {st.id for st in scenario.stations}, f"state.stations_busy[{i}]", "station")
    corridors = {frozenset((a, b)) for a, b, _m in scenario.distances}
    for i, (a, b) in enumerate(state.blocked):
        if frozenset((a, b)) not in corridors:
            raise StateError(f"state.blocked[{i}]: no corridor between {a!r} and {b!r}")
    _check_requests(scenario, state, users)


def _check_requests(scenario: Scenario, state: DayState, users: set[str]) -> None:
    games = {g.id for g in scenario.bingo}
    for rid in state.closed:
        _known(rid, games | {t.id for t in scenario.telepresence}, "state.closed", "request")
    for gid, players in state.reminded.items():
        _known(gid, games, "state.reminded", "game")
        for uid in players:
            _known(uid, users, f"state.reminded[{gid!r}]", "user")
    for gid in state.fixed_games:
        _known(gid, games, "state.fixed_games", "game")


def _known(name: str, known: set[str], where: str, what: str) -> None:
    if name not in known:
        raise StateError(f"{where}: unknown {what} {name!r}; use one of the scenario's")


# ---------------------------------------------------------------- as of now
def scenario_as_of(scenario: Scenario, state: DayState) -> Scenario:
    """The day as of ``state.time``, as plain scenario data.

    The horizon starts at ``state.time`` (its end stays); corridors found blocked
    are taken out; robots stand where they are with the battery they will have
    when free (:func:`free_battery`), and out robots (:func:`out_robots`) are
    left out; closed requests are gone; residents held by an activity under way
    or not found get non-interruptible entries (:func:`with_entry`); a game under
    way makes its room unavailable; a fixed game's only window is its planned
    span.  Not re-validated.  O(robots + users x entries + requests).
    """
    check_state(scenario, state)
    s = scenario
    for a, b in state.blocked:
        s = s.without_corridor(a, b)
    out = out_robots(s, state)
    robots = tuple(
        _robot_as_of(r, state.robots[r.id], state.time) for r in s.robots if r.id not in out
    )
    return dataclasses.replace(
        s,
        horizon=Window(snap(state.time), s.horizon.end),
        robots=robots,
        users=_users_as_of(s, state),
        rooms=_rooms_as_of(s, state),
        telepresence=tuple(t for t in s.telepresence if t.id not in state.closed),
        bingo=tuple(
            _game_as_of(g, state.fixed_games.get(g.id)) for g in s.bingo if g.id not in state.closed
        ),
    )


def _clipped(state: DayState, end_of_day: float, start: float, end: float) -> Window | None:
    a, b = max(snap(start), snap(state.time)), min(snap(end), end_of_day)
    return Window(a, b) if b > a + EPS else None


def _users_as_of(s: Scenario, state: DayState) -> tuple[User, ...]:
    entries: dict[str, list[ScheduleEntry]] = {}
    held = [(uid, a, b, what) for uid, a, b, what in state.busy_users]
    held += [(uid, a, b, "not found") for uid, a, b in state.absent]
    for uid, a, b, what in held:
        w = _clipped(state, s.horizon.end, a, b)
        if w is not None:
            entries.setdefault(uid, []).append(ScheduleEntry(w.start, w.end, what, None, False))
    users = []
    for u in s.users:
        for entry in entries.get(u.id, ()):
            u = with_entry(u, entry)
        users.append(u)
    return tuple(users)


def _rooms_as_of(s: Scenario, state: DayState) -> tuple[RoomInfo, ...]:
    rooms = {r.id: r for r in s.rooms}
    for loc, a, b, what in state.rooms_busy:
        w = _clipped(state, s.horizon.end, a, b)
        if w is not None:
            rooms[loc] = _with_closure(rooms.get(loc, RoomInfo(loc, ())), w, what)
    return tuple(rooms.values())


def _game_as_of(game: Bingo, start: float | None) -> Bingo:
    if start is None:
        return game
    start = snap(start)
    return dataclasses.replace(game, windows=(Window(start, start + game.duration),))


# ---------------------------------------------------------------- from a plan
def planned_state(scenario: Scenario, plan: Mapping[str, Any], time: float) -> DayState:
    """The state ``plan`` (formats.md plan JSON) leaves at ``time`` had it run
    exactly as planned: what ended by then is done, what runs then is under way
    (a move or a non-interruptible activity keeps its robot busy to its end, a
    recharge is simply stopped), robots where and with the battery the plan
    gives.  An activity starting at ``time`` has not started.  O(activities).
    """
    acts = sorted(plan.get("activities", ()), key=lambda a: (a["start"], a["end"]))
    started = [a for a in acts if a["start"] < time - EPS]
    running = [a for a in started if a["end"] > time + EPS]
    robots = {
        r.id: _robot_at(r, [a for a in started if a["robot"] == r.id], time)
        for r in scenario.robots
    }
    closed: dict[str, str] = {}
    reminded: dict[str, dict[str, float]] = {}
    for a in started:
        subject = a.get("session") or (a.get("game") if a["kind"] == "bingo" else None)
        if subject is not None:
            closed[subject] = UNDER_WAY if a in running else DONE
        if a["kind"] == "remind":
            reminded.setdefault(a["game"], {})[a["user"]] = a["end"]
    games = {g["id"]: g for g in plan.get("games", ())}
    return DayState(
        time=time,
        robots=robots,
        closed=closed,
        reminded=reminded,
        busy_users=tuple(_held_users(running, games, time)),
        rooms_busy=tuple(
            (a["location"], time, a["end"], f"bingo {a['game']}")
            for a in running
            if a["kind"] == "bingo"
        ),
        fixed_games={
            gid: games[gid]["start"] for gid in reminded if gid not in closed and gid in games
        },
    )


def _robot_at(robot: Robot, started: Sequence[Mapping[str, Any]], time: float) -> RobotNow:
    """Where ``robot`` is at ``time`` after the activities it ``started`` before."""
    if not started:
        return RobotNow(robot.location, robot.battery)
    last = started[-1]
    where = last["to"] if last["kind"] == "move" else last["location"]
    if last["end"] <= time + EPS:
        return RobotNow(where, last["battery_after"])
    share = (time - last["start"]) / (last["end"] - last["start"])
    before, after = last["battery_before"], last["battery_after"]
    if last["kind"] == "recharge":
        gained = before + (time - last["start"]) * robot.recharge_rate
        return RobotNow(where, min(robot.battery_max, gained))
    battery = before + share * (after - before)
    what = " ".join(
        str(last[k]) for k in ("kind", "session", "user", "game") if last.get(k) is not None
    )
    return RobotNow(where, battery, busy_until=last["end"], busy_with=what)


def _held_users(
    running: Sequence[Mapping[str, Any]], games: Mapping[str, Mapping[str, Any]], time: float
) -> list[tuple[str, float, float, str]]:
    held = []
    for a in running:
        if a["kind"] in ("telepresence", "remind"):
            held.append((a["user"], time, a["end"], f"{a['kind']} {a.get('session') or a['game']}"))
        elif a["kind"] == "bingo":
            players = games.get(a["game"], {}).get("participants", ())
            held += [(uid, time, a["end"], f"bingo {a['game']}") for uid in players]
    return held
