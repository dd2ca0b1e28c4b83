"""One style for the whole tree: ``ruff check`` and ``ruff format --check`` pass on
``src`` and ``tests`` (the settings are pyproject.toml's ``[tool.ruff]``).

ruff comes with the ``[test]`` extra, pinned to a minor version so that a new
release's formatting cannot fail a clean checkout; without it the test is skipped."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _ruff() -> str:
    here = Path(sys.executable).with_name("ruff")
    found = str(here) if here.exists() else shutil.which("ruff")
    if found is None:
        pytest.skip("needs ruff from the [test] extra: pip install -e '.[test]'")
    return found


@pytest.mark.parametrize("args", [["check"], ["format", "--check"]], ids=["lint", "format"])
def test_src_and_tests_keep_the_style(args: list[str]) -> None:
    done = subprocess.run(
        [_ruff(), *args, "src", "tests"], cwd=ROOT, capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-1000:]
