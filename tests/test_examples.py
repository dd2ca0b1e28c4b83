"""The example scripts run, exit 0, print what they promise, and plan validly.

Each script is run as a user would (a subprocess with ``PYTHONPATH=src``); the
planning examples are also imported so that their plans go through the
independent checker.
"""

from __future__ import annotations

import importlib.util
import itertools
import os
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest
from plan_checker import check_solution

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def run(script: str) -> subprocess.CompletedProcess[str]:
    """Run ``examples/script`` with the package on the path."""
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT / "src") + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run(
        [sys.executable, str(EXAMPLES / script)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )


def load(script: str) -> ModuleType:
    """Import an example as a module (without running its ``main``)."""
    spec = importlib.util.spec_from_file_location(f"example_{script[:-3]}", EXAMPLES / script)
    assert spec is not None and spec.loader is not None
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize(
    "script, expected",
    [
        (
            "rover.py",
            [
                "status solved",
                "drive(frm=base",
                "recharge()",
                "image(site=dune)",
                "send(data=panorama)",
                "during pass-",
                "dispatch window",
                "battery",
            ],
        ),
        (
            "jobshop.py",
            [
                "status solved",
                "== lathe",
                "== crew",
                "operate(job=gearbox",
                "job gearbox  done at",
                "dropped rush/1:lathe: ",
            ],
        ),
        (
            "stn_basics.py",
            [
                "7 timepoints",
                "meeting at 7:30 refused: a negative cycle of weight -70",
                "t(origin) - t(bus.start) <= -60",
                "after rollback to the checkpoint",
                "bus.start        [07:20, 08:20]",
            ],
        ),
    ],
)
def test_example_runs(script: str, expected: list[str]) -> None:
    proc = run(script)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    for text in expected:
        assert text in proc.stdout, f"{text!r} missing from the output of {script}:\n{proc.stdout}"


@pytest.mark.parametrize("script", ["rover.py", "jobshop.py"])
def test_example_plan_passes_the_checker(script: str) -> None:
    mod = load(script)
    problem, result = mod.plan()
    assert result.solved, result.explanation
    assert check_solution(problem, result.solution) == []


def test_rover_semantics() -> None:
    """The panorama is taken before it is sent, and sent inside an orbiter pass."""
    mod = load("rover.py")
    _, result = mod.plan()
    sol = result.solution
    image, send = sol.token("panorama-dune"), sol.token("downlink-panorama")
    assert image.end <= send.start
    assert any(s <= send.start and send.end <= e for s, e in mod.PASSES.values())
    assert any(t.value.name == "recharge" for t in sol.timelines["rover"])


def test_jobshop_semantics() -> None:
    """Operations of a job run in order, at most two at once, the rush job dropped."""
    mod = load("jobshop.py")
    _, result = mod.plan()
    sol = result.solution
    assert [name for name, _ in sol.dropped] == ["rush/1:lathe"]
    for job, (_, deadline, optional, ops) in mod.JOBS.items():
        if optional:
            continue
        toks = [sol.token(f"{job}/{k}:{m}") for k, (m, _) in enumerate(ops)]
        assert all(a.end <= b.start for a, b in itertools.pairwise(toks))
        assert toks[-1].end <= deadline
