"""The search: pick a flaw, try its resolvers in order, backtrack on failure.

Depth-first search with chronological backtracking through database marks
(STN checkpoints + the plan trail), iterative: an explicit stack of choice
points (:class:`_Frame`), so no problem size can exhaust the interpreter's
stack.  Flaw selection is fixed in its classes — goals posted by a placed token
(slaves: they fail fast), reservoir shortfalls, open choices, other required
goals, then optional goals — and a named heuristic ranks goals inside a class
(:func:`timelines.flaws.select_flaw`).  Resolver order is a named heuristic
too.  Optional goals that cannot be placed are dropped with a reason instead of
failing the whole problem.  A run that hits the time or node limit (or runs out
of memory) returns :attr:`Status.LIMIT` without a plan (a partial plan is not a
plan) unless ``fallback`` is on (see :meth:`Solver.solve`).

Bounded backtracking: an optional goal whose subtree has already cost
``goal_backtracks`` backtracks skips its remaining placements and is dropped;
any other flaw gives up after ``node_backtracks`` backtracks below it (the
decision above then moves instead), and a reservoir that cannot be refilled
back-jumps to the decision that last changed its timeline.  Each node's
subtree is thus bounded and one hard request cannot make the whole day thrash;
when that gives up on a required flaw a complete search settles it.

``Status.INFEASIBLE`` is claimed only when the search that failed was
complete.  Two things make a failed search incomplete even without bounds: a
shortfall of a reservoir that has producers (refill lengths and places are a
heuristic choice: extending one refill by the deficit, or inserting one, is
not every way to gain it), and a back-jump over a decision with alternatives
left.  Such a failure is ``Status.LIMIT`` with the reason in the explanation.
"""

from __future__ import annotations

import dataclasses
import math
import random
import time
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from .displace import displaced
from .errors import DoesNotFit, SettingError, UnknownName
from .flaws import Flaw, GoalFlaw, ReservoirFlaw, select_flaw
from .heuristics import (
    DEFAULT_FLAW_ORDER,
    DEFAULT_RESOLVER_ORDER,
    FLAW_ORDERS,
    RESOLVER_ORDERS,
    FlawOrder,
    ordered_goal_resolvers,
    ordered_reservoir_resolvers,
)
from .plan import DBMark, OpenGoal, PlanDB, Rank
from .problem import Goal, Problem
from .reasons import NotTried
from .resolvers import RESOLVERS, Drop, Place, Produce, Resolver, expand, hinted_sources
from .solution import Solution, extract
from .stn import Inconsistent


class Status(Enum):
    """How a search ended."""

    SOLVED = "solved"
    INFEASIBLE = "infeasible"
    LIMIT = "limit"


@dataclass
class Stats:
    """Counters of one solve."""

    nodes: int = 0
    backtracks: int = 0
    failed_resolvers: int = 0
    restarts: int = 0
    improvements: int = 0
    fallback: str = ""
    stopped: str = ""  # the limit that ended the search: "time", "nodes", "memory" ("": none)
    optimise_rounds: int = 0
    optimise_gains: int = 0
    cost_first: float | None = None  # the first plan's cost (when optimising)
    cost: float | None = None  # the returned plan's cost (when optimising)
    time_s: float = 0.0
    flaws: dict[str, int] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {
            "nodes": self.nodes,
            "backtracks": self.backtracks,
            "failed_resolvers": self.failed_resolvers,
            "restarts": self.restarts,
            "improvements": self.improvements,
            "fallback": self.fallback,
            "stopped": self.stopped,
            "optimise_rounds": self.optimise_rounds,
            "optimise_gains": self.optimise_gains,
            "cost_first": self.cost_first,
            "cost": self.cost,
            "time_s": round(self.time_s, 4),
            "flaws": dict(self.flaws),
        }


@dataclass
class Result:
    """What :func:`solve` returns.

    ``SOLVED``: ``solution`` is a plan.  ``INFEASIBLE``: there is none (the
    search that failed was complete); ``explanation`` says what failed.
    ``LIMIT``: the search ran out of time, nodes or memory, or failed without
    being complete; ``solution`` is then the fallback's plan when ``fallback``
    is on (``stats.fallback`` names the pass), else ``None``; ``explanation``
    says what stopped it.
    """

    status: Status
    solution: Solution | None
    stats: Stats
    explanation: str = ""

    @property
    def solved(self) -> bool:
        return self.status is Status.SOLVED


@dataclass(frozen=True)
class Settings:
    """A :class:`Solver`'s options (the keywords of :func:`solve`), checked once.

    ``flaw_order``/``resolver_order``: heuristic names (``FLAW_ORDERS``,
    ``RESOLVER_ORDERS``); ``time_limit`` (s) and ``node_limit`` per run;
    ``hints``: decisions to try first (a previous plan's); ``pins``: goal ->
    start time it must keep; ``check``: assert the database's invariants after
    every change (slow); ``seed``: random tie-breaking; ``restarts``,
    ``improve``, ``fallback``: see :meth:`Solver.solve`; ``fallback_overrun``:
    how long (s) the greedy fallback may run past ``time_limit`` (``None``: the
    smaller of :data:`MAX_OVERRUN` and ``time_limit``); ``optimise``: seconds
    (within ``time_limit``) to lower a solved plan's cost (see
    :mod:`timelines.optimise`; 0: keep the first plan); ``goal_backtracks``,
    ``node_backtracks``: the bounds of bounded backtracking (``math.inf``: none).
    """

    flaw_order: str = DEFAULT_FLAW_ORDER
    resolver_order: str = DEFAULT_RESOLVER_ORDER
    time_limit: float = 10.0
    node_limit: int = 200_000
    hints: Mapping[str, Any] | None = None
    pins: Mapping[str, int] = field(default_factory=dict)
    check: bool = False
    seed: int | None = None
    restarts: int = 0
    improve: bool = False
    fallback: bool = False
    fallback_overrun: float | None = None
    optimise: float = 0.0
    goal_backtracks: float = 60
    node_backtracks: float = 8

    def __post_init__(self) -> None:
        if self.flaw_order not in FLAW_ORDERS:
            raise SettingError(
                f"flaw_order {self.flaw_order!r} unknown; choose from {sorted(FLAW_ORDERS)}"
            )
        if self.resolver_order not in RESOLVER_ORDERS:
            raise SettingError(
                f"resolver_order {self.resolver_order!r} unknown; "
                f"choose from {sorted(RESOLVER_ORDERS)}"
            )
        if not self.optimise >= 0:
            raise SettingError(f"optimise {self.optimise!r}: give seconds >= 0 (0: do not)")
        if self.fallback_overrun is not None and not self.fallback_overrun >= 0:
            raise SettingError(
                f"fallback_overrun {self.fallback_overrun!r}: give seconds >= 0, or None"
            )
        object.__setattr__(self, "pins", dict(self.pins or {}))

    @property
    def overrun(self) -> float:
        """How long the greedy fallback may run past the time limit (s)."""
        if self.fallback_overrun is not None:
            return self.fallback_overrun
        return min(MAX_OVERRUN, self.time_limit)


@dataclass(frozen=True)
class Bounds:
    """The backtracking bounds of one run (``-1`` goal backtracks: drop untried)."""

    goal_backtracks: float
    node_backtracks: float


COMPLETE = Bounds(math.inf, math.inf)

#: The greedy fallback's node budget: this many nodes per goal of the problem's
#: goal tree (every goal it may post, choice candidates included), plus
#: :data:`GREEDY_NODES_BASE`.  A day without conflicts takes about a node per goal.
GREEDY_NODES_PER_GOAL = 2
GREEDY_NODES_BASE = 64

#: The longest the greedy fallback may run past the time limit (s); at most the
#: time limit itself, too (:attr:`Settings.overrun`).
MAX_OVERRUN = 0.5


#: An improvement round decides the goals its goal displaces right after it
#: (:mod:`timelines.displace`); off: in the flaw order, as the others.
FOLLOW_DISPLACED = True


class _Limit(Exception):
    pass


class _Redropped(Exception):
    """An improvement round cannot gain any more (its goal dropped again, or as
    many goals dropped as in the plan to beat): the round ends."""


_NOT_TRIED = NotTried()  # dropped untried, the limit not known


@dataclass(frozen=True, slots=True)
class _Stage:
    """What a run turns into once its time or node budget is spent (with the
    fallback on): new bounds, a node budget (``None``: the greedy budget,
    :meth:`Solver.greedy_budget`, worked out only when needed), an absolute
    deadline."""

    bounds: Bounds
    nodes: float | None
    deadline: float


@dataclass(slots=True)
class _Frame:
    """A choice point: a flaw, its ordered resolvers not tried yet (generated
    as they are needed, always at this node's state), the one applied now."""

    flaw: Flaw
    resolvers: Iterator[Resolver]
    optional: bool
    budget_from: int  # backtracks counted when the node was opened
    mark: DBMark | None = None
    changed: str | None = None  # the timeline the applied resolver changed
    ahead: Resolver | None = None  # the next resolver, read ahead by left()

    def pop(self) -> Resolver | None:
        """The next resolver to try (``None``: none left)."""
        res = self.ahead
        if res is not None:
            self.ahead = None
            return res
        return next(self.resolvers, None)

    def left(self) -> bool:
        """Whether a resolver is left to try (the database at this node's state)."""
        if self.ahead is None:
            self.ahead = next(self.resolvers, None)
        return self.ahead is not None


@dataclass(frozen=True)
class Knobs:
    """How one run differs from the solver's settings (the optimiser's re-insertions).

    ``order``: a resolver order instead of the settings'; ``demote``: goals
    worked on last in their agenda class; ``rng``: the tie-breaking; ``extract``:
    read the plan back into a :class:`Solution` (off: the caller reads the
    database, and extracts only the plan it keeps); ``prefer``: also try the
    placements that keep options' preferred relations (``Option.prefer``);
    ``noise``: scale each placement's and refill's detour by a random factor in
    ``[1 - noise, 1 + noise]`` (drawn from ``rng``) before ordering, so repeated
    cheapest insertions explore; ``follow``: goals worked on right after the
    promoted ones (an improvement round's displaced goals,
    :func:`timelines.displace.displaced`).
    """

    order: str | None = None
    demote: frozenset[str] = frozenset()
    follow: frozenset[str] = frozenset()
    rng: random.Random | None = None
    extract: bool = True
    prefer: bool = False
    noise: float = 0.0


_DEFAULT_KNOBS = Knobs()


def _perturb(candidates: list[Resolver], rng: random.Random, noise: float) -> None:
    """Scale each placement's and refill's detour by a factor in ``1 ± noise``."""
    for c in candidates:
        if isinstance(c, Place | Produce):
            c.detour *= 1.0 + rng.uniform(-noise, noise)


def _ranking(
    order: FlawOrder,
    horizon: tuple[int, int],
    promote: frozenset[str],
    demote: frozenset[str] = frozenset(),
    follow: frozenset[str] = frozenset(),
) -> Rank:
    """The agenda rank: promoted goals first (improvement rounds), then the
    ones to follow them (the goals they displace), demoted ones last (the
    optimiser's freed goals), then the order.

    Computed once per goal and run (a goal is opened again after each backtrack
    over its master); the cache holds the goal, so its id stays its own.
    """
    cache: dict[int, tuple[Goal, tuple[Any, ...]]] = {}

    def rank(goal: Goal) -> tuple[Any, ...]:
        hit = cache.get(id(goal))
        if hit is not None and hit[0] is goal:
            return hit[1]
        key = order(goal, horizon)
        if demote:
            key = (goal.name in demote, *key)
        if promote or follow:
            tier = 0 if goal.name in promote else 1 if goal.name in follow else 2
            key = (tier, *key)
        cache[id(goal)] = (goal, key)
        return key

    return rank


class _Run:
    """One depth-first search over a fresh plan database (the state of one run)."""

    def __init__(
        self,
        solver: Solver,
        bounds: Bounds,
        deadline: float,
        hints: Mapping[str, Any] | None,
        promote: frozenset[str],
        *,
        node_budget: float | None = None,
        stages: tuple[_Stage, ...] = (),
        not_tried: NotTried = _NOT_TRIED,
        knobs: Knobs = _DEFAULT_KNOBS,
        db: PlanDB | None = None,
        beat: int | None = None,
    ):
        cfg = solver.settings
        self.settings = cfg
        self.greedy_budget = solver.greedy_budget
        self.stats = solver.stats
        self.knobs = knobs
        self.rng = knobs.rng if knobs.rng is not None else solver.rng
        self.order_name = knobs.order or cfg.resolver_order
        self.order = RESOLVER_ORDERS[self.order_name]
        self.bounds = bounds
        self.deadline = deadline
        self.hints = hints
        self.node_limit = self.stats.nodes + (
            cfg.node_limit if node_budget is None else node_budget
        )
        self.stages = stages  # what the run turns into at each limit (none left: stop)
        self.degraded = 0  # stages entered so far
        self.not_tried = not_tried  # the reason of a goal dropped untried
        self.cause = ""  # the first limit this run reached ("time", "nodes", "memory")
        rank = _ranking(
            FLAW_ORDERS[cfg.flaw_order], solver.problem.horizon, promote, knobs.demote, knobs.follow
        )
        self.promote = promote  # an improvement round's goals: dropping one ends the run
        self.beat = math.inf if beat is None else beat  # as many drops also end it
        self.fresh = db is None  # a database of its own, the facts still to place
        if db is None:
            db = PlanDB(solver.problem, pins=cfg.pins, rank=rank)
        else:  # facts placed, no goal yet (the optimiser's rounds reuse one)
            db.rerank(rank)
        db.hints = hints or {}
        db.prefer = knobs.prefer
        self.db = db
        self.stack: list[_Frame] = []
        self.jump: int | None = None  # back-jump target depth
        self.cut = False  # bounded backtracking gave up on a required flaw
        self.incomplete = ""  # why a failure would not be a proof
        self._why = ""  # why the search failed, for the explanation
        self.failure: tuple[Resolver, Exception] | None = None  # the last resolver that failed

    @property
    def why(self) -> str:
        """The last failure (a resolver that did not fit, spelt out only when
        read), or what a node that failed said."""
        if self.failure is not None:
            res, err = self.failure
            self._why, self.failure = f"{res.describe()}: {err}", None
        return self._why

    @why.setter
    def why(self, text: str) -> None:
        self._why, self.failure = text, None

    # ------------------------------------------------------------ the loop
    def search(self) -> bool:
        """Depth-first search with an explicit stack; True when the plan is complete."""
        if self._open_node():
            return True
        stack = self.stack
        while stack:
            if self._advance(stack[-1]):
                if self._open_node():
                    return True
                continue
            self._close(stack.pop())
            self._backtrack()
        return False

    def _open_node(self) -> bool:
        """Count a node; push a frame for the next flaw (True: no flaw left)."""
        stats = self.stats
        stats.nodes += 1
        if stats.nodes > self.node_limit or time.perf_counter() > self.deadline:
            self._at_limit()
        flaw = select_flaw(self.db)
        if flaw is None:
            return True
        stats.flaws[flaw.kind] = stats.flaws.get(flaw.kind, 0) + 1
        optional = isinstance(flaw, GoalFlaw) and flaw.open.goal.optional
        resolvers: Iterator[Resolver]
        if optional and self.bounds.goal_backtracks < 0:
            assert isinstance(flaw, GoalFlaw)
            resolvers = iter((Drop(flaw.open, (self.not_tried,)),))  # placements all skipped
        else:
            resolvers = self._resolvers(flaw)
        self.stack.append(_Frame(flaw, resolvers, optional, stats.backtracks))
        return False

    def _resolvers(self, flaw: Flaw) -> Iterator[Resolver]:
        """The flaw's resolvers in the order to try them.  A goal's are
        generated lazily, best first (:func:`ordered_goal_resolvers`), unless
        ties are broken at random; then they are all generated and shuffled
        before sorting — for a goal whose hint names its placement, only the
        hinted option's placements on the hinted lane at first (they come
        first in every order), the others if those all fail (a replay rarely
        needs them)."""
        if isinstance(flaw, GoalFlaw) and self.rng is None:
            return ordered_goal_resolvers(self.db, flaw, self.order_name, self.hints)
        if isinstance(flaw, ReservoirFlaw) and self.rng is None:
            return ordered_reservoir_resolvers(self.db, flaw, self.order_name, self.hints)
        hinted = self._hinted(flaw)
        if hinted is None:
            return iter(self._ordered(list(RESOLVERS[flaw.kind](self.db, flaw))))
        assert isinstance(flaw, GoalFlaw)
        return self._hinted_first(flaw, *hinted)

    def _hinted_first(
        self, flaw: GoalFlaw, oi: int, timeline: str, lane: int
    ) -> Iterator[Resolver]:
        db, og = self.db, flaw.open

        def first(r: Resolver) -> bool:
            return isinstance(r, Place) and (r.option_index, r.timeline, r.lane) == (
                oi,
                timeline,
                lane,
            )

        yield from self._ordered(
            [p for src in hinted_sources(db, og, oi, timeline, lane) for p in expand(db, og, src)]
        )
        yield from self._ordered([r for r in RESOLVERS[flaw.kind](db, flaw) if not first(r)])

    def _hinted(self, flaw: Flaw) -> tuple[int, str, int] | None:
        """``(option, timeline, lane)`` of the hint for a goal flaw, when it
        names one of its options."""
        if not self.hints or not isinstance(flaw, GoalFlaw):
            return None
        hint = self.hints.get(flaw.open.goal.name)
        if not (isinstance(hint, tuple) and len(hint) == 4 and isinstance(hint[0], int)):
            return None
        oi, timeline, lane, _start = hint
        options = flaw.open.goal.options
        if not 0 <= oi < len(options) or timeline not in options[oi].timelines:
            return None
        return oi, timeline, lane

    def _ordered(self, candidates: list[Resolver]) -> list[Resolver]:
        if self.rng is not None:
            self.rng.shuffle(candidates)  # the orders below are stable sorts: ties now random
            if self.knobs.noise:
                _perturb(candidates, self.rng, self.knobs.noise)
        return self.order(candidates, self.hints)

    def _at_limit(self) -> None:
        """The time or node budget is spent: go on as the next stage (greedy,
        then dropping every optional goal not reached yet untried), or stop
        (:class:`_Limit`) when no stage is left."""
        if not self.cause:
            self.cause = "nodes" if self.stats.nodes > self.node_limit else "time"
            self.not_tried = NotTried(self.not_tried.limit or self.cause)
        if not self.stages:
            raise _Limit()
        stage, self.stages = self.stages[0], self.stages[1:]
        self.bounds = stage.bounds
        nodes = stage.nodes if stage.nodes is not None else self.greedy_budget()
        self.node_limit = self.stats.nodes + nodes
        self.deadline = stage.deadline
        self.degraded += 1

    def _advance(self, frame: _Frame) -> bool:
        """Apply the frame's next resolver that fits (True), or give up (False)."""
        db, stats, bounds = self.db, self.stats, self.bounds
        while True:
            res = frame.pop()
            if res is None:
                return False
            spent = stats.backtracks - frame.budget_from
            is_drop = isinstance(res, Drop)
            if frame.optional and not is_drop and spent > bounds.goal_backtracks:
                continue  # this optional goal has cost enough: go straight to Drop
            if not frame.optional and spent > bounds.node_backtracks:
                self.cut = True
                return False  # the failure is rarely about this choice: let the decision above move
            mark = db.mark()
            try:
                res.apply(db)
                if self.settings.check:
                    db._check()
            except (Inconsistent, DoesNotFit) as err:
                db.undo(mark)
                stats.failed_resolvers += 1
                # without its traceback: the frames in it hold this node's
                # resolver generator, which would outlive the run as garbage
                self.failure = (res, err.with_traceback(None))
                continue
            if is_drop and (res.open.goal.name in self.promote or len(db.drops) >= self.beat):
                raise _Redropped()  # the round cannot gain any more: the rest would be wasted
            frame.mark, frame.changed = mark, res.timeline
            return True

    def _close(self, frame: _Frame) -> None:
        """A node failed: note what its flaw says about the failure."""
        flaw = frame.flaw
        if isinstance(flaw, ReservoirFlaw):
            tl = flaw.violation.timeline
            self.jump = self._culprit(tl)
            spec = self.db.timelines[tl].spec
            if spec.reservoir is not None and spec.reservoir.producers and not self.incomplete:
                self.incomplete = (
                    f"the refills tried on {tl} (extend one by the deficit, or insert one "
                    f"filling up or covering it) are not every way to cover "
                    f"{flaw.violation.describe()}"
                )
        if isinstance(flaw, GoalFlaw) and not frame.optional:
            self.why = self.why or f"goal {flaw.open.goal.name} cannot be placed"

    def _backtrack(self) -> None:
        """Undo the parent's decision; pop the nodes a back-jump passes over."""
        stack, db = self.stack, self.db
        while stack:
            parent = stack[-1]
            assert parent.mark is not None
            db.undo(parent.mark)
            self.stats.backtracks += 1
            if self.jump is None:
                return
            if self.jump >= len(stack) - 1:
                self.jump = None
                return
            # back-jumping over this node: its choice is not the culprit
            left = parent.left()
            if left and not self.incomplete:
                self.incomplete = "a back-jump skipped decisions that had alternatives left"
            stack.pop()

    def _culprit(self, timeline: str) -> int | None:
        """The deepest ancestor whose decision changed ``timeline`` (a reservoir
        that cannot be refilled is that decision's fault, not the latest one's)."""
        for d in range(len(self.stack) - 1, -1, -1):
            if self.stack[d].changed == timeline:
                return d
        return None

    # --------------------------------------------------------- the outcome
    def result(self, t0: float) -> Result:
        """Place the facts and the goals, search, and say how it ended.

        The search stack is emptied after, however the run ended: each frame's
        resolver generator refers back to the run (a cycle only the cyclic
        garbage collector would free, walking every candidate and floor the
        generators hold — planning pauses it), so they go now, by reference
        counting.  O(stack)."""
        try:
            return self._outcome(t0)
        finally:
            self.stack.clear()

    def _outcome(self, t0: float) -> Result:
        """:meth:`result`, the stack left as the search left it. O(search)."""
        db, stats = self.db, self.stats
        try:
            for fact in db.problem.facts if self.fresh else ():
                db.add_fact(fact)
        except (Inconsistent, DoesNotFit) as err:
            return Result(Status.INFEASIBLE, None, stats, f"the facts contradict each other: {err}")
        for g in db.problem.goals:
            db.open(OpenGoal(g, None, not g.optional))
        try:
            ok = self.search()
        except _Redropped:
            why = "the goal this improvement round is for was dropped again"
            return Result(Status.LIMIT, None, stats, why)
        except _Limit:
            elapsed = time.perf_counter() - t0
            why = f"stopped after {stats.nodes} nodes / {elapsed:.2f}s ({self.cause} limit)"
            return Result(Status.LIMIT, None, stats, why)
        except MemoryError:
            self.stack.clear()
            self.cause = "memory"
            why = f"ran out of memory after {stats.nodes} nodes"
            return Result(Status.LIMIT, None, stats, why)
        if ok and self.degraded:
            why = (
                f"the {self.cause} limit was reached after {stats.nodes} nodes; the plan is "
                "the greedy fallback's (the search went on without backtracking into "
                "optional goals, then dropped the ones it had not reached untried)"
            )
            stats.fallback = "greedy"
            return Result(Status.LIMIT, extract(db), stats, why)
        if ok:
            return Result(Status.SOLVED, extract(db) if self.knobs.extract else None, stats)
        if self.cut:
            return Result(
                Status.LIMIT,
                None,
                stats,
                "gave up: bounded backtracking cut the search (node_backtracks="
                f"{self.bounds.node_backtracks}); pass node_backtracks=math.inf for a "
                f"complete search. Last failure: {self.why}",
            )
        if self.incomplete:
            return Result(
                Status.LIMIT,
                None,
                stats,
                f"no plan found, but the search was not complete: {self.incomplete}. "
                f"Last failure: {self.why}",
            )
        return Result(Status.INFEASIBLE, None, stats, self.why or "no plan exists")


class Solver:
    """One configured search over a problem: ``Solver(problem, **options).solve()``.

    The options are those of :class:`Settings`; they are checked here and kept
    in :attr:`settings` (frozen).  :attr:`stats` counts the last solve.
    """

    def __init__(self, problem: Problem, **options: Any):
        fields = {f.name for f in dataclasses.fields(Settings)}
        unknown = sorted(set(options) - fields)
        if unknown:
            raise SettingError(
                f"unknown solver option(s) {unknown}; the options are {sorted(fields)}"
            )
        problem.check_references()
        self.problem = problem
        self.settings = Settings(**options)
        self.stats = Stats()
        self.rng: random.Random | None = None
        self._greedy_nodes: int | None = None

    def solve(self) -> Result:
        """Run the search (with restarts if asked). Never raises on an infeasible problem.

        When bounded backtracking gives up on a required flaw, the search is run
        again complete (so a small infeasible problem is *proved* infeasible).
        A run that hits the node limit is restarted, up to ``restarts`` times,
        with random tie-breaking (seeded from ``seed``, or 0) and a fresh node
        budget; the time limit covers all runs together.

        With ``fallback`` (for problems whose goals are mostly optional), a
        search that reaches the time (or node) limit goes on greedily from where
        it is — no backtracking into optional goals — with a node budget
        proportional to the problem's goals (:data:`GREEDY_NODES_PER_GOAL`) and
        until at most :attr:`Settings.overrun` past the time limit; past either,
        it drops the optional goals it has not reached (reason
        :class:`~timelines.reasons.NotTried`) and completes the required ones.
        So the plan serves what the search reached.  If that still ends without
        a plan, a greedy pass from scratch runs under the same bounds, and if
        even that fails, a last pass drops every optional goal and places only
        the required ones — an answer rather than nothing, even past the time
        limit (it costs about a node per goal).  Such a plan comes back with
        ``Status.LIMIT`` (``stats.fallback`` names the pass, ``stats.stopped``
        the limit).  The overrun is bounded: ``overrun`` plus what completing
        the required goals costs.

        With ``improve``, a solved plan is improved (see :meth:`_improve`) until
        the time limit.  With ``optimise``, a solved plan's cost is then lowered
        for that many seconds, within the time limit, never serving fewer goals
        (:mod:`timelines.optimise`).
        """
        cfg = self.settings
        t0 = time.perf_counter()
        end = t0 + cfg.time_limit
        self.stats = Stats()
        self.rng = random.Random(cfg.seed) if cfg.seed is not None else None
        stages = self._stages(end) if cfg.fallback else ()
        result = self._search(t0, end, stages)
        if result.solution is None and result.status is Status.LIMIT and cfg.fallback:
            result = self._fall_back(t0, result, stages)
        if cfg.improve and result.solved:
            result = self._improve(result, t0, end)
        if cfg.optimise > 0 and result.solved:
            from .optimise import optimise  # it builds on this module

            result = optimise(self, result, t0, min(end, time.perf_counter() + cfg.optimise))
        self.stats.time_s = time.perf_counter() - t0
        return result

    def _stages(self, end: float) -> tuple[_Stage, _Stage]:
        """The fallback's stages: greedy, with a node budget proportional to the
        goals, until ``overrun`` past ``end``; then drop what is left untried."""
        cfg = self.settings
        return (
            _Stage(Bounds(0, 0), None, end + cfg.overrun),
            _Stage(Bounds(-1, 0), cfg.node_limit, math.inf),
        )

    def greedy_budget(self) -> int:
        """The greedy fallback's node budget: :data:`GREEDY_NODES_PER_GOAL` per
        goal of the goal tree plus :data:`GREEDY_NODES_BASE` (worked out once)."""
        if self._greedy_nodes is None:
            size = goal_tree_size(self.problem)
            self._greedy_nodes = GREEDY_NODES_PER_GOAL * size + GREEDY_NODES_BASE
        return self._greedy_nodes

    def _run(
        self,
        t0: float,
        bounds: Bounds,
        deadline: float,
        hints: Mapping[str, Any] | None = None,
        promote: frozenset[str] = frozenset(),
        stages: tuple[_Stage, ...] = (),
        beat: int | None = None,
        knobs: Knobs = _DEFAULT_KNOBS,
    ) -> tuple[Result, _Run]:
        run = _Run(self, bounds, deadline, hints, promote, stages=stages, beat=beat, knobs=knobs)
        result = run.result(t0)
        if result.status is Status.LIMIT and run.cause and not self.stats.stopped:
            self.stats.stopped = run.cause
        return result, run

    def _default_bounds(self) -> Bounds:
        return Bounds(self.settings.goal_backtracks, self.settings.node_backtracks)

    def _search(self, t0: float, deadline: float, stages: tuple[_Stage, ...]) -> Result:
        """The bounded search, its complete follow-up, and the restarts."""
        hints = self.settings.hints
        result, run = self._run(t0, self._default_bounds(), deadline, hints, stages=stages)

        def failed() -> bool:
            return result.status is Status.LIMIT and result.solution is None

        if failed() and run.cut and time.perf_counter() < deadline:
            # the bounded search gave up on a required flaw: settle it completely
            result, run = self._run(t0, COMPLETE, deadline, hints, stages=stages)
        attempt = 0
        while failed() and attempt < self.settings.restarts and time.perf_counter() < deadline:
            attempt += 1
            self.rng = random.Random((self.settings.seed or 0) * 7919 + attempt)
            result, run = self._run(t0, self._default_bounds(), deadline, hints, stages=stages)
        self.stats.restarts = attempt
        return result

    def _fall_back(self, t0: float, stopped: Result, stages: tuple[_Stage, ...]) -> Result:
        """The searches ended without a plan: a greedy pass from scratch (under
        the same stages: the node budget, then dropping what is left untried once
        past the overrun), then the drop-every-optional-goal pass.  The last one
        has no deadline (only the node limit): without backtracking it costs about
        a node per goal, and it is what makes sure there is an answer at all.

        A plan found so is returned with :attr:`Status.LIMIT`: the search that
        should have found it ran out; the explanation says which pass it is.
        """
        stats, hints = self.stats, self.settings.hints
        greedy, last = stages
        not_tried = NotTried(stats.stopped)
        passes = (
            ("greedy", greedy.bounds, greedy.deadline, self.greedy_budget(), (last,)),
            ("required-only", last.bounds, math.inf, None, ()),
        )
        result = stopped
        for mode, bounds, deadline, nodes, then in passes:
            run = _Run(
                self,
                bounds,
                deadline,
                hints,
                frozenset(),
                node_budget=nodes,
                stages=then,
                not_tried=not_tried,
            )
            result = run.result(t0)
            stats.stopped = stats.stopped or run.cause
            if result.solution is not None:
                how = (
                    "no backtracking into optional goals; those not reached were dropped untried"
                    if mode == "greedy"
                    else "every optional goal dropped untried"
                )
                stats.fallback = mode
                why = f"{stopped.explanation}; the plan is the {mode} fallback's ({how})"
                return Result(Status.LIMIT, result.solution, stats, why)
        return Result(Status.LIMIT, None, stats, f"{stopped.explanation}; {result.explanation}")

    def _improve(self, best: Result, t0: float, end: float) -> Result:
        """Anytime improvement: serve more optional goals.

        For each dropped goal in turn, solve again with that goal placed before
        the other optional goals, and the goals it displaces
        (:func:`~timelines.displace.displaced`: they hold what it needs for
        sure) right after it (the best plan's decisions as hints for the
        rest); keep the new plan if it serves more goals.  Each round is one
        re-solve, cut short as soon as it cannot serve more: its goal dropped
        again (it is decided first, so a round that cannot place it costs a few
        nodes, not a day's worth) or as many goals dropped as in the best plan
        (a drop undone by a later backtrack is not waited for: the round would
        rarely gain); stops when a pass gains nothing or time runs out.
        """
        assert best.solution is not None
        tried: set[str] = set()
        base_hints = self.settings.hints or {}
        while time.perf_counter() < end:
            todo = [g for g, _ in best.solution.dropped if g not in tried]
            if not todo:
                break
            goal = todo[0]
            tried.add(goal)
            hints = {**best.solution.hints(), **base_hints}
            follow = (
                displaced(self.problem, best.solution, goal) if FOLLOW_DISPLACED else frozenset()
            )
            cand, _ = self._run(
                t0,
                self._default_bounds(),
                end,
                hints,
                frozenset([goal]),
                beat=len(best.solution.dropped),
                knobs=Knobs(follow=follow),
            )
            if (
                cand.solved
                and cand.solution is not None
                and len(cand.solution.dropped) < len(best.solution.dropped)
            ):
                self.stats.improvements += 1
                best = cand
        return best


def goal_tree_size(problem: Problem) -> int:
    """How many goals ``problem`` may post: its goals, their subgoals, every
    choice candidate's bundle and the refills' subgoals (each goal object
    once, :meth:`Problem.goal_tree`). O(size of the goal tree)."""
    return sum(1 for _ in problem.goal_tree())


def solve(problem: Problem, **options: Any) -> Result:
    """Solve ``problem``; keyword options as for :class:`Solver` (:class:`Settings`)."""
    return Solver(problem, **options).solve()


def resolve(problem: Problem, previous: Solution, *, keep: Any = (), **options: Any) -> Result:
    """Solve ``problem`` again, starting from the plan ``previous``.

    ``problem`` is the changed problem (goals added, withdrawn or replaced, new
    facts — e.g. what has happened, or a token that failed).  Every decision of
    ``previous`` is replayed first (as resolver hints), so what still works is
    kept and search is only spent where the change bites; goals named in
    ``keep`` (activities under way or done) are pinned at their previous start.
    Raises :class:`timelines.errors.UnknownName` for a ``keep`` name that is not
    a token of ``previous``.  Cost: about one node per goal when nothing
    conflicts.
    """
    pins = {}
    for name in keep:
        try:
            tok = previous.token(name)
        except UnknownName as err:
            raise UnknownName(
                f"resolve(keep=...): {name!r} is not a token of the previous plan; keep "
                "only goals placed in it (see previous.tokens())"
            ) from err
        pins[name] = int(tok.start)
    hints = {**previous.hints(), **(options.pop("hints", None) or {})}
    return Solver(problem, hints=hints, pins=pins, **options).solve()


__all__ = [
    "COMPLETE",
    "Bounds",
    "Result",
    "Settings",
    "Solver",
    "Stats",
    "Status",
    "resolve",
    "solve",
]
