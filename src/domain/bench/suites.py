"""The suites: which days a benchmark runs, as tasks.

A *task* is a plain JSON-able dict, ``{"suite", "day", "planner", "time_limit",
"seed", "options"}``, and :func:`domain.bench.measure.run_task` is a pure function of
it (times aside), so a local process pool and a Dask cluster run the same tasks and
give the same records.  ``day`` says how to get the day where the task runs:
``{"name", "preset", "seed"}`` for a generated day (regenerated there: the generator
is seeded), ``{"name", "file", "scenario"}`` for a user's day (its JSON travels with
the task, so a remote worker needs no shared disk), ``{"name", "stn", "seed"}`` for an
STN micro-benchmark.

Suites (seeds are fixed: 1..N, so two runs are comparable):

* ``paper`` -- N generated paper-size days (default 10), every planner chosen;
* ``scale`` -- paper -> s40 -> s100 -> every larger preset of ``generate.PRESETS``
  (ordered by residents), N days each (default 3), every planner chosen;
* ``disturbances`` -- ours planned and executed on simulated robots, on N paper days
  (default 5), once per disturbance kind aimed at the plan and once with delays;
* ``stn`` -- the STN micro-benchmarks at 200, 1000 and 3000 timepoints, N builds each
  (default 5);
* ``scenarios`` -- every ``*.json`` day in ``--scenarios DIR``, every planner chosen.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..generate import PRESETS
from .aim import KINDS
from .contenders import OURS

__all__ = [
    "DEFAULT_SEEDS",
    "DELAYS",
    "STN_SIZES",
    "SUITES",
    "Options",
    "scenario_days",
    "suite_tasks",
]

#: The disturbance suite's executions: the aimed kinds, then delays.
DELAYS = "delays"
#: Delays of the ``delays`` execution: up to 5 minutes more on 30 % of moves and reminders.
DELAYS_SPEC = (5.0, 0.3)
#: The STN suite's sizes (timepoints).
STN_SIZES = (200, 1000, 3000)
#: Days per suite when ``--seeds`` is not given.
DEFAULT_SEEDS = {"paper": 10, "scale": 3, "disturbances": 5, "stn": 5, "scenarios": 1}


@dataclass(frozen=True)
class Options:
    """What a run measures: planners (ours first), the time limit per day, seeds
    (``None``: each suite's default), CP-SAT's workers, VAL of our own plans."""

    planners: Sequence[str] = (OURS,)
    time_limit: float = 10.0
    seeds: int | None = None
    cpsat_workers: int = 2
    val: bool = False
    extra: dict[str, Any] = field(default_factory=dict)

    def n(self, suite: str) -> int:
        return self.seeds if self.seeds is not None else DEFAULT_SEEDS[suite]


def _task(suite: str, day: dict[str, Any], planner: str, opts: Options, **options: Any) -> dict:
    extra = {"cpsat_workers": opts.cpsat_workers} if planner == "cpsat" else {}
    if planner == OURS and opts.val:
        extra["val"] = True
    return {
        "suite": suite,
        "day": day,
        "planner": planner,
        "time_limit": opts.time_limit,
        "seed": day.get("seed"),
        "options": {**extra, **options},
    }


def _generated(preset: str, seed: int) -> dict[str, Any]:
    return {"name": f"{preset}-{seed}", "preset": preset, "seed": seed}


def _planning(suite: str, days: list[dict[str, Any]], opts: Options) -> list[dict[str, Any]]:
    return [_task(suite, day, planner, opts) for day in days for planner in opts.planners]


def _paper(opts: Options) -> list[dict[str, Any]]:
    return _planning("paper", [_generated("paper", s) for s in range(1, opts.n("paper") + 1)], opts)


def scale_presets() -> list[str]:
    """paper, s40, s100 and the larger presets, by number of residents (read at run time)."""
    return sorted(PRESETS, key=lambda name: (PRESETS[name].residents, name))


def _scale(opts: Options) -> list[dict[str, Any]]:
    days = [_generated(p, s) for p in scale_presets() for s in range(1, opts.n("scale") + 1)]
    return _planning("scale", days, opts)


def _disturbances(opts: Options) -> list[dict[str, Any]]:
    days = [_generated("paper", s) for s in range(1, opts.n("disturbances") + 1)]
    return [
        _task("disturbances", day, OURS, opts, kind=kind)
        for kind in (*KINDS, DELAYS)
        for day in days
    ]


def _stn(opts: Options) -> list[dict[str, Any]]:
    days = [{"name": f"stn-{n}", "stn": n, "seed": 1} for n in STN_SIZES]
    return [_task("stn", day, OURS, opts, repeats=opts.n("stn")) for day in days]


#: The suites by name, in the order a run takes them.
SUITES: dict[str, Callable[[Options], list[dict[str, Any]]]] = {
    "paper": _paper,
    "scale": _scale,
    "disturbances": _disturbances,
    "stn": _stn,
}


def suite_tasks(suites: Sequence[str], opts: Options) -> list[dict[str, Any]]:
    """The tasks of ``suites`` (names of :data:`SUITES`), in order."""
    return [task for name in suites for task in SUITES[name](opts)]


def scenario_days(folder: str | Path, opts: Options, read: Callable[[str], Any]) -> list[dict]:
    """The tasks of every ``*.json`` day in ``folder`` (sorted by name), each day's JSON
    read with ``read`` (the CLI's loader, which reports a bad file) and carried in the
    task; ``--seeds N`` repeats each day N times (seeds 1..N)."""
    tasks = []
    for path in sorted(Path(folder).glob("*.json")):
        raw = read(str(path))
        for seed in range(1, opts.n("scenarios") + 1):
            day = {"name": path.stem, "file": path.name, "scenario": raw}
            if opts.n("scenarios") > 1:
                day["seed"] = seed
            tasks += [_task("scenarios", day, planner, opts) for planner in opts.planners]
    return tasks
