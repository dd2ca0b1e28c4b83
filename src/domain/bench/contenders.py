"""The planners we are measured against, behind one small adapter.

Everything that is not ours is optional and imported only when used: the OR-Tools
CP-SAT baseline (``domain.baselines``, extra ``[baselines]``), the off-the-shelf
temporal planners through the PDDL export (``domain.peers``, extra ``[peers]``) and
VAL (``domain.peers.val``).  :func:`availability` says which run here and, for each
that does not, why and how to get it, without starting anything.

A contender is named by a spec:

* ``timelines`` -- ours, its first plan (what ``timelines plan --optimise 0`` gives);
* ``timelines+opt[:S]`` -- ours with ``S`` seconds of the anytime optimiser after the
  first plan (default :data:`DEFAULT_OPTIMISE`, as ``timelines plan`` does);
* ``cpsat`` -- the CP-SAT baseline;
* ``NAME[:ENCODING]`` -- a peer of ``domain.peers`` (``tamer``, ``lpg:easy``...);
* ``py:MODULE:FUNCTION`` -- any Python planner: ``FUNCTION(raw, time_limit)`` returns a
  plan JSON dict (formats.md) or ``None`` for no plan.  It is imported where the day
  runs (a worker process, a Dask worker), so the module must be importable there.
"""

from __future__ import annotations

import importlib
import importlib.util
import os
import tempfile
import time
from collections.abc import Callable, Mapping
from typing import Any

from ..planning.defaults import DAY_OPTIMISE
from ..scenario import Scenario

__all__ = [
    "CPSAT",
    "OURS",
    "OURS_OPTIMISED",
    "ContenderError",
    "availability",
    "check_contender",
    "contender_kind",
    "installed_others",
    "solve_with_cpsat",
    "solve_with_peer",
    "solve_with_python",
    "val_check",
]

OURS = "timelines"
OURS_OPTIMISED = "timelines+opt"
CPSAT = "cpsat"

#: Seconds of optimisation of ``timelines+opt`` (the default of ``timelines plan``).
DEFAULT_OPTIMISE = DAY_OPTIMISE
PYTHON = "py:"
DISTRIBUTION = "timelines-planner"

#: How to get what is missing.
HINTS = {
    "baselines": f"pip install '{DISTRIBUTION}[baselines]'",
    "peers": f"pip install '{DISTRIBUTION}[peers]'",
}


class ContenderError(ValueError):
    """A contender that cannot be used here: unknown, or not installed (the message
    names it and how to install it)."""


def _module_missing(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is None
    except (ImportError, ValueError):
        return True


def _cpsat_why_not() -> str | None:
    if _module_missing("domain.baselines"):
        return "not installed: this version of timelines has no domain.baselines"
    if _module_missing("ortools"):
        return f"not installed: ortools is missing ({HINTS['baselines']})"
    return None


def _peers() -> dict[str, str | None] | None:
    """``domain.peers.available_peers()``, or ``None`` when this version has no peers."""
    if _module_missing("domain.peers"):
        return None
    from ..peers import available_peers

    return {
        name: (None if why is None else f"not installed: {why}")
        for name, why in available_peers().items()
    }


def _val_why_not() -> str | None:
    if _module_missing("domain.peers"):
        return "not installed: this version of timelines has no domain.peers"
    from ..peers.val import val_binary

    return None if val_binary() is not None else f"not installed: VAL ({HINTS['peers']})"


def availability() -> dict[str, str | None]:
    """Every known contender (and ``val``) -> ``None`` if it runs here, else why not."""
    out: dict[str, str | None] = {OURS: None, CPSAT: _cpsat_why_not()}
    peers = _peers()
    if peers is None:
        out["peers"] = "not installed: this version of timelines has no domain.peers"
    else:
        out.update(peers)
    out["val"] = _val_why_not()
    return out


def installed_others() -> list[str]:
    """The contenders other than ours that run here: ``cpsat`` first, then the peers."""
    found = availability()
    return [name for name, why in found.items() if why is None and name not in (OURS, "val")]


def contender_kind(spec: str) -> str:
    """``ours``, ``cpsat``, ``python`` or ``peer``."""
    if spec == OURS or spec.partition(":")[0] == OURS_OPTIMISED:
        return "ours"
    if spec == CPSAT:
        return "cpsat"
    if spec.startswith(PYTHON):
        return "python"
    return "peer"


def optimise_seconds(spec: str) -> float:
    """Seconds of optimisation ``spec`` asks of ours: 0 for ``timelines``, ``S`` for
    ``timelines+opt:S`` (:data:`DEFAULT_OPTIMISE` without ``:S``)."""
    name, colon, seconds = spec.partition(":")
    if name == OURS:
        return 0.0
    if not colon:
        return DEFAULT_OPTIMISE
    try:
        value = float(seconds)
    except ValueError:
        value = -1.0
    if not 0 <= value < float("inf"):
        raise ContenderError(f"{spec!r}: write {OURS_OPTIMISED}:S with S seconds >= 0")
    return value


def _python_target(spec: str) -> tuple[str, str]:
    module, _, function = spec[len(PYTHON) :].rpartition(":")
    if not module or not function:
        raise ContenderError(f"{spec!r}: write a Python planner as py:MODULE:FUNCTION")
    return module, function


def check_contender(spec: str) -> None:
    """Raise :class:`ContenderError` unless ``spec`` names a contender that runs here."""
    kind = contender_kind(spec)
    if kind == "ours":
        optimise_seconds(spec)
        return
    if kind == "python":
        module, _ = _python_target(spec)
        if _module_missing(module):
            raise ContenderError(f"{spec!r}: module {module} cannot be imported")
        return
    found = availability()
    name = CPSAT if kind == "cpsat" else spec.partition(":")[0].strip().lower()
    if name not in found or name == "val":
        known = ", ".join(n for n in found if n not in ("val", "peers"))
        peers = f" or a peer (the peers are {found['peers']})" if "peers" in found else ""
        raise ContenderError(
            f"unknown planner {spec!r}: choose from {known}, py:MODULE:FUNCTION{peers}"
        )
    if found[name] is not None:
        raise ContenderError(f"planner {spec!r} is {found[name]}")


def solve_with_cpsat(raw: Mapping[str, Any], time_limit: float, workers: int) -> dict[str, Any]:
    """Run the CP-SAT baseline for ``time_limit`` seconds of optimisation: its best plan
    and, for comparison, the time to and travel of its first plan serving every request."""
    from ..baselines import solve_cpsat

    t0 = time.perf_counter()
    result = solve_cpsat(dict(raw), time_limit=time_limit, workers=workers)
    return {
        "plan": result.plan,
        "wall_s": time.perf_counter() - t0,
        "cpsat_status": result.status,
        "first_full_s": result.first_full_s,
        "first_full_cpu_s": getattr(result, "first_full_cpu_s", None),
        "first_travel_min": result.first_travel_min,
        "best_travel_min": result.best_travel_min,
        "solutions": len(getattr(result, "solutions", []) or []),
    }


def solve_with_peer(
    spec: str, scenario: Scenario, raw: Mapping[str, Any], time_limit: float
) -> tuple[dict[str, Any] | None, dict[str, Any]]:
    """Plan with a peer of ``domain.peers`` (hard timeout): its plan (``None`` without
    one) and what happened (status, solved, the peer's own solve time, wall time)."""
    from ..peers import plan_with_peer

    plan, info = plan_with_peer(scenario, spec, time_limit, raw=raw)
    return plan, {
        "status": info.status,
        "solved": bool(info.solved and plan is not None),
        "solve_s": info.solve_s,
        "wall_s": info.wall_s,
        "encoding": info.encoding,
        "message": (info.message or "")[:300],
    }


def solve_with_python(
    spec: str, raw: Mapping[str, Any], time_limit: float
) -> tuple[dict[str, Any] | None, dict[str, Any]]:
    """Plan with ``py:MODULE:FUNCTION``: its plan (``None`` without one) and what
    happened; an exception it raises is its failure, recorded, not ours."""
    module, function = _python_target(spec)
    planner: Callable[..., Any] = getattr(importlib.import_module(module), function)
    t0 = time.perf_counter()
    try:
        plan = planner(dict(raw), time_limit)
    except Exception as err:  # noqa: BLE001 - a contender's crash is a result
        took = time.perf_counter() - t0
        message = f"{type(err).__name__}: {err}"[:300]
        return None, _outcome("ERROR", False, None, took, message)
    took = time.perf_counter() - t0
    solved = isinstance(plan, dict) and took <= time_limit
    status = "SOLVED" if solved else ("TIMEOUT" if isinstance(plan, dict) else "NO_PLAN")
    return (plan if isinstance(plan, dict) else None), _outcome(status, solved, took, took, "")


def _outcome(
    status: str, solved: bool, solve_s: float | None, wall_s: float, message: str
) -> dict[str, Any]:
    return {
        "status": status,
        "solved": solved,
        "solve_s": solve_s,
        "wall_s": wall_s,
        "message": message,
    }


def val_check(
    scenario: Scenario, raw: Mapping[str, Any], plan: Mapping[str, Any]
) -> tuple[bool | None, str]:
    """Whether VAL accepts ``plan`` written as a PDDL plan against our own (faithful)
    export of the day: ``(True, "")``, ``(False, VAL's reason)``, or ``(None, why it
    could not be checked)`` (VAL not installed, or the plan does not fit the export)."""
    why = _val_why_not()
    if why is not None:
        return None, why
    from ..outputs.pddl import export_pddl
    from ..peers.val import run_val, val_failure

    with tempfile.TemporaryDirectory(prefix="timelines-bench-val-") as tmp:
        try:
            paths = export_pddl(scenario, tmp, plan=plan, raw=raw)  # type: ignore[call-arg]
        except (TypeError, ValueError) as err:
            return None, f"not written as a PDDL plan: {err}"[:300]
        domain, problem, plan_file = (os.fspath(p) for p in paths[:3])
        ok, report = run_val(domain, problem, plan_file)
    return ok, "" if ok else val_failure(report)[:300]
