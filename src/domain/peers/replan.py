"""A peer in the executive's seat: the day planned, and replanned, by an off-the-shelf
planner (``timelines simulate --engine NAME``).

The published architecture plugged a PDDL planner into its planning module and
called it again on every disturbance.  :func:`peer_replanner` does the same for our
executive: each replan exports the rest of the day (:func:`scenario_for_peer`) to the
peer, reads its plan back, and *adopts* it (:func:`domain.planning.adopt.adopt`
rebuilds it in our model, which gives the dispatcher its temporal network and turns
down a plan that breaks the rules of the day).  When the peer finds no plan, or one
that cannot be adopted, the replan falls back to ours, and the replan's ``method``
says so: the robots are not left idle because a peer timed out, and the trace shows
how often that happened.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from functools import partial
from typing import Any

from ..planning.adopt import AdoptError, adopt
from ..planning.planner import DayPlan
from ..planning.replan import Replanned, changes, replan
from ..planning.state import DayState, out_robots, scenario_as_of, snap
from ..scenario import Scenario, Window
from . import PeerFailed, planner_for

#: ``method`` of a replan the peer made.
PEER_METHOD = "peer"

#: Minutes an activity of a peer's plan may be placed later than the peer says
#: (:func:`~domain.planning.adopt.adopt`): times in whole seconds, and a second
#: between activities the peer puts back to back.
PEER_TOLERANCE = 1.0


def peer_replanner(engine: str) -> Callable[..., Replanned]:
    """The executive's planner (``Settings.planner``) that replans with ``engine``
    (``NAME[:ENCODING]``).  Raises :class:`~domain.peers.PeerError` now for an
    unknown peer or one not installed, not at the first replan."""
    planner_for(engine)
    return partial(replan_with_peer, engine)


def replan_with_peer(
    engine: str,
    scenario: Scenario,
    state: DayState,
    previous: DayPlan | None,
    *,
    time_limit: float = 1.0,
    **planner_options: Any,
) -> Replanned:
    """The rest of the day as ``engine`` plans it, or as ours does when it cannot.

    Same contract as :func:`domain.planning.replan.replan`; ``method`` is
    ``"peer"`` when the peer's plan was taken, else ours followed by why the
    peer's was not (``"repaired (tamer found no plan: KILLED)"``).  The peer's own
    time counts in ``latency_s``."""
    t0 = time.perf_counter()
    try:
        day = _peer_day(engine, scenario, state, time_limit)
    except (PeerFailed, AdoptError) as err:
        out = replan(scenario, state, previous, time_limit=time_limit, **planner_options)
        why = str(err) if isinstance(err, PeerFailed) else f"its plan cannot be taken: {err}"
        out.method = f"{out.method} ({why})"
        out.latency_s = time.perf_counter() - t0
        return out
    changed, kept = changes(previous.plan if previous else None, day.plan, state.time)
    gone = out_robots(scenario, state)
    return Replanned(day, PEER_METHOD, time.perf_counter() - t0, changed, kept, gone)


def _peer_day(engine: str, scenario: Scenario, state: DayState, time_limit: float) -> DayPlan:
    """The peer's plan of the rest of the day, adopted into our model (raises
    :class:`PeerFailed` or :class:`AdoptError`)."""
    rest = scenario_for_peer(scenario, state)
    if rest.horizon.end - rest.horizon.start <= 0 or not rest.robots:
        raise AdoptError("no robot is free before the end of the day")
    plan = planner_for(engine)(rest, time_limit=time_limit)
    return adopt(rest, plan, time_limit=max(time_limit, 1.0), tolerance=PEER_TOLERANCE)


def scenario_for_peer(scenario: Scenario, state: DayState) -> Scenario:
    """The rest of the day as plain scenario data a peer can plan from scratch.

    It is :func:`~domain.planning.state.scenario_as_of` with two things a PDDL
    problem cannot say made safe: the day starts when every robot still at work
    is free (the activities under way finish under the old plan, and a robot's
    start state has no "busy until"), and a station held for the rest of the day
    (by a robot out of order) is left out.  O(scenario)."""
    rest = scenario_as_of(scenario, state)
    free = max(
        [state.time]
        + [
            now.busy_until
            for rid, now in state.robots.items()
            if now.alive and now.busy_until is not None
        ]
    )
    held = _held_stations(state, scenario.horizon.end)
    start = min(snap(free), rest.horizon.end)
    return dataclasses.replace(
        rest,
        horizon=Window(start, rest.horizon.end),
        stations=tuple(st for st in rest.stations if st.id not in held),
    )


def _held_stations(state: DayState, end_of_day: float) -> set[str]:
    """Stations a holder keeps to the end of the day."""
    return {sid for sid, _a, b, _what in state.stations_busy if b >= end_of_day}
