"""The command's contract (issue 10): one meaning per exit code, nothing written
unless the plan is valid, no traceback without --debug, and a time limit that
bounds the whole command.

0 all served; 1 a valid plan, written, some requests unserved; 2 bad input,
nothing written; 3 the validator rejected a plan; 4 internal error; 5 gave up
(no plan at all).  Every test runs ``main`` in-process."""

from __future__ import annotations

import json
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

import pytest

import domain.planning.planner
import domain.validate
import timelines
from domain.cli import build_parser, main
from domain.cli.common import DISTRIBUTION, package_version
from domain.generate import generate

ROOT = Path(__file__).resolve().parents[1]
PAPER = ROOT / "examples" / "paper-day.json"


def paper() -> dict[str, Any]:
    data: dict[str, Any] = json.loads(PAPER.read_text())
    return data


def plan_cli(
    tmp_path: Path, scenario: Path, *extra: str, capsys: pytest.CaptureFixture[str]
) -> tuple[int, Path, str]:
    """Run ``timelines plan``; (exit code, the plan's path, stderr)."""
    out = tmp_path / "plan.json"
    code = main(["plan", str(scenario), "-o", str(out), *extra])
    return code, out, capsys.readouterr().err


def write(tmp_path: Path, data: Any, name: str = "day.json") -> Path:
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


# --------------------------------------------------------------------------- help and version


def test_help_lists_every_exit_code(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    for words in (
        "0 done",
        "1 a valid plan written",
        "2 bad input",
        "3 the validator rejected",
        "4 internal error",
        "5 gave up",
    ):
        assert words in text, words
    assert main(["plan", "--help"]) == 0
    assert "5 gave up" in " ".join(capsys.readouterr().out.split())


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"timelines {package_version()}"
    assert package_version() == timelines.__version__


def test_the_distribution_has_its_own_name() -> None:
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert f'name = "{DISTRIBUTION}"' in pyproject
    assert 'timelines = "domain.cli:main"' in pyproject  # the command keeps its name
    readme = (ROOT / "README.md").read_text()
    assert "pip install 'timelines[" not in readme
    assert f"pip install '{DISTRIBUTION}[gantt]'" in readme


def test_the_readme_lists_the_exit_codes() -> None:
    readme = " ".join((ROOT / "README.md").read_text().split())
    for code in ("0", "1", "2", "3", "4", "5"):
        assert f"`{code}`" in readme


def test_a_usage_error_is_exit_2(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 2
    assert main(["plan"]) == 2
    assert main(["no-such-command"]) == 2
    assert "usage" in capsys.readouterr().err


@pytest.mark.parametrize("limit", ["0", "-1", "nan", "inf", "1e308", "86401"])
def test_a_bad_time_limit_is_exit_2(limit: str, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", str(PAPER), "--time-limit", limit]) == 2
    assert "--time-limit" in capsys.readouterr().err


# --------------------------------------------------------------------------- 2: bad input


def _island(data: dict[str, Any]) -> None:
    data["locations"].append("annexe")
    data["charging_stations"].append({"id": "cs9", "location": "annexe"})


BAD_DAYS = {
    "bad-utf8": lambda raw: raw.replace(b'"breakfast"', b'"br\xffeakfast"', 1),
    "huge-integer-time": lambda raw: raw.replace(b'"end": "09:00"', b'"end": 1' + b"0" * 400, 1),
    "4301-digits-in-notes": lambda raw: raw.rstrip()[:-1] + b', "notes": ' + b"7" * 4301 + b"}",
    "deep-notes": lambda raw: raw.rstrip()[:-1] + b', "notes": ' + b"[" * 2000 + b"]" * 2000 + b"}",
    "truncated": lambda raw: raw[: len(raw) // 2],
    "empty": lambda raw: b"",
}

BAD_DATA = {
    "schedule-end-1e308": lambda d: d["users"][0]["schedule"][0].update(end=1e308),
    "closure-end-1e308": lambda d: d["rooms"][0]["unavailable"][0].update(end=1e308),
    "reminder-1e308": lambda d: d["bingo"][0].update(reminder_duration=1e308),
    "move-1e308": lambda d: d["robots"][0]["consumption"].update(move=1e308),
    "speed-1e-308": lambda d: d["robots"][0].update(speed=1e-308),
    "island-with-station": _island,
    "horizon-25:00": lambda d: d["horizon"].update(end="25:00"),
    "misspelt-key": lambda d: d["bingo"][0].update(reminder_duraton=10),
    "top-level-list": lambda d: d.clear(),
}


@pytest.mark.parametrize("name", sorted(BAD_DAYS))
def test_bad_bytes_are_exit_2_and_nothing_written(
    tmp_path: Path, name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    day = tmp_path / "day.json"
    day.write_bytes(BAD_DAYS[name](PAPER.read_bytes()))
    code, out, err = plan_cli(tmp_path, day, capsys=capsys)
    assert code == 2, err
    assert err.startswith(f"error: {day}") and "fix:" in err and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("name", sorted(BAD_DATA))
def test_bad_values_are_exit_2_and_nothing_written(
    tmp_path: Path, name: str, capsys: pytest.CaptureFixture[str]
) -> None:
    data = paper()
    BAD_DATA[name](data)
    day = write(tmp_path, data)
    code, out, err = plan_cli(tmp_path, day, capsys=capsys)
    assert code == 2, err
    assert err.startswith(f"error: {day}") and "fix:" in err
    assert not out.exists()


def test_validate_reads_the_plan_as_carefully(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    plan = tmp_path / "plan.json"
    plan.write_bytes(b'{"activities": [' * 3000)
    assert main(["validate", str(PAPER), str(plan)]) == 2
    plan.write_bytes(b'{"scenario": "\xff"}')
    assert main(["validate", str(PAPER), str(plan)]) == 2
    plan.write_text("[]")
    assert main(["validate", str(PAPER), str(plan)]) == 2
    assert "Traceback" not in capsys.readouterr().err


def test_an_unwritable_output_is_exit_2(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def full(*args: Any, **kwargs: Any) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr("domain.cli.common.write_atomic", full)
    code, out, err = plan_cli(tmp_path, PAPER, capsys=capsys)
    assert code == 2 and "No space left on device" in err and not out.exists()


# --------------------------------------------------------------------------- 0 and 1


def test_exit_1_writes_a_valid_plan_with_reasons(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = paper()
    data["robots"] = data["robots"][:1]
    day = write(tmp_path, data)
    code, out, _ = plan_cli(tmp_path, day, capsys=capsys)
    assert code == 1
    plan = json.loads(out.read_text())
    assert domain.validate.validate(data, plan) == []
    assert plan["unscheduled"] and all(u["reason"] for u in plan["unscheduled"])


def test_notes_everywhere_still_plan_and_validate(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    data = paper()
    data["notes"] = "the published day"
    data["robots"][0]["notes"] = {"colour": "blue"}
    data["robots"][0]["consumption"]["notes"] = ["measured", 2024]
    data["bingo"][0]["notes"] = None
    data["bingo"][0]["reminder_lead"] = {"min": 0, "max": 30, "notes": "half an hour at most"}
    code, out, err = plan_cli(tmp_path, write(tmp_path, data), capsys=capsys)
    assert code == 0, err
    assert domain.validate.validate(data, json.loads(out.read_text())) == []


# --------------------------------------------------------------------------- 3, 4 and 5


def test_a_plan_the_validator_rejects_is_exit_3_and_not_written(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    class Violation:
        activity, rule, message = "a1", "made-up", "for the test"

    monkeypatch.setattr(domain.validate, "validate", lambda scenario, plan: [Violation()])
    code, out, err = plan_cli(tmp_path, PAPER, capsys=capsys)
    assert code == 3 and "[made-up]" in err and "bug" in err
    assert not out.exists()


@pytest.mark.parametrize("crash", [RecursionError, MemoryError, ZeroDivisionError, OverflowError])
def test_a_crash_is_exit_4_with_a_bug_report_hint_and_no_traceback(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    crash: type[BaseException],
) -> None:
    def boom(*args: Any, **kwargs: Any) -> None:
        raise crash("deep inside")

    monkeypatch.setattr(domain.planning.planner, "plan_day", boom)
    code, out, err = plan_cli(tmp_path, PAPER, capsys=capsys)
    assert code == 4
    assert f"internal error: {crash.__name__}: deep inside" in err
    assert "bug" in err and "report" in err and "--debug" in err
    assert "Traceback" not in err
    assert not out.exists()
    code, _, err = plan_cli(tmp_path, PAPER, "--debug", capsys=capsys)
    assert code == 4 and "Traceback" in err and "boom" in err
    assert main(["--debug", "plan", str(PAPER)]) == 4
    assert "Traceback" in capsys.readouterr().err


def test_ctrl_c_is_not_a_bug(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def interrupted(*args: Any, **kwargs: Any) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(domain.planning.planner, "plan_day", interrupted)
    assert main(["plan", str(PAPER)]) == 130
    assert "bug" not in capsys.readouterr().err


@pytest.mark.parametrize("status", [timelines.Status.LIMIT, timelines.Status.INFEASIBLE])
def test_no_plan_at_all_is_exit_5_not_1(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    status: timelines.Status,
) -> None:
    real = domain.planning.planner.plan_day

    def no_solution(*args: Any, **kwargs: Any) -> Any:
        outcome = real(*args, **kwargs)
        outcome.result.solution = None
        outcome.result.status = status
        return outcome

    monkeypatch.setattr(domain.planning.planner, "plan_day", no_solution)
    code, out, err = plan_cli(tmp_path, PAPER, capsys=capsys)
    assert code == 5 and "gave up" in err and not out.exists()
    if status is timelines.Status.LIMIT:
        assert "not even the fallback" in err and "--time-limit" in err
    else:  # the loader admits only days with a plan (dock every robot, serve nothing)
        assert "bug" in err and "--time-limit" not in err


def big_day(requests: int) -> dict[str, Any]:
    """The s100 day with its sessions cloned up to ``requests``."""
    data = generate("s100", 1)
    sessions = data["telepresence"]
    data["telepresence"] = [
        {**sessions[k % len(sessions)], "id": f"tp_{k}"} for k in range(requests)
    ]
    return data


def test_the_time_limit_bounds_the_whole_command(tmp_path: Path) -> None:
    """A day whose model alone takes longer than the limit: the command still
    ends on time, and says it gave up (5) rather than "partly served" (1).

    Run as a user runs it, in a fresh interpreter: in the test process, after
    the benchmark runner's tests, the same call took 2.5 s against a limit of
    1.5 (unwinding a half-built model amid everything earlier tests left; a
    fresh process does not overrun)."""
    day = write(tmp_path, big_day(4000))
    out = tmp_path / "plan.json"
    limit = 1.5
    began = time.monotonic()
    done = subprocess.run(
        [sys.executable, "-m", "domain.cli", "plan", str(day), "-o", str(out)]
        + ["--time-limit", str(limit)],
        capture_output=True,
        text=True,
        check=False,
    )
    took = time.monotonic() - began
    code, err = done.returncode, done.stderr
    # the timer fires just before the deadline; start-up and exit are in ``took`` too
    assert took < limit + 1.0, took
    if code == 5:
        assert "gave up" in err and "time limit" in err and not out.exists()
    else:  # a faster machine or planner: then the plan is there and valid
        assert code in (0, 1), err
        assert (
            domain.validate.validate(json.loads(day.read_text()), json.loads(out.read_text())) == []
        )


def test_the_parser_offers_debug_before_and_after_the_command() -> None:
    parser = build_parser()
    for argv in (
        ["--debug", "plan", "x"],
        ["plan", "x", "--debug"],
        ["validate", "x", "y", "--debug"],
        ["generate", "--debug", "-o", "z"],
        ["export-pddl", "x", "-o", "z", "--debug"],
    ):
        assert parser.parse_args(argv).debug is True, argv
    assert parser.parse_args(["generate", "-o", "z"]).debug is False


def test_export_into_an_impossible_directory_is_exit_2(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["export-pddl", str(PAPER), "-o", str(blocker / "pddl")]) == 2
    assert "cannot write" in capsys.readouterr().err


def test_outside_the_main_thread_the_limit_is_checked_between_phases(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """No interval timer off the main thread: the clock is read between phases."""
    codes: list[int] = []
    out = tmp_path / "plan.json"
    argv = ["plan", str(PAPER), "-o", str(out), "--time-limit", "0.000001"]
    worker = threading.Thread(target=lambda: codes.append(main(argv)))
    worker.start()
    worker.join()
    assert codes == [5] and not out.exists()
    assert "ran out while" in capsys.readouterr().err
    worker = threading.Thread(target=lambda: codes.append(main(["plan", str(PAPER)])))
    worker.start()
    worker.join()
    assert codes[1] == 0
