"""What happened during a run, kept for the trace JSON (formats.md, "Trace").

A :class:`Record` is filled by the executive while the day runs: every status
a robot reports (``events``), each replan, the activities as they really
happened (``executed``, in the plan's format: actual start and end, battery
levels measured), the games as played, and in the end every request's outcome.
:meth:`Record.trace` lays it out as the trace dict.  Times are kept in integer
seconds and written in minutes.

Complexity: O(1) per entry; :meth:`Record.trace` is O(size of the record).
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .bus import Status
from .units import to_minutes


@dataclass(frozen=True)
class ReplanEntry:
    """One replan: when, why, how long it took (wall clock, from the trigger to
    the new plan dispatched; and the CPU time of it), what it changed, and how."""

    time: int
    trigger: str
    latency_s: float
    changed: tuple[str, ...]
    method: str
    unscheduled: tuple[str, ...] = ()
    cpu_s: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {
            "time": to_minutes(self.time),
            "trigger": self.trigger,
            "latency_s": round(self.latency_s, 6),
            "cpu_s": round(self.cpu_s, 6),
            "changed": list(self.changed),
            "method": self.method,
            "unscheduled": list(self.unscheduled),
        }


@dataclass
class Outcome:
    """A request's end: ``done``, or ``failed`` with a reason a person can act on."""

    status: str = "open"
    reason: str = ""


@dataclass
class Record:
    """The run so far; see the module docstring."""

    scenario: str
    disturbances: list[dict[str, Any]] = field(default_factory=list)
    changes: list[dict[str, Any]] = field(default_factory=list)
    events: list[dict[str, Any]] = field(default_factory=list)
    replans: list[ReplanEntry] = field(default_factory=list)
    executed: list[dict[str, Any]] = field(default_factory=list)
    games: list[dict[str, Any]] = field(default_factory=list)
    outcomes: dict[str, Outcome] = field(default_factory=dict)
    delays_absorbed: int = 0
    out_of_service: dict[str, tuple[int, str]] = field(default_factory=dict)

    def event(self, msg: Status) -> None:
        """A robot's status message."""
        entry: dict[str, Any] = {
            "time": to_minutes(msg.stamp),
            "robot": msg.robot,
            "activity": msg.activity,
            "status": msg.status,
        }
        if msg.reason:
            entry["reason"] = msg.reason
        self.events.append(entry)

    def request(self, rid: str) -> Outcome:
        """The outcome record of request ``rid`` (created open)."""
        return self.outcomes.setdefault(rid, Outcome())

    def done(self, rid: str) -> None:
        out = self.request(rid)
        out.status, out.reason = "done", ""

    def failed(self, rid: str, reason: str) -> None:
        """Request ``rid`` is given up for good (never downgrades a done one)."""
        out = self.request(rid)
        if out.status != "done":
            out.status, out.reason = "failed", reason

    def note(self, rid: str, reason: str) -> None:
        """Why ``rid`` is not served right now (its reason if the day ends so)."""
        out = self.request(rid)
        if out.status == "open":
            out.reason = reason

    def close(self, order: Sequence[str], default: Mapping[str, str]) -> None:
        """End of day: every request still open fails with its last known reason."""
        for rid in order:
            out = self.request(rid)
            if out.status == "open":
                out.status = "failed"
                out.reason = out.reason or default.get(rid, "not served by the end of the day")

    def summary(self, telepresence: Sequence[str], games: Sequence[str]) -> dict[str, Any]:
        lat = [r.latency_s for r in self.replans]
        return {
            "telepresence_done": sum(self.request(t).status == "done" for t in telepresence),
            "telepresence_requested": len(telepresence),
            "games_done": sum(self.request(g).status == "done" for g in games),
            "games_requested": len(games),
            "reminders_done": sum(a["kind"] == "remind" for a in self.executed),
            "delays_absorbed": self.delays_absorbed,
            "replans": len(self.replans),
            "repaired": sum(r.method.startswith("repaired") for r in self.replans),
            "max_replan_latency_s": round(max(lat), 6) if lat else 0.0,
            "median_replan_latency_s": round(statistics.median(lat), 6) if lat else 0.0,
        }

    def trace(
        self, telepresence: Sequence[str], games: Sequence[str], plan: Mapping[str, Any] | None
    ) -> dict[str, Any]:
        """The trace dict of formats.md (``plan``: the plan the day started from)."""
        out: dict[str, Any] = {
            "scenario": self.scenario,
            "disturbances": list(self.disturbances),
            "changes": list(self.changes),
            "events": list(self.events),
            "replans": [r.to_dict() for r in self.replans],
            "executed": {"activities": list(self.executed), "games": list(self.games)},
            "requests": [self._request_dict(r) for r in [*telepresence, *games]],
            "summary": self.summary(telepresence, games),
        }
        if self.out_of_service:
            out["out_of_service"] = [
                {"robot": r, "at": to_minutes(t), "reason": why}
                for r, (t, why) in self.out_of_service.items()
            ]
        if plan is not None:
            out["plan"] = dict(plan)
        return out

    def _request_dict(self, rid: str) -> dict[str, Any]:
        out = self.request(rid)
        entry: dict[str, Any] = {"request": rid, "status": out.status}
        if out.status != "done":
            entry["reason"] = out.reason
        return entry
