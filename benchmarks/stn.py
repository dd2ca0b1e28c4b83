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

from timelines.stn import STN, Inconsistent  # noqa: E402

INF = math.inf
HORIZON = 12 * 3600  # seconds

TARGET_N = 3000
TARGET_ADD_US = 10.0
TARGET_RATIO = 1000.0
TARGET_ROLLBACK_US = 0.5


class BenchError(RuntimeError):
    """The STN gave a wrong answer during the benchmark."""


# --------------------------------------------------------------------------
# the day
# --------------------------------------------------------------------------


def default_robots(n: int) -> int:
    activities = (n - 1) // 2
    return max(2, min(10, activities // 100))


def make_day(n: int, robots: int, rng: random.Random):
    """Plan a day: returns (activity table, list of sync specs).

    activities[r][k] = dict(d, slack, travel, start_w, end_w, window)
    Every constraint generated later is satisfied by the witness times.
    """
    total = (n - 1) // 2
    per = [total // robots + (1 if r < total % robots else 0) for r in range(robots)]
    kmax = max(per)
    slot = HORIZON // kmax
    if slot < 20:
        raise SystemExit(f"n={n} with {robots} robots leaves {slot} s per activity; add robots")
    # equal-start syncs: same slot index on two robots, same witness start
    jitter = [[rng.randint(0, (3 * slot) // 10) for _ in range(per[r])] for r in range(robots)]
    syncs = []
    used = set()
    n_sync = max(1, total // 20)
    for _ in range(n_sync * 4):
        if len(syncs) >= n_sync:
            break
        r1, r2 = rng.sample(range(robots), 2)
        kind = rng.random()
        if kind < 0.5:
            k = rng.randrange(min(per[r1], per[r2]))
            if (r1, k) in used or (r2, k) in used:
                continue
            used.update({(r1, k), (r2, k)})
            jitter[r2][k] = jitter[r1][k]
            syncs.append(("equal", r1, k, r2, k))
        else:
            k1 = rng.randrange(per[r1])
            k2 = k1 + rng.randint(1, 3)
            if k2 >= per[r2]:
                continue
            syncs.append(("before", r1, k1, r2, k2))
    acts = []
    for r in range(robots):
        row = []
        for k in range(per[r]):
            d_w = rng.randint(max(1, slot // 10), slot // 2)  # witness duration
            d = rng.randint(max(1, d_w - slot // 10), d_w)
            slack = (d_w - d) + rng.randint(0, slot // 10)
            travel = rng.randint(0, slot // 5)
            s_w = k * slot + jitter[r][k]
            e_w = s_w + d_w
            window = None
            if rng.random() < 0.3:
                release = max(0, s_w - rng.randint(0, 2 * slot))
                deadline = min(HORIZON, e_w + rng.randint(0, 2 * slot))
                window = (release, deadline)
            row.append(dict(d=d, slack=slack, travel=travel, s_w=s_w, e_w=e_w, window=window))
        acts.append(row)
    return acts, syncs, slot


def build_ops(n: int, robots: int, rng: random.Random, order: str):
    """The day as an operation list: ('tp', key) and ('c', ku, kv, lo, hi) items.

    Keys are ('o',) for the origin or (r, k, 's'|'e').  In 'chrono' order the
    timepoints and constraints come slot by slot, as a planner adds them;
    'shuffled' creates all timepoints first, then adds constraints in random
    order.
    """
    acts, syncs, slot = make_day(n, robots, rng)
    O = ("o",)
    END = ("end",)
    # an even n gets one more timepoint: the end of the day, fixed at the horizon
    extra = (n - 1) % 2 == 1
    per_slot_tps = {0: [END]} if extra else {}
    per_slot_cons = {0: [(O, END, HORIZON, HORIZON)]} if extra else {}
    for r, row in enumerate(acts):
        for k, a in enumerate(row):
            s, e = (r, k, "s"), (r, k, "e")
            per_slot_tps.setdefault(k, []).extend([s, e])
            cons = per_slot_cons.setdefault(k, [])
            cons.append((s, e, a["d"], a["d"] + a["slack"]))
            if k > 0:
                cons.append(((r, k - 1, "e"), s, row[k - 1]["travel"], INF))
            else:
                cons.append((O, s, 0, INF))
            if k == len(row) - 1:
                cons.append((O, e, -INF, HORIZON))
                if extra:
                    cons.append((e, END, 0, INF))
            if a["window"] is not None:
                release, deadline = a["window"]
                cons.append((O, s, release, INF))
                cons.append((O, e, -INF, deadline))
    for kind, r1, k1, r2, k2 in syncs:
        if kind == "equal":
            per_slot_cons[k1].append(((r1, k1, "s"), (r2, k2, "s"), 0, 0))
        else:
            per_slot_cons[max(k1, k2)].append(((r1, k1, "e"), (r2, k2, "s"), 0, INF))
    ops = []
    if order == "chrono":
        for k in sorted(per_slot_tps):
            ops.extend(("tp", key) for key in per_slot_tps[k])
            ops.extend(("c",) + c for c in per_slot_cons[k])
    else:
        for k in sorted(per_slot_tps):
            ops.extend(("tp", key) for key in per_slot_tps[k])
        cons = [c for k in sorted(per_slot_cons) for c in per_slot_cons[k]]
        rng.shuffle(cons)
        ops.extend(("c",) + c for c in cons)
    return ops, acts, syncs


# --------------------------------------------------------------------------
# one measured run
# --------------------------------------------------------------------------


def _dur(r, k):
    return ((r, k, "s"), (r, k, "e"))


def _gap(r, k):
    """The gap constraint from activity k-1 to activity k of robot r."""
    return ((r, k - 1, "e"), (r, k, "s"))


def inconsistent_candidate(stn, ids, added, acts, syncs, rng, turn):
    """A constraint that is surely inconsistent with what has been added so far.

    ``added`` holds the (key_u, key_v) pairs of the constraints already posted,
    so only complete chains are used.
    """
    kinds = ["chain", "bound", "sync"]
    for attempt in range(6):
        kind = kinds[(turn + attempt) % 3]
        if kind == "chain":
            for _ in range(10):
                r = rng.randrange(len(acts))
                k2 = rng.randrange(len(acts[r]))
                if _dur(r, k2) in added:
                    break
            else:
                continue
            k1, want = k2, rng.randint(0, 20)
            while k2 - k1 < want and k1 > 0 and _gap(r, k1) in added and _dur(r, k1 - 1) in added:
                k1 -= 1
            # start of k1 no earlier than end of k2: the chain says end(k2) > start(k1)
            return "chain", ids[(r, k2, "e")], ids[(r, k1, "s")], 0, INF
        if kind == "bound":
            built = [key for key in ids if len(key) == 3]
            x = ids[rng.choice(built)]
            e = stn.earliest(x)
            if e == -INF:
                continue
            return "bound", 0, x, -INF, int(e) - 1 - rng.randint(0, 50)
        if kind == "sync":
            cands = [
                (r1, k, r2)
                for kd, r1, k, r2, _ in syncs
                if kd == "equal"
                and ((r1, k, "s"), (r2, k, "s")) in added
                and _dur(r2, k) in added
            ]
            if not cands:
                continue
            r1, k, r2 = rng.choice(cands)
            later, want = k, rng.randint(0, 5)
            while (later - k < want and later + 1 < len(acts[r2])
                   and _gap(r2, later + 1) in added and _dur(r2, later + 1) in added):
                later += 1
            # r1's activity k starts no earlier than the end of r2's activity
            # `later`; but r2's k starts together with r1's k, and r2's chain
            # puts the end of `later` strictly after that start.
            return "sync", ids[(r2, later, "e")], ids[(r1, k, "s")], 0, INF
    return None


def snapshot_some(stn, rng, k=20):
    n = stn.num_timepoints
    pts = sorted({0, n - 1, *(rng.randrange(n) for _ in range(k))})
    return stn.num_timepoints, [(p, stn.earliest(p), stn.latest(p)) for p in pts]


def one_run(n, robots, seed, order, bad_every, baseline_repeats, rollback_repeats):
    rng = random.Random(seed)
    ops, acts, syncs = build_ops(n, robots, rng, order)
    check_rng = random.Random(seed + 1)
    gc.collect()
    stn = STN()
    mark = stn.checkpoint()
    trail0 = getattr(stn, "trail_length", None)
    ids = {("o",): stn.origin}
    good_ns, bad_ns = [], []
    added = set()  # (key_u, key_v) of the constraints posted so far
    edges = {}  # tightest distance-graph edges of the accepted constraints
    calls = 1  # the origin-only network; counts add_timepoint + accepted add_constraint
    clock = time.perf_counter_ns
    bad_kinds = {}
    for op in ops:
        if op[0] == "tp":
            ids[op[1]] = stn.add_timepoint()
            calls += 1
            continue
        _, ku, kv, lo, hi = op
        u, v = ids[ku], ids[kv]
        t0 = clock()
        try:
            stn.add_constraint(u, v, lo, hi)
        except Inconsistent as err:
            raise BenchError(f"consistent constraint {ku}->{kv} [{lo}, {hi}] rejected: {err}")
        t1 = clock()
        good_ns.append(t1 - t0)
        calls += 1
        added.add((ku, kv))
        for a, b, w in ((u, v, hi), (v, u, -lo)):
            if w != INF and w < edges.get((a, b), INF):
                edges[(a, b)] = w
        if bad_every and len(good_ns) % bad_every == 0:
            cand = inconsistent_candidate(stn, ids, added, acts, syncs, rng, len(bad_ns))
            if cand is not None:
                kind, bu, bv, blo, bhi = cand
                before = snapshot_some(stn, check_rng)
                t0 = clock()
                try:
                    stn.add_constraint(bu, bv, blo, bhi)
                except Inconsistent:
                    t1 = clock()
                else:
                    raise BenchError(
                        f"inconsistent {kind} constraint {bu}->{bv} [{blo}, {bhi}] accepted")
                bad_ns.append(t1 - t0)
                bad_kinds[kind] = bad_kinds.get(kind, 0) + 1
                pts = [p for p, _, _ in before[1]]
                after = (stn.num_timepoints, [(p, stn.earliest(p), stn.latest(p)) for p in pts])
                if after != before:
                    raise BenchError(f"rejected {kind} constraint changed the network")

    n_tp = stn.num_timepoints
    # check the final bounds against networkx (untimed)
    g = nx.DiGraph()
    g.add_nodes_from(range(n_tp))
    g.add_weighted_edges_from((a, b, w) for (a, b), w in edges.items())
    lat = nx.single_source_bellman_ford_path_length(g, 0)
    ear = nx.single_source_bellman_ford_path_length(g.reverse(copy=True), 0)
    for x in range(n_tp):
        if stn.latest(x) != lat.get(x, INF) or stn.earliest(x) != (-ear[x] if x in ear else -INF):
            raise BenchError(f"bounds of timepoint {x} differ from Bellman-Ford")

    # from-scratch baselines on the same final graph, same run
    nec, ssbf = [], []
    for _ in range(baseline_repeats):
        t0 = clock()
        neg = nx.negative_edge_cycle(g, weight="weight")
        t1 = clock()
        nx.single_source_bellman_ford_path_length(g, 0, weight="weight")
        t2 = clock()
        if neg:
            raise BenchError("networkx finds the final day inconsistent")
        nec.append(t1 - t0)
        ssbf.append(t2 - t1)

    # rollback everything to the empty network; then rebuild the same day on
    # the same STN (adds untimed) and roll back again, for more samples
    rb_ns, rb_changes = [], []
    unit = "trail entries" if trail0 is not None else "add calls"
    for again in range(rollback_repeats):
        if again:
            ids = {("o",): stn.origin}
            for op in ops:
                if op[0] == "tp":
                    ids[op[1]] = stn.add_timepoint()
                else:
                    stn.add_constraint(ids[op[1]], ids[op[2]], op[3], op[4])
            if stn.num_timepoints != n_tp:
                raise BenchError("rebuild after rollback gave a different network")
        trail1 = getattr(stn, "trail_length", None)
        t0 = clock()
        stn.rollback(mark)
        t1 = clock()
        if stn.num_timepoints != 1:
            raise BenchError("rollback to the empty-network mark left timepoints behind")
        rb_ns.append(t1 - t0)
        rb_changes.append(trail1 - trail0 if trail0 is not None else calls - 1)
    return dict(
        n=n_tp,
        robots=robots,
        adds=len(good_ns),
        bad_adds=len(bad_ns),
        bad_kinds=bad_kinds,
        add_ns=good_ns,
        bad_ns=bad_ns,
        rollback_ns=rb_ns,
        changes=rb_changes,
        changes_unit=unit,
        negcycle_ns=statistics.median(nec),
        ssbf_ns=statistics.median(ssbf),
    )


# --------------------------------------------------------------------------
# driver
# --------------------------------------------------------------------------


def measure(n, repeats, seed, order, bad_every, baseline_repeats, rollback_repeats, robots):
    runs = [
        one_run(n, robots, seed + 1000 * i, order, bad_every, baseline_repeats, rollback_repeats)
        for i in range(repeats)
    ]
    add_all = [x for r in runs for x in r["add_ns"]]
    bad_all = [x for r in runs for x in r["bad_ns"]]
    med_add_us = statistics.median(add_all) / 1e3
    per_run_add_us = [statistics.median(r["add_ns"]) / 1e3 for r in runs]
    rb_us = [t / 1e3 / max(1, c) for r in runs for t, c in zip(r["rollback_ns"], r["changes"])]
    nec_us = statistics.median(r["negcycle_ns"] for r in runs) / 1e3
    ssbf_us = statistics.median(r["ssbf_ns"] for r in runs) / 1e3
    return dict(
        n=runs[0]["n"],
        robots=robots,
        repeats=repeats,
        order=order,
        adds_per_run=runs[0]["adds"],
        bad_adds_per_run=runs[0]["bad_adds"],
        bad_kinds=runs[0]["bad_kinds"],
        add_median_us=med_add_us,
        add_p90_us=(statistics.quantiles(add_all, n=10)[-1] / 1e3
                    if len(add_all) > 1 else med_add_us),
        add_median_us_per_run=per_run_add_us,
        add_mean_us=statistics.fmean(add_all) / 1e3,
        bad_add_median_us=statistics.median(bad_all) / 1e3 if bad_all else None,
        rollback_changes=statistics.median(c for r in runs for c in r["changes"]),
        rollback_changes_unit=runs[0]["changes_unit"],
        rollback_us_total=statistics.median(t for r in runs for t in r["rollback_ns"]) / 1e3,
        rollback_us_per_change=statistics.median(rb_us),
        rollback_us_per_change_min=min(rb_us),
        rollback_us_per_change_max=max(rb_us),
        rollback_samples=len(rb_us),
        baseline_negcycle_us=nec_us,
        baseline_ssbf_us=ssbf_us,
        ratio_negcycle=nec_us / med_add_us,
        ratio_ssbf=ssbf_us / med_add_us,
    )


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
