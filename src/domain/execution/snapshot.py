"""The day as of now, for a replan: what the executive knows, as a planning state.

:func:`day_state` reads the system world state (where robots are, their
battery, who was found absent, which corridors are blocked, which reminders
were given) and the activities under way, and builds the
:class:`domain.planning.state.DayState` the planner starts from:

* a robot running a non-interruptible activity (telepresence, remind, bingo),
  or a move (it runs on to its target), is busy until that activity's expected
  end, at its end location, with the battery it will have then;
* the resident of a session or reminder under way, and the players and room of
  a game under way, are held until it ends;
* requests done, under way or cancelled need no more planning;
* a game whose players have been reminded keeps its start.

Complexity: O(robots + residents + games).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from domain.planning.planner import DayPlan
from domain.planning.state import DayState, RobotNow
from domain.scenario import Scenario

from .units import to_minutes
from .world import WorldState

#: Activities that run to completion once started: the non-interruptible ones,
#: and the interruptible ones the executive lets finish (a move runs on to its
#: target, a recharge keeps charging to its planned end; the new plan takes over
#: from there).
HELD = frozenset({"telepresence", "remind", "bingo", "move", "recharge"})


@dataclass
class Running:
    """An activity sent to a robot and not yet ended."""

    act: dict[str, Any]  # the plan activity, as sent
    token: str | None  # its dispatcher token; None once the plan it came from is replaced
    sent: int  # seconds
    battery_before: float  # measured when sent
    duration: int  # planned seconds
    games: list[dict[str, Any]] = field(default_factory=list)  # the plan's games when sent
    started: int | None = None

    @property
    def expected_end(self) -> int:
        return (self.started if self.started is not None else self.sent) + self.duration

    def battery_now(self, now: int, rates: Mapping[str, float]) -> float:
        """The battery at ``now`` (robots report it only when something changes):
        the level measured when it was sent, less what the activity has used since
        (at its rate; a move by the share of its planned cost)."""
        began = self.started if self.started is not None else self.sent
        elapsed = max(0, now - began)
        act = self.act
        if act["kind"] == "move":
            cost = act.get("battery_before", 0.0) - act.get("battery_after", 0.0)
            share = min(1.0, elapsed / self.duration) if self.duration > 0 else 1.0
            return self.battery_before - cost * share
        return self.battery_before - rates.get(act["kind"], 0.0) * elapsed / 60


def day_state(
    now: int,
    scenario: Scenario,
    world: WorldState,
    running: Mapping[str, Running],
    closed: Mapping[str, str],
    day: DayPlan,
) -> DayState:
    """The planning state at ``now`` (seconds); see the module docstring."""
    t = to_minutes(now)
    held = {r: run for r, run in running.items() if run.act["kind"] in HELD}
    end = to_minutes(int(scenario.horizon.end * 60))
    return DayState(
        time=t,
        robots={
            r.id: _robot(r.id, now, world, held.get(r.id), r.recharge_rate) for r in scenario.robots
        },
        closed={**dict(closed), **_under_way(held)},
        reminded=_reminded(scenario, world, held, now),
        busy_users=_busy_users(held, now),
        absent=_absent(scenario, world, now, end),
        rooms_busy=tuple(
            (run.act["location"], t, to_minutes(max(run.expected_end, now)), run.act["game"])
            for run in held.values()
            if run.act["kind"] == "bingo"
        ),
        stations_busy=_charging(held, now) + _dead_docked(scenario, world, t, end),
        blocked=tuple(tuple(sorted(c)) for c in world.known_blocked()),  # type: ignore[misc]
        fixed_games=_fixed_games(scenario, world, closed, held, day),
    )


def _robot(
    rid: str, now: int, world: WorldState, run: Running | None, rate: float = 0.0
) -> RobotNow:
    f = world.robot(rid)
    if not f.alive:
        return RobotNow(f.location, f.battery, alive=False)
    if run is None:
        return RobotNow(f.location, f.battery)
    act = run.act
    where = act["to"] if act["kind"] == "move" else act["location"]
    until = to_minutes(max(run.expected_end, now))
    # the planner charges the rest of the activity at its rate from the battery now;
    # a recharge it does not know: give the level it will have at its end
    spec = world.scenario.robot(rid)
    level = run.battery_now(now, spec.consumption)
    if act["kind"] == "recharge":
        began = run.started if run.started is not None else run.sent
        minutes = max(0, max(run.expected_end, now) - began) / 60
        level = min(spec.battery_max, run.battery_before + minutes * rate)
    return RobotNow(where, level, busy_until=until, busy_with=f"{act['kind']} {act['id']}")


def _reminded(
    scenario: Scenario, world: WorldState, held: Mapping[str, Running], now: int
) -> dict[str, dict[str, float]]:
    """Reminders given, and those under way at their expected end."""
    out = {
        g.id: {u: to_minutes(t) for u, t in world.reminders(g.id).items()} for g in scenario.bingo
    }
    for run in held.values():
        if run.act["kind"] == "remind":
            end = to_minutes(max(run.expected_end, now))
            out.setdefault(run.act["game"], {})[run.act["user"]] = end
    return {g: r for g, r in out.items() if r}


def _under_way(held: Mapping[str, Running]) -> dict[str, str]:
    out = {}
    for run in held.values():
        act = run.act
        if act["kind"] == "telepresence":
            out[act["session"]] = "under way"
        elif act["kind"] == "bingo":
            out[act["game"]] = "under way"
    return out


def _busy_users(held: Mapping[str, Running], now: int) -> tuple[tuple[str, float, float, str], ...]:
    out = []
    for run in held.values():
        act, t = run.act, to_minutes(now)
        until = to_minutes(max(run.expected_end, now))
        if act["kind"] in ("telepresence", "remind"):
            out.append((act["user"], t, until, f"{act['kind']} {act['id']}"))
        elif act["kind"] == "bingo":
            game = next((g for g in run.games if g["id"] == act["game"]), None)
            for p in game["participants"] if game else ():
                out.append((p, t, until, f"bingo {act['game']}"))
    return tuple(out)


def _absent(
    scenario: Scenario, world: WorldState, now: int, end: float
) -> tuple[tuple[str, float, float], ...]:
    out = []
    for u in scenario.users:
        for a in world.absences(u.id):
            until = end if a.until is None else to_minutes(a.until)
            if until > to_minutes(now):
                out.append((u.id, to_minutes(max(a.since, now)), until))
    return tuple(out)


def _charging(held: Mapping[str, Running], now: int) -> tuple[tuple[str, float, float, str], ...]:
    """Stations held by a recharge under way, to its expected end."""
    return tuple(
        (run.act["station"], to_minutes(now), to_minutes(max(run.expected_end, now)), robot)
        for robot, run in held.items()
        if run.act["kind"] == "recharge"
    )


def _dead_docked(
    scenario: Scenario, world: WorldState, t: float, end: float
) -> tuple[tuple[str, float, float, str], ...]:
    out = []
    for r in scenario.robots:
        station = world.docked(r.id)
        if station is not None and not world.alive(r.id):
            out.append((station, t, end, f"robot {r.id} is out of order there"))
    return tuple(out)


def _fixed_games(
    scenario: Scenario,
    world: WorldState,
    closed: Mapping[str, str],
    held: Mapping[str, Running],
    day: DayPlan,
) -> dict[str, float]:
    """Games not yet played whose players have been reminded, and whose reminders
    must come a bounded time before the game (``reminder_lead``), keep their
    start.  Without a lead any time before counts, so such a game may move (its
    reminders still count)."""
    playing = {run.act["game"] for run in held.values() if run.act["kind"] == "bingo"}
    leads = {g.id for g in scenario.bingo if getattr(g, "reminder_lead", None) is not None}
    return {
        g["id"]: g["start"]
        for g in day.plan["games"]
        if g["id"] in leads
        and g["id"] not in closed
        and g["id"] not in playing
        and world.reminders(g["id"])
    }
