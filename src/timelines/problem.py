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
from collections.abc import Callable, Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .errors import ModelError, UnknownName

if TYPE_CHECKING:
    from .solution import Solution

#: A plan's cost (lower is better): a function of the finished plan's tokens.
Cost = Callable[["Solution"], float]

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
    """A relation ``token KIND target`` between the token being placed and another.

    ``target`` is ``"master"`` (the token that posted the goal: the option that
    listed it as a subgoal, or the refill that brought it), the name of a fact,
    or the name of a top-level goal already in the problem.  A relation to a
    goal is posted when both tokens are placed, whichever comes first; if that
    goal is dropped (it is optional) the relation is vacuous.

    Semantics, with ``a`` the token and ``b`` the target, all inequalities
    non-strict (tokens may share endpoints, e.g. ``during`` allows
    ``a.start == b.start``):

    ============  ==================================================
    ``before``    ``b.start - a.end`` in ``[lo, hi]``
    ``after``     ``a.start - b.end`` in ``[lo, hi]``
    ``meets``     ``a.end == b.start``
    ``met_by``    ``a.start == b.end``
    ``equals``    same start and same end
    ``during``    ``b.start <= a.start`` and ``a.end <= b.end``
    ``contains``  ``a.start <= b.start`` and ``b.end <= a.end``
    ``starts``    same start, ``a.end <= b.end``
    ``ends``      same end, ``b.start <= a.start``
    ``overlaps``  ``a.start <= b.start <= a.end <= b.end``
    ============  ==================================================

    ``lo``/``hi`` bound the gap of ``before``/``after`` only.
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

    ``timeline`` may also be a *pool*, a tuple of timeline names: the token
    goes on any one of them and the planner picks which (as if the option
    were listed once per timeline, in the pool's order, without building a
    copy per timeline: a request any robot of a fleet may serve is one option
    whatever the fleet's size).  A placement's decision, the hints and the
    token name the timeline chosen; :attr:`timelines` is the pool (one name
    for a plain option).

    ``state`` is the state-variable value the token needs (e.g. a location); a
    gap between tokens of different states is filled by a transition.
    ``window`` bounds the token: ``start >= window[0]`` and ``end <= window[1]``.
    ``relations`` tie the token to its master, a fact or another goal (:class:`Relate`).
    ``subgoals`` are posted (as required goals) once this option is chosen; their
    ``Relate("…", "master")`` relations refer to this option's token.
    ``choose`` selects between ``min`` and ``max`` of its candidates' bundles.
    ``prefer``: relations (:class:`Relate`) the plan should keep when nothing
    else suffers, the most wanted first (a ladder such as "end at most an hour
    before the master", then "at most three").  Like the cost, they are the
    optimiser's business (``solve(..., optimise=seconds)``): the first plan
    keeps none; when the optimiser re-inserts a goal, each placement is tried
    keeping them all, then without the first, the first two... and without
    any, and among placements adding the same travel the one keeping more
    comes first; fewer relations left out
    (:attr:`timelines.Solution.unpreferred`) break ties of the cost.
    """

    timeline: str | tuple[str, ...]
    value: Value
    duration: tuple[int, float]
    state: Hashable | None = None
    window: tuple[int, float] | None = None
    relations: tuple[Relate, ...] = ()
    subgoals: tuple[Goal, ...] = ()
    choose: Choose | None = None
    label: str = ""
    prefer: tuple[Relate, ...] = ()

    @property
    def timelines(self) -> tuple[str, ...]:
        """The timelines the token may go on: the pool, or ``(timeline,)``."""
        t = self.timeline
        return (t,) if isinstance(t, str) else t


@dataclass(frozen=True)
class Goal:
    """A token to place, in one of ``options``.

    An ``optional`` goal that cannot be placed is reported (with a reason) rather
    than making the problem infeasible.  ``priority``: lower is worked on
    earlier, inside each class of goals the search distinguishes (required goals
    before optional ones): it is the first key of every flaw order, and the only
    one of ``flaw_order="priority"`` (ties: the order goals were added in).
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
    short (a *refill*): options on this state variable whose ``window`` and
    ``relations`` (to facts or goals; ``"master"`` has no meaning here) hold for
    every refill, and whose subgoals are posted with the refill as master.  A
    refill's duration is ``[need, inf)``: the planner sets ``need`` from the
    deficit and ``rate(value)`` (gain per time unit), and may raise it later
    (extend the refill) rather than insert another next to it.  A producer's
    ``usage`` must not fall as its duration grows.

    Refill tokens are named ``{value.name}@{timeline}#{k}`` (``k`` = 1, 2...
    in the order the search inserted them); their subgoals
    ``{refill name}/{subgoal name}``.  :attr:`PlannedToken.refill` marks them.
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
    """A timeline problem: timelines, facts and goals over a horizon.

    Goals and facts can be removed or replaced between solves (an executive
    re-solves as the day changes); a goal or fact that another goal's
    relation names cannot be removed while that goal is there.

    ``cost``: what the optimiser lowers (``solve(..., optimise=seconds)``), a
    function of a finished :class:`~timelines.Solution`; ``None`` (the
    default) is the total transition time
    (:func:`timelines.optimise.transition_time`).
    """

    def __init__(self, horizon: tuple[int, int], *, cost: Cost | None = None):
        lo, hi = horizon
        if not (isinstance(lo, int) and isinstance(hi, int)) or lo >= hi:
            raise ModelError(f"horizon {horizon!r} must be two ints with start < end")
        if cost is not None and not callable(cost):
            raise ModelError(f"cost {cost!r}: give a function of a Solution, or None")
        self.horizon = (lo, hi)
        self.cost = cost
        self.timelines: dict[str, TimelineSpec] = {}
        self.facts: list[Fact] = []
        self.goals: list[Goal] = []
        self._fact_names: set[str] = set()
        self._goal_names: dict[str, Goal] = {}  # name -> the goal (kept by goal/remove/replace)
        self._checked: dict[int, object] = {}  # id -> goal/choice already checked (kept alive)
        # (timeline name or id of a pool, state) -> the timeline or pool, checked
        self._pools: dict[tuple[str | int, Hashable | None], str | tuple[str, ...]] = {}
        # id(goal) -> (goal, its relation targets and everything it may post: (who, target))
        self._targets: dict[int, tuple[Goal, tuple[tuple[str, str], ...]]] = {}

    def state_variable(
        self,
        name: str,
        *,
        initial_state: Hashable | None = None,
        transitions: Transitions | None = None,
        reservoir: Reservoir | None = None,
    ) -> TimelineSpec:
        """Add a state variable: tokens never overlap; gaps change state by transitions."""
        spec = TimelineSpec(name, 1, transitions, reservoir, initial_state)
        if reservoir is not None:
            self._check_producers(spec, reservoir)
        return self._add(spec)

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
        if name in self._fact_names:
            raise ModelError(f"fact name {name!r} used twice; give each fact its own name")
        fact = self._make_fact(name, timeline, value, start, end, state)
        self._fact_names.add(name)
        self.facts.append(fact)
        return fact

    def goal(self, goal: Goal) -> Goal:
        """Add a goal; its options must name known timelines; names are unique.

        Relations may name facts and goals already in the problem.
        """
        if goal.name in self._goal_names:
            raise ModelError(f"goal name {goal.name!r} used twice; give each goal its own name")
        self._check_top_goal(goal)
        self._goal_names[goal.name] = goal
        self.goals.append(goal)
        return goal

    # ------------------------------------------------------- changing it
    def remove_goal(self, name: str) -> Goal:
        """Take goal ``name`` out of the problem and return it."""
        i = self._goal_index(name)
        self._refuse_if_named(name, "goal")
        del self._goal_names[name]
        return self.goals.pop(i)

    def replace_goal(self, goal: Goal) -> Goal:
        """Put ``goal`` in the place of the goal with the same name; return the old one."""
        i = self._goal_index(goal.name)
        self._check_top_goal(goal)
        old, self.goals[i] = self.goals[i], goal
        self._goal_names[goal.name] = goal
        return old

    def remove_fact(self, name: str) -> Fact:
        """Take fact ``name`` out of the problem and return it."""
        i = self._fact_index(name)
        self._refuse_if_named(name, "fact")
        self._fact_names.discard(name)
        return self.facts.pop(i)

    def replace_fact(
        self,
        name: str,
        timeline: str,
        value: Value,
        start: int,
        end: int,
        state: Hashable | None = None,
    ) -> Fact:
        """Replace fact ``name`` (same arguments as :meth:`fact`); return the old one."""
        i = self._fact_index(name)
        new = self._make_fact(name, timeline, value, start, end, state)
        old, self.facts[i] = self.facts[i], new
        return old

    def goal_tree(self) -> Iterator[Goal]:
        """Every goal object the problem may post, once each: its goals, their
        subgoals and choice candidates' bundles, and the reservoir producers'
        subgoals (:func:`walk_goals`). O(goal tree)."""
        roots: list[Goal] = list(self.goals)
        for spec in self.timelines.values():
            if spec.reservoir is not None:
                roots.extend(sub for opt in spec.reservoir.producers for sub in opt.subgoals)
        return walk_goals(roots)

    def goal_named(self, name: str) -> Goal:
        """The top-level goal called ``name``. O(1) (the goals added, removed
        and replaced through :meth:`goal`, :meth:`remove_goal` and
        :meth:`replace_goal` are indexed by name)."""
        goal = self._goal_names.get(name)
        return goal if goal is not None else self.goals[self._goal_index(name)]

    # ------------------------------------------------------------- checking
    def _goal_index(self, name: str) -> int:
        for i, g in enumerate(self.goals):
            if g.name == name:
                return i
        raise UnknownName(f"no goal named {name!r} in the problem; its goals: {_some(self.goals)}")

    def _fact_index(self, name: str) -> int:
        for i, f in enumerate(self.facts):
            if f.name == name:
                return i
        raise UnknownName(f"no fact named {name!r} in the problem; its facts: {_some(self.facts)}")

    def _refuse_if_named(self, name: str, what: str) -> None:
        """A goal or fact that a relation names must stay (remove the relation first)."""
        users = [g.name for g in self.goals if any(t == name for _, t in self._goal_targets(g))]
        users += [
            f"a refill of {tl}"
            for tl, spec in self.timelines.items()
            if spec.reservoir is not None
            for opt in spec.reservoir.producers
            if any(r.target == name for r in opt.relations)
        ]
        users = [u for u in users if u != name]
        if users:
            raise ModelError(
                f"{what} {name!r} is named by a relation of {', '.join(map(repr, users))}; "
                "remove or replace those first"
            )

    def _make_fact(
        self, name: str, timeline: str, value: Value, start: int, end: int, state: Hashable | None
    ) -> Fact:
        self._need_timeline(timeline, f"fact {name!r}")
        if name in self._goal_names:
            raise ModelError(
                f"fact name {name!r} is a goal's name; relations could not tell them apart"
            )
        if not (isinstance(start, int) and isinstance(end, int)) or start > end:
            raise ModelError(
                f"fact {name!r}: start {start!r} and end {end!r} must be ints, start <= end"
            )
        self._need_state(timeline, state, f"fact {name!r}")
        return Fact(name, timeline, value, start, end, state)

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

    def _check_producers(self, spec: TimelineSpec, res: Reservoir) -> None:
        for opt in res.producers:
            who = f"producer {opt.value} of {spec.name!r}"
            if opt.timeline != spec.name:
                raise ModelError(
                    f"{who}: its option names timeline {opt.timeline!r}; a refill "
                    f"goes on the state variable itself ({spec.name!r})"
                )
            if spec.transitions is not None and opt.state is None:
                raise ModelError(f"{who}: {spec.name!r} has transitions, so give state=...")
            if any(r.target == "master" for r in opt.relations):
                raise ModelError(f"{who}: a refill has no master; relate it to facts or goals")

    def check_references(self) -> None:
        """Every relation target of the refills names a fact or a goal of the problem
        (goals' own targets are checked as they are added). Called by the solver."""
        for tl, spec in self.timelines.items():
            if spec.reservoir is None:
                continue
            for opt in spec.reservoir.producers:
                for rel in opt.relations:
                    if rel.target not in self._fact_names and rel.target not in self._goal_names:
                        raise ModelError(
                            f"producer {opt.value} of {tl!r}: relation target {rel.target!r} "
                            "is neither a fact nor a goal of the problem"
                        )

    def _check_top_goal(self, goal: Goal) -> None:
        if goal.name in self._fact_names:
            raise ModelError(
                f"goal name {goal.name!r} is a fact's name; relations could not tell them apart"
            )
        for who, target in self._goal_targets(goal):
            if target == goal.name:
                raise ModelError(f"goal {who!r}: a relation targets its own goal {target!r}")
            if target not in self._fact_names and target not in self._goal_names:
                raise ModelError(
                    f"goal {who!r}: relation target {target!r} is neither 'master' nor a fact "
                    "nor a goal of the problem; add that fact or goal first"
                )

    def _goal_targets(self, goal: Goal) -> tuple[tuple[str, str], ...]:
        """Check a goal and everything it may post (what was checked once is not
        checked again) and return ``(goal name, target)`` of every non-master
        relation among them.  One walk, iterative (no nesting depth can exhaust
        the interpreter's stack); cached per goal. O(size)."""
        hit = self._targets.get(id(goal))
        if hit is not None:
            return hit[1]
        out: dict[tuple[str, str], None] = {}
        todo, seen = [goal], set()
        while todo:
            g = todo.pop()
            if id(g) in seen:
                continue
            seen.add(id(g))
            fresh = id(g) not in self._checked
            if fresh:
                self._checked[id(g)] = g
                if not g.options:
                    raise ModelError(f"goal {g.name!r} has no options")
            for opt in g.options:
                if fresh:
                    self._check_option(g, opt)
                for r in (*opt.relations, *opt.prefer):
                    if r.target != "master":
                        out[(g.name, r.target)] = None
                todo.extend(opt.subgoals)
                ch = opt.choose
                if ch is not None and id(ch) not in seen:
                    seen.add(id(ch))
                    self._check_choice(ch)
                    todo.extend(sub for _, bundle in ch.candidates for sub in bundle)
        targets = tuple(out)
        self._targets[id(goal)] = (goal, targets)
        return targets

    def _check_choice(self, ch: Choose) -> None:
        if id(ch) not in self._checked:
            self._checked[id(ch)] = ch
            if not 0 <= ch.min <= ch.max:
                raise ModelError(f"choice {ch.name!r}: need 0 <= min <= max")

    def _check_option(self, goal: Goal, opt: Option) -> None:
        """An option's timelines, state and duration.  A pool (one tuple object,
        with one state) is checked once, however many options share it: a fleet's
        pool is on every request, so checking it again would cost requests x
        robots.  O(pool) the first time, O(1) after."""
        tl = opt.timeline
        key = (tl if isinstance(tl, str) else id(tl), opt.state)
        if self._pools.get(key) is not tl:
            self._check_pool(goal, opt)
            self._pools[key] = tl  # keeps the pool alive: its id stays its own
        lo, hi = opt.duration
        if lo < 0 or lo > hi:
            raise ModelError(f"goal {goal.name!r}: duration {opt.duration!r} needs 0 <= lo <= hi")

    def _check_pool(self, goal: Goal, opt: Option) -> None:
        pool = opt.timelines
        if not pool or len(set(pool)) != len(pool):
            raise ModelError(
                f"goal {goal.name!r}: a pool of timelines {opt.timeline!r} must name at least "
                "one timeline, each once"
            )
        for timeline in pool:
            if not isinstance(timeline, str):
                raise ModelError(
                    f"goal {goal.name!r}: timeline {timeline!r} is not a name; give a name, "
                    "or a tuple of names (a pool)"
                )
            self._need_timeline(timeline, f"goal {goal.name!r}")
            self._need_state(timeline, opt.state, f"goal {goal.name!r}")


def walk_goals(roots: Iterable[Goal], *, candidates: bool = True) -> Iterator[Goal]:
    """Each goal of ``roots`` and, below it, its options' subgoals (and, with
    ``candidates``, every choice candidate's bundle), each goal object once,
    depth first. O(goals in the tree)."""
    todo = list(roots)
    seen: set[int] = set()
    while todo:
        g = todo.pop()
        if id(g) in seen:
            continue
        seen.add(id(g))
        yield g
        for opt in g.options:
            todo.extend(opt.subgoals)
            if candidates and opt.choose is not None:
                todo.extend(sub for _, bundle in opt.choose.candidates for sub in bundle)


def _some(items: Sequence[Goal] | Sequence[Fact], n: int = 5) -> str:
    names = [x.name for x in items[:n]]
    more = f" and {len(items) - n} more" if len(items) > n else ""
    return (", ".join(map(repr, names)) or "none") + more
