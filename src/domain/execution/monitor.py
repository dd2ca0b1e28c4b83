"""Monitoring: what must hold before an activity is sent, after it ends, and ahead.

Three checks the executive runs against the system world state
(:class:`~domain.execution.world.WorldState`), each returning ``""`` when all is
well and otherwise a sentence for the log and the replan's trigger:

* :func:`precondition` — before sending an activity: the robot is alive and
  where the activity starts, the station of a recharge is idle, the resident
  of a session or a reminder is believed to be where the plan expects and free
  to be disturbed;
* :func:`effect` — after a robot reports success: a move left the robot at its
  target;
* :func:`battery_shortfall` — trouble before it happens: the robot's measured
  battery, carried through the rest of its plan up to its next recharge, would
  fall below what the day requires (``battery_min`` plus the move to the
  nearest charger, after every activity but a recharge).

Complexity: O(1) for the first two, O(activities of the robot) for the last.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from domain.scenario import Scenario

from .units import EPS, clock_text
from .world import WorldState

#: A shortfall smaller than this (volts) is rounding, not trouble.
BATTERY_TOLERANCE = 1e-6


def precondition(world: WorldState, act: Mapping[str, Any], now: int) -> str:
    """Why ``act`` cannot be sent at ``now`` ("" if it can)."""
    robot = act["robot"]
    if not world.alive(robot):
        return f"robot {robot} is out of order"
    at = world.location(robot)
    if world.edge(robot) is not None:
        return f"robot {robot} is still on the corridor {'-'.join(world.edge(robot) or ())}"
    start = act["from"] if act["kind"] == "move" else act["location"]
    if at != start:
        return f"robot {robot} is at {at}, not at {start}"
    if act["kind"] == "recharge":
        holder = world.station_holder(act["station"])
        if holder not in (None, robot):
            return f"station {act['station']} is taken by robot {holder}"
    if act["kind"] in ("telepresence", "remind"):
        return _resident_ready(world, act["user"], act["location"], now)
    return ""


def _resident_ready(world: WorldState, user: str, location: str, now: int) -> str:
    where = world.whereabouts(user, now)
    if where.absent:
        return f"{user} was reported not found and is not expected back yet"
    if where.location != location:
        place = where.location or "off the floor"
        return f"{user} is expected in {place} at {clock_text(now)}, not in {location}"
    if not where.interactable:
        return f"{user} is busy ({where.activity}) at {clock_text(now)}"
    return ""


def effect(world: WorldState, act: Mapping[str, Any]) -> str:
    """Why ``act``'s reported success does not show in the world ("" if it does)."""
    if act["kind"] == "move":
        at = world.location(act["robot"])
        if at != act["to"] or world.edge(act["robot"]) is not None:
            return f"move {act['id']} ended with robot {act['robot']} at {at}, not {act['to']}"
    return ""


def battery_shortfall(
    scenario: Scenario,
    robot: str,
    measured: float,
    planned_now: float,
    ahead: Sequence[Mapping[str, Any]],
) -> str:
    """Whether the measured battery carries the robot through ``ahead`` (its next
    activities in plan order, up to and excluding its next recharge).

    The plan expected ``planned_now`` volts; every later planned level is shifted
    by ``measured - planned_now``.  Returns the first activity after which the
    shifted level would fall below ``battery_min`` + the reserve to reach a
    charger, as a sentence, or "".
    """
    delta = measured - planned_now
    if delta >= -BATTERY_TOLERANCE:
        return ""
    r = scenario.robot(robot)
    for act in ahead:
        if act["kind"] == "recharge":
            break
        if "battery_after" not in act:
            continue
        where = act["to"] if act["kind"] == "move" else act["location"]
        need = r.battery_min + scenario.charger_reserve(r, where)
        level = act["battery_after"] + delta
        if level < need - BATTERY_TOLERANCE - EPS:
            return (
                f"robot {robot} has {measured:.2f} V, {-delta:.2f} V less than planned: "
                f"after {act['kind']} {act['id']} it would have {level:.2f} V, "
                f"below the {need:.2f} V it needs to reach a charger"
            )
    return ""
