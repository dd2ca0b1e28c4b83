"""Lazy refill generation gives exactly the eager order.

The search takes a reservoir flaw's resolvers from
:func:`timelines.heuristics.ordered_reservoir_resolvers`, which sorts blocks
of refills (one gap, a run of alike producers) by their first and makes a
block's others only when it reads on.  At every reservoir node of real solves
(generated days with many stations, re-solves with hints, every order) the
lazy sequence is compared, at that node's state, with the eager one (every
resolver made, then sorted by ``RESOLVER_ORDERS[order]``).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

import timelines.search
from domain.generate import generate
from domain.planning.defaults import DAY_FLAW_ORDER
from domain.planning.model import build
from domain.scenario import parse_scenario
from timelines import RESOLVER_ORDERS, resolve, solve
from timelines.heuristics import ordered_reservoir_resolvers
from timelines.resolvers import Extend, Produce, Resolver, reservoir_resolvers

PAPER = Path(__file__).resolve().parents[1] / "examples" / "paper-day.json"


def signature(r: Resolver) -> tuple[Any, ...]:
    if isinstance(r, Produce):
        return ("produce", r.timeline, id(r.option), r.pos, r.duration, r.score, r.detour)
    assert isinstance(r, Extend)
    return ("extend", r.timeline, r.token.name, r.duration, r.score)


class Checked:
    def __init__(self) -> None:
        self.nodes = 0
        self.longest = 0

    def __call__(self, db: Any, flaw: Any, order: str, hints: Any) -> Any:
        lazy = list(ordered_reservoir_resolvers(db, flaw, order, hints))
        eager = RESOLVER_ORDERS[order](list(reservoir_resolvers(db, flaw)), hints)
        assert [signature(r) for r in lazy] == [signature(r) for r in eager], order
        self.nodes += 1
        self.longest = max(self.longest, len(lazy))
        return iter(lazy)


@pytest.mark.parametrize("order", sorted(RESOLVER_ORDERS))
def test_lazy_refills_come_in_the_eager_order(monkeypatch: pytest.MonkeyPatch, order: str) -> None:
    checked = Checked()
    monkeypatch.setattr(timelines.search, "ordered_reservoir_resolvers", checked)
    for data in (json.loads(PAPER.read_text()), generate("s100", 2)):
        problem = build(parse_scenario(data)).problem
        first = solve(problem, flaw_order=DAY_FLAW_ORDER, resolver_order=order, time_limit=60)
        assert first.solution is not None
        resolve(
            problem, first.solution, flaw_order=DAY_FLAW_ORDER, resolver_order=order, time_limit=60
        )
    # s100 has six stations in one room: a block holds several of them
    assert checked.nodes > 10 and checked.longest > 12
