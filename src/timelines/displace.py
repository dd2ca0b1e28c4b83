"""Which goals a dropped goal would displace (the improvement round's order).

An improvement round re-solves with the dropped goal decided first; the goals
it displaces are then the likeliest to be dropped in turn, so the round decides
them right after it (:class:`timelines.search.Knobs`, ``follow``): a round that
cannot gain then ends within a few nodes instead of most of a day's.  A goal
is *displaced* when the plan has one of its tokens, within the dropped goal's
span, on a timeline the dropped goal needs whichever way it is placed: an
option's only timeline, or the only timeline of one of its subgoals (a pool of
timelines is not needed for sure: another of its timelines may do).  Nothing
here knows any domain.
"""

from __future__ import annotations

from .problem import Goal, Problem, walk_goals
from .solution import Solution


def goal_owners(problem: Problem) -> dict[str, str]:
    """Each goal name of the problem's goal trees -> the top-level goal it is
    under (subgoals, choice candidates' bundles). O(goal tree)."""
    owners: dict[str, str] = {}
    for top in problem.goals:
        todo: list[Goal] = [top]
        while todo:
            g = todo.pop()
            if g.name in owners:
                continue
            owners[g.name] = top.name
            for opt in g.options:
                todo.extend(opt.subgoals)
                if opt.choose is not None:
                    todo.extend(sub for _, bundle in opt.choose.candidates for sub in bundle)
    return owners


def _single(goal: Goal) -> str | None:
    """The one timeline every option of ``goal`` is on, if there is one."""
    names = {tl for opt in goal.options for tl in opt.timelines}
    return next(iter(names)) if len(names) == 1 else None


def needed_timelines(goal: Goal) -> set[str]:
    """Timelines some placement of ``goal`` needs for sure: each option's
    timeline when it has one only, and its subgoals' one timeline (subgoals of
    subgoals too). O(options x subgoal tree)."""
    needed: set[str] = set()
    for g in walk_goals([goal], candidates=False):
        for opt in g.options:
            if len(opt.timelines) == 1:
                needed.add(opt.timelines[0])
            for sub in opt.subgoals:
                one = _single(sub)
                if one is not None:
                    needed.add(one)
    return needed


def displaced(problem: Problem, solution: Solution, name: str) -> frozenset[str]:
    """The top-level goals ``solution`` serves with a token, inside the span of
    goal ``name``'s option windows (the horizon for an option without one), on
    a timeline :func:`needed_timelines` names.  O(goal tree + tokens)."""
    goal = next((g for g in problem.goals if g.name == name), None)
    if goal is None:
        return frozenset()
    lo, hi = problem.horizon
    windows = [opt.window for opt in goal.options]
    if windows and all(w is not None for w in windows):
        lo = min(w[0] for w in windows if w is not None)
        hi = max(w[1] for w in windows if w is not None)
    owners = goal_owners(problem)
    out: set[str] = set()
    for tl in needed_timelines(goal):
        for tok in solution.timelines.get(tl, ()):
            if tok.goal is None or tok.transition or not (tok.start < hi and tok.end > lo):
                continue
            owner = owners.get(tok.goal)
            if owner is not None and owner != name:
                out.add(owner)
    return frozenset(out)
