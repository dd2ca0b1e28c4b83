"""Stateful (rule-based) tests for :class:`timelines.plan.PlanDB`.

One small problem: a state variable ``rover`` with three states on a line
(travel time ``|i - j| * 5``), an initial state and a battery reservoir, a
renewable resource ``arm`` of capacity 2, and a few facts.  Hypothesis drives
random sequences of token creation, lane insertion (with optional windows),
marks, undos to any live mark and agenda/decision changes.

Checked after every step, independently of the engine where possible:

* ``db._check()`` holds;
* the bookkeeping is coherent (token ids, one lane per token, ``tok.lane``);
* the earliest-time and the latest-time schedules (both are solutions of an
  STN) keep every lane in order with room for the transition into each token,
  durations and horizon respected, and never more than ``capacity`` tokens at
  once;
* the reservoir steps of :func:`timelines.reservoir.steps` equal levels
  recomputed here from the lane order, and the stamp-keyed caches
  (:func:`timelines.flaws.reservoir_flaws`, ``spent_share``) agree with a
  fresh evaluation;
* a timeline's stamp always stands for the same lane content;
* the STN is no tighter than the current lane sequences require (same bounds
  as the same tokens inserted afresh in lane order) -- skipped while a
  stateless token sits on the state variable, see the pinned bug below.

A failed change (``Inconsistent``/``ValueError``) followed by ``undo`` to the
mark taken just before it must leave the database exactly as it was; an undo
to any live mark must give back the snapshot taken at that mark.

Engine bugs found are pinned as strict xfail tests at the end of the file.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, event, settings
from hypothesis import strategies as st
from hypothesis.stateful import (
    RuleBasedStateMachine,
    initialize,
    invariant,
    precondition,
    rule,
)

from timelines.flaws import reservoir_flaws
from timelines.plan import OpenGoal, PlanDB
from timelines.problem import Goal, Option, Problem, Reservoir, Transitions, Value
from timelines.reasons import Dropped, Failed, NoOption, NotTried
from timelines.reservoir import first_violation, shortfall, steps
from timelines.resolvers import spent_share
from timelines.stn import Inconsistent

INF = math.inf
H0, H1 = 0, 200
STATES = ("A", "B", "C")
PLACE = {"A": 0, "B": 1, "C": 2}
RESERVE = {"A": 0.0, "B": 1.0, "C": 2.0}
INITIAL_STATE = "A"
LEVEL0, LO, HI = 10.0, 0.0, 20.0
ROVER_VALUES = ("work", "charge", "idle")


# ---------------------------------------------------------------- the problem
def travel(a, b):
    return abs(PLACE[a] - PLACE[b]) * 5


def usage(value, duration):
    if value.name == "work":
        return -duration / 10
    if value.name == "charge":
        return duration / 5
    return 0.0


def transition_usage(a, b):
    return -0.5 * abs(PLACE[a] - PLACE[b])


def make_problem() -> Problem:
    p = Problem((H0, H1))
    p.state_variable(
        "rover",
        initial_state=INITIAL_STATE,
        transitions=Transitions(travel),
        reservoir=Reservoir(
            LEVEL0, LO, HI, usage, transition_usage=transition_usage, reserve=lambda s: RESERVE[s]
        ),
    )
    p.resource("arm", capacity=2)
    p.fact("dock", "rover", Value.of("charge"), 40, 50, state="B")
    p.fact("survey", "rover", Value.of("work"), 150, 160, state="C")
    p.fact("maint", "arm", Value.of("service"), 60, 100)
    p.fact("calib", "arm", Value.of("service"), 80, 90)  # overlaps maint: lane 1
    return p


GOALS = tuple(Goal(f"g{i}", (Option("arm", Value.of("use"), (1, 5)),)) for i in range(3))


# ------------------------------------------------- independent recomputation
def my_travel(a, b):
    """Transition time, written independently of ``travel``/``PlanDB.setup``."""
    if a is None or b is None or a == b:
        return 0
    return 5 * abs(STATES.index(a) - STATES.index(b))


def expected_steps(tokens):
    """(index, token name or None, frm, to, before, after, required) per step."""
    out = []
    level, state = LEVEL0, INITIAL_STATE
    for i, tok in enumerate(tokens):
        if tok.state is not None and tok.state != state:
            after = level - 0.5 * abs(STATES.index(state) - STATES.index(tok.state))
            out.append((i, None, state, tok.state, level, after, LO + RESERVE[tok.state]))
            level, state = after, tok.state
        d = tok.duration[0]
        delta = {"work": -d / 10, "charge": d / 5}.get(tok.value.name, 0.0)
        after = min(HI, level + delta) if delta > 0 else level + delta
        need = LO if delta > 0 else LO + RESERVE[state]
        out.append((i, tok.name, state, state, level, after, need))
        level = after
    return out


def lane_names(db):
    return {
        name: tuple(tuple(t.name for t in lane.tokens) for lane in tl.lanes)
        for name, tl in db.timelines.items()
    }


def snapshot(db: PlanDB) -> dict:
    stn = db.stn
    n = stn.num_timepoints
    return {
        "tokens": tuple(
            (t.id, t.name, t.timeline, t.value, t.state, t.duration, t.start, t.end)
            for t in db.tokens
        ),
        "lanes": {
            name: tuple(tuple(t.id for t in lane.tokens) for lane in tl.lanes)
            for name, tl in db.timelines.items()
        },
        "bounds": tuple((stn.earliest(tp), stn.latest(tp)) for tp in range(n)),
        "num_timepoints": n,
        "stamps": {name: tl.stamp for name, tl in db.timelines.items()},
        "decisions": dict(db.decisions),
        "open_goals": db.open_goals,
        "choices": db.choices,
        "drops": db.drops,
        "facts": dict(db.facts),
    }


def assert_same(now: dict, then: dict) -> None:
    for key, value in then.items():
        assert now[key] == value, f"{key} differs after undo:\n now  {now[key]}\n then {value}"


# ---------------------------------------------------------------- the machine
durations = st.integers(0, 60)
windows = st.one_of(st.none(), st.tuples(st.integers(0, 190), st.integers(5, 200)))


class PlanDBMachine(RuleBasedStateMachine):
    @initialize()
    def start(self):
        self.problem = make_problem()
        self.db = PlanDB(self.problem)
        for fact in self.problem.facts:
            self.db.add_fact(fact)
        self.marks: list = []  # (DBMark, snapshot)
        self.counter = 0
        self.windows: dict = {}  # token name -> window posted on it (names are never reused)
        self.stamp_content: dict = {}  # (timeline, stamp) -> lane contents (names)
        self.max_stamp = max(tl.stamp for tl in self.db.timelines.values())

    def teardown(self):
        if hasattr(self, "db"):  # coverage statistics (--hypothesis-show-statistics)
            placed = sum(len(lane.tokens) for tl in self.db.timelines.values() for lane in tl.lanes)
            placed = min(placed - len(self.problem.facts), 5)
            event(f"tokens placed at the end (facts aside): {placed}")

    # ------------------------------------------------------------ helpers
    def pending(self):
        placed = {
            id(t) for tl in self.db.timelines.values() for lane in tl.lanes for t in lane.tokens
        }
        return [t for t in self.db.tokens if id(t) not in placed]

    def draw_slot(self, data, timeline):
        tl = self.db.timelines[timeline]
        lane = data.draw(st.integers(0, tl.spec.capacity - 1), label="lane")
        pos = data.draw(st.integers(0, len(tl.lanes[lane].tokens)), label="pos")
        return lane, pos

    def draw_token_spec(self, data):
        timeline = data.draw(st.sampled_from(["rover", "arm"]), label="timeline")
        if timeline == "rover":
            value = Value.of(data.draw(st.sampled_from(ROVER_VALUES), label="value"))
            state = data.draw(st.sampled_from(STATES + (None,)), label="state")
        else:
            value, state = Value.of("use"), None
        d = data.draw(durations, label="duration")
        self.counter += 1
        return f"t{self.counter}", timeline, value, d, state

    def attempt(self, change, timeline, existing=False):
        """Run ``change`` (returns token, lane, pos) under a fresh mark; on failure
        undo and compare with the snapshot; on success check what the insertion
        changed.  ``existing``: the token was created before (no new timepoints)."""
        db = self.db
        before = snapshot(db)
        names_before = lane_names(db)
        mark = db.mark()
        try:
            tok, lane, pos = change()
        except (Inconsistent, ValueError) as err:
            event(f"failed: {type(err).__name__}")
            db.undo(mark)
            assert_same(snapshot(db), before)
            return
        event("inserted")
        after = snapshot(db)
        # the lane got the token at pos, nothing else moved
        expect = {k: [list(lane_) for lane_ in v] for k, v in names_before.items()}
        expect[timeline][lane].insert(pos, tok.name)
        got = lane_names(db)
        assert got == {k: tuple(tuple(x) for x in v) for k, v in expect.items()}
        assert tok.lane == lane
        # a fresh stamp on this timeline only
        for name, stamp in after["stamps"].items():
            if name == timeline:
                assert stamp > self.max_stamp
                self.max_stamp = stamp
            else:
                assert stamp == before["stamps"][name]
        # bounds of older timepoints only tighten
        n_old = before["num_timepoints"]
        assert after["num_timepoints"] == n_old + (0 if existing else 2)
        for tp in range(n_old):
            (e0, l0), (e1, l1) = before["bounds"][tp], after["bounds"][tp]
            assert e1 >= e0 and l1 <= l0

    # -------------------------------------------------------------- rules
    @rule(data=st.data(), window=windows)
    def create_and_insert(self, data, window):
        db = self.db
        name, timeline, value, d, state = self.draw_token_spec(data)
        lane, pos = self.draw_slot(data, timeline)

        def change():
            tok = db.new_token(name, timeline, value, (d, d), state)
            if window is not None:
                self.windows[name] = window
                db.stn.add_constraint(db.stn.origin, tok.start, window[0], INF)
                db.stn.add_constraint(db.stn.origin, tok.end, -INF, window[1])
            db.insert(tok, lane, pos)
            return tok, lane, pos

        self.attempt(change, timeline)

    @rule(data=st.data(), state=st.sampled_from(STATES + (None,)), d=durations)
    def place_on_rover(self, data, state, d):
        """The state variable is where transitions and levels matter: place there more often."""
        db = self.db
        value = Value.of(data.draw(st.sampled_from(ROVER_VALUES), label="value"))
        self.counter += 1
        name = f"t{self.counter}"
        lane, pos = self.draw_slot(data, "rover")

        def change():
            tok = db.new_token(name, "rover", value, (d, d), state)
            db.insert(tok, lane, pos)
            return tok, lane, pos

        self.attempt(change, "rover")

    @rule(data=st.data(), slack=st.sampled_from([0, 0, 10, INF]))
    def create_pending(self, data, slack):
        """A token created now and inserted later (or never); sometimes with a
        flexible duration (levels then use the minimum)."""
        name, timeline, value, d, state = self.draw_token_spec(data)
        self.db.new_token(name, timeline, value, (d, d + slack), state)  # fits the horizon

    @rule(data=st.data(), d=st.integers(H1 - H0 + 1, 400))
    def create_longer_than_horizon(self, data, d):
        """new_token itself fails; undo gives the database back."""
        name, timeline, value, _, state = self.draw_token_spec(data)
        before = snapshot(self.db)
        mark = self.db.mark()
        with pytest.raises(Inconsistent):
            self.db.new_token(name, timeline, value, (d, d), state)
        self.db.undo(mark)
        assert_same(snapshot(self.db), before)

    @precondition(lambda self: self.pending())
    @rule(data=st.data())
    def insert_pending(self, data):
        tok = data.draw(st.sampled_from(self.pending()), label="pending token")
        lane, pos = self.draw_slot(data, tok.timeline)

        def change():
            self.db.insert(tok, lane, pos)
            return tok, lane, pos

        self.attempt(change, tok.timeline, existing=True)

    @rule()
    def take_mark(self):
        self.marks.append((self.db.mark(), snapshot(self.db)))

    @precondition(lambda self: self.marks)
    @rule(data=st.data())
    def undo_to_mark(self, data):
        i = data.draw(st.integers(0, len(self.marks) - 1), label="mark index")
        mark, snap = self.marks[i]
        self.db.undo(mark)
        assert_same(snapshot(self.db), snap)
        del self.marks[i + 1 :]  # newer marks die; this one stays valid

    @rule(
        key=st.sampled_from(["g0", "g1", "c#taken", "x"]),
        value=st.one_of(
            st.integers(-5, 5), st.tuples(st.integers(0, 3), st.sampled_from(["rover", "arm"]))
        ),
    )
    def decide(self, key, value):
        self.db.set_decision(key, value)
        assert self.db.decisions[key] == value

    @rule(data=st.data())
    def set_open_goals(self, data):
        masters = [None] + list(self.db.tokens)
        goals = data.draw(
            st.lists(
                st.tuples(st.sampled_from(GOALS), st.sampled_from(masters), st.booleans()),
                max_size=3,
            ),
            label="open goals",
        )
        value = tuple(OpenGoal(g, m, r) for g, m, r in goals)
        self.db.set_open_goals(value)
        assert self.db.open_goals == value

    @rule(
        reasons=st.lists(
            st.tuples(
                st.sampled_from(["g0", "g1", "g2"]),
                st.sampled_from([Failed(), NoOption(), NotTried()]),
            ),
            max_size=2,
        )
    )
    def drop(self, reasons):
        for name, why in reasons:
            self.db.add_drop(Dropped(name, (why,)))

    # --------------------------------------------------------- invariants
    @invariant()
    def engine_check(self):
        self.db._check()

    @invariant()
    def the_stamp_clock_moves_whenever_a_stamp_changes(self):
        """Caches kept under ``stamp_clock`` (a pool's spent order) are valid
        while it stands: it never goes back, and no stamp changes under it."""
        clock = self.db.stamp_clock
        stamps = {name: tl.stamp for name, tl in self.db.timelines.items()}
        seen = getattr(self, "seen_clock", None)
        if seen is not None:
            assert clock >= seen[0]
            if clock == seen[0]:
                assert stamps == seen[1]
        self.seen_clock = (clock, stamps)

    @invariant()
    def bookkeeping(self):
        db = self.db
        assert [t.id for t in db.tokens] == list(range(len(db.tokens)))
        seen = set()
        for name, tl in db.timelines.items():
            assert len(tl.lanes) == tl.spec.capacity
            for li, lane in enumerate(tl.lanes):
                for t in lane.tokens:
                    assert db.tokens[t.id] is t, f"{t} in a lane but not in db.tokens"
                    assert t.timeline == name and t.lane == li
                    assert id(t) not in seen, f"{t} in two places"
                    seen.add(id(t))
        for fact in self.problem.facts:
            assert db.facts[fact.name].name == fact.name

    @invariant()
    def schedules_are_safe(self):
        db, stn = self.db, self.db.stn
        for pick in (stn.earliest, stn.latest):
            for name, tl in db.timelines.items():
                intervals = []
                for lane in tl.lanes:
                    state = tl.spec.initial_state
                    prev_end = H0
                    for t in lane.tokens:
                        s, e = pick(t.start), pick(t.end)
                        assert H0 <= s <= e <= H1
                        assert t.duration[0] <= e - s <= t.duration[1]
                        gap = my_travel(state, t.state)
                        assert s >= prev_end + gap, (
                            f"{name}: {t.name} starts at {s}, before {prev_end} + transition {gap}"
                        )
                        if t.state is not None:
                            state = t.state
                        prev_end = e
                        intervals.append((s, e))
                # never more than capacity tokens at once (open intervals)
                points = sorted({s for s, e in intervals})
                for x in points:
                    busy = sum(1 for s, e in intervals if s <= x < e)
                    assert busy <= tl.spec.capacity

    @invariant()
    def reservoir_levels(self):
        tl = self.db.timelines["rover"]
        got = steps(tl)
        want = expected_steps(tl.lanes[0].tokens)
        assert len(got) == len(want), (got, want)
        for g, w in zip(got, want):
            gt = (g.index, g.token.name if g.token is not None else None, g.frm, g.to)
            assert gt == w[:4], (g, w)
            for a, b in zip((g.before, g.after, g.required), w[4:]):
                assert math.isclose(a, b, abs_tol=1e-9), (g, w)
        # first shortfall, computed here
        mine = next((i for i, w in enumerate(want) if w[5] < w[6] - 1e-9 and w[5] < w[4]), None)
        assert shortfall(got) == mine
        # the stamp-keyed caches agree with a fresh evaluation
        fresh = first_violation(tl)
        cached = [f.violation for f in reservoir_flaws(self.db) if f.violation.timeline == "rover"]
        if fresh is None:
            assert cached == []
        else:
            assert len(cached) == 1 and cached[0].describe() == fresh.describe()
        final = want[-1][5] if want else LEVEL0
        assert math.isclose(spent_share(self.db, tl), (HI - final) / (HI - LO), abs_tol=1e-9)

    @invariant()
    def as_tight_as_a_rebuild(self):
        """The STN is no tighter than the current sequences require: the same tokens,
        windows and facts, inserted afresh lane by lane in order, give the same bounds.

        With only stated tokens on the state variable, the constraints insert
        leaves behind when a token goes between two others are implied by the
        triangle inequality.  A stateless token on the state variable can leave a
        stale transition behind (see test_stale_transition_before_stateless_run),
        so the check is skipped then.
        """
        db = self.db
        if any(t.state is None for t in db.timelines["rover"].lanes[0].tokens):
            event("rebuild check skipped (stateless token on rover)")
            return
        fresh = PlanDB(self.problem)
        facts = {f.name: f for f in self.problem.facts}
        for t in db.tokens:
            u = fresh.new_token(t.name, t.timeline, t.value, t.duration, t.state, fixed=t.fixed)
            if t.name in facts:
                fresh.stn.add_constraint(0, u.start, facts[t.name].start, facts[t.name].start)
            if t.name in self.windows:
                lo, hi = self.windows[t.name]
                fresh.stn.add_constraint(0, u.start, lo, INF)
                fresh.stn.add_constraint(0, u.end, -INF, hi)
        for tl in db.timelines.values():
            for li, lane in enumerate(tl.lanes):
                for i, t in enumerate(lane.tokens):
                    fresh.insert(fresh.tokens[t.id], li, i)
        assert fresh.stn.num_timepoints == db.stn.num_timepoints
        for tp in range(db.stn.num_timepoints):
            assert (db.stn.earliest(tp), db.stn.latest(tp)) == (
                fresh.stn.earliest(tp),
                fresh.stn.latest(tp),
            ), f"{db.stn.name(tp)} is tighter than its sequence requires"

    @invariant()
    def stamps_name_contents(self):
        for name, tl in self.db.timelines.items():
            content = tuple(tuple(t.name for t in lane.tokens) for lane in tl.lanes)
            key = (name, tl.stamp)
            assert self.stamp_content.setdefault(key, content) == content, (
                f"stamp {tl.stamp} of {name} stands for {self.stamp_content[key]} and {content}"
            )


PlanDBMachine.TestCase.settings = settings(
    max_examples=100,
    stateful_step_count=30,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
TestPlanDBStateful = PlanDBMachine.TestCase


# ------------------------------------------------------- engine bugs (pinned)
def _travel_10(a, b):
    return 10


def _sv_problem() -> Problem:
    p = Problem((0, 100))
    p.state_variable("sv", initial_state="A", transitions=Transitions(_travel_10))
    return p


@pytest.mark.xfail(
    strict=True,
    reason="known limit of the PlanDB layer: insert leaves the old "
    "transition (initial A -> C) in the gap before y when a token in state C goes "
    "in front of the stateless token n; Problem therefore refuses stateless "
    "tokens on state variables with transitions (test below)",
)
def test_stale_transition_before_stateless_run():
    db = PlanDB(_sv_problem())
    n = db.new_token("n", "sv", Value.of("wait"), (5, 5), None)
    db.insert(n, 0, 0)
    y = db.new_token("y", "sv", Value.of("look"), (5, 5), "C")
    db.insert(y, 0, 1)  # n.end + 10 <= y.start: the rover still has to go A -> C
    t = db.new_token("t", "sv", Value.of("go"), (5, 5), "C")
    db.insert(t, 0, 0)  # now the rover is at C before n: t [10, 15], n [15, 20], y [20, 25]
    assert [x.name for x in db.timelines["sv"].lanes[0].tokens] == ["t", "n", "y"]
    assert db.earliest(t.start) == 10 and db.earliest(n.end) == 20
    assert db.earliest(y.start) == 20  # got 30: n.end + 10 <= y.start is still posted


def _goal(name, state, dur, window):
    return Goal(name, (Option("sv", Value.of(name), (dur, dur), state=state, window=window),))


def test_problem_refuses_stateless_tokens_where_transitions_are():
    """The stale transition above cannot reach the search: a Problem refuses a
    stateless option on a state variable with transitions (and a stateless fact)."""
    from timelines import ModelError

    p = _sv_problem()
    with pytest.raises(ModelError, match="has transitions, so its tokens need a state"):
        p.goal(_goal("n", None, 5, (20, 25)))
    with pytest.raises(ModelError, match="has transitions, so its tokens need a state"):
        p.fact("stateless", "sv", Value.of("wait"), 0, 1)


def test_undo_to_a_dead_mark_changes_nothing():
    p = Problem((0, 100))
    p.resource("m")
    db = PlanDB(p)
    m1 = db.mark()
    a = db.new_token("a", "m", Value.of("x"), (5, 5), None)
    db.insert(a, 0, 0)
    m2 = db.mark()
    db.undo(m1)  # m2 dies
    for i, name in enumerate("bc"):
        db.insert(db.new_token(name, "m", Value.of("x"), (5, 5), None), 0, i)
    before = snapshot(db)
    with pytest.raises(ValueError):
        db.undo(m2)
    # got: token c gone from db.tokens and from the lane, its two timepoints kept in the STN
    assert_same(snapshot(db), before)
