#!/usr/bin/env python3
"""Benchmark the start-up of the ``timelines`` command (issue 11, part 4).

Each round runs every command below once, as its own process, in the same
order, ``--repeats`` rounds in all (after one warm-up round that is not
counted), so that the load of a shared machine falls on all of them alike:

(a) ``python -c pass``: a bare interpreter start (the same interpreter, with
    its site-packages), the yardstick;
(b) ``timelines --version``;
(c) ``timelines --help``;
(d) ``timelines plan PAPER -o PLAN --optimise 0``: start-up and the first plan;
(e) ``timelines plan PAPER -o PLAN``: the default, which also spends up to
    ``DEFAULT_OPTIMISE`` (0.2 s) lowering the plan's travel, on purpose;
(f) ``timelines validate PAPER PLAN``.

Every process runs under ``/usr/bin/time`` (user and system CPU time, peak
memory) when there is one; its wall time is read around it with
``time.perf_counter``.  The table gives each command's median wall time, its
ratio to the median of (a) in the same run (the figure the issue's target is
about: the whole process at most 15 x a bare interpreter), and the median of
the per-round ratios (each run against the bare start of its own round, which
follows the load more closely).  The target is judged on (d): (e) adds the
optimiser's deliberate 0.2 s, which is planning, not start-up.

The ``timelines`` commands run with ``PYTHONPATH`` set to this checkout's
``src`` (the code measured is this checkout's, whatever the interpreter's
editable install points at).  With ``--compare SRC`` every ``timelines``
command also runs, in the same rounds, on another revision's ``src`` folder
(``PYTHONPATH=SRC`` instead, e.g. ``git archive main src | tar -x -C DIR``):
before and after under the same load.

Then ``python -X importtime`` of (d) (``--importtime`` runs, the median of
each module's self time): the time per package and the heaviest modules, and
whether numpy, networkx, pydantic... were imported at all.  The load average
is printed before and after.

    .venv/bin/python benchmarks/startup.py [--repeats 15] [--json FILE] [--compare SRC]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper-day.json"

#: The command the target is about.
PLAN = "plan --optimise 0"

#: The issue's target: the whole process at most this many bare interpreter starts.
TARGET_RATIO = 15.0

#: ``/usr/bin/time``'s output, on a line of its own at the end of stderr.
TIME_FORMAT = "@@time %e %U %S %M"
TIME_LINE = re.compile(r"^@@time (\S+) (\S+) (\S+) (\S+)$", re.MULTILINE)

#: One line of ``-X importtime``: self and cumulative microseconds, the indented name.
IMPORT_LINE = re.compile(r"^import time:\s+(\d+) \|\s+(\d+) \| ( *)(\S+)$", re.MULTILINE)


def revision(folder: Path) -> str:
    """The commit checked out at ``folder`` (``+`` if its tracked files are changed), or "?"."""
    try:
        head = subprocess.run(
            ["git", "-C", str(folder), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(folder), "status", "--porcelain", "-uno"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "?"
    return head + ("+" if dirty else "")


def timelines_command() -> list[str]:
    """The console script next to this interpreter (what a user runs), else ``-m``."""
    script = Path(sys.executable).with_name("timelines")
    if script.exists():
        return [str(script)]
    return [sys.executable, "-m", "domain.cli"]


#: A command: its label, its argument vector, the ``PYTHONPATH`` it runs with (or None).
Command = tuple[str, list[str], "str | None"]


def commands(tmp: Path, compare: str | None) -> list[Command]:
    """The commands measured, in the order they run in each round; with ``compare`` (the
    ``src`` folder of another revision) each ``timelines`` command runs on it too."""
    tl = timelines_command()
    plan = str(tmp / "plan.json")
    tools = [
        ("timelines --version", [*tl, "--version"]),
        ("timelines --help", [*tl, "--help"]),
        (PLAN, [*tl, "plan", str(PAPER), "-o", plan, "--optimise", "0"]),
        ("plan (default)", [*tl, "plan", str(PAPER), "-o", plan]),
        ("validate", [*tl, "validate", str(PAPER), plan]),
    ]
    out: list[Command] = [("python -c pass", [sys.executable, "-c", "pass"], None)]
    out += [(label, argv, str(ROOT / "src")) for label, argv in tools]
    if compare:
        out += [(f"{label} [compared]", argv, compare) for label, argv in tools]
    return out


def run_once(argv: list[str], gnu_time: str | None, path: str | None) -> dict[str, float]:
    """Run ``argv`` once (with ``PYTHONPATH=path`` if given): wall time (s), and CPU (s)
    and peak memory (MB) if measured."""
    full = [gnu_time, "-f", TIME_FORMAT, *argv] if gnu_time else argv
    env = {**os.environ, "PYTHONPATH": path} if path else None
    t0 = time.perf_counter()
    done = subprocess.run(full, capture_output=True, text=True, check=False, env=env)
    wall = time.perf_counter() - t0
    if done.returncode not in (0, 1):  # plan exits 1 when it serves part of the day
        raise SystemExit(f"{' '.join(argv)} exited {done.returncode}:\n{done.stderr}")
    out: dict[str, float] = {"wall": wall}
    found = TIME_LINE.findall(done.stderr)
    if found:
        _, user, system, rss_kb = found[-1]
        out.update(cpu=float(user) + float(system), rss_mb=int(rss_kb) / 1024)
    return out


def measure(cmds: list[Command], repeats: int) -> dict[str, list[dict[str, float]]]:
    """``repeats`` interleaved rounds (after one warm-up round) of every command."""
    gnu_time = "/usr/bin/time" if Path("/usr/bin/time").exists() else shutil.which("time")
    runs: dict[str, list[dict[str, float]]] = {label: [] for label, _, _ in cmds}
    for i in range(repeats + 1):
        for label, argv, path in cmds:
            one = run_once(argv, gnu_time, path)
            if i:
                runs[label].append(one)
    return runs


def summary(runs: dict[str, list[dict[str, float]]]) -> list[dict[str, Any]]:
    """Per command: median wall, ratio to the bare start, median per-round ratio, CPU, RSS."""
    bare = [r["wall"] for r in runs["python -c pass"]]
    bare_median = statistics.median(bare)
    rows = []
    for label, rs in runs.items():
        walls = [r["wall"] for r in rs]
        row: dict[str, Any] = {
            "command": label,
            "median_s": statistics.median(walls),
            "min_s": min(walls),
            "ratio": statistics.median(walls) / bare_median,
            "round_ratio": statistics.median(w / b for w, b in zip(walls, bare)),
        }
        if all("cpu" in r for r in rs):
            row["cpu_s"] = statistics.median(r["cpu"] for r in rs)
            row["rss_mb"] = statistics.median(r["rss_mb"] for r in rs)
        rows.append(row)
    return rows


def import_times(argv: list[str], runs: int) -> dict[str, tuple[float, float, str]]:
    """``-X importtime`` of ``argv`` (a ``-m domain.cli`` command line), ``runs`` times:
    per module the median self and cumulative ms and the module that imported it."""
    seen: dict[str, list[tuple[int, int]]] = {}
    parents: dict[str, str] = {}
    for _ in range(runs):
        done = subprocess.run(
            [sys.executable, "-X", "importtime", *argv],
            capture_output=True,
            text=True,
            check=False,
            env={**os.environ, "PYTHONPATH": str(ROOT / "src")},
        )
        pending: list[tuple[int, str]] = []  # (depth, name) not yet claimed by a parent
        for self_us, cum_us, indent, name in IMPORT_LINE.findall(done.stderr):
            depth = len(indent) // 2
            while pending and pending[-1][0] > depth:  # printed after its imports
                parents.setdefault(pending.pop()[1], name)
            pending.append((depth, name))
            seen.setdefault(name, []).append((int(self_us), int(cum_us)))
    return {
        name: (
            statistics.median(s for s, _ in rows) / 1000,
            statistics.median(c for _, c in rows) / 1000,
            parents.get(name, ""),
        )
        for name, rows in seen.items()
    }


def group(module: str) -> str:
    """What a module belongs to: ``domain.<wing>``, ``timelines`` or its top package."""
    parts = module.split(".")
    return ".".join(parts[:2]) if parts[0] == "domain" and len(parts) > 1 else parts[0]


def show_imports(times: dict[str, tuple[float, float, str]], top: int) -> None:
    """Where the imports' time goes: per package (the time of the imports that enter
    it from outside, nested packages counted where they are entered), then the
    heaviest modules by self time."""
    total = sum(cum for _, cum, parent in times.values() if not parent)
    print(f"\n-X importtime of plan --optimise 0: {total:.0f} ms of imports in all (median)")
    own: dict[str, float] = {}
    for name, (self_ms, _, _) in times.items():
        own[group(name)] = own.get(group(name), 0.0) + self_ms
    print("  by package, self ms summed (the stdlib's modules each count as their own):")
    for ms, name in sorted(((ms, n) for n, ms in own.items()), reverse=True)[:top]:
        print(f"    {ms:7.1f}  {name}")
    print("  heaviest modules, by self ms:")
    for self_ms, name in sorted(((s, n) for n, (s, _, _) in times.items()), reverse=True)[:top]:
        print(f"    {self_ms:7.1f}  {name}")
    for lib in ("numpy", "networkx", "pydantic", "importlib.metadata", "fastapi", "matplotlib"):
        state = f"{times[lib][1]:.0f} ms (from {times[lib][2]})" if lib in times else "not imported"
        print(f"  {lib}: {state}")


def arguments() -> argparse.Namespace:
    """The command line of this script."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=15, help="rounds counted (default 15)")
    ap.add_argument("--importtime", type=int, default=5, help="-X importtime runs (default 5)")
    ap.add_argument("--top", type=int, default=12, help="import lines shown (default 12)")
    ap.add_argument("--json", metavar="FILE", help="also write the figures here")
    ap.add_argument(
        "--compare",
        metavar="SRC",
        help="also run every timelines command on the src folder of another revision "
        "(PYTHONPATH=SRC, in the same rounds), e.g. one exported by git archive",
    )
    return ap.parse_args()


def run(args: argparse.Namespace) -> dict[str, Any]:
    """Measure: the load average around it, the rounds, the summary, the import times."""
    load_before = os.getloadavg()
    with tempfile.TemporaryDirectory(prefix="startup-") as tmp:
        cmds = commands(Path(tmp), args.compare)
        runs = measure(cmds, args.repeats)
        plan_argv = next(argv for label, argv, _ in cmds if label == PLAN)
        times = import_times(
            ["-m", "domain.cli", *plan_argv[plan_argv.index("plan") :]], args.importtime
        )
    return {
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "revision": revision(ROOT),
        "load_before": load_before,
        "load_after": os.getloadavg(),
        "repeats": args.repeats,
        "compare": args.compare,
        "commands": {label: argv for label, argv, _ in cmds},
        "rows": summary(runs),
        "runs": runs,
        "imports": {
            n: {"self_ms": s, "cum_ms": c, "imported_by": p} for n, (s, c, p) in times.items()
        },
    }


def report(result: dict[str, Any], top: int) -> None:
    """Print the figures of :func:`run`."""
    before, after = result["load_before"], result["load_after"]
    print(
        f"python {result['python']} on {result['machine']}, {result['cpus']} CPUs, "
        f"timelines at {result['revision']}"
    )
    print(
        f"load average before {before[0]:.2f} {before[1]:.2f} {before[2]:.2f}, "
        f"after {after[0]:.2f} {after[1]:.2f} {after[2]:.2f}"
    )
    print(
        f"{result['repeats']} interleaved rounds; wall time per process (median, min), "
        "ratio to the bare start (of medians; median of per-round ratios)"
    )
    if result["compare"]:
        print(f"[compared]: the same command on {result['compare']}")
    print(
        f"  {'command':33} {'median':>8} {'min':>8} {'x bare':>7} {'x round':>8}"
        f" {'cpu':>7} {'rss':>7}"
    )
    for r in result["rows"]:
        extra = f" {r['cpu_s']:6.3f}s {r['rss_mb']:5.0f}MB" if "cpu_s" in r else ""
        print(
            f"  {r['command']:33} {r['median_s']:7.3f}s {r['min_s']:7.3f}s "
            f"{r['ratio']:6.1f}x {r['round_ratio']:7.1f}x{extra}"
        )
    plan = next(r for r in result["rows"] if r["command"] == PLAN)
    verdict = "meets" if plan["ratio"] <= TARGET_RATIO else "misses"
    print(
        f"target: {PLAN} at most {TARGET_RATIO:g}x the bare start: "
        f"{plan['ratio']:.1f}x, {verdict} it"
    )
    times = {n: (t["self_ms"], t["cum_ms"], t["imported_by"]) for n, t in result["imports"].items()}
    show_imports(times, top)


def main() -> int:
    args = arguments()
    result = run(args)
    report(result, args.top)
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
