"""Planning a day: scenario -> timeline problem -> engine -> plan JSON."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from timelines import Result, solve

from ..scenario import Scenario
from .defaults import DAY_FLAW_ORDER, DAY_RESOLVER_ORDER
from .gcpause import no_gc_pause
from .model import DayModel, build
from .readback import id_number, read_plan


@dataclass
class DayPlan:
    """The outcome of planning a day.

    ``tokens`` maps each activity id of ``plan`` to the engine token it reads
    back (``timelines.dispatch.Dispatcher.token(name)``); ``last_id`` is the
    highest activity number handed out so far this day (a later replan's fresh
    ids continue after it).
    """

    model: DayModel
    result: Result
    plan: dict[str, Any]
    tokens: dict[str, str] = field(default_factory=dict)
    last_id: int = 0


def day_plan(
    model: DayModel,
    result: Result,
    info: dict[str, Any],
    previous: DayPlan | None = None,
) -> DayPlan:
    """Read ``result`` back into a :class:`DayPlan`, ids stable against ``previous``."""
    before = previous.plan if previous is not None else None
    last = previous.last_id if previous is not None else 0
    plan, tokens = read_plan(model, result, info, before, last_id=last)
    numbers = [id_number(a["id"]) for a in plan["activities"]]
    return DayPlan(model, result, plan, tokens, max([last, *numbers]))


def plan_day(
    scenario: Scenario,
    *,
    time_limit: float = 10.0,
    seed: int | None = None,
    flaw_order: str = DAY_FLAW_ORDER,
    resolver_order: str = DAY_RESOLVER_ORDER,
    hints: dict[str, Any] | None = None,
    improve: bool = True,
    model: DayModel | None = None,
    fallback_overrun: float | None = None,
    optimise: float = 0.0,
) -> DayPlan:
    """Plan ``scenario``; the plan JSON follows formats.md.

    With ``improve`` (the default) the engine retries each dropped request
    first and keeps any plan that serves more; if the search runs out of time it
    falls back to a greedy pass (which serves what it reaches and may run
    ``fallback_overrun`` seconds past ``time_limit``; default the smaller of
    0.5 s and ``time_limit``) and, at worst, to serving nothing while still
    docking every robot (see ``timelines.Solver``).  ``optimise``: seconds
    (within ``time_limit``) spent lowering the plan's total travel
    (``timelines.optimise``) without serving fewer requests; 0 keeps the
    first plan.  ``model``: the problem
    already built from ``scenario`` (:func:`~domain.planning.model.build`),
    so a caller can time building and solving apart.  The cyclic garbage
    collector is paused meanwhile (:func:`no_gc_pause`).
    """
    with no_gc_pause():
        return _plan_day(
            scenario,
            time_limit,
            seed,
            flaw_order,
            resolver_order,
            hints,
            improve,
            model,
            fallback_overrun,
            optimise,
        )


def _plan_day(
    scenario: Scenario,
    time_limit: float,
    seed: int | None,
    flaw_order: str,
    resolver_order: str,
    hints: dict[str, Any] | None,
    improve: bool,
    model: DayModel | None,
    fallback_overrun: float | None,
    optimise: float,
) -> DayPlan:
    model = build(scenario) if model is None else model
    result = solve(
        model.problem,
        time_limit=time_limit,
        seed=seed,
        flaw_order=flaw_order,
        resolver_order=resolver_order,
        hints=hints,
        improve=improve,
        fallback=True,
        fallback_overrun=fallback_overrun,
        optimise=optimise,
    )
    info = {"engine": "timelines", "status": result.status.value, **result.stats.as_dict()}
    if result.explanation:
        info["explanation"] = result.explanation
    return day_plan(model, result, info)
