"""Tests for domain.outputs.pddl: the PDDL 2.2 export of the paper day (and a few hand-made days)."""

from __future__ import annotations

import copy
import json
import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from domain.outputs.pddl import export_pddl, pddl_names, safe_name
from domain.scenario import Scenario, load_scenario, parse_scenario

HERE = Path(__file__).parent
TINY = HERE / "data" / "tiny-day.json"
PAPER_CANDIDATES = (
    HERE.parent / "examples" / "paper-day.json",
    HERE.parents[1] / "shared" / "scenarios" / "paper-day.json",
)

Sexp = str | list["Sexp"]


# --------------------------------------------------------------------------- a small reader


def tokens(text: str) -> list[str]:
    """The PDDL text's tokens, comments removed, in lowercase."""
    text = re.sub(r";[^\n]*", "", text).lower()
    return re.findall(r"[()]|[^\s()]+", text)


def parse(text: str) -> Sexp:
    """The single s-expression of ``text`` (raises ``ValueError`` if unbalanced)."""
    stack: list[list[Sexp]] = [[]]
    for tok in tokens(text):
        if tok == "(":
            stack.append([])
        elif tok == ")":
            if len(stack) == 1:
                raise ValueError("unbalanced ')'")
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    if len(stack) != 1 or len(stack[0]) != 1:
        raise ValueError("unbalanced or several top-level expressions")
    return stack[0][0]


def section(tree: Sexp, key: str) -> list[Sexp]:
    """The ``(key ...)`` section of a ``define`` (its items, without the key)."""
    assert isinstance(tree, list)
    found = [item for item in tree if isinstance(item, list) and item and item[0] == key]
    assert len(found) == 1, f"expected one {key} section"
    return found[0][1:]


def typed(items: list[Sexp]) -> list[tuple[str, str]]:
    """``a b - t c - u`` as ``[(a, t), (b, t), (c, u)]``."""
    out: list[tuple[str, str]] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        item = items[i]
        assert isinstance(item, str)
        if item == "-":
            kind = items[i + 1]
            assert isinstance(kind, str)
            out.extend((name, kind) for name in pending)
            pending = []
            i += 2
        else:
            pending.append(item)
            i += 1
    out.extend((name, "object") for name in pending)
    return out


def signatures(domain: Sexp, key: str) -> dict[str, list[str]]:
    """Predicate or function name -> parameter types."""
    out: dict[str, list[str]] = {}
    for item in section(domain, key):
        assert isinstance(item, list) and isinstance(item[0], str)
        out[item[0]] = [kind for _, kind in typed(item[1:])]
    return out


def is_number(text: Sexp) -> bool:
    return isinstance(text, str) and re.fullmatch(r"-?\d+(\.\d+)?", text) is not None


@pytest.fixture(scope="module")
def paper() -> Scenario:
    for path in PAPER_CANDIDATES:
        if path.exists():
            return load_scenario(path)
    pytest.skip("paper-day.json not found")


@pytest.fixture(scope="module")
def exported(paper: Scenario, tmp_path_factory: pytest.TempPathFactory) -> tuple[str, str]:
    return export_pddl(paper, str(tmp_path_factory.mktemp("pddl")))


@pytest.fixture(scope="module")
def domain(exported: tuple[str, str]) -> Sexp:
    return parse(Path(exported[0]).read_text(encoding="ascii"))


@pytest.fixture(scope="module")
def problem_text(exported: tuple[str, str]) -> str:
    return Path(exported[1]).read_text(encoding="ascii")


@pytest.fixture(scope="module")
def problem(problem_text: str) -> Sexp:
    return parse(problem_text)


def init_facts(problem: Sexp) -> tuple[set[str], list[tuple[float, bool, str]]]:
    """Initial atoms as text, and the timed literals as ``(time, positive, atom)``."""
    static: set[str] = set()
    timed: list[tuple[float, bool, str]] = []
    for fact in section(problem, ":init"):
        assert isinstance(fact, list)
        if fact[0] == "at" and len(fact) == 3 and is_number(fact[1]):
            literal = fact[2]
            assert isinstance(literal, list)
            positive = literal[0] != "not"
            atom = literal if positive else literal[1]
            timed.append((float(fact[1]), positive, render(atom)))
        else:
            static.add(render(fact))
    return static, timed


def render(expr: Sexp) -> str:
    return expr if isinstance(expr, str) else "(" + " ".join(render(e) for e in expr) + ")"


def holds(static: set[str], timed: list[tuple[float, bool, str]], atom: str, t: float) -> bool:
    """Whether ``atom`` holds at time ``t`` (after every timed literal at or before ``t``)."""
    value = atom in static
    for time, positive, literal in sorted(timed, key=lambda x: x[0]):
        if literal == atom and time <= t:
            value = positive
    return value


# --------------------------------------------------------------------------- files


def test_both_files_are_written_and_nothing_else(paper: Scenario, tmp_path: Path) -> None:
    out = tmp_path / "new" / "dir"
    dom, prob = export_pddl(paper, str(out))
    assert (Path(dom).name, Path(prob).name) == ("domain.pddl", "problem.pddl")
    assert sorted(p.name for p in out.iterdir()) == ["domain.pddl", "problem.pddl"]
    for path in (dom, prob):
        text = Path(path).read_text(encoding="ascii")
        assert text.startswith(
            f'; {Path(path).name}: generated by timelines from scenario "paper-day".'
        )
        assert "time 0 is the start of the horizon (07:00)" in text


def test_parentheses_balance(exported: tuple[str, str]) -> None:
    for path in exported:
        depth = 0
        for tok in tokens(Path(path).read_text(encoding="ascii")):
            depth += {"(": 1, ")": -1}.get(tok, 0)
            assert depth >= 0
        assert depth == 0
        parse(Path(path).read_text(encoding="ascii"))  # one expression


def test_export_is_byte_identical(paper: Scenario, tmp_path: Path) -> None:
    first = export_pddl(paper, str(tmp_path / "one"))
    second = export_pddl(paper, str(tmp_path / "two"))
    third = export_pddl(paper, str(tmp_path / "one"))  # over the first
    for a, b, c in zip(first, second, third):
        assert Path(a).read_bytes() == Path(b).read_bytes() == Path(c).read_bytes()


# --------------------------------------------------------------------------- domain


def test_domain_declares_requirements_types_and_actions(domain: Sexp) -> None:
    assert domain[1] == ["domain", "retirement-home"]  # type: ignore[index]
    required = {
        ":typing",
        ":durative-actions",
        ":fluents",
        ":timed-initial-literals",
        ":duration-inequalities",
        ":continuous-effects",
    }
    assert set(section(domain, ":requirements")) == required
    kinds = {name for name, _ in typed(section(domain, ":types"))}
    assert kinds == {"robot", "location", "user", "station", "session", "game"}
    actions = [
        item[1]
        for item in domain  # type: ignore[union-attr]
        if isinstance(item, list) and item[0] == ":durative-action"
    ]
    assert actions == [
        "move",
        "move-to-charger",
        "telepresence",
        "remind",
        "attend",
        "bingo",
        "recharge",
        "wait-docked",
    ]
    predicates = signatures(domain, ":predicates")
    for name in (
        "robot-at",
        "user-at",
        "user-available",
        "user-free",
        "session-window",
        "room-open",
        "served",
        "reminded",
        "game-done",
        "unplayed",
        "interested",
        "charger-at",
    ):
        assert name in predicates
    functions = signatures(domain, ":functions")
    assert functions["distance"] == ["location", "location"]
    for name in ("battery", "battery-min", "battery-max", "speed", "rate-move", "recharge-rate"):
        assert functions[name] == ["robot"]


def _walk(expr: Sexp) -> Iterator[list[Sexp]]:
    if isinstance(expr, list):
        yield expr
        for item in expr:
            yield from _walk(item)


def test_actions_use_only_declared_symbols_and_their_parameters(domain: Sexp) -> None:
    predicates = signatures(domain, ":predicates")
    functions = signatures(domain, ":functions")
    keywords = {
        "and",
        "not",
        "at",
        "over",
        "start",
        "end",
        "all",
        "=",
        "<",
        "<=",
        ">",
        ">=",
        "+",
        "-",
        "*",
        "/",
        "increase",
        "decrease",
    }
    for item in domain:  # type: ignore[union-attr]
        if not (isinstance(item, list) and item[0] == ":durative-action"):
            continue
        params = dict(typed(item[item.index(":parameters") + 1]))  # type: ignore[arg-type]
        for sub in _walk(item[item.index(":parameters") + 2 :]):
            head = sub[0]
            if not isinstance(head, str) or head in keywords or head.startswith(":"):
                continue
            arity = predicates.get(head, functions.get(head))
            assert arity is not None, f"{item[1]}: undeclared {head}"
            assert len(sub) - 1 == len(arity), f"{item[1]}: {render(sub)}"
        variables = {t for t in tokens(render(item)) if t.startswith("?")}
        assert variables <= set(params) | {"?duration"}, item[1]


def test_moves_cost_distance_over_speed(domain: Sexp) -> None:
    move = next(
        item
        for item in domain  # type: ignore[union-attr]
        if isinstance(item, list) and item[:2] == [":durative-action", "move"]
    )
    text = render(move)
    assert "(= ?duration (/ (distance ?from ?to) (speed ?r)))" in text
    assert "(decrease (battery ?r) (* (/ (distance ?from ?to) (speed ?r)) (rate-move ?r)))" in text
    # paid at the start, and the robot can still reach a charger from where it arrives
    assert "(at start (decrease (battery ?r)" in text
    assert "(over all (>= (battery ?r) (+ (battery-min ?r) (reserve ?r ?to))))" in text
    # location and exclusivity are invariants: back-to-back activities at one instant
    assert "(over all (robot-at ?r ?from))" in text
    assert "(over all (<= (robot-load ?r) 1))" in text


def test_recharge_gains_continuously_and_never_overfills(domain: Sexp) -> None:
    recharge = next(
        item
        for item in domain  # type: ignore[union-attr]
        if isinstance(item, list) and item[:2] == [":durative-action", "recharge"]
    )
    text = render(recharge)
    assert "?duration" not in text.split(":effect")[1]  # unified-planning cannot read it there
    assert "(increase (battery ?r) (* #t (recharge-rate ?r)))" in text
    assert "(over all (<= (battery ?r) (battery-max ?r)))" in text
    assert "(over all (<= (station-load ?st) 1))" in text


def test_attend_coincides_with_the_game_and_needs_the_player_free(domain: Sexp) -> None:
    attend = next(
        item
        for item in domain  # type: ignore[union-attr]
        if isinstance(item, list) and item[:2] == [":durative-action", "attend"]
    )
    text = render(attend)
    assert "(= ?duration (game-duration ?g))" in text
    assert "(over all (game-running ?g))" in text  # inside the game, as long: equal to it
    assert "(over all (user-free ?u))" in text  # open interval: shared endpoints allowed
    assert "(at start (user-free ?u))" not in text
    assert "(at start (decrease (open-reminders ?g) 1))" in text


def test_no_condition_on_a_timed_fact_at_an_end_point(domain: Sexp) -> None:
    """Facts that timed literals switch are only ever required ``over all``."""
    timed = (
        "user-at",
        "user-available",
        "user-free",
        "session-window",
        "game-window",
        "room-open",
        "in-horizon",
    )
    for item in domain:  # type: ignore[union-attr]
        if isinstance(item, list) and item[0] == ":durative-action":
            text = render(item)
            for name in timed:
                assert f"(at start ({name}" not in text, (item[1], name)
                assert f"(at end ({name}" not in text, (item[1], name)


# --------------------------------------------------------------------------- problem


def test_every_object_referenced_is_declared_with_its_type(domain: Sexp, problem: Sexp) -> None:
    objects = dict(typed(section(problem, ":objects")))
    assert len(objects) == len(section(problem, ":objects")) - 2 * 6  # one "- type" per type
    predicates = signatures(domain, ":predicates")
    functions = signatures(domain, ":functions")

    def check_atom(atom: Sexp, table: dict[str, list[str]]) -> None:
        assert isinstance(atom, list) and isinstance(atom[0], str)
        assert atom[0] in table, render(atom)
        args = atom[1:]
        assert [objects.get(a) for a in args] == table[atom[0]], render(atom)  # type: ignore[misc]

    def check_fact(fact: Sexp) -> None:
        assert isinstance(fact, list)
        if fact[0] == "at" and is_number(fact[1]):
            check_fact(fact[2])
        elif fact[0] == "not":
            check_fact(fact[1])
        elif fact[0] in ("=", "<="):
            check_atom(fact[1], functions)
            assert is_number(fact[2]), render(fact)
        else:
            check_atom(fact, predicates)

    for fact in section(problem, ":init"):
        check_fact(fact)
    goal = section(problem, ":goal")[0]
    assert isinstance(goal, list) and goal[0] == "and"
    for atom in goal[1:]:
        check_fact(atom)


def test_objects_and_goal_cover_the_scenario(paper: Scenario, problem: Sexp) -> None:
    objects = dict(typed(section(problem, ":objects")))
    assert sum(1 for k in objects.values() if k == "robot") == len(paper.robots)
    assert sum(1 for k in objects.values() if k == "user") == len(paper.users)
    assert objects["loc-room-1"] == "location"
    assert objects["session-tp-1"] == "session"
    assert objects["game-bingo-2"] == "game"
    goal = {render(a) for a in section(problem, ":goal")[0][1:]}  # type: ignore[index]
    assert goal == (
        {f"(served session-tp-{i})" for i in range(1, 7)}
        | {"(game-done game-bingo-1)", "(game-done game-bingo-2)"}
        | {f"(<= (open-reminders game-bingo-{i}) 0)" for i in (1, 2)}
        | {f"(docked robot-{r})" for r in "abc"}
    )


def test_static_facts(problem: Sexp) -> None:
    static, _ = init_facts(problem)
    # shortest path room_1 -> charging_room: room_1-common_room-charging_room = 18 + 20
    assert "(= (distance loc-room-1 loc-charging-room) 38)" in static
    assert "(= (distance loc-room-2 loc-games-room) 43)" in static
    assert "(charger-at loc-charging-room)" in static
    assert "(plain-location loc-games-room)" in static
    assert "(charger-at loc-games-room)" not in static
    assert "(station-at station-station-2 loc-charging-room)" in static
    assert "(= (battery robot-a) 10)" in static
    assert "(= (rate-move robot-c) 0.04)" in static
    assert "(interested user-user-19 game-bingo-1)" in static
    assert "(= (max-players game-bingo-1) 4)" in static
    assert "(session-user session-tp-4 user-user-15)" in static


def test_each_session_has_its_window_tils(paper: Scenario, problem: Sexp) -> None:
    static, timed = init_facts(problem)
    h0, h1 = paper.horizon.start, paper.horizon.end
    names = pddl_names(paper)
    for session in paper.telepresence:
        atom = f"(session-window {names('session', session.id)})"
        for w in session.windows:
            opening = w.start - h0
            if opening == 0:
                assert atom in static
            else:
                assert (opening, True, atom) in timed
            if w.end < h1:
                assert (w.end - h0, False, atom) in timed
            assert holds(static, timed, atom, (w.start + w.end) / 2 - h0)
            assert not holds(static, timed, atom, w.end - h0 + 1)
    # by hand: tp_1 is 09:00-12:00, tp_3 07:00-11:00 (open from the start)
    assert (120.0, True, "(session-window session-tp-1)") in timed
    assert (300.0, False, "(session-window session-tp-1)") in timed
    assert "(session-window session-tp-3)" in static
    assert (240.0, False, "(session-window session-tp-3)") in timed


def test_games_room_closure_tils(problem: Sexp) -> None:
    static, timed = init_facts(problem)
    assert "(room-open loc-games-room)" in static  # closed 16:00-17:00 only
    assert (540.0, False, "(room-open loc-games-room)") in timed
    assert (600.0, True, "(room-open loc-games-room)") in timed
    assert (720.0, False, "(in-horizon)") in timed


def test_schedule_tils_by_hand(problem: Sexp) -> None:
    """user_1's breakfast 08:00-09:00 in the common room (not interruptible), horizon 07:00."""
    _, timed = init_facts(problem)

    def user_1_at(time: float) -> set[tuple[bool, str]]:
        return {
            (pos, atom)
            for t, pos, atom in timed
            if t == time and re.search(r"\buser-user-1\b", atom)
        }

    assert user_1_at(60) == {
        (False, "(user-at user-user-1 loc-room-1)"),
        (True, "(user-at user-user-1 loc-common-room)"),
        (False, "(user-available user-user-1)"),
        (False, "(user-free user-user-1)"),
    }
    assert user_1_at(120) == {(not pos, atom) for pos, atom in user_1_at(60)}


def test_schedule_starting_with_the_horizon(problem: Sexp) -> None:
    """user_6 naps in room_2 07:00-08:00 (not interruptible), then breakfast 08:00-09:00."""
    static, timed = init_facts(problem)
    assert "(user-at user-user-6 loc-room-2)" in static
    assert "(user-free user-user-6)" not in static
    assert "(user-available user-user-6)" not in static
    assert not any(t == 60 and "(user-free user-user-6)" == a for t, _, a in timed)
    assert (120.0, True, "(user-free user-user-6)") in timed


def test_every_non_interruptible_entry_blocks_the_user(paper: Scenario, problem: Sexp) -> None:
    """Replaying the timed literals gives each user's schedule back."""
    static, timed = init_facts(problem)
    h0 = paper.horizon.start
    names = pddl_names(paper)
    for user in paper.users:
        u = names("user", user.id)
        for entry in user.schedule:
            mid = (entry.start + entry.end) / 2 - h0
            free = holds(static, timed, f"(user-free {u})", mid)
            available = holds(static, timed, f"(user-available {u})", mid)
            assert free == entry.interruptible, (user.id, entry)
            assert available == (entry.interruptible and entry.location is not None)
            for loc in paper.locations:
                at = holds(static, timed, f"(user-at {u} {names('location', loc)})", mid)
                assert at == (loc == entry.location), (user.id, entry, loc)
            if not entry.interruptible:  # blocked from the very start of the entry
                assert not holds(static, timed, f"(user-free {u})", entry.start - h0)
        # outside every entry: in their room, free and available
        busy = [(e.start - h0, e.end - h0) for e in user.schedule]
        for t in range(0, int(paper.horizon.end - h0), 5):
            if any(a <= t < b for a, b in busy):
                continue
            assert holds(static, timed, f"(user-free {u})", t)
            assert holds(static, timed, f"(user-available {u})", t)
            assert holds(static, timed, f"(user-at {u} {names('location', user.room)})", t)


def test_no_contradictory_tils_at_the_same_time(problem: Sexp) -> None:
    _, timed = init_facts(problem)
    seen: dict[tuple[float, str], bool] = {}
    for t, pos, atom in timed:
        assert seen.setdefault((t, atom), pos) == pos, (t, atom)
    assert all(0 < t <= 720 for t, _, _ in timed)


# --------------------------------------------------------------------------- names


def test_safe_names() -> None:
    assert safe_name("Room_1") == "room-1"
    assert safe_name("café 2") == "caf--2"


def _tiny_dict() -> dict[str, Any]:
    return json.loads(TINY.read_text(encoding="utf-8"))


def test_colliding_ids_get_distinct_names() -> None:
    data = _tiny_dict()
    for uid in ("A b", "a-b", "a_B", "a-b-1"):
        data["users"].append({"id": uid, "room": "room_1", "schedule": []})
    data["robots"].append({**copy.deepcopy(data["robots"][0]), "id": "a"})  # vs robot "A"
    names = pddl_names(parse_scenario(data))
    users = names.by_type["user"]
    assert len(set(users.values())) == len(users)
    assert users["a-b-1"] == "user-a-b-1"  # a name produced on its own is kept
    assert {users["A b"], users["a-b"], users["a_B"]} == {"user-a-b-2", "user-a-b-3", "user-a-b-4"}
    assert names.by_type["robot"] == {"A": "robot-a-1", "B": "robot-b", "a": "robot-a-2"}
    for table in names.by_type.values():
        for name in table.values():
            assert re.fullmatch(r"[a-z][a-z0-9-]*", name)


def test_windowless_request_is_open_all_day(tmp_path: Path) -> None:
    data = _tiny_dict()
    data["telepresence"][0]["windows"] = []
    _, prob = export_pddl(parse_scenario(data), str(tmp_path))
    static, timed = init_facts(parse(Path(prob).read_text(encoding="ascii")))
    assert "(session-window session-tp-1)" in static
    assert not any("session-window" in atom for _, _, atom in timed)


def test_touching_windows_are_merged(tmp_path: Path) -> None:
    data = _tiny_dict()
    data["telepresence"][0]["windows"] = [
        {"start": "10:00", "end": "11:00"},
        {"start": "09:00", "end": "10:00"},
    ]
    _, prob = export_pddl(parse_scenario(data), str(tmp_path))
    _, timed = init_facts(parse(Path(prob).read_text(encoding="ascii")))
    assert [(t, p) for t, p, a in timed if a == "(session-window session-tp-1)"] == [
        (60.0, True),
        (180.0, False),
    ]


def test_tiny_day_exports(tmp_path: Path) -> None:
    """Off-floor entries leave the user nowhere; the closure at the horizon start is initial."""
    _, prob = export_pddl(load_scenario(TINY), str(tmp_path))
    static, timed = init_facts(parse(Path(prob).read_text(encoding="ascii")))
    # user_3: breakfast 08:00-09:00 (common room), doctor off the floor 09:00-10:00
    assert (60.0, False, "(user-at user-user-3 loc-common-room)") in timed
    assert not any(t == 60 and p and a.startswith("(user-at user-user-3") for t, p, a in timed)
    assert (120.0, True, "(user-at user-user-3 loc-room-2)") in timed
    # the games room is closed 08:00-09:00, the start of this horizon
    assert "(room-open loc-games-room)" not in static
    assert (60.0, True, "(room-open loc-games-room)") in timed


# --------------------------------------------------------------------------- external parser


def test_pddl_package_parses_both_files(exported: tuple[str, str]) -> None:
    pddl = pytest.importorskip("pddl")
    requirements = pytest.importorskip("pddl.requirements")
    supported = {r.value for r in requirements.Requirements}
    if "durative-actions" not in supported:
        pytest.skip(f"pddl {getattr(pddl, '__version__', '?')} cannot parse durative actions")
    domain = pddl.parse_domain(exported[0])
    problem = pddl.parse_problem(exported[1])
    assert domain.name == "retirement-home"
    assert problem.name == "paper-day"


@pytest.mark.parametrize("encoding", ["faithful", "easy"])
def test_a_day_without_games_or_sessions_declares_none_of_their_parts(
    tmp_path: Path, encoding: str
) -> None:
    """Nothing over an empty type: a planner may fail on it (Tamer did), and the rest of a
    day being replanned often has no game left."""
    micro = json.loads((HERE / "data" / "micro-day.json").read_text())
    export_pddl(parse_scenario(micro), tmp_path / "tp", encoding=encoding)
    text = (tmp_path / "tp" / "domain.pddl").read_text()
    assert "?g - game" not in text and "(:durative-action remind" not in text
    assert "(:durative-action telepresence" in text and "?s - session" in text
    no_session = {**micro, "telepresence": []}
    export_pddl(parse_scenario(no_session), tmp_path / "none", encoding=encoding)
    text = (tmp_path / "none" / "domain.pddl").read_text()
    assert "?s - session" not in text and "(:durative-action telepresence" not in text
    assert "(:durative-action recharge" in text  # what a day without requests still has
