"""Flaws: what is still wrong or open in a partial plan.

* :class:`ReservoirFlaw` — a reservoir level falls short on a state variable.
* :class:`ChoiceFlaw` — a "pick k of n" choice still open.
* :class:`GoalFlaw` — an open goal (a token not yet placed).

Overlaps and unsupported transitions never stay in the database: a token is
placed *into a lane position* and the transition time to and from its
neighbours is posted in the same step (those flaws have exactly one resolver,
so resolving them at once loses nothing), and a transition that is not allowed
makes the placement fail.

Detection is incremental where it matters: goals and choices are kept on an
agenda; only reservoirs are re-evaluated, O(tokens on the timeline) each.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Union

from .plan import OpenChoice, OpenGoal, PlanDB
from .reservoir import Violation, cached_steps, first_violation


@dataclass(frozen=True)
class ReservoirFlaw:
    violation: Violation
    kind: str = "reservoir"


@dataclass(frozen=True)
class ChoiceFlaw:
    choice: OpenChoice
    kind: str = "choice"


@dataclass(frozen=True)
class GoalFlaw:
    open: OpenGoal
    kind: str = "goal"


Flaw = Union[ReservoirFlaw, ChoiceFlaw, GoalFlaw]


def reservoir_flaws(db: PlanDB) -> list[ReservoirFlaw]:
    """The first violation on each timeline that carries a reservoir.

    Levels depend only on a timeline's sequence and are cached under the
    timeline's stamp (:func:`cached_steps`): a node re-evaluates only the
    timelines it changed.
    """
    out = []
    for tl in db.reservoirs:
        v = first_violation(tl, cached_steps(db, tl))
        if v is not None:
            out.append(ReservoirFlaw(v))
    return out
