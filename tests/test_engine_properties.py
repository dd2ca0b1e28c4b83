"""Property tests: random small timeline problems, every plan checked independently.

The generator draws 1-3 timelines (a state variable with 2-3 states and metric
travel times, optionally carrying a battery reservoir with a charging
producer; a capacity-1 or capacity-2 resource, sometimes with a blocking
fact; a second state variable without an initial state) and 1-6 goals with
random options, durations, windows, optional flags, Allen relations to facts,
slaves on the resource (subgoals related to their master by a random Allen
relation) and occasionally a choice.  Every SOLVED plan must pass
:func:`plan_checker.check_solution`; a search may also end INFEASIBLE or at
its node limit, but never raise.

A second family is infeasible by construction and must be reported
INFEASIBLE (with an explanation), not crash and not loop.

A third family is a rover with a battery and one charger and 1-3 required
jobs, compared with an independent brute force (every order of the jobs, every
refill length before each): INFEASIBLE must be a proof (the brute force finds
no plan either), a SOLVED plan is valid, and anything else is LIMIT with the
reason (refills are a heuristic choice).

The generator steers clear of engine bugs pinned by strict xfail tests in
``test_engine.py`` (they would make these properties fail at random):

* the state variable with an initial state gets an anchoring fact in that state
  at the start of the horizon (``test_first_token_pays_transition_from_initial_state``;
  it also keeps a refill possible before the first goal,
  ``test_producer_can_go_before_the_first_token``);
* tokens on state variables always carry a state
  (``test_insert_before_stateless_token_keeps_transition``);
* choices have ``max >= 1`` (``test_choose_max_zero``).
"""

from __future__ import annotations

import math
from typing import Any

from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from plan_checker import check_solution

from timelines import (
    Choose,
    Goal,
    Option,
    Problem,
    Relate,
    Reservoir,
    Status,
    Transitions,
    Value,
    solve,
)

INF = math.inf
HORIZON = (0, 60)
SETTINGS = settings(
    max_examples=100,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
NODE_LIMIT = 3000
RELATION_KINDS = [
    "equals",
    "during",
    "before",
    "after",
    "contains",
    "starts",
    "ends",
    "meets",
    "met_by",
    "overlaps",
]


def metric(positions: dict[str, int]) -> Transitions:
    """Travel times ``|pos[a] - pos[b]|`` (a metric: triangle inequality holds)."""
    return Transitions(lambda a, b: abs(positions[a] - positions[b]))


@st.composite
def problems(draw: Any) -> Problem:
    """A random small problem (see the module docstring)."""
    p = Problem(HORIZON)
    kinds = draw(
        st.lists(st.sampled_from(["sv", "res", "sv2"]), min_size=1, max_size=3, unique=True)
    )
    states: dict[str, list[str]] = {}
    if "sv" in kinds:
        names = ["a", "b", "c"][: draw(st.integers(2, 3))]
        pos = {s: draw(st.integers(0, 5)) for s in names}
        init = draw(st.sampled_from(names))
        reservoir = None
        if draw(st.booleans()):
            charger = draw(st.sampled_from(names))
            cost = draw(st.integers(1, 4))
            reservoir = Reservoir(
                initial=10,
                lo=0,
                hi=10,
                usage=lambda v, d, cost=cost: 2.0 * d if v.name == "charge" else -float(cost),
                transition_usage=lambda a, b, pos=pos: -float(abs(pos[a] - pos[b])),
                reserve=lambda s: 0.0,
                producers=(Option("sv", Value.of("charge"), (1, 60), state=charger),),
                rate=lambda v: 2.0,
            )
        p.state_variable("sv", initial_state=init, transitions=metric(pos), reservoir=reservoir)
        p.fact("sv-anchor", "sv", Value.of("parked"), 0, 1, state=init)
        states["sv"] = names
    if "sv2" in kinds:
        names = ["x", "y"]
        p.state_variable("sv2", initial_state=None, transitions=Transitions(lambda a, b: 2))
        states["sv2"] = names
    if "res" in kinds:
        p.resource("res", draw(st.integers(1, 2)))
        if draw(st.booleans()):
            p.fact("res-block", "res", Value.of("blocked"), 20, 28)
    timelines = list(p.timelines)
    facts = [f.name for f in p.facts]

    def option(name: str, i: int, with_subgoal: bool) -> Option:
        tl = draw(st.sampled_from(timelines))
        lo = draw(st.integers(1, 6))
        hi = lo + draw(st.sampled_from([0, 0, 1, 3]))
        window = None
        if draw(st.booleans()):
            wlo = draw(st.integers(0, 30))
            window = (wlo, min(HORIZON[1], wlo + draw(st.integers(lo, 30))))
        state = draw(st.sampled_from(states[tl])) if tl in states else None
        relations: tuple[Relate, ...] = ()
        if facts and draw(st.integers(0, 4)) == 0:
            relations = (
                Relate(
                    draw(st.sampled_from(RELATION_KINDS)),
                    draw(st.sampled_from(facts)),
                    0,
                    draw(st.sampled_from([INF, 10])),
                ),
            )
        subgoals: tuple[Goal, ...] = ()
        choose = None
        if with_subgoal and "res" in timelines and draw(st.integers(0, 3)) == 0:
            rel = draw(st.sampled_from(RELATION_KINDS))
            sub = Goal(
                f"{name}.slave{i}",
                (
                    Option(
                        "res",
                        Value.of("use", by=name),
                        (lo, hi) if rel == "equals" else (1, 3),
                        relations=(Relate(rel, "master", 0, 10),),
                    ),
                ),
            )
            subgoals = (sub,)
        elif with_subgoal and draw(st.integers(0, 5)) == 0:
            cands = []
            for k in range(draw(st.integers(1, 3))):
                ctl = draw(st.sampled_from(timelines))
                cstate = draw(st.sampled_from(states[ctl])) if ctl in states else None
                cands.append(
                    (
                        f"c{k}",
                        (
                            Goal(
                                f"{name}.c{i}.{k}",
                                (
                                    Option(
                                        ctl,
                                        Value.of("extra", k=k),
                                        (1, 3),
                                        state=cstate,
                                        relations=(Relate("after", "master", 0, 20),),
                                    ),
                                ),
                            ),
                        ),
                    )
                )
            cmin = draw(st.integers(0, len(cands)))
            # max >= 1: max == 0 is an engine bug (test_engine.py::test_choose_max_zero)
            choose = Choose(
                f"{name}.choice{i}", tuple(cands), cmin, draw(st.integers(max(cmin, 1), len(cands)))
            )
        return Option(
            tl,
            Value.of("job", g=name),
            (lo, hi),
            state=state,
            window=window,
            relations=relations,
            subgoals=subgoals,
            choose=choose,
        )

    for gi in range(draw(st.integers(1, 6))):
        name = f"g{gi}"
        opts = tuple(option(name, i, True) for i in range(draw(st.integers(1, 2))))
        p.goal(Goal(name, opts, optional=draw(st.booleans())))
    return p


def with_goals(problem: Problem, goals: list[Goal]) -> Problem:
    """A copy of ``problem`` (timelines and facts, through the public API) with ``goals``."""
    q = Problem(problem.horizon)
    for name, spec in problem.timelines.items():
        if (
            spec.transitions is not None
            or spec.reservoir is not None
            or spec.capacity == 1
            and spec.initial_state is not None
        ):
            q.state_variable(
                name,
                initial_state=spec.initial_state,
                transitions=spec.transitions,
                reservoir=spec.reservoir,
            )
        else:
            q.resource(name, spec.capacity)
    for f in problem.facts:
        q.fact(f.name, f.timeline, f.value, f.start, f.end, state=f.state)
    for g in goals:
        q.goal(g)
    return q


def show(problem: Problem) -> str:
    """A compact description of a problem, for failure messages."""
    specs = [(n, s.capacity, s.initial_state) for n, s in problem.timelines.items()]
    lines = [f"timelines: {specs}"]
    for g in problem.goals:
        lines.append(f"goal {g.name} optional={g.optional}:")
        for o in g.options:
            lines.append(
                f"   {o.timeline} {o.value} dur={o.duration} state={o.state} "
                f"window={o.window} subgoals={[s.name for s in o.subgoals]} "
                f"relations={o.relations} choose={o.choose}"
            )
    return "\n".join(lines)


@SETTINGS
@given(problems(), st.sampled_from([None, 0, 7]))
def test_every_solved_plan_passes_the_checker(problem: Problem, seed: int | None) -> None:
    """SOLVED plans are valid; other outcomes come with an explanation."""
    res = solve(problem, node_limit=NODE_LIMIT, time_limit=5.0, seed=seed, check=True)
    if res.status is Status.SOLVED:
        errors = check_solution(problem, res.solution)
        assert not errors, show(problem) + "\n" + "\n".join(errors)
    elif res.status is Status.INFEASIBLE:
        assert res.explanation
        assert res.solution is None


@SETTINGS
@given(problems())
def test_all_optional_goals_never_infeasible(problem: Problem) -> None:
    """With every top-level goal optional the search can always drop; no INFEASIBLE
    unless a required subgoal fails everywhere (still a valid outcome)."""
    optional = with_goals(problem, [Goal(g.name, g.options, optional=True) for g in problem.goals])
    res = solve(optional, node_limit=NODE_LIMIT, time_limit=5.0, check=True)
    assert res.status in (Status.SOLVED, Status.LIMIT), res.explanation
    if res.solved:
        assert not check_solution(optional, res.solution)
        placed = {t.name for t in res.solution.tokens()}
        for g in optional.goals:
            assert (g.name in placed) != (g.name in dict(res.solution.dropped))


# --------------------------------------------------------- infeasible by construction
@st.composite
def infeasible(draw: Any) -> Problem:
    """Problems that cannot have a plan, for one of several simple reasons."""
    kind = draw(
        st.sampled_from(
            [
                "two-in-window",
                "window-too-short",
                "three-on-two",
                "fact-blocks",
                "unreachable-state",
            ]
        )
    )
    p = Problem((0, 100))
    extra = draw(st.integers(0, 3))
    if kind == "two-in-window":
        # two required goals of duration 6 on a unary timeline inside a window of 10
        p.resource("m", 1)
        w0 = draw(st.integers(0, 80))
        for i in range(2):
            p.goal(
                Goal(
                    f"g{i}",
                    (Option("m", Value.of("job", i=i), (6, 6 + extra), window=(w0, w0 + 10)),),
                )
            )
    elif kind == "window-too-short":
        p.resource("m", 1)
        d = draw(st.integers(2, 10))
        w0 = draw(st.integers(0, 80))
        p.goal(Goal("g", (Option("m", Value.of("job"), (d, d + extra), window=(w0, w0 + d - 1)),)))
    elif kind == "three-on-two":
        p.resource("m", 2)
        for i in range(3):
            p.goal(Goal(f"g{i}", (Option("m", Value.of("job", i=i), (8, 8), window=(10, 25)),)))
    elif kind == "fact-blocks":
        p.resource("m", 1)
        p.fact("busy", "m", Value.of("busy"), 10, 30)
        p.goal(Goal("g", (Option("m", Value.of("job"), (5, 5), window=(12, 33)),)))
    else:
        # the travel a->b takes 20, the goal in b must end by 15 after a fact in a
        p.state_variable("r", initial_state="a", transitions=Transitions(lambda a, b: 20))
        p.fact("home", "r", Value.of("parked"), 0, 1, state="a")
        p.goal(Goal("g", (Option("r", Value.of("visit"), (2, 2), state="b", window=(0, 15)),)))
    for i in range(draw(st.integers(0, 3))):  # some easy goals around it
        p.resource(f"free{i}", 1)
        p.goal(Goal(f"easy{i}", (Option(f"free{i}", Value.of("easy"), (1, 5)),)))
    return p


@SETTINGS
@given(infeasible(), st.sampled_from(["most-constrained", "fifo", "least-slack"]))
def test_infeasible_by_construction_is_reported(problem: Problem, flaw_order: str) -> None:
    """INFEASIBLE with an explanation, quickly, with no exception."""
    res = solve(problem, node_limit=5000, time_limit=5.0, flaw_order=flaw_order, check=True)
    assert res.status is Status.INFEASIBLE, (res.status, show(problem))
    assert res.explanation
    assert res.solution is None


# ------------------------------------------- reservoirs and refills vs brute force
@st.composite
def refill_problems(draw: Any) -> dict[str, Any]:
    """A rover on a line of 2-3 places with a battery and one charger; 1-3
    required jobs, each at a place, of a fixed length, inside a window.  Small
    enough for :func:`brute_force_refills` to try every order and every refill."""
    places = ["a", "b", "c"][: draw(st.integers(2, 3))]
    return {
        "pos": {s: i * draw(st.integers(1, 4)) for i, s in enumerate(places)},
        "init": draw(st.sampled_from(places)),
        "charger": draw(st.sampled_from(places)),
        "initial": float(draw(st.integers(0, 10))),
        "hi": 10.0,
        "rate": float(draw(st.sampled_from([1, 2, 3]))),
        "move_cost": float(draw(st.sampled_from([0, 1]))),
        "reserve": draw(st.booleans()),
        "jobs": [
            (
                draw(st.sampled_from(places)),
                draw(st.integers(1, 6)),
                float(draw(st.integers(1, 8))),
                (w0 := draw(st.integers(0, 40)), min(60, w0 + draw(st.integers(6, 40)))),
            )
            for _ in range(draw(st.integers(1, 3)))
        ],
    }


def _travel(d: dict[str, Any], a: str, b: str) -> int:
    return abs(d["pos"][a] - d["pos"][b])


def _reserve(d: dict[str, Any], s: str) -> float:
    """Enough to drive back to the charger, when the day asks for it."""
    return d["move_cost"] * _travel(d, s, d["charger"]) if d["reserve"] else 0.0


def refill_problem(d: dict[str, Any]) -> Problem:
    """The engine's view of a :func:`refill_problems` day."""
    p = Problem(HORIZON)
    costs = {f"job{i}": c for i, (_, _, c, _) in enumerate(d["jobs"])}

    def usage(v: Value, dur: int) -> float:
        return d["rate"] * dur if v.name == "charge" else -costs.get(v.get("g", ""), 0.0)

    p.state_variable(
        "sv",
        initial_state=d["init"],
        transitions=Transitions(lambda a, b: _travel(d, a, b)),
        reservoir=Reservoir(
            initial=d["initial"],
            lo=0.0,
            hi=d["hi"],
            usage=usage,
            transition_usage=lambda a, b: -d["move_cost"] * _travel(d, a, b),
            reserve=lambda s: _reserve(d, s),
            producers=(Option("sv", Value.of("charge"), (1, 60), state=d["charger"]),),
            rate=lambda v: d["rate"],
        ),
    )
    p.fact("parked", "sv", Value.of("parked"), 0, 1, state=d["init"])
    for i, (place, length, _, window) in enumerate(d["jobs"]):
        p.goal(
            Goal(
                f"job{i}",
                (
                    Option(
                        "sv",
                        Value.of("job", g=f"job{i}"),
                        (length, length),
                        state=place,
                        window=window,
                    ),
                ),
            )
        )
    return p


def brute_force_refills(d: dict[str, Any]) -> bool:
    """Whether some order of the jobs, with at most one refill (of any integer
    length) before each, meets every window and keeps the level up.  Written
    from the model's semantics only: the earliest schedule of a sequence is the
    best one (no upper bound on gaps), two refills side by side are one longer
    refill, and a refill longer than what fills up gains nothing more."""
    eps = 1e-9
    jobs = d["jobs"]

    def drive(t: float, level: float, frm: str, to: str) -> tuple[float, float] | None:
        if frm == to:
            return t, level
        level -= d["move_cost"] * _travel(d, frm, to)
        if level < _reserve(d, to) - eps:
            return None
        return t + _travel(d, frm, to), level

    def search(t: float, level: float, state: str, left: frozenset[int]) -> bool:
        if not left:
            return True
        for i in left:
            place, length, cost, (w0, w1) = jobs[i]
            # no refill, or one of each useful length, before job i
            options: list[tuple[float, float, str] | None] = [(t, level, state)]
            at = drive(t, level, state, d["charger"])
            if at is not None:
                most = max(1, math.ceil((d["hi"] - at[1]) / d["rate"]))
                options += [
                    (at[0] + k, min(d["hi"], at[1] + d["rate"] * k), d["charger"])
                    for k in range(1, most + 1)
                ]
            for opt in options:
                assert opt is not None
                there = drive(opt[0], opt[1], opt[2], place)
                if there is None:
                    continue
                start = max(there[0], w0)
                after = there[1] - cost
                if start + length > w1 or after < _reserve(d, place) - eps:
                    continue
                if search(start + length, after, place, left - {i}):
                    return True
        return False

    return search(1, d["initial"], d["init"], frozenset(range(len(jobs))))


@SETTINGS
@given(refill_problems())
def test_refills_agree_with_brute_force(d: dict[str, Any]) -> None:
    """INFEASIBLE only when the brute force finds no plan either (it is a proof);
    a SOLVED plan is valid and exists for the brute force too; LIMIT (no plan
    found by an incomplete search) says why."""
    problem = refill_problem(d)
    res = solve(problem, node_limit=NODE_LIMIT, time_limit=5.0, check=True)
    exists = brute_force_refills(d)
    if res.status is Status.SOLVED:
        assert not check_solution(problem, res.solution), show(problem)
        assert exists, f"the engine found a plan the brute force missed: {d}"
    elif res.status is Status.INFEASIBLE:
        assert not exists, f"INFEASIBLE claimed, but a plan exists: {d}"
    else:
        assert "not complete" in res.explanation or "nodes" in res.explanation, res.explanation
    event(f"plan exists: {exists}, engine: {res.status.value}")


def test_brute_force_refills_on_the_issue_day() -> None:
    """The day of issue 7 (charge 0-8, drive 8-18, work 20-25 and 30-35), scaled
    to this family: the brute force finds it, and so does the engine."""
    d = {
        "pos": {"a": 0, "b": 10},
        "init": "a",
        "charger": "a",
        "initial": 5.0,
        "hi": 10.0,
        "rate": 1.0,
        "move_cost": 0.5,
        "reserve": False,
        "jobs": [("b", 5, 2.0, (20, 30)), ("b", 5, 2.0, (30, 40))],
    }
    assert brute_force_refills(d)
    res = solve(refill_problem(d))
    assert res.solved and not check_solution(refill_problem(d), res.solution)
    d["jobs"] = [("b", 5, 9.0, (20, 30)), ("b", 5, 9.0, (30, 40))]  # 18 needed, 10 at most
    assert not brute_force_refills(d)
    assert not solve(refill_problem(d)).solved
