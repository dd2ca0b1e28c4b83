"""Why a request was not served, in the scenario's terms.

The engine says why it dropped an optional goal with structured records
(:mod:`timelines.reasons`): which timeline had no free slot of which length in
which window, that every placement that fitted failed further on, or that a
limit was reached first.  This module turns them into the plan's
``unscheduled`` reasons — robots by name, minutes, ``HH:MM`` windows — and is
the only place that text is built; nothing here parses engine text.

* :class:`~timelines.NoSlot` / :class:`~timelines.WindowTooShort` on a robot:
  "robots A and B have no free 30 min in 09:30-10:00 or 13:00-13:30";
* :class:`~timelines.Failed`: the robots that had room, and that the placement
  failed further on (what may fail depends on the request);
* :class:`~timelines.NotTried`: "not reached before the time limit", with how
  far the planner got;
* in a fallback plan (the search ran out), every reason says so first.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Iterable, Sequence
from typing import Any

from timelines import Dropped, Failed, NoOption, NoSlot, NotTried, Reason, Result, WindowTooShort

from ..scenario import Bingo, Telepresence, format_time
from .model import DayModel, windows_text
from .names import parse_timeline

_LIMITS = {"time": "the time limit", "nodes": "the node limit", "memory": "memory ran out"}

#: What may fail after a placement fitted, per kind of request.
_FURTHER_ON = {
    "telepresence": "getting there in time, the battery, or the resident's own time",
    "bingo": "the room, enough free players and their reminders, or the battery",
}


def unscheduled(model: DayModel, result: Result) -> list[dict[str, str]]:
    """Each request not served, with why: the model's reason (it can never be
    served), the limit the search reached first, or why the engine dropped it.
    O(requests + reasons)."""
    s = model.scenario
    assert result.solution is not None
    drops = {d.goal: d for d in result.solution.drops}
    requests = [t.id for t in s.telepresence] + [g.id for g in s.bingo]
    served = sum(1 for r in requests if r not in drops and r not in model.unservable)
    out = []
    for rid in requests:
        if rid in model.unservable:
            out.append({"request": rid, "reason": model.unservable[rid]})
        elif rid in drops:
            reason = why_dropped(model, result, drops[rid], served)
            out.append({"request": rid, "reason": reason})
    return out


def why_dropped(model: DayModel, result: Result, drop: Dropped, served: int) -> str:
    """The reason of one dropped request (``served``: how many the plan serves)."""
    stats = result.stats
    untried = [r for r in drop.reasons if isinstance(r, NotTried)]
    limit = _LIMITS.get((untried[0].limit if untried else "") or stats.stopped)
    if untried:
        total = len(model.scenario.telepresence) + len(model.scenario.bingo)
        so_far = f"the planner served {served} of {total} requests before it had to stop"
        if limit is None:
            return f"not tried: the search gave up on the day ({so_far})"
        return f"not reached before {limit} ({so_far})"
    request = _request(model, drop.goal)
    detail = details(drop.reasons, _had_room(model, drop), _kind(request))
    if stats.fallback:  # the plan is a fallback pass's: a full search did not finish
        before = f"before {limit}" if limit else "(the search gave up on the day)"
        return (
            f"not served {before}: the quick fallback pass (no backtracking) found no "
            f"place for it{f' ({detail})' if detail else ''}"
        )
    need = _what_it_needs(model, request)
    return f"{need}: {detail}" if detail else need


def details(reasons: Iterable[Reason], had_room: Sequence[str], kind: str) -> str:
    """The records as one sentence in the scenario's terms: who had no room when,
    who had room (``had_room``: robot ids) but failed further on."""
    no_room: dict[tuple[str, int], list[tuple[float, float]]] = defaultdict(list)
    other: list[str] = []
    failed = False
    for r in dict.fromkeys(reasons):
        if isinstance(r, NoSlot | WindowTooShort):
            no_room[(_who(r.timeline), r.duration)].append((r.lo, r.hi))
        elif isinstance(r, Failed):
            failed = True
        elif isinstance(r, NoOption):
            other.append("no way of serving it was left to try")
    parts = _no_room_text(no_room)
    if failed:
        parts.append(
            f"{_names(had_room, 'had', 'had')} room, but each placement failed further on "
            f"({_FURTHER_ON.get(kind, 'a move, the battery or another timeline')})"
        )
    return "; ".join(parts + other)


def _no_room_text(no_room: dict[tuple[str, int], list[tuple[float, float]]]) -> list[str]:
    """ "robots A and B have no free 30 min in 09:30-10:00 or 13:00-13:30": the
    same length and windows said once for all the robots they hold for."""
    same: dict[tuple[str, int, tuple[tuple[float, float], ...]], list[str]] = defaultdict(list)
    for (who, duration), wins in no_room.items():
        kind, _, name = who.partition(" ")
        same[(kind, duration, tuple(sorted(set(wins))))].append(name)
    parts = []
    for (kind, duration, spans_of), names in same.items():
        spans = " or ".join(f"{format_time(lo / 60)}-{format_time(hi / 60)}" for lo, hi in spans_of)
        subject = _names(names, "has", "have", kind)
        parts.append(f"{subject} no free {duration / 60:g} min in {spans}")
    return parts


def _names(names: Sequence[str], one: str, many: str, kind: str = "robot") -> str:
    """``robot A has`` / ``robots A and B have`` / ``robots A, B and C have``."""
    if not names:
        return f"no {kind} {one}"
    if len(names) == 1:
        return f"{kind} {names[0]} {one}"
    listed = ", ".join(names[:-1]) + f" and {names[-1]}"
    return f"{kind}s {listed} {many}"


def _who(timeline: str) -> str:
    """``robot:A`` -> ``robot A`` (a name the model did not make is kept as it is)."""
    try:
        kind, ident = parse_timeline(timeline)
    except ValueError:
        return f"timeline {timeline}"
    return f"{kind} {ident}"


def _request(model: DayModel, rid: str) -> Telepresence | Bingo | None:
    return model.scenario.request(rid)


def _kind(request: Any) -> str:
    if isinstance(request, Telepresence):
        return "telepresence"
    return "bingo" if isinstance(request, Bingo) else ""


def _had_room(model: DayModel, drop: Dropped) -> list[str]:
    """The robots with an option of the dropped goal that no record says had no
    room (its timeline and window are in no NoSlot or WindowTooShort)."""
    full = {
        (r.timeline, r.lo, r.hi) for r in drop.reasons if isinstance(r, NoSlot | WindowTooShort)
    }
    try:
        options = model.problem.goal_named(drop.goal).options
    except KeyError:
        return []
    h0, h1 = model.problem.horizon
    robots: dict[str, None] = {}
    for opt in options:
        lo, hi = opt.window if opt.window is not None else (h0, h1)
        for timeline in opt.timelines:
            if (timeline, max(lo, h0), min(hi, h1)) not in full:
                kind, ident = parse_timeline(timeline)
                if kind == "robot":
                    robots[ident] = None
    return list(robots)


def _what_it_needs(model: DayModel, request: Any) -> str:
    """What serving ``request`` takes, the first half of its reason."""
    s = model.scenario
    if isinstance(request, Telepresence):
        return (
            f"no robot can be with {request.user} in their room for {request.duration:g} min "
            f"inside {windows_text(s.windows_or_horizon(request.windows))} while they are free"
        )
    if isinstance(request, Bingo):
        return (
            f"no time inside {windows_text(s.windows_or_horizon(request.windows))} when "
            f"{request.location} is open, a robot can facilitate and at least "
            f"{request.min_participants} interested residents are free and can be "
            "reminded beforehand"
        )
    return "could not be placed"
