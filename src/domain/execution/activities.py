"""The activity modules of a simulated robot: move, telepresence, remind, bingo, recharge.

Each module runs one commanded activity on the robot's :class:`LowLevelSim`
against the :class:`Environment`, with timers on the clock, and ends it with an
:class:`Outcome` (finished, failed or preempted) handed to the activity manager.
``begin()`` first checks what must hold at the start; a check that fails ends
the activity at once (it never starts).  The modules are a registry
(:data:`MODULES`, kind -> class), not a hierarchy the manager must know.

The rules (seconds, volts):

* **move** to ``params["to"]`` along the shortest path over the corridors the
  robot does not know to be blocked (``params["avoid"]`` when given, else those
  it found itself).  A closed corridor is found on reaching it: the move fails
  at the node before it with ``detail["blocked"] = (a, b)``.  A preempted move
  stops at the next node it reaches (at once if it is at a node this second).
* **telepresence**, **remind**: the resident must be at ``params["location"]``
  and interactable at the start, else ``detail["absent"] = user``; they run
  ``params["duration"]`` seconds, a reminder plus the delay model's slip.
* **bingo** runs exactly ``params["duration"]``; players walk in on their own,
  those who cannot come are listed in ``detail["missing"]``.
* **recharge** docks at ``params["station"]`` (the robot must be at its location
  and the station free), runs ``params["duration"]`` seconds or until preempted,
  gains ``recharge_rate`` x the docking gain factor per minute up to
  ``battery_max``, and reports ``detail["gained"]``.

If the battery would fall below ``battery_min`` during an activity, the robot
stops where it is at that second and the activity fails (``fatal``: the robot is
out for the day).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from .bus import Command
from .clock import SimClock, Timer
from .environment import Environment
from .lowlevel import LowLevelSim, Route, lay_out
from .units import EPS


@dataclass(frozen=True)
class Outcome:
    """How an activity ended: ``status`` is finished, failed or preempted; ``fatal``
    means the robot is out for the rest of the day (its battery ran out)."""

    status: str
    reason: str = ""
    detail: Mapping[str, Any] = field(default_factory=dict)
    fatal: bool = False


@dataclass
class RobotContext:
    """What a module works with: the robot's id, its low-level sim, the world, the
    clock, and a callback that publishes the robot's fluents now."""

    robot: str
    sim: LowLevelSim
    env: Environment
    clock: SimClock
    fluents: Callable[[], object]


class _Refused(Exception):
    """Raised inside ``_begin`` when the activity cannot start."""

    def __init__(self, reason: str, detail: Mapping[str, Any] | None = None) -> None:
        super().__init__(reason)
        self.outcome = Outcome("failed", reason, dict(detail or {}))


class Activity:
    """One commanded activity while it runs; subclasses implement ``_begin`` and
    ``_settle`` (bring the physics up to a time)."""

    kind: ClassVar[str] = ""
    interruptible: ClassVar[bool] = False

    def __init__(self, ctx: RobotContext, cmd: Command, done: Callable[[Outcome], None]) -> None:
        self.ctx, self.cmd, self._done = ctx, cmd, done
        self.t0 = ctx.clock.now
        #: Said with every status of this activity (e.g. a move's path).
        self.detail: dict[str, Any] = {}
        self._timers: list[Timer] = []
        self.over = False

    # -- the manager's side

    def begin(self) -> Outcome | None:
        """Check the start conditions and set the activity going; an :class:`Outcome`
        means it failed at once and never started."""
        try:
            self._begin()
        except _Refused as refused:
            self._cancel()
            return refused.outcome
        return None

    def preempt(self) -> bool:
        """Ask the activity to stop; False if it cannot be stopped."""
        return False

    def halt(self) -> None:
        """The robot broke down: bring its state up to now and stop every timer."""
        self._cancel()
        self._settle(self.ctx.clock.now)
        self.over = True

    # -- for the modules

    def _begin(self) -> None:
        raise NotImplementedError

    def _settle(self, t: int) -> None:
        raise NotImplementedError

    def _at(self, when: int, action: Callable[[], None]) -> None:
        self._timers.append(self.ctx.clock.at(when, action))

    def _cancel(self) -> None:
        for timer in self._timers:
            timer.cancel()
        self._timers.clear()

    def _end(self, outcome: Outcome) -> None:
        if self.over:
            return
        self.over = True
        self._cancel()
        self._done(outcome)

    def _text(self, key: str) -> str:
        value = self.cmd.params.get(key)
        if not isinstance(value, str) or not value:
            raise _Refused(f"command {self.cmd.activity} ({self.kind}) has no params[{key!r}]")
        return value

    def _seconds(self, key: str) -> int:
        value: Any = self.cmd.params.get(key)
        number = isinstance(value, (int, float)) and not isinstance(value, bool)
        if number and math.isfinite(value) and value >= 0:
            return round(float(value))
        raise _Refused(
            f"command {self.cmd.activity} ({self.kind}) needs params[{key!r}] as seconds >= 0"
        )

    def _here(self, location: str) -> None:
        sim = self.ctx.sim
        if sim.location != location:
            reason = f"robot {self.ctx.robot} is at {sim.location}, not at {location}"
            raise _Refused(reason, {"not_at": location})

    def _out_of_battery(self) -> None:
        self._settle(self.ctx.clock.now)
        sim = self.ctx.sim
        sim.battery = sim.spec.battery_min
        where = f"{sim.edge[0]}-{sim.edge[1]}" if sim.edge else sim.location
        reason = f"battery ran out at {where} (down to battery_min {sim.spec.battery_min:g} V)"
        self._end(Outcome("failed", reason, {"battery_out": True}, fatal=True))


class Move(Activity):
    """Travel to ``params["to"]`` node by node; see the module docstring."""

    kind = "move"
    interruptible = True

    def _begin(self) -> None:
        sim, cmd = self.ctx.sim, self.cmd
        goal = self._text("to")
        if goal not in sim.graph:
            raise _Refused(f"unknown location {goal!r} in params['to'] of {cmd.activity}")
        avoid = self._avoid()
        nodes = sim.path(goal, avoid)
        if nodes is None:
            shut = ", ".join(sorted("-".join(sorted(e)) for e in avoid))
            reason = f"no path from {sim.location} to {goal}" + (
                f" avoiding {shut}" if shut else ""
            )
            raise _Refused(reason, {"no_path": (sim.location, goal)})
        planned = cmd.params.get("from")
        if planned is not None and planned != sim.location:
            self.detail.update({"from": sim.location, "planned_from": planned})
        self.detail["path"] = tuple(nodes)
        extra = self.ctx.env.delay(cmd.activity, self.kind)
        self.route: Route = lay_out(nodes, sim.graph, sim.spec.speed, self.t0, extra)
        self.b0 = sim.battery
        self._node_i: int | None = None
        self._stop = False
        reach = sim.range_metres()
        if reach < self.route.length - 1e-6:
            self._at(self.route.time_at_metres(reach), self._out_of_battery)
        self._at(self.t0, lambda: self._reach(0))

    def _avoid(self) -> set[frozenset[str]]:
        """The corridors to plan around: ``params["avoid"]`` (the server's knowledge)
        when given, else those this robot found blocked itself."""
        raw = self.cmd.params.get("avoid")
        if raw is None:
            return set(self.ctx.sim.known_blocked)
        bad = _Refused(f"params['avoid'] of {self.cmd.activity} must list [a, b] corridors")
        try:
            items = list(raw)
            pairs = [frozenset(pair) for pair in items if not isinstance(pair, str)]
        except TypeError:
            raise bad from None
        if len(pairs) != len(items) or any(len(p) != 2 for p in pairs):
            raise bad
        return set(pairs)

    def _reach(self, i: int) -> None:
        """Node ``i`` reached: arrive, stop, or find the next corridor closed, or go on."""
        sim, route, now = self.ctx.sim, self.route, self.ctx.clock.now
        self._node_i = i
        sim.location, sim.edge = route.nodes[i], None
        sim.battery = max(sim.spec.battery_min, self.b0 - sim.move_cost(route.metres[i]))
        if i == route.last:
            self._end(Outcome("finished"))
            return
        if self._stop:
            self._end(Outcome("preempted", f"stopped at {sim.location}"))
            return
        a, b = route.nodes[i], route.nodes[i + 1]
        if self.ctx.env.blocked(a, b, now):
            sim.known_blocked.add(frozenset((a, b)))
            self._end(Outcome("failed", f"corridor {a}-{b} is blocked", {"blocked": (a, b)}))
            return
        sim.edge = (a, b)
        self.ctx.fluents()
        self._at(route.times[i + 1], lambda: self._reach(i + 1))

    def preempt(self) -> bool:
        i = self._node_i
        if i is not None and self.route.times[i] == self.ctx.clock.now:
            sim = self.ctx.sim  # at node i this very second: stop here
            sim.location, sim.edge = self.route.nodes[i], None
            self._end(Outcome("preempted", f"stopped at {sim.location}"))
        else:
            self._stop = True
        return True

    def _settle(self, t: int) -> None:
        sim, route = self.ctx.sim, self.route
        i, m = route.leg(t), route.metres_at(t)
        sim.location = route.nodes[i]
        on_edge = i < route.last and m > route.metres[i] + 1e-9
        sim.edge = (route.nodes[i], route.nodes[i + 1]) if on_edge else None
        sim.battery = max(sim.spec.battery_min, self.b0 - sim.move_cost(m))


class _Timed(Activity):
    """An activity of a set length at a place, draining ``consumption[kind]`` per minute."""

    def _checks(self, location: str) -> None:
        """Kind-specific start conditions (raise :class:`_Refused`)."""

    def _begin(self) -> None:
        sim = self.ctx.sim
        location = self._text("location")
        self._here(location)
        self._checks(location)
        planned = self._seconds("duration")
        self.length = self._overrun(
            location, planned, self.ctx.env.delay(self.cmd.activity, self.kind)
        )
        self.b0 = sim.battery
        self.length = min(self.length, max(planned, self._safe_seconds(location)))
        left = sim.seconds_left(self.kind)
        if left < self.length - EPS:
            self._at(self.t0 + math.floor(left + EPS), self._out_of_battery)
        else:
            self._at(self.t0 + self.length, self._finish)

    def _overrun(self, location: str, planned: int, slip: int) -> int:
        """The activity's length: planned plus its slip (a reminder that runs long)."""
        return planned + slip

    def _safe_seconds(self, location: str) -> float:
        """How long the activity may run before the battery falls to what the robot
        needs to reach a charger from ``location``: the robot's own safety, so an
        activity that runs long is cut there (never before its planned length, which
        the plan has paid for).  O(stations)."""
        sim = self.ctx.sim
        rate = sim.rate(self.kind)
        if rate <= 0:
            return math.inf
        keep = sim.spec.battery_min + self.ctx.env.scenario.charger_reserve(sim.spec, location)
        return math.floor(max(0.0, sim.battery - keep) / rate + EPS)

    def _settle(self, t: int) -> None:
        sim = self.ctx.sim
        sim.battery = max(sim.spec.battery_min, self.b0 - sim.rate(self.kind) * (t - self.t0))

    def _finish(self) -> None:
        self._settle(self.ctx.clock.now)
        self._end(Outcome("finished"))


class _WithResident(_Timed):
    """Telepresence and reminders: the resident must be there and free at the start."""

    def _checks(self, location: str) -> None:
        user = self._text("user")
        try:
            where = self.ctx.env.whereabouts(user, self.t0)
        except KeyError:
            raise _Refused(f"unknown user {user!r} in params['user']") from None
        if where.location == location and not where.interactable:
            reason = f"{user} is in {location} but busy ({where.activity})"
            raise _Refused(reason, {"absent": user, "busy": where.activity})
        if not where.interactable or where.location != location:
            raise _Refused(f"{user} not found in {location}", {"absent": user})

    def _overrun(self, location: str, planned: int, slip: int) -> int:
        """A reminder that runs long goes on only while the resident can stay: it
        ends when they must leave (their next appointment, or their pastime there
        is over), never before its planned length. O(slip)."""
        user, env, t0 = self._text("user"), self.ctx.env, self.t0
        for extra in range(slip):
            if not env.found(user, location, t0 + planned + extra):
                self.detail["cut_short"] = extra
                return planned + extra
        return planned + slip


class Telepresence(_WithResident):
    kind = "telepresence"


class Remind(_WithResident):
    kind = "remind"


class Bingo(_Timed):
    kind = "bingo"

    def _checks(self, location: str) -> None:
        players = [str(p) for p in self.cmd.params.get("players", ())]
        env, missing = self.ctx.env, []
        for p in players:
            try:
                if not env.whereabouts(p, self.t0).interactable:
                    missing.append(p)
            except KeyError:
                raise _Refused(f"unknown user {p!r} in params['players']") from None
        present = tuple(p for p in players if p not in missing)
        end = self.t0 + int(self.cmd.params.get("duration", 0))
        left = {p: t for p in present if (t := env.absent_during(p, self.t0, end)) is not None}
        self.detail.update({"players": present, "missing": tuple(missing)})
        self.detail["left"] = left  # player -> the second they went missing during the game


class Recharge(Activity):
    """Dock at ``params["station"]`` and charge; see the module docstring."""

    kind = "recharge"
    interruptible = True

    def _begin(self) -> None:
        ctx = self.ctx
        self.station = self._text("station")
        try:
            location = ctx.env.station_location(self.station)
        except KeyError:
            raise _Refused(f"unknown station {self.station!r} in params['station']") from None
        self._here(location)
        holder = ctx.env.station_holder(self.station)
        if holder is not None and holder != ctx.robot:
            reason = f"station {self.station} is busy: robot {holder} is docked there"
            raise _Refused(reason, {"busy": self.station})
        length = self._seconds("duration")
        ctx.env.dock(self.station, ctx.robot)
        ctx.sim.docked = self.station
        self.b0 = ctx.sim.battery
        self._at(self.t0 + length, lambda: self._stop("finished"))

    def _settle(self, t: int) -> None:
        sim = self.ctx.sim
        sim.battery = self.b0
        sim.charge(self.ctx.env.charge_gain(self.ctx.robot, self.t0, t))

    def _stop(self, status: str) -> None:
        ctx = self.ctx
        self._settle(ctx.clock.now)
        ctx.env.undock(self.station, ctx.robot)
        ctx.sim.docked = None
        gained = round(ctx.sim.battery - self.b0, 9)
        self._end(Outcome(status, "" if status == "finished" else "stopped", {"gained": gained}))

    def preempt(self) -> bool:
        self._stop("preempted")
        return True


#: The activity modules by kind (the plan's ``kind``).
MODULES: dict[str, type[Activity]] = {
    cls.kind: cls for cls in (Move, Telepresence, Remind, Bingo, Recharge)
}


class ActivityModules:
    """The activity modules of one robot: makes the running activity for a command."""

    def __init__(
        self, ctx: RobotContext, registry: Mapping[str, type[Activity]] | None = None
    ) -> None:
        self.ctx = ctx
        self.registry = dict(MODULES if registry is None else registry)

    @property
    def kinds(self) -> tuple[str, ...]:
        return tuple(self.registry)

    def create(self, cmd: Command, done: Callable[[Outcome], None]) -> Activity:
        """The activity for ``cmd`` (``KeyError`` for a kind without a module)."""
        return self.registry[cmd.kind](self.ctx, cmd, done)
