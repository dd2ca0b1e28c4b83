"""Plans as PDDL plan text, ``t: (action args) [d]``, times in the export's unit.

:func:`plan_steps` writes one of our plans (the plan JSON of formats.md) in an
encoding's actions: a game becomes ``bingo`` plus one ``attend`` per player (easy: its
``play-`` action); a recharge that goes on after the battery is full becomes a
``recharge`` until full and ``wait-docked`` for the rest; a game with a
``reminder_lead`` adds each player's ``reminder-lead`` and ``reminder-gap``.
:func:`parse_pddl_plan` reads such text back (from us or from a peer).
"""

from __future__ import annotations

import itertools
import re
from collections import defaultdict
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ...scenario import Scenario
from .day import Day
from .domain_text import play_action
from .text import header, num

_TOL = 1e-9


class PddlPlanError(ValueError):
    """A plan that cannot be written in the chosen encoding; the message names the
    activity and what does not fit."""


@dataclass(frozen=True)
class PlanStep:
    """One line of a PDDL plan: an action started at ``time`` for ``duration``."""

    time: float
    action: str
    args: tuple[str, ...]
    duration: float

    def text(self) -> str:
        args = " ".join((self.action, *self.args))
        return f"{num(self.time)}: ({args}) [{num(self.duration)}]"


# --------------------------------------------------------------------------- battery


def _rate(scenario: Scenario, robot: str, kind: str) -> float:
    return scenario.robot(robot).consumption.get(kind, 0.0)


def _spec_minutes(scenario: Scenario, act: Mapping[str, Any]) -> float:
    """How long the export lets an activity last (its request's duration)."""
    if act["kind"] == "telepresence":
        return scenario.session(act["session"]).duration
    game = scenario.game(act["game"])
    return game.reminder_duration if act["kind"] == "remind" else game.duration


def battery_levels(
    scenario: Scenario, activities: Sequence[Mapping[str, Any]], *, spec: bool = False
) -> list[tuple[float, float]]:
    """The battery before and after each activity (in the order given), replayed per
    robot in start order as formats.md says: a move costs distance / speed x its rate,
    any other activity its duration x its rate, a recharge adds duration x rate up to
    the maximum.  With ``spec``, a call, a reminder or a game costs its request's
    duration (what the export charges) rather than its length in the plan.  O(A log A)."""
    out: list[tuple[float, float]] = [(0.0, 0.0)] * len(activities)
    per_robot: dict[str, list[int]] = defaultdict(list)
    for i, act in enumerate(activities):
        per_robot[act["robot"]].append(i)
    for rid, indices in per_robot.items():
        robot = scenario.robot(rid)
        level = robot.battery
        for i in sorted(indices, key=lambda k: (activities[k]["start"], activities[k]["end"], k)):
            act, before = activities[i], level
            minutes = act["end"] - act["start"]
            if act["kind"] == "move":
                meters = scenario.travel_distance(act["from"], act["to"])
                level -= meters / robot.speed * robot.consumption["move"]
            elif act["kind"] == "recharge":
                level = max(level, min(robot.battery_max, level + minutes * robot.recharge_rate))
            else:
                length = _spec_minutes(scenario, act) if spec else minutes
                level -= length * _rate(scenario, rid, act["kind"])
            out[i] = (before, level)
    return out


# --------------------------------------------------------------------------- writing


def _time(day: Day, minutes: float) -> float:
    """PDDL time of a plan time (whole seconds in the integer encoding)."""
    t = (minutes - day.scenario.horizon.start) / day.unit
    return float(round(t)) if day.integer else t


def _move(day: Day, act: Mapping[str, Any], start: float) -> list[PlanStep]:
    s, n = day.scenario, day.names
    robot = s.robot(act["robot"])
    minutes = s.travel_distance(act["from"], act["to"]) / robot.speed
    chargers = {st.location for st in s.stations}
    name = "move-to-charger" if act["to"] in chargers else "move"
    args = (n("robot", robot.id), n("location", act["from"]), n("location", act["to"]))
    return [PlanStep(start, name, args, day.length(minutes))]


def _interaction(day: Day, act: Mapping[str, Any], start: float) -> list[PlanStep]:
    s, n = day.scenario, day.names
    r, loc = n("robot", act["robot"]), n("location", act["location"])
    if act["kind"] == "telepresence":
        session = s.session(act["session"])
        args = (r, n("session", session.id), n("user", session.user), loc)
        return [PlanStep(start, "telepresence", args, day.length(session.duration))]
    game = s.game(act["game"])
    args = (r, n("user", act["user"]), n("game", game.id), loc)
    return [PlanStep(start, "remind", args, day.length(game.reminder_duration))]


def _recharge(
    day: Day, act: Mapping[str, Any], start: float, level: float, index: int
) -> list[PlanStep]:
    s, n = day.scenario, day.names
    robot = s.robot(act["robot"])
    args = (n("robot", robot.id), n("station", act["station"]), n("location", act["location"]))
    length = _time(day, act["end"]) - start
    if day.integer:
        chunk = day.length(day.chunk)
        k = round(length / chunk)
        if k < 1 or abs(k * chunk - length) > 1:
            raise PddlPlanError(
                f"activity {act.get('id', index)}: recharge of {length / 60:g} min is not a whole "
                f"number of the easy encoding's {day.chunk:g}-min recharges"
            )
        return [PlanStep(start + i * chunk, "recharge", args, chunk) for i in range(k)]
    fill = max(0.0, (robot.battery_max - level) / robot.recharge_rate)
    if length <= fill + _TOL:
        return [PlanStep(start, "recharge", args, length)]
    steps = [PlanStep(start, "recharge", args, fill)] if fill > _TOL else []
    return steps + [PlanStep(start + fill, "wait-docked", args, length - fill)]


def _game(
    day: Day, act: Mapping[str, Any], start: float, played: Mapping[str, Any]
) -> list[PlanStep]:
    s, n = day.scenario, day.names
    game = s.game(act["game"])
    g, length = n("game", game.id), day.length(game.duration)
    players = list(played.get(game.id, {}).get("participants", []))
    if day.integer:
        fixed = day.players.get(game.id, ())
        if sorted(players) != sorted(fixed):
            raise PddlPlanError(
                f"game {game.id}: the plan's players {', '.join(players) or '(none)'} are not the "
                f"easy encoding's fixed players {', '.join(fixed) or '(none)'}"
            )
        return [PlanStep(start, play_action(g), (n("robot", act["robot"]),), length)]
    steps = [
        PlanStep(
            start, "bingo", (n("robot", act["robot"]), g, n("location", game.location)), length
        )
    ]
    return steps + [PlanStep(start, "attend", (n("user", u), g), length) for u in players]


def _leads(day: Day, plan: Mapping[str, Any], steps: Sequence[PlanStep]) -> list[PlanStep]:
    """Each player's ``reminder-lead`` (from their reminder to the game's end) and
    ``reminder-gap`` (right after the reminder) for games with a ``reminder_lead``."""
    n, out = day.names, []
    reminders = {(st.args[1], st.args[2]): st for st in steps if st.action == "remind"}
    for entry in plan.get("games") or []:
        if entry["id"] not in day.leads:
            continue
        g = n("game", entry["id"])
        low = day.length(day.leads[entry["id"]][0])
        game = next(st for st in steps if st.action in ("bingo", play_action(g)) and g in st.args)
        for uid in entry.get("participants", []):
            remind = reminders.get((n("user", uid), g))
            if remind is None:
                raise PddlPlanError(f"game {entry['id']}: player {uid} is never reminded")
            end = game.time + game.duration
            out.append(
                PlanStep(remind.time, "reminder-lead", (n("user", uid), g), end - remind.time)
            )
            if low > 0:
                out.append(
                    PlanStep(
                        remind.time + remind.duration, "reminder-gap", (n("user", uid), g), low
                    )
                )
    return out


def _resources(day: Day, step: PlanStep) -> list[str]:
    """The unary resources a step holds (robot, resident, station, room)."""
    held = [step.args[0]] if step.action != "attend" else []
    if step.action == "telepresence":
        held.append(step.args[2])
    elif step.action in ("remind", "recharge"):
        held.append(step.args[1])
    elif step.action.startswith("play-"):
        game = day.names.ident("game", step.action[len("play-") :])
        held += [day.names("user", u) for u in day.players.get(game, ())]
        held.append(day.names("location", day.scenario.game(game).location))
    return held


def _check_apart(day: Day, steps: Sequence[PlanStep]) -> None:
    """Easy: the idle propositions want one resource's activities apart (PDDL 2.1's
    epsilon), so a plan whose activities touch does not fit."""
    uses: dict[str, list[PlanStep]] = defaultdict(list)
    for step in steps:
        for name in _resources(day, step):
            uses[name].append(step)
    for name, held in uses.items():
        held = sorted(held, key=lambda st: st.time)
        for a, b in itertools.pairwise(held):
            if b.time < a.time + a.duration + 0.5:
                raise PddlPlanError(
                    f"{b.text()} starts as {a.text()} ends; the easy encoding wants the "
                    f"activities of {name} apart (PDDL 2.1's epsilon)"
                )


def plan_steps(day: Day, plan: Mapping[str, Any]) -> list[PlanStep]:
    """Our ``plan`` (plan JSON) as PDDL plan steps of ``day``'s encoding, in time order.

    Raises :class:`PddlPlanError` when the plan does not fit the encoding (easy: other
    players than the fixed ones, a recharge that is not whole chunks, activities of one
    robot, resident or station that touch)."""
    acts = list(plan.get("activities") or [])
    played = {g["id"]: g for g in plan.get("games") or []}
    levels = battery_levels(day.scenario, acts, spec=True)
    steps: list[PlanStep] = []
    for i, act in enumerate(acts):
        start = _time(day, act["start"])
        kind = act["kind"]
        if kind == "move":
            steps += _move(day, act, start)
        elif kind in ("telepresence", "remind"):
            steps += _interaction(day, act, start)
        elif kind == "bingo":
            steps += _game(day, act, start, played)
        elif kind == "recharge":
            steps += _recharge(day, act, start, levels[i][0], i)
        else:
            raise PddlPlanError(f"activity {act.get('id', i)}: unknown kind {kind!r}")
    steps += _leads(day, plan, steps)
    if day.integer:
        _check_apart(day, [st for st in steps if not st.action.startswith("reminder-")])
    return sorted(steps, key=lambda st: (st.time, st.action, st.args))


def pddl_plan_text(day: Day, plan: Mapping[str, Any]) -> str:
    """The text of ``plan.pddl`` for our ``plan``."""
    body = "\n".join(step.text() for step in plan_steps(day, plan))
    return header("plan.pddl", day) + body + "\n"


# --------------------------------------------------------------------------- reading

_STEP = re.compile(
    r"^\s*(?P<time>\d+(?:\.\d*)?)\s*:\s*\(\s*(?P<body>[^()]*?)\s*\)\s*"
    r"(?:\[\s*(?:D:)?(?P<dur>\d+(?:\.\d*)?)[^\]]*\])?"
)


def parse_pddl_plan(text: str) -> list[PlanStep]:
    """The steps of a PDDL plan (``t: (action args) [d]`` per line; ``;`` starts a comment).

    Raises ``ValueError`` naming the first line that is not a step."""
    steps = []
    for number, line in enumerate(text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith(";"):  # LPG writes "[D:2.00; C:1.00]": not a comment
            continue
        m = _STEP.match(line)
        if m is None:
            raise ValueError(f"plan line {number} is not 't: (action args) [d]': {line!r}")
        action, *args = m["body"].lower().split()
        duration = float(m["dur"]) if m["dur"] is not None else 0.0
        steps.append(PlanStep(float(m["time"]), action, tuple(args), duration))
    return steps
