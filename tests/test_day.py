"""End-to-end tests of planning a retirement-home day.

* the paper day (``examples/paper-day.json``): solved, everything served, valid,
  with the expected numbers of sessions, games, players and reminders;
* the ``timelines`` command run through ``domain.cli.main``: plan, validate (a
  good and a hand-broken plan), generate-then-plan, a bad ``--gantt`` suffix;
* every malformed scenario of ``tests/data/bad/``: exit 2, a message naming the
  file, no traceback, nothing written;
* requests that cannot be served (a resident away for the whole window of their
  session, a game without enough free players): listed in ``unscheduled`` with
  a reason, the rest served, the plan still valid and still written;
* 20 generated paper-size days: valid and fully served.

Every plan is checked with the independent validator ``domain.validate``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from domain.cli import main
from domain.generate import generate
from domain.planning.planner import DayPlan, plan_day
from domain.scenario import format_time, parse_scenario, parse_time
from domain.validate import validate

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper-day.json"
TINY = ROOT / "tests" / "data" / "tiny-day.json"
BAD = sorted((ROOT / "tests" / "data" / "bad").glob("*.json"))


# ---------------------------------------------------------------- helpers
def load(path: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(path.read_text())
    return data


def plan_of(data: dict[str, Any], **kw: Any) -> DayPlan:
    return plan_day(parse_scenario(data), time_limit=kw.pop("time_limit", 20.0), **kw)


def requests_of(data: dict[str, Any]) -> list[str]:
    return [t["id"] for t in data.get("telepresence", [])] + [
        g["id"] for g in data.get("bingo", [])
    ]


def served_of(plan: dict[str, Any]) -> set[str]:
    served = {a["session"] for a in plan["activities"] if a["kind"] == "telepresence"}
    return served | {g["id"] for g in plan["games"]}


def minutes(value: Any) -> float:
    return parse_time(value, "") if isinstance(value, str) else float(value)


def make_away(
    data: dict[str, Any], uid: str, start: float, end: float, activity: str = "hospital_visit"
) -> None:
    """Put ``uid`` off the floor (non-interruptible, location null) over [start, end],
    dropping their entries that overlap it."""
    user = next(u for u in data["users"] if u["id"] == uid)
    kept = [e for e in user["schedule"] if minutes(e["end"]) <= start or minutes(e["start"]) >= end]
    kept.append(
        {
            "start": format_time(start),
            "end": format_time(end),
            "activity": activity,
            "location": None,
            "interruptible": False,
        }
    )
    user["schedule"] = sorted(kept, key=lambda e: minutes(e["start"]))


def write(tmp_path: Path, name: str, data: dict[str, Any]) -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(data, indent=1))
    return path


# ---------------------------------------------------------------- the paper day
@pytest.fixture(scope="module")
def paper() -> dict[str, Any]:
    return load(PAPER)


@pytest.fixture(scope="module")
def paper_plan(paper: dict[str, Any]) -> DayPlan:
    return plan_of(paper)


def test_paper_day_is_solved_and_fully_served(paper: dict[str, Any], paper_plan: DayPlan) -> None:
    plan = paper_plan.plan
    assert paper_plan.result.status.value == "solved"
    assert plan["planner"]["status"] == "solved"
    assert plan["unscheduled"] == []
    assert served_of(plan) == set(requests_of(paper))
    assert validate(paper, plan) == []


def test_paper_day_counts(paper: dict[str, Any], paper_plan: DayPlan) -> None:
    plan = paper_plan.plan
    acts = plan["activities"]
    tele = [a for a in acts if a["kind"] == "telepresence"]
    assert len(tele) == 6
    assert sorted(a["session"] for a in tele) == sorted(t["id"] for t in paper["telepresence"])
    assert len(plan["games"]) == 2
    for game in plan["games"]:
        assert len(game["participants"]) == 4
        assert len(set(game["participants"])) == 4
    reminders = [a for a in acts if a["kind"] == "remind"]
    assert len(reminders) == 8
    games = {g["id"]: g for g in plan["games"]}
    # one reminder per (game, player), each over before its game starts
    assert sorted((a["game"], a["user"]) for a in reminders) == sorted(
        (g["id"], u) for g in plan["games"] for u in g["participants"]
    )
    for a in reminders:
        assert a["end"] <= games[a["game"]]["start"] + 1e-9, a


def test_paper_day_activities_carry_the_flexible_window(paper_plan: DayPlan) -> None:
    for a in paper_plan.plan["activities"]:
        assert a["earliest_start"] - 1e-6 <= a["start"] <= a["latest_start"] + 1e-6, a


# ---------------------------------------------------------------- the command line
def test_cli_plan_writes_the_plan_and_prints_the_schedule(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], paper: dict[str, Any]
) -> None:
    out = tmp_path / "plan.json"
    assert main(["plan", str(PAPER), "-o", str(out)]) == 0
    text = capsys.readouterr().out
    plan = json.loads(out.read_text())
    assert plan["scenario"] == paper["name"]
    assert plan["activities"]
    for a in plan["activities"]:
        assert "earliest_start" in a and "latest_start" in a, a
    for robot in paper["robots"]:
        assert f"Robot {robot['id']}" in text
    assert str(out) in text
    assert validate(paper, plan) == []


def test_cli_validate_accepts_the_plan_and_rejects_a_broken_copy(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "plan.json"
    assert main(["plan", str(PAPER), "-o", str(out)]) == 0
    capsys.readouterr()
    assert main(["validate", str(PAPER), str(out)]) == 0
    assert "plan is valid" in capsys.readouterr().out

    plan = json.loads(out.read_text())
    tele = next(a for a in plan["activities"] if a["kind"] == "telepresence")
    for key in ("start", "end", "earliest_start", "latest_start"):
        tele[key] += 300  # five hours later: out of the window, the resident is elsewhere
    broken = write(tmp_path, "broken.json", plan)
    assert main(["validate", str(PAPER), str(broken)]) == 3
    text = capsys.readouterr().out
    assert "violation" in text
    assert tele["id"] in text


def test_cli_generate_then_plan(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    day = tmp_path / "day.json"
    out = tmp_path / "plan.json"
    assert main(["generate", "--preset", "paper", "--seed", "3", "-o", str(day)]) == 0
    assert main(["plan", str(day), "-o", str(out)]) == 0
    capsys.readouterr()
    data = load(day)
    assert data == generate("paper", 3)
    plan = json.loads(out.read_text())
    assert validate(data, plan) == []
    assert plan["unscheduled"] == []


def test_cli_bad_gantt_suffix_is_an_input_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "plan.json"
    gantt = tmp_path / "x.txt"
    assert main(["plan", str(PAPER), "-o", str(out), "--gantt", str(gantt)]) == 2
    err = capsys.readouterr().err
    assert "x.txt" in err
    assert not out.exists()
    assert not gantt.exists()
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- malformed inputs
def test_bad_corpus_is_not_empty() -> None:
    assert len(BAD) >= 10


@pytest.mark.parametrize("bad", BAD, ids=[p.name for p in BAD])
def test_cli_rejects_malformed_scenario(
    bad: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "plan.json"
    assert main(["plan", str(bad), "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert bad.name in captured.err
    assert "Traceback" not in captured.err + captured.out
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------- requests that cannot be served
def _check_partial(data: dict[str, Any], plan: dict[str, Any], missing: str) -> dict[str, Any]:
    """``missing`` is the only unscheduled request; the rest is served; the plan is valid."""
    assert [u["request"] for u in plan["unscheduled"]] == [missing]
    assert served_of(plan) == set(requests_of(data)) - {missing}
    assert validate(data, plan) == []
    entry: dict[str, Any] = plan["unscheduled"][0]
    assert isinstance(entry["reason"], str) and entry["reason"].strip()
    return entry


def _away_cases() -> list[tuple[str, str]]:
    cases = [("tiny", t["id"]) for t in load(TINY)["telepresence"]]
    return cases + [("paper", t["id"]) for t in load(PAPER)["telepresence"]]


@pytest.mark.parametrize("day,session", _away_cases())
def test_resident_away_for_the_whole_window(
    day: str, session: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = load(TINY if day == "tiny" else PAPER)
    tp = next(t for t in data["telepresence"] if t["id"] == session)
    windows = tp.get("windows") or [data["horizon"]]
    start = min(minutes(w["start"]) for w in windows)
    end = max(minutes(w["end"]) for w in windows)
    make_away(data, tp["user"], start, end)
    path = write(tmp_path, "away.json", data)
    out = tmp_path / "plan.json"

    assert main(["plan", str(path), "-o", str(out)]) == 1
    text = capsys.readouterr().out
    assert out.exists()  # a partial plan is still written
    plan = json.loads(out.read_text())
    entry = _check_partial(data, plan, session)
    assert tp["user"] in entry["reason"]
    assert session in text and "NOT SERVED" in text


def _short_of_players(day: str) -> tuple[dict[str, Any], str]:
    """A day whose first game has fewer interested residents free than it needs."""
    data = load(TINY if day == "tiny" else PAPER)
    game = data["bingo"][0]
    windows = game.get("windows") or [data["horizon"]]
    start = min(minutes(w["start"]) for w in windows)
    end = max(minutes(w["end"]) for w in windows)
    # keep min_participants - 1 of the interested free, send the others out
    for uid in game["interested"][game["min_participants"] - 1 :]:
        make_away(data, uid, start, end, activity="outing")
    return data, game["id"]


@pytest.mark.parametrize("day", ["tiny", "paper"])
def test_game_without_enough_free_players(
    day: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data, gid = _short_of_players(day)
    plan = plan_of(data).plan
    game = next(g for g in data["bingo"] if g["id"] == gid)
    entry = _check_partial(data, plan, gid)
    assert str(game["min_participants"]) in entry["reason"]

    path = write(tmp_path, "short.json", data)
    out = tmp_path / "plan.json"
    assert main(["plan", str(path), "-o", str(out)]) == 1
    capsys.readouterr()
    assert json.loads(out.read_text())["unscheduled"][0]["request"] == gid


def test_game_needing_more_players_than_interested() -> None:
    data = load(PAPER)
    game = data["bingo"][0]
    game["min_participants"] = game["max_participants"] = len(game["interested"]) + 1
    plan = plan_of(data).plan
    entry = _check_partial(data, plan, game["id"])
    assert str(game["min_participants"]) in entry["reason"]


# ---------------------------------------------------------------- generated days
@pytest.mark.parametrize("seed", range(1, 21))
def test_generated_paper_day(seed: int) -> None:
    data = generate("paper", seed)
    outcome = plan_of(data)
    assert outcome.result.status.value == "solved"
    assert validate(data, outcome.plan) == []
    assert outcome.plan["unscheduled"] == []
    assert served_of(outcome.plan) == set(requests_of(data))


# ---------------------------------------------------------------- known planner bugs
def test_s100_seed9_can_be_fully_served() -> None:
    """Feasibility witness for the test below: another flaw order serves all 40."""
    data = generate("s100", 9)
    plan = plan_of(data, flaw_order="earliest-deadline").plan
    assert validate(data, plan) == []
    assert plan["unscheduled"] == []


def test_s100_seed9_fully_served_by_default() -> None:
    data = generate("s100", 9)
    plan = plan_of(data).plan
    assert validate(data, plan) == []
    assert plan["unscheduled"] == []


def _one_slow_robot_day() -> dict[str, Any]:
    """generate("paper", 5) with only robot A, full, recharging at 0.1 V/min."""
    data = generate("paper", 5)
    data["robots"] = data["robots"][:1]
    data["robots"][0].update(battery=20.0, recharge_rate=0.1)
    return data


def test_one_slow_robot_day_has_a_partial_plan() -> None:
    """Witness for the test below: the fifo flaw order plans it at once (7 of 8 served)."""
    data = _one_slow_robot_day()
    outcome = plan_of(data, flaw_order="fifo", time_limit=10.0)
    assert outcome.result.status.value == "solved"
    assert validate(data, outcome.plan) == []
    assert len(outcome.plan["unscheduled"]) <= 1


def test_time_limit_is_honoured() -> None:
    """The clock is read at every node: a spent limit stops the search at once;
    the day planner then falls back to an answer that still docks every robot."""
    from domain.planning.model import build
    from timelines import solve

    data = _one_slow_robot_day()
    result = solve(build(parse_scenario(data)).problem, time_limit=0.0)
    assert result.status.value == "limit"
    assert result.stats.nodes <= 1
    outcome = plan_of(data, time_limit=0.0001)
    assert outcome.result.stats.fallback in ("greedy", "required-only")
    assert validate(data, outcome.plan) == []
