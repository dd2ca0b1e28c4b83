"""``timelines bench``: run suites of days with our planner and its contenders, side by
side; ``timelines bench compare A.json B.json``: what got worse between two runs."""

from __future__ import annotations

import argparse
import difflib
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from ..bench import contenders
from ..bench.suites import DEFAULT_SEEDS, SUITES, Options
from .common import EXIT_INTERNAL, EXIT_OK, EXIT_REJECTED, InputError, load_with_data, write_out

#: Exit code of ``compare`` when it flags a regression.
EXIT_REGRESSION = 1
#: Limits of the options (a day, a sweep, a machine).
MAX_TIME_LIMIT, MAX_SEEDS, MAX_JOBS = 86_400, 10_000, 256

#: Options of a run that ``compare`` does not take, and their defaults.
RUN_DEFAULTS: dict[str, Any] = {
    "scenarios": None,
    "planners": "all",
    "seeds": None,
    "time_limit": 10.0,
    "jobs": 1,
    "cluster": None,
    "out": "bench-results",
    "cpsat_workers": 2,
    "no_progress": False,
}
#: Options of ``compare`` that a run does not take, and their defaults.
COMPARE_DEFAULTS: dict[str, Any] = {
    "time_tolerance": 0.25,
    "min_time": 0.05,
    "quality_tolerance": 0.05,
}

USAGE = """timelines bench [SUITE ...] [--scenarios DIR] [--planners LIST] [--seeds N]
                [--time-limit S] [--jobs N | --cluster tcp://HOST:PORT] [--out DIR]
       timelines bench compare A.json B.json [--time-tolerance X] [--min-time S]"""


def register(subparsers: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    """Add ``bench`` and its options."""
    be = subparsers.add_parser(
        "bench",
        usage=USAGE,
        help="benchmark the planner on suites of days, against CP-SAT and peers",
        description="Measure timelines on days like yours, against the planners you would "
        "otherwise use (the CP-SAT baseline, off-the-shelf temporal planners through the "
        "PDDL export), side by side in one run: a table here; results.json, summary.md "
        "and PNG plots in --out. Suites: "
        + "; ".join(
            f"{k} (default {DEFAULT_SEEDS[k]} {'builds per size' if k == 'stn' else 'days'})"
            for k in SUITES
        )
        + "; --scenarios DIR runs your own days. Seeds are fixed (1..N).",
        epilog="Exit codes: 0 done; 1 (compare) a regression flagged; 2 bad input; 3 the "
        "validator rejected one of our plans (a bug; results still written); 4 a task "
        "crashed (results still written). Example: timelines bench paper --seeds 3",
    )
    be.add_argument("what", nargs="*", metavar="SUITE", help=f"{', '.join(SUITES)} (default paper)")
    _run_options(be)
    _compare_options(be)
    be.set_defaults(func=run)


def _run_options(be: argparse.ArgumentParser) -> None:
    add = be.add_argument
    add("--scenarios", metavar="DIR", help="also run every *.json day in DIR")
    add(
        "--planners",
        metavar="LIST",
        default="all",
        help="comma-separated: timelines (our first plan), timelines+opt[:S] (ours with S s "
        "of optimisation, default 0.5 as `timelines plan`), cpsat, a peer NAME[:ENCODING], "
        "py:MODULE:FUNCTION; 'all' (default): both of ours and every other planner installed",
    )
    add("--seeds", type=int, metavar="N", help="days per suite, seeds 1..N (default per suite)")
    add(
        "--time-limit",
        type=float,
        default=10.0,
        metavar="S",
        help="seconds per day for every planner; CP-SAT optimises for that long (default 10)",
    )
    add("--jobs", type=int, default=1, metavar="N", help="days in N parallel processes")
    add(
        "--cluster",
        metavar="tcp://HOST:PORT",
        help="send the days to this Dask distributed scheduler (extra [cluster])",
    )
    add(
        "--out",
        default="bench-results",
        metavar="DIR",
        help="write results.json, summary.md and the plots here (default bench-results)",
    )
    add("--cpsat-workers", type=int, default=2, metavar="N", help="CP-SAT threads (default 2)")
    add("--no-progress", action="store_true", help="no progress bar")


def _compare_options(be: argparse.ArgumentParser) -> None:
    add = be.add_argument
    add(
        "--time-tolerance",
        type=float,
        default=0.25,
        metavar="X",
        help="compare: flag a day slower by more than this share (default 0.25)",
    )
    add(
        "--min-time",
        type=float,
        default=0.05,
        metavar="S",
        help="compare: ... and by more than S seconds (default 0.05)",
    )
    add(
        "--quality-tolerance",
        type=float,
        default=0.05,
        metavar="X",
        help="compare: flag travel longer by more than this share (default 0.05)",
    )


def _given(args: argparse.Namespace, defaults: dict[str, Any]) -> list[str]:
    return ["--" + k.replace("_", "-") for k, v in defaults.items() if getattr(args, k, v) != v]


def run(args: argparse.Namespace) -> int:
    """``compare``, or a run of the suites."""
    if args.what[:1] == ["compare"]:
        wrong = _given(args, RUN_DEFAULTS)
        if wrong:
            raise InputError(f"{wrong[0]} is an option of a run, not of compare; drop it")
        return _compare(args)
    wrong = _given(args, COMPARE_DEFAULTS)
    if wrong:
        raise InputError(f"{wrong[0]} is an option of compare; drop it or run bench compare")
    return _run(args)


def _suites(what: Sequence[str], scenarios: str | None) -> list[str]:
    for name in what:
        if name not in SUITES:
            close = difflib.get_close_matches(name, [*SUITES, "compare"], n=1)
            hint = f" (did you mean {close[0]}?)" if close else ""
            raise InputError(
                f"unknown suite {name!r}{hint}: choose from {', '.join(SUITES)}, give "
                "--scenarios DIR, or compare two results with: timelines bench compare A B"
            )
    return list(dict.fromkeys(what)) or ([] if scenarios else ["paper"])


def _planners(text: str) -> list[str]:
    names = [p.strip() for p in text.split(",") if p.strip()]
    if not names:
        raise InputError("--planners: give at least one planner, e.g. --planners timelines,cpsat")
    out: list[str] = []
    for name in names:
        ours = [contenders.OURS, contenders.OURS_OPTIMISED]
        expanded = [*ours, *contenders.installed_others()] if name == "all" else [name]
        out += [n for n in expanded if n not in out]
    for name in out:
        try:
            contenders.check_contender(name)
        except contenders.ContenderError as err:
            raise InputError(f"--planners: {err}") from err
    return out


def _check_numbers(args: argparse.Namespace) -> None:
    if not 0 < args.time_limit <= MAX_TIME_LIMIT:
        raise InputError(
            f"--time-limit {args.time_limit:g}: give seconds above 0, at most {MAX_TIME_LIMIT}"
        )
    if args.seeds is not None and not 1 <= args.seeds <= MAX_SEEDS:
        raise InputError(f"--seeds {args.seeds}: give a number of days from 1 to {MAX_SEEDS}")
    if not 1 <= args.jobs <= MAX_JOBS:
        raise InputError(f"--jobs {args.jobs}: give a number of processes from 1 to {MAX_JOBS}")
    if not 1 <= args.cpsat_workers <= MAX_JOBS:
        raise InputError(f"--cpsat-workers {args.cpsat_workers}: give 1 to {MAX_JOBS}")
    if args.cluster is not None:
        if args.jobs != 1:
            raise InputError("--jobs and --cluster: give one (the cluster's workers run the days)")
        scheme, _, rest = args.cluster.partition("://")
        if scheme not in ("tcp", "tls") or ":" not in rest:
            raise InputError(f"--cluster {args.cluster}: give the scheduler as tcp://HOST:PORT")


def _out_dir(path: str) -> Path:
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {path} is a file; give a directory (created if missing)")
    if not out.resolve().parent.is_dir():
        raise InputError(f"--out {path}: directory {out.parent} does not exist; create it first")
    return out


def _tasks(args: argparse.Namespace, suites: list[str], opts: Options) -> list[dict[str, Any]]:
    from ..bench.suites import scenario_days, suite_tasks

    tasks = suite_tasks(suites, opts)
    if args.scenarios:
        folder = Path(args.scenarios)
        if not folder.is_dir() or not any(folder.glob("*.json")):
            raise InputError(f"--scenarios {args.scenarios}: give a directory of *.json days")
        tasks += scenario_days(folder, opts, lambda p: load_with_data(p)[0])
    return tasks


def _command(args: argparse.Namespace, suites: list[str], planners: list[str]) -> str:
    parts = ["timelines bench", *suites]
    if args.scenarios:
        parts.append(f"--scenarios {args.scenarios}")
    parts.append(f"--planners {','.join(planners)}")
    if args.seeds is not None:
        parts.append(f"--seeds {args.seeds}")
    parts.append(f"--time-limit {args.time_limit:g}")
    parts.append(f"--cluster {args.cluster}" if args.cluster else f"--jobs {args.jobs}")
    return " ".join([*parts, f"--out {args.out}"])


def _run(args: argparse.Namespace) -> int:
    from ..bench.results import environment

    _check_numbers(args)
    suites = _suites(args.what, args.scenarios)
    planners = _planners(args.planners)
    out = _out_dir(args.out)
    peers = [p for p in planners if contenders.contender_kind(p) == "peer"]
    opts = Options(planners, args.time_limit, args.seeds, args.cpsat_workers, val=bool(peers))
    tasks = _tasks(args, suites, opts)
    meta = {**environment(), "command": _command(args, suites, planners)}
    meta.update(time_limit=args.time_limit, planners=planners, suites=suites)
    meta["where"] = f"Dask scheduler {args.cluster}" if args.cluster else f"{args.jobs} process(es)"
    meta["contenders"] = contenders.availability()
    _announce(tasks, meta)
    records = _execute(args, tasks)
    out.mkdir(exist_ok=True)
    return _report(records, meta, out)


def _announce(tasks: list[dict[str, Any]], meta: dict[str, Any]) -> None:
    missing = {k: v for k, v in meta["contenders"].items() if v is not None}
    revision = meta["commit"] or meta["version"]
    print(f"{meta['command']}\n{len(tasks)} tasks; {meta['where']}; revision {revision}")
    for name, why in missing.items():
        print(f"  {name}: {why}")
    sys.stdout.flush()


class _Progress:
    """A tqdm bar on a terminal (when tqdm is installed), else a line per task."""

    def __init__(self, total: int, enabled: bool) -> None:
        self.total, self.count, self.enabled, self.bar = total, 0, enabled, None
        if enabled and sys.stderr.isatty():
            try:
                from tqdm import tqdm
            except ImportError:
                tqdm = None
            if tqdm is not None:
                self.bar = tqdm(total=total, unit="task", file=sys.stderr, smoothing=0)

    def __call__(self, record: dict[str, Any]) -> None:
        self.count += 1
        what = f"{record['suite']} {record['day']} {record.get('kind') or ''} {record['planner']}"
        state = "crashed" if "error" in record else ("ok" if record.get("solved") else "no plan")
        if self.bar is not None:
            self.bar.set_postfix_str(" ".join(what.split()), refresh=False)
            self.bar.update(1)
        elif self.enabled:
            took = record.get("time_s")
            tail = f" {took:.3f} s" if isinstance(took, (int, float)) else ""
            print(
                f"[{self.count}/{self.total}] {' '.join(what.split())}: {state}{tail}",
                file=sys.stderr,
            )

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _execute(args: argparse.Namespace, tasks: list[dict[str, Any]]) -> list[dict[str, Any]]:
    from ..bench.runner import ClusterError, run_tasks

    progress = _Progress(len(tasks), not args.no_progress)
    try:
        return run_tasks(tasks, jobs=args.jobs, cluster=args.cluster, on_done=progress)
    except ClusterError as err:
        raise InputError(str(err)) from err
    finally:
        progress.close()


def _report(records: list[dict[str, Any]], meta: dict[str, Any], out: Path) -> int:
    from ..bench.plots import MATPLOTLIB_HINT, have_matplotlib, write_plots
    from ..bench.report import markdown, terminal_text
    from ..bench.results import results_document

    doc = results_document(records, meta)
    write_out(str(out / "results.json"), json.dumps(doc, indent=1) + "\n")
    plots = write_plots(records, out) if have_matplotlib() else []
    write_out(str(out / "summary.md"), markdown(records, doc["meta"], plots))
    print("\n" + terminal_text(records) + "\n")
    written = ["results.json", "summary.md", *plots]
    print(f"written to {out}/: {', '.join(written)}")
    if not have_matplotlib():
        print(f"plots skipped: matplotlib is not installed ({MATPLOTLIB_HINT})")
    return _exit_code(records)


def _exit_code(records: list[dict[str, Any]]) -> int:
    crashed = [r for r in records if "error" in r]
    ours_bad = [r for r in records if r["planner"] == contenders.OURS and r.get("valid") is False]
    for r in crashed:
        print(
            f"error: {r['suite']} {r['day']} {r['planner']} crashed: {r['error']}", file=sys.stderr
        )
    for r in ours_bad:
        print(
            f"error: {r['suite']} {r['day']}: the validator rejects our plan: {r.get('violations')}"
            "; this is a bug",
            file=sys.stderr,
        )
    if crashed:
        return EXIT_INTERNAL
    return EXIT_REJECTED if ours_bad else EXIT_OK


def _compare(args: argparse.Namespace) -> int:
    from ..bench.compare import compare
    from ..bench.results import ResultsError, load_results

    if len(args.what) != 3:
        raise InputError("compare takes two results files: timelines bench compare A.json B.json")
    for name, value in (
        ("--time-tolerance", args.time_tolerance),
        ("--quality-tolerance", args.quality_tolerance),
        ("--min-time", args.min_time),
    ):
        if not 0 <= value <= 1000:
            raise InputError(f"{name} {value:g}: give a number from 0 to 1000")
    try:
        a, b = load_results(args.what[1]), load_results(args.what[2])
    except ResultsError as err:
        raise InputError(str(err)) from err
    result = compare(
        a,
        b,
        time_tolerance=args.time_tolerance,
        min_time=args.min_time,
        quality_tolerance=args.quality_tolerance,
    )
    if not result.matched:
        raise InputError(
            f"{args.what[1]} and {args.what[2]} share no day (suite/day/planner): compare two "
            "runs of the same suites and planners"
        )
    _print_comparison(args.what[1], args.what[2], a, b, result)
    return EXIT_REGRESSION if result.regressions else EXIT_OK


def _print_comparison(name_a: str, name_b: str, a: dict, b: dict, result: Any) -> None:
    for label, name, doc in (("A", name_a, a), ("B", name_b, b)):
        rev = doc["meta"].get("commit") or doc["meta"].get("version")
        print(f"{label}: {name} ({rev}, {doc['meta'].get('date')})")
    only = f"{len(result.only_a)} only in A, {len(result.only_b)} only in B"
    print(f"{result.matched} records matched; {only}")
    for kind in ("validity", "quality", "time", "info"):
        for f in (f for f in result.findings if f.kind == kind):
            mark = "REGRESSION" if f.regression else ("note" if kind == "info" else "better")
            print(f"  {mark:10} {kind:8} {f.key}: {f.text}")
    n = len(result.regressions)
    print(f"{n} regression{'s' if n != 1 else ''} flagged" if n else "no regression flagged")
