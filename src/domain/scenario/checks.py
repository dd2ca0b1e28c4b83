"""Checks across sections of a scenario: unique ids, a connected floor, robots able to dock.

Each raises a :class:`ScenarioError` (through :func:`fail`) naming the JSON
path of the first offender; the converter calls them once the sections they
look at have been read.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from .corridors import adjacency, components, shortest_from
from .errors import fail
from .raw import RawScenario
from .types import Robot, Station

Corridors = tuple[tuple[str, str, float], ...]


def check_unique(ids: Sequence[str], prefix: str, what: str) -> None:
    """Duplicate ids in ``ids`` (found at ``prefix[i].id``) are an error."""
    seen: dict[str, int] = {}
    for i, ident in enumerate(ids):
        if ident in seen:
            problem = f"duplicate {what} id {ident!r} (also {prefix}[{seen[ident]}])"
            fail(f"{prefix}[{i}].id", problem, f"give each {what} a unique id")
        seen[ident] = i


def check_request_ids(raw: RawScenario) -> None:
    """Telepresence sessions and games share one id space (plans cite them as requests)."""
    seen: dict[str, str] = {}
    for section in ("telepresence", "bingo"):
        for i, req in enumerate(getattr(raw, section)):
            path = f"{section}[{i}]"
            if req.id in seen:
                fail(
                    f"{path}.id",
                    f"duplicate request id {req.id!r} (also {seen[req.id]})",
                    "give each session and game a unique id",
                )
            seen[req.id] = path


def check_connected(locations: tuple[str, ...], distances: Corridors) -> None:
    """The corridors join every two locations: robots can travel between any two.

    (A part of the floor with its own charging station but no corridor to the
    rest would leave a robot there unable to serve anything elsewhere, and the
    travel time between the parts infinite.)  O(V + E).
    """
    graph = adjacency(locations, distances)
    order = {loc: i for i, loc in enumerate(locations)}
    parts = sorted(components(graph), key=lambda part: min(map(order.__getitem__, part)))
    if len(parts) > 1:
        shown = "; ".join(_part_text(locations, part) for part in parts[:3])
        more = f"; and {len(parts) - 3} more" if len(parts) > 3 else ""
        fail(
            "distances",
            f"the corridors leave the floor in {len(parts)} parts that robots cannot travel "
            f"between: {shown}{more}",
            "add a corridor joining each part to the rest",
        )


def _part_text(locations: tuple[str, ...], part: set[str]) -> str:
    """``{'room1', 'room2', ... (12 locations)}``, in the order of ``locations``."""
    names = [loc for loc in locations if loc in part]
    head = ", ".join(map(repr, names[:3]))
    return f"{{{head}, ... ({len(names)} locations)}}" if len(names) > 3 else f"{{{head}}}"


def check_can_dock(
    robots: tuple[Robot, ...],
    locations: tuple[str, ...],
    distances: Corridors,
    stations: tuple[Station, ...],
) -> None:
    """Every robot must have the charge to reach a charger from where it starts."""
    graph = adjacency(locations, distances)
    chargers = {st.location for st in stations}
    for i, r in enumerate(robots):
        lengths = shortest_from(graph, r.location)
        metres = min(lengths.get(c, math.inf) for c in chargers)
        need = metres / r.speed * r.consumption["move"]
        if r.battery - r.battery_min < need - 1e-9:
            fail(
                f"robots[{i}].battery",
                f"robot {r.id} at {r.location} has {r.battery:g} V but needs "
                f"{r.battery_min + need:.3f} V to reach the nearest charger "
                f"({metres:g} m away)",
                "charge it more, or start it nearer a charging station",
            )
