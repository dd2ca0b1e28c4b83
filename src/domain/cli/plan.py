"""``timelines plan``: plan a day, check it with the validator, print the schedule."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from timelines import FLAW_ORDERS, RESOLVER_ORDERS, Result, Status

from .. import validate as _checker  # noqa: F401 - imported before the command's clock starts
from ..outputs.report import schedule_text
from ..planning.defaults import DAY_FLAW_ORDER, DAY_OPTIMISE, DAY_RESOLVER_ORDER
from ..planning.model import DayModel, build
from ..scenario import Scenario
from .budget import Budget, OutOfTime
from .common import (
    DISTRIBUTION,
    EXIT_CODES_HELP,
    EXIT_OK,
    EXIT_PARTIAL,
    EXIT_REJECTED,
    REPORT_HINT,
    GaveUp,
    InputError,
    check_out,
    is_peer,
    load_with_data,
    write_out,
)

#: The share of the time left after loading that the search gets.
SEARCH_SHARE = 0.7

#: The longest time limit accepted (seconds): a day.
MAX_TIME_LIMIT = 86_400

#: A peer's plan that the validator rejects: exit 3 like any rejected plan, said to be
#: the peer's answer, not our planner's.
EXIT_PEER_INVALID = EXIT_REJECTED

#: How long (s) the greedy fallback may run past the search's time, at most
#: (and at most the command's limit itself): it serves what it reaches.
MAX_OVERRUN = 0.5

#: Seconds spent lowering the first plan's travel by default: the paper day
#: stays under a second for the whole command (see benchmarks/README.md).
DEFAULT_OPTIMISE = DAY_OPTIMISE


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``plan`` and its options."""
    pl = subparsers.add_parser(
        "plan",
        help="plan a day and print the schedule",
        description="Plan every request of SCENARIO, check the plan with the "
        "independent validator, print the per-robot schedule.",
        epilog=f"{EXIT_CODES_HELP} With --engine, a peer's plan the validator rejects is "
        "exit 3 too, said to be the peer's (not timelines'); a peer without a plan exits 1. "
        "Example: timelines plan examples/paper-day.json "
        "-o plan.json --gantt plan.html",
    )
    pl.add_argument("scenario", metavar="SCENARIO", help="scenario JSON (see formats.md)")
    pl.add_argument("-o", "--output", metavar="PLAN.json", help="write the plan JSON here")
    pl.add_argument(
        "--gantt", metavar="FILE", help="draw a Gantt chart (.png needs matplotlib, or .html)"
    )
    pl.add_argument(
        "--all-residents",
        action="store_true",
        help="give every resident a row in the Gantt chart (by default those with no "
        "request and no robot activity are left out, and the chart says so)",
    )
    pl.add_argument(
        "--time-limit",
        type=float,
        default=10.0,
        metavar="S",
        help="time limit in seconds for the whole command, counted from when its work "
        "starts (reading the scenario; Python's start-up and imports are not counted): "
        "loading, building "
        "the model, planning and validating (default 10). If the search runs out, a "
        "greedy fallback serves what it reaches and may overrun the limit by at most "
        f"min({MAX_OVERRUN:g} s, S), plus checking that plan; the plan then says status "
        "limit. Exit 5 only if loading or building the model does not fit",
    )
    pl.add_argument(
        "--seed",
        type=int,
        default=None,
        metavar="N",
        help="break heuristic ties at random with this seed (default: deterministic)",
    )
    pl.add_argument(
        "--engine",
        default="timelines",
        metavar="NAME",
        help="who plans: timelines (default) or an off-the-shelf peer through the PDDL "
        "export: tamer, lpg, aries, kairos, tempest (pip install 'timelines-planner[peers]'); "
        "NAME:easy gives it the easy encoding, EASIER than what timelines solves. The "
        "peer's plan is read back and validated like ours; the search options below are "
        "timelines' own",
    )
    _search_options(pl)
    pl.set_defaults(func=run)


def _search_options(pl: argparse.ArgumentParser) -> None:
    """The heuristics, by name, and whether to improve the first plan."""
    pl.add_argument(
        "--flaw-order",
        choices=sorted(FLAW_ORDERS),
        default=DAY_FLAW_ORDER,
        help=f"which open goal to work on first (default {DAY_FLAW_ORDER})",
    )
    pl.add_argument(
        "--resolver-order",
        choices=sorted(RESOLVER_ORDERS),
        default=DAY_RESOLVER_ORDER,
        help=f"which placement to try first (default {DAY_RESOLVER_ORDER}: earliest finish, "
        "preferring less loaded robots)",
    )
    pl.add_argument(
        "--optimise",
        type=float,
        default=DEFAULT_OPTIMISE,
        metavar="SECONDS",
        help="spend up to this long (within the time limit) lowering the first plan's "
        "total travel without serving fewer requests; it stops sooner once nothing "
        f"improves; 0 keeps the first plan (default {DEFAULT_OPTIMISE:g})",
    )
    pl.add_argument(
        "--no-improve",
        action="store_true",
        help="keep the first plan found (by default each request the first plan "
        "could not serve is retried first, and a plan serving more is kept)",
    )


def run(args: argparse.Namespace) -> int:
    """Plan, validate, write the plan (and chart), print the schedule.

    The time limit covers the whole command.  An interval timer guards loading
    the scenario and building the model (which the engine cannot bound): out of
    time there is exit 5.  The search then gets :data:`SEARCH_SHARE` of what is
    left and keeps its own time (its fallback may overrun by at most
    ``min(MAX_OVERRUN, limit)``); the rest is for reading the plan back and
    validating it, which run unguarded: a plan that exists is always checked
    and written.
    """
    budget = Budget(args.time_limit, getattr(args, "started", None))
    _check_args(args)
    if is_peer(args.engine):
        return _run_peer(args, load_with_data(args.scenario)[1])
    try:
        with budget.enforced():
            data, scenario, model = _load_and_build(args, budget)
    except OutOfTime as out:
        raise GaveUp(
            f"{args.scenario}: gave up: the time limit of {args.time_limit:g} s ran out "
            f"while {out.phase}; nothing written; give more time with --time-limit"
        ) from None
    plan, violations = _plan_and_check(args, budget, data, scenario, model)
    if violations:
        print("internal error: the planner produced a plan the validator rejects:", file=sys.stderr)
        for v in violations:
            print(f"  {v.activity}: [{v.rule}] {v.message}", file=sys.stderr)
        print(f"this is a bug: {REPORT_HINT}", file=sys.stderr)
        return EXIT_REJECTED
    _write(args, scenario, plan)
    return EXIT_OK if not plan["unscheduled"] else EXIT_PARTIAL


def _load_and_build(args: argparse.Namespace, budget: Budget) -> tuple[Any, Scenario, DayModel]:
    """Load the scenario and build its model, each phase named in ``budget``."""
    budget.enter("loading the scenario")
    data, scenario = load_with_data(args.scenario)
    budget.enter("building the model")
    model = build(scenario)
    budget.enter("planning")
    return data, scenario, model


def _plan_and_check(
    args: argparse.Namespace, budget: Budget, data: Any, scenario: Scenario, model: DayModel
) -> tuple[dict[str, Any], list[Any]]:
    """Search (the engine keeps its time), read the plan back and validate it."""
    from ..planning.planner import plan_day
    from ..validate import validate

    outcome = plan_day(
        scenario,
        model=model,
        time_limit=max(budget.left() * SEARCH_SHARE, 1e-3),
        fallback_overrun=min(MAX_OVERRUN, args.time_limit),
        seed=args.seed,
        flaw_order=args.flaw_order,
        resolver_order=args.resolver_order,
        improve=not args.no_improve,
        optimise=args.optimise,
    )
    result = outcome.result
    if result.solution is None:
        raise GaveUp(_no_plan_text(args.scenario, result))
    return outcome.plan, list(validate(data, outcome.plan))


def _no_plan_text(scenario: str, result: Result) -> str:
    """Why there is no plan at all: out of time (give more), or none exists (a bug:
    the loader admits only days where docking every robot and serving nothing works)."""
    why = f"{result.status.value}: {result.explanation}"
    if result.status is Status.LIMIT:
        return (
            f"{scenario}: gave up: no plan, not even the fallback, in time ({why}); "
            "nothing written; give more time with --time-limit"
        )
    return (
        f"{scenario}: gave up: the planner found no plan at all ({why}); nothing written. "
        f"A day the loader accepts always has one (serve nothing, dock every robot), so this "
        f"is a bug: {REPORT_HINT}"
    )


def _run_peer(args: argparse.Namespace, scenario: Scenario) -> int:
    """Plan with a peer, validate its plan like ours, write it (exit 1 without a plan,
    3 when the validator rejects the peer's plan)."""
    from ..peers import PeerError, plan_with_peer
    from ..validate import validate

    raw = json.loads(Path(args.scenario).read_text())
    try:
        plan, info = plan_with_peer(scenario, args.engine, args.time_limit, raw=raw)
    except PeerError as err:
        raise InputError(f"--engine {args.engine}: {err}") from err
    took = f"{info.solve_s:.2f} s" if info.solve_s is not None else f"{info.wall_s:.1f} s in all"
    if plan is None:
        detail = f": {info.message}" if info.message else ""
        print(
            f"peer {info.peer} ({info.encoding} encoding) found no plan for {args.scenario}: "
            f"{info.status} after {took}{detail}",
            file=sys.stderr,
        )
        return EXIT_PARTIAL
    violations = validate(raw, plan)
    if violations:
        print(
            f"the plan of peer {info.peer} ({info.encoding} encoding) is invalid: it breaks "
            f"{len(violations)} rule(s) of the day. This is the peer's plan, not timelines'; "
            "nothing is written:",
            file=sys.stderr,
        )
        for v in violations:
            print(f"  {v.activity}: [{v.rule}] {v.message}", file=sys.stderr)
        print(_val_verdict(info), file=sys.stderr)
        return EXIT_PEER_INVALID
    _write(args, scenario, plan)
    print(f"planned by peer {info.peer} ({info.encoding} encoding) in {took}")
    return EXIT_OK if not plan["unscheduled"] else EXIT_PARTIAL


def _val_verdict(info: Any) -> str:
    """What VAL says of the peer's plan against the export: who is wrong."""
    if info.val is None:
        return f"(VAL did not check it against the export: pip install '{DISTRIBUTION}[peers]')"
    if info.val:
        return (
            "VAL accepts it against the export, so the export and the model disagree: "
            "please report this as a timelines bug (with the scenario and the engine)"
        )
    return f"VAL rejects it against the export too: the peer's mistake ({info.val_note})"


def _check_args(args: argparse.Namespace) -> None:
    """Reject bad options and unwritable outputs before any work."""
    if args.gantt and Path(args.gantt).suffix.lower() not in (".png", ".html"):
        raise InputError(f"--gantt {args.gantt}: the file must end in .png or .html")
    if not 0 <= args.optimise <= MAX_TIME_LIMIT:
        raise InputError(
            f"--optimise {args.optimise:g}: give a number of seconds from 0 (do not) "
            f"to {MAX_TIME_LIMIT} (a day)"
        )
    if not 0 < args.time_limit <= MAX_TIME_LIMIT:
        raise InputError(
            f"--time-limit {args.time_limit:g}: give a number of seconds above 0 "
            f"and at most {MAX_TIME_LIMIT} (a day)"
        )
    check_out(args.output)
    check_out(args.gantt)
    if args.gantt and Path(args.gantt).suffix.lower() == ".png":
        _need_matplotlib()


def _need_matplotlib() -> None:
    """A PNG chart needs the optional matplotlib; say so before doing any work."""
    try:
        import matplotlib  # noqa: F401
    except ImportError as err:
        raise InputError(
            f"drawing a PNG needs matplotlib: pip install '{DISTRIBUTION}[gantt]' "
            "(or give --gantt FILE.html)"
        ) from err


def _write(args: argparse.Namespace, scenario: Scenario, plan: dict[str, Any]) -> None:
    """Write the plan and the chart if asked, then print the schedule and where they went."""
    if args.output:
        write_out(args.output, json.dumps(plan, indent=1) + "\n")
    if args.gantt:
        from ..outputs.gantt import write_gantt

        write_gantt(scenario, plan, args.gantt, all_residents=args.all_residents)
    print(schedule_text(scenario, plan))
    if args.output:
        print(f"plan written to {args.output}")
    if args.gantt:
        print(f"Gantt chart written to {args.gantt}")
