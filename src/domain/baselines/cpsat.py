"""The operations-research baseline: the day solved by OR-Tools CP-SAT.

``solve_cpsat(scenario)`` builds the constraint model of :mod:`.model` (interval
variables, a route per robot with travel times in a vehicle-routing circuit, the
battery as a level along each route, no-overlap per resident, station and games
room, booleans for the players), solves it with a lexicographic objective (serve
as many requests as possible, then minimise total travel, then recharges) and
returns the best plan found in the plan JSON of formats.md, with what a
comparison needs: the wall time to the first solution serving every request and
the travel of that first full plan and of the best one.

Needs the optional extra ``pip install 'timelines-planner[baselines]'`` (``ortools``).
Measure from a shell with ``python benchmarks/cpsat.py SCENARIO``.
"""

from __future__ import annotations

import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from ortools.sat.python import cp_model

from domain.scenario import Scenario, format_time, parse_scenario

from .candidates import day_data
from .model import DayModel, build
from .readback import docking_only, games_played, plan_activities

__all__ = ["CpSatResult", "solve_cpsat"]


@dataclass
class CpSatResult:
    """The outcome of one CP-SAT run.

    ``status``: ``optimal`` (proven), ``feasible`` (stopped at the first full plan,
    not proven optimal),
    ``limit`` (time ran out with a plan in hand), ``no-solution`` (time ran out
    before any plan; the plan then only docks the robots).  Times are wall
    seconds from the call, model building included (``first_full_cpu_s`` is the
    process CPU time to the first full plan, for loaded machines); travel is in
    minutes; ``solutions`` lists every improving solution (time, CPU, served,
    travel).
    """

    status: str
    plan: dict[str, Any]
    first_full_s: float | None
    first_travel_min: float | None
    best_travel_min: float | None
    served: int
    requested: int
    build_s: float = 0.0
    first_solution_s: float | None = None
    first_full_cpu_s: float | None = None
    solutions: list[dict[str, float]] = field(default_factory=list)


class _Watcher(cp_model.CpSolverSolutionCallback):
    """Records every improving solution (time, served, travel); may stop at the first
    one serving every request."""

    def __init__(self, dm: DayModel, t0: float, cpu0: float, stop_at_first: bool) -> None:
        super().__init__()
        self.dm, self.t0, self.stop_at_first = dm, t0, stop_at_first
        self.cpu0 = cpu0
        self.trail: list[dict[str, float]] = []
        self.first_full: dict[str, float] | None = None
        self.stopped = False

    def OnSolutionCallback(self) -> None:
        """One improving solution."""
        served = self.Value(self.dm.served_count)
        entry = {
            "time_s": time.perf_counter() - self.t0,
            "cpu_s": time.process_time() - self.cpu0,
            "served": served,
            "travel_min": self.Value(self.dm.travel) / 60,
        }
        self.trail.append(entry)
        if self.first_full is None and served == len(self.dm.data.requests):
            self.first_full = entry
            if self.stop_at_first:
                self.stopped = True
                self.StopSearch()


def _scenario(scenario: Scenario | Mapping[str, Any]) -> tuple[Scenario, Mapping[str, Any] | None]:
    if isinstance(scenario, Scenario):
        return scenario, None
    if isinstance(scenario, Mapping):
        return parse_scenario(dict(scenario)), scenario
    raise TypeError(
        f"solve_cpsat: scenario must be a Scenario or a scenario JSON dict, "
        f"not {type(scenario).__name__}"
    )


#: Large-neighbourhood searches left out: on s100 each call took ~10 s of wall time
#: for a 0.1 s deterministic budget and none improved the plan, while the graph and
#: random neighbourhoods do the work (s40 travel after 10 s: 63 min instead of 126).
SLOW_NEIGHBOURHOODS: tuple[str, ...] = (
    "routing_full_path_lns",
    "routing_path_lns",
    "routing_random_lns",
    "scheduling_intervals_lns",
    "scheduling_precedences_lns",
    "scheduling_resource_windows_lns",
    "scheduling_time_window_lns",
)


def solve_cpsat(
    scenario: Scenario | Mapping[str, Any],
    *,
    time_limit: float = 10.0,
    workers: int = 2,
    stop_at_first: bool = False,
    seed: int = 0,
    recharge_slots: int = 1,
    parameters: Mapping[str, Any] | None = None,
) -> CpSatResult:
    """Solve the day with CP-SAT and return the best plan found.

    ``scenario`` is a loaded :class:`Scenario` or its JSON dict (a dict also
    supplies the optional ``reminder_lead`` of games).  ``time_limit`` bounds the
    solver (seconds, after building the model); ``workers`` is CP-SAT's
    ``num_workers``; ``stop_at_first`` stops at the first plan serving every
    request; ``recharge_slots`` sizes the pool of recharges per charging location
    (that many per robot of a fleet; one robot may take several);
    ``parameters`` sets further ``SatParameters`` fields by name (e.g.
    ``{"max_deterministic_time": 5.0}``; a list extends a repeated field).
    Probing in presolve is off and the :data:`SLOW_NEIGHBOURHOODS` are left out.  Raises ``ValueError`` on a
    non-positive limit or count, or an unknown parameter.
    """
    if time_limit <= 0 or workers < 1 or recharge_slots < 0:
        raise ValueError(
            f"solve_cpsat: time_limit ({time_limit}) and workers ({workers}) must be "
            f"positive and recharge_slots ({recharge_slots}) not negative"
        )
    t0, cpu0 = time.perf_counter(), time.process_time()
    s, raw = _scenario(scenario)
    dm = build(day_data(s, raw, slots=recharge_slots))
    build_s = time.perf_counter() - t0
    solver = cp_model.CpSolver()
    solver.parameters.max_time_in_seconds = time_limit
    solver.parameters.num_workers = workers
    solver.parameters.random_seed = seed
    # Probing in presolve cost 1 s on the paper day and 6-9 s on s40 and gave
    # nothing back: the search finds the same plans without it.
    solver.parameters.cp_model_probing_level = 0
    solver.parameters.ignore_subsolvers.extend(SLOW_NEIGHBOURHOODS)
    _set_parameters(solver, parameters or {})
    watcher = _Watcher(dm, t0, cpu0, stop_at_first)
    code = solver.Solve(dm.model, watcher)
    return _result(s, dm, solver, code, watcher, time.perf_counter() - t0, build_s)


def _set_parameters(solver: cp_model.CpSolver, parameters: Mapping[str, Any]) -> None:
    """Set ``SatParameters`` fields by name (lists extend repeated fields)."""
    for name, value in parameters.items():
        try:
            if isinstance(value, (list, tuple)):
                getattr(solver.parameters, name).extend(value)
            else:
                setattr(solver.parameters, name, value)
        except (AttributeError, TypeError, ValueError) as err:
            raise ValueError(
                f"solve_cpsat: cannot set CP-SAT parameter {name!r} to {value!r} ({err}); "
                "see ortools/sat/sat_parameters.proto for the names and types"
            ) from err


_STATUS = {cp_model.OPTIMAL: "optimal", cp_model.FEASIBLE: "limit"}


def _result(
    s: Scenario,
    dm: DayModel,
    solver: cp_model.CpSolver,
    code: Any,
    watcher: _Watcher,
    elapsed: float,
    build_s: float,
) -> CpSatResult:
    """The result object and plan of a finished solve."""
    status = _STATUS.get(code, "no-solution")
    if watcher.stopped and status == "limit":
        status = "feasible"
    if code == cp_model.INFEASIBLE or code == cp_model.MODEL_INVALID:
        raise RuntimeError(
            f"CP-SAT found the model of {s.name!r} {solver.StatusName(code)}: a bug in "
            "domain.baselines (doing nothing and docking is always a solution)"
        )
    has_plan = status != "no-solution"
    first = watcher.first_full
    info: dict[str, Any] = {
        "engine": "cp-sat",
        "status": status,
        "time_s": round(elapsed, 3),
        "build_s": round(build_s, 3),
        "first_solution_s": round(watcher.trail[0]["time_s"], 3) if watcher.trail else None,
        "first_full_s": round(first["time_s"], 3) if first else None,
        "solutions": len(watcher.trail),
        "workers": solver.parameters.num_workers,
    }
    if has_plan:
        info["objective"] = solver.ObjectiveValue()
        info["best_bound"] = solver.BestObjectiveBound()
    plan = _plan(s, dm, solver, info, has_plan)
    served = len(dm.data.requests) - len(plan["unscheduled"])
    best = solver.Value(dm.travel) / 60 if has_plan else None
    return CpSatResult(
        status=status,
        plan=plan,
        first_full_s=first["time_s"] if first else None,
        first_travel_min=first["travel_min"] if first else None,
        best_travel_min=best,
        served=served,
        requested=len(dm.data.requests),
        build_s=build_s,
        first_solution_s=watcher.trail[0]["time_s"] if watcher.trail else None,
        first_full_cpu_s=first["cpu_s"] if first else None,
        solutions=watcher.trail,
    )


def _plan(
    s: Scenario, dm: DayModel, solver: cp_model.CpSolver, info: dict[str, Any], has_plan: bool
) -> dict[str, Any]:
    """The plan JSON of the solver's best solution (or a docking-only plan)."""
    plan: dict[str, Any] = {"scenario": s.name, "planner": info}
    if has_plan:
        plan["activities"] = plan_activities(dm, solver.Value)
        plan["games"] = games_played(dm, plan["activities"], solver.Value)
    else:
        plan["activities"], plan["games"] = docking_only(dm), []
    plan["unscheduled"] = _unscheduled(dm, solver, info["status"], has_plan)
    return plan


def _unscheduled(
    dm: DayModel, solver: cp_model.CpSolver, status: str, has_plan: bool
) -> list[dict[str, str]]:
    """A reason for every request the plan does not serve."""
    out = []
    served = {rid for rid, lit in dm.served.items() if has_plan and solver.Value(lit)}
    count = len(served)
    for rid in dm.data.requests:
        if rid in served:
            continue
        if rid in dm.data.unservable:
            why = dm.data.unservable[rid]
        elif not has_plan:
            why = "CP-SAT found no solution within the time limit"
        elif status == "optimal":
            why = (
                f"CP-SAT proved that at most {count} of the {len(dm.data.requests)} requests "
                f"can be served together, and the best such plan leaves {_what(dm, rid)} out"
            )
        else:
            why = (
                f"not served by the best plan CP-SAT found within the time limit "
                f"({count} of {len(dm.data.requests)} served; not proven impossible)"
            )
        out.append({"request": rid, "reason": why})
    return out


def _what(dm: DayModel, rid: str) -> str:
    """``session s1 (user_1, 09:00-12:00)`` or ``game g1``, for reasons."""
    s = dm.data.scenario
    for t in s.telepresence:
        if t.id == rid:
            wins = ", ".join(
                f"{format_time(w.start)}-{format_time(w.end)}"
                for w in s.windows_or_horizon(t.windows)
            )
            return f"session {rid} ({t.user}, {wins})"
    return f"game {rid}"
