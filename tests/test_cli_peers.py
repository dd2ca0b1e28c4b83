"""``export-pddl --plan/--encoding`` and ``plan --engine`` from the command line.

These need no peer installed: the peer runner is replaced where a peer's answer is
needed."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

import domain.peers
from domain.cli import main
from domain.peers import PeerInfo
from domain.planning.planner import plan_day
from domain.scenario import load_scenario

HERE = Path(__file__).parent
PAPER = HERE.parent / "examples" / "paper-day.json"
MICRO = HERE / "data" / "micro-day.json"


@pytest.fixture(scope="module")
def paper_plan(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("plan") / "plan.json"
    assert main(["plan", str(PAPER), "-o", str(out)]) == 0
    return out


def test_export_pddl_writes_our_plan_as_a_pddl_plan(paper_plan: Path, tmp_path: Path) -> None:
    assert main(["export-pddl", str(PAPER), "-o", str(tmp_path), "--plan", str(paper_plan)]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "domain.pddl",
        "plan.pddl",
        "problem.pddl",
    ]
    lines = [ln for ln in (tmp_path / "plan.pddl").read_text().splitlines() if ln[:1].isdigit()]
    assert lines[0].startswith(("0: (move ", "0: (recharge "))  # the day's first activity
    assert any("(attend " in ln for ln in lines) and any("(bingo " in ln for ln in lines)
    assert all(ln.endswith("]") for ln in lines)


def test_export_pddl_easy_is_labelled_and_refuses_a_plan_that_does_not_fit(
    paper_plan: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["export-pddl", str(PAPER), "-o", str(tmp_path), "--encoding", "easy"]) == 0
    assert "EASIER than what timelines solves" in (tmp_path / "domain.pddl").read_text()
    code = main(
        [
            "export-pddl",
            str(PAPER),
            "-o",
            str(tmp_path / "x"),
            "--encoding",
            "easy",
            "--plan",
            str(paper_plan),
        ]
    )
    assert code == 2
    assert "does not fit the easy encoding" in capsys.readouterr().err


def test_plan_with_an_unknown_engine_is_bad_input(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", str(MICRO), "--engine", "nosuch"]) == 2
    err = capsys.readouterr().err
    assert "unknown engine 'nosuch'" in err and "timelines, tamer" in err
    assert "installed peers:" in err


def _info(status: str, solved: bool) -> PeerInfo:
    return PeerInfo("fake", "faithful", status, solved, 0.5, 1.0)


def test_a_peer_without_a_plan_exits_1(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    monkeypatch.setattr(
        domain.peers, "plan_with_peer", lambda *a, **k: (None, _info("TIMEOUT", False))
    )
    assert main(["plan", str(MICRO), "--engine", "fake"]) == 1
    assert "peer fake (faithful encoding) found no plan" in capsys.readouterr().err


def test_an_invalid_peer_plan_exits_3_and_says_whose_it_is(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    good = plan_day(load_scenario(MICRO), time_limit=5).plan
    bad: dict[str, Any] = json.loads(json.dumps(good))
    bad["activities"] = [a for a in bad["activities"] if a["kind"] != "move"]
    monkeypatch.setattr(
        domain.peers, "plan_with_peer", lambda *a, **k: (bad, _info("SOLVED_SATISFICING", True))
    )
    out = tmp_path / "plan.json"
    assert main(["plan", str(MICRO), "--engine", "fake", "-o", str(out)]) == 3
    err = capsys.readouterr().err
    assert "the plan of peer fake" in err and "not timelines'" in err
    assert not out.exists()


def test_a_valid_peer_plan_is_written(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    plan = plan_day(load_scenario(MICRO), time_limit=5).plan
    plan["planner"] = {"engine": "fake", "time_s": 0.5, "nodes": "n/a", "backtracks": "n/a"}
    monkeypatch.setattr(
        domain.peers, "plan_with_peer", lambda *a, **k: (plan, _info("SOLVED_SATISFICING", True))
    )
    out = tmp_path / "plan.json"
    assert main(["plan", str(MICRO), "--engine", "fake", "-o", str(out)]) == 0
    assert json.loads(out.read_text())["planner"]["engine"] == "fake"
    assert "planned by peer fake" in capsys.readouterr().out


def test_planner_for_ours_and_unknown() -> None:
    plan = domain.peers.planner_for("timelines")(load_scenario(MICRO), time_limit=5)
    assert plan["unscheduled"] == []
    with pytest.raises(domain.peers.PeerError, match="unknown engine"):
        domain.peers.planner_for("nosuch")


def test_available_peers_gives_a_note_for_each_missing_one() -> None:
    for name, why in domain.peers.available_peers().items():
        assert why is None or "timelines-planner[peers]" in why or "ships no runnable" in why, name
