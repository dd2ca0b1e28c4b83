"""A test rig for the simulated robots: a bus, a discrete-event clock, an environment,
one SimRobot per robot and a system world state, with every status and fluent
recorded and every invariant checked after every event.

``run_plan`` is a minimal stand-in for the executive: it sends each robot its
plan activities in order, each at its planned start or as soon as the previous
one ended.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
from collections import defaultdict, deque
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

from domain.execution.bus import Bus, Command, Fluents, Preempt, Status
from domain.execution.clock import SimClock
from domain.execution.disturbances import Delays, Disturbance
from domain.execution.environment import Environment
from domain.execution.robots import SimRobot, make_robots
from domain.execution.world import WorldState
from domain.scenario import Scenario

ENDS = ("finished", "failed", "preempted")


def hm(h: int, m: int, s: int = 0) -> int:
    """Seconds since midnight."""
    return h * 3600 + m * 60 + s


def with_robot(scenario: Scenario, rid: str, **changes: Any) -> Scenario:
    """``scenario`` with robot ``rid`` changed (not re-validated: tests place robots freely)."""
    robots = tuple(dataclasses.replace(r, **changes) if r.id == rid else r for r in scenario.robots)
    return dataclasses.replace(scenario, robots=robots)


def plan_for(scenario_path: Path, tmp: Path) -> dict[str, Any]:
    """The plan ``timelines plan`` makes for the scenario (the CLI's own entry point)."""
    from domain.cli import main

    out = tmp / f"{scenario_path.stem}-plan.json"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["plan", str(scenario_path), "-o", str(out)]) == 0
    plan: dict[str, Any] = json.loads(out.read_text())
    return plan


class Rig:
    """Robots on a bus; see the module docstring."""

    def __init__(
        self,
        scenario: Scenario,
        disturbances: Iterable[Disturbance] = (),
        delays: Delays | None = None,
        seed: int = 0,
        clock: Callable[[Bus], SimClock] | None = None,
    ) -> None:
        self.scenario = scenario
        self.bus = Bus(log=[])
        start = round(scenario.horizon.start * 60)
        self.clock = clock(self.bus) if clock else SimClock(start, self.bus)
        self.env = Environment(scenario, disturbances, delays, seed)
        self.robots: dict[str, SimRobot] = make_robots(self.env, self.clock)
        self.world = WorldState(scenario)
        self.world.attach(self.bus)
        self.statuses: list[Status] = []
        self.fluents: list[Fluents] = []
        self.bus.subscribe("status", self.statuses.append)
        self.bus.subscribe("fluents", self.fluents.append)

    # -- sending

    def command(self, robot: str, activity: str, kind: str, at: int, **params: Any) -> None:
        """Publish a command at ``at``."""
        self.clock.at(
            at, lambda: self.bus.publish(Command(robot, activity, kind, params, self.clock.now))
        )

    def preempt(self, robot: str, activity: str, at: int) -> None:
        self.clock.at(at, lambda: self.bus.publish(Preempt(robot, activity, self.clock.now)))

    def run(self, until: int | None = None) -> None:
        """Run the clock, checking every robot's and the world's invariants after each event."""
        self.bus.pump()
        self.check()
        while (t := self.clock.next_time()) is not None and (until is None or t <= until):
            self.clock.step()
            self.check()

    def check(self) -> None:
        for robot in self.robots.values():
            robot._check()
        self.world._check()

    # -- reading

    def of(self, activity: str) -> list[Status]:
        return [s for s in self.statuses if s.activity == activity]

    def names(self, activity: str) -> list[str]:
        return [s.status for s in self.of(activity)]

    def end(self, activity: str) -> Status:
        [last] = [s for s in self.of(activity) if s.status in ENDS]
        return last

    def fluents_of(self, robot: str) -> list[Fluents]:
        return [f for f in self.fluents if f.robot == robot]

    # -- a minimal executive

    def run_plan(self, plan: dict[str, Any]) -> None:
        """Send every plan activity to its robot in order (at its planned start, or
        when the previous one ends if that is later) and run the day."""
        players = {g["id"]: g["participants"] for g in plan["games"]}
        queues: dict[str, deque[dict[str, Any]]] = defaultdict(deque)
        for act in plan["activities"]:
            queues[act["robot"]].append(act)

        def send_next(robot: str) -> None:
            if not queues[robot]:
                return
            act = queues[robot].popleft()
            keys = ("from", "to", "location", "user", "session", "game", "station")
            params = {k: act[k] for k in keys if k in act}
            if act["kind"] != "move":
                params["duration"] = round((act["end"] - act["start"]) * 60)
            if act["kind"] == "bingo":
                params["players"] = players[act["game"]]
            at = round(act["start"] * 60)
            # at the back of its second: what ends then (a robot undocking from
            # the station this one docks at) goes first, as the dispatcher waits for it
            self.clock.at(at, lambda: self.command(robot, act["id"], act["kind"], at, **params))

        def on_status(st: Status) -> None:
            if st.status in ENDS:
                send_next(st.robot)

        self.bus.subscribe("status", on_status)
        for robot in list(queues):
            send_next(robot)
        self.run()
