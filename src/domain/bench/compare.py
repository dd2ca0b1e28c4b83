"""Two results files side by side: what got worse from A to B (two revisions, say).

Records are matched by :func:`~.results.record_key`.  For each pair:

* validity -- solved, every request served, valid, VAL, an executed day's requests all
  done, no crash: any of these lost is a regression (and gained an improvement);
* time -- ``time_s`` slower by more than ``time_tolerance`` (a share) *and* by more
  than ``min_time`` seconds (so millisecond noise on a shared machine is not flagged);
  for the STN micro-benchmarks, ``add_median_us`` by more than the share alone;
* quality -- fewer requests served, travel longer by more than ``quality_tolerance``
  (a share, and at least half a minute), the smallest slack shorter by as much.

Per suite and planner, the median time over the matched days is compared the same way
(a regression of the typical day even where no single day crosses the line).  Nodes
and backtracks that grow are reported, not flagged: they explain a time.
"""

from __future__ import annotations

import statistics
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

from .results import record_key

__all__ = ["Comparison", "Finding", "compare"]

Record = Mapping[str, Any]

#: Boolean fields that must not be lost, with what they mean.
KEPT = (
    ("solved", "solved"),
    ("all_served", "every request served"),
    ("valid", "valid"),
    ("val", "VAL accepts our plan"),
    ("all_done", "every request done"),
)


@dataclass(frozen=True)
class Finding:
    """One difference: ``kind`` is validity, time, quality or info; ``regression`` says
    whether it got worse (``False``: better, or just worth a note)."""

    key: str
    kind: str
    text: str
    regression: bool


@dataclass
class Comparison:
    findings: list[Finding] = field(default_factory=list)
    matched: int = 0
    only_a: list[str] = field(default_factory=list)
    only_b: list[str] = field(default_factory=list)

    @property
    def regressions(self) -> list[Finding]:
        return [f for f in self.findings if f.regression]


def _validity(key: str, a: Record, b: Record) -> list[Finding]:
    out = []
    for name, meaning in KEPT:
        if a.get(name) is True and b.get(name) is not True:
            out.append(Finding(key, "validity", f"no longer {meaning} ({b.get(name)})", True))
        elif a.get(name) is False and b.get(name) is True:
            out.append(Finding(key, "validity", f"now {meaning}", False))
    if "error" in b and "error" not in a:
        out.append(Finding(key, "validity", f"now crashes: {b['error']}", True))
    elif "error" in a and "error" not in b:
        out.append(Finding(key, "validity", "no longer crashes", False))
    return out


def _slower(a: float, b: float, share: float, floor: float) -> bool:
    return b > a * (1 + share) and b - a > floor


def _time(key: str, a: Record, b: Record, share: float, floor: float) -> list[Finding]:
    field_, unit, least = (
        ("add_median_us", "µs", 0.0) if "add_median_us" in a else ("time_s", "s", floor)
    )
    ta, tb = a.get(field_), b.get(field_)
    if not isinstance(ta, (int, float)) or not isinstance(tb, (int, float)) or ta <= 0:
        return []
    text = f"{field_} {ta:.4g} -> {tb:.4g} {unit} (x{tb / ta:.2f})"
    if _slower(ta, tb, share, least):
        return [Finding(key, "time", "slower: " + text, True)]
    if _slower(tb, ta, share, least):
        return [Finding(key, "time", "faster: " + text, False)]
    return []


def _quality(key: str, a: Record, b: Record, share: float) -> list[Finding]:
    out = []
    sa, sb = a.get("served"), b.get("served")
    if isinstance(sa, int) and isinstance(sb, int) and sb != sa:
        out.append(Finding(key, "quality", f"served {sa} -> {sb}", sb < sa))
    ta, tb = a.get("travel_min"), b.get("travel_min")
    if isinstance(ta, (int, float)) and isinstance(tb, (int, float)):
        if _slower(ta, tb, share, 0.5):
            out.append(Finding(key, "quality", f"travel {ta:.1f} -> {tb:.1f} min", True))
        elif _slower(tb, ta, share, 0.5):
            out.append(Finding(key, "quality", f"travel {ta:.1f} -> {tb:.1f} min", False))
    la, lb = a.get("min_slack_min"), b.get("min_slack_min")
    if (
        isinstance(la, (int, float))
        and isinstance(lb, (int, float))
        and la - lb > max(0.5, share * abs(la))
    ):
        out.append(Finding(key, "quality", f"min slack {la:.1f} -> {lb:.1f} min", True))
    for name in ("nodes", "backtracks"):
        na, nb = a.get(name), b.get(name)
        if isinstance(na, int) and isinstance(nb, int) and nb > na:
            out.append(Finding(key, "info", f"{name} {na} -> {nb}", False))
    return out


def _medians(pairs: list[tuple[Record, Record]], share: float, floor: float) -> list[Finding]:
    groups: dict[tuple[str, str], list[tuple[float, float]]] = {}
    for a, b in pairs:
        ta, tb = a.get("time_s"), b.get("time_s")
        if isinstance(ta, (int, float)) and isinstance(tb, (int, float)) and a["suite"] != "stn":
            groups.setdefault((a["suite"], a["planner"]), []).append((ta, tb))
    out = []
    for (suite, planner), ts in groups.items():
        ma, mb = statistics.median(t for t, _ in ts), statistics.median(t for _, t in ts)
        if ma > 0 and _slower(ma, mb, share, floor):
            text = f"median time over {len(ts)} days {ma:.4g} -> {mb:.4g} s (x{mb / ma:.2f})"
            out.append(Finding(f"{suite}/*/{planner}", "time", "slower: " + text, True))
    return out


def compare(
    a_doc: Mapping[str, Any],
    b_doc: Mapping[str, Any],
    *,
    time_tolerance: float = 0.25,
    min_time: float = 0.05,
    quality_tolerance: float = 0.05,
) -> Comparison:
    """What changed from results ``a_doc`` to results ``b_doc``."""
    a = {record_key(r): r for r in a_doc["records"]}
    b = {record_key(r): r for r in b_doc["records"]}
    result = Comparison(only_a=sorted(set(a) - set(b)), only_b=sorted(set(b) - set(a)))
    pairs = [(a[k], b[k]) for k in a if k in b]
    result.matched = len(pairs)
    for ra, rb in pairs:
        key = record_key(ra)
        result.findings += _validity(key, ra, rb)
        result.findings += _time(key, ra, rb, time_tolerance, min_time)
        result.findings += _quality(key, ra, rb, quality_tolerance)
    result.findings += _medians(pairs, time_tolerance, min_time)
    return result
