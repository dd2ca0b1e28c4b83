#!/usr/bin/env python3
"""How planning time grows with the size of the day (issue 11, part 2).

For each preset (``paper``, ``s40``, ``s100``, ``s200``, ``s400`` by default)
and seed, a generated day is planned with ``domain.planning.planner.plan_day`` (the
CLI's defaults) and measured:

* **planner time** = the engine's own ``time_s`` (``result.stats.time_s``:
  the search, its improvement rounds and reading the solution back) + the wall
  time of building the model (``domain.planning.model.build``, timed on a separate call
  just before, since ``plan_day`` builds its own);
* the wall and CPU (``time.process_time``) time of the whole ``plan_day`` call;
* nodes, backtracks, requests served, whether the plan validates;
* two **baselines in the same run**, which scale with the plan and not with the
  search: the independent validator (``domain.validate``) on the same plan, and
  networkx ``negative_edge_cycle`` (from-scratch Bellman-Ford) on the final STN
  (``STN.edges()``).

Per preset the median over the seeds is taken (with ``--repeats``, each day's
runs are first combined by ``--stat``: median, or min for a shared machine); the **fitted exponent** is the least-squares slope of
log(median time) against log(requests) over the presets (requests = sessions
+ games of the preset: 8, 16, 40, 80, 160).  The baselines' exponents come out
of the same fit, so a slow or loaded machine shows as all of them moving.

Targets (from the issue): exponent of planner time <= 1.3 from the paper
preset to the largest; the 200-resident day (``s200``) <= 1 s.

    python benchmarks/scale.py [--presets paper s40 s100 s200 s400] [--seeds 1 2 3]
                               [--repeats 1] [--stat median|min] [--time-limit 120]
                               [--json FILE]
"""

from __future__ import annotations

import argparse
import datetime
import gc
import json
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import networkx as nx
import numpy as np

from domain.generate import PRESETS, generate
from domain.planning.model import build
from domain.planning.planner import plan_day
from domain.scenario import parse_scenario
from domain.validate import validate

TINY = ROOT / "tests" / "data" / "tiny-day.json"
TARGET_EXPONENT = 1.3
TARGET_S200_S = 1.0


def stn_graph(result: Any) -> nx.DiGraph | None:
    """The final STN distance graph of a solved day (None without a solution)."""
    if result.solution is None:
        return None
    stn = result.solution.db.stn
    g = nx.DiGraph()
    g.add_nodes_from(range(stn.num_timepoints))
    if hasattr(stn, "edges"):
        g.add_weighted_edges_from(stn.edges())
    else:  # an STN from before edges() existed (measuring an older commit)
        g.add_weighted_edges_from((u, v, w) for u, out in enumerate(stn._succ)
                                  for v, w in out.items())
    return g


def one_day(data: dict[str, Any], time_limit: float) -> dict[str, Any]:
    """Plan ``data`` once; time it, the model build and both baselines."""
    scenario = parse_scenario(data)
    gc.collect()
    t0 = time.perf_counter()
    build(scenario)
    build_s = time.perf_counter() - t0
    gc.collect()
    t0, c0 = time.perf_counter(), time.process_time()
    outcome = plan_day(scenario, time_limit=time_limit)
    wall_s, cpu_s = time.perf_counter() - t0, time.process_time() - c0
    info = outcome.plan["planner"]
    t0 = time.perf_counter()
    violations = validate(data, outcome.plan)
    validate_s = time.perf_counter() - t0
    graph = stn_graph(outcome.result)
    nx_s = None
    if graph is not None:
        t0 = time.perf_counter()
        negative = nx.negative_edge_cycle(graph, weight="weight")
        nx_s = time.perf_counter() - t0
        if negative:
            raise RuntimeError(f"{data['name']}: the final STN has a negative cycle")
    requested = len(data.get("telepresence", [])) + len(data.get("bingo", []))
    return {
        "name": data["name"],
        "status": info["status"],
        "fallback": info.get("fallback", ""),
        "improvements": info.get("improvements", 0),
        "planner_s": info["time_s"] + build_s,
        "engine_s": info["time_s"],
        "build_s": build_s,
        "wall_s": wall_s,
        "cpu_s": cpu_s,
        "nodes": info["nodes"],
        "backtracks": info["backtracks"],
        "failed_resolvers": info.get("failed_resolvers"),
        "requested": requested,
        "served": requested - len(outcome.plan["unscheduled"]),
        "valid": not violations,
        "validate_s": validate_s,
        "nx_s": nx_s,
        "stn_timepoints": graph.number_of_nodes() if graph is not None else None,
        "stn_edges": graph.number_of_edges() if graph is not None else None,
    }


STATS = {"median": statistics.median, "min": min}


def repeated_run(data: dict[str, Any], time_limit: float, repeats: int,
                 stat: str) -> dict[str, Any]:
    """``one_day`` ``repeats`` times; each timing is the ``stat`` (median or min)
    of the runs (the search is deterministic: the counts are the same every
    time).  On a shared machine the minimum is the run least disturbed."""
    runs = [one_day(data, time_limit) for _ in range(repeats)]
    out = dict(runs[0])
    for key in ("planner_s", "engine_s", "build_s", "wall_s", "cpu_s", "validate_s", "nx_s"):
        vals = [r[key] for r in runs if r[key] is not None]
        out[key] = STATS[stat](vals) if vals else None
    out["valid"] = all(r["valid"] for r in runs)
    return out


def fit_exponent(xs: list[float], ys: list[float]) -> float | None:
    """Least-squares slope of log(y) against log(x)."""
    pts = [(math.log(x), math.log(y)) for x, y in zip(xs, ys) if x > 0 and y and y > 0]
    if len(pts) < 2:
        return None
    slope, _ = np.polyfit([p[0] for p in pts], [p[1] for p in pts], 1)
    return float(slope)


def summarise(preset: str, runs: list[dict[str, Any]]) -> dict[str, Any]:
    def med(key: str) -> float | None:
        vals = [r[key] for r in runs if r[key] is not None]
        return statistics.median(vals) if vals else None

    p = PRESETS[preset]
    return {
        "preset": preset,
        "requests": p.sessions + p.games,
        "days": len(runs),
        "planner_s": med("planner_s"),
        "planner_max_s": max(r["planner_s"] for r in runs),
        "engine_s": med("engine_s"),
        "build_s": med("build_s"),
        "wall_s": med("wall_s"),
        "cpu_s": med("cpu_s"),
        "nodes": med("nodes"),
        "ms_per_node": statistics.median(1000 * r["engine_s"] / r["nodes"] for r in runs),
        "validate_s": med("validate_s"),
        "nx_s": med("nx_s"),
        "served": sum(r["served"] for r in runs),
        "requested": sum(r["requested"] for r in runs),
        "all_valid": all(r["valid"] for r in runs),
        "statuses": sorted({r["status"] for r in runs}),
        "fallbacks": sorted({r["fallback"] for r in runs if r["fallback"]}),
        "improvement_rounds": sum(r["improvements"] for r in runs),
    }


def commit() -> str:
    try:
        out = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                             capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "src"],
                               capture_output=True, text=True, check=True).stdout.strip()
        return out.stdout.strip() + ("+dirty src" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        description="Growth of planning time with the size of the day (see the module docstring).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--presets", nargs="+", default=["paper", "s40", "s100", "s200", "s400"],
                   choices=sorted(PRESETS), help="generated presets, smallest first")
    p.add_argument("--seeds", nargs="+", type=int, default=[1, 2, 3], help="seeds of each preset")
    p.add_argument("--repeats", type=int, default=1, help="runs of each day")
    p.add_argument("--stat", choices=sorted(STATS), default="median",
                   help="how the repeats of one day are combined (min: the least disturbed "
                        "run, for a shared machine); days of a preset are then combined by "
                        "their median")
    p.add_argument("--time-limit", type=float, default=120.0,
                   help="plan_day time limit per day, seconds (the CLI's is 10; a day that "
                        "hits the limit is flagged, its time is then not a solving time)")
    p.add_argument("--json", metavar="FILE", help="also write the results as JSON to FILE")
    args = p.parse_args(argv)

    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"scale benchmark  {datetime.datetime.now().isoformat(timespec='seconds')}  "
          f"commit {commit()}")
    print(f"python {platform.python_version()}  networkx {nx.__version__}  "
          f"{platform.machine()}  cpus={os.cpu_count()}  load={load:.2f}  "
          f"seeds={args.seeds}  repeats={args.repeats} ({args.stat})  "
          f"time_limit={args.time_limit:g}s")
    one_day(json.loads(TINY.read_text()), args.time_limit)  # warm-up, not recorded

    days: dict[str, list[dict[str, Any]]] = {}
    print(f"\n  {'day':15} {'status':7} {'planner s':>9} {'engine s':>8} {'build s':>7} "
          f"{'cpu s':>7} {'nodes':>5} {'bt':>4} {'served':>7} {'valid':>5} {'val s':>7} "
          f"{'nx s':>7}")
    for preset in args.presets:
        days[preset] = []
        for seed in args.seeds:
            r = repeated_run(generate(preset, seed), args.time_limit, args.repeats, args.stat)
            days[preset].append(r)
            flag = f" ({r['fallback']})" if r["fallback"] else ""
            print(f"  {r['name']:15} {r['status']:7} {r['planner_s']:9.3f} {r['engine_s']:8.3f} "
                  f"{r['build_s']:7.3f} {r['cpu_s']:7.3f} {r['nodes']:5d} {r['backtracks']:4d} "
                  f"{r['served']:>3}/{r['requested']:<3} {r['valid']!s:>5} "
                  f"{r['validate_s']:7.4f} {r['nx_s'] or 0:7.4f}{flag}", flush=True)
    sums = [summarise(k, v) for k, v in days.items()]

    print(f"\nmedians over seeds {args.seeds}")
    print(f"  {'preset':6} {'req':>4} {'planner s':>9} {'max s':>7} {'engine s':>8} "
          f"{'build s':>7} {'cpu s':>7} {'nodes':>6} {'ms/node':>7} {'val s':>7} {'nx s':>7} "
          f"{'x val':>6} {'served':>9} {'valid':>5}")
    for s in sums:
        print(f"  {s['preset']:6} {s['requests']:4d} {s['planner_s']:9.3f} "
              f"{s['planner_max_s']:7.3f} {s['engine_s']:8.3f} {s['build_s']:7.3f} "
              f"{s['cpu_s']:7.3f} {s['nodes']:6.0f} {s['ms_per_node']:7.3f} "
              f"{s['validate_s']:7.4f} {s['nx_s'] or 0:7.4f} "
              f"{s['planner_s'] / s['validate_s']:6.1f} "
              f"{s['served']:>4}/{s['requested']:<4} {s['all_valid']!s:>5}")

    xs = [float(s["requests"]) for s in sums]
    exps = {key: fit_exponent(xs, [s[key] for s in sums])
            for key in ("planner_s", "engine_s", "build_s", "cpu_s", "nodes", "ms_per_node",
                        "validate_s", "nx_s")}
    labels = {"planner_s": "planner (engine + build)", "engine_s": "engine time_s",
              "build_s": "model build", "cpu_s": "plan_day CPU", "nodes": "search nodes",
              "ms_per_node": "engine ms per node", "validate_s": "baseline: validator",
              "nx_s": "baseline: networkx Bellman-Ford"}
    span = f"{sums[0]['preset']} -> {sums[-1]['preset']}"
    print(f"\nfitted exponents (least squares, log time vs log requests, {span})")
    for key, e in exps.items():
        print(f"  {labels[key]:32} {e:5.2f}" if e is not None else f"  {labels[key]:32}   -")

    s200 = next((s for s in sums if s["preset"] == "s200"), None)
    targets = [(f"planner exponent <= {TARGET_EXPONENT} ({span})",
                exps["planner_s"] is not None and exps["planner_s"] <= TARGET_EXPONENT,
                f"{exps['planner_s']:.2f}" if exps["planner_s"] is not None else "-")]
    if s200 is not None:
        targets.append((f"s200 day <= {TARGET_S200_S:g} s (every seed)",
                        s200["planner_max_s"] <= TARGET_S200_S,
                        f"median {s200['planner_s']:.3f} s, max {s200['planner_max_s']:.3f} s"))
    targets.append(("every plan valid", all(s["all_valid"] for s in sums),
                    ", ".join(f"{s['preset']} {s['all_valid']}" for s in sums)))
    limited = [r["name"] for runs in days.values() for r in runs
               if r["status"] != "solved" or r["fallback"]]
    load_end = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(f"\nload average at the end: {load_end[0]:.2f} (1 min), {load_end[1]:.2f} (5 min) "
          f"on {os.cpu_count()} cpus; wall times grow with it, CPU times much less")
    print("\ntargets:")
    for label, ok, value in targets:
        print(f"  [{'met' if ok else 'NOT MET'}] {label}: {value}")
    if limited:
        print(f"  note: hit the time limit / fell back (times are not solving times): "
              f"{', '.join(limited)}")

    if args.json:
        out = {"date": datetime.datetime.now().isoformat(timespec="seconds"),
               "commit": commit(), "python": platform.python_version(),
               "networkx": nx.__version__, "machine": platform.machine(),
               "cpus": os.cpu_count(), "load": load, "load_end": list(load_end),
               "args": vars(args),
               "days": days, "presets": sums, "exponents": exps,
               "baseline": "validator time on the same plan; networkx negative_edge_cycle "
                           "on the final STN distance graph",
               "targets": [{"target": t, "met": ok, "value": v} for t, ok, v in targets]}
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
        print(f"\nresults written to {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
