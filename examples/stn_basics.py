#!/usr/bin/env python3
"""The simple temporal network (``timelines.STN``) on its own.

A morning of three activities: breakfast, a bus ride and a meeting.  Each
activity is a start and an end *timepoint*; constraints ``lo <= t(v) - t(u)
<= hi`` give durations, orderings and deadlines (constraints to the origin,
timepoint 0 = 7:00).  The script prints the earliest/latest times the network
implies, a distance query, what happens when a constraint would make the
network inconsistent (the negative cycle that proves it), and how a checkpoint
and a rollback undo a tentative change.

Run:  PYTHONPATH=src python examples/stn_basics.py
"""

from __future__ import annotations

import math
import sys

from timelines import STN, Inconsistent

INF = math.inf


def clock(minutes: float) -> str:
    """Minutes after 7:00 as a wall-clock time (or +-inf)."""
    if minutes in (INF, -INF):
        return "   -inf" if minutes < 0 else "    inf"
    m = int(minutes) + 7 * 60
    return f"{m // 60:02d}:{m % 60:02d}"


def show(stn: STN, points: dict[str, int], title: str) -> None:
    """Print each timepoint's window [earliest, latest]."""
    print(f"-- {title}")
    for name, tp in points.items():
        print(f"   {name:16s} [{clock(stn.earliest(tp))}, {clock(stn.latest(tp))}]")


def main() -> int:
    """Build the morning, query it, break it, undo it."""
    stn = STN()
    o = stn.origin
    points: dict[str, int] = {}
    for act in ("breakfast", "bus", "meeting"):
        for end in ("start", "end"):
            points[f"{act}.{end}"] = stn.add_timepoint(f"{act}.{end}")
    tp = points.__getitem__
    # durations
    stn.add_constraint(tp("breakfast.start"), tp("breakfast.end"), 15, 30)
    stn.add_constraint(tp("bus.start"), tp("bus.end"), 40, 50)
    stn.add_constraint(tp("meeting.start"), tp("meeting.end"), 60, 60)
    # order: breakfast, then a 5-10 minute walk to the bus, then the meeting
    stn.add_constraint(tp("breakfast.end"), tp("bus.start"), 5, 10)
    stn.add_constraint(tp("bus.end"), tp("meeting.start"), 0, INF)
    # bounds: up at 7:00 at the earliest, the meeting starts at 9:00 at the latest
    stn.add_constraint(o, tp("breakfast.start"), 0, INF)
    stn.add_constraint(o, tp("meeting.start"), -INF, 120)
    print(f"{stn.num_timepoints} timepoints (origin included)")
    show(stn, points, "the morning")
    d = stn.distance(tp("breakfast.start"), tp("meeting.start"))
    print(f"   breakfast.start -> meeting.start: at most {d} minutes apart")

    # A tentative change under a checkpoint: the bus leaves at 8:00 sharp.
    mark = stn.checkpoint()
    stn.add_constraint(o, tp("bus.start"), 60, 60)
    show(stn, points, "with the bus at 8:00 (tentative)")

    # Now a meeting at 7:30 would be impossible: the STN refuses, naming the cycle.
    try:
        stn.add_constraint(o, tp("meeting.start"), 30, 30)
    except Inconsistent as err:
        total = sum(w for _, _, w in err.cycle)
        print(f"-- meeting at 7:30 refused: a negative cycle of weight {total}")
        for u, v, w in err.cycle:
            print(f"   t({err.names[v]}) - t({err.names[u]}) <= {w}")
    show(stn, points, "unchanged by the refused constraint")

    stn.rollback(mark)
    show(stn, points, "after rollback to the checkpoint")

    dist = stn.apsp()
    print(f"-- all-pairs distances: {dist.shape[0]}x{dist.shape[1]} matrix; "
          f"latest bus.end is {clock(dist[o, tp('bus.end')])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
