"""One task, measured: :func:`run_task` turns a task (see :mod:`.suites`) into a record.

A record is a flat JSON-able dict: the task's identity (``suite``, ``day``,
``planner``, ``seed``, ``time_limit``, the day's ``size``), then what the issue asks
of each day:

* planning (ours, CP-SAT, a peer, a Python planner): ``solved`` (a plan within the
  time limit), ``all_served``, ``served``/``requested``, ``valid`` (``domain.validate``
  of the plan; ``None`` without a plan) and its first ``violations``; ``time_s`` (ours:
  ``plan_day``'s wall time; a peer: its own solve time; CP-SAT: the time to its first
  plan serving every request) and ``wall_s``; ours also ``cpu_s``, ``nodes``,
  ``backtracks`` and, with ``val``, whether VAL accepts our plan against our own PDDL
  export; the plan's ``travel_min``, ``idle_min`` and ``min_slack_min``
  (:mod:`.metrics`); CP-SAT also its first full plan's travel and its best travel
  after the time limit of optimisation;
* a simulated day (``disturbances``): the disturbance, ``replans``, ``repaired``,
  replan latency (wall and CPU, median and max), ``delays_absorbed``, requests done,
  and whether the executed day is valid;
* an STN micro-benchmark (``stn``): the figures of :func:`.stnbench.measure`.

A task that crashes gives a record with ``error`` (the exception) instead of
stopping the run: the CLI reports it.  Nothing here prints.
"""

from __future__ import annotations

import random
import statistics
import time
import traceback
from collections.abc import Callable, Mapping
from typing import Any

from ..generate import generate
from ..scenario import Scenario, parse_scenario
from ..validate import validate
from . import contenders
from .metrics import plan_metrics
from .suites import DELAYS, DELAYS_SPEC

__all__ = ["TIMING_FIELDS", "load_day", "run_task"]

#: Fields that measure time: they differ between two runs of the same task, and
#: :func:`domain.bench.results.comparable` leaves them out.
TIMING_FIELDS = frozenset(
    {
        "time_s",
        "wall_s",
        "cpu_s",
        "solve_s",
        "first_full_s",
        "first_full_cpu_s",
        "plan_time_s",
        "latency_median_ms",
        "latency_max_ms",
        "latency_cpu_median_ms",
        "latency_cpu_max_ms",
        "add_median_us",
        "add_p90_us",
        "bad_add_median_us",
        "rollback_us_per_change",
        "negcycle_us",
        "ratio_negcycle",
    }
)

Record = dict[str, Any]


def load_day(day: Mapping[str, Any]) -> dict[str, Any]:
    """The scenario JSON of a day spec: generated from its preset and seed, or carried."""
    if "preset" in day:
        return generate(day["preset"], int(day["seed"]))
    return dict(day["scenario"])


def _size(scenario: Scenario) -> dict[str, int]:
    return {
        "residents": len(scenario.users),
        "robots": len(scenario.robots),
        "requests": len(scenario.telepresence) + len(scenario.bingo),
    }


def run_task(task: Mapping[str, Any]) -> Record:
    """Measure one task; never raises (a crash is recorded in ``error``)."""
    rec: Record = {
        "suite": task["suite"],
        "day": task["day"]["name"],
        "planner": task["planner"],
        "seed": task.get("seed"),
        "time_limit": task["time_limit"],
    }
    kind = task.get("options", {}).get("kind")
    if kind:
        rec["kind"] = kind
    try:
        rec.update(_measure(task))
    except Exception as err:  # noqa: BLE001 - one crashed day must not lose the others
        rec["error"] = f"{type(err).__name__}: {err}"[:500]
        rec["traceback"] = traceback.format_exc(limit=8)[-2000:]
    return rec


def _measure(task: Mapping[str, Any]) -> Record:
    if task["suite"] == "stn":
        return _stn(task)
    raw = load_day(task["day"])
    scenario = parse_scenario(raw)
    head: Record = {"size": _size(scenario)}
    if task["suite"] == "disturbances":
        return {**head, **_simulated(task, scenario, raw)}
    planner = _PLANNERS[contenders.contender_kind(task["planner"])]
    return {**head, **planner(task, scenario, raw)}


def _plan_fields(
    plan: Mapping[str, Any] | None, scenario: Scenario, raw: Mapping[str, Any]
) -> Record:
    """What a plan (or none) says of the day: served, valid, quality."""
    requested = len(scenario.telepresence) + len(scenario.bingo)
    if plan is None:
        return {"served": 0, "requested": requested, "all_served": False, "valid": None}
    violations = validate(dict(raw), dict(plan))
    served = requested - len(plan.get("unscheduled") or [])
    out: Record = {"served": served, "requested": requested, "all_served": served == requested}
    out["valid"] = not violations
    if violations:
        out["violations"] = [f"{v.activity}: [{v.rule}] {v.message}"[:200] for v in violations[:3]]
    return {**out, **plan_metrics(plan, scenario)}


def _ours(task: Mapping[str, Any], scenario: Scenario, raw: Mapping[str, Any]) -> Record:
    from ..planning.planner import plan_day

    limit = float(task["time_limit"])
    optimise = contenders.optimise_seconds(task["planner"])
    t0, c0 = time.perf_counter(), time.process_time()
    day = plan_day(scenario, time_limit=limit, optimise=optimise)
    took, cpu = time.perf_counter() - t0, time.process_time() - c0
    result = day.result
    has_plan = result.solution is not None
    rec: Record = {"status": result.status.value, "solved": has_plan and took <= limit}
    rec.update(time_s=round(took, 4), wall_s=round(took, 4), cpu_s=round(cpu, 4))
    rec.update(nodes=result.stats.nodes, backtracks=result.stats.backtracks)
    rec.update(_plan_fields(day.plan if has_plan else None, scenario, raw))
    if task.get("options", {}).get("val") and has_plan:
        rec["val"], note = contenders.val_check(scenario, raw, day.plan)
        if note:
            rec["val_note"] = note
    return rec


def _cpsat(task: Mapping[str, Any], scenario: Scenario, raw: Mapping[str, Any]) -> Record:
    workers = int(task.get("options", {}).get("cpsat_workers", 2))
    out = contenders.solve_with_cpsat(raw, float(task["time_limit"]), workers)
    plan = out.pop("plan")
    rec: Record = {"status": out["cpsat_status"], **_plan_fields(plan, scenario, raw)}
    rec["solved"] = out["cpsat_status"] != "no-solution"
    rec["time_s"] = None if out["first_full_s"] is None else round(out["first_full_s"], 4)
    for key in (
        "wall_s",
        "first_full_s",
        "first_full_cpu_s",
        "first_travel_min",
        "best_travel_min",
    ):
        rec[key] = None if out[key] is None else round(out[key], 4)
    rec.update(cpsat_status=out["cpsat_status"], solutions=out["solutions"])
    return rec


def _peer_record(
    plan: Mapping[str, Any] | None, info: Mapping[str, Any], scenario: Scenario, raw: Any
) -> Record:
    rec: Record = {"status": info["status"], "solved": bool(info["solved"])}
    solve = info.get("solve_s")
    rec["time_s"] = round(solve, 4) if solve is not None and rec["solved"] else None
    rec["wall_s"] = round(float(info["wall_s"]), 4)
    if info.get("message"):
        rec["message"] = info["message"]
    if info.get("encoding"):
        rec["encoding"] = info["encoding"]
    return {**rec, **_plan_fields(plan, scenario, raw)}


def _peer(task: Mapping[str, Any], scenario: Scenario, raw: Mapping[str, Any]) -> Record:
    plan, info = contenders.solve_with_peer(task["planner"], scenario, raw, task["time_limit"])
    return _peer_record(plan, info, scenario, raw)


def _python(task: Mapping[str, Any], scenario: Scenario, raw: Mapping[str, Any]) -> Record:
    plan, info = contenders.solve_with_python(task["planner"], raw, float(task["time_limit"]))
    return _peer_record(plan, info, scenario, raw)


_PLANNERS: dict[str, Callable[[Mapping[str, Any], Scenario, Mapping[str, Any]], Record]] = {
    "ours": _ours,
    "cpsat": _cpsat,
    "peer": _peer,
    "python": _python,
}


def _disturbance(kind: str, scenario: Scenario, plan: Mapping[str, Any], name: str) -> Any:
    from .aim import aimed_disturbance

    return aimed_disturbance(kind, scenario, plan, random.Random(f"{name}:{kind}"))


def _latency(replans: list[Mapping[str, Any]]) -> Record:
    if not replans:
        return {}
    wall = [float(r["latency_s"]) * 1000 for r in replans]
    cpu = [float(r.get("cpu_s", 0.0)) * 1000 for r in replans]
    return {
        "latency_median_ms": round(statistics.median(wall), 2),
        "latency_max_ms": round(max(wall), 2),
        "latency_cpu_median_ms": round(statistics.median(cpu), 2),
        "latency_cpu_max_ms": round(max(cpu), 2),
    }


def _simulated(task: Mapping[str, Any], scenario: Scenario, raw: Mapping[str, Any]) -> Record:
    """Plan the day, execute it with the task's disturbance (or delays), measure."""
    from ..execution.disturbances import Delays
    from ..execution.simulate import simulate_day
    from ..planning.planner import plan_day

    kind, seed = task["options"]["kind"], int(task.get("seed") or 0)
    t0 = time.perf_counter()
    day = plan_day(scenario, time_limit=float(task["time_limit"]))
    planned = time.perf_counter() - t0
    hits = [] if kind == DELAYS else [_disturbance(kind, scenario, day.plan, task["day"]["name"])]
    delays = Delays(*DELAYS_SPEC) if kind == DELAYS else None
    t1 = time.perf_counter()
    trace = simulate_day(scenario, plan=day, disturbances=hits, delays=delays, seed=seed).trace
    took = time.perf_counter() - t1
    done = sum(r["status"] == "done" for r in trace["requests"])
    spec = hits[0].to_spec() if hits else f"delays:{DELAYS_SPEC[0]:g}:{DELAYS_SPEC[1]:g}"
    rec: Record = {"spec": spec}
    rec.update(plan_time_s=round(planned, 4), time_s=round(took, 4), wall_s=round(took, 4))
    requested = len(scenario.telepresence) + len(scenario.bingo)
    rec["planned_served"] = requested - len(day.plan["unscheduled"])
    rec.update(requests_done=done, requests=len(trace["requests"]))
    rec["all_done"] = done == len(trace["requests"])
    rec["replans"] = len(trace["replans"])
    rec["repaired"] = sum(r.get("method") == "repaired" for r in trace["replans"])
    rec["delays_absorbed"] = int(trace["summary"].get("delays_absorbed", 0))
    violations = validate(dict(raw), trace)
    rec["valid"], rec["solved"] = not violations, True
    if violations:
        rec["violations"] = [f"{v.activity}: [{v.rule}] {v.message}"[:200] for v in violations[:3]]
    return {**rec, **_latency(trace["replans"])}


def _stn(task: Mapping[str, Any]) -> Record:
    from .stnbench import BenchError, measure

    day = task["day"]
    t0 = time.perf_counter()
    try:
        m = measure(int(day["stn"]), repeats=int(task["options"].get("repeats", 5)), seed=1)
    except BenchError as err:
        return {"solved": False, "valid": False, "message": str(err)[:300]}
    rec: Record = {"size": {"timepoints": m["n"], "robots": m["robots"]}, "solved": True}
    rec.update(valid=True, adds=m["adds_per_run"], bad_adds=m["bad_adds_per_run"])
    for key in ("add_median_us", "add_p90_us", "bad_add_median_us", "rollback_us_per_change"):
        rec[key] = None if m[key] is None else round(m[key], 3)
    rec["negcycle_us"] = round(m["baseline_negcycle_us"], 1)
    rec["ratio_negcycle"] = round(m["ratio_negcycle"], 1)
    rec["time_s"] = round(time.perf_counter() - t0, 3)
    return rec
