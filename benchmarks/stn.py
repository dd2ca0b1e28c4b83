#!/usr/bin/env python3
"""Benchmark timelines.stn on day-shaped networks.

A day: R robots, each a chain of activities (an activity is a start and an end
timepoint with duration in [d, d + slack]; consecutive activities of a robot are
separated by a gap >= the travel time), release / deadline windows on some
activities (constraints to the origin), a 12 h horizon (in seconds), and
cross-robot synchronisations (equal starts, or "a ends before b starts").  All
constraints are drawn around a hidden witness schedule, so the day is
consistent; deliberately inconsistent constraints are interleaved and timed
separately.

Measured in one run, for each size n (number of timepoints):

* add: median microseconds per consistent ``add_constraint`` while building;
* bad add: median microseconds per rejected (inconsistent) ``add_constraint``;
* rollback: checkpoint on the empty network, build, roll back; microseconds per
  undone change (``stn.trail_length`` if the STN has it, else per add call);
* baseline: networkx from scratch on the final graph (``negative_edge_cycle``,
  the from-scratch consistency answer; ``single_source_bellman_ford`` from the
  origin is reported too), and the ratio baseline / median add.

Targets (from the issue) are evaluated at n = 3000.
"""

import argparse
import datetime
import gc
import json
import math
import os
import platform
import random
import statistics
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

import networkx as nx  # noqa: E402

# The day, the timed build and the figures live in the package (the `stn` suite of
# `timelines bench` runs them too); this script prints them and checks the targets.
from domain.bench.stnbench import default_robots, measure, one_run  # noqa: E402

TARGET_N = 3000
TARGET_ADD_US = 10.0
TARGET_RATIO = 1000.0
TARGET_ROLLBACK_US = 0.5


def fmt(x, digits=2):
    return "-" if x is None else f"{x:.{digits}f}"


def print_table(results):
    cols = [
        ("n", lambda r: str(r["n"])),
        ("robots", lambda r: str(r["robots"])),
        ("adds", lambda r: str(r["adds_per_run"])),
        ("add med µs", lambda r: fmt(r["add_median_us"])),
        ("add p90 µs", lambda r: fmt(r["add_p90_us"])),
        ("add mean µs", lambda r: fmt(r["add_mean_us"])),
        ("bad adds", lambda r: str(r["bad_adds_per_run"])),
        ("bad med µs", lambda r: fmt(r["bad_add_median_us"])),
        ("undone", lambda r: f"{r['rollback_changes']:.0f}"),
        ("rb µs/chg", lambda r: fmt(r["rollback_us_per_change"], 3)),
        ("rb min-max", lambda r: "%.2f-%.2f" % (r["rollback_us_per_change_min"],
                                                 r["rollback_us_per_change_max"])),
        ("negcycle ms", lambda r: fmt(r["baseline_negcycle_us"] / 1e3)),
        ("ratio", lambda r: f"{r['ratio_negcycle']:.0f}x"),
        ("ssbf ms", lambda r: fmt(r["baseline_ssbf_us"] / 1e3)),
        ("ratio", lambda r: f"{r['ratio_ssbf']:.0f}x"),
    ]
    rows = [[c[0] for c in cols]] + [[c[1](r) for c in cols] for r in results]
    widths = [max(len(row[i]) for row in rows) for i in range(len(cols))]
    for j, row in enumerate(rows):
        print("  ".join(cell.rjust(w) for cell, w in zip(row, widths)))
        if j == 0:
            print("  ".join("-" * w for w in widths))


def targets(results):
    at = [r for r in results if r["n"] == TARGET_N]
    if not at:
        return None, [f"  n={TARGET_N} not measured; targets not evaluated"]
    r = at[0]
    checks = [
        ("add <= %g µs at n=%d" % (TARGET_ADD_US, TARGET_N), r["add_median_us"], TARGET_ADD_US,
         r["add_median_us"] <= TARGET_ADD_US, "%.2f µs"),
        ("from-scratch / add >= %gx at n=%d" % (TARGET_RATIO, TARGET_N), r["ratio_negcycle"],
         TARGET_RATIO, r["ratio_negcycle"] >= TARGET_RATIO, "%.0fx"),
        ("rollback <= %g µs per undone change" % TARGET_ROLLBACK_US, r["rollback_us_per_change"],
         TARGET_ROLLBACK_US, r["rollback_us_per_change"] <= TARGET_ROLLBACK_US, "%.3f µs"),
    ]
    lines = [
        f"  {'MET    ' if ok else 'NOT MET'}  {label}: measured {form % val}"
        for label, val, _, ok, form in checks
    ]
    table = [dict(target=label, measured=val, limit=lim, met=ok)
             for label, val, lim, ok, _ in checks]
    return table, lines


def main(argv=None):
    p = argparse.ArgumentParser(
        description="Benchmark timelines.stn on day-shaped networks (see module docstring).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--sizes", type=int, nargs="+", default=[200, 1000, 3000],
                   help="numbers of timepoints (origin included)")
    p.add_argument("--repeats", type=int, default=5, help="builds per size (medians are reported)")
    p.add_argument("--seed", type=int, default=1, help="random seed of the generated days")
    p.add_argument("--robots", type=int, default=None,
                   help="robots per day (default: (n-1)/2/100, clamped to 2..10)")
    p.add_argument("--order", choices=["chrono", "shuffled"], default="chrono",
                   help="constraint order: slot by slot, or all timepoints then random order")
    p.add_argument("--bad-every", type=int, default=25,
                   help="try one inconsistent constraint after every N consistent ones (0: never)")
    p.add_argument("--baseline-repeats", type=int, default=3,
                   help="networkx from-scratch runs per build (median)")
    p.add_argument("--rollback-repeats", type=int, default=5,
                   help="full rollbacks per build (the day is rebuilt untimed in between)")
    p.add_argument("--json", metavar="OUT", help="also write the results as JSON to OUT")
    args = p.parse_args(argv)

    print(f"timelines.stn benchmark  {datetime.datetime.now().isoformat(timespec='seconds')}")
    print(f"python {platform.python_version()}  networkx {nx.__version__}  "
          f"{platform.machine()}  cpus={os.cpu_count()}  order={args.order}  "
          f"repeats={args.repeats}")
    # warm-up: one small build, not recorded
    one_run(201, 2, args.seed - 1, args.order, args.bad_every, 1, 1)
    results = []
    for n in args.sizes:
        robots = args.robots or default_robots(n)
        r = measure(n, args.repeats, args.seed, args.order, args.bad_every,
                    args.baseline_repeats, args.rollback_repeats, robots)
        results.append(r)
    print()
    print_table(results)
    print()
    unit = results[0]["rollback_changes_unit"]
    print(f"rollback: µs per undone change, changes counted as {unit}"
          + ("" if unit == "trail entries" else " (the STN has no trail_length)"))
    print("ratio: networkx from-scratch time on the final graph / median add time "
          "(negative_edge_cycle; ssbf = single_source_bellman_ford from the origin)")
    checks, lines = targets(results)
    print("targets:")
    for line in lines:
        print(line)
    if args.json:
        out = dict(
            date=datetime.datetime.now().isoformat(timespec="seconds"),
            python=platform.python_version(),
            networkx=nx.__version__,
            machine=platform.machine(),
            cpus=os.cpu_count(),
            args=vars(args),
            results=results,
            targets=checks,
        )
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
