"""Resolvers: the ways of fixing each kind of flaw, as a registry.

``RESOLVERS[flaw.kind](db, flaw)`` yields candidate resolvers; each has
``apply(db)`` (raising :class:`timelines.stn.Inconsistent` or ``ValueError`` when
it turns out not to fit — the search then undoes to its mark) and a ``score``
used by the resolver-ordering heuristics.

* goal -> :class:`Place` (option x lane x position), or :class:`Drop` for an
  optional goal (always last: a request is given up only when nothing fits).
* choice -> :class:`Take` the next candidate, or :class:`Stop` once enough.
* reservoir -> :class:`Produce`: insert a producer token in a gap before the
  shortfall, long enough to refill.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass

from .flaws import ChoiceFlaw, Flaw, GoalFlaw, ReservoirFlaw
from .plan import INF, OpenChoice, OpenGoal, PlanDB, Token, prev_state
from .problem import Option
from .reservoir import cached_steps, shortfall


@dataclass
class Place:
    """Put the open goal's token, as ``option``, at ``pos`` of ``lane``."""

    open: OpenGoal
    option: Option
    option_index: int
    lane: int
    pos: int
    est: float
    score: float
    load: float = 0.0  # how busy the lane is: tokens before pos, plus spent reservoir share
    kind: str = "place"

    def apply(self, db: PlanDB) -> None:
        goal, opt = self.open.goal, self.option
        tok = db.new_token(
            goal.name, opt.timeline, opt.value, opt.duration, opt.state, goal=goal.name, option=opt
        )
        if opt.window is not None:
            lo, hi = opt.window
            db.stn.add_constraint(db.stn.origin, tok.start, lo, INF)
            if hi != INF:
                db.stn.add_constraint(db.stn.origin, tok.end, -INF, hi)
        for rel in opt.relations:
            db.relate(tok, rel, self.open.master)
        pin = db.pins.get(goal.name)
        if pin is not None:
            db.stn.add_constraint(db.stn.origin, tok.start, pin, pin)
        db.insert(tok, self.lane, self.pos)
        finish_goal(db, self.open, tok)
        db.set_decision(
            goal.name, (self.option_index, opt.timeline, self.lane, db.stn.earliest(tok.start))
        )

    def describe(self) -> str:
        return f"place {self.open.goal.name} on {self.option.timeline} at position {self.pos}"


def finish_goal(db: PlanDB, open_goal: OpenGoal, tok: Token) -> None:
    """Take ``open_goal`` off the agenda and post what its option brings."""
    opt = tok.option
    assert opt is not None
    rest = tuple(g for g in db.open_goals if g is not open_goal)
    rest += tuple(OpenGoal(sub, tok, True) for sub in opt.subgoals)
    db.set_attr("open_goals", rest)
    if opt.choose is not None:
        ch = opt.choose
        db.set_attr(
            "choices", db.choices + (OpenChoice(ch.name, ch.candidates, ch.min, ch.max, tok),)
        )


@dataclass
class Drop:
    """Give up an optional goal, keeping why."""

    open: OpenGoal
    reason: str
    score: float = math.inf
    kind: str = "drop"

    def apply(self, db: PlanDB) -> None:
        db.set_attr("open_goals", tuple(g for g in db.open_goals if g is not self.open))
        db.set_attr("dropped", db.dropped + ((self.open.goal.name, self.reason),))

    def describe(self) -> str:
        return f"drop {self.open.goal.name}"


@dataclass
class Take:
    """Take candidate ``index`` of a choice (skipping those before it)."""

    choice: OpenChoice
    index: int
    score: float = 0.0
    kind: str = "take"

    def apply(self, db: PlanDB) -> None:
        ch = self.choice
        label, bundle = ch.candidates[self.index]
        new = OpenChoice(
            ch.name, ch.candidates, ch.lo, ch.hi, ch.master, self.index + 1, ch.taken + (label,)
        )
        keep = len(new.taken) < ch.hi and new.next_index < len(ch.candidates)
        others = tuple(c for c in db.choices if c is not ch)
        db.set_attr("choices", others + ((new,) if keep else ()))
        db.set_attr(
            "open_goals", db.open_goals + tuple(OpenGoal(g, ch.master, True) for g in bundle)
        )
        db.set_decision(f"{ch.name}#taken", new.taken)

    def describe(self) -> str:
        return f"take {self.choice.candidates[self.index][0]} for {self.choice.name}"


@dataclass
class Stop:
    """Close a choice that already has enough candidates."""

    choice: OpenChoice
    score: float = 1.0
    kind: str = "stop"

    def apply(self, db: PlanDB) -> None:
        db.set_attr("choices", tuple(c for c in db.choices if c is not self.choice))

    def describe(self) -> str:
        return f"stop choosing for {self.choice.name}"


@dataclass
class Produce:
    """Insert a producer token at ``pos`` of a reservoir's state variable."""

    timeline: str
    option: Option
    pos: int
    duration: int
    score: float
    serial: int = 0
    kind: str = "produce"

    def apply(self, db: PlanDB) -> None:
        opt = self.option
        name = f"{opt.value.name}@{self.timeline}#{len(db.tokens)}"
        tok = db.new_token(
            name,
            self.timeline,
            opt.value,
            (self.duration, self.duration),
            opt.state,
            goal=None,
            option=opt,
        )
        db.insert(tok, 0, self.pos)
        _check_useful(db, db.timelines[self.timeline], tok)
        # each refill's subgoals get names of their own (a template serves many refills)
        subs = tuple(
            OpenGoal(dataclasses.replace(sub, name=f"{name}/{sub.name}"), tok, True)
            for sub in opt.subgoals
        )
        db.set_attr("open_goals", db.open_goals + subs)

    def describe(self) -> str:
        return f"insert {self.option.value} for {self.duration} on {self.timeline} at {self.pos}"


def _check_useful(db: PlanDB, tl, tok: Token) -> None:
    """Reject a producer that gains nothing or leaves a shortfall at or before
    itself (e.g. behind the very transition that runs short): stacking such
    refills would never converge. O(timeline length)."""
    all_steps = cached_steps(db, tl)
    k = next(i for i, st in enumerate(all_steps) if st.token is tok)
    if all_steps[k].after <= all_steps[k].before:
        raise ValueError(f"{tok.name} would gain nothing (the level is already at its maximum)")
    bad = shortfall(all_steps)
    if bad is not None and bad <= k:
        raise ValueError(f"{tok.name} comes too late to cover the shortfall before it")


Resolver = Place | Drop | Take | Stop | Produce


# ------------------------------------------------------------------ generators
def goal_resolvers(db: PlanDB, flaw: GoalFlaw) -> Iterator[Resolver]:
    """Every (option, lane, position) that survives a bounds pre-check, then Drop."""
    og = flaw.open
    reasons: list[str] = []
    found = False
    for oi, opt in enumerate(og.goal.options):
        for res in _placements(db, og, oi, opt, reasons):
            found = True
            yield res
    if og.goal.optional:
        why = "; ".join(dict.fromkeys(reasons)) if not found else "every placement failed later"
        yield Drop(og, why or "no option fits")


def _placements(
    db: PlanDB, og: OpenGoal, oi: int, opt: Option, reasons: list[str]
) -> Iterator[Place]:
    tl = db.timelines[opt.timeline]
    lo_w: float
    hi_w: float
    lo_w, hi_w = opt.window if opt.window is not None else (db.h0, db.h1)
    lo_w, hi_w = max(lo_w, db.h0), min(hi_w, db.h1)
    lo_m, hi_m = _master_bounds(db, og.master, opt)
    lo_w, hi_w = max(lo_w, lo_m), min(hi_w, hi_m)
    dmin = opt.duration[0]
    if lo_w + dmin > hi_w:
        reasons.append(f"{opt.timeline}: window too short")
        return
    spent = spent_share(db, tl)
    for li, lane in enumerate(tl.lanes):
        seq = lane.tokens
        fitted = False
        for pos in range(len(seq) + 1):
            prev = seq[pos - 1] if pos > 0 else None
            nxt = seq[pos] if pos < len(seq) else None
            est: float = lo_w
            lft: float = hi_w
            try:
                into = db.setup(tl, prev_state(seq, pos, tl), opt.state)
                est = max(est, (db.earliest(prev.end) if prev is not None else db.h0) + into)
                if nxt is not None:
                    out_state = opt.state if opt.state is not None else prev_state(seq, pos, tl)
                    lft = min(lft, db.latest(nxt.start) - db.setup(tl, out_state, nxt.state))
            except ValueError:
                continue
            if est + dmin <= lft:
                fitted = True
                yield Place(og, opt, oi, li, pos, est, est + dmin, pos + 10 * spent)
            elif nxt is not None and db.latest(nxt.start) < lo_w:
                continue
            elif prev is not None and db.earliest(prev.end) > hi_w:
                break
        if not fitted:
            reasons.append(
                f"{opt.timeline} has no free slot of {dmin} inside [{_t(lo_w)}, {_t(hi_w)}]"
            )


def spent_share(db: PlanDB, tl) -> float:
    """How much of a timeline's reservoir its plan has used, 0..1 (0 without one).

    The level at the end of the sequence (levels cached under the timeline's stamp).
    """
    res = tl.spec.reservoir
    if res is None or res.hi <= res.lo:
        return 0.0
    all_steps = cached_steps(db, tl)
    final = all_steps[-1].after if all_steps else res.initial
    return (res.hi - final) / (res.hi - res.lo)


def _t(x: float) -> str:
    return str(int(x)) if x not in (INF, -INF) else str(x)


def _master_bounds(db: PlanDB, master: Token | None, opt: Option) -> tuple[float, float]:
    """Cheap bounds that the relations to the master imply on the new token."""
    lo, hi = -INF, INF
    if master is None:
        return lo, hi
    for rel in opt.relations:
        if rel.target != "master":
            continue
        if rel.kind in ("equals", "during", "starts", "ends"):
            lo = max(lo, db.earliest(master.start))
            hi = min(hi, db.latest(master.end))
        elif rel.kind == "before":
            hi = min(hi, db.latest(master.start) - rel.lo)
        elif rel.kind == "after":
            lo = max(lo, db.earliest(master.end) + rel.lo)
    return lo, hi


def choice_resolvers(db: PlanDB, flaw: ChoiceFlaw) -> Iterator[Resolver]:
    """Take each remaining candidate in order; Stop once ``min`` are taken."""
    ch = flaw.choice
    for i in range(ch.next_index, len(ch.candidates) if len(ch.taken) < ch.hi else 0):
        # taking i skips the ones before it: enough must remain to reach min
        if len(ch.taken) + (len(ch.candidates) - i) < ch.lo:
            break
        yield Take(ch, i, float(i))
    if len(ch.taken) >= ch.lo:
        yield Stop(ch)


def reservoir_resolvers(db: PlanDB, flaw: ReservoirFlaw) -> Iterator[Resolver]:
    """Insert a producer in a gap at or before the shortfall, latest gap first
    (an earlier refill may be needed), never right next to another producer.

    Two lengths are offered, in this order: long enough to refill to the maximum
    from the level it starts at (after travelling to it), and just long enough
    to cover the deficit plus the detour.  O(gaps x producers x lane length).
    """
    v = flaw.violation
    tl = db.timelines[v.timeline]
    res = tl.spec.reservoir
    assert res is not None
    seq = tl.lanes[0].tokens
    producers = set(map(id, res.producers))
    for pos in range(v.step.index, -1, -1):
        if any(
            0 <= i < len(seq) and seq[i].option is not None and id(seq[i].option) in producers
            for i in (pos - 1, pos)
        ):
            continue  # next to a refill: that one should have lasted longer (no stacking)
        level = _level_before(v, pos)
        state = prev_state(seq, pos, tl)
        nxt = seq[pos].state if pos < len(seq) else None
        for opt in res.producers:
            rate = res.rate(opt.value)
            if rate <= 0:
                continue
            level_at = level + _move(res, state, opt.state)
            # the detour to the producer and back costs extra on top of the deficit
            detour = (
                _move(res, state, opt.state) + _move(res, opt.state, nxt) - _move(res, state, nxt)
            )
            need = (v.step.required - v.step.after) - detour
            full = max(math.ceil((res.hi - level_at) / rate), 1)
            enough = max(math.ceil(need / rate + 1e-9), 1)
            for dur in dict.fromkeys((full, min(enough, full))):
                yield Produce(v.timeline, opt, pos, dur, score=-pos)


def _move(res, a, b) -> float:
    """The reservoir change of a transition from ``a`` to ``b`` (0 if none)."""
    return res.transition_usage(a, b) if a is not None and b is not None and a != b else 0.0


def _level_before(v, pos: int) -> float:
    """The level at the gap before lane position ``pos`` (after the token at pos-1)."""
    level = None
    for st in v.steps:
        if st.index < pos:
            level = st.after
    return level if level is not None else v.steps[0].before


RESOLVERS: dict[str, Callable[[PlanDB, Flaw], Iterator[Resolver]]] = {
    "goal": goal_resolvers,  # type: ignore[dict-item]
    "choice": choice_resolvers,  # type: ignore[dict-item]
    "reservoir": reservoir_resolvers,  # type: ignore[dict-item]
}
