"""A finished search leaves no garbage cycle behind: its stack's frames (each
resolver generator refers back to the run) are let go when the run ends, so
they are freed by reference counting even with the cyclic garbage collector
paused, as ``plan_day`` pauses it."""

from __future__ import annotations

import gc
import types

from domain.generate import generate
from domain.planning.defaults import DAY_FLAW_ORDER, DAY_RESOLVER_ORDER
from domain.planning.model import build
from domain.scenario import parse_scenario
from timelines import solve
from timelines.resolvers import Place, Source


def _left(kinds: tuple[type, ...]) -> int:
    return sum(isinstance(x, kinds) for x in gc.get_objects())


def test_a_solved_day_leaves_no_resolver_generators_or_candidates_behind() -> None:
    problem = build(parse_scenario(generate("s40", 1))).problem
    kinds = (Source, Place, types.GeneratorType)  # a frame's resolvers and what they hold
    gc.collect()
    before = _left(kinds)
    was = gc.isenabled()
    gc.disable()
    try:
        result = solve(
            problem,
            flaw_order=DAY_FLAW_ORDER,
            resolver_order=DAY_RESOLVER_ORDER,
            improve=True,
            time_limit=60,
        )
        assert result.solution is not None and result.stats.nodes > 20
        assert _left(kinds) == before
    finally:
        if was:
            gc.enable()
