"""The STN micro-benchmarks: ``timelines.stn`` timed on day-shaped networks.

A day: R robots, each a chain of activities (an activity is a start and an end
timepoint with duration in [d, d + slack]; consecutive activities of a robot are
separated by a gap >= the travel time), release / deadline windows on some
activities (constraints to the origin), a 12 h horizon (in seconds), and
cross-robot synchronisations (equal starts, or "a ends before b starts").  All
constraints are drawn around a hidden witness schedule, so the day is
consistent; deliberately inconsistent constraints are interleaved and timed
separately.

:func:`measure` gives, for a size n (number of timepoints): the median
microseconds per consistent ``add_constraint`` while building, per rejected one,
per change undone by a rollback, and networkx from scratch on the final graph
(the baseline), with their ratio.  It checks, untimed, that the final bounds equal
Bellman-Ford's and that every rejected add left the network unchanged, raising
:class:`BenchError` otherwise.  ``benchmarks/stn.py`` prints these figures; the
``stn`` suite of ``timelines bench`` records them.
"""

from __future__ import annotations

import gc
import math
import random
import statistics
import time
from typing import Any

import networkx as nx

from timelines.stn import STN, Inconsistent

__all__ = ["HORIZON", "BenchError", "build_ops", "default_robots", "make_day", "measure"]

INF = math.inf
HORIZON = 12 * 3600  # seconds
ORIGIN = ("o",)
END = ("end",)

Key = tuple[Any, ...]
Op = tuple[Any, ...]


class BenchError(RuntimeError):
    """The STN gave a wrong answer during the benchmark."""


def default_robots(n: int) -> int:
    """Robots of a day of ``n`` timepoints: one per 100 activities, 2 to 10."""
    activities = (n - 1) // 2
    return max(2, min(10, activities // 100))


def _syncs(
    per: list[int], robots: int, jitter: list[list[int]], rng: random.Random
) -> list[tuple[Any, ...]]:
    """Cross-robot synchronisations on about 5 % of the activities; an equal-start one
    gives both activities the same witness start (it edits ``jitter``)."""
    total = sum(per)
    syncs: list[tuple[Any, ...]] = []
    used: set[tuple[int, int]] = set()
    n_sync = max(1, total // 20)
    for _ in range(n_sync * 4):
        if len(syncs) >= n_sync:
            break
        r1, r2 = rng.sample(range(robots), 2)
        if rng.random() < 0.5:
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
    return syncs


def _activity(k: int, slot: int, jitter: int, rng: random.Random) -> dict[str, Any]:
    """The k-th activity of a robot, drawn around its witness start and end."""
    d_w = rng.randint(max(1, slot // 10), slot // 2)  # witness duration
    d = rng.randint(max(1, d_w - slot // 10), d_w)
    slack = (d_w - d) + rng.randint(0, slot // 10)
    travel = rng.randint(0, slot // 5)
    s_w = k * slot + jitter
    e_w = s_w + d_w
    window = None
    if rng.random() < 0.3:
        release = max(0, s_w - rng.randint(0, 2 * slot))
        deadline = min(HORIZON, e_w + rng.randint(0, 2 * slot))
        window = (release, deadline)
    return {"d": d, "slack": slack, "travel": travel, "s_w": s_w, "e_w": e_w, "window": window}


def make_day(
    n: int, robots: int, rng: random.Random
) -> tuple[list[list[dict[str, Any]]], list[tuple[Any, ...]], int]:
    """A day: (activity table, sync specs, slot length); ``activities[r][k]`` holds d,
    slack, travel, the witness times and an optional window.  Every constraint
    generated later is satisfied by the witness times."""
    total = (n - 1) // 2
    per = [total // robots + (1 if r < total % robots else 0) for r in range(robots)]
    slot = HORIZON // max(per)
    if slot < 20:
        raise ValueError(f"n={n} with {robots} robots leaves {slot} s per activity; add robots")
    jitter = [[rng.randint(0, (3 * slot) // 10) for _ in range(per[r])] for r in range(robots)]
    syncs = _syncs(per, robots, jitter, rng)
    acts = [[_activity(k, slot, jitter[r][k], rng) for k in range(per[r])] for r in range(robots)]
    return acts, syncs, slot


def _robot_constraints(
    acts: list[list[dict[str, Any]]], extra: bool
) -> tuple[dict[int, list[Key]], dict[int, list[Op]]]:
    """Timepoints and constraints of the robots' chains, slot by slot."""
    tps: dict[int, list[Key]] = {0: [END]} if extra else {}
    cons: dict[int, list[Op]] = {0: [(ORIGIN, END, HORIZON, HORIZON)]} if extra else {}
    for r, row in enumerate(acts):
        for k, a in enumerate(row):
            s, e = (r, k, "s"), (r, k, "e")
            tps.setdefault(k, []).extend([s, e])
            here = cons.setdefault(k, [])
            here.append((s, e, a["d"], a["d"] + a["slack"]))
            if k > 0:
                here.append(((r, k - 1, "e"), s, row[k - 1]["travel"], INF))
            else:
                here.append((ORIGIN, s, 0, INF))
            if k == len(row) - 1:
                here.append((ORIGIN, e, -INF, HORIZON))
                if extra:
                    here.append((e, END, 0, INF))
            if a["window"] is not None:
                release, deadline = a["window"]
                here.append((ORIGIN, s, release, INF))
                here.append((ORIGIN, e, -INF, deadline))
    return tps, cons


def build_ops(
    n: int, robots: int, rng: random.Random, order: str
) -> tuple[list[Op], list[list[dict[str, Any]]], list[tuple[Any, ...]]]:
    """The day as an operation list: ``('tp', key)`` and ``('c', ku, kv, lo, hi)`` items.

    Keys are ``('o',)`` for the origin or ``(r, k, 's'|'e')``.  In ``chrono`` order the
    timepoints and constraints come slot by slot, as a planner adds them;
    ``shuffled`` creates all timepoints first, then adds constraints in random order.
    An even n gets one more timepoint: the end of the day, fixed at the horizon.
    """
    acts, syncs, _ = make_day(n, robots, rng)
    tps, cons = _robot_constraints(acts, extra=(n - 1) % 2 == 1)
    for kind, r1, k1, r2, k2 in syncs:
        if kind == "equal":
            cons[k1].append(((r1, k1, "s"), (r2, k2, "s"), 0, 0))
        else:
            cons[max(k1, k2)].append(((r1, k1, "e"), (r2, k2, "s"), 0, INF))
    ops: list[Op] = []
    if order == "chrono":
        for k in sorted(tps):
            ops.extend(("tp", key) for key in tps[k])
            ops.extend(("c", *c) for c in cons[k])
    else:
        for k in sorted(tps):
            ops.extend(("tp", key) for key in tps[k])
        shuffled = [c for k in sorted(cons) for c in cons[k]]
        rng.shuffle(shuffled)
        ops.extend(("c", *c) for c in shuffled)
    return ops, acts, syncs


def _dur(r: int, k: int) -> tuple[Key, Key]:
    return ((r, k, "s"), (r, k, "e"))


def _gap(r: int, k: int) -> tuple[Key, Key]:
    """The gap constraint from activity k-1 to activity k of robot r."""
    return ((r, k - 1, "e"), (r, k, "s"))


def _chain(ids: dict[Key, int], added: set[Any], acts: list[Any], rng: random.Random) -> Op | None:
    """A chain of a robot reversed: the start of k1 no earlier than the end of k2."""
    for _ in range(10):
        r = rng.randrange(len(acts))
        k2 = rng.randrange(len(acts[r]))
        if _dur(r, k2) in added:
            break
    else:
        return None
    k1, want = k2, rng.randint(0, 20)
    while k2 - k1 < want and k1 > 0 and _gap(r, k1) in added and _dur(r, k1 - 1) in added:
        k1 -= 1
    return "chain", ids[(r, k2, "e")], ids[(r, k1, "s")], 0, INF


def _sync(
    ids: dict[Key, int], added: set[Any], acts: list[Any], syncs: list[Any], rng: random.Random
) -> Op | None:
    """r1's activity k starts no earlier than the end of r2's activity ``later``; but
    r2's k starts together with r1's k, and r2's chain puts that end after the start."""
    cands = [
        (r1, k, r2)
        for kd, r1, k, r2, _ in syncs
        if kd == "equal" and ((r1, k, "s"), (r2, k, "s")) in added and _dur(r2, k) in added
    ]
    if not cands:
        return None
    r1, k, r2 = rng.choice(cands)
    later, want = k, rng.randint(0, 5)
    while (
        later - k < want
        and later + 1 < len(acts[r2])
        and _gap(r2, later + 1) in added
        and _dur(r2, later + 1) in added
    ):
        later += 1
    return "sync", ids[(r2, later, "e")], ids[(r1, k, "s")], 0, INF


def inconsistent_candidate(
    stn: STN,
    ids: dict[Key, int],
    added: set[Any],
    acts: list[Any],
    syncs: list[Any],
    rng: random.Random,
    turn: int,
) -> Op | None:
    """A constraint surely inconsistent with what has been added so far (``added``
    holds the (key_u, key_v) pairs posted, so only complete chains are used)."""
    kinds = ["chain", "bound", "sync"]
    for attempt in range(6):
        kind = kinds[(turn + attempt) % 3]
        if kind == "chain":
            found = _chain(ids, added, acts, rng)
        elif kind == "bound":
            x = ids[rng.choice([key for key in ids if len(key) == 3])]
            e = stn.earliest(x)
            found = None if e == -INF else ("bound", 0, x, -INF, int(e) - 1 - rng.randint(0, 50))
        else:
            found = _sync(ids, added, acts, syncs, rng)
        if found is not None:
            return found
    return None


def _snapshot(stn: STN, rng: random.Random, k: int = 20) -> tuple[int, list[Any]]:
    n = stn.num_timepoints
    pts = sorted({0, n - 1, *(rng.randrange(n) for _ in range(k))})
    return stn.num_timepoints, [(p, stn.earliest(p), stn.latest(p)) for p in pts]


class _Build:
    """One timed build of a day on a fresh STN: what it measured and what it added."""

    def __init__(
        self, ops: list[Op], acts: list[Any], syncs: list[Any], rng: random.Random, seed: int
    ) -> None:
        self.ops, self.acts, self.syncs = ops, acts, syncs
        self.rng, self.check_rng = rng, random.Random(seed + 1)
        self.stn = STN()
        self.mark = self.stn.checkpoint()
        self.trail0: int | None = getattr(self.stn, "trail_length", None)
        self.ids: dict[Key, int] = {ORIGIN: self.stn.origin}
        self.good_ns: list[int] = []
        self.bad_ns: list[int] = []
        self.bad_kinds: dict[str, int] = {}
        self.added: set[Any] = set()
        self.edges: dict[tuple[int, int], float] = {}
        self.calls = 1  # the origin-only network; add_timepoint + accepted add_constraint

    def run(self, bad_every: int) -> None:
        clock = time.perf_counter_ns
        for op in self.ops:
            if op[0] == "tp":
                self.ids[op[1]] = self.stn.add_timepoint()
                self.calls += 1
                continue
            _, ku, kv, lo, hi = op
            u, v = self.ids[ku], self.ids[kv]
            t0 = clock()
            try:
                self.stn.add_constraint(u, v, lo, hi)
            except Inconsistent as err:
                raise BenchError(f"consistent constraint {ku}->{kv} [{lo}, {hi}] rejected: {err}")
            self.good_ns.append(clock() - t0)
            self.calls += 1
            self.added.add((ku, kv))
            for a, b, w in ((u, v, hi), (v, u, -lo)):
                if w != INF and w < self.edges.get((a, b), INF):
                    self.edges[(a, b)] = w
            if bad_every and len(self.good_ns) % bad_every == 0:
                self._try_bad()

    def _try_bad(self) -> None:
        """Time one surely inconsistent add; it must be rejected and change nothing."""
        cand = inconsistent_candidate(
            self.stn, self.ids, self.added, self.acts, self.syncs, self.rng, len(self.bad_ns)
        )
        if cand is None:
            return
        kind, bu, bv, blo, bhi = cand
        before = _snapshot(self.stn, self.check_rng)
        t0 = time.perf_counter_ns()
        try:
            self.stn.add_constraint(bu, bv, blo, bhi)
        except Inconsistent:
            self.bad_ns.append(time.perf_counter_ns() - t0)
        else:
            raise BenchError(f"inconsistent {kind} constraint {bu}->{bv} [{blo}, {bhi}] accepted")
        self.bad_kinds[kind] = self.bad_kinds.get(kind, 0) + 1
        pts = [p for p, _, _ in before[1]]
        after = (
            self.stn.num_timepoints,
            [(p, self.stn.earliest(p), self.stn.latest(p)) for p in pts],
        )
        if after != before:
            raise BenchError(f"rejected {kind} constraint changed the network")


def _final_graph(build: _Build) -> nx.DiGraph:
    """The distance graph of the accepted constraints; checks the STN's bounds against
    Bellman-Ford's (untimed)."""
    n_tp = build.stn.num_timepoints
    g = nx.DiGraph()
    g.add_nodes_from(range(n_tp))
    g.add_weighted_edges_from((a, b, w) for (a, b), w in build.edges.items())
    lat = nx.single_source_bellman_ford_path_length(g, 0)
    ear = nx.single_source_bellman_ford_path_length(g.reverse(copy=True), 0)
    for x in range(n_tp):
        earliest = -ear[x] if x in ear else -INF
        if build.stn.latest(x) != lat.get(x, INF) or build.stn.earliest(x) != earliest:
            raise BenchError(f"bounds of timepoint {x} differ from Bellman-Ford")
    return g


def _baselines(g: nx.DiGraph, repeats: int) -> tuple[float, float]:
    """networkx from scratch on the final graph: median ns of ``negative_edge_cycle`` and
    of ``single_source_bellman_ford_path_length`` from the origin."""
    clock = time.perf_counter_ns
    nec, ssbf = [], []
    for _ in range(repeats):
        t0 = clock()
        neg = nx.negative_edge_cycle(g, weight="weight")
        t1 = clock()
        nx.single_source_bellman_ford_path_length(g, 0, weight="weight")
        t2 = clock()
        if neg:
            raise BenchError("networkx finds the final day inconsistent")
        nec.append(t1 - t0)
        ssbf.append(t2 - t1)
    return statistics.median(nec), statistics.median(ssbf)


def _rollbacks(build: _Build, repeats: int) -> tuple[list[int], list[int]]:
    """Roll back to the empty network ``repeats`` times, rebuilding the same day on the
    same STN (untimed) in between: ns per rollback and changes undone by each."""
    stn, n_tp = build.stn, build.stn.num_timepoints
    rb_ns, rb_changes = [], []
    for again in range(repeats):
        if again:
            ids = {ORIGIN: stn.origin}
            for op in build.ops:
                if op[0] == "tp":
                    ids[op[1]] = stn.add_timepoint()
                else:
                    stn.add_constraint(ids[op[1]], ids[op[2]], op[3], op[4])
            if stn.num_timepoints != n_tp:
                raise BenchError("rebuild after rollback gave a different network")
        trail1 = getattr(stn, "trail_length", None)
        t0 = time.perf_counter_ns()
        stn.rollback(build.mark)
        rb_ns.append(time.perf_counter_ns() - t0)
        if stn.num_timepoints != 1:
            raise BenchError("rollback to the empty-network mark left timepoints behind")
        trail0 = build.trail0
        rb_changes.append(
            trail1 - trail0 if trail0 is not None and trail1 is not None else build.calls - 1
        )
    return rb_ns, rb_changes


def one_run(
    n: int,
    robots: int,
    seed: int,
    order: str,
    bad_every: int,
    baseline_repeats: int,
    rollback_repeats: int,
) -> dict[str, Any]:
    """Build one day of ``n`` timepoints (timed), check it, time the baselines and the
    rollbacks; the raw samples."""
    rng = random.Random(seed)
    ops, acts, syncs = build_ops(n, robots, rng, order)
    gc.collect()
    build = _Build(ops, acts, syncs, rng, seed)
    build.run(bad_every)
    n_tp = build.stn.num_timepoints
    negcycle_ns, ssbf_ns = _baselines(_final_graph(build), baseline_repeats)
    rb_ns, rb_changes = _rollbacks(build, rollback_repeats)
    return {
        "n": n_tp,
        "robots": robots,
        "adds": len(build.good_ns),
        "bad_adds": len(build.bad_ns),
        "bad_kinds": build.bad_kinds,
        "add_ns": build.good_ns,
        "bad_ns": build.bad_ns,
        "rollback_ns": rb_ns,
        "changes": rb_changes,
        "changes_unit": "trail entries" if build.trail0 is not None else "add calls",
        "negcycle_ns": negcycle_ns,
        "ssbf_ns": ssbf_ns,
    }


def measure(
    n: int,
    repeats: int = 5,
    seed: int = 1,
    order: str = "chrono",
    bad_every: int = 25,
    baseline_repeats: int = 3,
    rollback_repeats: int = 5,
    robots: int | None = None,
) -> dict[str, Any]:
    """The figures of ``repeats`` builds of a day of ``n`` timepoints (seeds ``seed``,
    ``seed + 1000``, ...): medians pooled over the builds (see the module docstring)."""
    robots = robots or default_robots(n)
    runs = [
        one_run(n, robots, seed + 1000 * i, order, bad_every, baseline_repeats, rollback_repeats)
        for i in range(repeats)
    ]
    add_all = [x for r in runs for x in r["add_ns"]]
    bad_all = [x for r in runs for x in r["bad_ns"]]
    med_add_us = statistics.median(add_all) / 1e3
    rb_us = [t / 1e3 / max(1, c) for r in runs for t, c in zip(r["rollback_ns"], r["changes"])]
    nec_us = statistics.median(r["negcycle_ns"] for r in runs) / 1e3
    ssbf_us = statistics.median(r["ssbf_ns"] for r in runs) / 1e3
    p90 = statistics.quantiles(add_all, n=10)[-1] / 1e3 if len(add_all) > 1 else med_add_us
    return {
        "n": runs[0]["n"],
        "robots": robots,
        "repeats": repeats,
        "order": order,
        "adds_per_run": runs[0]["adds"],
        "bad_adds_per_run": runs[0]["bad_adds"],
        "bad_kinds": runs[0]["bad_kinds"],
        "add_median_us": med_add_us,
        "add_p90_us": p90,
        "add_median_us_per_run": [statistics.median(r["add_ns"]) / 1e3 for r in runs],
        "add_mean_us": statistics.fmean(add_all) / 1e3,
        "bad_add_median_us": statistics.median(bad_all) / 1e3 if bad_all else None,
        "rollback_changes": statistics.median(c for r in runs for c in r["changes"]),
        "rollback_changes_unit": runs[0]["changes_unit"],
        "rollback_us_total": statistics.median(t for r in runs for t in r["rollback_ns"]) / 1e3,
        "rollback_us_per_change": statistics.median(rb_us),
        "rollback_us_per_change_min": min(rb_us),
        "rollback_us_per_change_max": max(rb_us),
        "rollback_samples": len(rb_us),
        "baseline_negcycle_us": nec_us,
        "baseline_ssbf_us": ssbf_us,
        "ratio_negcycle": nec_us / med_add_us,
        "ratio_ssbf": ssbf_us / med_add_us,
    }
