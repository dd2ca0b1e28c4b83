"""The retirement-home day as a timeline problem.

Timelines (times in integer seconds since midnight):

* ``robot:<id>`` — a state variable whose state is the robot's location; moves
  are its transitions (shortest corridor path / speed, rounded up); a battery
  reservoir rides on it (every activity consumes, recharges produce, and after
  every activity but a recharge the robot can still reach a charger).
* ``user:<id>`` — the resident's attention, a unary resource: their
  non-interruptible entries are facts on it, and every interaction (telepresence,
  reminder, game) puts a token on it, so no two overlap.
* ``station:<id>`` — a charging station, unary.
* ``room:<location>`` — a games room, unary, with its closures as facts.

Goals: one optional goal per request (a session; a game with a choice of
players, each bringing a "play" token and a reminder goal), and one required
"dock" goal per robot (be at a charger at the end of the day).  Where a resident
is, and when they may be disturbed, becomes the windows of the options: this is
how the schedule (the PDDL timed initial literals) enters the model.  The domain
only builds this problem and reads the plan back; the engine decides everything.

Built with a :class:`~domain.planning.state.DayState` (replanning during the
day), the problem is the day as of now: the scenario as of then
(:func:`~domain.planning.state.scenario_as_of`: horizon from now, robots where
they are, out robots left out), a robot's activity under way as its start fact
lasting until it is free, a charging station held (``stations_busy``, or an out
robot sitting at a charger) as a fact, a reminded player's bundle without its
reminder goal (the reminder counts), and a fixed game's reminded players taken
for sure when they can still play.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from timelines import Choose, Goal, Option, Problem, Relate, Reservoir, Transitions, Value

from ..scenario import Bingo, Robot, Scenario, Telepresence, User, Window, format_time
from ..scenario.availability import available_intervals, free_intervals
from .gcpause import no_gc_pause
from .names import (
    players_choice,
    robot_timeline,
    room_timeline,
    station_timeline,
    user_timeline,
)
from .state import DayState, out_robots, scenario_as_of, snap

INF = math.inf

#: Without a ``reminder_lead``, a reminder preferably ends at most this long
#: before its game, else at most the second (seconds; preferred relations, kept
#: when the plan allows: a reminder six hours early is of no use to a resident).
REMINDER_LEADS = (90 * 60, 3 * 60 * 60)


def up(minutes: float) -> int:
    """A time or a duration in minutes as integer seconds, rounded up: for a bound
    that must not come earlier than the scenario says (a window or horizon start, a
    busy end) and for a duration that must not come out shorter."""
    return math.ceil(minutes * 60 - 1e-7)


def down(minutes: float) -> int:
    """A time in minutes as integer seconds, rounded down: for a bound that must
    not come later (a window or horizon end, a busy start)."""
    return math.floor(minutes * 60 + 1e-7)


def window(a: float, b: float) -> tuple[int, int]:
    """An allowed interval in seconds, shrunk to whole seconds."""
    return up(a), down(b)


@dataclass
class DayModel:
    """The problem built from a scenario, with what reading the plan back needs."""

    scenario: Scenario
    problem: Problem
    unservable: dict[str, str] = field(default_factory=dict)
    charger_locations: tuple[str, ...] = ()
    state: DayState | None = None
    out: dict[str, str] = field(default_factory=dict)
    """Robots left out of the rest of the day (as of ``state``) and why."""
    fixed_players: dict[str, tuple[str, ...]] = field(default_factory=dict)
    """Game -> reminded players it takes for sure (not through the players' choice)."""


def _clip(a: tuple[float, float], w: Window, length: float) -> tuple[float, float] | None:
    s, e = max(a[0], w.start), min(a[1], w.end)
    return (s, e) if e - s >= length - 1e-9 else None


def windows_text(ws: tuple[Window, ...]) -> str:
    """Windows as ``HH:MM-HH:MM, ...``."""
    return ", ".join(f"{format_time(w.start)}-{format_time(w.end)}" for w in ws)


# ---------------------------------------------------------------- timelines
#: Per build: look-ups the robots that move alike share (key -> cached functions).
Shared = dict[tuple[Any, ...], Any]


def _shared(shared: Shared, key: tuple[Any, ...], make: Callable[[], Any]) -> Any:
    """``shared[key]``, made by ``make()`` the first time: robots of one build
    with the same speed (and rates) share one cache of travel times and costs,
    not one each (a fleet would otherwise fill a cache per robot with the
    same pairs of locations). O(1)."""
    fn = shared.get(key)
    if fn is None:
        fn = shared[key] = make()
    return fn


def _travel_times(s: Scenario, speed: float) -> Callable[[str, str], int | None]:
    """The travel time (s, rounded up) between two locations at ``speed``
    (m/min; ``None``: no way), cached."""

    @functools.cache
    def travel(a: str, b: str) -> int | None:
        d = s.travel_distance(a, b)
        return None if d == INF else up(d / speed)

    return travel


def _add_robot(
    p: Problem,
    s: Scenario,
    r: Robot,
    chargers: tuple[str, ...],
    busy_until: float | None = None,
    shared: Shared | None = None,
) -> None:
    """Robot ``r``'s state variable (moves as transitions, the battery riding on it),
    its start at the beginning of the day (lasting until ``busy_until`` when an
    activity is under way) and its goal of docking at the end.  ``shared``:
    the build's look-ups robots that move alike share (:func:`_shared`)."""
    name = robot_timeline(r.id)
    shared = {} if shared is None else shared
    travel = _shared(shared, ("travel", r.speed), lambda: _travel_times(s, r.speed))
    transitions = Transitions(travel, lambda a, b: Value.of("move", frm=a, to=b))
    battery = _battery(s, r, chargers, shared)
    p.state_variable(name, initial_state=r.location, transitions=transitions, reservoir=battery)
    h0, h1 = up(s.horizon.start), down(s.horizon.end)
    free = h0 if busy_until is None else min(h1, max(h0, up(snap(busy_until))))
    start = Value.of("start", location=r.location)
    p.fact(f"init:{r.id}", name, start, h0, free, state=r.location)
    docks = tuple(
        Option(name, Value.of("dock", location=c), (0, 0), state=c, window=(h1, h1))
        for c in chargers
    )
    p.goal(Goal(f"dock:{r.id}", docks))


def _move_costs(
    s: Scenario, speed: float, rates: Mapping[str, float], chargers: tuple[str, ...]
) -> tuple[Callable[[str, str], float], Callable[[str], float]]:
    """A move's battery cost between two locations, and the reserve a location
    needs to reach a charger, at ``speed`` and ``rates["move"]``; cached."""

    @functools.cache
    def move_cost(a: str, b: str) -> float:
        return -s.travel_distance(a, b) / speed * rates["move"]

    @functools.cache
    def reserve(loc: str) -> float:
        return min(s.travel_distance(loc, c) for c in chargers) / speed * rates["move"]

    return move_cost, reserve


def _battery(
    s: Scenario, r: Robot, chargers: tuple[str, ...], shared: Shared | None = None
) -> Reservoir:
    """Robot ``r``'s battery: every activity consumes at its rate, a move by its
    distance, a recharge produces; after each step the robot can reach a charger.
    The move costs are shared with the robots of the build alike (``shared``)."""
    rates = r.consumption

    def usage(value: Value, seconds: int) -> float:
        if value.name == "recharge":
            return r.recharge_rate * seconds / 60
        rate = rates.get(value.name)
        return -rate * seconds / 60 if rate else 0.0

    shared = {} if shared is None else shared
    key = ("move", r.speed, rates.get("move"), chargers)
    move_cost, reserve = _shared(shared, key, lambda: _move_costs(s, r.speed, rates, chargers))
    return Reservoir(
        r.battery,
        r.battery_min,
        r.battery_max,
        usage,
        move_cost,
        reserve,
        _recharges(s, r),
        rate=lambda v: r.recharge_rate / 60,
    )


def _recharges(s: Scenario, r: Robot) -> tuple[Option, ...]:
    """A recharge of robot ``r`` at each station, holding the station meanwhile."""
    return tuple(
        Option(
            robot_timeline(r.id),
            Value.of("recharge", station=st.id, location=st.location),
            (0, INF),
            state=st.location,
            subgoals=(
                Goal(
                    f"charge:{r.id}:{st.id}",
                    (
                        Option(
                            station_timeline(st.id),
                            Value.of("charging", robot=r.id),
                            (0, INF),
                            relations=(Relate("equals"),),
                        ),
                    ),
                ),
            ),
        )
        for st in s.stations
    )


def _add_user(p: Problem, s: Scenario, u: User) -> None:
    p.resource(user_timeline(u.id))
    for i, e in enumerate(u.schedule):
        if e.interruptible:
            continue
        start = max(down(e.start), up(s.horizon.start))
        end = min(up(e.end), down(s.horizon.end))
        if end > start:
            p.fact(
                f"busy:{u.id}:{i}",
                user_timeline(u.id),
                Value.of("busy", activity=e.activity, location=e.location),
                start,
                end,
            )


def _add_room(p: Problem, s: Scenario, loc: str) -> None:
    p.resource(room_timeline(loc))
    info = s.room_info(loc)
    if info is None:
        return
    for i, (w, reason) in enumerate(info.unavailable):
        start, end = max(down(w.start), up(s.horizon.start)), min(up(w.end), down(s.horizon.end))
        if end > start:
            p.fact(
                f"closed:{loc}:{i}",
                room_timeline(loc),
                Value.of("closed", reason=reason),
                start,
                end,
            )


# ---------------------------------------------------------------- goals
def _attention(name: str, uid: str, what: Value) -> Goal:
    """The resident's attention held for exactly the master token's interval."""
    return Goal(name, (Option(user_timeline(uid), what, (0, INF), relations=(Relate("equals"),)),))


def _telepresence_goal(s: Scenario, req: Telepresence, robots: tuple[str, ...]) -> Goal | str:
    u = s.user(req.user)
    length = req.duration
    wins = s.windows_or_horizon(req.windows)
    spans = [
        c
        for a in available_intervals(u, s.horizon)
        if a[2] == u.room
        for w in wins
        if (c := _clip(a[:2], w, length)) is not None
    ]
    if not spans:
        return (
            f"{u.id} is never in their room and free for {length:g} min inside {windows_text(wins)}"
        )
    value = Value.of("telepresence", session=req.id, user=u.id, location=u.room)
    attention = (_attention(f"{req.id}:attention", u.id, value),)
    options = tuple(
        Option(
            robots,
            value,
            (up(length), up(length)),
            state=u.room,
            window=window(a, b),
            subgoals=attention,
        )
        for a, b in spans
        if robots  # the fleet out: no option, the request is unservable (_add)
    )
    return Goal(req.id, options, optional=True)


def fleet(s: Scenario) -> tuple[str, ...]:
    """The robots' timelines as a pool: an activity any robot may do is one
    option (the engine picks the robot), so the model grows with the requests,
    not with requests x robots."""
    return tuple(robot_timeline(r.id) for r in s.robots)


def _play_options(s: Scenario, game: Bingo, uid: str) -> tuple[Option, ...]:
    """Where ``uid`` may play ``game``: the play token equals the game and lies in
    one of their intervals free of non-interruptible entries."""
    return tuple(
        Option(
            user_timeline(uid),
            Value.of("play", game=game.id),
            (0, INF),
            window=window(a, b),
            relations=(Relate("equals"),),
        )
        for a, b in free_intervals(s.user(uid), s.horizon)
        if b - a >= game.duration
    )


def _player_bundle(
    s: Scenario, game: Bingo, uid: str, robots: tuple[str, ...]
) -> tuple[Goal, ...] | None:
    """What taking ``uid`` as a player brings: a play token on the resident (the
    game's interval, free of non-interruptible entries) and a reminder goal (any
    robot, wherever the resident may be disturbed, ending before the game, inside
    its ``reminder_lead`` if it has one)."""
    u = s.user(uid)
    play = _play_options(s, game, uid)
    rd = up(game.reminder_duration)
    relations, prefer = (_reminder_relation(game),), _reminder_preference(game)
    remind = []
    for a, b, loc in available_intervals(u, s.horizon):
        if b - a < game.reminder_duration or not robots:
            continue
        value = Value.of("remind", user=uid, game=game.id, location=loc)
        attention = _attention(f"{game.id}:remind:{uid}:attention", uid, value)
        remind.append(
            Option(
                robots,
                value,
                (rd, rd),
                state=loc,
                window=window(a, b),
                relations=relations,
                subgoals=(attention,),
                prefer=prefer,
            )
        )
    if not play or not remind:
        return None
    return (Goal(f"{game.id}:play:{uid}", play), Goal(f"{game.id}:remind:{uid}", tuple(remind)))


def _reminder_relation(game: Bingo) -> Relate:
    """A reminder ends before its game; with a ``reminder_lead`` the gap
    ``game.start - reminder.end`` lies in ``[min, max]`` (shrunk to whole seconds)."""
    lead = game.reminder_lead
    if lead is None:
        return Relate("before")
    return Relate("before", lo=up(lead.min), hi=down(lead.max))


def _reminder_preference(game: Bingo) -> tuple[Relate, ...]:
    """Without a ``reminder_lead``: end within :data:`REMINDER_LEADS` of the game
    if the plan allows (the first, else the second); with one: nothing more."""
    if game.reminder_lead is not None:
        return ()
    return tuple(Relate("before", lo=0, hi=lead) for lead in REMINDER_LEADS)


def _free_in(u: User, s: Scenario, wins: tuple[Window, ...], length: float) -> float:
    return sum(
        max(0.0, min(b, w.end) - max(a, w.start))
        for a, b in free_intervals(u, s.horizon)
        for w in wins
        if b - a >= length
    )


@dataclass(frozen=True)
class _Told:
    """What the day as of now says of one game's players: who has been reminded,
    whether the game keeps its start (then the reminded players who can still
    play are taken for sure), and whom to try first (a previous plan's players)."""

    reminded: frozenset[str] = frozenset()
    fixed: bool = False
    prefer: tuple[str, ...] = ()


@dataclass
class _Players:
    sure: list[str] = field(default_factory=list)
    sure_goals: list[Goal] = field(default_factory=list)
    bundles: list[tuple[str, tuple[Goal, ...]]] = field(default_factory=list)


def _players(s: Scenario, game: Bingo, told: _Told, robots: tuple[str, ...]) -> _Players:
    """The players taken for sure and the candidates of the players' choice, in
    the order the choice tries them: preferred, reminded, then most free time."""
    wins = s.windows_or_horizon(game.windows)
    free = {uid: _free_in(s.user(uid), s, wins, game.duration) for uid in game.interested}
    rank = {uid: i for i, uid in enumerate(told.prefer)}
    order = sorted(
        game.interested,
        key=lambda x: (rank.get(x, len(rank)), x not in told.reminded, -free[x]),
    )
    out = _Players()
    for uid in order:
        if free[uid] <= 0:
            continue
        if uid not in told.reminded:
            b = _player_bundle(s, game, uid, robots)
            if b is not None:
                out.bundles.append((uid, b))
            continue
        play = Goal(f"{game.id}:play:{uid}", _play_options(s, game, uid))
        if not play.options:
            continue
        if not told.fixed:
            out.bundles.append((uid, (play,)))  # the reminder counts: no reminder goal
        elif free[uid] >= game.duration - 1e-9 and len(out.sure) < game.max_participants:
            out.sure.append(uid)
            out.sure_goals.append(play)
    return out


def _bingo_goal(
    s: Scenario, game: Bingo, robots: tuple[str, ...], told: _Told = _Told()
) -> tuple[Goal, tuple[str, ...]] | str:
    """The game's goal and the players it takes for sure, or why it cannot be served."""
    wins = s.windows_or_horizon(game.windows)
    players = _players(s, game, told, robots)
    sure, bundles = players.sure, players.bundles
    if len(sure) + len(bundles) < game.min_participants:
        return (
            f"only {len(sure) + len(bundles)} of the interested residents are free for "
            f"{game.duration:g} min inside {windows_text(wins)} "
            f"(at least {game.min_participants} needed)"
        )
    value = Value.of("bingo", game=game.id, location=game.location)
    most = game.max_participants - len(sure)
    choose = None
    if most > 0:
        least = max(0, game.min_participants - len(sure))
        choose = Choose(players_choice(game.id), tuple(bundles), least, most)
    room = Goal(
        f"{game.id}:room",
        (
            Option(
                room_timeline(game.location),
                Value.of("game", game=game.id),
                (0, INF),
                relations=(Relate("equals"),),
            ),
        ),
    )
    options = tuple(
        Option(
            robots,
            value,
            (up(game.duration), up(game.duration)),
            state=game.location,
            window=window(w.start, w.end),
            subgoals=(room, *players.sure_goals),
            choose=choose,
        )
        for w in wins
        if robots
    )
    return Goal(game.id, options, optional=True), tuple(sure)


def build(
    scenario: Scenario,
    state: DayState | None = None,
    *,
    players: Mapping[str, Sequence[str]] | None = None,
) -> DayModel:
    """The timeline problem for a scenario, or for the day as of ``state`` (see
    the module docstring).  ``players``: game -> players to try first (a previous
    plan's, so a repair keeps them).  O(requests x windows): an activity any
    robot may do is one option over the fleet (:func:`fleet`).  The
    cyclic garbage collector is paused meanwhile (:func:`no_gc_pause`).
    """
    with no_gc_pause():
        return _build(scenario, state, players)


def _build(
    scenario: Scenario, state: DayState | None, players: Mapping[str, Sequence[str]] | None
) -> DayModel:
    s = scenario if state is None else scenario_as_of(scenario, state)
    p = Problem(window(s.horizon.start, s.horizon.end))
    chargers = tuple(dict.fromkeys(st.location for st in s.stations))
    model = DayModel(s, p, charger_locations=chargers, state=state)
    for st in s.stations:
        p.resource(station_timeline(st.id))
    shared: Shared = {}
    for r in s.robots:
        now = None if state is None else state.robots[r.id]
        _add_robot(p, s, r, chargers, None if now is None else now.busy_until, shared)
    if state is not None:
        model.out = out_robots(_without_blocked(scenario, state), state)
        _add_stations_busy(p, scenario, s, state, model.out)
    for u in s.users:
        _add_user(p, s, u)
    for loc in dict.fromkeys(g.location for g in s.bingo):
        _add_room(p, s, loc)
    robots = fleet(s)
    for req in s.telepresence:
        _add(model, req.id, _telepresence_goal(s, req, robots))
    for game in s.bingo:
        told = _told(state, game.id, (players or {}).get(game.id, ()))
        got = _bingo_goal(s, game, robots, told)
        if not isinstance(got, str) and got[1]:
            model.fixed_players[game.id] = got[1]
        _add(model, game.id, got if isinstance(got, str) else got[0])
    return model


def _told(state: DayState | None, gid: str, prefer: Sequence[str]) -> _Told:
    if state is None:
        return _Told(prefer=tuple(prefer))
    reminded = frozenset(state.reminded.get(gid, {}))
    return _Told(reminded, gid in state.fixed_games, tuple(prefer))


def _without_blocked(s: Scenario, state: DayState) -> Scenario:
    for a, b in state.blocked:
        s = s.without_corridor(a, b)
    return s


def _add_stations_busy(
    p: Problem, scenario: Scenario, s: Scenario, state: DayState, out: Mapping[str, str]
) -> None:
    """Stations held now: ``state.stations_busy``, and for each out robot sitting at
    a charger with no station named for it, the first station there nobody holds,
    for the rest of the day.  Overlapping holds of one station are merged."""
    held: dict[str, list[list[float]]] = {}
    for sid, a, b, _what in state.stations_busy:
        held.setdefault(sid, []).append([a, b])
    holders = {what for *_x, what in state.stations_busy}
    for rid in out:
        loc = state.robots[rid].location
        free = [st.id for st in scenario.stations if st.location == loc and st.id not in held]
        if rid not in holders and free:
            held[free[0]] = [[s.horizon.start, s.horizon.end]]
    h0, h1 = up(s.horizon.start), down(s.horizon.end)
    for sid, spans in held.items():
        spans.sort()
        merged: list[list[float]] = []
        for a, b in spans:
            if merged and a <= merged[-1][1]:
                merged[-1][1] = max(merged[-1][1], b)
            else:
                merged.append([a, b])
        for i, (a, b) in enumerate(merged):
            start, end = max(down(snap(a)), h0), min(up(snap(b)), h1)
            if end > start:
                held_value = Value.of("held", station=sid)
                p.fact(f"held:{sid}:{i}", station_timeline(sid), held_value, start, end)


def _add(model: DayModel, rid: str, goal: Goal | str) -> None:
    """The request's goal into the problem, or why it cannot be served into
    ``unservable`` (also when no robot is left to serve it: the fleet is out)."""
    if isinstance(goal, str):
        model.unservable[rid] = goal
    elif not goal.options:
        model.unservable[rid] = "no robot is left in service to serve it"
    else:
        model.problem.goal(goal)
