"""Levels of a reservoir carried along a state variable's sequence.

Because a state variable's tokens are totally ordered, the level after each
token is a prefix sum (with producers capped at the maximum): no envelope
reasoning is needed.  During search a token's usage is taken at its minimum
duration: for a refill (whose duration may grow, see :meth:`PlanDB.extend`)
that is conservative as long as a producer's usage does not fall with its
duration; tokens whose consumption grows with duration should be given fixed
durations.  The finished plan's levels are read at the planned durations
(:mod:`timelines.solution`).

Levels depend only on a timeline's sequence and durations, so they are cached
per plan database under the timeline's stamp (:func:`cached_steps`): flaw
detection, refill checks and the load heuristic read the same list.  The cache
belongs to this module (a weak dictionary keyed by the database), not to the
database.

Complexity: O(tokens on the timeline) per evaluation.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable
from dataclasses import dataclass
from weakref import WeakKeyDictionary

from .plan import PlanDB, TimelineState, Token
from .problem import Reservoir

EPS = 1e-9


@dataclass(frozen=True, slots=True)
class Step:
    """The level around one element of the sequence.

    ``token`` is ``None`` for a transition from ``frm`` to ``to`` that precedes
    the token at lane position ``index``; otherwise ``index`` is the token's own
    position.
    """

    index: int
    token: Token | None
    frm: Hashable | None
    to: Hashable | None
    before: float
    after: float
    required: float


@dataclass(frozen=True, slots=True)
class Violation:
    """The first step whose level is below what it requires."""

    timeline: str
    step: Step
    steps: tuple[Step, ...]

    @property
    def deficit(self) -> float:
        """How much is missing after the step."""
        return self.step.required - self.step.after

    def describe(self) -> str:
        st = self.step
        what = st.token.name if st.token is not None else f"transition {st.frm}->{st.to}"
        return (
            f"{self.timeline}: level {st.after:.3f} after {what} is below the "
            f"{st.required:.3f} it needs"
        )


def _min_duration(tok: Token) -> int:
    return int(tok.duration[0])


def steps(tl: TimelineState, duration: Callable[[Token], int] = _min_duration) -> list[Step]:
    """Every transition and token of lane 0 with its levels. O(n).

    ``duration(token)`` is the duration a token's usage is taken at (its
    minimum by default).
    """
    res: Reservoir | None = tl.spec.reservoir
    assert res is not None
    out: list[Step] = []
    level = res.initial
    state = tl.spec.initial_state
    for i, tok in enumerate(tl.lanes[0].tokens):
        if tok.state is not None and state is not None and tok.state != state:
            after = level + res.transition_usage(state, tok.state)
            out.append(
                Step(i, None, state, tok.state, level, after, res.lo + res.reserve(tok.state))
            )
            level = after
        if tok.state is not None:
            state = tok.state
        delta = res.usage(tok.value, duration(tok))
        after = min(res.hi, level + delta) if delta > 0 else level + delta
        need = res.lo if delta > 0 else res.lo + res.reserve(state)
        out.append(Step(i, tok, state, state, level, after, need))
        level = after
    return out


def shortfall(all_steps: list[Step]) -> int | None:
    """Index of the first consuming step that ends below what it requires."""
    for i, st in enumerate(all_steps):
        if st.after < st.required - EPS and st.after < st.before:
            return i
    return None


class Levels:
    """One timeline's levels as of a lane content (``stamp``): the steps, and
    the first violation once asked for (``checked``)."""

    __slots__ = ("checked", "stamp", "steps", "violation")

    def __init__(self, stamp: int, all_steps: list[Step]):
        self.stamp = stamp
        self.steps = all_steps
        self.checked = False
        self.violation: Violation | None = None


LevelCache = dict[str, Levels]

_CACHE: WeakKeyDictionary[PlanDB, LevelCache] = WeakKeyDictionary()


def level_cache(db: PlanDB) -> LevelCache:
    """This module's cache for ``db``: timeline -> its :class:`Levels`."""
    per_db = _CACHE.get(db)
    if per_db is None:
        per_db = _CACHE[db] = {}
    return per_db


def _levels(db: PlanDB, tl: TimelineState, cache: LevelCache | None) -> Levels:
    if cache is None:
        cache = level_cache(db)
    hit = cache.get(tl.name)
    if hit is None or hit.stamp != tl.stamp:
        hit = cache[tl.name] = Levels(tl.stamp, steps(tl))
    return hit


def cached_steps(db: PlanDB, tl: TimelineState, cache: LevelCache | None = None) -> list[Step]:
    """:func:`steps`, computed once per lane content (``cache``: from
    :func:`level_cache`, to save its look-up in a loop)."""
    return _levels(db, tl, cache).steps


def cached_violation(
    db: PlanDB, tl: TimelineState, cache: LevelCache | None = None
) -> Violation | None:
    """:func:`first_violation`, computed once per lane content: a node that
    did not change a timeline pays a look-up for it, not a scan."""
    hit = _levels(db, tl, cache)
    if not hit.checked:
        hit.violation = first_violation(tl, hit.steps)
        hit.checked = True
    return hit.violation


def first_violation(tl: TimelineState, all_steps: list[Step] | None = None) -> Violation | None:
    """The earliest step whose level falls short, or ``None``. O(n)."""
    if all_steps is None:
        all_steps = steps(tl)
    i = shortfall(all_steps)
    return None if i is None else Violation(tl.name, all_steps[i], tuple(all_steps))
