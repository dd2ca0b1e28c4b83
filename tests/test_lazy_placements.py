"""Lazy, best-first placement generation gives exactly the eager order.

The search takes a goal's resolvers from
:func:`timelines.heuristics.ordered_goal_resolvers`, which expands a source
(option x timeline x lane) only once no placement found so far sorts before
that source's floor.  These tests wrap it: at every goal node of real solves
(random engine problems, generated days, re-solves from a previous plan with
its hints, runs weighing preferred relations) the lazy sequence is compared,
at that node's state, with the eager one — every placement generated, then
sorted by ``RESOLVER_ORDERS[order]`` — resolver by resolver, Drop and its
reasons included.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from test_engine_properties import problems

import timelines.search
from domain.generate import generate
from domain.planning.defaults import DAY_FLAW_ORDER
from domain.planning.model import build
from domain.scenario import parse_scenario
from timelines import RESOLVER_ORDERS, Problem, Solver, resolve, resolvers, solve
from timelines.heuristics import ORDER_FLOORS, ORDER_KEYS, ordered_goal_resolvers
from timelines.resolvers import (
    Drop,
    Place,
    Resolver,
    Source,
    SourceGroup,
    goal_resolvers,
    spent_order,
    spent_share,
)
from timelines.search import Knobs, _Run

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper-day.json"
ORDERS = sorted(RESOLVER_ORDERS)


def signature(r: Resolver) -> tuple[Any, ...]:
    if isinstance(r, Place):
        return (
            "place",
            r.option_index,
            r.timeline,
            r.lane,
            r.pos,
            r.unkept,
            r.est,
            r.score,
            r.load,
            r.detour,
            r.squeeze,
            r.disorder,
            r.lft,
        )
    assert isinstance(r, Drop)
    return ("drop", tuple(x.describe() for x in r.reasons))


class Checked:
    """``ordered_goal_resolvers`` that also generates every placement eagerly,
    sorts them, and asserts the two sequences are the same."""

    def __init__(self) -> None:
        self.nodes = 0
        self.resolvers = 0

    def __call__(self, db: Any, flaw: Any, order: str, hints: Any) -> Any:
        lazy = list(ordered_goal_resolvers(db, flaw, order, hints))
        eager = RESOLVER_ORDERS[order](list(goal_resolvers(db, flaw)), hints)
        assert [signature(r) for r in lazy] == [signature(r) for r in eager], (
            f"{flaw.open.goal.name} ({order})"
        )
        self.nodes += 1
        self.resolvers += len(lazy)
        return iter(lazy)


@pytest.fixture
def checked(monkeypatch: pytest.MonkeyPatch) -> Checked:
    c = Checked()
    monkeypatch.setattr(timelines.search, "ordered_goal_resolvers", c)
    return c


def test_every_order_has_a_key_and_a_floor() -> None:
    assert set(ORDER_KEYS) == set(ORDER_FLOORS) == set(RESOLVER_ORDERS)


@settings(
    max_examples=60,
    deadline=None,
    suppress_health_check=[
        HealthCheck.too_slow,
        HealthCheck.data_too_large,
        HealthCheck.function_scoped_fixture,
    ],
)
@given(problems(), st.sampled_from(ORDERS), st.booleans())
def test_lazy_order_is_the_eager_order_on_random_problems(
    checked: Checked, problem: Problem, order: str, replay: bool
) -> None:
    first = solve(problem, resolver_order=order, node_limit=2000, time_limit=5.0)
    if replay and first.solution is not None:
        resolve(problem, first.solution, resolver_order=order, node_limit=2000, time_limit=5.0)


@pytest.mark.parametrize("order", ORDERS)
def test_lazy_order_is_the_eager_order_on_days(checked: Checked, order: str) -> None:
    days = [json.loads(PAPER.read_text()), generate("s40", 1)]
    for data in days:
        problem = build(parse_scenario(data)).problem
        first = solve(
            problem,
            flaw_order=DAY_FLAW_ORDER,
            resolver_order=order,
            improve=True,
            fallback=True,
            time_limit=60,
        )
        assert first.solution is not None
        resolve(
            problem, first.solution, flaw_order=DAY_FLAW_ORDER, resolver_order=order, time_limit=60
        )
    assert checked.nodes > 100 and checked.resolvers > checked.nodes


@pytest.mark.parametrize("order", ["balance", "least-travel"])
def test_lazy_order_is_the_eager_order_weighing_preferred_relations(
    checked: Checked, order: str
) -> None:
    """Reminders prefer to end close to their game: with ``prefer`` on, each
    option has three variants (sources), each with its own window."""
    problem = build(parse_scenario(json.loads(PAPER.read_text()))).problem
    solver = Solver(problem, flaw_order=DAY_FLAW_ORDER, time_limit=60)
    run = _Run(
        solver,
        solver._default_bounds(),
        float("inf"),
        None,
        frozenset(),
        knobs=Knobs(order=order, prefer=True),
    )
    result = run.result(0.0)
    assert result.solution is not None
    assert checked.nodes > 20


def _count_sources(monkeypatch: pytest.MonkeyPatch) -> dict[str, int]:
    """Count the sources the merge makes (asserting each pool's order by spent
    share, ties in pool order) and those the eager enumeration makes."""
    made = {"lazy": 0, "eager": 0}
    members, entries = SourceGroup.members, resolvers.goal_entries

    def counted_members(group: SourceGroup, db: Any, skip: Any) -> Any:
        pool = group.option.timelines
        shares = [spent_share(db, db.timelines[name]) for name in pool]
        assert spent_order(db, pool) == sorted(range(len(pool)), key=lambda k: (shares[k], k))
        for got in members(group, db, skip):
            made["lazy"] += 1
            yield got

    def counted_entries(db: Any, og: Any) -> Any:
        for e in entries(db, og):
            made["eager"] += isinstance(e, Source)
            yield e

    monkeypatch.setattr(SourceGroup, "members", counted_members)
    monkeypatch.setattr(resolvers, "goal_entries", counted_entries)
    return made


def _solve_s100() -> None:
    problem = build(parse_scenario(generate("s100", 1))).problem
    result = solve(problem, flaw_order=DAY_FLAW_ORDER, resolver_order="balance", time_limit=60)
    assert result.solution is not None


def test_a_fleet_goal_is_merged_in_spent_order(
    checked: Checked, monkeypatch: pytest.MonkeyPatch
) -> None:
    """An s100 day (ten robots, every request open to the whole fleet): each
    pool's sources enter the merge by spent battery share, and the lazy order
    is still the eager one at every goal node."""
    made = _count_sources(monkeypatch)
    _solve_s100()
    assert checked.nodes > 200 and made["lazy"] > 0


def test_a_fleet_goal_makes_few_sources(monkeypatch: pytest.MonkeyPatch) -> None:
    """Unchecked (the search takes only the resolvers it tries), the merge
    makes fewer sources than the eager enumeration would at the same nodes
    (one per option variant, robot and lane): 55 % of them on this day with
    ten robots (30 % at s400, forty robots)."""
    made = _count_sources(monkeypatch)
    real = timelines.search.ordered_goal_resolvers

    def counting(db: Any, flaw: Any, order: str, hints: Any) -> Any:
        sum(1 for _ in resolvers.goal_entries(db, flaw.open))  # counted as eager
        return real(db, flaw, order, hints)

    monkeypatch.setattr(timelines.search, "ordered_goal_resolvers", counting)
    _solve_s100()
    assert 0 < made["lazy"] < 0.6 * made["eager"]
