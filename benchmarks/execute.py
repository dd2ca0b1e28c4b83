#!/usr/bin/env python3
"""Benchmark execution: delays absorbed, disturbances repaired, replan latency.

Measured in one run (every executed day is also checked by the independent
validator, and every request must end done or failed with a reason):

(a) **Delays.** The paper day planned once, then executed ``--seeds`` times
    with ``--delays`` (default 5:0.3: on 30 % of moves and reminders, up to
    5 minutes more than planned): the share of runs with no replan (target
    >= 95 %), the share with every request done (target 100 %), delays
    absorbed per run.
(b) **Disturbances.** Each kind (blocked corridor, resident absent, docking
    failure, robot failure) on the paper day and on ``--days`` generated paper
    days, aimed at the plan (see ``domain.bench.aim``) with a robot, resident or
    corridor drawn from the day's seed: requests done against those the plan
    served, replans, and whether each was a repair or a replan from scratch.
(c) **Replan latency**, over every replan of (a) and (b): wall clock from the
    trigger to the new plan dispatched (target median <= 20 ms, max <= 100 ms;
    the published system took under 1 s), and its CPU time (this machine is
    shared: CPU time is the steadier figure).  Baseline in the same run: a
    plan of the whole day from scratch (``plan_day``), timed on the same days.

    python benchmarks/execute.py [--seeds 100] [--days 20] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import random
import statistics
import sys
import time
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from domain.bench.aim import KINDS, aimed_disturbance  # noqa: E402
from domain.execution.disturbances import Delays  # noqa: E402
from domain.execution.simulate import simulate_day  # noqa: E402
from domain.generate import generate  # noqa: E402
from domain.planning.planner import plan_day  # noqa: E402
from domain.scenario import parse_scenario  # noqa: E402
from domain.validate import validate  # noqa: E402

PAPER = ROOT / "examples" / "paper-day.json"


def check(data: dict[str, Any], trace: dict[str, Any]) -> None:
    """What every run must satisfy; a breach stops the benchmark."""
    violations = validate(data, trace)
    if violations:
        raise SystemExit(f"{data['name']}: executed day invalid: {violations[:3]}")
    for r in trace["requests"]:
        if r["status"] not in ("done", "failed") or (r["status"] == "failed" and not r["reason"]):
            raise SystemExit(f"{data['name']}: request {r} has no proper end")


def delays_part(seeds: int, spec: Delays) -> dict[str, Any]:
    data = json.loads(PAPER.read_text())
    s = parse_scenario(data)
    day = plan_day(s)
    runs = []
    for seed in range(seeds):
        trace = simulate_day(s, plan=day, delays=spec, seed=seed).trace
        check(data, trace)
        runs.append(trace)
    return {
        "runs": seeds,
        "no_replan_share": sum(not t["replans"] for t in runs) / seeds,
        "all_done_share": sum(all(r["status"] == "done" for r in t["requests"]) for t in runs)
        / seeds,
        "absorbed_median": statistics.median(t["summary"]["delays_absorbed"] for t in runs),
        "absorbed_max": max(t["summary"]["delays_absorbed"] for t in runs),
        "replans": [r for t in runs for r in t["replans"]],
    }


def days(n: int) -> list[dict[str, Any]]:
    return [json.loads(PAPER.read_text())] + [generate("paper", seed) for seed in range(1, n + 1)]


def disturbance_part(n_days: int) -> dict[str, Any]:
    out: dict[str, Any] = {}
    base: list[float] = []
    for kind in KINDS:
        row = Counter()
        replans: list[dict[str, Any]] = []
        for data in days(n_days):
            s = parse_scenario(data)
            t0 = time.perf_counter()
            day = plan_day(s)
            base.append(time.perf_counter() - t0)
            rng = random.Random(f"{data['name']}:{kind}")
            hit = aimed_disturbance(kind, s, day.plan, rng)
            trace = simulate_day(s, plan=day, disturbances=[hit]).trace
            check(data, trace)
            served = len(day.plan["activities"]) and (
                len(s.telepresence) + len(s.bingo) - len(day.plan["unscheduled"])
            )
            row["planned"] += served
            row["done"] += sum(r["status"] == "done" for r in trace["requests"])
            row["days"] += 1
            row["days_with_replan"] += bool(trace["replans"])
            replans += trace["replans"]
        row["replans"] = len(replans)
        row["repaired"] = sum(r["method"] == "repaired" for r in replans)
        out[kind] = {"counts": dict(row), "replans": replans}
    out["baseline_plan_s"] = base
    return out


def latency(replans: list[dict[str, Any]]) -> dict[str, float]:
    wall = [r["latency_s"] * 1000 for r in replans]
    cpu = [r.get("cpu_s", 0.0) * 1000 for r in replans]
    if not wall:
        return {"n": 0}
    return {
        "n": len(wall),
        "wall_median_ms": round(statistics.median(wall), 2),
        "wall_p90_ms": round(statistics.quantiles(wall, n=10)[-1], 2) if len(wall) > 1 else wall[0],
        "wall_max_ms": round(max(wall), 2),
        "cpu_median_ms": round(statistics.median(cpu), 2),
        "cpu_max_ms": round(max(cpu), 2),
    }


def report(delay: dict[str, Any], dist: dict[str, Any], spec: Delays) -> dict[str, Any]:
    print(f"(a) paper day, delays {spec.max_minutes:g}:{spec.fraction:g}, {delay['runs']} seeds")
    print(f"    runs with no replan      {delay['no_replan_share']:.0%}   (target >= 95%)")
    print(f"    runs with every request  {delay['all_done_share']:.0%}   (target 100%)")
    print(f"    delays absorbed per run  median {delay['absorbed_median']}, max {delay['absorbed_max']}")
    print("(b) disturbances on the paper day and generated paper days")
    print(f"    {'kind':18} {'days':>4} {'replanned':>9} {'done/planned':>13} {'replans':>7} {'repaired':>8}")
    every = list(delay["replans"])
    for kind in KINDS:
        c = dist[kind]["counts"]
        every += dist[kind]["replans"]
        print(
            f"    {kind:18} {c['days']:>4} {c['days_with_replan']:>9} "
            f"{c['done']:>6}/{c['planned']:<6} {c['replans']:>7} {c['repaired']:>8}"
        )
    lat = latency(every)
    base = dist["baseline_plan_s"]
    print(f"(c) replan latency over {lat['n']} replans (targets: median <= 20 ms, max <= 100 ms)")
    print(
        f"    wall median {lat['wall_median_ms']} ms, p90 {lat['wall_p90_ms']} ms, "
        f"max {lat['wall_max_ms']} ms; CPU median {lat['cpu_median_ms']} ms, "
        f"max {lat['cpu_max_ms']} ms"
    )
    med = statistics.median(base) * 1000
    print(f"    baseline: planning a whole day from scratch, median {med:.1f} ms over {len(base)}")
    print(f"    replan median / from-scratch median: {lat['wall_median_ms'] / med:.2f}")
    return {"delays": {k: v for k, v in delay.items() if k != "replans"}, "latency": lat,
            "disturbances": {k: dist[k]["counts"] for k in KINDS},
            "baseline_plan_median_ms": round(med, 2), "python": platform.python_version()}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--seeds", type=int, default=100, help="delayed runs of the paper day")
    ap.add_argument("--days", type=int, default=20, help="generated paper days per disturbance")
    ap.add_argument("--delays", default="5:0.3", help="MAX_MIN:FRACTION (default 5:0.3)")
    ap.add_argument("--json", metavar="FILE")
    args = ap.parse_args(argv)
    mx, fr = (float(x) for x in args.delays.split(":"))
    spec = Delays(mx, fr)
    out = report(delays_part(args.seeds, spec), disturbance_part(args.days), spec)
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
