"""Planning again during the day, from the current state.

:func:`replan` builds the day as of now (:func:`domain.planning.model.build`
with a :class:`~domain.planning.state.DayState`) and *repairs* the previous
plan first: ``timelines.resolve`` replays the previous plan's decisions as
hints (translated to the new problem's options, whose windows have moved with
the horizon), with the fixed games pinned, so what still works is kept and
search is spent only where the change bites.  It plans *from scratch* only as
the fallback.

The repair-versus-scratch rule (cheap, and exact where it matters): a repair
that is solved and serves every open request it could is taken as it is (a
scratch solve cannot serve more).  Only when the repair is not solved, or
drops some request, is a scratch solve of the same problem run; its plan is
taken when the repair failed or when it serves strictly more requests.  So a
repair that keeps everything costs one solve, and the second solve is paid
only when something is lost (``Replanned.compared`` says when).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from timelines import Goal, Option, Problem, Result, Solution, resolve, solve

from ..scenario import Scenario
from .adopt import copy_without_goals, recharge_goal
from .defaults import DAY_FLAW_ORDER, DAY_RESOLVER_ORDER
from .gcpause import no_gc_pause
from .model import DayModel, build, down, up
from .planner import DayPlan, day_plan
from .state import DayState, snap

REPAIRED, REPLANNED = "repaired", "replanned"

PLANNER_DEFAULTS: dict[str, Any] = {
    "flaw_order": DAY_FLAW_ORDER,
    "resolver_order": DAY_RESOLVER_ORDER,
    "improve": True,
    "fallback": True,
}
"""Engine options of a replan (those of :func:`domain.planning.planner.plan_day`)."""


@dataclass
class Replanned:
    """The outcome of :func:`replan`.

    ``method`` is ``"repaired"`` (the previous plan re-solved) or ``"replanned"``
    (from scratch); ``changed`` lists the activity ids whose robot, start, end or
    kind changed, new ones and removed ones, relative to the previous plan's
    activities not started by ``state.time``; ``kept`` those that stayed as they
    were.  ``out``: robots left out of the rest of the day, and why.
    ``compared``: whether a scratch solve was run beside the repair.
    """

    plan: DayPlan
    method: str
    latency_s: float
    changed: list[str] = field(default_factory=list)
    kept: list[str] = field(default_factory=list)
    out: dict[str, str] = field(default_factory=dict)
    compared: bool = False


def replan(
    scenario: Scenario,
    state: DayState,
    previous: DayPlan | None,
    *,
    time_limit: float = 1.0,
    **planner_options: Any,
) -> Replanned:
    """Plan the rest of ``scenario``'s day from ``state``, repairing ``previous``.

    ``scenario`` is the day as the executive knows it (with the changes it has
    folded in: new or cancelled requests, schedule changes); ``state`` what has
    happened.  ``planner_options`` go to the engine (:data:`PLANNER_DEFAULTS`).
    The returned plan is for the scenario as of now
    (:func:`~domain.planning.state.scenario_as_of`); its ids are stable against
    ``previous``.  Raises :class:`~domain.planning.state.StateError` for a state
    that does not fit the scenario.
    """
    with no_gc_pause():
        return _replan(scenario, state, previous, time_limit, planner_options)


def _replan(
    scenario: Scenario,
    state: DayState,
    previous: DayPlan | None,
    time_limit: float,
    planner_options: Mapping[str, Any],
) -> Replanned:
    t0 = time.perf_counter()
    opts = {**PLANNER_DEFAULTS, **planner_options}
    model = build(scenario, state, players=_participants(previous))
    result, method, compared = None, REPLANNED, False
    if previous is not None and previous.result.solution is not None:
        result = _repair(model, previous, state, time_limit, opts)
        method = REPAIRED
    if result is None or not result.solved or _drops(result):
        compared = result is not None
        left = max(0.05, time_limit - (time.perf_counter() - t0))
        scratch = solve(model.problem, time_limit=left, **opts)
        if result is None or not result.solved or _served_more(scratch, result):
            result, method = scratch, REPLANNED
    info = {"engine": "timelines", "status": result.status.value, **result.stats.as_dict()}
    info["method"] = method
    if result.explanation:
        info["explanation"] = result.explanation
    plan = day_plan(model, result, info, previous)
    changed, kept = changes(previous.plan if previous else None, plan.plan, state.time)
    latency = time.perf_counter() - t0
    return Replanned(plan, method, latency, changed, kept, dict(model.out), compared)


def _repair(
    model: DayModel, previous: DayPlan, state: DayState, time_limit: float, opts: dict[str, Any]
) -> Result:
    """``timelines.resolve`` from the previous solution: its decisions as hints
    (translated to the new options), the fixed games that keep their previous
    start pinned."""
    old = previous.result.solution
    assert old is not None
    hints = translate_hints(previous.model.problem, old, model.problem)
    keep = []
    for gid, start in state.fixed_games.items():
        try:
            if int(old.token(gid).start) == up(start):
                keep.append(gid)
        except KeyError:
            continue  # the game was not in the previous plan
    problem = _with_recharges(model, previous, state)
    result = resolve(problem, old, keep=keep, hints=hints, time_limit=time_limit, **opts)
    if problem is model.problem or result.solved:
        return result
    return resolve(model.problem, old, keep=keep, hints=hints, time_limit=time_limit, **opts)


def _with_recharges(model: DayModel, previous: DayPlan, state: DayState) -> Problem:
    """``model``'s problem with the previous plan's recharges not started yet kept
    (each as long as it was, starting inside its previous dispatch window).  The engine inserts refills
    itself, so hints cannot replay them; kept as goals, they stay as they were
    and so does what follows them.  ``model.problem`` itself when there are none.
    """
    robots = {r.id for r in model.scenario.robots}
    h1 = model.problem.horizon[1]
    kept = [
        a
        for a in previous.plan.get("activities", ())
        if a["kind"] == "recharge" and a["robot"] in robots and a["start"] >= state.time - 1e-6
    ]
    if not kept:
        return model.problem
    problem = copy_without_goals(model.problem)
    for goal in model.problem.goals:
        problem.goal(goal)
    for a in kept:
        length = up(snap(a["end"]) - snap(a["start"]))
        latest = down(snap(a.get("latest_start", a["start"]))) + length
        window = (up(snap(a["start"])), min(h1, max(latest, up(snap(a["start"])) + length)))
        problem.goal(recharge_goal(f"keep:{a['id']}", a, length, window))
    return problem


def _drops(result: Result) -> bool:
    return result.solution is not None and bool(result.solution.drops)


def _served_more(a: Result, b: Result) -> bool:
    """``a`` is solved and drops fewer requests than ``b``."""
    if not a.solved or a.solution is None:
        return False
    return b.solution is None or len(a.solution.drops) < len(b.solution.drops)


def _participants(previous: DayPlan | None) -> dict[str, list[str]]:
    if previous is None:
        return {}
    return {g["id"]: list(g["participants"]) for g in previous.plan.get("games", ())}


# ---------------------------------------------------------------- hints
def goals_by_name(problem: Problem) -> dict[str, Goal]:
    """Every goal a problem may post (requests, subgoals, choice bundles), by name
    (the first met, for names several alternative subgoals share). O(goal tree)."""
    out: dict[str, Goal] = {}
    seen: set[int] = set()
    stack = list(problem.goals)
    while stack:
        goal = stack.pop()
        if id(goal) in seen:
            continue
        seen.add(id(goal))
        out.setdefault(goal.name, goal)
        for opt in goal.options:
            stack.extend(opt.subgoals)
            if opt.choose is not None:
                for _label, bundle in opt.choose.candidates:
                    stack.extend(bundle)
    return out


def translate_hints(old: Problem, solution: Solution, new: Problem) -> dict[str, Any]:
    """The decisions of ``solution`` (a plan of ``old``) as hints for ``new``.

    A decision names its option by index; the new problem's options differ (the
    horizon moved, residents' free time changed), so each is mapped to the new
    option on the same timeline with the same value whose window holds the
    token's final start, else the nearest such window; the hinted start is the
    final one too (a decision records the start when it was made, before later
    placements pushed the token).  A decision with no counterpart becomes
    ``None`` (no hint).  O(decisions x options).
    """
    before, after = goals_by_name(old), goals_by_name(new)
    placed: dict[str, float] = {t.name: t.start for t in solution.tokens() if t.goal is not None}
    hints: dict[str, Any] = {}
    for name, dec in solution.decisions.items():
        if not (isinstance(dec, tuple) and len(dec) == 4):
            continue
        g_old, g_new = before.get(name), after.get(name)
        if g_old is None or g_new is None:
            continue
        oi, timeline, lane, first = dec
        start = placed.get(name, float(first))  # where it ended up, not where it was first put
        dec = (oi, timeline, lane, start)
        if len(g_old.options) == 1 and len(g_new.options) == 1:
            hints[name] = dec
            continue
        match = _same_option(g_old.options[oi], timeline, g_new.options, start)
        hints[name] = None if match is None else (match, timeline, lane, start)
    return hints


def _same_option(opt: Option, timeline: str, options: Sequence[Option], start: float) -> int | None:
    """The option of ``options`` like ``opt`` (value, state) open to
    ``timeline`` whose window holds ``start``, else the nearest such window."""
    best: tuple[float, int] | None = None
    for i, o in enumerate(options):
        if (o.value, o.state) != (opt.value, opt.state) or timeline not in o.timelines:
            continue
        lo, hi = o.window if o.window is not None else (-float("inf"), float("inf"))
        miss = max(0.0, lo - start, start + o.duration[0] - hi)
        if best is None or miss < best[0]:
            best = (miss, i)
    return None if best is None else best[1]


# ---------------------------------------------------------------- changes
def changes(
    previous: Mapping[str, Any] | None, plan: Mapping[str, Any], time: float
) -> tuple[list[str], list[str]]:
    """``(changed, kept)`` activity ids of ``plan`` against the activities of
    ``previous`` not started by ``time``: kept when robot, kind, start and end
    are the same; changed otherwise, or new, or gone.  O(activities)."""
    before = {
        a["id"]: a
        for a in (previous.get("activities", ()) if previous is not None else ())
        if a["start"] >= time - 1e-6
    }
    changed, kept = [], []
    for a in plan.get("activities", ()):
        b = before.pop(a["id"], None)
        same = b is not None and all(a[k] == b[k] for k in ("robot", "kind"))
        if same and b is not None and all(abs(a[k] - b[k]) <= 1e-6 for k in ("start", "end")):
            kept.append(a["id"])
        else:
            changed.append(a["id"])
    return changed + sorted(before), kept
