"""``timelines simulate``: plan (or take a plan), execute it on simulated robots, log it."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from .common import EXIT_BUG, EXIT_OK, EXIT_PARTIAL, InputError, check_out, is_peer, load, write_out

_EPILOG = """\
disturbances (times HH:MM):
  blocked-corridor:from=A,to=B,at=T[,until=T]   a corridor closes (found on arrival)
  resident-absent:user=U,at=T,until=T            a resident is not where the schedule says
  docking-failure:robot=R,at=T,gain=F[,until=T]  recharges gain only F of their rate
  robot-failure:robot=R,at=T                     the robot is out for the rest of the day
changes (--event):
  new-telepresence:user=U,duration=30,window=10:00-12:00,at=T[,id=ID]
  cancel:request=R,at=T
  schedule-change:user=U,start=T,end=T,location=L|null,interruptible=false,at=T[,activity=A]

Exit codes: 0 every request done; 1 some failed (each with its reason in the
trace's 'requests'); 2 bad input (nothing written); 3 the validator rejected
the executed day (a bug: nothing written).
Example: timelines simulate examples/paper-day.json --delays 5:0.3 \\
  --disturbance docking-failure:robot=C,at=11:00,gain=0.3 -o trace.json --gantt trace.html
"""


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``simulate`` and its options."""
    p = subparsers.add_parser(
        "simulate",
        help="execute a day on simulated robots, with disturbances, and log it",
        description="Plan SCENARIO (or take --plan), dispatch it from the plan's "
        "temporal network to simulated robots, absorb small delays, replan on "
        "disturbances, print the log and write the trace JSON (formats.md).",
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", metavar="SCENARIO", help="scenario JSON (see formats.md)")
    p.add_argument(
        "--plan", metavar="PLAN.json", help="execute this plan (made by `timelines plan`)"
    )
    p.add_argument(
        "--disturbance", action="append", default=[], metavar="SPEC", help="see below; repeatable"
    )
    p.add_argument(
        "--delays",
        metavar="MAX_MIN[:FRACTION]",
        help="moves and reminders take up to MAX_MIN more on FRACTION of them (default 1)",
    )
    p.add_argument(
        "--event", action="append", default=[], metavar="SPEC", help="a change; repeatable"
    )
    p.add_argument(
        "--seed", type=int, default=0, metavar="N", help="seed of the delays (default 0)"
    )
    p.add_argument("-o", "--output", metavar="TRACE.json", help="write the trace JSON here")
    p.add_argument("--gantt", metavar="FILE", help="draw planned against executed (.html or .png)")
    p.add_argument(
        "--all-residents",
        action="store_true",
        help="on the chart, show every resident (default: those the day involves)",
    )
    p.add_argument(
        "--speed",
        type=float,
        metavar="X",
        help="pace the day: X simulated seconds per second (60: a minute a second); "
        "default: as fast as possible",
    )
    p.add_argument(
        "--time-limit", type=float, default=1.0, metavar="S", help="per replan (default 1 s)"
    )
    p.add_argument(
        "--engine",
        default="timelines",
        metavar="NAME[:ENCODING]",
        help="who plans the day (unless --plan) and replans it: timelines (default) or an "
        "installed peer (tamer, lpg, aries, kairos, tempest; see `timelines plan --help`); "
        "a peer gets max(10, S) s for the day's plan and S per replan, and where it finds "
        "no plan ours stands in (the log and the trace's replans say so)",
    )
    p.add_argument("--quiet", action="store_true", help="print only the summary")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Parse, simulate, validate the executed day, write and print."""
    from ..execution.disturbances import SpecError, parse_changes, parse_delays, parse_disturbances
    from ..execution.executive import Settings
    from ..execution.simulate import simulate_day

    _check_args(args)
    scenario = load(args.scenario)
    try:
        disturbances = parse_disturbances(args.disturbance, scenario)
        changes = parse_changes(args.event, scenario)
        delays = parse_delays(args.delays) if args.delays else None
    except SpecError as err:
        raise InputError(str(err)) from err
    settings = Settings(time_limit=args.time_limit)
    day = _adopt(scenario, args.plan) if args.plan else None
    if is_peer(args.engine):
        settings.planner = _peer_replanner(args.engine)
        if day is None:
            day = _peer_plan(args, scenario)
    sim = simulate_day(
        scenario,
        plan=day,
        disturbances=disturbances,
        delays=delays,
        changes=changes,
        seed=args.seed,
        speed=args.speed,
        settings=settings,
    )
    return _finish(args, scenario, sim.trace)


def _peer_replanner(engine: str) -> Any:
    from ..peers import PeerError
    from ..peers.replan import peer_replanner

    try:
        return peer_replanner(engine)
    except PeerError as err:
        raise InputError(f"--engine {engine}: {err}") from err


def _peer_plan(args: argparse.Namespace, scenario: Any) -> Any:
    """The day as the peer plans it (validated like ours, then adopted), or ``None``
    (ours plans it) when the peer finds none or an invalid one; the log says which."""
    from ..peers import plan_with_peer
    from ..peers.replan import PEER_TOLERANCE
    from ..planning.adopt import AdoptError, adopt
    from ..validate import validate

    raw = json.loads(Path(args.scenario).read_text(encoding="utf-8"))
    plan, info = plan_with_peer(scenario, args.engine, max(10.0, args.time_limit), raw=raw)
    peer = f"peer {info.peer} ({info.encoding} encoding)"
    if plan is None:
        detail = f": {info.message.splitlines()[0]}" if info.message.strip() else ""
        print(f"{peer} found no plan for the day ({info.status}{detail}); timelines plans it")
        return None
    broken = validate(raw, plan)
    if broken:
        print(f"{peer}: its plan breaks {len(broken)} rule(s) of the day; timelines plans it")
        return None
    try:
        day = adopt(scenario, plan, tolerance=PEER_TOLERANCE)
    except AdoptError as err:
        print(f"{peer}: its plan cannot be executed ({err}); timelines plans it")
        return None
    print(f"the day as {peer} planned it, in {info.wall_s:.1f} s")
    return day


def _check_args(args: argparse.Namespace) -> None:
    if args.gantt and Path(args.gantt).suffix.lower() not in (".png", ".html"):
        raise InputError(f"--gantt {args.gantt}: the file must end in .png or .html")
    if not args.time_limit > 0:
        raise InputError(f"--time-limit {args.time_limit:g}: give a positive number of seconds")
    if args.speed is not None and not args.speed > 0:
        raise InputError(f"--speed {args.speed:g}: give a positive number (60 = a minute a second)")
    check_out(args.output)
    check_out(args.gantt)


def _adopt(scenario: Any, path: str) -> Any:
    from ..planning.adopt import AdoptError, adopt

    try:
        plan = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, ValueError) as err:
        raise InputError(f"--plan {path}: cannot read a plan JSON ({err})") from err
    if not isinstance(plan, dict) or "activities" not in plan:
        raise InputError(f"--plan {path}: not a plan (no 'activities'; see formats.md)")
    try:
        return adopt(scenario, plan)
    except AdoptError as err:
        raise InputError(f"--plan {path}: {err}") from err


def _finish(args: argparse.Namespace, scenario: Any, trace: dict[str, Any]) -> int:
    import sys

    from ..outputs.log import trace_text
    from ..validate import validate

    violations = validate(json.loads(Path(args.scenario).read_text(encoding="utf-8")), trace)
    if violations:
        print("internal error: the executed day breaks the rules:", file=sys.stderr)
        for v in violations:
            print(f"  {v.activity}: [{v.rule}] {v.message}", file=sys.stderr)
        return EXIT_BUG
    text = trace_text(trace)
    print(text.splitlines()[-1] if args.quiet else text)
    if args.output:
        write_out(args.output, json.dumps(trace, indent=1) + "\n")
        print(f"trace written to {args.output}")
    if args.gantt:
        from ..outputs.gantt import write_gantt

        write_gantt(scenario, trace, args.gantt, all_residents=args.all_residents)
        print(f"Gantt chart written to {args.gantt}")
    done = all(r["status"] == "done" for r in trace["requests"])
    return EXIT_OK if done else EXIT_PARTIAL
