"""timelines: a domain-independent timeline-based planner (APSI/EUROPA style).

Build a :class:`Problem` (state variables, resources, facts, goals with
options), call :func:`solve`, read the :class:`Solution`.  See the README's
design section for the representation and the search loop.
"""

from .errors import ModelError, TimelinesError
from .heuristics import FLAW_ORDERS, RESOLVER_ORDERS
from .problem import (
    RELATIONS,
    Choose,
    Fact,
    Goal,
    Option,
    Problem,
    Relate,
    Reservoir,
    TimelineSpec,
    Transitions,
    Value,
)
from .search import Result, Solver, Stats, Status, resolve, solve
from .solution import PlannedToken, Solution
from .stn import STN, Inconsistent, Mark

__all__ = [
    "FLAW_ORDERS",
    "RELATIONS",
    "RESOLVER_ORDERS",
    "STN",
    "Choose",
    "Fact",
    "Goal",
    "Inconsistent",
    "Mark",
    "ModelError",
    "Option",
    "PlannedToken",
    "Problem",
    "Relate",
    "Reservoir",
    "Result",
    "Solution",
    "Solver",
    "Stats",
    "Status",
    "TimelineSpec",
    "TimelinesError",
    "Transitions",
    "Value",
    "resolve",
    "solve",
]
__version__ = "0.1.0"
