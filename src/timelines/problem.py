"""The public data model: how a user describes a timeline problem.

A :class:`Problem` holds timelines (state variables, unary/renewable resources),
facts (fixed tokens: what is known of the day) and goals (tokens the planner must
or may place).  A goal lists :class:`Option` objects: each option is one way to
achieve it (a timeline, a value, a duration, a window, relations to the token that
posted it, and the subgoals it brings along).  Nothing here reasons; the search
(:mod:`timelines.search`) reads these descriptions.

Time is integer (the caller's unit, e.g. seconds); ``math.inf`` means unbounded.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field
from typing import Any

from .errors import ModelError

INF = math.inf

#: Allen relations between two tokens ``a REL b``, compiled by :mod:`timelines.plan`.
RELATIONS = (
    "before",
    "after",
    "meets",
    "met_by",
    "equals",
    "during",
    "contains",
    "starts",
    "ends",
    "overlaps",
)


@dataclass(frozen=True)
class Value:
    """What a token says: a predicate name with named parameters."""

    name: str
    params: tuple[tuple[str, Any], ...] = ()

    @staticmethod
    def of(name: str, **params: Any) -> Value:
        """``Value.of("move", frm="a", to="b")``."""
        return Value(name, tuple(sorted(params.items())))

    def get(self, key: str, default: Any = None) -> Any:
        """The parameter ``key`` (or ``default``)."""
        for k, v in self.params:
            if k == key:
                return v
        return default

    def __str__(self) -> str:
        inner = ", ".join(f"{k}={v}" for k, v in self.params)
        return f"{self.name}({inner})"


@dataclass(frozen=True)
class Relate:
    """A relation ``token KIND target`` with a bound on the gap it leaves.

    ``target`` is ``"master"`` (the token that posted the goal) or the name of a
    fact.  For ``before``/``after`` the gap (``target.start - token.end`` for
    before) lies in ``[lo, hi]``; other relations ignore the bounds unless stated
    in :func:`timelines.plan.relation_edges`.
    """

    kind: str
    target: str = "master"
    lo: int = 0
    hi: float = INF

    def __post_init__(self) -> None:
        if self.kind not in RELATIONS:
            raise ModelError(f"unknown relation {self.kind!r}; use one of {', '.join(RELATIONS)}")


@dataclass(frozen=True)
class Option:
    """One way to achieve a goal: a token on ``timeline`` with this value.

    ``state`` is the state-variable value the token needs (e.g. a location); a
    gap between tokens of different states is filled by a transition.
    ``window`` bounds the token: ``start >= window[0]`` and ``end <= window[1]``.
    ``subgoals`` are posted (as required goals) once this option is chosen; their
    ``Relate("…", "master")`` relations refer to this option's token.
    ``choose`` selects between ``min`` and ``max`` of its candidates' bundles.
    """

    timeline: str
    value: Value
    duration: tuple[int, float]
    state: Hashable | None = None
    window: tuple[int, float] | None = None
    relations: tuple[Relate, ...] = ()
    subgoals: tuple[Goal, ...] = ()
    choose: Choose | None = None
    label: str = ""


@dataclass(frozen=True)
class Goal:
    """A token to place, in one of ``options``.

    An ``optional`` goal that cannot be placed is reported (with a reason) rather
    than making the problem infeasible.  ``priority``: lower is tried earlier
    by the ``"priority"`` flaw heuristic.
    """

    name: str
    options: tuple[Option, ...]
    optional: bool = False
    priority: float = 0.0


@dataclass(frozen=True)
class Choose:
    """Pick between ``min`` and ``max`` of ``candidates`` (each a bundle of goals).

    Each candidate is ``(label, goals)``; taking it posts its goals as required
    goals whose ``"master"`` is the option token that carries this choice.
    """

    name: str
    candidates: tuple[tuple[str, tuple[Goal, ...]], ...]
    min: int
    max: int


@dataclass
class Transitions:
    """How a state variable moves between states.

    ``duration(a, b)`` is the least time to go from state ``a`` to ``b`` (``None``
    when not allowed).  It must satisfy the triangle inequality
    (``d(a, c) <= d(a, b) + d(b, c)``), as shortest-path travel times do: the
    planner relies on it when it inserts a token inside a gap.
    ``value(a, b)`` names the transition token (default ``transition(frm, to)``).
    """

    duration: Callable[[Hashable, Hashable], int | None]
    value: Callable[[Hashable, Hashable], Value] = field(
        default=lambda a, b: Value.of("transition", frm=a, to=b)
    )


@dataclass
class Reservoir:
    """A level carried along a state variable's sequence (a battery, fuel...).

    ``usage(value, duration)`` is the change a token brings (negative consumes);
    a producing token's gain is capped at ``hi``.  ``transition_usage(a, b)`` is
    the change of a transition.  After every consuming token and transition the
    level must stay ``>= lo + reserve(state)`` (e.g. enough to reach a charger).
    ``producers`` are option templates the planner inserts when the level runs
    short; their duration is set from ``rate(value)`` and the deficit.
    """

    initial: float
    lo: float
    hi: float
    usage: Callable[[Value, int], float]
    transition_usage: Callable[[Hashable, Hashable], float] = field(default=lambda a, b: 0.0)
    reserve: Callable[[Hashable], float] = field(default=lambda s: 0.0)
    producers: Sequence[Option] = ()
    rate: Callable[[Value], float] = field(default=lambda v: 0.0)

    def __post_init__(self) -> None:
        if not self.lo <= self.initial <= self.hi:
            raise ModelError(
                f"reservoir initial level {self.initial} outside [{self.lo}, {self.hi}]"
            )


@dataclass
class TimelineSpec:
    """A timeline: a state variable (capacity 1, optional transitions/reservoir)
    or a renewable resource of ``capacity`` parallel lanes."""

    name: str
    capacity: int = 1
    transitions: Transitions | None = None
    reservoir: Reservoir | None = None
    initial_state: Hashable | None = None


@dataclass(frozen=True)
class Fact:
    """A fixed token: something known to hold from ``start`` to ``end``."""

    name: str
    timeline: str
    value: Value
    start: int
    end: int
    state: Hashable | None = None


class Problem:
    """A timeline problem: timelines, facts and goals over a horizon."""

    def __init__(self, horizon: tuple[int, int]):
        lo, hi = horizon
        if not (isinstance(lo, int) and isinstance(hi, int)) or lo >= hi:
            raise ModelError(f"horizon {horizon!r} must be two ints with start < end")
        self.horizon = (lo, hi)
        self.timelines: dict[str, TimelineSpec] = {}
        self.facts: list[Fact] = []
        self.goals: list[Goal] = []
        self._fact_names: set[str] = set()
        self._goal_names: set[str] = set()
        self._checked: dict[int, object] = {}  # id -> goal/choice already checked (kept alive)

    def state_variable(
        self,
        name: str,
        *,
        initial_state: Hashable | None = None,
        transitions: Transitions | None = None,
        reservoir: Reservoir | None = None,
    ) -> TimelineSpec:
        """Add a state variable: tokens never overlap; gaps change state by transitions."""
        return self._add(TimelineSpec(name, 1, transitions, reservoir, initial_state))

    def resource(self, name: str, capacity: int = 1) -> TimelineSpec:
        """Add a renewable resource: at most ``capacity`` tokens at once."""
        if not isinstance(capacity, int) or capacity < 1:
            raise ModelError(f"resource {name!r}: capacity must be an int >= 1, got {capacity!r}")
        return self._add(TimelineSpec(name, capacity))

    def fact(
        self,
        name: str,
        timeline: str,
        value: Value,
        start: int,
        end: int,
        state: Hashable | None = None,
    ) -> Fact:
        """Add a fixed token on ``timeline`` over ``[start, end]``."""
        self._need_timeline(timeline, f"fact {name!r}")
        if name in self._fact_names:
            raise ModelError(f"fact name {name!r} used twice; give each fact its own name")
        if not (isinstance(start, int) and isinstance(end, int)) or start > end:
            raise ModelError(
                f"fact {name!r}: start {start!r} and end {end!r} must be ints, start <= end"
            )
        self._need_state(timeline, state, f"fact {name!r}")
        fact = Fact(name, timeline, value, start, end, state)
        self._fact_names.add(name)
        self.facts.append(fact)
        return fact

    def goal(self, goal: Goal) -> Goal:
        """Add a goal; its options must name known timelines; names are unique."""
        if goal.name in self._goal_names:
            raise ModelError(f"goal name {goal.name!r} used twice; give each goal its own name")
        self._check_goal(goal)
        self._goal_names.add(goal.name)
        self.goals.append(goal)
        return goal

    # ------------------------------------------------------------- checking
    def _add(self, spec: TimelineSpec) -> TimelineSpec:
        if spec.name in self.timelines:
            raise ModelError(f"timeline {spec.name!r} defined twice")
        self.timelines[spec.name] = spec
        return spec

    def _need_timeline(self, name: str, who: str) -> None:
        if name not in self.timelines:
            raise ModelError(
                f"{who}: unknown timeline {name!r}; define it first with "
                "state_variable() or resource()"
            )

    def _need_state(self, timeline: str, state: Hashable | None, who: str) -> None:
        """On a state variable with transitions every token needs a state: a
        stateless token there would leave the transition posted around it stale
        once another token is inserted before it."""
        spec = self.timelines[timeline]
        if spec.transitions is not None and state is None:
            raise ModelError(
                f"{who}: timeline {timeline!r} has transitions, so its tokens need "
                "a state; give state=... (the state it needs), or put the token "
                "on a resource"
            )

    def _check_goal(self, goal: Goal) -> None:
        """Check a goal and everything it may post; shared subgoals once. O(size)."""
        if id(goal) in self._checked:
            return
        self._checked[id(goal)] = goal
        if not goal.options:
            raise ModelError(f"goal {goal.name!r} has no options")
        for opt in goal.options:
            self._need_timeline(opt.timeline, f"goal {goal.name!r}")
            self._need_state(opt.timeline, opt.state, f"goal {goal.name!r}")
            lo, hi = opt.duration
            if lo < 0 or lo > hi:
                raise ModelError(
                    f"goal {goal.name!r}: duration {opt.duration!r} needs 0 <= lo <= hi"
                )
            for rel in opt.relations:
                if rel.target != "master" and rel.target not in self._fact_names:
                    raise ModelError(
                        f"goal {goal.name!r}: relation target {rel.target!r} is "
                        "neither 'master' nor a fact name"
                    )
            for sub in opt.subgoals:
                self._check_goal(sub)
            if opt.choose is not None and id(opt.choose) not in self._checked:
                ch = opt.choose
                self._checked[id(ch)] = ch
                if not 0 <= ch.min <= ch.max:
                    raise ModelError(f"choice {ch.name!r}: need 0 <= min <= max")
                for _, bundle in ch.candidates:
                    for sub in bundle:
                        self._check_goal(sub)
