"""Refills (reservoir producers inserted by the planner): lengths, extension,
windows and relations, names, and what the read-back shows.

Every plan goes through the independent checker (:mod:`plan_checker`).
"""

from __future__ import annotations

import math
from typing import Any

import pytest
from plan_checker import assert_valid

from timelines import (
    Goal,
    Option,
    Problem,
    Relate,
    Reservoir,
    Result,
    Status,
    Transitions,
    Value,
    solve,
)

INF = math.inf


def drive(a: str, b: str) -> int:
    return 0 if a == b else 10


def rover(initial: float = 15.0, producer: Option | None = None, hi: float = 100.0) -> Problem:
    """A state variable 'rv' (base/far, 10 to drive, 10 of charge per drive) with a
    battery: work costs 10, charging at the base gains 2 per time unit."""
    p = Problem((0, 100))
    producer = producer or Option("rv", Value.of("charge"), (1, 100), state="base")

    def usage(v: Value, d: int) -> float:
        return {"charge": 2.0 * d, "work": -10.0, "sun": 5.0}.get(v.name, 0.0)

    p.state_variable(
        "rv",
        initial_state="base",
        transitions=Transitions(drive),
        reservoir=Reservoir(
            initial=initial,
            lo=0.0,
            hi=hi,
            usage=usage,
            transition_usage=lambda a, b: -float(drive(a, b)),
            producers=(producer,),
            rate=lambda v: 2.0,
        ),
    )
    return p


def work(name: str, window: tuple[int, float], state: str = "far", **kw: Any) -> Goal:
    return Goal(name, (Option("rv", Value.of("work"), (5, 5), state=state, window=window),), **kw)


def solved(p: Problem, **options: Any) -> Result:
    res = solve(p, **options)
    assert res.status is Status.SOLVED, res.explanation
    assert_valid(p, res.solution)
    return res


def refills(res: Result, timeline: str = "rv") -> list[Any]:
    return [t for t in res.solution.timelines[timeline] if t.refill]


def test_a_refill_long_enough_for_the_whole_trip_is_found() -> None:
    """Issue 7, bug 1: INFEASIBLE was claimed; the plan charges 0-8 (31 -> 21 -> 11 -> 1)."""
    p = rover()
    for i, w in enumerate([(20, 30), (30, 40)]):
        p.goal(work(f"w{i}", w))
    res = solved(p)
    [charge] = refills(res)
    assert (charge.start, charge.end) == (0, 8)
    assert (charge.level_before, charge.level_after) == (15, 31)
    assert [t.level_after for t in res.solution.timelines["rv"]] == [31, 21, 11, 1]
    assert res.solution.token("w1").start == 30


def test_a_refill_is_extended_rather_than_doubled() -> None:
    """The second shortfall extends the first refill (its minimum duration grows)."""
    p = rover()
    for i, w in enumerate([(20, 30), (30, 40)]):
        p.goal(work(f"w{i}", w))
    res = solved(p, flaw_order="fifo")
    [charge] = refills(res)
    assert charge.duration == (8, 100)
    assert res.stats.flaws.get("reservoir", 0) >= 2


def test_the_producer_window_is_kept() -> None:
    """Issue 7, bug 2: the refill went at [0, 48] although its window starts at 40."""
    p = Problem((0, 100))
    p.state_variable(
        "rv",
        reservoir=Reservoir(
            initial=5.0,
            lo=0.0,
            hi=100.0,
            usage=lambda v, d: 2.0 * d if v.name == "charge" else -10.0,
            producers=(Option("rv", Value.of("charge"), (1, 100), window=(40, 100)),),
            rate=lambda v: 2.0,
        ),
    )
    p.goal(Goal("work", (Option("rv", Value.of("work"), (5, 5), window=(60, 100)),)))
    res = solved(p)
    [charge] = refills(res)
    assert charge.start >= 40 and charge.end <= res.solution.token("work").start


def test_the_producer_relations_are_kept() -> None:
    """A solar panel charges only while the sun is up (a fact on another timeline)."""
    p = rover(
        producer=Option(
            "rv",
            Value.of("charge"),
            (1, 100),
            state="base",
            relations=(Relate("during", "daylight"),),
        )
    )
    p.resource("sky")
    p.fact("daylight", "sky", Value.of("sun"), 10, 60)
    p.goal(work("w", (0, 100), state="base"))
    p.goal(work("w2", (0, 100), state="base"))
    res = solved(p)
    for charge in refills(res):
        assert 10 <= charge.start and charge.end <= 60


def test_refill_names_and_flag() -> None:
    """Refills are named value@timeline#k (k from 1) and flagged; their subgoals
    get the refill's name as a prefix."""
    p = rover(
        initial=5.0,
        producer=Option(
            "rv",
            Value.of("charge"),
            (1, 100),
            state="base",
            subgoals=(
                Goal(
                    "plug",
                    (
                        Option(
                            "socket", Value.of("in-use"), (0, INF), relations=(Relate("equals"),)
                        ),
                    ),
                ),
            ),
        ),
    )
    p.resource("socket")
    p.goal(work("w0", (0, 40)))
    p.goal(work("w1", (60, 100)))
    res = solved(p)
    names = [t.name for t in refills(res)]
    assert names and names == [f"charge@rv#{k}" for k in range(1, len(names) + 1)]
    plugs = [t.name for t in res.solution.timelines["socket"]]
    assert sorted(plugs) == sorted(f"{n}/plug" for n in names)
    assert not any(t.refill for t in res.solution.timelines["socket"])


def test_a_full_refill_does_not_make_a_later_one_overflow() -> None:
    """A fill-up inserted before an existing refill is kept below what would make
    that one gain more than fills it: the later refill still ends when full."""
    p = rover(initial=10.0, hi=20.0)
    p.goal(work("late", (80, 100), state="base"))
    p.goal(work("late2", (85, 100), state="base"))
    p.goal(work("early", (10, 40), state="base"))
    p.goal(work("early2", (12, 40), state="base"))
    res = solved(p, flaw_order="fifo")
    charges = refills(res)
    assert len(charges) >= 2
    for charge in charges:
        # not cut short by the read-back (that would show as duration (d, d))
        assert charge.duration == (charge.end - charge.start, 100)
        assert charge.level_before + 2.0 * (charge.end - charge.start) <= 20.0


def test_a_refill_kept_after_it_is_full_shows_as_waiting() -> None:
    """A producing goal placed before a refill raises the level it starts at: the
    refill's interval then ends when the battery is full (the rest is waiting),
    and the STN carries the new end."""
    p = rover(initial=0.0, hi=20.0)
    p.goal(work("late", (60, 100), state="base"))  # refill 0 -> 20 before it
    p.goal(
        Goal("sunbath", (Option("rv", Value.of("sun"), (5, 5), state="base", window=(0, 10)),))
    )  # +5 before the refill
    res = solved(p, flaw_order="fifo")
    [charge] = refills(res)
    assert charge.level_after == 20.0
    assert charge.end - charge.start == math.ceil((20.0 - charge.level_before) / 2.0)
    stn = res.solution.stn
    assert stn.earliest(charge.end_tp) == charge.end
    assert charge.duration == (charge.end - charge.start,) * 2


def test_a_failure_with_producers_is_not_claimed_infeasible() -> None:
    """Refill lengths and places are a heuristic choice: when the search fails with
    a shortfall it tried to refill, it says LIMIT and why, not INFEASIBLE."""
    p = rover(initial=5.0)
    p.goal(work("w0", (10, 16)))  # needs a charge of 3 and the drive by 10: cannot
    res = solve(p)
    assert res.status is Status.LIMIT and res.solution is None
    assert "not complete" in res.explanation and "rv" in res.explanation


def test_a_failure_without_producers_is_still_a_proof() -> None:
    p = Problem((0, 100))
    p.state_variable(
        "rv", reservoir=Reservoir(initial=5.0, lo=0.0, hi=10.0, usage=lambda v, d: -3.0)
    )
    for i in range(2):
        p.goal(Goal(f"w{i}", (Option("rv", Value.of("work"), (5, 5)),)))
    res = solve(p)
    assert res.status is Status.INFEASIBLE and res.explanation


def test_producers_must_be_on_their_timeline_and_have_no_master() -> None:
    from timelines import ModelError

    with pytest.raises(ModelError, match="a refill goes on the state variable itself"):
        rover(producer=Option("elsewhere", Value.of("charge"), (1, 100), state="base"))
    with pytest.raises(ModelError, match="a refill has no master"):
        rover(
            producer=Option(
                "rv", Value.of("charge"), (1, 100), state="base", relations=(Relate("during"),)
            )
        )
    p = rover(
        producer=Option(
            "rv",
            Value.of("charge"),
            (1, 100),
            state="base",
            relations=(Relate("during", "nowhere"),),
        )
    )
    with pytest.raises(ModelError, match="relation target 'nowhere'"):
        solve(p)
