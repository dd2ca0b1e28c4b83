#!/usr/bin/env python3
"""A planetary rover's sol, planned with the ``timelines`` engine.

The rover is a *state variable* over sites (base, crater, ridge, dune); driving
between sites is a transition whose duration is the grid distance.  It carries
a *battery reservoir*: driving costs 1 % per minute, instruments cost their own
share, and the solar panel (unfolded at the base, the only flat sunny spot)
recharges 2 % per minute — the planner inserts recharges where the battery
would run short, and keeps enough charge everywhere to drive back to the base.

Science goals are to be done at given sites within time windows.  The orbiter
passes overhead three times: the passes are *facts* on a ``comm`` timeline,
and each downlink must happen *during* one of them (one option per pass).  The
panorama image must be taken *before* it is sent: the downlink goal carries it
as a subgoal with ``Relate("before", "master")``.

Run:  PYTHONPATH=src python examples/rover.py
"""

from __future__ import annotations

import sys
from collections.abc import Hashable, Iterable

from timelines import (
    Goal,
    Option,
    PlannedToken,
    Problem,
    Relate,
    Reservoir,
    Result,
    Transitions,
    Value,
    solve,
)

#: Site coordinates on a grid; one cell takes one minute to drive.
SITES = {"base": (0, 0), "crater": (12, 5), "ridge": (20, 18), "dune": (4, 15)}

#: Orbiter passes (minutes after wake-up).
PASSES = {"pass-1": (100, 130), "pass-2": (260, 300), "pass-3": (420, 450)}

#: Battery use of each activity (% per activity) and of driving (% per minute).
COST = {"drill": 20.0, "spectra": 10.0, "image": 5.0, "weather": 2.0}
DRIVE_COST = 1.0
SOLAR_RATE = 2.0


def drive_time(a: Hashable, b: Hashable) -> int:
    """Manhattan distance between two sites (a metric: the triangle inequality holds)."""
    (xa, ya), (xb, yb) = SITES[str(a)], SITES[str(b)]
    return abs(xa - xb) + abs(ya - yb)


def usage(value: Value, duration: int) -> float:
    """Battery change of a token: recharges gain, instruments cost."""
    if value.name == "recharge":
        return SOLAR_RATE * duration
    return -COST.get(value.name, 0.0)


def build() -> Problem:
    """The rover's day as a timeline problem."""
    p = Problem((0, 480))
    battery = Reservoir(
        initial=70.0, lo=10.0, hi=100.0, usage=usage,
        transition_usage=lambda a, b: -DRIVE_COST * drive_time(a, b),
        reserve=lambda site: DRIVE_COST * drive_time(site, "base"),  # always able to get home
        producers=(Option("rover", Value.of("recharge"), (1, 480), state="base"),),
        rate=lambda v: SOLAR_RATE)
    p.state_variable("rover", initial_state="base",
                     transitions=Transitions(drive_time,
                                             lambda a, b: Value.of("drive", frm=a, to=b)),
                     reservoir=battery)
    p.resource("comm")   # when the orbiter is overhead (facts only)
    p.resource("radio")  # the rover's transmitter
    # The rover wakes up at the base: this fixes where its first drive starts.
    p.fact("wake-up", "rover", Value.of("wake-up"), 0, 5, state="base")
    for name, (start, end) in PASSES.items():
        p.fact(name, "comm", Value.of("orbiter-overhead"), start, end)

    def science(name: str, what: str, site: str, minutes: int, window: tuple[int, int],
                optional: bool = False) -> Goal:
        return Goal(name, (Option("rover", Value.of(what, site=site), (minutes, minutes),
                                  state=site, window=window),), optional=optional)

    p.goal(science("drill-crater", "drill", "crater", 40, (30, 200)))
    p.goal(science("spectra-ridge", "spectra", "ridge", 25, (150, 360)))
    p.goal(science("weather-base", "weather", "base", 10, (0, 480)))
    # The panorama of the dune field is sent in one of the passes; it must be taken before.
    panorama = Goal("panorama-dune", (Option(
        "rover", Value.of("image", site="dune"), (15, 15), state="dune",
        relations=(Relate("before", "master"),)),))
    p.goal(Goal("downlink-panorama", tuple(
        Option("radio", Value.of("send", data="panorama"), (10, 10), label=f"in {pass_}",
               relations=(Relate("during", pass_),), subgoals=(panorama,))
        for pass_ in PASSES)))
    p.goal(Goal("downlink-status", tuple(
        Option("radio", Value.of("send", data="status"), (5, 5), label=f"in {pass_}",
               relations=(Relate("during", pass_),))
        for pass_ in PASSES)))
    return p


def fmt(x: float) -> str:
    """A time or level for the table."""
    if x in (float("inf"), float("-inf")):
        return "inf"
    return f"{x:g}"


def table(tokens: Iterable[PlannedToken]) -> str:
    """The plan as an aligned text table, one row per token."""
    head = ("start", "end", "timeline", "token", "activity", "site", "dispatch window", "battery")
    rows = [head]
    for t in tokens:
        battery = "" if t.level_after is None else f"{t.level_before:.0f} -> {t.level_after:.0f}"
        site = f"{t.frm} -> {t.to}" if t.transition else (t.state or "")
        name = "(drive)" if t.transition else t.name
        rows.append((fmt(t.start), fmt(t.end), t.timeline, name, str(t.value), str(site),
                     f"[{fmt(t.earliest_start)}, {fmt(t.latest_start)}]", battery))
    widths = [max(len(r[i]) for r in rows) for i in range(len(head))]
    lines = ["  ".join(c.ljust(w) for c, w in zip(r, widths)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def plan() -> tuple[Problem, Result]:
    """Build and solve the rover's day."""
    problem = build()
    return problem, solve(problem, time_limit=10.0)


def main() -> int:
    """Print the plan; exit 0 when solved."""
    problem, result = plan()
    print(f"Rover sol: {len(problem.goals)} goals, status {result.status.value} "
          f"({result.stats.nodes} nodes, {result.stats.backtracks} backtracks, "
          f"{result.stats.time_s * 1000:.0f} ms)")
    if not result.solved:
        print(f"no plan: {result.explanation}")
        return 1
    sol = result.solution
    assert sol is not None
    print()
    print(table(sol.tokens()))
    down = sol.token("downlink-panorama")
    image = sol.token("panorama-dune")
    pass_ = next(n for n, (s, e) in PASSES.items() if s <= down.start and down.end <= e)
    print()
    print(f"panorama taken {fmt(image.start)}-{fmt(image.end)}, "
          f"sent {fmt(down.start)}-{fmt(down.end)} during {pass_}")
    recharges = [t for t in sol.timelines["rover"] if t.value.name == "recharge"]
    print(f"recharges inserted by the planner: {len(recharges)}")
    for name, reason in sol.dropped:
        print(f"dropped {name}: {reason}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
