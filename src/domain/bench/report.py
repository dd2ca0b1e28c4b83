"""A run's tables as terminal text and as a markdown summary.

:func:`terminal_text` is what ``timelines bench`` prints; :func:`markdown` is the
``summary.md`` it writes: how the run was made (date, revision, machine, command,
which contenders ran or why not), the tables of :mod:`.summary`, the plots, and every
day's figures.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

from .summary import Table, tables

__all__ = ["day_table", "markdown", "render", "terminal_text"]

Record = Mapping[str, Any]


def _right(cell: str) -> bool:
    return cell[:1].isdigit() or cell[:1] in "-." or cell.endswith("%")


def render(table: Table, *, markdown: bool = False) -> str:
    """``table`` as aligned text columns, or as a markdown pipe table."""
    if markdown:
        lines = [f"### {table.title}", "", "| " + " | ".join(table.headers) + " |"]
        lines.append("|" + "|".join("---" for _ in table.headers) + "|")
        lines += ["| " + " | ".join(c.replace("|", "/") for c in row) + " |" for row in table.rows]
        return "\n".join(lines + [""] + [f"{n}" for n in table.notes])
    grid = [table.headers, *table.rows]
    widths = [max(len(row[i]) for row in grid) for i in range(len(table.headers))]

    def line(row: Sequence[str]) -> str:
        cells = [c.rjust(w) if _right(c) else c.ljust(w) for c, w in zip(row, widths)]
        return "  ".join(cells).rstrip()

    out = [table.title, line(table.headers), "  ".join("-" * w for w in widths)]
    return "\n".join(out + [line(row) for row in table.rows])


def terminal_text(records: Sequence[Record]) -> str:
    """The tables for the terminal (notes are in the markdown summary)."""
    return "\n\n".join(render(t) for t in tables(records))


def _cell(x: Any) -> str:
    if x is None:
        return "-"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.4g}"
    return str(x)


#: The per-day columns of the markdown summary.
DAY_COLUMNS = (
    "suite", "day", "kind", "planner", "status", "solved", "all_served", "valid", "time_s",
    "nodes", "backtracks", "travel_min", "idle_min", "min_slack_min", "val", "replans",
    "latency_median_ms", "error",
)  # fmt: skip


def day_table(records: Sequence[Record]) -> Table:
    """Every record, one row (the columns any record has)."""
    cols = [c for c in DAY_COLUMNS if any(c in r for r in records)]
    rows = [[_cell(r.get(c)) for c in cols] for r in records]
    return Table("Every day", cols, rows)


def _meta_lines(meta: Mapping[str, Any]) -> list[str]:
    load = f"load average {meta.get('load_start')} at the start, {meta.get('load_end')} at the end"
    lines = [
        f"- when: {meta.get('date')}; revision `{meta.get('commit') or meta.get('version')}`",
        (
            f"- machine: {meta.get('machine')}, {meta.get('cpus')} CPUs, {load}; "
            f"Python {meta.get('python')}"
        ),
        f"- command: `{meta.get('command')}`",
        f"- where: {meta.get('where')}; time limit {meta.get('time_limit')} s per day",
    ]
    missing = {k: v for k, v in (meta.get("contenders") or {}).items() if v is not None}
    if missing:
        lines.append("- not run here: " + "; ".join(f"{k}: {v}" for k, v in missing.items()))
    return lines


def markdown(records: Sequence[Record], meta: Mapping[str, Any], plots: Sequence[str]) -> str:
    """The markdown summary of a run (``plots``: file names beside it)."""
    parts = ["# timelines bench", "", *_meta_lines(meta), ""]
    parts += [render(t, markdown=True) + "\n" for t in tables(records)]
    parts += [f"![{name}]({name})\n" for name in plots]
    parts.append(render(day_table(records), markdown=True))
    return "\n".join(parts) + "\n"
