"""What a run's records say, as tables: one per question, for the terminal and markdown.

* :func:`planner_table` -- per suite and planner: days solved, all served, valid, the
  success rate (all three), median and max time, nodes, backtracks, plan quality;
* :func:`peer_table` -- per suite and peer: days it solved within the time limit, its
  plans' validity, our time over its time (median over the days both solved), the
  days it fails that we solve, and VAL's verdict on our own plans;
* :func:`cpsat_table` -- per day: our time and travel against CP-SAT's time to a first
  plan serving every request, that plan's travel and its travel after the time limit
  of optimisation;
* :func:`disturbance_table`, :func:`stn_table`, :func:`growth` (the fitted exponent of
  time against size, per suite and planner), :func:`error_table`.

Times are medians over days unless said; ``-`` is "nothing to show".
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .contenders import CPSAT, OURS, contender_kind

__all__ = [
    "PLANNING_SUITES",
    "Table",
    "cpsat_table",
    "disturbance_table",
    "error_table",
    "fit_exponent",
    "growth",
    "peer_table",
    "planner_table",
    "stn_table",
    "success",
    "tables",
]

Record = Mapping[str, Any]

#: The suites that plan days with every chosen planner.
PLANNING_SUITES = ("paper", "scale", "scenarios")


@dataclass
class Table:
    """A titled table of strings, with notes under it."""

    title: str
    headers: list[str]
    rows: list[list[str]]
    notes: list[str] = field(default_factory=list)


def success(record: Record) -> bool:
    """Solved within the time limit, every request served, and valid."""
    return bool(record.get("solved") and record.get("all_served") and record.get("valid"))


def _fmt(x: Any, digits: int = 3) -> str:
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.{digits}f}"
    return str(x)


def _median(values: Iterable[Any]) -> float | None:
    xs = [float(v) for v in values if v is not None]
    return statistics.median(xs) if xs else None


def _groups(records: Iterable[Record], key: Callable[[Record], Any]) -> dict[Any, list[Record]]:
    out: dict[Any, list[Record]] = {}
    for r in records:
        out.setdefault(key(r), []).append(r)
    return out


def _planning(records: Iterable[Record]) -> list[Record]:
    return [r for r in records if r["suite"] in PLANNING_SUITES and "error" not in r]


def _count(rs: Sequence[Record], test: Callable[[Record], Any]) -> str:
    return f"{sum(bool(test(r)) for r in rs)}/{len(rs)}"


def planner_table(records: Sequence[Record]) -> Table:
    """Per suite and planner, over its days."""
    headers = ["suite", "planner", "days", "solved", "all served", "valid", "success"]
    headers += ["median s", "max s", "nodes", "backtracks", "travel min", "idle min", "min slack"]
    rows = []
    for (suite, planner), rs in _groups(
        _planning(records), lambda r: (r["suite"], r["planner"])
    ).items():
        times = [r["time_s"] for r in rs if r.get("time_s") is not None]
        slacks = [r["min_slack_min"] for r in rs if r.get("min_slack_min") is not None]
        rows.append(
            [
                suite,
                planner,
                str(len(rs)),
                _count(rs, lambda r: r.get("solved")),
                _count(rs, lambda r: r.get("all_served")),
                _count(rs, lambda r: r.get("valid")),
                f"{sum(map(success, rs)) / len(rs):.0%}",
                _fmt(_median(times)),
                _fmt(max(times) if times else None),
                _fmt(_median(r.get("nodes") for r in rs), 0),
                _fmt(_median(r.get("backtracks") for r in rs), 0),
                _fmt(_median(r.get("travel_min") for r in rs), 1),
                _fmt(_median(r.get("idle_min") for r in rs), 1),
                _fmt(min(slacks) if slacks else None, 1),
            ]
        )
    notes = [
        (
            "time: ours plan_day's wall time; a peer its own solve time; CP-SAT the time to its "
            "first plan serving every request. Quality (medians): travel = sum of moves, idle = "
            "robot time not busy, min slack = least latest_start - start of a session or game "
            "with windows (the smallest over the days)."
        )
    ]
    return Table("Planners", headers, rows, notes)


def _ours_by_day(records: Iterable[Record]) -> dict[tuple[str, str, Any], Record]:
    return {(r["suite"], r["day"], r.get("seed")): r for r in records if r["planner"] == OURS}


def peer_table(records: Sequence[Record]) -> Table:
    """Per suite and peer (and any Python planner): against ours on the same days."""
    plan = _planning(records)
    ours = _ours_by_day(plan)
    headers = ["suite", "peer", "days", "peer solved", "peer valid", "we solved"]
    headers += ["ours/peer time", "days peer fails, we solve", "VAL accepts ours"]
    rows = []
    others = [r for r in plan if contender_kind(r["planner"]) in ("peer", "python")]
    for (suite, peer), rs in _groups(others, lambda r: (r["suite"], r["planner"])).items():
        pairs = [(ours.get((r["suite"], r["day"], r.get("seed"))), r) for r in rs]
        pairs = [(o, p) for o, p in pairs if o is not None]
        ratios = [
            o["time_s"] / p["time_s"]
            for o, p in pairs
            if success(o) and p.get("solved") and p.get("time_s")
        ]
        fails = [p["day"] for o, p in pairs if success(o) and not success(p)]
        checked = [o.get("val") for o, _ in pairs if o.get("val") is not None]
        rows.append(
            [
                suite,
                peer,
                str(len(rs)),
                _count(rs, lambda r: r.get("solved")),
                _count([r for r in rs if r.get("valid") is not None], lambda r: r.get("valid")),
                _count([o for o, _ in pairs], success),
                _fmt(_median(ratios), 4),
                f"{len(fails)}"
                + (
                    f" ({', '.join(fails[:4])}{', ...' if len(fails) > 4 else ''})" if fails else ""
                ),
                f"{sum(checked)}/{len(checked)}" if checked else "not checked",
            ]
        )
    notes = [
        (
            "peer solved: a plan within the same time limit (its own solve time); peer valid: its "
            "plan read back into plan JSON passes domain.validate (of the days with a plan); "
            "ours/peer: median over days both solved (below 1: we are faster); VAL: our plan "
            "written as a PDDL plan against our own export."
        )
    ]
    return Table("Peers against timelines", headers, rows, notes)


def cpsat_table(records: Sequence[Record]) -> Table:
    """Per day that CP-SAT ran: ours against it."""
    plan = _planning(records)
    ours = _ours_by_day(plan)
    headers = ["suite", "day", "ours s", "ours travel", "CP-SAT first full s", "CPU s"]
    headers += ["first travel", "best travel", "CP-SAT status", "served"]
    rows = []
    for r in (r for r in plan if r["planner"] == CPSAT):
        o = ours.get((r["suite"], r["day"], r.get("seed"))) or {}
        rows.append(
            [
                r["suite"],
                r["day"],
                _fmt(o.get("time_s")),
                _fmt(o.get("travel_min"), 1),
                _fmt(r.get("first_full_s")),
                _fmt(r.get("first_full_cpu_s")),
                _fmt(r.get("first_travel_min"), 1),
                _fmt(r.get("best_travel_min"), 1),
                str(r.get("cpsat_status", r.get("status"))),
                f"{r.get('served')}/{r.get('requested')}",
            ]
        )
    limit = {r["time_limit"] for r in plan if r["planner"] == CPSAT}
    notes = [
        (
            "CP-SAT first full: wall (and CPU) seconds to its first plan serving every request; "
            f"best travel: after {', '.join(f'{x:g}' for x in sorted(limit)) or '-'} s of "
            "optimisation (the time limit). Ours here is its first plan (timelines); "
            "timelines+opt, in the table of planners, spends a fraction of a second "
            "lowering its travel."
        )
    ]
    return Table("CP-SAT baseline against timelines", headers, rows, notes)


def disturbance_table(records: Sequence[Record]) -> Table:
    """Per disturbance kind, over its days."""
    rs_all = [r for r in records if r["suite"] == "disturbances" and "error" not in r]
    headers = ["kind", "days", "replanned", "done/planned", "all done", "valid"]
    headers += ["replans", "repaired", "latency ms (median)", "max ms", "CPU ms", "delays absorbed"]
    rows = []
    for kind, rs in _groups(rs_all, lambda r: r["kind"]).items():
        done = sum(r["requests_done"] for r in rs)
        planned = sum(r["planned_served"] for r in rs)
        maxes = [r["latency_max_ms"] for r in rs if r.get("latency_max_ms") is not None]
        rows.append(
            [
                kind,
                str(len(rs)),
                _count(rs, lambda r: r["replans"]),
                f"{done}/{planned}",
                _count(rs, lambda r: r["all_done"]),
                _count(rs, lambda r: r["valid"]),
                str(sum(r["replans"] for r in rs)),
                str(sum(r["repaired"] for r in rs)),
                _fmt(_median(r.get("latency_median_ms") for r in rs), 1),
                _fmt(max(maxes) if maxes else None, 1),
                _fmt(_median(r.get("latency_cpu_median_ms") for r in rs), 1),
                _fmt(_median(r["delays_absorbed"] for r in rs), 0),
            ]
        )
    notes = [
        (
            "Each day planned by us, then executed on simulated robots with the disturbance aimed "
            "at the plan (domain.bench.aim) or with delays (5 min on 30 % of moves and reminders). "
            "Latency: trigger to the new plan dispatched (median of each day's median)."
        )
    ]
    return Table("Disturbances (executed days)", headers, rows, notes)


def stn_table(records: Sequence[Record]) -> Table:
    """Per STN size."""
    rs = [r for r in records if r["suite"] == "stn" and "error" not in r]
    headers = ["timepoints", "robots", "adds", "add µs", "add p90 µs", "bad add µs"]
    headers += ["rollback µs/change", "networkx µs", "networkx/add", "checks"]
    rows = [
        [
            str(r["size"]["timepoints"]),
            str(r["size"]["robots"]),
            str(r.get("adds")),
            _fmt(r.get("add_median_us"), 2),
            _fmt(r.get("add_p90_us"), 2),
            _fmt(r.get("bad_add_median_us"), 2),
            _fmt(r.get("rollback_us_per_change"), 3),
            _fmt(r.get("negcycle_us"), 0),
            f"{_fmt(r.get('ratio_negcycle'), 0)}x",
            "passed" if r.get("valid") else str(r.get("message")),
        ]
        for r in rs
        if "size" in r
    ]
    notes = ["networkx: negative_edge_cycle from scratch on the final graph (the baseline)."]
    return Table("STN micro-benchmarks", headers, rows, notes)


def fit_exponent(points: Sequence[tuple[float, float]]) -> float | None:
    """The slope of log(time) against log(size), least squares; ``None`` under 2 sizes."""
    if len({x for x, _ in points}) < 2:
        return None
    xs = [math.log(x) for x, _ in points]
    ys = [math.log(y) for _, y in points]
    mx, my = statistics.fmean(xs), statistics.fmean(ys)
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx


def growth(records: Sequence[Record], size: str = "residents") -> dict[tuple[str, str], dict]:
    """Per (suite, planner): the median time per size (successful days only) and the
    fitted exponent of time against ``size``."""
    out: dict[tuple[str, str], dict] = {}
    for key, rs in _groups(_planning(records), lambda r: (r["suite"], r["planner"])).items():
        by_size = _groups(
            [r for r in rs if success(r) and r.get("time_s")], lambda r: r["size"][size]
        )
        medians = sorted(
            (float(n), float(statistics.median(r["time_s"] for r in g))) for n, g in by_size.items()
        )
        out[key] = {"points": medians, "exponent": fit_exponent([p for p in medians if p[1] > 0])}
    return out


def error_table(records: Sequence[Record]) -> Table:
    rows = [[r["suite"], r["day"], r["planner"], r["error"]] for r in records if "error" in r]
    return Table("Tasks that crashed", ["suite", "day", "planner", "error"], rows)


def tables(records: Sequence[Record]) -> list[Table]:
    """Every table with something to show, in reading order."""
    found = [planner_table(records), peer_table(records), cpsat_table(records)]
    found += [disturbance_table(records), stn_table(records), error_table(records)]
    grown = {k: v for k, v in growth(records).items() if v["exponent"] is not None}
    if grown:
        rows = [
            [s, p, f"{g['exponent']:.2f}", " ".join(f"{n:g}:{t:.3f}s" for n, t in g["points"])]
            for (s, p), g in grown.items()
        ]
        found.insert(
            1,
            Table(
                "Growth of time with size",
                ["suite", "planner", "exponent", "median time per residents"],
                rows,
            ),
        )
    return [t for t in found if t.rows]
