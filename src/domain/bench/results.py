"""The results file: a run's records with what is needed to read and compare them.

``{"format": FORMAT, "meta": {...}, "records": [...]}``: ``meta`` holds the date, the
revision (git commit when run from a checkout, else the version), the machine (CPU
count, load average at the start and end), Python, the command line, the options, and
which contenders ran here or why not.  :func:`comparable` strips a record of what
measures time, so two runs of the same tasks compare equal wherever they ran.
"""

from __future__ import annotations

import datetime
import importlib.metadata
import json
import os
import platform
import subprocess
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from .measure import TIMING_FIELDS

__all__ = [
    "FORMAT",
    "ResultsError",
    "comparable",
    "environment",
    "load_results",
    "record_key",
    "results_document",
]

#: The format tag of a results file (a later incompatible format gets a new number).
FORMAT = "timelines-bench/1"


class ResultsError(ValueError):
    """A file that is not a results file of ``timelines bench``."""


def record_key(record: Mapping[str, Any]) -> str:
    """What identifies a record across runs: suite/day[/kind]/planner (and seed if the
    day name does not carry it)."""
    parts = [record["suite"], record["day"]]
    if record.get("kind"):
        parts.append(record["kind"])
    if record["suite"] == "scenarios" and record.get("seed") is not None:
        parts.append(f"seed{record['seed']}")
    return "/".join([*parts, record["planner"]])


def comparable(record: Mapping[str, Any]) -> dict[str, Any]:
    """``record`` without its timing fields (and the traceback of a crash)."""
    return {k: v for k, v in record.items() if k not in TIMING_FIELDS and k != "traceback"}


def _git_commit() -> str | None:
    here = Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "-C", str(here), "rev-parse", "--short=7", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return None
    dirty = subprocess.run(
        ["git", "-C", str(here), "status", "--porcelain", "--untracked-files=no"],
        capture_output=True,
        text=True,
        timeout=5,
        check=False,
    )
    commit = out.stdout.strip()
    return None if out.returncode else commit + ("+dirty" if dirty.stdout.strip() else "")


def _load() -> float | None:
    try:
        return round(os.getloadavg()[0], 2)
    except OSError:
        return None


def _version() -> str:
    try:
        return importlib.metadata.version("timelines-planner")
    except importlib.metadata.PackageNotFoundError:
        import timelines

        return str(timelines.__version__)


def environment() -> dict[str, Any]:
    """The machine and revision, at the start of a run."""
    return {
        "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"),
        "commit": _git_commit(),
        "version": _version(),
        "python": platform.python_version(),
        "machine": f"{platform.system()} {platform.machine()}",
        "cpus": os.cpu_count(),
        "load_start": _load(),
    }


def results_document(
    records: Sequence[Mapping[str, Any]], meta: Mapping[str, Any]
) -> dict[str, Any]:
    """The results file's content; the load average at the end is added to ``meta``."""
    return {"format": FORMAT, "meta": {**meta, "load_end": _load()}, "records": list(records)}


def load_results(path: str | Path) -> dict[str, Any]:
    """A results file (or a folder holding ``results.json``), checked for its format."""
    p = Path(path)
    if p.is_dir():
        p = p / "results.json"
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except OSError as err:
        raise ResultsError(f"{p}: cannot read ({err.strerror or err})") from err
    except ValueError as err:
        raise ResultsError(f"{p}: not JSON ({err})") from err
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise ResultsError(
            f'{p}: not a results file of timelines bench (no "format": "{FORMAT}"); '
            "give the results.json a run wrote"
        )
    if not isinstance(doc.get("records"), list):
        raise ResultsError(f'{p}: "records" is not a list')
    return doc
