"""``timelines bench``: the plan metrics, the per-day measurement, the runner (in this
process, in a pool, on a Dask LocalCluster: the same records), fake peers that fail
and that cheat, the outputs, compare, and the CLI's options."""

from __future__ import annotations

import copy
import json
import random
from pathlib import Path
from typing import Any

import pytest

from domain.bench import (
    Options,
    comparable,
    compare,
    contenders,
    load_results,
    record_key,
    run_task,
    run_tasks,
    suite_tasks,
)
from domain.bench.aim import KINDS, aimed_disturbance
from domain.bench.metrics import idle_minutes, min_slack_minutes, plan_metrics, travel_minutes
from domain.bench.results import FORMAT
from domain.bench.suites import scale_presets, scenario_days
from domain.bench.summary import growth, peer_table, planner_table
from domain.cli import main
from domain.generate import PRESETS, generate
from domain.planning.planner import plan_day
from domain.scenario import load_scenario, parse_scenario

HERE = Path(__file__).parent
TINY = HERE / "data" / "tiny-day.json"
FAIL, CHEAT = "py:bench_fakes:failing", "py:bench_fakes:invalid"


def _tiny_days(folder: Path) -> Path:
    """Two tiny days in ``folder``: the test day, and the same floor with the session's
    window an hour later."""
    raw = json.loads(TINY.read_text())
    (folder / "tiny-a.json").write_text(json.dumps(raw))
    other = copy.deepcopy(raw)
    other["name"] = "tiny-b"
    other["telepresence"][0]["windows"] = [{"start": "10:00", "end": "12:00"}]
    (folder / "tiny-b.json").write_text(json.dumps(other))
    return folder


def _tasks(folder: Path, planners: tuple[str, ...]) -> list[dict[str, Any]]:
    opts = Options(planners=planners, time_limit=5.0)
    return scenario_days(_tiny_days(folder), opts, lambda p: json.loads(Path(p).read_text()))


# -- metrics ---------------------------------------------------------------------------


def _act(kind: str, robot: str, start: float, end: float, **more: Any) -> dict[str, Any]:
    return {"kind": kind, "robot": robot, "start": start, "end": end, **more}


def test_metrics_of_a_plan_by_hand() -> None:
    scenario = load_scenario(TINY)  # horizon 08:00-13:00 (300 min), robots A and B
    plan = {
        "activities": [
            _act("move", "A", 540, 545),
            _act("telepresence", "A", 545, 575, session="tp_1", latest_start=560),
            _act("move", "A", 575, 578.5),
            _act("move", "B", 600, 602),
            _act("bingo", "B", 610, 670, game="bingo_1", latest_start=617),
            _act("recharge", "B", 700, 770),
        ]
    }
    assert travel_minutes(plan) == pytest.approx(10.5)
    busy = (5 + 30 + 3.5) + (2 + 60 + 70)
    assert idle_minutes(plan, scenario) == pytest.approx(2 * 300 - busy)
    assert min_slack_minutes(plan, scenario) == pytest.approx(7.0)
    assert plan_metrics(plan, scenario)["travel_min"] == 10.5


def test_slack_counts_only_activities_with_fixed_windows() -> None:
    scenario = load_scenario(TINY)
    no_window = {"activities": [_act("remind", "A", 600, 602, latest_start=600)]}
    assert min_slack_minutes(no_window, scenario) is None
    assert idle_minutes({"activities": []}, scenario) == 600
    clipped = {"activities": [_act("move", "A", 400, 2000)]}  # beyond the horizon
    assert idle_minutes(clipped, scenario) == 300


def test_metrics_of_a_real_plan_agree_with_its_activities() -> None:
    scenario = parse_scenario(generate("paper", 2))
    plan = plan_day(scenario).plan
    moves = [a for a in plan["activities"] if a["kind"] == "move"]
    assert travel_minutes(plan) == pytest.approx(sum(a["end"] - a["start"] for a in moves))
    slack = min_slack_minutes(plan, scenario)
    assert slack is not None and slack >= 0
    assert 0 < idle_minutes(plan, scenario) < 3 * 720


# -- the runner on two tiny days, with fake peers ---------------------------------------


def test_runner_on_two_tiny_days_with_a_failing_and_a_cheating_peer(tmp_path: Path) -> None:
    records = run_tasks(_tasks(tmp_path, ("timelines", FAIL, CHEAT)))
    assert [(r["day"], r["planner"]) for r in records] == [
        (d, p) for d in ("tiny-a", "tiny-b") for p in ("timelines", FAIL, CHEAT)
    ]
    ours = [r for r in records if r["planner"] == "timelines"]
    assert all(r["solved"] and r["valid"] and r["all_served"] for r in ours)
    assert all(r["nodes"] > 0 and r["travel_min"] > 0 for r in ours)
    failed = [r for r in records if r["planner"] == FAIL]
    assert all(not r["solved"] and r["valid"] is None and r["status"] == "NO_PLAN" for r in failed)
    cheats = [r for r in records if r["planner"] == CHEAT]
    assert all(r["solved"] and r["valid"] is False and r["violations"] for r in cheats)
    table = peer_table(records)
    rows = {row[1]: row for row in table.rows}
    assert rows[FAIL][3] == "0/2" and rows[FAIL][7].startswith("2 (tiny-a, tiny-b")
    assert rows[CHEAT][4] == "0/2" and rows[CHEAT][7].startswith("2")
    success = {row[1]: row[6] for row in planner_table(records).rows}
    assert success == {"timelines": "100%", FAIL: "0%", CHEAT: "0%"}


def test_a_crashing_contender_is_a_result_not_a_crash(tmp_path: Path) -> None:
    (record,) = [r for r in run_tasks(_tasks(tmp_path, ("py:bench_fakes:crashing",)))][:1]
    assert record["status"] == "ERROR" and "fell over" in record["message"]
    assert "error" not in record


def test_a_task_that_crashes_is_recorded() -> None:
    task = {
        "suite": "scenarios",
        "day": {"name": "broken", "scenario": {"name": 1}},
        "planner": "timelines",
        "time_limit": 1.0,
        "seed": None,
        "options": {},
    }
    record = run_task(task)
    assert "error" in record and record["day"] == "broken"


def test_jobs_give_the_records_of_a_run_in_this_process(tmp_path: Path) -> None:
    tasks = _tasks(tmp_path, ("timelines", CHEAT))
    here = [comparable(r) for r in run_tasks(tasks)]
    pooled = [comparable(r) for r in run_tasks(tasks, jobs=2)]
    assert pooled == here


@pytest.mark.cluster
def test_a_dask_local_cluster_gives_the_records_of_a_local_run(tmp_path: Path) -> None:
    distributed = pytest.importorskip(
        "distributed", reason="needs the [cluster] extra: pip install 'timelines-planner[cluster]'"
    )
    tasks = _tasks(tmp_path, ("timelines", FAIL)) + suite_tasks(["paper"], Options(seeds=2))
    local = [comparable(r) for r in run_tasks(tasks)]
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        seen: list[str] = []
        remote = run_tasks(
            tasks, cluster=cluster.scheduler_address, on_done=lambda r: seen.append(r["day"])
        )
    assert [comparable(r) for r in remote] == local
    assert sorted(seen) == sorted(r["day"] for r in local)


# -- suites ----------------------------------------------------------------------------


def test_suites_make_fixed_seeded_tasks() -> None:
    opts = Options(seeds=2, planners=("timelines", "cpsat"))
    paper = suite_tasks(["paper"], opts)
    assert [(t["day"]["name"], t["planner"]) for t in paper] == [
        ("paper-1", "timelines"),
        ("paper-1", "cpsat"),
        ("paper-2", "timelines"),
        ("paper-2", "cpsat"),
    ]
    assert paper == suite_tasks(["paper"], opts)
    assert json.loads(json.dumps(paper)) == paper
    assert scale_presets()[:3] == ["paper", "s40", "s100"]
    assert set(scale_presets()) == set(PRESETS)
    kinds = {t["options"]["kind"] for t in suite_tasks(["disturbances"], opts)}
    assert kinds == {*KINDS, "delays"}
    assert all(t["planner"] == "timelines" for t in suite_tasks(["disturbances", "stn"], opts))


def test_every_disturbance_kind_hits_the_plan_and_the_day_is_measured() -> None:
    raw = generate("paper", 3)
    scenario = parse_scenario(raw)
    plan = plan_day(scenario).plan
    for kind in KINDS:
        hit = aimed_disturbance(kind, scenario, plan, random.Random(kind))
        assert hit.to_spec().startswith(kind)
    with pytest.raises(ValueError, match="unknown disturbance"):
        aimed_disturbance("flood", scenario, plan, random.Random(0))
    task = suite_tasks(["disturbances"], Options(seeds=1))[0]
    record = run_task(task)
    assert record["kind"] == KINDS[0] and record["valid"] and record["replans"] >= 1
    assert record["latency_median_ms"] > 0 and record["spec"].startswith("blocked-corridor")


def test_stn_suite_records_the_micro_benchmark() -> None:
    task = suite_tasks(["stn"], Options(seeds=1))[0]
    record = run_task(task)
    assert record["size"]["timepoints"] == 200 and record["valid"]
    assert record["add_median_us"] > 0 and record["ratio_negcycle"] > 1


def test_growth_exponent_of_time_against_size() -> None:
    recs = [
        {
            "suite": "scale",
            "day": f"d{n}",
            "planner": "p",
            "size": {"residents": n},
            "time_s": 0.001 * n**2,
            "solved": True,
            "all_served": True,
            "valid": True,
        }
        for n in (10, 20, 40, 80)
    ]
    assert growth(recs)[("scale", "p")]["exponent"] == pytest.approx(2.0)


# -- contenders ------------------------------------------------------------------------


def test_missing_contenders_are_reported_not_imported(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(contenders, "_module_missing", lambda module: module != "domain")
    found = contenders.availability()
    assert found["timelines"] is None
    assert found["cpsat"].startswith("not installed")
    assert found["val"].startswith("not installed")
    with pytest.raises(contenders.ContenderError, match="cpsat.*not installed"):
        contenders.check_contender("cpsat")
    with pytest.raises(contenders.ContenderError, match="unknown planner"):
        contenders.check_contender("nosuchplanner")
    assert contenders.installed_others() == []


def test_python_contender_spec_is_checked() -> None:
    contenders.check_contender(FAIL)
    with pytest.raises(contenders.ContenderError, match="py:MODULE:FUNCTION"):
        contenders.check_contender("py:nofunction")
    with pytest.raises(contenders.ContenderError, match="cannot be imported"):
        contenders.check_contender("py:no_such_module_here:f")


# -- the CLI: a run, its files, compare --------------------------------------------------


def _bench(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, str]:
    code = main(["bench", *args])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_runs_the_users_days_and_writes_every_output(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    days = _tiny_days(tmp_path / "days" if (tmp_path / "days").mkdir() is None else tmp_path)
    out = tmp_path / "out"
    planners = f"timelines,{FAIL},{CHEAT}"
    code, text, err = _bench(
        ["--scenarios", str(days), "--planners", planners, "--time-limit", "5", "--out", str(out)],
        capsys,
    )
    assert code == 0, err
    assert "Planners" in text and "Peers against timelines" in text
    assert "[6/6]" in err  # the plain progress lines (no terminal here)
    doc = load_results(out)
    assert doc["format"] == FORMAT and len(doc["records"]) == 6
    assert doc["meta"]["command"].startswith("timelines bench --scenarios")
    summary = (out / "summary.md").read_text()
    assert "### Peers against timelines" in summary and "| tiny-b |" in summary
    pytest.importorskip("matplotlib")
    assert (out / "time.png").stat().st_size > 1000 and (out / "success.png").exists()


def _doc(records: list[dict[str, Any]]) -> dict[str, Any]:
    return {"format": FORMAT, "meta": {"commit": "x", "date": "today"}, "records": records}


def test_compare_flags_regressions_in_time_quality_and_validity() -> None:
    base = {
        "suite": "paper",
        "day": "paper-1",
        "planner": "timelines",
        "solved": True,
        "all_served": True,
        "valid": True,
        "served": 8,
        "time_s": 0.5,
        "travel_min": 70.0,
        "min_slack_min": 20.0,
        "nodes": 50,
    }
    same = compare(_doc([base]), _doc([dict(base, time_s=0.52)]))
    assert same.matched == 1 and not same.regressions
    worse = dict(base, valid=False, served=7, all_served=False, time_s=1.5, travel_min=90.0)
    found = compare(_doc([base]), _doc([worse]))
    kinds = {f.kind for f in found.regressions}
    assert kinds == {"validity", "time", "quality"}
    texts = " ".join(f.text for f in found.regressions)
    assert (
        "no longer valid" in texts and "travel 70.0 -> 90.0" in texts and "served 8 -> 7" in texts
    )
    noise = compare(_doc([dict(base, time_s=0.01)]), _doc([dict(base, time_s=0.03)]))
    assert not noise.regressions  # x3, but 20 ms: under --min-time
    better = compare(_doc([worse]), _doc([base]))
    assert not better.regressions and better.findings
    other = compare(_doc([base]), _doc([dict(base, day="paper-2")]))
    assert other.matched == 0 and other.only_a == [record_key(base)]


def test_cli_compare_exit_codes(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    base = {
        "suite": "paper",
        "day": "paper-1",
        "planner": "timelines",
        "valid": True,
        "solved": True,
        "time_s": 0.5,
    }
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps(_doc([base])))
    b.write_text(json.dumps(_doc([dict(base, valid=False)])))
    code, text, _ = _bench(["compare", str(a), str(a)], capsys)
    assert code == 0 and "no regression flagged" in text
    code, text, _ = _bench(["compare", str(a), str(b)], capsys)
    assert code == 1 and "REGRESSION validity paper/paper-1/timelines: no longer valid" in text
    d = tmp_path / "d.json"
    d.write_text(json.dumps(_doc([dict(base, day="paper-2")])))
    code, _, err = _bench(["compare", str(a), str(d)], capsys)
    assert code == 2 and "share no day" in err
    (tmp_path / "c.json").write_text("{}")
    code, _, err = _bench(["compare", str(a), str(tmp_path / "c.json")], capsys)
    assert code == 2 and "not a results file" in err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["papr"], "unknown suite 'papr' (did you mean paper?)"),
        (["--planners", "nosuch"], "--planners: unknown planner 'nosuch'"),
        (["--planners", "py:nofunction"], "py:MODULE:FUNCTION"),
        (["--time-limit", "0"], "--time-limit 0: give seconds above 0"),
        (["--seeds", "0"], "--seeds 0"),
        (["--jobs", "0"], "--jobs 0"),
        (["--cluster", "localhost"], "--cluster localhost: give the scheduler as tcp://HOST:PORT"),
        (["--cluster", "tcp://a:1", "--jobs", "2"], "--jobs and --cluster: give one"),
        (["--scenarios", "/no/such/dir"], "--scenarios /no/such/dir: give a directory"),
        (["--out", "/no/such/dir/out"], "--out /no/such/dir/out: directory"),
        (["--min-time", "1"], "--min-time is an option of compare"),
        (["compare", "a.json", "b.json", "--jobs", "2"], "--jobs is an option of a run"),
        (["compare", "a.json"], "compare takes two results files"),
    ],
)
def test_bad_options_exit_2_naming_the_option(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code, _, err = _bench(
        [
            *args,
            *([] if "--out" in args or args[0] == "compare" else ["--out", str(tmp_path / "o")]),
        ],
        capsys,
    )
    assert code == 2 and message in err, err


def test_an_unreachable_cluster_is_bad_input(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    pytest.importorskip("distributed", reason="needs the [cluster] extra")
    monkeypatch.setattr("domain.bench.runner.CONNECT_TIMEOUT", "1s")
    code, _, err = _bench(
        ["stn", "--seeds", "1", "--cluster", "tcp://127.0.0.1:9", "--no-progress"], capsys
    )
    assert code == 2 and "cannot reach a Dask scheduler" in err


# -- the real contenders, where they are installed (CI installs them once merged) ------


def _need(name: str) -> None:
    why = contenders.availability().get(name, f"{name}: not installed here")
    if why is not None:
        pytest.skip(f"{name} {why}")


def _tiny_task(planner: str, limit: float, **options: Any) -> dict[str, Any]:
    day = {"name": "tiny-day", "file": "tiny-day.json", "scenario": json.loads(TINY.read_text())}
    return {
        "suite": "scenarios",
        "day": day,
        "planner": planner,
        "time_limit": limit,
        "seed": None,
        "options": options,
    }


def test_val_accepts_our_plan_against_our_export() -> None:
    _need("val")
    record = run_task(_tiny_task("timelines", 5.0, val=True))
    assert record["valid"] and record["val"] is True, record.get("val_note")


def test_cpsat_is_measured_against_ours() -> None:
    _need("cpsat")
    record = run_task(_tiny_task("cpsat", 3.0, cpsat_workers=1))
    assert record["solved"] and record["valid"] and record["all_served"], record
    assert record["first_full_s"] is not None and record["first_travel_min"] is not None
    assert record["best_travel_min"] <= record["first_travel_min"] + 1e-6
    assert record["travel_min"] == pytest.approx(record["best_travel_min"], abs=0.01)


def test_a_real_peer_is_measured_within_the_time_limit() -> None:
    _need("tamer")
    record = run_task(_tiny_task("tamer", 2.0))
    assert "error" not in record and isinstance(record["solved"], bool)
    assert record["wall_s"] < 2.0 + 60  # the worker's start-up, the export and the grace
    assert (record["valid"] is None) == (not record["solved"])


def test_our_optimised_planner_is_a_contender() -> None:
    """``timelines+opt[:S]`` is ours with S seconds of the optimiser (default 0.5, as ``timelines plan``)."""
    from domain.bench import contenders

    assert contenders.optimise_seconds("timelines") == 0.0
    assert contenders.optimise_seconds("timelines+opt") == contenders.DEFAULT_OPTIMISE
    assert contenders.optimise_seconds("timelines+opt:1.5") == 1.5
    assert contenders.contender_kind("timelines+opt:1") == "ours"
    for bad in ("timelines+opt:x", "timelines+opt:-1", "timelines+opt:inf"):
        with pytest.raises(contenders.ContenderError, match="timelines\\+opt:S"):
            contenders.check_contender(bad)
