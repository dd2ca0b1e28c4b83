"""timelines: a domain-independent timeline-based planner (APSI/EUROPA style).

Build a :class:`Problem` (state variables, resources, facts, goals with
options), call :func:`solve`, read the :class:`Solution`.  See the README's
design section for the representation and the search loop.
"""

from .errors import ModelError, TimelinesError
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
from .heuristics import FLAW_ORDERS, RESOLVER_ORDERS

__all__ = [
    "STN", "Inconsistent", "Mark", "TimelinesError", "ModelError",
    "Problem", "Goal", "Option", "Choose", "Relate", "Reservoir", "Transitions", "Value",
    "Fact", "TimelineSpec", "RELATIONS",
    "solve", "resolve", "Solver", "Result", "Status", "Stats", "Solution", "PlannedToken",
    "FLAW_ORDERS", "RESOLVER_ORDERS",
]
__version__ = "0.1.0"
