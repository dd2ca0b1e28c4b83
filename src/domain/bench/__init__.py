"""``timelines bench``: how the planner does on days like yours, against what you would
otherwise use, measured side by side in one run.

* :mod:`.suites` -- which days (``paper``, ``scale``, ``disturbances``, ``stn``, your
  own ``--scenarios``) and the tasks they make: plain dicts, one per day and planner;
* :mod:`.measure` -- :func:`run_task`, a pure function of a task giving its record
  (solved, served, valid, times, search counters, plan quality, replans...);
* :mod:`.metrics` -- the plan quality figures, the same for every planner;
* :mod:`.contenders` -- the CP-SAT baseline, the peers (off-the-shelf temporal
  planners through the PDDL export), VAL and Python planners, all optional;
* :mod:`.runner` -- :func:`run_tasks` here, in ``jobs`` processes or on a Dask cluster;
* :mod:`.results`, :mod:`.summary`, :mod:`.report`, :mod:`.plots` -- the results file,
  its tables, the terminal text and markdown summary, the PNG plots;
* :mod:`.compare` -- what got worse between two results files;
* :mod:`.aim` (disturbances aimed at a plan) and :mod:`.stnbench` (the STN
  micro-benchmarks), shared with the scripts in ``benchmarks/``.

Only the CLI prints; nothing here does.
"""

from __future__ import annotations

from .compare import Comparison, Finding, compare
from .measure import load_day, run_task
from .results import FORMAT, ResultsError, comparable, load_results, record_key
from .runner import ClusterError, run_tasks
from .suites import SUITES, Options, scenario_days, suite_tasks

__all__ = [
    "FORMAT",
    "SUITES",
    "ClusterError",
    "Comparison",
    "Finding",
    "Options",
    "ResultsError",
    "comparable",
    "compare",
    "load_day",
    "load_results",
    "record_key",
    "run_task",
    "run_tasks",
    "scenario_days",
    "suite_tasks",
]
