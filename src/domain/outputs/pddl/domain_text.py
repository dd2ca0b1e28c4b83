"""The text of ``domain.pddl``, in either encoding (see the package docstring).

Every condition a timed literal or another action can make true is an invariant
(``over all``), which PDDL 2.1 checks on the open interval: an activity may start at
the very instant its window opens, end when it closes, and follow the previous one of
its robot without a gap.  Unary resources (a robot, a resident's attention, a station,
a games room) are load counters at most 1 throughout, so that handing one over at an
instant is two commuting updates rather than a mutex; batteries are charged at the
start of each activity (a read-free update) and checked by an invariant.  The easy
encoding keeps the invariants but uses the classic idle propositions for exclusivity
(LPG-td cannot plan with the counters), so there one resource's activities are an
epsilon apart.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

from .day import Day
from .text import header

DOMAIN_NAME = "retirement-home"

#: The easy encoding's idle propositions in place of the load counters.
FLAGS = {
    "robot-load": "robot-idle",
    "user-load": "user-idle",
    "station-load": "station-free",
    "room-load": "room-free",
}


@dataclass
class _Action:
    """A durative action being written: conditions and effects as PDDL text."""

    name: str
    parameters: str
    duration: str
    conditions: list[str] = field(default_factory=list)
    effects: list[str] = field(default_factory=list)

    def hold(self, fluent: str, arg: str, *, flag: bool = False) -> _Action:
        """Exclusive use of a unary resource throughout: its load counter stays <= 1 (an
        activity may follow another at the same instant), or with ``flag`` the classic
        idle proposition (off-the-shelf planners reason better with it; PDDL 2.1 then
        wants the next activity an epsilon later)."""
        if flag:
            name = FLAGS[fluent]
            self.conditions.append(f"(at start ({name} {arg}))")
            self.effects.append(f"(at start (not ({name} {arg})))")
            self.effects.append(f"(at end ({name} {arg}))")
            return self
        self.conditions.append(f"(over all (<= ({fluent} {arg}) 1))")
        self.effects.append(f"(at start (increase ({fluent} {arg}) 1))")
        self.effects.append(f"(at end (decrease ({fluent} {arg}) 1))")
        return self

    def spend(self, robot: str, cost: str, location: str) -> _Action:
        """Pay ``cost`` at the start; keep enough to reach a charger from ``location``."""
        self.effects.append(f"(at start (decrease (battery {robot}) {cost}))")
        self.conditions.append(
            f"(over all (>= (battery {robot}) (+ (battery-min {robot}) "
            f"(reserve {robot} {location}))))"
        )
        return self

    def text(self) -> str:
        conds = "\n      ".join([*self.conditions, "(over all (in-horizon))"])
        effs = "\n      ".join(self.effects)
        return (
            f"  (:durative-action {self.name}\n"
            f"    :parameters ({self.parameters})\n"
            f"    :duration {self.duration}\n"
            f"    :condition (and\n      {conds})\n"
            f"    :effect (and\n      {effs}))\n"
        )


_PREDICATES = """\
    (robot-at ?r - robot ?l - location)
    (docked ?r - robot)                 ; at a location with a charging station
    (linked ?from ?to - location)       ; static: a corridor path exists (from /= to)
    (charger-at ?l - location)          ; static: a charging station is here
    (plain-location ?l - location)      ; static: no charging station here
    (station-at ?st - station ?l - location) ; static
    (user-room ?u - user ?l - location) ; static: the user's own room
    (user-at ?u - user ?l - location)   ; timed: where the user is (none: off this floor)
    (user-available ?u - user)          ; timed: may be interacted with
    (user-free ?u - user)               ; timed: no non-interruptible entry now
    (session-user ?s - session ?u - user) ; static
    (session-window ?s - session)       ; timed: one of the session's windows is open
    (session-pending ?s - session)      ; not yet started
    (served ?s - session)
    (interested ?u - user ?g - game)    ; static
    (game-at ?g - game ?l - location)   ; static
    (game-window ?g - game)             ; timed: one of the game's windows is open
    (game-pending ?g - game)            ; not yet started
    (game-done ?g - game)
    (unreminded ?u - user ?g - game)    ; may still be reminded (once)
    (reminded ?u - user ?g - game)
    (room-open ?l - location)           ; timed: the room is not closed
    (in-horizon)                        ; timed: the day is not over
"""

_FAITHFUL_PREDICATES = """\
    (game-running ?g - game)
    (unplayed ?u - user ?g - game)      ; may still attend (once)
"""

_LEAD_PREDICATES = """\
    (leading ?u - user ?g - game)       ; inside the user's reminder-lead window
    (lead-unused ?u - user ?g - game)
    (settled ?u - user ?g - game)       ; lead-min has passed since the reminder
    (unsettled ?u - user ?g - game)
"""

_FAITHFUL_FUNCTIONS = """\
    (battery ?r - robot) (battery-min ?r - robot) (battery-max ?r - robot)
    (speed ?r - robot) (recharge-rate ?r - robot)
    (rate-move ?r - robot) (rate-telepresence ?r - robot)
    (rate-remind ?r - robot) (rate-bingo ?r - robot)
    (reserve ?r - robot ?l - location)  ; static: charge to reach the nearest charger
    (distance ?from ?to - location)     ; static: shortest corridor path, metres
    (session-duration ?s - session)
    (game-duration ?g - game) (reminder-duration ?g - game)
    (min-players ?g - game) (max-players ?g - game)
    (players ?g - game)                 ; users attending now
    (open-reminders ?g - game)          ; reminded users who have not attended yet
"""

_EASY_FUNCTIONS = """\
    (battery ?r - robot) (battery-min ?r - robot) (battery-max ?r - robot)
    (reserve ?r - robot ?l - location)  ; static: charge to reach the nearest charger
    (move-time ?r - robot ?from ?to - location) (move-cost ?r - robot ?from ?to - location)
    (session-duration ?s - session) (session-cost ?r - robot ?s - session)
    (game-duration ?g - game) (game-cost ?r - robot ?g - game)
    (reminder-duration ?g - game) (remind-cost ?r - robot ?g - game)
    (chunk-time) (chunk-gain ?r - robot) ; one recharge: its length and what it adds
"""

_LOAD_FUNCTIONS = """\
    (robot-load ?r - robot) (user-load ?u - user)   ; activities in progress (<= 1)
    (station-load ?st - station) (room-load ?l - location)
"""

_DAY_FUNCTION = (
    "    (day-length))                       ; from the start to the end of the horizon\n"
)

_FLAG_PREDICATES = """\
    (robot-idle ?r - robot) (user-idle ?u - user)    ; not in an activity now
    (station-free ?st - station) (room-free ?l - location)
"""

_LEAD_FUNCTIONS = "    (lead-min ?g - game) (lead-max ?g - game)\n"


def _vocabulary(day: Day) -> dict[str, str]:
    """The expressions that differ between the encodings (durations, costs)."""
    if day.integer:
        return {
            "move-time": "(move-time ?r ?from ?to)",
            "move-cost": "(move-cost ?r ?from ?to)",
            "session-cost": "(session-cost ?r ?s)",
            "remind-cost": "(remind-cost ?r ?g)",
            "game-cost": "(game-cost ?r ?g)",
        }
    minutes = "(/ (distance ?from ?to) (speed ?r))"
    return {
        "move-time": minutes,
        "move-cost": f"(* {minutes} (rate-move ?r))",
        "session-cost": "(* (session-duration ?s) (rate-telepresence ?r))",
        "remind-cost": "(* (reminder-duration ?g) (rate-remind ?r))",
        "game-cost": "(* (game-duration ?g) (rate-bingo ?r))",
    }


def _move(day: Day, name: str, kind: str, dock: str) -> str:
    words = _vocabulary(day)
    a = _Action(name, "?r - robot ?from ?to - location", f"(= ?duration {words['move-time']})")
    a.conditions += [
        "(at start (linked ?from ?to))",
        f"(at start ({kind} ?to))",
        "(over all (robot-at ?r ?from))",
    ]
    a.hold("robot-load", "?r", flag=day.integer).spend("?r", words["move-cost"], "?to")
    a.effects += ["(at end (not (robot-at ?r ?from)))", "(at end (robot-at ?r ?to))", dock]
    return a.text()


def _telepresence(day: Day) -> str:
    a = _Action(
        "telepresence",
        "?r - robot ?s - session ?u - user ?l - location",
        "(= ?duration (session-duration ?s))",
    )
    a.conditions += [
        "(at start (session-user ?s ?u))",
        "(at start (user-room ?u ?l))",
        "(at start (session-pending ?s))",
        "(over all (robot-at ?r ?l))",
        "(over all (user-at ?u ?l))",
        "(over all (user-available ?u))",
        "(over all (session-window ?s))",
    ]
    a.hold("robot-load", "?r", flag=day.integer).hold("user-load", "?u", flag=day.integer)
    a.spend("?r", _vocabulary(day)["session-cost"], "?l")
    a.effects += ["(at start (not (session-pending ?s)))", "(at end (served ?s))"]
    return a.text()


def _remind(day: Day) -> str:
    a = _Action(
        "remind",
        "?r - robot ?u - user ?g - game ?l - location",
        "(= ?duration (reminder-duration ?g))",
    )
    a.conditions += [
        "(at start (unreminded ?u ?g))",
        "(over all (robot-at ?r ?l))",
        "(over all (user-at ?u ?l))",
        "(over all (user-available ?u))",
        "(over all (game-pending ?g))",
    ]
    if day.leads:
        a.conditions.append("(over all (leading ?u ?g))")
    a.hold("robot-load", "?r", flag=day.integer).hold("user-load", "?u", flag=day.integer)
    a.spend("?r", _vocabulary(day)["remind-cost"], "?l")
    a.effects += ["(at start (not (unreminded ?u ?g)))", "(at end (reminded ?u ?g))"]
    if not day.integer:
        a.effects.append("(at end (increase (open-reminders ?g) 1))")
    return a.text()


def _attend(day: Day) -> str:
    a = _Action("attend", "?u - user ?g - game", "(= ?duration (game-duration ?g))")
    a.conditions += [
        "(at start (interested ?u ?g))",
        "(at start (unplayed ?u ?g))",
        "(over all (game-running ?g))",
        "(over all (reminded ?u ?g))",
        "(over all (user-free ?u))",
    ]
    if day.leads:
        a.conditions += ["(over all (leading ?u ?g))", "(over all (settled ?u ?g))"]
    a.hold("user-load", "?u")
    a.effects += [
        "(at start (not (unplayed ?u ?g)))",
        "(at start (increase (players ?g) 1))",
        "(at end (decrease (players ?g) 1))",
        "(at start (decrease (open-reminders ?g) 1))",
    ]
    return a.text()


def _bingo(day: Day) -> str:
    a = _Action("bingo", "?r - robot ?g - game ?l - location", "(= ?duration (game-duration ?g))")
    a.conditions += [
        "(at start (game-at ?g ?l))",
        "(at start (game-pending ?g))",
        "(over all (robot-at ?r ?l))",
        "(over all (room-open ?l))",
        "(over all (game-window ?g))",
        "(over all (>= (players ?g) (min-players ?g)))",
        "(over all (<= (players ?g) (max-players ?g)))",
    ]
    a.hold("robot-load", "?r").hold("room-load", "?l")
    a.spend("?r", _vocabulary(day)["game-cost"], "?l")
    a.effects += [
        "(at start (not (game-pending ?g)))",
        "(at start (game-running ?g))",
        "(at end (not (game-running ?g)))",
        "(at end (game-done ?g))",
    ]
    return a.text()


def play_action(game_name: str) -> str:
    """The easy encoding's action playing one game (its players are fixed)."""
    return f"play-{game_name}"


def _play(day: Day, game_id: str) -> str:
    """Easy: one action per game, its room and fixed players written in as constants."""
    n = day.names
    game = day.scenario.game(game_id)
    g, loc = n("game", game.id), n("location", game.location)
    a = _Action(play_action(g), "?r - robot", f"(= ?duration (game-duration {g}))")
    a.conditions += [
        f"(at start (game-pending {g}))",
        f"(over all (robot-at ?r {loc}))",
        f"(over all (room-open {loc}))",
        f"(over all (game-window {g}))",
    ]
    a.hold("robot-load", "?r", flag=day.integer).hold("room-load", loc, flag=day.integer)
    for uid in day.players[game.id]:
        u = n("user", uid)
        a.conditions += [f"(over all (reminded {u} {g}))", f"(over all (user-free {u}))"]
        if game.id in day.leads:
            a.conditions += [f"(over all (leading {u} {g}))", f"(over all (settled {u} {g}))"]
        a.hold("user-load", u, flag=day.integer)
    a.spend("?r", f"(game-cost ?r {g})", loc)
    a.effects += [f"(at start (not (game-pending {g})))", f"(at end (game-done {g}))"]
    return a.text()


def _recharge(day: Day) -> str:
    params = "?r - robot ?st - station ?l - location"
    if day.integer:
        a = _Action("recharge", params, "(= ?duration (chunk-time))")
        a.conditions += [
            "(at start (station-at ?st ?l))",
            "(at start (<= (+ (battery ?r) (chunk-gain ?r)) (battery-max ?r)))",
            "(over all (robot-at ?r ?l))",
        ]
        a.effects.append("(at start (increase (battery ?r) (chunk-gain ?r)))")
    else:
        a = _Action("recharge", params, "(and (>= ?duration 0) (<= ?duration (day-length)))")
        a.conditions += [
            "(at start (station-at ?st ?l))",
            "(over all (robot-at ?r ?l))",
            "(over all (<= (battery ?r) (battery-max ?r)))",
        ]
        a.effects.append("(increase (battery ?r) (* #t (recharge-rate ?r)))")
    return (
        a.hold("robot-load", "?r", flag=day.integer)
        .hold("station-load", "?st", flag=day.integer)
        .text()
    )


def _wait_docked() -> str:
    """Faithful: staying on a station without charging (after the battery is full)."""
    a = _Action(
        "wait-docked",
        "?r - robot ?st - station ?l - location",
        "(and (>= ?duration 0) (<= ?duration (day-length)))",
    )
    a.conditions += ["(at start (station-at ?st ?l))", "(over all (robot-at ?r ?l))"]
    return a.hold("robot-load", "?r").hold("station-load", "?st").text()


def _lead_actions() -> list[str]:
    """``reminder-lead`` spans the reminder and the game, so the game starts at most
    ``lead-max`` after the reminder ends; ``reminder-gap`` follows the reminder, so the
    game starts at least ``lead-min`` after it."""
    lead = _Action(
        "reminder-lead",
        "?u - user ?g - game",
        "(and (>= ?duration (+ (reminder-duration ?g) (game-duration ?g)))\n"
        "                   (<= ?duration (+ (reminder-duration ?g) "
        "(+ (lead-max ?g) (game-duration ?g)))))",
    )
    lead.conditions.append("(at start (lead-unused ?u ?g))")
    lead.effects += [
        "(at start (not (lead-unused ?u ?g)))",
        "(at start (leading ?u ?g))",
        "(at end (not (leading ?u ?g)))",
    ]
    gap = _Action("reminder-gap", "?u - user ?g - game", "(= ?duration (lead-min ?g))")
    gap.conditions += ["(at start (unsettled ?u ?g))", "(over all (reminded ?u ?g))"]
    gap.effects += ["(at start (not (unsettled ?u ?g)))", "(at end (settled ?u ?g))"]
    return [lead.text(), gap.text()]


def _requirements(day: Day) -> str:
    reqs = [":typing", ":durative-actions", ":fluents", ":timed-initial-literals"]
    if not day.integer or day.leads:
        reqs.append(":duration-inequalities")
    if not day.integer:
        reqs.append(":continuous-effects")
    return " ".join(reqs)


def _constants(day: Day) -> str:
    """Easy: the games, their rooms and their players are named in the domain."""
    if not day.integer:
        return ""
    n = day.names
    games = [n("game", g.id) for g in day.scenario.bingo]
    rooms = list(dict.fromkeys(n("location", g.location) for g in day.scenario.bingo))
    users = list(dict.fromkeys(n("user", u) for ps in day.players.values() for u in ps))
    groups = [(games, "game"), (rooms, "location"), (users, "user")]
    items = [" ".join(names) + f" - {kind}" for names, kind in groups if names]
    return f"  (:constants {' '.join(items)})\n" if items else ""


def constant_names(day: Day) -> set[str]:
    """The objects the easy domain declares as constants (the problem must not repeat them)."""
    if not day.integer:
        return set()
    n = day.names
    names = {n("game", g.id) for g in day.scenario.bingo}
    names |= {n("location", g.location) for g in day.scenario.bingo}
    return names | {n("user", u) for ps in day.players.values() for u in ps}


def _actions(day: Day) -> list[str]:
    """The actions the day needs: those of sessions only when it has sessions and
    those of games only when it has games (a planner may trip over an action whose
    parameters no object fits, and there is nothing it could do)."""
    actions = [
        _move(day, "move", "plain-location", "(at end (not (docked ?r)))"),
        _move(day, "move-to-charger", "charger-at", "(at end (docked ?r))"),
    ]
    if day.scenario.telepresence:
        actions.append(_telepresence(day))
    games = bool(day.scenario.bingo)
    if games:
        actions.append(_remind(day))
    if day.integer:
        actions += [_play(day, g.id) for g in day.scenario.bingo if day.players.get(g.id)]
        actions.append(_recharge(day))
    else:
        actions += [_attend(day), _bingo(day)] if games else []
        actions += [_recharge(day), _wait_docked()]
    if day.leads:
        actions += _lead_actions()
    return actions


def _unused_left_out(day: Day, block: str) -> str:
    """``block`` (declarations, one concern a line) without the lines over games when
    the day has none, and over sessions when it has none: like the actions that
    would use them, they could never be grounded, and some planners fail on such
    a declaration instead of ignoring it."""
    unused = [
        kind
        for kind, there in (("game", day.scenario.bingo), ("session", day.scenario.telepresence))
        if not there
    ]
    if not unused:
        return block
    pattern = re.compile(rf"\?\w+ - (?:{'|'.join(unused)})\b")
    return "".join(line for line in block.splitlines(keepends=True) if not pattern.search(line))


def pddl_domain_text(day: Day) -> str:
    """The text of ``domain.pddl``."""
    predicates = _PREDICATES + (_FLAG_PREDICATES if day.integer else _FAITHFUL_PREDICATES)
    predicates += _LEAD_PREDICATES if day.leads else ""
    functions = _EASY_FUNCTIONS if day.integer else _FAITHFUL_FUNCTIONS
    functions += (_LEAD_FUNCTIONS if day.leads else "") + ("" if day.integer else _LOAD_FUNCTIONS)
    functions += _DAY_FUNCTION
    predicates, functions = _unused_left_out(day, predicates), _unused_left_out(day, functions)
    head = (
        f"(define (domain {DOMAIN_NAME})\n"
        f"  (:requirements {_requirements(day)})\n"
        "  (:types robot location user station session game - object)\n"
        f"{_constants(day)}"
        f"  (:predicates\n{predicates}  )\n"
        f"  (:functions\n{functions}"
    )
    return header("domain.pddl", day) + head + "\n" + "\n".join(_actions(day)) + ")\n"
