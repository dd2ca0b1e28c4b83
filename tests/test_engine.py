"""Unit tests of the timeline engine, module by module, through the public API.

Every plan the engine returns is run through the independent checker
(:mod:`plan_checker`), which is itself tested at the end of this file on
hand-broken plans.  The section "engine bugs, fixed" keeps the regression
tests of bugs found while writing them.
"""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace
from typing import Any

import pytest
from plan_checker import assert_valid, check_solution

from timelines import (
    FLAW_ORDERS,
    RELATIONS,
    RESOLVER_ORDERS,
    Choose,
    Goal,
    ModelError,
    Option,
    Problem,
    Relate,
    Reservoir,
    Result,
    Status,
    TimelinesError,
    Transitions,
    Value,
    solve,
)

INF = math.inf


def job(name: str, timeline: str, dur: tuple[int, float], **kw: Any) -> Goal:
    """A one-option goal named ``name`` with value ``name()`` (or ``value=``); other
    keywords go to the option (``optional`` to the goal)."""
    optional = kw.pop("optional", False)
    value = kw.pop("value", Value.of(name))
    return Goal(name, (Option(timeline, value, dur, **kw),), optional=optional)


def solved(problem: Problem, **options: Any) -> Result:
    """Solve, assert SOLVED and that the plan passes the checker."""
    res = solve(problem, **options)
    assert res.status is Status.SOLVED, res.explanation
    assert_valid(problem, res.solution)
    return res


def times(res: Result, name: str) -> tuple[float, float]:
    tok = res.solution.token(name)
    return tok.start, tok.end


TRAVEL = {
    frozenset(("home", "lab")): 4,
    frozenset(("home", "office")): 7,
    frozenset(("lab", "office")): 3,
}


def travel(a: str, b: str) -> int:
    """A metric: home-lab 4, lab-office 3, home-office 7."""
    return 0 if a == b else TRAVEL[frozenset((a, b))]


def robot_problem(
    horizon: tuple[int, int] = (0, 100), reservoir: Reservoir | None = None
) -> Problem:
    """A state variable 'robot' over home/lab/office, anchored at home by a fact at [0, 1]."""
    p = Problem(horizon)
    p.state_variable(
        "robot", initial_state="home", transitions=Transitions(travel), reservoir=reservoir
    )
    p.fact("parked", "robot", Value.of("parked"), 0, 1, state="home")
    return p


# ====================================================================== problem
class TestProblemValidation:
    """ModelError with a message that names the culprit."""

    def test_unknown_timeline_in_goal(self) -> None:
        p = Problem((0, 10))
        with pytest.raises(ModelError, match=r"goal 'g'.*unknown timeline 'nowhere'"):
            p.goal(job("g", "nowhere", (1, 1)))

    def test_unknown_timeline_in_fact(self) -> None:
        p = Problem((0, 10))
        with pytest.raises(ModelError, match=r"fact 'f'.*unknown timeline 'nowhere'"):
            p.fact("f", "nowhere", Value.of("x"), 0, 1)

    def test_unknown_timeline_in_subgoal(self) -> None:
        p = Problem((0, 10))
        p.resource("m")
        with pytest.raises(ModelError, match="unknown timeline 'ghost'"):
            p.goal(job("g", "m", (1, 1), subgoals=(job("s", "ghost", (1, 1)),)))

    @pytest.mark.parametrize("dur", [(3, 2), (-1, 4)])
    def test_bad_duration(self, dur: tuple[int, int]) -> None:
        p = Problem((0, 10))
        p.resource("m")
        with pytest.raises(ModelError, match=r"goal 'g': duration .* needs 0 <= lo <= hi"):
            p.goal(job("g", "m", dur))

    @pytest.mark.parametrize("horizon", [(10, 10), (10, 5), (0.0, 5), ("0", 5)])
    def test_bad_horizon(self, horizon: Any) -> None:
        with pytest.raises(ModelError, match="horizon .* must be two ints with start < end"):
            Problem(horizon)

    def test_duplicate_fact(self) -> None:
        p = Problem((0, 10))
        p.resource("m", 2)
        p.fact("f", "m", Value.of("x"), 0, 1)
        with pytest.raises(ModelError, match="fact name 'f' used twice"):
            p.fact("f", "m", Value.of("y"), 2, 3)

    def test_bad_fact_times(self) -> None:
        p = Problem((0, 10))
        p.resource("m")
        with pytest.raises(ModelError, match="start 5 and end 3"):
            p.fact("f", "m", Value.of("x"), 5, 3)

    def test_duplicate_timeline(self) -> None:
        p = Problem((0, 10))
        p.resource("m")
        with pytest.raises(ModelError, match="timeline 'm' defined twice"):
            p.state_variable("m")

    @pytest.mark.parametrize("cap", [0, -1, 1.5])
    def test_bad_capacity(self, cap: Any) -> None:
        with pytest.raises(ModelError, match="capacity must be an int >= 1"):
            Problem((0, 10)).resource("m", cap)

    def test_unknown_relation(self) -> None:
        with pytest.raises(ModelError, match="unknown relation 'near'"):
            Relate("near")

    def test_relation_to_unknown_fact(self) -> None:
        p = Problem((0, 10))
        p.resource("m")
        with pytest.raises(
            ModelError, match="relation target 'nope' is neither 'master' nor a fact"
        ):
            p.goal(job("g", "m", (1, 1), relations=(Relate("before", "nope"),)))

    def test_goal_without_options(self) -> None:
        with pytest.raises(ModelError, match="goal 'g' has no options"):
            Problem((0, 10)).goal(Goal("g", ()))

    def test_bad_choice_bounds(self) -> None:
        p = Problem((0, 10))
        p.resource("m")
        ch = Choose("c", (("a", (job("a", "m", (1, 1)),)),), 2, 1)
        with pytest.raises(ModelError, match="choice 'c': need 0 <= min <= max"):
            p.goal(job("g", "m", (1, 1), choose=ch))

    def test_reservoir_initial_outside_bounds(self) -> None:
        with pytest.raises(ModelError, match=r"initial level 12 outside \[0, 10\]"):
            Reservoir(12, 0, 10, usage=lambda v, d: 0.0)

    def test_model_error_is_a_timelines_error_and_value_error(self) -> None:
        assert issubclass(ModelError, TimelinesError) and issubclass(ModelError, ValueError)

    def test_unknown_heuristic_names(self) -> None:
        p = Problem((0, 10))
        with pytest.raises(ValueError, match="flaw_order 'random'"):
            solve(p, flaw_order="random")
        with pytest.raises(ValueError, match="resolver_order 'random'"):
            solve(p, resolver_order="random")

    def test_value_helpers(self) -> None:
        v = Value.of("move", to="b", frm="a")
        assert v.params == (("frm", "a"), ("to", "b"))
        assert v.get("to") == "b" and v.get("missing", 3) == 3
        assert str(v) == "move(frm=a, to=b)"


# ===================================================================== relations
def relation_problem(rel: Relate, dur: tuple[int, float]) -> Problem:
    """A fact 'ref' at [20, 30] on 'clock', a goal 'g' on 'arm' related to it."""
    p = Problem((0, 100))
    p.resource("clock")
    p.resource("arm")
    p.fact("ref", "clock", Value.of("ref"), 20, 30)
    p.goal(job("g", "arm", dur, relations=(rel,)))
    return p


@pytest.mark.parametrize(
    "rel, dur, expected",
    [
        (Relate("before", "ref", 2, 5), (5, 5), (10, 15)),  # ref.start - g.end in [2, 5]
        (Relate("before", "ref"), (5, 5), (0, 5)),
        (Relate("after", "ref", 3), (5, 5), (33, 38)),  # g.start - ref.end >= 3
        (Relate("meets", "ref"), (5, 5), (15, 20)),
        (Relate("met_by", "ref"), (5, 5), (30, 35)),
        (Relate("equals", "ref"), (1, 50), (20, 30)),
        (Relate("during", "ref"), (5, 5), (20, 25)),
        (Relate("contains", "ref"), (5, 50), (0, 30)),
        (Relate("starts", "ref"), (5, 5), (20, 25)),
        (Relate("ends", "ref"), (5, 5), (25, 30)),
        (Relate("overlaps", "ref"), (15, 15), (5, 20)),
    ],
)
def test_relation_to_a_fact(rel: Relate, dur: tuple[int, float], expected: tuple[int, int]) -> None:
    """Each Allen relation compiles to the constraints its docstring states."""
    p = relation_problem(rel, dur)
    res = solved(p)
    assert times(res, "g") == expected
    assert times(res, "ref") == (20, 30)


def test_every_relation_is_covered() -> None:
    kinds = {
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
    }
    assert set(RELATIONS) == kinds


@pytest.mark.parametrize(
    "rel, dur",
    [
        (Relate("during", "ref"), (15, 15)),  # 15 does not fit inside 10
        (Relate("equals", "ref"), (1, 5)),
        (Relate("before", "ref", 25), (1, 1)),  # would have to end at -5
    ],
)
def test_impossible_relation_is_infeasible(rel: Relate, dur: tuple[int, float]) -> None:
    res = solve(relation_problem(rel, dur))
    assert res.status is Status.INFEASIBLE and res.explanation and res.solution is None


def test_before_upper_gap_bound_is_kept() -> None:
    """``before`` with ``hi``: the goal may not end long before the reference."""
    p = relation_problem(Relate("before", "ref", 0, 4), (2, 2))
    res = solved(p)
    s, e = times(res, "g")
    assert 16 <= e <= 20 and (s, e) == (14, 16)


@pytest.mark.parametrize(
    "kind, expected",
    [
        ("equals", (10, 15)),
        ("during", (10, 12)),
        ("starts", (10, 12)),
        ("ends", (13, 15)),
        ("after", (15, 17)),
        ("met_by", (15, 17)),
        ("before", (0, 2)),
        ("meets", (8, 10)),
    ],
)
def test_relation_to_master(kind: str, expected: tuple[int, int]) -> None:
    """A subgoal's relation refers to the token of the option that posted it."""
    p = Problem((0, 100))
    p.resource("arm")
    p.resource("cam")
    dur = (5, 5) if kind == "equals" else (2, 2)
    slave = job("shot", "cam", dur, relations=(Relate(kind, "master"),))
    p.goal(job("pick", "arm", (5, 5), window=(10, 100), subgoals=(slave,)))
    res = solved(p)
    assert times(res, "pick") == (10, 15)
    assert times(res, "shot") == expected


def test_master_relation_on_top_level_goal_is_reported() -> None:
    """'master' on a goal that has none is an error of the problem, not a crash."""
    p = Problem((0, 10))
    p.resource("m")
    p.goal(job("g", "m", (1, 1), relations=(Relate("before", "master"),)))
    res = solve(p)
    assert res.status is Status.INFEASIBLE
    assert "master" in res.explanation


# ================================================================== transitions
def test_transitions_are_inserted_with_their_durations() -> None:
    p = robot_problem()
    p.goal(job("assay", "robot", (5, 5), state="lab", window=(0, 30)))
    p.goal(job("meeting", "robot", (10, 10), state="office", window=(20, 60)))
    p.goal(job("sample", "robot", (2, 2), state="lab", window=(0, 30)))
    res = solved(p, flaw_order="fifo")
    toks = res.solution.timelines["robot"]
    moves = [(t.frm, t.to, t.end - t.start) for t in toks if t.transition]
    assert moves == [("home", "lab", 4), ("lab", "office", 3)]
    # earliest-finish puts the short sample first; both in the lab, then the office
    assert [t.name for t in toks if not t.transition] == ["parked", "sample", "assay", "meeting"]
    assert times(res, "sample") == (5, 7)  # 1 (end of parked) + 4 of travel
    assert times(res, "assay") == (7, 12)
    assert times(res, "meeting") == (20, 30)  # its window opens after the move (12 + 3)
    for t in toks:
        if t.transition:
            assert t.value == Value.of("transition", frm=t.frm, to=t.to)
            assert t.state == t.to and t.goal is None


def test_transition_value_function_names_the_token() -> None:
    p = Problem((0, 50))
    p.state_variable(
        "door",
        initial_state="shut",
        transitions=Transitions(lambda a, b: 2, lambda a, b: Value.of(f"{a}-to-{b}")),
    )
    p.fact("closed", "door", Value.of("closed"), 0, 1, state="shut")
    p.goal(job("air", "door", (3, 3), state="open"))
    res = solved(p)
    [move] = [t for t in res.solution.timelines["door"] if t.transition]
    assert move.value == Value.of("shut-to-open") and (move.start, move.end) == (1, 3)
    assert times(res, "air") == (3, 6)


def test_forbidden_transition_makes_goal_infeasible() -> None:
    p = Problem((0, 50))
    p.state_variable(
        "lift",
        initial_state="down",
        transitions=Transitions(lambda a, b: None if (a, b) == ("down", "up") else 1),
    )
    p.fact("rest", "lift", Value.of("rest"), 0, 1, state="down")
    p.goal(job("top", "lift", (1, 1), state="up"))
    res = solve(p)
    assert res.status is Status.INFEASIBLE and "top" in res.explanation


def test_same_state_needs_no_transition() -> None:
    p = robot_problem()
    p.goal(job("a", "robot", (3, 3), state="home"))
    p.goal(job("b", "robot", (3, 3), state="home"))
    res = solved(p)
    assert not any(t.transition for t in res.solution.timelines["robot"])
    assert sorted([times(res, "a"), times(res, "b")]) == [(1, 4), (4, 7)]


# ==================================================================== resources
def test_unary_resource_forces_ordering() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    for n in ("a", "b", "c"):
        p.goal(job(n, "m", (5, 5)))
    res = solved(p)
    spans = sorted(times(res, n) for n in ("a", "b", "c"))
    assert spans == [(0, 5), (5, 10), (10, 15)]


def test_capacity_two_allows_two_overlapping_not_three() -> None:
    p = Problem((0, 100))
    p.resource("crew", 2)
    for n in ("a", "b", "c"):
        p.goal(job(n, "crew", (5, 5), window=(0, 10)))
    res = solved(p)
    starts = sorted(times(res, n)[0] for n in ("a", "b", "c"))
    assert starts == [0, 0, 5]
    q = Problem((0, 100))
    q.resource("crew", 2)
    for n in ("a", "b", "c"):
        q.goal(job(n, "crew", (5, 5), window=(0, 5)))
    res = solve(q)
    assert res.status is Status.INFEASIBLE and res.explanation


def test_zero_duration_tokens_do_not_occupy() -> None:
    p = Problem((0, 10))
    p.resource("m", 1)
    p.goal(job("long", "m", (10, 10)))
    p.goal(job("blip", "m", (0, 0), window=(0, 10)))
    solved(p)


def test_facts_block_the_timeline() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.fact("maintenance", "m", Value.of("maint"), 0, 20)
    p.goal(job("g", "m", (5, 5)))
    res = solved(p)
    assert times(res, "g") == (20, 25)
    tok = res.solution.token("maintenance")
    assert tok.fixed and (tok.start, tok.end) == (0, 20) and tok.goal is None


def test_contradicting_facts_are_infeasible_not_an_exception() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.fact("a", "m", Value.of("a"), 0, 20)
    p.fact("b", "m", Value.of("b"), 10, 30)
    res = solve(p)
    assert res.status is Status.INFEASIBLE and "facts contradict" in res.explanation


# ==================================================================== reservoir
def battery(initial: float = 4, reserve: float = 0.0, producers: bool = True) -> Reservoir:
    """Consumes 3 per drill, 1 per unit of travel; charging gives 1 per time unit at 'home'."""

    def usage(v: Value, d: int) -> float:
        return {"drill": -3.0, "charge": 1.0 * d}.get(v.name, 0.0)

    return Reservoir(
        initial=initial,
        lo=0,
        hi=10,
        usage=usage,
        transition_usage=lambda a, b: -float(travel(a, b)) / 4,
        reserve=lambda s: reserve if s != "home" else 0.0,
        producers=(Option("robot", Value.of("charge"), (1, 100), state="home"),)
        if producers
        else (),
        rate=lambda v: 1.0,
    )


def test_reservoir_forces_producer_insertion() -> None:
    p = robot_problem(reservoir=battery(initial=4))
    p.goal(job("d1", "robot", (2, 2), state="home", value=Value.of("drill")))
    p.goal(job("d2", "robot", (2, 2), state="home", value=Value.of("drill")))
    res = solved(p)
    toks = res.solution.timelines["robot"]
    charges = [t for t in toks if t.value.name == "charge"]
    assert len(charges) == 1 and charges[0].goal is None
    assert charges[0].end - charges[0].start >= 1
    for t in toks:
        assert t.level_after is not None and t.level_after >= 0


def test_reservoir_without_producer_is_infeasible() -> None:
    p = robot_problem(reservoir=battery(initial=4, producers=False))
    p.goal(job("d1", "robot", (2, 2), state="home", value=Value.of("drill")))
    p.goal(job("d2", "robot", (2, 2), state="home", value=Value.of("drill")))
    res = solve(p)
    assert res.status is Status.INFEASIBLE and res.explanation


def test_reserve_keeps_enough_to_come_back() -> None:
    """Away from home the level must stay >= reserve after each consumption."""
    p = robot_problem(reservoir=battery(initial=10, reserve=5))
    p.goal(job("d1", "robot", (2, 2), state="office", value=Value.of("drill")))
    p.goal(job("d2", "robot", (2, 2), state="office", value=Value.of("drill")))
    res = solved(p)
    toks = res.solution.timelines["robot"]
    office = [t for t in toks if not t.transition and t.state == "office"]
    assert all(t.level_after >= 5 for t in office)
    assert any(t.value.name == "charge" for t in toks)


def test_transition_usage_is_counted() -> None:
    p = robot_problem(reservoir=battery(initial=10))
    p.goal(job("visit", "robot", (1, 1), state="office"))
    res = solved(p)
    [move] = [t for t in res.solution.timelines["robot"] if t.transition]
    assert move.level_before == 10 and move.level_after == pytest.approx(10 - 7 / 4)


# ======================================================================= choose
def chooser(lo: int, hi: int, blocked: tuple[str, ...] = ()) -> Problem:
    """A goal with a choice of three extras (an extra in ``blocked`` cannot fit)."""
    p = Problem((0, 100))
    p.resource("m", 1)
    p.resource("n", 1)
    cands = tuple(
        (
            label,
            (
                job(
                    f"extra-{label}",
                    "n",
                    (3, 3),
                    window=(0, 2) if label in blocked else None,
                    relations=(Relate("after", "master"),),
                ),
            ),
        )
        for label in ("x", "y", "z")
    )
    p.goal(job("main", "m", (5, 5), choose=Choose("extras", cands, lo, hi)))
    return p


@pytest.mark.parametrize("lo, hi", [(0, 1), (1, 1), (1, 2), (2, 3), (3, 3), (0, 3)])
def test_choose_takes_between_min_and_max(lo: int, hi: int) -> None:
    p = chooser(lo, hi)
    res = solved(p)
    names = {t.name for t in res.solution.tokens()}
    taken = [label for label in "xyz" if f"extra-{label}" in names]
    assert lo <= len(taken) <= hi


def test_choose_skips_a_candidate_that_cannot_fit() -> None:
    p = chooser(2, 2, blocked=("x",))
    res = solved(p)
    names = {t.name for t in res.solution.tokens()}
    assert "extra-x" not in names and {"extra-y", "extra-z"} <= names


def test_choose_impossible_minimum_is_infeasible() -> None:
    res = solve(chooser(3, 3, blocked=("x",)))
    assert res.status is Status.INFEASIBLE and res.explanation


# ===================================================================== optional
def test_optional_goal_dropped_with_a_reason() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.goal(job("must", "m", (10, 10), window=(0, 10)))
    p.goal(job("nice", "m", (5, 5), window=(0, 12), optional=True))
    p.goal(job("tiny", "m", (5, 5), window=(50, 52), optional=True))
    res = solved(p)
    dropped = dict(res.solution.dropped)
    assert set(dropped) == {"nice", "tiny"}
    assert "window too short" in dropped["tiny"]
    assert dropped["nice"]
    assert {t.name for t in res.solution.tokens()} == {"must"}


def test_optional_goal_kept_when_it_fits() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.goal(job("nice", "m", (5, 5), optional=True))
    res = solved(p)
    assert res.solution.dropped == [] and times(res, "nice") == (0, 5)


def test_optional_goal_whose_subgoal_fails_is_dropped() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.resource("cam", 1)
    p.fact("cam-busy", "cam", Value.of("busy"), 0, 100)
    p.goal(
        job(
            "photo",
            "m",
            (5, 5),
            optional=True,
            subgoals=(job("shutter", "cam", (5, 5), relations=(Relate("equals"),)),),
        )
    )
    res = solved(p)
    assert [name for name, _ in res.solution.dropped] == ["photo"]


def test_required_impossible_goal_is_infeasible_with_explanation() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.goal(job("g", "m", (20, 20), window=(0, 10)))
    res = solve(p)
    assert res.status is Status.INFEASIBLE and not res.solved
    assert res.solution is None
    assert "g" in res.explanation
    assert res.stats.nodes >= 1


def test_second_option_used_when_first_cannot_fit() -> None:
    p = Problem((0, 100))
    p.resource("m", 1)
    p.resource("spare", 1)
    p.fact("busy", "m", Value.of("busy"), 0, 100)
    p.goal(
        Goal(
            "g",
            (
                Option("m", Value.of("g"), (5, 5)),
                Option("spare", Value.of("g-spare"), (5, 5), label="spare"),
            ),
        )
    )
    res = solved(p)
    tok = res.solution.token("g")
    assert tok.timeline == "spare" and tok.value == Value.of("g-spare")


# ======================================================================= search
def busy_problem(n: int = 8) -> Problem:
    """n goals on two unary machines, windows tight enough to need some search."""
    p = Problem((0, 3 * n + 40))
    p.resource("m1", 1)
    p.resource("m2", 1)
    for i in range(n):
        opts = tuple(
            Option(m, Value.of("job", i=i), (4 + i % 3, 6), window=(i * 3, i * 3 + 20))
            for m in ("m1", "m2")
        )
        p.goal(Goal(f"j{i}", opts))
    return p


def test_node_limit_gives_limit_status() -> None:
    res = solve(busy_problem(), node_limit=3)
    assert res.status is Status.LIMIT and res.solution is None
    assert "nodes" in res.explanation
    assert res.stats.nodes > 3


def test_time_limit_gives_limit_status() -> None:
    res = solve(busy_problem(100), time_limit=0.0)  # the clock is read every 64 nodes
    assert res.status is Status.LIMIT and res.solution is None


def mixed_problem() -> Problem:
    """Transitions, a reservoir with a producer, a crew resource, slaves and a choice."""
    p = robot_problem(horizon=(0, 200), reservoir=battery(initial=6))
    p.resource("crew", 2)
    p.resource("cam", 1)
    p.fact("lab-open", "crew", Value.of("open"), 0, 5)
    p.goal(
        job(
            "assay",
            "robot",
            (5, 5),
            state="lab",
            window=(0, 80),
            subgoals=(job("help", "crew", (5, 5), relations=(Relate("equals"),)),),
        )
    )
    p.goal(
        Goal(
            "drill",
            (
                Option("robot", Value.of("drill"), (2, 2), state="office"),
                Option("robot", Value.of("drill"), (2, 2), state="lab"),
            ),
        )
    )
    p.goal(
        job(
            "report",
            "robot",
            (4, 6),
            state="home",
            window=(20, 150),
            choose=Choose(
                "copies",
                (
                    ("a", (job("copy-a", "cam", (2, 2), relations=(Relate("after", "master"),)),)),
                    ("b", (job("copy-b", "cam", (2, 2), relations=(Relate("after", "master"),)),)),
                ),
                1,
                1,
            ),
        )
    )
    p.goal(job("drill2", "robot", (2, 2), state="office", window=(0, 150), value=Value.of("drill")))
    p.goal(job("meeting", "crew", (10, 10), window=(0, 60)))
    p.goal(job("photo", "cam", (3, 3), relations=(Relate("during", "lab-open"),)))
    p.goal(job("luxury", "robot", (50, 50), state="office", window=(0, 40), optional=True))
    return p


@pytest.mark.parametrize("resolver_order", sorted(RESOLVER_ORDERS))
@pytest.mark.parametrize("flaw_order", sorted(FLAW_ORDERS))
def test_every_heuristic_gives_a_checked_plan(flaw_order: str, resolver_order: str) -> None:
    p = mixed_problem()
    res = solved(p, flaw_order=flaw_order, resolver_order=resolver_order, node_limit=20000)
    assert [n for n, _ in res.solution.dropped] == ["luxury"]
    assert res.stats.nodes >= len(p.goals)


@pytest.mark.parametrize("seed", [0, 1, 42])
def test_seed_gives_deterministic_results(seed: int) -> None:
    def run() -> list[tuple[str, float, float]]:
        res = solved(mixed_problem(), seed=seed)
        return [(t.name, t.start, t.end) for t in res.solution.tokens()]

    assert run() == run()


def test_stats_and_solution_views() -> None:
    res = solved(mixed_problem())
    d = res.stats.as_dict()
    assert d["nodes"] == res.stats.nodes and "goal" in d["flaws"]
    toks = res.solution.tokens()
    assert [t.start for t in toks] == sorted(t.start for t in toks)
    with pytest.raises(KeyError, match="no token named 'nope'"):
        res.solution.token("nope")
    for t in toks:
        assert t.earliest_start <= t.start <= t.latest_start


def test_hints_reproduce_the_plan() -> None:
    first = solved(mixed_problem(), resolver_order="balance")
    again = solved(mixed_problem(), resolver_order="balance", hints=first.solution.hints())
    assert [(t.name, t.start) for t in first.solution.tokens()] == [
        (t.name, t.start) for t in again.solution.tokens()
    ]


def test_empty_problem_is_solved() -> None:
    p = Problem((0, 10))
    p.resource("m")
    res = solved(p)
    assert res.solution.timelines == {"m": []}


# ============================================================== engine bugs, fixed
def test_first_token_pays_transition_from_initial_state() -> None:
    p = Problem((0, 100))
    p.state_variable("r", initial_state="A", transitions=Transitions(lambda a, b: 10))
    p.goal(job("g", "r", (5, 5), state="B", window=(0, 5)))
    res = solve(p)
    assert res.status is Status.INFEASIBLE


def test_first_token_transition_keeps_slave_times() -> None:
    p = Problem((0, 100))
    p.resource("cam")
    p.state_variable("r", initial_state="A", transitions=Transitions(lambda a, b: 10))
    p.goal(
        job(
            "g",
            "r",
            (5, 5),
            state="B",
            subgoals=(job("shot", "cam", (5, 5), relations=(Relate("equals"),)),),
        )
    )
    res = solve(p)
    assert res.solved
    assert check_solution(p, res.solution) == []


def test_stateless_token_on_a_state_variable_with_transitions_is_refused() -> None:
    """Such a token once lost the transition after it; now the model refuses it."""
    p = Problem((0, 40))
    p.state_variable("sv", initial_state="a", transitions=Transitions(lambda a, b: 5))
    p.fact("anchor", "sv", Value.of("parked"), 0, 1, state="a")
    with pytest.raises(ModelError, match="goal 'n'.*needs? a state|goal 'n'.*need a state"):
        p.goal(job("n", "sv", (1, 1), window=(10, 11)))  # no state


def test_producer_can_go_before_the_first_token() -> None:
    p = Problem((0, 100))
    p.state_variable("rover", reservoir=rover_battery(initial=2))
    p.goal(job("drill", "rover", (5, 5)))  # level 2 - 3 < 0: charge before it
    res = solve(p)
    assert res.status is Status.SOLVED, res.explanation
    assert_valid(p, res.solution)


def test_choose_max_zero() -> None:
    res = solved(chooser(0, 0))
    assert not any(t.name.startswith("extra-") for t in res.solution.tokens())


def rover_battery(initial: float, transition_usage: float = 0.0) -> Reservoir:
    """Drilling costs 3, charging
    at 'home' (or anywhere without states) gives 1 per time unit, up to 10."""
    return Reservoir(
        initial=initial,
        lo=0,
        hi=10,
        usage=lambda v, d: {"charge": 1.0 * d, "drill": -3.0}.get(v.name, 0.0),
        transition_usage=lambda a, b: transition_usage,
        producers=(
            Option(
                "rover", Value.of("charge"), (1, 100), state="home" if transition_usage else None
            ),
        ),
        rate=lambda v: 1.0,
    )


def test_partial_charge_is_tried_when_a_full_one_does_not_fit() -> None:
    # start [0,1] level 4; d1 [1,3] -> 1; a charge of 2 [3,5] -> 3; d2 [6,8] -> 0.
    # A full refill (9 units) after d1 misses d2's deadline; before d1 (6) misses d1's.
    p = Problem((0, 100))
    p.state_variable("rover", reservoir=rover_battery(initial=4))
    p.fact("start", "rover", Value.of("idle"), 0, 1)
    p.goal(job("d1", "rover", (2, 2), value=Value.of("drill"), window=(0, 4)))
    p.goal(job("d2", "rover", (2, 2), value=Value.of("drill"), window=(6, 12)))
    res = solve(p)
    assert res.status is Status.SOLVED, res.explanation
    assert_valid(p, res.solution)


def test_producers_are_not_stacked_after_the_failing_transition() -> None:
    p = Problem((0, 100))
    p.state_variable(
        "rover",
        initial_state="home",
        transitions=Transitions(lambda a, b: 1),
        reservoir=rover_battery(initial=5, transition_usage=-4.0),
    )
    p.fact("start", "rover", Value.of("idle"), 0, 1, state="home")
    p.goal(job("out", "rover", (2, 2), state="away", window=(0, 12)))
    p.goal(job("back", "rover", (2, 2), state="home", window=(10, 100)))
    res = solved(p, flaw_order="fifo")
    charges = [t for t in res.solution.timelines["rover"] if t.value.name == "charge"]
    assert all(t.level_after > t.level_before for t in charges), [
        (t.start, t.end, t.level_before, t.level_after) for t in charges
    ]
    assert len(charges) == 1 and times(res, "back") == (10, 12)


# ============================================================ the checker itself
def reference() -> tuple[Problem, Any]:
    """A valid plan of the mixed problem, to break by hand."""
    p = mixed_problem()
    res = solved(p)
    return p, res.solution


def broken(sol: Any, timeline: str, change) -> SimpleNamespace:
    """A copy of the solution whose ``timeline`` tokens went through ``change(list)``."""
    tls = {k: list(v) for k, v in sol.timelines.items()}
    tls[timeline] = change(tls[timeline])
    return SimpleNamespace(timelines=tls, dropped=list(sol.dropped))


def edit(toks: list, name: str, **changes: Any) -> list:
    return [dataclasses.replace(t, **changes) if t.name == name else t for t in toks]


def test_checker_accepts_the_reference() -> None:
    p, sol = reference()
    assert check_solution(p, sol) == []


def test_checker_finds_overlap() -> None:
    p, sol = reference()
    meeting = sol.token("meeting")
    bad = broken(sol, "crew", lambda ts: ts + [dataclasses.replace(meeting, name="intruder")] * 2)
    errs = check_solution(p, bad)
    assert any("capacity 2" in e for e in errs)


def test_checker_finds_missing_transition() -> None:
    p, sol = reference()
    bad = broken(
        sol,
        "robot",
        lambda ts: (
            [t for t in ts if not t.transition][:1] + [t for t in ts if not t.transition][1:]
        ),
    )
    errs = check_solution(p, bad)
    assert any("no transition before it" in e for e in errs)


def test_checker_finds_short_transition() -> None:
    p, sol = reference()
    move = next(t for t in sol.timelines["robot"] if t.transition)
    bad = broken(
        sol, "robot", lambda ts: edit(ts, move.name, end=move.start + 1, latest_end=move.start + 1)
    )
    assert any("less than the" in e for e in check_solution(p, bad))


def test_checker_finds_moved_fact_and_window_and_duration() -> None:
    p, sol = reference()
    bad = broken(sol, "crew", lambda ts: edit(ts, "lab-open", start=1, end=6))
    assert any("fact 'lab-open' is at [1, 6]" in e for e in check_solution(p, bad))
    m = sol.token("meeting")
    bad = broken(
        sol,
        "crew",
        lambda ts: edit(
            ts, "meeting", start=m.start + 55, end=m.end + 55, latest_start=INF, latest_end=INF
        ),
    )
    assert any("outside window" in e for e in check_solution(p, bad))
    bad = broken(sol, "crew", lambda ts: edit(ts, "meeting", end=m.end + 1, latest_end=INF))
    assert any("duration 11 outside [10, 10]" in e for e in check_solution(p, bad))


def test_checker_finds_missing_goal_and_wrong_drop() -> None:
    p, sol = reference()
    bad = broken(sol, "crew", lambda ts: [t for t in ts if t.name != "meeting"])
    assert any("goal 'meeting' has no token" in e for e in check_solution(p, bad))
    bad.dropped.append(("meeting", "gave up"))
    assert any("required goal 'meeting' was dropped" in e for e in check_solution(p, bad))


def test_checker_finds_broken_slave_relation() -> None:
    p, sol = reference()
    h = sol.token("help")
    bad = broken(
        sol,
        "crew",
        lambda ts: edit(
            ts, "help", start=h.start + 1, end=h.end + 1, latest_start=INF, latest_end=INF
        ),
    )
    errs = check_solution(p, bad)
    assert any("subgoal" in e and "equals" in e for e in errs)


def test_checker_finds_broken_choice() -> None:
    p, sol = reference()
    c = next(t for t in sol.timelines["cam"] if t.name.startswith("copy-"))
    other = "copy-b" if c.name == "copy-a" else "copy-a"
    extra = dataclasses.replace(
        c, name=other, start=c.end + 5, end=c.end + 7, latest_start=INF, latest_end=INF
    )
    bad = broken(sol, "cam", lambda ts: ts + [extra])
    assert any("2 candidates placed, need between 1 and 1" in e for e in check_solution(p, bad))


def test_checker_finds_reservoir_shortfall() -> None:
    p, sol = reference()
    bad = broken(sol, "robot", lambda ts: [t for t in ts if t.value.name != "charge"])
    errs = check_solution(p, bad)
    assert any("below" in e for e in errs), errs


def test_checker_finds_relation_to_fact_and_dispatch_window() -> None:
    p, sol = reference()
    ph = sol.token("photo")
    bad = broken(
        sol,
        "cam",
        lambda ts: edit(
            ts, "photo", start=ph.start + 10, end=ph.end + 10, latest_start=INF, latest_end=INF
        ),
    )
    assert any("during 'lab-open'" in e for e in check_solution(p, bad))
    bad = broken(sol, "cam", lambda ts: edit(ts, "photo", earliest_start=ph.start + 1))
    assert any("dispatch window" in e for e in check_solution(p, bad))


def test_checker_finds_unexplained_token() -> None:
    p, sol = reference()
    ghost = dataclasses.replace(
        sol.token("photo"),
        name="ghost",
        start=150,
        end=153,
        earliest_start=150,
        latest_start=150,
        latest_end=153,
    )
    bad = broken(sol, "cam", lambda ts: ts + [ghost])
    assert any("'ghost'" in e and "neither a fact, a goal" in e for e in check_solution(p, bad))


def test_duplicate_goal_name_is_refused() -> None:
    p = Problem((0, 10))
    p.resource("m")
    p.goal(job("g", "m", (1, 1)))
    with pytest.raises(ModelError, match="'g' used twice"):
        p.goal(job("g", "m", (2, 2)))
