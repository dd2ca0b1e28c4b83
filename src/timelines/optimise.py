"""Anytime improvement of a plan's cost: a large-neighbourhood search (LNS).

A solved plan is improved round by round until a time budget runs out: each
round *frees* a neighbourhood of goals — those placed on one transition
timeline, those at one state, those in one span of time, or a choice re-decided
with other candidates — and solves again with every other decision replayed
(the previous plan's decisions as hints, the freed goals worked on last) and
the freed goals re-inserted cheapest first (the ``least-travel`` resolver
order: the placement adding the least transition time).  The new plan is kept
when it is cheaper and drops no goal the kept plan served.  Nothing here knows
any domain: neighbourhoods are read off timelines, states, times and choices.

The cost is the problem's (:attr:`timelines.Problem.cost`, a function of a
:class:`~timelines.Solution`); by default the total transition time
(:func:`transition_time`), which is then read straight off the plan database
(no read-back of rejected candidates).  Ties go to fewer preferred relations
left out (:attr:`timelines.Solution.unpreferred`).

Each round is one replaying solve (about a node per goal when nothing
conflicts); the search stops early once a whole cycle of neighbourhoods
brings nothing.  The served goals never go down and the cost never goes up:
the first plan is kept unless a candidate beats it.
"""

from __future__ import annotations

import math
import random
import time
from collections.abc import Hashable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .plan import DBMark, PlanDB, prev_state
from .problem import Choose, Goal, Problem, TimelineSpec, walk_goals
from .resolvers import taken_key
from .search import Knobs, Result, Solver, Status, _Run
from .solution import PlannedToken, Solution, extract

#: The resolver order freed goals are re-inserted with.
REINSERT_ORDER = "least-travel"

#: Stop after this many rounds in a row without a gain, at least (or
#: STALE_PER_NEIGHBOURHOOD times the number of neighbourhoods of a cycle, if more).
MIN_STALE_ROUNDS = 30
STALE_PER_NEIGHBOURHOOD = 2

#: Reuse one database across rounds (facts placed once, each round undone to
#: that mark) rather than build one per round (see the README for the figures).
REUSE_DATABASE = True

#: The share of rounds whose cheapest insertions see each detour scaled by a
#: random factor in ``1 ± NOISE`` (exploring beyond the greedy choice).
NOISY_SHARE = 0.6
NOISE = 1.0

#: Random neighbourhoods per cycle, each freeing every goal with this chance.
RANDOM_HOODS = 2
RANDOM_SHARE = 0.3

#: The share of the horizon a span neighbourhood covers.
SPAN_SHARE = 0.25


def transition_time(solution: Solution) -> float:
    """The default cost: the total duration of the plan's transitions (moves)."""
    return sum(t.end - t.start for t in solution.tokens() if t.transition)


def lane_transition_time(db: PlanDB) -> float:
    """:func:`transition_time` of the plan ``db`` holds, read off its lanes
    (the transitions are not materialised). O(tokens)."""
    total = 0.0
    for tl in db.timelines.values():
        if tl.spec.transitions is None:
            continue
        for lane in tl.lanes:
            seq = lane.tokens
            for i, tok in enumerate(seq):
                frm = prev_state(seq, i, tl)
                if frm is not None and tok.state is not None and frm != tok.state:
                    total += db.setup(tl, frm, tok.state)
    return total


@dataclass(frozen=True)
class Neighbourhood:
    """The goals one round frees, and the choices it re-decides (choice ->
    the candidates to try first)."""

    kind: str
    label: str
    goals: frozenset[str]
    choices: Mapping[str, tuple[str, ...]]


@dataclass
class _Plan:
    """A plan the optimiser holds: its result, the hints that replay it, its
    cost key and the goals it leaves out."""

    result: Result
    hints: dict[str, Any]
    key: tuple[float, int]
    dropped: frozenset[str]


class Optimiser:
    """The large-neighbourhood search over one solver's problem (module docstring)."""

    def __init__(self, solver: Solver, first: Result, t0: float, deadline: float):
        assert first.solution is not None
        self.solver, self.t0, self.deadline = solver, t0, deadline
        self.problem: Problem = solver.problem
        self.rng = random.Random(solver.settings.seed or 0)
        self.choices = _choices(self.problem)
        sol = first.solution
        key = (self._cost_of(sol), sum(sol.unpreferred.values()))
        self.best = _Plan(first, sol.hints(), key, frozenset(d.goal for d in sol.drops))
        self.current = self.best
        self.first_cost = key[0]
        self._base: tuple[PlanDB, DBMark] | None = None

    def run(self) -> Result:
        """Improve until the deadline or until a cycle of rounds gains nothing.

        The rounds work from the *current* plan, which also moves to a plan as
        cheap as it (a plateau move: another shape of the same cost may open a
        way down); the best plan seen is what is returned."""
        stats = self.solver.stats
        stats.cost_first = stats.cost = self.first_cost
        stale = 0
        while time.perf_counter() < self.deadline:
            hoods = list(self._neighbourhoods())
            limit = max(MIN_STALE_ROUNDS, STALE_PER_NEIGHBOURHOOD * len(hoods))
            if not hoods or stale >= limit:
                break
            for hood in hoods:
                if time.perf_counter() >= self.deadline or stale >= limit:
                    break
                stats.optimise_rounds += 1
                found = self._try(hood)
                if found is None:
                    stale += 1
                    continue
                self.current = found
                if found.key < self.best.key:
                    stale = 0
                    stats.optimise_gains += 1
                    self.best = found
                    stats.cost = found.key[0]
                else:
                    stale += 1
                break  # the neighbourhoods change with the plan
        return self.best.result

    # ------------------------------------------------------------ a round
    def _try(self, hood: Neighbourhood) -> _Plan | None:
        """Re-insert ``hood``'s goals with every other decision replayed; the
        new plan if it is cheaper and serves every goal the best one serves."""
        hints = {k: v for k, v in self.current.hints.items() if k not in hood.goals}
        for choice, labels in hood.choices.items():
            hints[taken_key(choice)] = labels
        knobs = Knobs(
            order=REINSERT_ORDER,
            demote=hood.goals,
            rng=random.Random(self.rng.random()),
            extract=False,
            prefer=True,
            noise=NOISE if self.rng.random() < NOISY_SHARE else 0.0,
        )
        run = _Run(
            self.solver,
            self.solver._default_bounds(),
            self.deadline,
            hints,
            frozenset(),
            knobs=knobs,
            db=self._database(),
        )
        result = run.result(self.t0)
        if result.status is not Status.SOLVED:
            return None
        db = run.db
        dropped = frozenset(d.goal for d in db.drops)
        if not dropped <= self.current.dropped:
            return None
        sol: Solution | None = None
        if self.problem.cost is None:
            key = (lane_transition_time(db), sum(db.unpreferred.values()))
        else:
            sol = extract(db)
            key = (self.problem.cost(sol), sum(db.unpreferred.values()))
        if key > self.current.key or (key == self.current.key and self._same(db)):
            return None
        sol = sol if sol is not None else extract(db)
        self._base = None  # the kept plan owns that database now
        kept = Result(Status.SOLVED, sol, self.solver.stats, self.best.result.explanation)
        return _Plan(kept, sol.hints(), key, dropped)

    def _same(self, db: PlanDB) -> bool:
        """Whether ``db`` holds the current plan again (every goal on the same
        timeline at the same start): not a plateau move."""
        sol = self.current.result.solution
        assert sol is not None
        now = {t.name: (t.timeline, t.start) for toks in sol.timelines.values() for t in toks}
        return all(
            now.get(tok.name) == (tok.timeline, db.earliest(tok.start))
            for tok in db.tokens
            if tok.goal is not None
        )

    def _database(self) -> PlanDB | None:
        """A database with the facts placed and no goal, for the next round: the
        one the last rejected round used, undone to its mark (``None`` without
        :data:`REUSE_DATABASE`: the round builds its own)."""
        if not REUSE_DATABASE:
            return None
        if self._base is not None:
            db, mark = self._base
            db.undo(mark)
            return db
        db = PlanDB(self.problem, pins=self.solver.settings.pins)
        for fact in self.problem.facts:
            db.add_fact(fact)
        self._base = (db, db.mark())
        return db

    def _cost_of(self, sol: Solution) -> float:
        return transition_time(sol) if self.problem.cost is None else self.problem.cost(sol)

    # ---------------------------------------------------- neighbourhoods
    def _neighbourhoods(self) -> Iterator[Neighbourhood]:
        """One cycle of neighbourhoods of the best plan, in a random order:
        each transition timeline's goals, each state's, a few spans of time,
        and each choice re-decided with another combination."""
        sol = self.current.result.solution
        assert sol is not None
        placed = _placed_on_transitions(self.problem, sol)
        hoods: list[Neighbourhood] = []
        by_timeline: dict[str, set[str]] = {}
        by_state: dict[Any, set[str]] = {}
        for timeline, state, _start, goal in placed:
            by_timeline.setdefault(timeline, set()).add(goal)
            by_state.setdefault(state, set()).add(goal)
        hoods += [Neighbourhood("timeline", k, frozenset(v), {}) for k, v in by_timeline.items()]
        names = sorted(by_timeline)
        hoods += [
            Neighbourhood("timelines", f"{a}+{b}", frozenset(by_timeline[a] | by_timeline[b]), {})
            for i, a in enumerate(names)
            for b in names[i + 1 :]
        ]
        hoods += [Neighbourhood("state", str(k), frozenset(v), {}) for k, v in by_state.items()]
        hoods += self._spans(placed, len(by_timeline))
        hoods.append(Neighbourhood("all", "", frozenset(g for *_x, g in placed), {}))
        for k in range(RANDOM_HOODS):
            picked = frozenset(g for *_x, g in placed if self.rng.random() < RANDOM_SHARE)
            if picked:
                hoods.append(Neighbourhood("random", str(k), picked, {}))
        hoods += self._choice_hoods(sol)
        self.rng.shuffle(hoods)
        yield from hoods

    def _spans(self, placed: list[tuple[str, Any, float, str]], n: int) -> list[Neighbourhood]:
        """``n`` random spans of :data:`SPAN_SHARE` of the horizon (at least one)."""
        h0, h1 = self.problem.horizon
        width = (h1 - h0) * SPAN_SHARE
        out = []
        for _ in range(max(n, 1)):
            a = self.rng.uniform(h0, h1 - width)
            goals = frozenset(g for _tl, _st, start, g in placed if a <= start < a + width)
            if goals:
                out.append(Neighbourhood("span", f"{int(a)}+{int(width)}", goals, {}))
        return out

    def _choice_hoods(self, sol: Solution) -> list[Neighbourhood]:
        """Each choice the plan made, re-decided two ways: the candidates whose
        goals the plan could take in most cheaply (:func:`insertion_estimate`),
        and one taken candidate swapped for a cheap untaken one; the goals of
        the old and the new combination's bundles are freed."""
        out = []
        for name, taken in sol.choices.items():
            choose = self.choices.get(name)
            if choose is None or not taken:
                continue
            labels = [label for label, _ in choose.candidates]
            bundles = dict(choose.candidates)
            cost = {c: insertion_estimate(self.problem, sol, bundles[c]) for c in labels}
            cheapest = sorted(labels, key=lambda c: (cost[c], self.rng.random()))[: len(taken)]
            untaken = sorted((c for c in labels if c not in taken), key=lambda c: cost[c])
            swapped = list(taken)
            if untaken:
                swapped[self.rng.randrange(len(swapped))] = untaken[
                    min(int(self.rng.expovariate(1.0)), len(untaken) - 1)
                ]
            for kind, pick in (("choice", cheapest), ("swap", swapped)):
                other = tuple(sorted(set(pick), key=labels.index))
                if set(other) == set(taken):
                    continue
                goals = frozenset(g.name for c in {*taken, *other} for g in bundles[c])
                out.append(Neighbourhood(kind, name, goals, {name: other}))
        return out


def insertion_estimate(problem: Problem, sol: Solution, goals: tuple[Goal, ...]) -> float:
    """Roughly what taking ``goals`` into ``sol`` would add in transition time:
    for each goal with options on timelines with transitions, the cheapest
    detour into a gap of such a timeline that overlaps the option's window
    (times inside the gap are not checked). O(goals x options x timelines x
    tokens)."""
    total = 0.0
    for goal in goals:
        best = math.inf
        for opt in goal.options:
            lo, hi = opt.window if opt.window is not None else problem.horizon
            for timeline in opt.timelines:
                spec = problem.timelines[timeline]
                if spec.transitions is None or opt.state is None:
                    best = 0.0
                    continue
                tokens = sol.timelines.get(timeline, ())
                best = min(best, _cheapest_gap(spec, tokens, opt.state, lo, hi))
        total += 0.0 if best == math.inf else best
    return total


def _cheapest_gap(
    spec: TimelineSpec, tokens: Sequence[PlannedToken], state: Hashable, lo: float, hi: float
) -> float:
    """The least detour to ``state`` between two consecutive tokens of a
    timeline (transitions left out) whose gap overlaps ``[lo, hi]``."""
    assert spec.transitions is not None
    travel = spec.transitions.duration

    def d(a: Hashable | None, b: Hashable | None) -> float:
        if a is None or b is None or a == b:
            return 0.0
        t = travel(a, b)
        return math.inf if t is None else float(t)

    seq = [t for t in tokens if not t.transition]
    best = math.inf
    for prev, nxt in zip([None, *seq], [*seq, None], strict=True):
        start = prev.end if prev is not None else -math.inf
        end = nxt.start if nxt is not None else math.inf
        if end < lo or start > hi:
            continue
        a = prev.state if prev is not None else spec.initial_state
        b = nxt.state if nxt is not None else None
        best = min(best, d(a, state) + (d(state, b) - d(a, b) if b is not None else 0.0))
    return best


def _placed_on_transitions(problem: Problem, sol: Solution) -> list[tuple[str, Any, float, str]]:
    """``(timeline, state, start, goal)`` of every goal's token on a timeline
    with transitions (the tokens that make the travel)."""
    out = []
    for name, spec in problem.timelines.items():
        if spec.transitions is None:
            continue
        for tok in sol.timelines.get(name, ()):
            if tok.goal is not None and not tok.fixed and not tok.transition:
                out.append((name, tok.state, tok.start, tok.goal))
    return out


def _choices(problem: Problem) -> dict[str, Choose]:
    """Every choice the problem's goals may open, by name (the first one found
    of a name). O(goal tree)."""
    found: dict[str, Choose] = {}
    for g in walk_goals(problem.goals):
        for opt in g.options:
            if opt.choose is not None:
                found.setdefault(opt.choose.name, opt.choose)
    return found


def optimise(solver: Solver, first: Result, t0: float, deadline: float) -> Result:
    """Lower ``first``'s cost until ``deadline`` (see the module docstring)."""
    return Optimiser(solver, first, t0, deadline).run()
