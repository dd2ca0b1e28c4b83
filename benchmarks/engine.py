#!/usr/bin/env python3
"""Benchmark the timeline engine (``timelines.solve``) on a growing problem family.

The family, for T timelines and G = goals-per-timeline x T goals:

* T state variables ``sv{i}``, each over 3 states (``s0``, ``s1``, ``s2``) with
  metric transition times (``3 * |a - b|`` for states ``sa``, ``sb``) and an
  anchoring fact ``parked{i}`` in state ``s0`` at ``[0, 1]``;
* max(1, T // 4) unary resources ``tool{k}``;
* G goals, each with an option on every state variable (a random state, a
  random duration in [4, 12]) inside one random window (start in [0, 0.6 H],
  width at least 0.3 H, H the horizon); every third goal brings a slave on
  one of the tools, ``Relate("equals", "master")``, one option per tool.

The horizon grows with the load per timeline (20 + 14 G/T), loose enough that
the instances are solved with little backtracking (the table reports any that
are not): the sizes differ in how many timelines, options and goals the
search juggles.  For
each size the script reports the median wall time over the repeats (each
repeat a fresh seed), the median nodes and backtracks, and checks that every
plan is SOLVED.  An exponent is fitted to log(median time) against log(G)
(``numpy.polyfit``): time ~ G^k.

    python benchmarks/engine.py                       # T = 2 4 8 16, G = 5 T
    python benchmarks/engine.py --sizes 2 4 8 16 32 --repeats 5 --json out.json
    python benchmarks/engine.py --readme benchmarks/README.md   # update its "Engine" section
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import random
import statistics
import subprocess
import sys
import time
from collections.abc import Hashable
from typing import Any

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from timelines import Goal, Option, Problem, Relate, Status, Transitions, Value, solve  # noqa: E402

STATES = ("s0", "s1", "s2")


def travel(a: Hashable, b: Hashable) -> int:
    """3 time units per state index step (states are ``s0``, ``s1``...): a metric."""
    return 3 * abs(int(str(a)[1:]) - int(str(b)[1:]))


def make_problem(timelines: int, goals: int, seed: int) -> Problem:
    """One instance of the family (see the module docstring)."""
    rng = random.Random(seed)
    per = goals / timelines
    horizon = int(40 + 25 * per)  # room for ~per goals of <= 12 plus moves on each timeline
    p = Problem((0, horizon))
    svs = [f"sv{i}" for i in range(timelines)]
    tools = [f"tool{k}" for k in range(max(1, timelines // 4))]
    for i, sv in enumerate(svs):
        p.state_variable(sv, initial_state="s0", transitions=Transitions(travel))
        p.fact(f"parked{i}", sv, Value.of("parked"), 0, 1, state="s0")
    for t in tools:
        p.resource(t, 1)
    for g in range(goals):
        start = rng.randint(0, int(0.6 * horizon))
        end = min(horizon, start + rng.randint(int(0.3 * horizon), horizon))
        subgoals: tuple[Goal, ...] = ()
        dur = rng.randint(4, 12)
        if g % 3 == 0:
            subgoals = (Goal(f"g{g}.tool", tuple(
                Option(t, Value.of("use", goal=g), (dur, dur),
                       relations=(Relate("equals", "master"),))
                for t in tools)),)
        opts = tuple(Option(sv, Value.of("task", goal=g), (dur, dur), state=rng.choice(STATES),
                            window=(start, end), subgoals=subgoals) for sv in svs)
        p.goal(Goal(f"g{g}", opts))
    return p


def measure(timelines: int, goals: int, repeats: int, seed: int, node_limit: int,
            time_limit: float) -> dict[str, Any]:
    """Solve ``repeats`` instances of one size; medians and statuses."""
    times, nodes, backtracks, statuses = [], [], [], []
    for r in range(repeats):
        problem = make_problem(timelines, goals, seed * 1000 + r)
        t0 = time.perf_counter()
        res = solve(problem, node_limit=node_limit, time_limit=time_limit)
        times.append(time.perf_counter() - t0)
        nodes.append(res.stats.nodes)
        backtracks.append(res.stats.backtracks)
        statuses.append(res.status.value)
    return {"timelines": timelines, "goals": goals, "repeats": repeats,
            "median_s": statistics.median(times), "min_s": min(times), "max_s": max(times),
            "median_nodes": statistics.median(nodes),
            "median_backtracks": statistics.median(backtracks),
            "statuses": {s: statuses.count(s) for s in sorted(set(statuses))}}


def fit_exponent(rows: list[dict[str, Any]]) -> float | None:
    """Slope of log(median time) against log(goals), or None with < 2 sizes."""
    if len(rows) < 2:
        return None
    x = np.log([r["goals"] for r in rows])
    y = np.log([max(r["median_s"], 1e-9) for r in rows])
    return float(np.polyfit(x, y, 1)[0])


def table(rows: list[dict[str, Any]]) -> str:
    """A markdown table of the measurements."""
    lines = [("| T timelines | G goals | median time (s) | min-max (s) | median nodes | "
              "median backtracks | ms / node | statuses |"),
             "|---:|---:|---:|---:|---:|---:|---:|:---|"]
    for r in rows:
        st = ", ".join(f"{k} {v}" for k, v in r["statuses"].items())
        per_node = 1000 * r["median_s"] / max(r["median_nodes"], 1)
        lines.append(f"| {r['timelines']} | {r['goals']} | {r['median_s']:.4f} | "
                     f"{r['min_s']:.4f}-{r['max_s']:.4f} | {r['median_nodes']:g} | "
                     f"{r['median_backtracks']:g} | {per_node:.3f} | {st} |")
    return "\n".join(lines)


def _commit() -> str:
    """The repository's short HEAD commit (``+dirty`` with local changes to src/), or '?'."""
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=root, check=True,
                              capture_output=True, text=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", "src"], cwd=root,
                               check=True, capture_output=True, text=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "?"
    return f"`{head}`" + (" +dirty" if dirty else "")


def update_readme(path: str, command: str, rows: list[dict[str, Any]], k: float | None) -> None:
    """Write (or replace) the "Engine" section of a benchmarks README, keeping the rest."""
    text = "# Benchmarks\n"
    if os.path.exists(path):
        with open(path, encoding="utf-8") as f:
            text = f.read()
    section = [
        "## Engine",
        "",
        "`benchmarks/engine.py`: T state-variable timelines (3 states, metric transitions, an",
        "anchoring fact each), G goals each with an option on every timeline inside a random",
        "window, every third goal with a unary-tool slave (`Relate(\"equals\")`); horizon grows",
        "with G/T (20 + 14 G/T) and is loose enough that the instances are solved with little",
        "backtracking. Median over the repeats (a fresh seed each).",
        "",
        "```",
        command,
        "```",
        "",
        table(rows),
        "",
        (f"Fitted exponent (log median time vs log G, `numpy.polyfit`): **{k:.2f}**"
         if k is not None else "Fitted exponent: n/a (one size)"),
        "",
        "Reading: nodes grow linearly (one per goal and per slave, G + G/3, plus any",
        "backtrack and the final node), while the cost of a node grows with G too: a goal",
        "has an option on each of the T timelines and each option is checked at every",
        "position of its lane (about G/T tokens), so generating its resolvers is O(G) and",
        "the whole search about O(G^2) on this backtrack-free family.",
        "",
        (f"Machine: {platform.python_implementation()} {platform.python_version()} on "
         f"{platform.machine()} ({platform.system()}, {os.cpu_count()} CPUs, 1-minute load "
         f"{os.getloadavg()[0]:.1f} at the end), {time.strftime('%Y-%m-%d %H:%M')}, "
         f"engine at commit {_commit()}."),
        "",
    ]
    lines = text.rstrip("\n").split("\n")
    # drop an existing Engine section (up to the next level-2 heading)
    out: list[str] = []
    skipping = False
    for line in lines:
        if line.startswith("## "):
            skipping = line.strip() == "## Engine"
        if not skipping:
            out.append(line)
    while out and out[-1] == "":
        out.pop()
    new = "\n".join(out) + "\n\n" + "\n".join(section)
    with open(path, "w", encoding="utf-8") as f:
        f.write(new)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    ap.add_argument("--sizes", type=int, nargs="+", default=[2, 4, 8, 16],
                    help="numbers of timelines T to run")
    ap.add_argument("--goals-per-timeline", type=int, default=5, help="G = this x T")
    ap.add_argument("--repeats", type=int, default=3, help="instances per size (medians reported)")
    ap.add_argument("--seed", type=int, default=1, help="base seed of the instances")
    ap.add_argument("--node-limit", type=int, default=200_000, help="node limit per solve")
    ap.add_argument("--time-limit", type=float, default=120.0, help="seconds per solve")
    ap.add_argument("--json", metavar="FILE", help="also write the results as JSON to FILE")
    ap.add_argument("--readme", metavar="FILE",
                    help="write the table into the 'Engine' section of FILE "
                         "(e.g. benchmarks/README.md)")
    args = ap.parse_args(argv)

    solve(make_problem(2, 4, 0))  # warm-up: imports and first-call costs out of the figures
    rows = []
    print(f"{'T':>4} {'G':>5} {'median s':>10} {'nodes':>8} {'backtracks':>10}  statuses",
          flush=True)
    for t in args.sizes:
        g = args.goals_per_timeline * t
        r = measure(t, g, args.repeats, args.seed, args.node_limit, args.time_limit)
        rows.append(r)
        st = ", ".join(f"{k} {v}" for k, v in r["statuses"].items())
        print(f"{t:>4} {g:>5} {r['median_s']:>10.4f} {r['median_nodes']:>8g} "
              f"{r['median_backtracks']:>10g}  {st}", flush=True)
    k = fit_exponent(rows)
    if k is not None:
        print(f"fitted exponent: time ~ G^{k:.2f}")
    unsolved = sum(n for r in rows for s, n in r["statuses"].items() if s != Status.SOLVED.value)
    if unsolved:
        print(f"warning: {unsolved} instance(s) not solved", file=sys.stderr)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"rows": rows, "exponent": k, "args": vars(args),
                       "python": platform.python_version()}, f, indent=1)
    if args.readme:
        shown = [a for a in (argv if argv is not None else sys.argv[1:])]
        i = 0
        cmd = []
        while i < len(shown):  # the command without --readme itself
            if shown[i] == "--readme":
                i += 2
                continue
            cmd.append(shown[i])
            i += 1
        update_readme(args.readme, " ".join(["python benchmarks/engine.py", *cmd]), rows, k)
    return 0


if __name__ == "__main__":
    sys.exit(main())
