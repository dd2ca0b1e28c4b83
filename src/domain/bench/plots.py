"""PNG plots of a run (matplotlib, optional: the ``[bench]`` or ``[gantt]`` extra).

* ``time.png`` -- planning time against the size of the day (residents), log-log, one
  series per suite and planner (each successful day a dot, the median per size a
  line), the fitted growth exponent in the legend;
* ``success.png`` -- per planner, the share of days solved, served in full, valid,
  and all three (the success rate);
* ``stn.png`` -- the STN micro-benchmarks: µs per add and per rejected add against
  timepoints, log-log, with their exponents.

:func:`write_plots` returns the names of the files it wrote (none for an empty run).
"""

from __future__ import annotations

import io
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..outputs.files import write_atomic
from .summary import PLANNING_SUITES, fit_exponent, growth, success

__all__ = ["MATPLOTLIB_HINT", "have_matplotlib", "write_plots"]

Record = Mapping[str, Any]

MATPLOTLIB_HINT = "pip install 'timelines-planner[bench]'"


def have_matplotlib() -> bool:
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        return False
    return True


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(plt: Any, fig: Any, path: Path) -> None:
    """Write the figure as a PNG through the one atomic file writer."""
    buf = io.BytesIO()
    fig.tight_layout()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    write_atomic(path, buf.getvalue())


def _time_plot(records: Sequence[Record], path: Path) -> bool:
    grown = growth(records)
    if not any(g["points"] for g in grown.values()):
        return False
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for (suite, planner), g in sorted(grown.items()):
        days = [
            r
            for r in records
            if r["suite"] == suite and r["planner"] == planner and success(r) and r.get("time_s")
        ]
        exp = g["exponent"]
        label = f"{planner} ({suite})" + (f": t ~ n^{exp:.2f}" if exp is not None else "")
        line = ax.plot(*zip(*g["points"]), marker="o", label=label)[0] if g["points"] else None
        xs = [r["size"]["residents"] for r in days]
        ax.scatter(xs, [r["time_s"] for r in days], s=8, alpha=0.4, color=line and line.get_color())
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("residents in the day (log)")
    ax.set_ylabel("time to a plan, s (log)")
    ax.set_title("Planning time against the size of the day (successful days)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    _save(plt, fig, path)
    return True


def _success_plot(records: Sequence[Record], path: Path) -> bool:
    rs = [r for r in records if r["suite"] in PLANNING_SUITES]
    planners = list(dict.fromkeys(r["planner"] for r in rs))
    if not planners:
        return False
    plt = _pyplot()
    measures = (
        ("solved", lambda r: r.get("solved")),
        ("all served", lambda r: r.get("all_served")),
        ("valid", lambda r: r.get("valid")),
        ("success", success),
    )
    fig, ax = plt.subplots(figsize=(max(5, 1.4 * len(planners) + 2), 4))
    width = 0.8 / len(measures)
    for k, (name, test) in enumerate(measures):
        shares = []
        for p in planners:
            mine = [r for r in rs if r["planner"] == p]
            shares.append(100 * sum(bool(test(r)) for r in mine) / len(mine))
        ax.bar([i + (k - 1.5) * width for i in range(len(planners))], shares, width, label=name)
    ax.set_xticks(range(len(planners)))
    ax.set_xticklabels(planners, rotation=20)
    ax.set_ylim(0, 125)
    ax.set_yticks(range(0, 101, 20))
    ax.set_ylabel("% of days")
    ax.set_title("Success per planner (success: solved, all served and valid)")
    ax.legend(fontsize=8, ncol=4, loc="upper center")
    _save(plt, fig, path)
    return True


def _stn_plot(records: Sequence[Record], path: Path) -> bool:
    rs = sorted(
        (r for r in records if r["suite"] == "stn" and r.get("add_median_us")),
        key=lambda r: r["size"]["timepoints"],
    )
    if not rs:
        return False
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    for key, name in (("add_median_us", "add"), ("bad_add_median_us", "rejected add")):
        pts = [(r["size"]["timepoints"], r[key]) for r in rs if r.get(key)]
        exp = fit_exponent(pts)
        label = name + (f": ~ n^{exp:.2f}" if exp is not None and math.isfinite(exp) else "")
        ax.plot(*zip(*pts), marker="o", label=label)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("timepoints (log)")
    ax.set_ylabel("µs per call, median (log)")
    ax.set_title("STN: incremental add")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    _save(plt, fig, path)
    return True


def write_plots(records: Sequence[Record], folder: str | Path) -> list[str]:
    """Draw the plots that have data into ``folder``; the file names written."""
    out = Path(folder)
    drawn = []
    for name, draw in (("time.png", _time_plot), ("success.png", _success_plot)):
        if draw(records, out / name):
            drawn.append(name)
    if _stn_plot(records, out / "stn.png"):
        drawn.append("stn.png")
    return drawn
