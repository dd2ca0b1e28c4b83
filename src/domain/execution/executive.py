"""Execution & monitoring: the plan dispatched to the robots, watched, and repaired.

The :class:`Executive` holds the current plan and a
:class:`timelines.dispatch.Dispatcher` built on it.  Whenever something happens
(a robot's status, a wake-up it asked the clock for, a change announced by an
administrator) it

1. asks the dispatcher which robot activities may start now, checks each one's
   preconditions in the system world state (:mod:`.monitor`) and sends it to
   its robot as a :class:`~.bus.Command`;
2. posts the robots' reported starts and ends into the dispatcher, so the
   windows of everything after tighten by propagation: a delay inside the
   slack costs nothing more;
3. checks a finished activity's effect and the robot's battery against what
   the rest of its plan needs;
4. replans — only on a dispatcher conflict, a failed activity, a failed check,
   a predicted battery shortfall, an overdue activity or a change — from the
   current state (:mod:`.snapshot`): repair first, from scratch as the
   fallback (:func:`domain.planning.replan.replan`), and dispatches the new
   plan at once.

Activities under way when a plan is replaced finish under the old plan (the new
one holds their robot, resident, room or station as fixed facts until they
end): the interruptible ones too — a move runs on to its target, a recharge to
its planned end — so the new plan starts from where and with what the robot
will be.  A new plan that meets at once the trouble the last one met (the
world has not moved yet) is not replanned again and again: after
:data:`MAX_REPLANS_AT_ONCE` replans in one second the executive waits
:data:`RETRY_S` seconds.  Everything is recorded in a :class:`~.record.Record`.
"""

from __future__ import annotations

import dataclasses
import time as _time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from domain.planning.planner import DayPlan
from domain.planning.replan import Replanned, no_gc_pause, replan
from domain.scenario import Scenario
from timelines.dispatch import DispatchConflict, Dispatcher

from .bus import Command, Fluents, Status
from .clock import SimClock, Timer
from .monitor import battery_shortfall, effect, precondition
from .record import Record, ReplanEntry
from .snapshot import Running, day_state
from .units import EPS, clock_text, seconds_up, to_minutes
from .world import WorldState

#: Token values the robots execute (the plan's activity kinds).
ACTIVITY_VALUES = frozenset({"move", "telepresence", "remind", "bingo", "recharge"})

Planner = Callable[..., Replanned]

#: Replans allowed in one simulated second before the executive waits instead.
MAX_REPLANS_AT_ONCE = 3
#: How long (s) it then waits before it dispatches (and, if need be, replans) again.
RETRY_S = 60


@dataclass
class Settings:
    """How the executive plans and waits."""

    time_limit: float = 1.0  # seconds per replan
    absent_retry_min: float = 15.0  # a resident not found is retried this much later
    planner: Planner = replan
    planner_options: Mapping[str, Any] = field(default_factory=dict)


class Executive:
    """Dispatches one day; see the module docstring."""

    def __init__(
        self,
        scenario: Scenario,
        day: DayPlan,
        *,
        clock: SimClock,
        world: WorldState,
        record: Record,
        settings: Settings | None = None,
    ):
        self.scenario = scenario  # the day as the executive knows it (changes applied)
        self.clock, self.bus, self.world, self.record = clock, clock.bus, world, record
        self.settings = settings or Settings()
        self.running: dict[str, Running] = {}
        self.sent_ids: set[str] = set()
        self.renamed: dict[str, str] = {}  # old id -> fresh id, for the replan record
        self.failures: dict[str, str] = {}  # request -> how its activity failed
        self.nominal_rate = {r.id: r.recharge_rate for r in scenario.robots}
        self.closed: dict[str, str] = {}
        self._timer: Timer | None = None
        self._replanning = False
        self._replans_at = (-1, 0)
        self._install(day)
        self._down: set[str] = set()
        self.bus.subscribe("status", self.on_status)
        self.bus.subscribe("fluents", self.on_fluents)

    # ------------------------------------------------------------------ plan
    def _install(self, day: DayPlan) -> None:
        """Make ``day`` the current plan and dispatch from it."""
        day = self._fresh_ids(day)
        self.day = day
        if day.result.solution is None:
            raise ValueError(f"no plan to execute: {day.result.explanation}")
        self.dispatcher = Dispatcher(day.result.solution, controllable=_robot_activity)
        self.activity = {a["id"]: a for a in day.plan["activities"]}
        self.token_of = dict(day.tokens)
        self.act_of = {tok: aid for aid, tok in day.tokens.items()}
        for rid, why in ((u["request"], u["reason"]) for u in day.plan["unscheduled"]):
            if rid not in self.closed:
                past = self.failures.get(rid)
                self.record.note(rid, f"{past}; not rescheduled: {why}" if past else why)
        for g in day.plan["games"]:
            self.world.assign_game(g["id"], g["facilitator"], g["participants"])

    def _fresh_ids(self, day: DayPlan) -> DayPlan:
        """An activity of a new plan that keeps the id of one already sent (a
        move retried after it failed, say) gets a fresh id: an id names one
        dispatch in the trace."""
        clash = [a for a in day.plan["activities"] if a["id"] in self.sent_ids]
        if not clash:
            return day
        last = max(day.last_id, *(_number(i) for i in self.sent_ids))
        tokens = dict(day.tokens)
        for act in clash:
            last += 1
            new = f"a{last}"
            tokens[new] = tokens.pop(act["id"])
            self.renamed[act["id"]] = new
            act["id"] = new
        return dataclasses.replace(day, tokens=tokens, last_id=last)

    def start(self) -> None:
        """Begin dispatching at the clock's current time."""
        self._wake_at(self.clock.now)

    # --------------------------------------------------------------- dispatch
    def tick(self) -> None:
        """Dispatch what may start now, watch for overdue activities, sleep till next."""
        now = self.clock.now
        late = [n for n in self.dispatcher.overdue(now) if n in self.act_of]
        if late:
            act = self.activity[self.act_of[late[0]]]
            self.replan(f"{act['kind']} {act['id']} of robot {act['robot']} is overdue")
            return
        for name in self.dispatcher.enabled(now):
            aid = self.act_of.get(name)
            if aid is None or self.activity[aid]["robot"] in self.running:
                continue
            act = self.activity[aid]
            if self._residents_held(act):
                continue  # wait: a resident it needs is still with another robot
            problem = precondition(self.world, act, now)
            if problem:
                self.replan(f"{act['kind']} {aid} cannot start: {problem}")
                return
            self._send(act, name)
        self._wake_at(self._next_wake(now))

    def _residents_held(self, act: Mapping[str, Any]) -> bool:
        """Whether a resident ``act`` needs is still in an activity under way (a
        reminder that ran long, say): it waits, and goes when that one ends."""
        need = _residents(act, self.day.plan["games"])
        return any(need & _residents(run.act, run.games) for run in self.running.values())

    def _send(self, act: Mapping[str, Any], token: str) -> None:
        params = dict(act)
        tok = self.dispatcher.token(token)
        params["duration"] = round(tok.end - tok.start)
        if act["kind"] == "bingo":
            game = next(g for g in self.day.plan["games"] if g["id"] == act["game"])
            params["players"] = list(game["participants"])
        if act["kind"] == "move":
            params["avoid"] = [sorted(c) for c in self.world.known_blocked()]
        level = self.world.battery(act["robot"])
        games = [dict(g) for g in self.day.plan["games"]]
        run = Running(dict(act), token, self.clock.now, level, params["duration"], games)
        self.running[act["robot"]] = run
        self.sent_ids.add(act["id"])
        self.bus.publish(Command(act["robot"], act["id"], act["kind"], params, self.clock.now))

    def _next_wake(self, now: int) -> int | None:
        """The next time something may become due: a ready activity's earliest
        start, or the second after a latest start or end (to catch it overdue)."""
        d, times = self.dispatcher, []
        for name in d.ready():
            lo, hi = d.window(name)
            if lo > now:
                times.append(lo)
            times.append(hi + 1)
        for run in self.running.values():
            if run.token is not None:
                times.append(d.end_window(run.token)[1] + 1)
        live = [int(t) for t in times if t != float("inf") and t > now]
        return min(live) if live else None

    def _wake_at(self, when: int | None) -> None:
        if self._timer is not None:
            self._timer.cancel()
        self._timer = None if when is None else self.clock.at(when, self.tick)

    # ---------------------------------------------------------------- reports
    def on_status(self, msg: Status) -> None:
        """Bus handler for ``status``: record it and act on it."""
        self.record.event(msg)
        run = self.running.get(msg.robot)
        if run is None or run.act["id"] != msg.activity:
            return
        handler = {
            "started": self._started,
            "finished": self._finished,
            "failed": self._failed,
            "preempted": self._preempted,
        }.get(msg.status)
        if handler is not None:
            handler(run, msg)

    def on_fluents(self, msg: Fluents) -> None:
        """Bus handler for ``fluents``: a robot that goes down while idle is noticed
        at once (one running an activity also reports the activity failed)."""
        if msg.alive or msg.robot in self._down:
            return
        self._down.add(msg.robot)
        if msg.robot not in self.running:
            self.replan(f"robot {msg.robot} is out of order")

    def _started(self, run: Running, msg: Status) -> None:
        run.started = msg.stamp
        if run.token is not None and run.token in self.act_of:
            try:
                self.dispatcher.start(run.token, msg.stamp)
            except DispatchConflict as err:
                self.replan(
                    f"{run.act['kind']} {run.act['id']} started late: {err.conflict.describe()}"
                )

    def _finished(self, run: Running, msg: Status) -> None:
        del self.running[msg.robot]
        self._log_executed(run, msg)
        self._credit(run, msg)
        trouble = effect(self.world, run.act) or self._post_end(run, msg)
        trouble = trouble or self._charging_check(run, msg)
        trouble = trouble or self._battery_check(run, msg)
        if trouble:
            self.replan(trouble)
        else:
            self.tick()

    def _post_end(self, run: Running, msg: Status) -> str:
        """Post the end into the dispatcher; a conflict is a reason to replan."""
        if run.token is None or run.token not in self.act_of:
            return ""
        started = run.started if run.started is not None else run.sent
        overran = msg.stamp - started > run.duration
        try:
            self.dispatcher.finish(run.token, msg.stamp)
        except DispatchConflict as err:
            return f"{run.act['kind']} {run.act['id']} ended late: {err.conflict.describe()}"
        if overran:
            self.record.delays_absorbed += 1
        return ""

    def _charging_check(self, run: Running, msg: Status) -> str:
        """A recharge that gained less than its rate promises: the robot docks badly.
        The executive plans on with the rate it measured (and back to the nominal
        rate once a recharge gains in full), and replans."""
        if run.act["kind"] != "recharge" or "gained" not in msg.detail:
            return ""
        robot = self.scenario.robot(msg.robot)
        nominal = self.nominal_rate[msg.robot]
        started = run.started if run.started is not None else run.sent
        minutes = (msg.stamp - started) / 60
        full = msg.battery is not None and msg.battery >= robot.battery_max - 1e-6
        if minutes <= 0 or full:
            return ""
        measured = float(msg.detail["gained"]) / minutes
        factor = min(1.0, measured / nominal) if nominal > 0 else 1.0
        old = robot.recharge_rate / nominal if nominal > 0 else 1.0
        if abs(factor - old) < 0.05:
            return ""
        self._set_rate(msg.robot, nominal * factor)
        if factor >= old:
            return ""
        return (
            f"recharge {run.act['id']} of robot {msg.robot} gained {measured:.3g} V/min, "
            f"{factor:.0%} of its {nominal:g} V/min: robot {msg.robot} docks badly"
        )

    def _set_rate(self, rid: str, rate: float) -> None:
        s = self.scenario
        robots = tuple(
            dataclasses.replace(r, recharge_rate=rate) if r.id == rid else r for r in s.robots
        )
        self.scenario = dataclasses.replace(s, robots=robots)

    def _battery_check(self, run: Running, msg: Status) -> str:
        if "battery_after" not in run.act or msg.battery is None:
            return ""
        robot = msg.robot
        ahead = [
            a
            for a in self.day.plan["activities"]
            if a["robot"] == robot
            and a["start"] >= run.act["end"] - EPS
            and a["id"] != run.act["id"]
        ]
        return battery_shortfall(self.scenario, robot, msg.battery, run.act["battery_after"], ahead)

    def _failed(self, run: Running, msg: Status) -> None:
        del self.running[msg.robot]
        act, detail = run.act, msg.detail
        if "blocked" in detail and msg.location not in (None, act["from"]):
            self._log_executed(run, msg, stopped=True)  # it got part of the way, to a node
        if "blocked" in detail:
            a, b = detail["blocked"]
            self.world.report_blocked(a, b, msg.stamp)
        if "absent" in detail and act["kind"] in ("telepresence", "remind"):
            retry = seconds_up(self.settings.absent_retry_min)
            self.world.report_absent(detail["absent"], msg.stamp, msg.stamp + retry, msg.reason)
        subject = act.get("session") if act["kind"] == "telepresence" else None
        if act["kind"] == "bingo":
            subject = act.get("game")
        if subject is not None:
            text = f"{act['kind']} {act['id']} failed at {clock_text(msg.stamp)} ({msg.reason})"
            self.failures[subject] = text
            self.record.note(subject, text)
        self.replan(f"{act['kind']} {act['id']} failed: {msg.reason}")

    def _preempted(self, run: Running, msg: Status) -> None:
        del self.running[msg.robot]
        self._log_executed(run, msg, stopped=True)
        self.tick()

    # ----------------------------------------------------------- bookkeeping
    def _log_executed(self, run: Running, msg: Status, stopped: bool = False) -> None:
        act = {k: v for k, v in run.act.items() if k not in ("earliest_start", "latest_start")}
        started = run.started if run.started is not None else run.sent
        act["start"], act["end"] = to_minutes(started), to_minutes(msg.stamp)
        act["battery_before"] = round(run.battery_before, 6)
        act["battery_after"] = round(msg.battery if msg.battery is not None else 0.0, 6)
        if act["kind"] == "move" and "path" in msg.detail:
            act["path"] = _path_to(list(msg.detail["path"]), msg.location)
        if stopped:
            act["stopped"] = True
            if act["kind"] == "move":
                act["to"] = msg.location
        self.record.executed.append(act)

    def _credit(self, run: Running, msg: Status) -> None:
        """A finished activity serves its request (or counts a reminder)."""
        act = run.act
        if act["kind"] == "telepresence":
            self.record.done(act["session"])
            self.closed[act["session"]] = "done"
        elif act["kind"] == "remind":
            self.world.record_reminder(act["game"], act["user"], msg.stamp)
        elif act["kind"] == "bingo":
            self._played(run, msg)

    def _played(self, run: Running, msg: Status) -> None:
        act = run.act
        game = next((g for g in run.games if g["id"] == act["game"]), None)
        planned = list(game["participants"]) if game else []
        missing = set(msg.detail.get("missing", ()))
        left = dict(msg.detail.get("left", {}))
        players = [p for p in planned if p not in missing and p not in left]
        self.record.games.append(
            {
                "id": act["game"],
                "start": to_minutes(run.started if run.started is not None else run.sent),
                "end": to_minutes(msg.stamp),
                "facilitator": act["robot"],
                "location": act["location"],
                "participants": players,
            }
        )
        self.closed[act["game"]] = "done"
        need = self.scenario_game(act["game"]).min_participants
        if len(players) >= need:
            self.record.done(act["game"])
            return
        gone = [f"{p} did not come" for p in planned if p in missing]
        gone += [f"{p} left at {clock_text(t)}" for p, t in left.items()]
        self.record.failed(
            act["game"],
            f"played with {len(players)} of the {need} players it needs ({'; '.join(gone)})",
        )

    def scenario_game(self, gid: str) -> Any:
        return self.scenario.game(gid)

    # ----------------------------------------------------------------- replan
    def replan(self, trigger: str) -> None:
        """Replan from the current state and dispatch the new plan at once (the
        dispatch is the next event at this same second)."""
        if self._replanning:
            return
        if self._looping():
            self._wake_at(self.clock.now + RETRY_S)  # the same trouble again: wait a little
            return
        self._replanning = True
        try:
            with no_gc_pause():  # a full collection would cost more than the replan
                self._replan(trigger)
        finally:
            self._replanning = False
        self._wake_at(self.clock.now)

    def _looping(self) -> bool:
        """Whether this second has seen :data:`MAX_REPLANS_AT_ONCE` replans already: a
        new plan that meets at once the trouble the last one did (the world has not
        moved yet) is not replanned again and again; dispatch retries later."""
        now = self.clock.now
        at, count = self._replans_at
        self._replans_at = (now, count + 1 if at == now else 1)
        return at == now and count >= MAX_REPLANS_AT_ONCE

    def _replan(self, trigger: str) -> None:
        now = self.clock.now
        t0, c0 = _time.perf_counter(), _time.process_time()
        state = day_state(now, self.scenario, self.world, self.running, self.closed, self.day)
        s = self.settings
        out = s.planner(
            self.scenario, state, self.day, time_limit=s.time_limit, **dict(s.planner_options)
        )
        for run in self.running.values():
            run.token = None  # under way: finishes under the old plan
        for robot, why in out.out.items():
            if robot not in self._down and robot not in self.record.out_of_service:
                self.record.out_of_service[robot] = (now, why)  # stranded: fetch it
        self.renamed = {}
        self._install(out.plan)  # the new plan is dispatched at once: part of the latency
        latency, cpu = _time.perf_counter() - t0, _time.process_time() - c0
        changed = [self.renamed.get(i, i) for i in out.changed]
        gone = tuple(u["request"] for u in out.plan.plan["unscheduled"])
        self.record.replans.append(
            ReplanEntry(now, trigger, latency, tuple(changed), out.method, gone, cpu)
        )

    # ---------------------------------------------------------------- changes
    def apply(self, change: Any, scenario: Scenario, trigger: str) -> None:
        """An administrator's change: the executive's scenario becomes ``scenario``
        (the change applied) and the day is replanned."""
        self.scenario = scenario
        self.replan(trigger)

    def cancel(self, request: str, trigger: str) -> None:
        """Withdraw ``request`` (one under way runs to its end) and replan."""
        if request not in self.closed:
            self.closed[request] = "cancelled"
            self.record.failed(request, f"cancelled at {clock_text(self.clock.now)}")
        self.replan(trigger)

    def finish_day(self) -> None:
        """End of the day: every request still open fails with its last reason."""
        self.record.close(self.requests(), {})

    def requests(self) -> list[str]:
        """Every request of the day, sessions first, in scenario order."""
        return [t.id for t in self.scenario.telepresence] + [g.id for g in self.scenario.bingo]


def _residents(act: Mapping[str, Any], games: Sequence[Mapping[str, Any]]) -> set[str]:
    """The residents ``act`` holds (``games``: the plan's games it belongs to)."""
    if act["kind"] in ("telepresence", "remind"):
        return {act["user"]}
    if act["kind"] == "bingo":
        game = next((g for g in games if g["id"] == act["game"]), None)
        return set(game["participants"]) if game else set()
    return set()


def _number(aid: str) -> int:
    """``"a17"`` -> 17 (0 for an id of another form)."""
    return int(aid[1:]) if aid[:1] == "a" and aid[1:].isdigit() else 0


def _path_to(path: list[str], reached: str | None) -> list[str]:
    """``path`` up to the node the robot reached (all of it if not on it)."""
    if reached in path:
        return path[: path.index(reached) + 1]
    return path


def _robot_activity(tok: Any) -> bool:
    """The tokens the executive sends to robots: robot activities (not the start
    and dock markers, not the residents', stations' or rooms' tokens)."""
    return tok.timeline.startswith("robot:") and not tok.fixed and tok.value.name in ACTIVITY_VALUES
