"""Disturbances aimed at a plan: each kind drawn so that it hits what the plan does.

Shared by the ``disturbances`` suite and ``benchmarks/execute.py``: a corridor a
planned move takes, closed a minute before the move; a resident absent for 30
minutes from 5 minutes before a planned reminder or session of theirs; a robot with
a planned recharge (else any robot) docking at 30 % all day; a robot failing at a
time drawn from the horizon (from half an hour after its start to three hours before
its end).
"""

from __future__ import annotations

import random
from collections.abc import Mapping
from typing import Any

from ..execution.disturbances import (
    BlockedCorridor,
    Disturbance,
    DockingFailure,
    ResidentAbsent,
    RobotFailure,
)
from ..scenario import Scenario

__all__ = ["KINDS", "aimed_disturbance"]

#: The disturbance kinds, in the order the suite and the script run them.
KINDS = ("blocked-corridor", "resident-absent", "docking-failure", "robot-failure")


def aimed_disturbance(
    kind: str, scenario: Scenario, plan: Mapping[str, Any], rng: random.Random
) -> Disturbance:
    """One disturbance of ``kind`` (one of :data:`KINDS`) that hits ``plan``, drawn with
    ``rng``.  Raises ``ValueError`` for an unknown kind, or a plan without the
    activity the kind needs (a move, a reminder or a session)."""
    acts = plan["activities"]
    h0, h1 = int(scenario.horizon.start * 60), int(scenario.horizon.end * 60)
    if kind == "blocked-corridor":
        move = rng.choice(_of(acts, kind, "move"))
        a, b = _first_corridor(scenario, move["from"], move["to"])
        return BlockedCorridor(a, b, max(h0, int(move["start"] * 60) - 60))
    if kind == "resident-absent":
        act = rng.choice(_of(acts, kind, "remind", "telepresence"))
        t = max(h0, int(act["start"] * 60) - 300)
        return ResidentAbsent(act["user"], t, t + 1800)
    if kind == "docking-failure":
        chargers = sorted({a["robot"] for a in acts if a["kind"] == "recharge"})
        robot = rng.choice(chargers or [r.id for r in scenario.robots])
        return DockingFailure(robot, h0, 0.3)
    if kind == "robot-failure":
        return RobotFailure(
            rng.choice(scenario.robots).id, rng.randrange(h0 + 1800, max(h0 + 1801, h1 - 3 * 3600))
        )
    raise ValueError(f"unknown disturbance kind {kind!r}: choose one of {', '.join(KINDS)}")


def _of(acts: list[dict[str, Any]], kind: str, *kinds: str) -> list[dict[str, Any]]:
    found = [a for a in acts if a["kind"] in kinds]
    if not found:
        raise ValueError(f"{kind}: the plan has no {' or '.join(kinds)} to aim at")
    return found


def _first_corridor(scenario: Scenario, a: str, b: str) -> tuple[str, str]:
    """The first corridor of a shortest path from ``a`` to ``b``."""
    import networkx as nx

    path = nx.shortest_path(scenario.corridor_graph(), a, b, weight="meters")
    return path[0], path[1]
