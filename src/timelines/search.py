"""The search: pick a flaw, try its resolvers in order, backtrack on failure.

Depth-first search with chronological backtracking through database marks
(STN checkpoints + the plan trail).  Flaw selection is fixed in its classes —
goals posted by a placed token (slaves: they fail fast), reservoir shortfalls,
open choices, other required goals, then optional goals — and a named
heuristic picks inside the goal classes.  Resolver order is a named heuristic
too.  Optional goals that cannot be placed are dropped with a reason instead
of failing the whole problem.  A run that hits the time or node limit returns
:attr:`Status.LIMIT` without a plan (a partial plan is not a plan) unless
``fallback`` is on (see :meth:`Solver.solve`).

Bounded backtracking: an optional goal whose subtree has already cost
``goal_backtracks`` backtracks skips its remaining placements and is dropped;
any other flaw gives up after ``node_backtracks`` backtracks below it (the
decision above then moves instead), and a reservoir that cannot be refilled
back-jumps to the decision that last changed its timeline.  Each node's
subtree is thus bounded and one hard request cannot make the whole day thrash;
when that gives up on a required flaw a complete search settles it, so
INFEASIBLE stays a proof.
"""

from __future__ import annotations

import math
import random
import time
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from .flaws import ChoiceFlaw, Flaw, GoalFlaw, ReservoirFlaw, reservoir_flaws
from .heuristics import FLAW_ORDERS, RESOLVER_ORDERS
from .plan import OpenGoal, PlanDB
from .problem import Problem
from .resolvers import RESOLVERS, Drop, Place, Produce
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
            "time_s": round(self.time_s, 4),
            "flaws": dict(self.flaws),
        }


@dataclass
class Result:
    """What :func:`solve` returns."""

    status: Status
    solution: Solution | None
    stats: Stats
    explanation: str = ""

    @property
    def solved(self) -> bool:
        return self.status is Status.SOLVED


class _Limit(Exception):
    pass


def select_flaw(db: PlanDB, flaw_order: str, promote: frozenset[str] = frozenset()) -> Flaw | None:
    """The next flaw to work on, or ``None`` when the plan is complete.

    O(timelines with reservoirs x their length + open goals).
    """
    pick = FLAW_ORDERS[flaw_order]
    slaves = [GoalFlaw(g) for g in db.open_goals if g.required and g.master is not None]
    if slaves:
        return pick(db, slaves)
    res = reservoir_flaws(db)
    if res:
        return res[0]
    if db.choices:
        return ChoiceFlaw(db.choices[0])
    required = [GoalFlaw(g) for g in db.open_goals if g.required]
    if required:
        return pick(db, required)
    optional = [GoalFlaw(g) for g in db.open_goals]
    if promote:
        first = [f for f in optional if f.open.goal.name in promote]
        if first:
            return pick(db, first)
    if optional:
        return pick(db, optional)
    return None


class Solver:
    """One configured search over a problem."""

    def __init__(
        self,
        problem: Problem,
        *,
        flaw_order: str = "most-constrained",
        resolver_order: str = "earliest-finish",
        time_limit: float = 10.0,
        node_limit: int = 200_000,
        hints: dict[str, Any] | None = None,
        pins: dict[str, int] | None = None,
        check: bool = False,
        seed: int | None = None,
        restarts: int = 0,
        improve: bool = False,
        fallback: bool = False,
        goal_backtracks: float = 60,
        node_backtracks: float = 8,
    ):
        if flaw_order not in FLAW_ORDERS:
            raise ValueError(
                f"flaw_order {flaw_order!r} unknown; choose from {sorted(FLAW_ORDERS)}"
            )
        if resolver_order not in RESOLVER_ORDERS:
            raise ValueError(
                f"resolver_order {resolver_order!r} unknown; choose from {sorted(RESOLVER_ORDERS)}"
            )
        self.problem = problem
        self.flaw_order = flaw_order
        self.resolver_order = resolver_order
        self.time_limit = time_limit
        self.node_limit = node_limit
        self.hints = hints
        self.pins = dict(pins or {})
        self.check = check
        self.goal_backtracks = goal_backtracks
        self.node_backtracks = node_backtracks
        self._rng = random.Random(seed) if seed is not None else None
        self.seed = seed
        self.restarts = restarts
        self.improve = improve
        self.fallback = fallback
        self.promote: frozenset[str] = frozenset()
        self._nodes_from = 0
        self.stats = Stats()
        self._deadline = 0.0

    def solve(self) -> Result:
        """Run the search (with restarts if asked). Never raises on an infeasible problem.

        When bounded backtracking gives up on a required flaw, the search is run
        again complete (so a small infeasible problem is *proved* infeasible).
        A run that hits the node limit is restarted, up to ``restarts`` times,
        with random tie-breaking (seeded from ``seed``, or 0) and a fresh node
        budget; the time limit covers all runs together.

        With ``fallback`` (for problems whose goals are mostly optional), the
        searches above get 80% of the time limit; if they end without a plan, a
        greedy pass (no backtracking into optional goals) gets the rest, and if
        even that runs out, a last pass drops every optional goal and places only
        the required ones — an answer rather than nothing.
        """
        t0 = time.perf_counter()
        end = t0 + self.time_limit
        self._deadline = t0 + self.time_limit * (0.8 if self.fallback else 1.0)
        result = self._search(t0)
        if result.status is Status.LIMIT and self.fallback:
            result = self._fall_back(t0, end)
        if self.improve and result.solved:
            self._deadline = end
            result = self._improve(result, t0)
        return result

    def _fall_back(self, t0: float, end: float) -> Result:
        """The greedy pass, then the drop-every-optional-goal pass."""
        bounds = self.goal_backtracks, self.node_backtracks
        result = Result(Status.LIMIT, None, self.stats)
        for mode, goal_bt, deadline in (
            ("greedy", 0, end),
            ("required-only", -1, max(end, time.perf_counter() + 1.0)),
        ):
            self.goal_backtracks, self.node_backtracks = goal_bt, 0
            self._deadline = deadline
            self._nodes_from = self.stats.nodes
            result = self._run(t0)
            if result.solved:
                self.stats.fallback = mode
                break
        self.goal_backtracks, self.node_backtracks = bounds
        return result

    def _search(self, t0: float) -> Result:
        """The bounded search, its complete follow-up, and the restarts."""
        result = self._run(t0)
        if result.status is Status.LIMIT and self._cut and time.perf_counter() < self._deadline:
            # the bounded search gave up on a required flaw: settle it completely
            bounds = self.goal_backtracks, self.node_backtracks
            self.goal_backtracks = self.node_backtracks = math.inf
            self._nodes_from = self.stats.nodes
            result = self._run(t0)
            self.goal_backtracks, self.node_backtracks = bounds
        attempt = 0
        while (
            result.status is Status.LIMIT
            and attempt < self.restarts
            and time.perf_counter() < self._deadline
        ):
            attempt += 1
            self._rng = random.Random((self.seed or 0) * 7919 + attempt)
            self._nodes_from = self.stats.nodes
            result = self._run(t0)
        self.stats.restarts = attempt
        return result

    def _improve(self, best: Result, t0: float) -> Result:
        """Anytime improvement: serve more optional goals.

        For each dropped goal in turn, solve again with that goal placed before
        the other optional goals (the best plan's decisions as hints for the
        rest); keep the new plan if it serves more goals.  Each round is one
        re-solve; stops when a pass gains nothing or time runs out.
        """
        assert best.solution is not None
        tried: set[str] = set()
        base_hints = self.hints
        while time.perf_counter() < self._deadline:
            todo = [g for g, _ in best.solution.dropped if g not in tried]
            if not todo:
                break
            goal = todo[0]
            tried.add(goal)
            self.promote = frozenset([goal])
            self.hints = {**best.solution.hints(), **(base_hints or {})}
            self._nodes_from = self.stats.nodes
            try:
                cand = self._run(t0)
            finally:
                self.promote = frozenset()
                self.hints = base_hints
            if (
                cand.solved
                and cand.solution is not None
                and len(cand.solution.dropped) < len(best.solution.dropped)
            ):
                self.stats.improvements += 1
                best = cand
        best.stats.time_s = time.perf_counter() - t0
        return best

    def _run(self, t0: float) -> Result:
        db = PlanDB(self.problem)
        db.pins = self.pins
        try:
            for fact in self.problem.facts:
                db.add_fact(fact)
        except (Inconsistent, ValueError) as err:
            self.stats.time_s = time.perf_counter() - t0
            return Result(
                Status.INFEASIBLE, None, self.stats, f"the facts contradict each other: {err}"
            )
        db.set_attr(
            "open_goals", tuple(OpenGoal(g, None, not g.optional) for g in self.problem.goals)
        )
        self._why = ""
        self._path: list[str | None] = []
        self._jump: int | None = None
        self._cut = False
        try:
            ok = self._dfs(db)
        except _Limit:
            self.stats.time_s = time.perf_counter() - t0
            return Result(
                Status.LIMIT,
                None,
                self.stats,
                f"stopped after {self.stats.nodes} nodes / {self.stats.time_s:.2f}s",
            )
        if not ok and self._cut:
            self.stats.time_s = time.perf_counter() - t0
            return Result(
                Status.LIMIT,
                None,
                self.stats,
                "gave up: bounded backtracking cut the search (node_backtracks="
                f"{self.node_backtracks}); pass node_backtracks=math.inf for a "
                f"complete search. Last failure: {self._why}",
            )
        if not ok:
            self.stats.time_s = time.perf_counter() - t0
            return Result(Status.INFEASIBLE, None, self.stats, self._why or "no plan exists")
        solution = extract(db)
        self.stats.time_s = time.perf_counter() - t0
        return Result(Status.SOLVED, solution, self.stats)

    def _dfs(self, db: PlanDB, depth: int = 0) -> bool:
        stats = self.stats
        stats.nodes += 1
        if stats.nodes - self._nodes_from > self.node_limit or time.perf_counter() > self._deadline:
            raise _Limit()
        flaw = select_flaw(db, self.flaw_order, self.promote)
        if flaw is None:
            return True
        stats.flaws[flaw.kind] = stats.flaws.get(flaw.kind, 0) + 1
        candidates = list(RESOLVERS[flaw.kind](db, flaw))
        if self._rng is not None:
            self._rng.shuffle(candidates)  # the orders below are stable sorts: ties now random
        resolvers = RESOLVER_ORDERS[self.resolver_order](candidates, self.hints)
        budget_from = stats.backtracks
        optional = isinstance(flaw, GoalFlaw) and flaw.open.goal.optional
        for res in resolvers:
            spent = stats.backtracks - budget_from
            if optional and not isinstance(res, Drop) and spent > self.goal_backtracks:
                continue  # this optional goal has cost enough: go straight to Drop
            if not optional and spent > self.node_backtracks:
                self._cut = True
                break  # the failure is rarely about this choice: let the decision above move
            if isinstance(res, Drop) and self.goal_backtracks < 0:
                res.reason = "not tried: the search limit was reached first"
            mark = db.mark()
            try:
                res.apply(db)
                if self.check:
                    db._check()
            except (Inconsistent, ValueError) as err:
                db.undo(mark)
                stats.failed_resolvers += 1
                self._why = f"{res.describe()}: {err}"
                continue
            self._path.append(_changed_timeline(res))
            ok = self._dfs(db, depth + 1)
            self._path.pop()
            if ok:
                return True
            db.undo(mark)
            stats.backtracks += 1
            if self._jump is not None:
                if self._jump < depth:
                    return False  # back-jumping over this node: its choice is not the culprit
                self._jump = None
        if isinstance(flaw, ReservoirFlaw):
            self._jump = self._culprit(flaw.violation.timeline, depth)
        if isinstance(flaw, GoalFlaw) and not any(isinstance(r, Drop) for r in resolvers):
            self._why = self._why or f"goal {flaw.open.goal.name} cannot be placed"
        return False

    def _culprit(self, timeline: str, depth: int) -> int | None:
        """The deepest ancestor whose decision changed ``timeline`` (a reservoir
        that cannot be refilled is that decision's fault, not the latest one's)."""
        for d in range(min(depth, len(self._path)) - 1, -1, -1):
            if self._path[d] == timeline:
                return d
        return None


def _changed_timeline(res: Any) -> str | None:
    """The timeline a resolver puts a token on (for back-jumping)."""
    if isinstance(res, Place):
        return res.option.timeline
    if isinstance(res, Produce):
        return res.timeline
    return None


def solve(problem: Problem, **options: Any) -> Result:
    """Solve ``problem``; keyword options as for :class:`Solver`."""
    return Solver(problem, **options).solve()


def resolve(problem: Problem, previous: Solution, *, keep: Any = (), **options: Any) -> Result:
    """Solve ``problem`` again, starting from the plan ``previous``.

    ``problem`` is the changed problem (goals added or withdrawn, new facts —
    e.g. what has happened, or a token that failed).  Every decision of
    ``previous`` is replayed first (as resolver hints), so what still works is
    kept and search is only spent where the change bites; goals named in
    ``keep`` (activities under way or done) are pinned at their previous start.
    Cost: about one node per goal when nothing conflicts.
    """
    pins = {}
    for name in keep:
        tok = previous.token(name)
        pins[name] = int(tok.start)
    hints = {**previous.hints(), **options.pop("hints", {})}
    return Solver(problem, hints=hints, pins=pins, **options).solve()
