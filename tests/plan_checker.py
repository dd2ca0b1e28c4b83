"""An independent checker for plans returned by :func:`timelines.solve`.

Written from the *semantics* of the public model (:mod:`timelines.problem`),
not from the engine: it only reads the :class:`~timelines.problem.Problem` and
the planned tokens of a :class:`~timelines.solution.Solution` (their names,
values, states and times) and recomputes everything else itself.

:func:`check_solution` returns a list of human-readable complaints; an empty
list means the plan is fine.  What is checked:

* every token lies in the horizon, has ``start <= end`` and
  ``earliest_start <= start <= latest_start`` (and ``end <= latest_end``);
* no more than ``capacity`` tokens of a timeline overlap at any time
  (positive-length overlap only: zero-duration tokens never overlap, and a
  token ending at ``t`` does not overlap one starting at ``t``);
* on a state variable with transitions, the state changes only through a
  transition token ``frm -> to`` lasting at least ``Transitions.duration(frm,
  to)``, ``frm`` is the current state (``initial_state`` for the first change),
  ``frm != to``, and a token needing a state finds the variable in it;
* facts are in the plan at their times, on their timeline, with their value;
* every goal that is not dropped has exactly one token named after it that
  matches one of its options (timeline, value, state, duration bounds, window),
  with its relations to facts, to its master and to other top-level goals
  holding (a relation to a dropped goal holds vacuously); the chosen option's
  subgoals are placed (and related to it) in turn; a choice has between
  ``min`` and ``max`` candidates whose goals are all placed (and none placed
  partially); only optional top-level goals may be dropped;
* tokens that are neither facts, goals nor transitions must be instances of a
  reservoir producer template of their timeline (window, relations, duration;
  their subgoals, named ``{refill name}/{subgoal name}``, are checked);
* reservoir levels recomputed along each state variable's tokens in time
  order (``initial``, then each transition's ``transition_usage``, each
  token's ``usage(value, end - start)``, gains capped at ``hi``) stay
  ``>= lo``, and ``>= lo + reserve(state)`` after every consuming step.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from typing import Any

from timelines.problem import Goal, Option, Problem, Relate, TimelineSpec

EPS = 1e-6


@dataclass(frozen=True)
class _Tok:
    """The facts of a planned token the checker reads (duck-typed on PlannedToken)."""

    name: str
    timeline: str
    value: Any
    state: Hashable | None
    start: float
    end: float
    earliest_start: float
    latest_start: float
    latest_end: float
    fixed: bool
    goal: str | None
    transition: bool
    frm: Hashable | None
    to: Hashable | None
    level_before: float | None
    level_after: float | None

    @staticmethod
    def of(t: Any) -> _Tok:
        return _Tok(
            t.name,
            t.timeline,
            t.value,
            t.state,
            t.start,
            t.end,
            t.earliest_start,
            t.latest_start,
            t.latest_end,
            t.fixed,
            t.goal,
            t.transition,
            t.frm,
            t.to,
            t.level_before,
            t.level_after,
        )

    def label(self) -> str:
        return f"{self.name!r} [{_n(self.start)}, {_n(self.end)}] on {self.timeline}"


def _n(x: float) -> str:
    """A time for messages: ints without a trailing .0."""
    return str(int(x)) if isinstance(x, (int, float)) and float(x).is_integer() else str(x)


def _time_key(t: _Tok) -> tuple[float, float, int]:
    """Order of a timeline's sequence: by start, then end; at a tie a transition
    comes before the token it leads to."""
    return (t.start, t.end, 0 if t.transition else 1)


# ---------------------------------------------------------------- relations
def relation_holds(kind: str, a: _Tok, b: _Tok, lo: float, hi: float) -> bool:
    """Whether ``a KIND b`` holds for the times of ``a`` and ``b``.

    ``before``: ``b.start - a.end`` in ``[lo, hi]``; ``after``: ``a.start -
    b.end`` in ``[lo, hi]``; ``meets``/``met_by``: the gap is 0; ``equals``:
    same start and end; ``during``: ``a`` inside ``b``; ``contains``: ``b``
    inside ``a``; ``starts``/``ends``: same start/end and ``a`` inside ``b``;
    ``overlaps``: ``a`` starts no later than ``b`` and ends inside ``b``.
    """
    if kind == "before":
        return lo <= b.start - a.end <= hi
    if kind == "after":
        return lo <= a.start - b.end <= hi
    if kind == "meets":
        return a.end == b.start
    if kind == "met_by":
        return b.end == a.start
    if kind == "equals":
        return a.start == b.start and a.end == b.end
    if kind == "during":
        return b.start <= a.start and a.end <= b.end
    if kind == "contains":
        return a.start <= b.start and b.end <= a.end
    if kind == "starts":
        return a.start == b.start and a.end <= b.end
    if kind == "ends":
        return a.end == b.end and b.start <= a.start
    if kind == "overlaps":
        return a.start <= b.start <= a.end <= b.end
    raise ValueError(f"unknown relation {kind!r}")


# ------------------------------------------------------------------ checker
class _Checker:
    """One check of one solution; collects complaints in ``errors``."""

    def __init__(self, problem: Problem, solution: Any):
        self.problem = problem
        self.errors: list[str] = []
        self.by_timeline: dict[str, list[_Tok]] = {}
        for name, toks in solution.timelines.items():
            self.by_timeline[name] = sorted((_Tok.of(t) for t in toks), key=_time_key)
        self.dropped: list[tuple[str, str]] = list(solution.dropped)
        # non-transition tokens by name; ids are indices into self.all
        self.all: list[_Tok] = [t for toks in self.by_timeline.values() for t in toks]
        self.by_name: dict[str, list[int]] = {}
        for i, t in enumerate(self.all):
            if not t.transition:
                self.by_name.setdefault(t.name, []).append(i)
        self.claimed: set[int] = set()
        self.facts: dict[str, int] = {}

    # ------------------------------------------------------------ top level
    def run(self) -> list[str]:
        self.check_timelines_known()
        self.check_times()
        for name, spec in self.problem.timelines.items():
            toks = self.by_timeline.get(name, [])
            self.check_capacity(spec, toks)
            if spec.transitions is not None:
                self.check_states(spec, toks)
            if spec.reservoir is not None:
                self.check_reservoir(spec, toks)
        self.check_facts()
        self.check_goals()
        self.check_producers()
        self.check_unexplained()
        return self.errors

    def err(self, msg: str) -> None:
        self.errors.append(msg)

    def check_timelines_known(self) -> None:
        for name, toks in self.by_timeline.items():
            if name not in self.problem.timelines:
                self.err(f"solution has timeline {name!r} that the problem does not define")
            for t in toks:
                if t.timeline != name:
                    self.err(f"token {t.label()} is listed under timeline {name!r}")

    def check_times(self) -> None:
        h0, h1 = self.problem.horizon
        for t in self.all:
            if not t.start <= t.end:
                self.err(f"token {t.label()} ends before it starts")
            if t.start < h0 or t.end > h1:
                self.err(f"token {t.label()} leaves the horizon [{h0}, {h1}]")
            if not t.earliest_start <= t.start <= t.latest_start:
                self.err(
                    f"token {t.label()}: start outside its dispatch window "
                    f"[{_n(t.earliest_start)}, {_n(t.latest_start)}]"
                )
            if t.end > t.latest_end:
                self.err(f"token {t.label()}: end after its latest end {_n(t.latest_end)}")

    # -------------------------------------------------------------- capacity
    def check_capacity(self, spec: TimelineSpec, toks: Sequence[_Tok]) -> None:
        """At most ``capacity`` tokens (transitions included) overlap at any time."""
        events: list[tuple[float, int, _Tok]] = []
        for t in toks:
            if t.end > t.start:
                events.append((t.start, 1, t))
                events.append((t.end, -1, t))
        # ends before starts at the same instant: touching tokens do not overlap
        events.sort(key=lambda e: (e[0], e[1]))
        active: list[_Tok] = []
        for time, kind, t in events:
            if kind < 0:
                active.remove(t)
                continue
            active.append(t)
            if len(active) > spec.capacity:
                who = ", ".join(a.label() for a in active)
                self.err(
                    f"timeline {spec.name!r} (capacity {spec.capacity}) holds "
                    f"{len(active)} tokens at time {_n(time)}: {who}"
                )

    # ---------------------------------------------------------------- states
    def check_states(self, spec: TimelineSpec, toks: Sequence[_Tok]) -> None:
        """States change only through transitions of sufficient duration."""
        trans = spec.transitions
        assert trans is not None
        state = spec.initial_state
        for t in toks:
            if t.transition:
                if t.frm == t.to:
                    self.err(f"transition {t.label()} does not change state ({t.frm!r})")
                if state is not None and t.frm != state:
                    self.err(
                        f"transition {t.label()} leaves state {t.frm!r} but "
                        f"{spec.name!r} is in state {state!r}"
                    )
                if t.state is not None and t.state != t.to:
                    self.err(
                        f"transition {t.label()} reports state {t.state!r} but goes to {t.to!r}"
                    )
                if t.value != trans.value(t.frm, t.to):
                    self.err(
                        f"transition {t.label()} has value {t.value}, Transitions.value "
                        f"gives {trans.value(t.frm, t.to)}"
                    )
                need = trans.duration(t.frm, t.to)
                if need is None:
                    self.err(f"transition {t.label()}: {t.frm!r} -> {t.to!r} is not allowed")
                elif t.end - t.start < need:
                    self.err(
                        f"transition {t.label()} lasts {_n(t.end - t.start)}, "
                        f"less than the {need} that {t.frm!r} -> {t.to!r} needs"
                    )
                state = t.to
            elif t.state is not None:
                if state is not None and t.state != state:
                    self.err(
                        f"token {t.label()} needs state {t.state!r} but {spec.name!r} "
                        f"is in state {state!r} (no transition before it)"
                    )
                state = t.state

    # ------------------------------------------------------------- reservoir
    def check_reservoir(self, spec: TimelineSpec, toks: Sequence[_Tok]) -> None:
        """Recompute the levels and compare with ``lo`` and the reserves."""
        res = spec.reservoir
        assert res is not None
        level = float(res.initial)
        state = spec.initial_state
        for t in toks:
            before = level
            if t.transition:
                delta = res.transition_usage(t.frm, t.to)
                state = t.to
            else:
                if t.state is not None:
                    state = t.state
                delta = res.usage(t.value, int(t.end - t.start))
            level = min(res.hi, level + delta) if delta > 0 else level + delta
            if level < res.lo - EPS:
                self.err(
                    f"reservoir of {spec.name!r}: level {level:g} after {t.label()} "
                    f"is below the minimum {res.lo:g}"
                )
            elif delta < 0:
                need = res.lo + res.reserve(state)
                if level < need - EPS:
                    self.err(
                        f"reservoir of {spec.name!r}: level {level:g} after {t.label()} "
                        f"is below {need:g} (minimum plus reserve of state {state!r})"
                    )
            if t.level_before is not None and abs(t.level_before - before) > EPS:
                self.err(
                    f"reservoir of {spec.name!r}: plan says level {t.level_before:g} "
                    f"before {t.label()}, recomputed {before:g}"
                )
            if t.level_after is not None and abs(t.level_after - level) > EPS:
                self.err(
                    f"reservoir of {spec.name!r}: plan says level {t.level_after:g} "
                    f"after {t.label()}, recomputed {level:g}"
                )

    # ----------------------------------------------------------------- facts
    def check_facts(self) -> None:
        for f in self.problem.facts:
            idx = [i for i in self.by_name.get(f.name, []) if self.all[i].timeline == f.timeline]
            if len(idx) != 1:
                self.err(f"fact {f.name!r}: expected one token on {f.timeline!r}, found {len(idx)}")
                continue
            t = self.all[idx[0]]
            self.facts[f.name] = idx[0]
            self.claimed.add(idx[0])
            if (t.start, t.end) != (f.start, f.end):
                self.err(
                    f"fact {f.name!r} is at [{_n(t.start)}, {_n(t.end)}], "
                    f"should be [{f.start}, {f.end}]"
                )
            if t.value != f.value:
                self.err(f"fact {f.name!r} has value {t.value}, should be {f.value}")
            if f.state is not None and t.state != f.state:
                self.err(f"fact {f.name!r} has state {t.state!r}, should be {f.state!r}")

    # ----------------------------------------------------------------- goals
    def check_goals(self) -> None:
        dropped = {}
        for name, reason in self.dropped:
            if name in dropped:
                self.err(f"goal {name!r} dropped twice")
            dropped[name] = reason
        top = {g.name: g for g in self.problem.goals}
        for name, reason in dropped.items():
            g = top.get(name)
            if g is None:
                self.err(f"dropped {name!r} is not a goal of the problem")
            elif not g.optional:
                self.err(f"required goal {name!r} was dropped ({reason})")
            if not reason:
                self.err(f"goal {name!r} dropped without a reason")
        for g in self.problem.goals:
            if g.name in dropped:
                continue  # a token of it, if any, is reported as unexplained
            errs, claims = self.match_goal(g, None)
            if errs:
                self.errors.extend(errs)
            self.claimed |= claims

    def match_goal(self, goal: Goal, master: _Tok | None) -> tuple[list[str], set[int]]:
        """Find the token of ``goal`` (unclaimed, matching an option).

        Returns the complaints of the best attempt and the tokens it claims
        (the goal's token and those of its subgoals).
        """
        cands = [i for i in self.by_name.get(goal.name, []) if i not in self.claimed]
        if not cands:
            return [f"goal {goal.name!r} has no token in the plan"], set()
        best: tuple[list[str], set[int]] | None = None
        good: set[int] | None = None
        for i in cands:
            tok = self.all[i]
            for opt in goal.options:
                errs, claims = self.match_option(goal, opt, tok, master, {i})
                if not errs:
                    # several options may fit the token: the reading that explains
                    # the most tokens (its subgoals too) is the one the plan means
                    if good is None or len(claims) > len(good):
                        good = claims
                elif best is None or len(errs) < len(best[0]):
                    best = (errs, claims)
        if good is not None:
            return [], good
        assert best is not None
        return best

    def match_option(
        self, goal: Goal, opt: Option, tok: _Tok, master: _Tok | None, claims: set[int]
    ) -> tuple[list[str], set[int]]:
        """Complaints if ``tok`` does not realise ``goal`` as ``opt``."""
        errs: list[str] = []
        label = f" {opt.label}" if opt.label else ""
        where = f"goal {goal.name!r} (option on {opt.timeline!r}{label})"
        if tok.timeline not in opt.timelines:
            return [f"{where}: token {tok.label()} is on another timeline"], claims
        if tok.value != opt.value:
            errs.append(f"{where}: token has value {tok.value}, option says {opt.value}")
        if opt.state is not None and tok.state != opt.state:
            errs.append(f"{where}: token has state {tok.state!r}, option needs {opt.state!r}")
        lo, hi = opt.duration
        d = tok.end - tok.start
        if not lo <= d <= hi:
            errs.append(f"{where}: duration {_n(d)} outside [{lo}, {_n(hi)}]")
        if opt.window is not None:
            wlo, whi = opt.window
            if tok.start < wlo or tok.end > whi:
                errs.append(f"{where}: token {tok.label()} outside window [{wlo}, {_n(whi)}]")
        for rel in opt.relations:
            errs.extend(self.check_relation(where, tok, rel, master))
        if errs:
            return errs, claims
        claims = set(claims)
        saved = self.claimed
        try:
            self.claimed = saved | claims
            for sub in opt.subgoals:
                e, c = self.match_goal(sub, tok)
                errs.extend(f"{where}: subgoal: {m}" for m in e)
                claims |= c
                self.claimed |= c
            if opt.choose is not None:
                e, c = self.check_choice(opt, tok)
                errs.extend(f"{where}: {m}" for m in e)
                claims |= c
        finally:
            self.claimed = saved
        return errs, claims

    def check_relation(self, where: str, tok: _Tok, rel: Relate, master: _Tok | None) -> list[str]:
        if rel.target == "master":
            if master is None:
                return [f"{where}: relation {rel.kind} to 'master' on a goal without master"]
            target = master
        elif rel.target in self.facts:
            target = self.all[self.facts[rel.target]]
        elif rel.target in {g.name for g in self.problem.goals}:
            if rel.target in dict(self.dropped):
                return []  # a relation to a dropped goal is vacuous
            toks = self.by_name.get(rel.target, [])
            if len(toks) != 1:
                return [f"{where}: relation target goal {rel.target!r} has {len(toks)} tokens"]
            target = self.all[toks[0]]
        else:
            return [
                (
                    f"{where}: relation target {rel.target!r} is neither a fact nor a goal "
                    "in the plan"
                )
            ]
        if relation_holds(rel.kind, tok, target, rel.lo, rel.hi):
            return []
        return [
            (
                f"{where}: {tok.label()} {rel.kind} {target.label()} (gap in "
                f"[{rel.lo}, {_n(rel.hi)}]) does not hold"
            )
        ]

    def check_choice(self, opt: Option, tok: _Tok) -> tuple[list[str], set[int]]:
        """Between ``min`` and ``max`` candidates have all their goals placed."""
        ch = opt.choose
        assert ch is not None
        errs: list[str] = []
        claims: set[int] = set()
        taken = 0
        saved = self.claimed
        try:
            for label, bundle in ch.candidates:
                got: list[str] = []
                missing: list[str] = []
                bundle_claims: set[int] = set()
                bundle_errs: list[str] = []
                for g in bundle:
                    e, c = self.match_goal(g, tok)
                    if c:  # a token was found (it may still fail to fit: e)
                        got.append(g.name)
                        bundle_claims |= c
                        bundle_errs.extend(e)
                        self.claimed = self.claimed | c
                    else:
                        missing.append(g.name)
                if got and missing:
                    errs.append(
                        f"choice {ch.name!r}: candidate {label!r} placed partially "
                        f"(has {got}, lacks {missing})"
                    )
                if got:
                    taken += 1
                    errs.extend(
                        f"choice {ch.name!r}, candidate {label!r}: {m}" for m in bundle_errs
                    )
                    claims |= bundle_claims
        finally:
            self.claimed = saved
        if not ch.min <= taken <= ch.max:
            errs.append(
                f"choice {ch.name!r}: {taken} candidates placed, need between {ch.min} and {ch.max}"
            )
        return errs, claims

    # ------------------------------------------------------------- producers
    def check_producers(self) -> None:
        """Unclaimed tokens on reservoir timelines may be instances of a producer
        template (same value and state); their subgoals must then hold."""
        for name, spec in self.problem.timelines.items():
            res = spec.reservoir
            if res is None or not res.producers:
                continue
            for i, t in enumerate(self.all):
                if t.timeline != name or t.transition or i in self.claimed:
                    continue
                best: list[str] | None = None
                for template in res.producers:
                    if template.value != t.value or (
                        template.state is not None and template.state != t.state
                    ):
                        continue
                    # each refill's subgoals are named "{refill name}/{subgoal name}"
                    opt = dataclasses.replace(
                        template,
                        subgoals=tuple(
                            dataclasses.replace(sub, name=f"{t.name}/{sub.name}")
                            for sub in template.subgoals
                        ),
                    )
                    errs, claims = self.match_option(Goal(t.name, (opt,)), opt, t, None, {i})
                    if not errs:
                        self.claimed |= claims
                        best = None
                        break
                    if best is None or len(errs) < len(best):
                        best = errs
                if best:
                    self.errors.extend(best)
                    self.claimed.add(i)

    def check_unexplained(self) -> None:
        for i, t in enumerate(self.all):
            if not t.transition and i not in self.claimed:
                self.err(
                    f"token {t.label()} is neither a fact, a goal, a transition nor a "
                    "producer (or it repeats a goal already placed)"
                )


def check_solution(problem: Problem, solution: Any) -> list[str]:
    """Every way ``solution`` breaks the semantics of ``problem`` (empty = fine)."""
    return _Checker(problem, solution).run()


def assert_valid(problem: Problem, solution: Any) -> None:
    """``assert`` that :func:`check_solution` finds nothing, listing what it found."""
    errors = check_solution(problem, solution)
    assert not errors, "plan checker found:\n  " + "\n  ".join(errors)


__all__ = ["assert_valid", "check_solution", "relation_holds"]
