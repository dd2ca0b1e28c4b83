"""The PDDL export against VAL and unified-planning, and the peer runner.

Needs the optional extra (``pip install 'timelines[peers]'``); CI installs it.  Without
it every test here is skipped with that note."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip(
    "unified_planning", reason="needs the [peers] extra: pip install 'timelines[peers]'"
)

from domain.generate import generate
from domain.outputs.pddl import PddlPlanError, export_pddl
from domain.peers import Peer, plan_with_peer
from domain.peers.val import run_val, val_binary, val_failure
from domain.planning.planner import plan_day
from domain.scenario import Scenario, load_scenario, parse_scenario
from domain.validate import validate

HERE = Path(__file__).parent
PAPER = HERE.parent / "examples" / "paper-day.json"
MICRO = HERE / "data" / "micro-day.json"

needs_val = pytest.mark.skipif(
    val_binary() is None, reason="needs VAL from the [peers] extra: pip install 'timelines[peers]'"
)


def _days() -> list[tuple[str, dict[str, Any]]]:
    days = [("paper", json.loads(PAPER.read_text()))]
    return days + [(f"generated-{seed}", generate("paper", seed)) for seed in (1, 2, 3)]


@needs_val
@pytest.mark.parametrize(("label", "raw"), _days(), ids=[d[0] for d in _days()])
def test_val_accepts_our_plan_in_the_faithful_encoding(
    label: str, raw: dict[str, Any], tmp_path: Path
) -> None:
    scenario = parse_scenario(raw)
    plan = plan_day(scenario, time_limit=10).plan
    assert not validate(raw, plan)
    paths = export_pddl(scenario, tmp_path, plan=plan, raw=raw)
    ok, report = run_val(*paths)
    assert ok, f"{label}: {val_failure(report)}"


@needs_val
def test_val_accepts_our_plan_in_the_easy_encoding_where_it_fits(tmp_path: Path) -> None:
    """The easy encoding wants a robot's activities apart: our micro plan docks the robot
    right after its call, so it fits once that last move waits a minute (still valid)."""
    raw = json.loads(MICRO.read_text())
    scenario = parse_scenario(raw)
    plan = plan_day(scenario, time_limit=10).plan
    with pytest.raises(PddlPlanError, match="apart"):
        export_pddl(scenario, tmp_path, encoding="easy", plan=plan, raw=raw)
    last = plan["activities"][-1]
    assert last["kind"] == "move"
    for key in ("start", "end", "earliest_start", "latest_start"):
        last[key] += 1.0
    assert validate(raw, plan) == []
    paths = export_pddl(scenario, tmp_path, encoding="easy", plan=plan, raw=raw)
    ok, report = run_val(*paths)
    assert ok, val_failure(report)


def test_our_paper_plan_does_not_fit_the_easy_encoding(tmp_path: Path) -> None:
    scenario = load_scenario(PAPER)
    plan = plan_day(scenario, time_limit=10).plan
    with pytest.raises(PddlPlanError, match="fixed players|recharge"):
        export_pddl(scenario, tmp_path, encoding="easy", plan=plan)


@needs_val
def test_val_rejects_a_broken_plan(tmp_path: Path) -> None:
    scenario = load_scenario(PAPER)
    plan = plan_day(scenario, time_limit=10).plan
    domain, problem, written = export_pddl(scenario, tmp_path, plan=plan)
    lines = Path(written).read_text().splitlines()
    attend = next(i for i, line in enumerate(lines) if "(attend " in line)
    del lines[attend]  # a game one player short
    Path(written).write_text("\n".join(lines) + "\n")
    ok, _ = run_val(domain, problem, written)
    assert not ok


@pytest.mark.parametrize("encoding", ["faithful", "easy"])
def test_unified_planning_reads_the_export_back(encoding: str, tmp_path: Path) -> None:
    from unified_planning.io import PDDLReader

    scenario = load_scenario(PAPER)
    domain, problem = export_pddl(scenario, tmp_path, encoding=encoding)
    read = PDDLReader().parse_problem(domain, problem)
    names = {a.name for a in read.actions}
    assert {"move", "move-to-charger", "telepresence", "remind", "recharge"} <= names
    assert ("attend" in names) == (encoding == "faithful")
    goal = str(read.goals)
    assert all(f"served(session-{t.id.replace('_', '-')})" in goal for t in scenario.telepresence)
    assert all(f"docked(robot-{r.id.lower()})" in goal for r in scenario.robots)
    assert "UNDEFINED_INITIAL_NUMERIC" not in str(read.kind)


def _fake(name: str, cls: str) -> Peer:
    return Peer(name, name, "fake_peers", "fake-peers", factory=("fake_peers", cls))


@pytest.fixture(scope="module")
def micro() -> tuple[Scenario, dict[str, Any]]:
    raw = json.loads(MICRO.read_text())
    return parse_scenario(raw), raw


def test_a_peer_without_a_plan_is_reported(micro: tuple[Scenario, dict[str, Any]]) -> None:
    plan, info = plan_with_peer(micro[0], _fake("fake-fail", "FailingEngine"), 10)
    assert plan is None and not info.solved
    assert info.status == "UNSOLVABLE_INCOMPLETELY"


def test_a_peer_plan_that_breaks_the_rules_is_read_back_and_rejected(
    micro: tuple[Scenario, dict[str, Any]],
) -> None:
    scenario, raw = micro
    plan, info = plan_with_peer(scenario, _fake("fake-bad", "InvalidEngine"), 10)
    assert info.solved and plan is not None
    assert [a["kind"] for a in plan["activities"]] == ["telepresence"]
    assert info.val is False  # VAL rejects it against the export as well: the peer's mistake
    rules = {v.rule for v in validate(raw, plan)}
    assert {"user-unavailable", "location-discontinuity", "end-not-at-charger"} & rules


def test_a_hung_peer_is_killed(micro: tuple[Scenario, dict[str, Any]]) -> None:
    plan, info = plan_with_peer(micro[0], _fake("fake-hang", "HangingEngine"), 1)
    assert plan is None and info.status == "KILLED"
    assert info.wall_s < 60


@pytest.mark.parametrize("engine", ["kairos", "tamer:easy", "lpg:easy"])
def test_a_real_peer_plans_a_small_day_and_its_plan_is_valid(
    micro: tuple[Scenario, dict[str, Any]], engine: str
) -> None:
    """The micro day has no game: the export leaves the game actions and declarations
    out (Tamer failed on them), and LPG needs setuptools' pkg_resources (in the extra)."""
    scenario, raw = micro
    plan, info = plan_with_peer(scenario, engine, 20, raw=raw)
    assert info.solved and plan is not None, info
    assert info.val is True
    assert validate(raw, plan) == []
    assert plan["unscheduled"] == []


@pytest.fixture(scope="module")
def paper_with_plan() -> tuple[dict[str, Any], dict[str, Any]]:
    raw = json.loads(PAPER.read_text())
    return raw, plan_day(parse_scenario(raw), time_limit=10).plan


@needs_val
@pytest.mark.parametrize(
    ("low", "high", "accepted"), [(0, 0, True), (0.5, 0, False), (0, -0.5, False)]
)
def test_val_holds_reminders_to_the_reminder_lead(
    paper_with_plan: tuple[dict[str, Any], dict[str, Any]],
    low: float,
    high: float,
    accepted: bool,
    tmp_path: Path,
) -> None:
    """With each game's lead set to exactly the plan's earliest and latest reminder (then
    half a minute tighter on one side), VAL accepts the plan exactly when it fits."""
    raw, plan = paper_with_plan
    starts = {g["id"]: g["start"] for g in plan["games"]}
    leads: dict[str, list[float]] = {}
    for a in plan["activities"]:
        if a["kind"] == "remind":
            leads.setdefault(a["game"], []).append(starts[a["game"]] - a["end"])
    day = json.loads(json.dumps(raw))
    for game in day["bingo"]:
        lo, hi = min(leads[game["id"]]), max(leads[game["id"]])
        game["reminder_lead"] = {"min": lo + low, "max": hi + high}
    paths = export_pddl(parse_scenario(day), tmp_path, plan=plan, raw=day)
    assert "reminder-lead" in Path(paths[0]).read_text()
    ok, report = run_val(*paths)
    assert ok == accepted, val_failure(report)
