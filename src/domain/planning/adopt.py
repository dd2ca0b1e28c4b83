"""Adopting a plan given as JSON: rebuilding its engine solution.

``timelines simulate --plan PLAN.json`` executes a plan written earlier; the
dispatcher needs the plan's STN, which the JSON does not carry.  :func:`adopt`
rebuilds it by solving the scenario's problem again with every placement the
plan made pinned: each request on the plan's robot at the plan's start, each
game with the plan's players, each reminder by the plan's robot, each recharge
as a required token where the plan has it; requests the plan left out are left
out, with the plan's reason.  It then checks that the solution reads back to
the same activities.

Pinned how: first to the plan's own dispatch window (from the planned start to
the plan's latest start), so the dispatcher keeps all the plan's flexibility;
if that reads back differently (the engine ordered something else first), to
that window capped at the robot's next planned activity (which keeps each
robot's order); failing that, to the planned start exactly.  This only has to work for plans our planner made (their
times are the earliest consistent ones of such a problem); a hand-made plan
may well not be reproducible, and then the error names the first activity that
is not.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

from timelines import Goal, Option, Problem, Relate, Value, solve

from ..scenario import Scenario
from .defaults import DAY_RESOLVER_ORDER
from .model import INF, DayModel, build, down, up
from .names import robot_timeline, station_timeline
from .planner import DayPlan
from .readback import id_number, read_plan, subject
from .state import snap

TIMES = ("start", "end")


class AdoptError(ValueError):
    """A plan that cannot be reproduced; the message names the first activity."""


def adopt(
    scenario: Scenario,
    plan: Mapping[str, Any],
    *,
    time_limit: float = 10.0,
    tolerance: float = 0.0,
) -> DayPlan:
    """The :class:`DayPlan` (engine solution, hence STN, and token names) of
    ``plan``, a plan JSON our planner made for ``scenario``; activity ids are the
    plan's.  ``tolerance`` (minutes): how much later than planned an activity
    may be placed, for another planner's plan (its times need not be whole
    seconds, and it may start an activity the instant another ends where our
    model keeps them a second apart).  Raises :class:`AdoptError` naming the
    first activity that cannot be reproduced.  O(one solve of the day).
    """
    acts = sorted(plan.get("activities", ()), key=lambda a: (a["start"], a["end"]))
    error: AdoptError | None = None
    for how in ("windows", "capped", "exact"):
        model = _pinned(build(scenario), acts, plan, how, tolerance)
        result = solve(model.problem, time_limit=time_limit, resolver_order=DAY_RESOLVER_ORDER)
        info = {"engine": "timelines", "status": result.status.value, "adopted": True}
        info.update(result.stats.as_dict())
        got, tokens = read_plan(model, result, info, plan)
        error = _difference(acts, got["activities"], result.explanation, tolerance)
        if error is None:
            last = max([0, *(id_number(a["id"]) for a in acts)])
            return DayPlan(model, result, got, tokens, last)
    assert error is not None
    raise error


def _difference(
    want: Sequence[Mapping[str, Any]],
    got: Sequence[Mapping[str, Any]],
    why: str,
    tolerance: float = 0.0,
) -> AdoptError | None:
    """Why ``got`` is not ``want`` (by id), or None when they are the same (each
    time no earlier, and at most ``tolerance`` minutes later)."""
    by_id = {a["id"]: a for a in got}
    if not by_id and want:  # no plan at all: name the activity the engine's reason names
        named = [a for a in want if _goal_of(a) and _goal_of(a) in why]
        a = (named or list(want))[0]
        return AdoptError(f"activity {_name(a)} cannot be reproduced: {why or 'no plan'}")
    for a in want:
        b = by_id.pop(a["id"], None)
        if b is None:
            return AdoptError(f"activity {_name(a)} cannot be reproduced ({why or 'not placed'})")
        if subject(a) != subject(b) or not _same_times(a, b, tolerance):
            return AdoptError(
                f"activity {_name(a)} cannot be reproduced: re-solving gives {_name(b)}"
            )
    for b in by_id.values():
        return AdoptError(f"re-solving the plan adds activity {_name(b)}, which it does not have")
    return None


def _same_times(a: Mapping[str, Any], b: Mapping[str, Any], tolerance: float) -> bool:
    """Whether ``b`` keeps ``a``'s times: exactly, or for another planner's plan
    (``tolerance`` > 0) no earlier and at most ``tolerance`` later; a move of
    such a plan may be anywhere (the engine puts the moves between the
    activities it keeps: when a robot leaves is the dispatcher's business)."""
    if tolerance > 0 and a["kind"] == "move":
        return True
    return all(-1e-5 <= b[k] - a[k] <= tolerance + 1e-5 for k in TIMES)


def _goal_of(a: Mapping[str, Any]) -> str:
    """The name of the goal an activity serves ("" for a move)."""
    if a["kind"] == "remind":
        return f"{a['game']}:remind:{a['user']}"
    if a["kind"] == "recharge":
        return f"adopt:{a['id']}"
    return str(a.get("session") or a.get("game") or "")


def _name(a: Mapping[str, Any]) -> str:
    what = (
        a.get("session") or a.get("game") or a.get("station") or f"{a.get('from')}->{a.get('to')}"
    )
    who = f" for {a['user']}" if a.get("user") else ""
    return f"{a['id']} ({a['kind']} {what}{who} by {a['robot']} at {a['start']:g}-{a['end']:g})"


# ---------------------------------------------------------------- pinning
def _windows(
    acts: Sequence[Mapping[str, Any]], how: str, tolerance: float = 0.0
) -> dict[str, tuple[int, int]]:
    """Activity id -> the window (seconds) its token must lie in: from its planned
    start to its latest start (``"windows"``, the plan's own dispatch window),
    also no later than the robot's next planned activity (``"capped"``, which
    keeps the order), or exactly its planned start (``"exact"``); the latest
    start moved ``tolerance`` minutes later."""
    out: dict[str, tuple[int, int]] = {}
    for robot in dict.fromkeys(a["robot"] for a in acts):
        mine = [a for a in acts if a["robot"] == robot and a["kind"] != "move"]
        for i, a in enumerate(mine):
            lo, length = up(snap(a["start"])), up(snap(a["end"]) - snap(a["start"]))
            hi = lo
            if how != "exact":
                latest = snap(a.get("latest_start", a["start"]))
                if how == "capped" and i + 1 < len(mine):
                    latest = min(latest, snap(mine[i + 1]["start"]))
                hi = max(lo, down(latest))
            out[a["id"]] = (lo, hi + up(tolerance) + length)
    return out


def _pinned(
    model: DayModel,
    acts: Sequence[Mapping[str, Any]],
    plan: Mapping[str, Any],
    how: str,
    tolerance: float = 0.0,
) -> DayModel:
    """``model`` with every goal restricted to the plan's placement (see :func:`_windows`)."""
    wins = _windows(acts, how, tolerance)
    by_goal: dict[str, Mapping[str, Any]] = {}
    for a in acts:
        if a["kind"] == "telepresence":
            by_goal[a["session"]] = a
        elif a["kind"] == "bingo":
            by_goal[a["game"]] = a
        elif a["kind"] == "remind":
            by_goal[f"{a['game']}:remind:{a['user']}"] = a
    players = {g["id"]: list(g.get("participants", ())) for g in plan.get("games", ())}
    old = model.problem
    new = copy_without_goals(old)
    for goal in old.goals:
        placed = by_goal.get(goal.name)
        if placed is not None:
            new.goal(_restrict(goal, placed, wins, by_goal, players))
        elif goal.name.startswith("dock:"):
            new.goal(goal)
        else:
            model.unservable[goal.name] = _reason(plan, goal.name)
    for a in acts:
        if a["kind"] == "recharge":
            new.goal(_recharge_goal(a, wins[a["id"]]))
    return dataclasses.replace(model, problem=new)


def _reason(plan: Mapping[str, Any], rid: str) -> str:
    for u in plan.get("unscheduled", ()):
        if u.get("request") == rid:
            return str(u.get("reason", "not in the plan"))
    return "not in the plan"


def copy_without_goals(p: Problem) -> Problem:
    """A problem with ``p``'s timelines, facts and cost, and no goals."""
    q = Problem(p.horizon, cost=p.cost)
    for name, spec in p.timelines.items():
        if spec.transitions is not None or spec.reservoir is not None:
            q.state_variable(
                name,
                initial_state=spec.initial_state,
                transitions=spec.transitions,
                reservoir=spec.reservoir,
            )
        else:
            q.resource(name, spec.capacity)
    for f in p.facts:
        q.fact(f.name, f.timeline, f.value, f.start, f.end, f.state)
    return q


def _restrict(
    goal: Goal,
    act: Mapping[str, Any],
    wins: Mapping[str, tuple[int, int]],
    by_goal: Mapping[str, Mapping[str, Any]],
    players: Mapping[str, Sequence[str]],
) -> Goal:
    """``goal`` with only the options that put it where ``act`` is, in its window."""
    lo, hi = wins[act["id"]]
    timeline = robot_timeline(act["robot"])
    kept = []
    for opt in goal.options:
        w = opt.window if opt.window is not None else (-INF, INF)
        if timeline not in opt.timelines or w[0] > lo or w[1] < lo + opt.duration[0]:
            continue
        if act.get("location") is not None and opt.state != act["location"]:
            continue
        window = (max(int(w[0]), lo), min(w[1], hi))
        choose = opt.choose
        if choose is not None:
            choose = _restrict_choice(choose, act, wins, by_goal, players)
        kept.append(dataclasses.replace(opt, timeline=timeline, window=window, choose=choose))
    if not kept:
        raise AdoptError(f"activity {_name(act)} matches no way of serving {goal.name}")
    return dataclasses.replace(goal, options=tuple(kept), optional=False)


def _restrict_choice(
    choose: Any,
    act: Mapping[str, Any],
    wins: Mapping[str, tuple[int, int]],
    by_goal: Mapping[str, Mapping[str, Any]],
    players: Mapping[str, Sequence[str]],
) -> Any:
    """The players' choice down to the plan's players, each reminded as planned."""
    bundles = dict(choose.candidates)
    taken = []
    for uid in players.get(act["game"], ()):
        if uid not in bundles:
            raise AdoptError(f"game {act['game']}: player {uid} cannot play it")
        goals = []
        for g in bundles[uid]:
            remind = by_goal.get(g.name)
            goals.append(g if remind is None else _restrict(g, remind, wins, by_goal, players))
        taken.append((uid, tuple(goals)))
    return dataclasses.replace(choose, candidates=tuple(taken), min=len(taken), max=len(taken))


def _recharge_goal(act: Mapping[str, Any], window: tuple[int, int]) -> Goal:
    """A required recharge where the plan has one, holding its station."""
    length = up(snap(act["end"]) - snap(act["start"]))
    return recharge_goal(f"adopt:{act['id']}", act, length, window)


def recharge_goal(
    name: str, act: Mapping[str, Any], length: int, window: tuple[int, float]
) -> Goal:
    """A required goal: robot ``act["robot"]`` recharges at ``act``'s station for
    ``length`` seconds inside ``window``, holding the station meanwhile.  It is
    placed before any other required goal (priority -1): before anything
    consumes, so no refill of the engine's own comes first."""
    rid, station, loc = act["robot"], act["station"], act["location"]
    charging = Goal(
        f"{name}:charge",
        (
            Option(
                station_timeline(station),
                Value.of("charging", robot=rid),
                (0, INF),
                relations=(Relate("equals"),),
            ),
        ),
    )
    option = Option(
        robot_timeline(rid),
        Value.of("recharge", station=station, location=loc),
        (length, length),
        state=loc,
        window=window,
        subgoals=(charging,),
    )
    return Goal(name, (option,), priority=-1.0)
