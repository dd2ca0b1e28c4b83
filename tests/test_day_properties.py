"""Property tests of the day planner on tiny generated days.

Property 1: on random tiny days (1-2 robots, 2-3 residents with random entries,
1-2 telepresence sessions, sometimes a two-player Bingo game, a 08:00-12:00
horizon, small batteries sometimes), every plan ``plan_day`` returns passes the
independent validator and accounts for every request.

Property 2: on tiny days with one robot (large battery) and only telepresence
sessions, the number of sessions the planner serves equals the most an
independent brute force can serve.  The brute force enumerates every ordered
subset of the sessions; for a fixed order one robot is best served by starting
each session as early as possible (travel times are shortest corridor paths,
so they obey the triangle inequality, and waiting is allowed), and the order is
feasible if every session fits and the robot is back at a charger by the end of
the horizon.  Times are computed in integer seconds; the speed (12 m/min) and
whole-metre corridors make every travel time a whole number of seconds.
"""

from __future__ import annotations

import heapq
import itertools
from typing import Any

from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from domain.planning.planner import plan_day
from domain.scenario import parse_scenario
from domain.validate import validate

H0, H1 = 8 * 60, 12 * 60
GRID = 15  # minutes
SPEED = 12.0
ROOMS = ("room_1", "room_2", "room_3")
CONSUMPTION = {"move": 0.04, "telepresence": 0.1, "bingo": 0.1, "remind": 0.1}

SETTINGS = settings(
    max_examples=60, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)


def hhmm(minutes: int) -> str:
    return f"{minutes // 60:02d}:{minutes % 60:02d}"


# ---------------------------------------------------------------- strategies
grid_times = st.integers(0, (H1 - H0) // GRID).map(lambda k: H0 + k * GRID)


@st.composite
def floors(draw: st.DrawFn) -> tuple[list[str], list[dict[str, Any]]]:
    """Charging room and common room as hubs, a games room, three private rooms in a
    row (room_1 joined to the common room, sometimes room_3 to the charging room)."""
    length = st.integers(3, 40)
    edges = [
        ("charging_room", "common_room"),
        ("common_room", "games_room"),
        ("common_room", "room_1"),
        ("room_1", "room_2"),
        ("room_2", "room_3"),
    ]
    if draw(st.booleans()):
        edges.append(("room_3", "charging_room"))
    if draw(st.booleans()):
        edges.append(("games_room", "charging_room"))
    locations = ["charging_room", "common_room", "games_room", *ROOMS]
    return locations, [{"from": a, "to": b, "meters": draw(length)} for a, b in edges]


@st.composite
def schedules(draw: st.DrawFn, room: str) -> list[dict[str, Any]]:
    """0-2 non-overlapping entries on the grid inside the horizon."""
    n = draw(st.integers(0, 2))
    cuts = sorted(draw(st.lists(grid_times, min_size=2 * n, max_size=2 * n, unique=True)))
    entries = []
    for a, b in zip(cuts[::2], cuts[1::2]):
        location = draw(st.sampled_from([None, room, "common_room", "games_room"]))
        entries.append(
            {
                "start": hhmm(a),
                "end": hhmm(b),
                "activity": "appointment",
                "location": location,
                "interruptible": draw(st.booleans()),
            }
        )
    return entries


@st.composite
def windows(draw: st.DrawFn) -> list[dict[str, str]]:
    """No window (the whole horizon), or one or two grid windows."""
    out = []
    for _ in range(draw(st.integers(0, 2))):
        a, b = sorted(draw(st.lists(grid_times, min_size=2, max_size=2, unique=True)))
        out.append({"start": hhmm(a), "end": hhmm(b)})
    return out


def robot(rid: str, battery: float, battery_max: float) -> dict[str, Any]:
    return {
        "id": rid,
        "location": "charging_room",
        "battery": battery,
        "battery_min": 0,
        "battery_max": battery_max,
        "speed": SPEED,
        "recharge_rate": 0.5,
        "consumption": dict(CONSUMPTION),
    }


@st.composite
def tiny_days(
    draw: st.DrawFn, games: bool = True, one_robot: bool = False, big_battery: bool = False
) -> dict[str, Any]:
    locations, distances = draw(floors())
    n_users = draw(st.integers(2, 3))
    users = []
    for i in range(n_users):
        room = draw(st.sampled_from(ROOMS))
        users.append({"id": f"u{i + 1}", "room": room, "schedule": draw(schedules(room))})
    uids = [u["id"] for u in users]
    n_robots = 1 if one_robot else draw(st.integers(1, 2))
    robots = []
    for i in range(n_robots):
        if big_battery:
            robots.append(robot("AB"[i], 1000.0, 1000.0))
        else:
            robots.append(robot("AB"[i], float(draw(st.integers(2, 20))), 20.0))
    stations = [
        {"id": f"cs{i + 1}", "location": "charging_room"} for i in range(draw(st.integers(1, 2)))
    ]
    n_sessions = draw(st.integers(1, 3)) if one_robot else draw(st.integers(1, 2))
    sessions = [
        {
            "id": f"s{i + 1}",
            "user": draw(st.sampled_from(uids)),
            "duration": draw(st.sampled_from([10, 15, 30, 45])),
            "windows": draw(windows()),
        }
        for i in range(n_sessions)
    ]
    bingo = []
    if games and draw(st.booleans()):
        interested = draw(st.lists(st.sampled_from(uids), min_size=2, max_size=3, unique=True))
        bingo.append(
            {
                "id": "g1",
                "duration": draw(st.sampled_from([30, 45, 60])),
                "reminder_duration": 2,
                "interested": interested,
                "min_participants": 2,
                "max_participants": 2,
                "windows": draw(windows()),
            }
        )
    rooms = []
    if draw(st.booleans()):
        a = draw(grid_times.filter(lambda t: t < H1))
        rooms.append(
            {
                "id": "games_room",
                "unavailable": [
                    {"start": hhmm(a), "end": hhmm(min(H1, a + 60)), "reason": "cleaning"}
                ],
            }
        )
    return {
        "name": "tiny",
        "horizon": {"start": hhmm(H0), "end": hhmm(H1)},
        "locations": locations,
        "games_room": "games_room",
        "distances": distances,
        "charging_stations": stations,
        "robots": robots,
        "users": users,
        "rooms": rooms,
        "telepresence": sessions,
        "bingo": bingo,
    }


# ---------------------------------------------------------------- property 1
@SETTINGS
@given(tiny_days())
def test_every_plan_is_valid(data: dict[str, Any]) -> None:
    outcome = plan_day(parse_scenario(data), time_limit=10.0)
    plan = outcome.plan
    assert outcome.result.status.value == "solved", outcome.result.explanation
    assert validate(data, plan) == []
    served = {a["session"] for a in plan["activities"] if a["kind"] == "telepresence"}
    served |= {g["id"] for g in plan["games"]}
    listed = [u["request"] for u in plan["unscheduled"]]
    requests = [t["id"] for t in data["telepresence"]] + [g["id"] for g in data["bingo"]]
    assert sorted(served | set(listed)) == sorted(requests)
    assert not served & set(listed)
    assert len(listed) == len(set(listed))


# ---------------------------------------------------------------- property 2: brute force
def travel_seconds(data: dict[str, Any]) -> dict[str, dict[str, int]]:
    """All-pairs shortest corridor travel times (seconds, rounded up), by Dijkstra."""
    graph: dict[str, dict[str, float]] = {loc: {} for loc in data["locations"]}
    for d in data["distances"]:
        a, b, m = d["from"], d["to"], float(d["meters"])
        graph[a][b] = min(graph[a].get(b, m), m)
        graph[b][a] = min(graph[b].get(a, m), m)
    table = {}
    for src in graph:
        dist = {src: 0.0}
        heap = [(0.0, src)]
        while heap:
            d, u = heapq.heappop(heap)
            if d > dist[u]:
                continue
            for v, w in graph[u].items():
                if d + w < dist.get(v, float("inf")):
                    dist[v] = d + w
                    heapq.heappush(heap, (d + w, v))
        table[src] = {v: -(-round(m * 60) // round(SPEED)) for v, m in dist.items()}
    return table


def minutes_of(text: str) -> int:
    h, m = text.split(":")
    return int(h) * 60 + int(m)


def in_room_intervals(user: dict[str, Any]) -> list[tuple[int, int]]:
    """Seconds where the resident is in their room and may be disturbed: outside every
    entry, or inside an interruptible entry located in their room."""
    out: list[tuple[int, int]] = []
    t = H0
    for e in sorted(user["schedule"], key=lambda e: minutes_of(e["start"])):
        s, f = minutes_of(e["start"]), minutes_of(e["end"])
        if s > t:
            out.append((t, s))
        if e["interruptible"] and e["location"] == user["room"]:
            out.append((s, f))
        t = max(t, f)
    if t < H1:
        out.append((t, H1))
    merged: list[tuple[int, int]] = []
    for s, f in out:
        if merged and merged[-1][1] == s:
            merged[-1] = (merged[-1][0], f)
        else:
            merged.append((s, f))
    return [(60 * s, 60 * f) for s, f in merged]


def slots(data: dict[str, Any], session: dict[str, Any]) -> list[tuple[int, int]]:
    """Seconds intervals where ``session`` may take place (free in room, inside a window)."""
    user = next(u for u in data["users"] if u["id"] == session["user"])
    wins = [
        (60 * minutes_of(w["start"]), 60 * minutes_of(w["end"])) for w in session["windows"]
    ] or [(60 * H0, 60 * H1)]
    return sorted(
        (max(a, c), min(b, d))
        for a, b in in_room_intervals(user)
        for c, d in wins
        if min(b, d) > max(a, c)
    )


def brute_force_max(data: dict[str, Any]) -> int:
    """The most sessions one robot can serve (any subset, any order)."""
    travel = travel_seconds(data)
    start_loc = data["robots"][0]["location"]
    chargers = {st["location"] for st in data["charging_stations"]}
    info = []
    for sess in data["telepresence"]:
        user = next(u for u in data["users"] if u["id"] == sess["user"])
        info.append((user["room"], 60 * sess["duration"], slots(data, sess)))

    def feasible(order: tuple[int, ...]) -> bool:
        t, loc = 60 * H0, start_loc
        for i in order:
            room, length, spans = info[i]
            arrive = t + travel[loc][room]
            start = next((max(arrive, a) for a, b in spans if max(arrive, a) + length <= b), None)
            if start is None:
                return False
            t, loc = start + length, room
        return any(t + travel[loc][c] <= 60 * H1 for c in chargers)

    best = 0
    n = len(info)
    for k in range(1, n + 1):
        if any(feasible(order) for order in itertools.permutations(range(n), k)):
            best = k
    return best


def served_sessions(plan: dict[str, Any]) -> list[str]:
    return [a["session"] for a in plan["activities"] if a["kind"] == "telepresence"]


def one_room_day(sessions: list[dict[str, Any]]) -> dict[str, Any]:
    """One robot in the charging room, one resident in room_1 a minute away."""
    return {
        "name": "one-room",
        "horizon": {"start": hhmm(H0), "end": hhmm(H1)},
        "locations": ["charging_room", "room_1"],
        "distances": [{"from": "charging_room", "to": "room_1", "meters": 12}],
        "charging_stations": [{"id": "cs1", "location": "charging_room"}],
        "robots": [robot("A", 1000.0, 1000.0)],
        "users": [{"id": "u1", "room": "room_1", "schedule": []}],
        "telepresence": sessions,
    }


def session(sid: str, duration: int, *spans: tuple[str, str]) -> dict[str, Any]:
    return {
        "id": sid,
        "user": "u1",
        "duration": duration,
        "windows": [{"start": a, "end": b} for a, b in spans],
    }


# s3 fits only at 08:30-09:00; serving it rules out both s1 (must end by 08:45 and
# cannot start before 08:01) and s2; serving s1 (08:01-08:31) then s2 (08:31-09:01)
# serves two.  The planner takes the most constrained request, s3, first.
ORDER_DAY = one_room_day(
    [
        session("s1", 30, ("08:00", "08:45")),
        session("s2", 30, ("08:30", "09:15")),
        session("s3", 30, ("08:30", "09:00")),
    ]
)

# s2 fits only at 08:15-08:30 (its second window leaves no time to get back to
# the charger by 12:00); s1 can use either of its windows.  The planner commits
# s1 to its first window (08:15-09:00) and then drops s2, although s2 at
# 08:15-08:25 and s1 in its second window (08:30-09:15) serves both.
WINDOW_DAY = one_room_day(
    [
        session("s1", 45, ("08:15", "09:00"), ("08:30", "09:15")),
        session("s2", 10, ("08:15", "08:30"), ("11:50", "12:00")),
    ]
)


def test_brute_force_on_the_hand_made_days() -> None:
    assert brute_force_max(ORDER_DAY) == 2
    assert brute_force_max(WINDOW_DAY) == 2
    assert brute_force_max(one_room_day([session("s1", 30, ("08:00", "08:30"))])) == 0
    assert brute_force_max(one_room_day([session("s1", 30, ("08:00", "08:31"))])) == 1


def test_planner_serves_the_most_sessions_order() -> None:
    plan = plan_day(parse_scenario(ORDER_DAY)).plan
    assert validate(ORDER_DAY, plan) == []
    assert len(served_sessions(plan)) == 2, plan["unscheduled"]


def test_planner_serves_the_most_sessions_window_choice() -> None:
    plan = plan_day(parse_scenario(WINDOW_DAY)).plan
    assert validate(WINDOW_DAY, plan) == []
    assert len(served_sessions(plan)) == 2, plan["unscheduled"]


@SETTINGS
@example(ORDER_DAY)
@given(tiny_days(games=False, one_robot=True, big_battery=True))
def test_planner_serves_as_many_sessions_as_brute_force(data: dict[str, Any]) -> None:
    plan = plan_day(parse_scenario(data), time_limit=10.0).plan
    assert validate(data, plan) == []
    assert len(served_sessions(plan)) == brute_force_max(data)


@SETTINGS
@given(tiny_days(games=False, one_robot=True, big_battery=True))
def test_planner_and_brute_force_agree_where_they_must(data: dict[str, Any]) -> None:
    """What holds despite the bug above: the planner never serves more than the brute
    force allows, the set it serves is feasible for the brute force too, and it
    serves something whenever anything can be served."""
    plan = plan_day(parse_scenario(data), time_limit=10.0).plan
    assert validate(data, plan) == []
    served = served_sessions(plan)
    best = brute_force_max(data)
    assert len(served) <= best
    assert len(served) >= min(1, best)
    kept = dict(data, telepresence=[t for t in data["telepresence"] if t["id"] in served])
    assert brute_force_max(kept) == len(served)
    if len(data["telepresence"]) == 1:
        assert len(served) == best
