"""A peer's PDDL plan read back into the plan JSON of formats.md.

Robot actions become activities (times converted back to minutes since midnight,
battery levels replayed as formats.md says); ``bingo`` with its ``attend`` steps (easy:
a ``play-`` action and its fixed players) becomes a game; ``wait-docked``,
``reminder-lead`` and ``reminder-gap`` carry no activity.  Requests the plan does not
serve are listed in ``unscheduled``.  The caller validates the result.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Mapping, Sequence
from typing import Any

from ..outputs.pddl import Day, PlanStep, battery_levels

#: Actions that constrain the plan but are not activities of a robot.
SILENT = ("wait-docked", "reminder-lead", "reminder-gap", "attend")

#: Robot actions: the activity kind and the fields their arguments fill.
_FIELDS: dict[str, tuple[str, tuple[tuple[str, str], ...]]] = {
    "move": ("move", (("robot", "robot"), ("from", "location"), ("to", "location"))),
    "move-to-charger": ("move", (("robot", "robot"), ("from", "location"), ("to", "location"))),
    "telepresence": (
        "telepresence",
        (("robot", "robot"), ("session", "session"), ("user", "user"), ("location", "location")),
    ),
    "remind": (
        "remind",
        (("robot", "robot"), ("user", "user"), ("game", "game"), ("location", "location")),
    ),
    "bingo": ("bingo", (("robot", "robot"), ("game", "game"), ("location", "location"))),
    "recharge": (
        "recharge",
        (("robot", "robot"), ("station", "station"), ("location", "location")),
    ),
}


class ReadbackError(ValueError):
    """A peer's plan that names an action or an object this export does not have."""


def _activity(day: Day, step: PlanStep) -> dict[str, Any] | None:
    """The activity of one step (``None`` for the steps that are not activities)."""
    n = day.names
    if step.action in SILENT:
        return None
    act: dict[str, Any]
    if step.action.startswith("play-"):
        game = n.ident("game", step.action[len("play-") :])
        location = day.scenario.game(game).location
        act = {"kind": "bingo", "robot": n.ident("robot", step.args[0]), "game": game}
        act["location"] = location
    elif step.action in _FIELDS:
        kind, fields = _FIELDS[step.action]
        if len(step.args) != len(fields):
            raise ReadbackError(f"step {step.text()}: expected {len(fields)} arguments")
        act = {"kind": kind}
        act.update({key: n.ident(typ, arg) for (key, typ), arg in zip(fields, step.args)})
    else:
        raise ReadbackError(f"step {step.text()}: this export has no action {step.action!r}")
    act["start"] = day.clock(step.time)
    act["end"] = day.clock(step.time + step.duration)
    return act


def _players(day: Day, steps: Sequence[PlanStep]) -> dict[str, list[str]]:
    if day.integer:
        return {g: list(ps) for g, ps in day.players.items()}
    out: dict[str, list[str]] = defaultdict(list)
    for step in steps:
        if step.action == "attend":
            out[day.names.ident("game", step.args[1])].append(day.names.ident("user", step.args[0]))
    return out


def _unscheduled(day: Day, acts: Sequence[Mapping[str, Any]], who: str) -> list[dict[str, str]]:
    served = {a.get("session") for a in acts if a["kind"] == "telepresence"}
    served |= {a.get("game") for a in acts if a["kind"] == "bingo"}
    requests = [t.id for t in day.scenario.telepresence] + [g.id for g in day.scenario.bingo]
    return [
        {"request": r, "reason": f"{who}'s plan does not serve it"}
        for r in requests
        if r not in served
    ]


def plan_from_steps(
    day: Day, steps: Sequence[PlanStep], planner: Mapping[str, Any], who: str
) -> dict[str, Any]:
    """The plan JSON for a peer's ``steps`` in ``day``'s encoding; ``planner`` becomes the
    plan's ``planner`` entry and ``who`` names the peer in ``unscheduled`` reasons."""
    acts = [a for a in (_activity(day, st) for st in steps) if a is not None]
    acts.sort(key=lambda a: (a["start"], a["end"], a["robot"]))
    for (before, after), act in zip(battery_levels(day.scenario, acts), acts):
        act["earliest_start"] = act["latest_start"] = act["start"]
        act["battery_before"], act["battery_after"] = round(before, 6), round(after, 6)
    activities = [{"id": f"a{i}", **a} for i, a in enumerate(acts, 1)]
    players = _players(day, steps)
    games = [
        {
            "id": a["game"],
            "start": a["start"],
            "end": a["end"],
            "facilitator": a["robot"],
            "location": a["location"],
            "participants": players.get(a["game"], []),
        }
        for a in activities
        if a["kind"] == "bingo"
    ]
    return {
        "scenario": day.scenario.name,
        "planner": dict(planner),
        "activities": activities,
        "games": games,
        "unscheduled": _unscheduled(day, activities, who),
    }
