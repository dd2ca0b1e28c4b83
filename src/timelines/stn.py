"""Simple temporal network with incremental consistency and chronological undo.

A timepoint ``v`` stands for an unknown time ``t(v)``; timepoint 0 is the origin.
A constraint ``lo <= t(v) - t(u) <= hi`` becomes two edges of the *distance
graph*: ``u -> v`` with weight ``hi`` and ``v -> u`` with weight ``-lo``.  The
network is consistent iff that graph has no negative cycle.

Three labels are kept up to date on every add (Cesta & Oddi 1996 style: only the
part of the network the new edge can reach is touched):

* ``_pot``: a feasible assignment (a potential).  The new edge ``u -> v`` is
  violated only if ``pot[v] > pot[u] + w``; then ``pot`` is lowered from ``v`` on
  and reaching ``u`` again proves a negative cycle through the new edge.  The
  potential also makes every reduced weight ``w + pot[a] - pot[b]`` non-negative,
  so the two bound propagations and :meth:`STN.distance` run Dijkstra.
* ``_lat[v] = d(origin, v)``: the latest time of ``v``.
* ``_ear[v] = d(v, origin)``: minus the earliest time of ``v``.

A new edge is rejected as soon as it would push some latest time below that
timepoint's earliest time (the new path there plus the earliest-time path back
to the origin is a negative cycle), so rejecting a constraint that cannot fit
costs the few labels it lowers plus the report of the cycle: it never floods
the network through the origin.

Every change to edges, bounds and the timepoint count is written on a trail;
:meth:`STN.rollback` pops it.  The potential is *not* trailed: a feasible
assignment of a network stays feasible once constraints are removed, so undo
costs one pop per bound or edge change.

A dispatcher reads the network through :meth:`STN.edges` (the distance graph)
and :meth:`STN.changed_since` (which bounds may have moved since a trail
position), besides the bounds themselves.

Complexity: an add costs O(k log k) where k is the number of timepoints whose
labels change (typically a handful in a planner); a rejected add the same for
the labels lowered before the first timepoint runs out of slack, plus a walk
along tight edges for the reported cycle; a rollback costs O(changes undone);
:meth:`STN.distance` is one Dijkstra, O(E + V log V) worst case;
:meth:`STN.apsp` is Floyd-Warshall in numpy, O(V^3) (meant for small networks).

numpy is imported only by :meth:`STN.apsp`: planning never needs it, and
importing it roughly doubled the start-up of the ``timelines`` command.
"""

from __future__ import annotations

import bisect
import heapq
import itertools
import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from .errors import TimelinesError

if TYPE_CHECKING:
    import numpy as np

INF = math.inf

# Trail record tags (small ints are cheaper to compare than strings).
_EDGE, _LAT, _EAR, _TP = 0, 1, 2, 3


class Inconsistent(TimelinesError):
    """Adding a constraint would create a negative cycle.

    ``cycle`` lists the distance-graph edges ``(u, v, w)`` on the cycle (each
    meaning ``t(v) - t(u) <= w``); their weights sum to a negative number and the
    first edge is the one that was being added.  ``names`` maps each timepoint on
    the cycle to its name.
    """

    def __init__(self, cycle: Sequence[tuple[int, int, float]], names: dict[int, str]):
        self.cycle = list(cycle)
        self.names = dict(names)
        super().__init__()

    def __str__(self) -> str:
        # spelt out only when read: a search rejects thousands of placements and
        # reads the message of few of them
        names = self.names
        total = sum(w for _, _, w in self.cycle)
        steps = ", ".join(f"t({names[v]}) - t({names[u]}) <= {_fmt(w)}" for u, v, w in self.cycle)
        return f"inconsistent temporal constraints (cycle of weight {_fmt(total)}): {steps}"


def _fmt(w: float) -> str:
    return str(int(w)) if w != INF and w != -INF and float(w).is_integer() else str(w)


@dataclass(frozen=True)
class Mark:
    """A checkpoint handed out by :meth:`STN.checkpoint`."""

    serial: int
    trail_length: int
    timepoints: int


def _serial(mark: Mark) -> int:
    return mark.serial


def _is_numpy(value: object, kind: str) -> bool:
    """Whether ``value`` is a numpy scalar of ``kind`` (``"floating"``, ``"integer"``).

    numpy is not imported for this: no numpy value exists before numpy is.
    """
    np = sys.modules.get("numpy")
    return np is not None and isinstance(value, getattr(np, kind))


def _check_bound(value: object, arg: str, allowed_inf: float) -> float:
    """Validate one bound: an int, or the one infinity allowed for it."""
    if isinstance(value, bool):
        raise TypeError(f"{arg} must be an int, not bool ({value!r})")
    if isinstance(value, int):
        return value
    if isinstance(value, float) or _is_numpy(value, "floating"):
        f = float(value)  # type: ignore[arg-type]
        if math.isnan(f):
            raise ValueError(
                f"{arg} is NaN; give an int or {'-' if allowed_inf < 0 else ''}math.inf"
            )
        if f == allowed_inf:
            return f
        if math.isinf(f):
            raise ValueError(f"{arg} = {f} is not allowed; only {allowed_inf} may bound this side")
        if f.is_integer():
            return int(f)
        raise TypeError(f"{arg} = {f} is not integral; the STN uses integer time units (round it)")
    if _is_numpy(value, "integer"):
        return int(value)  # type: ignore[call-overload]
    raise TypeError(f"{arg} must be an int, got {type(value).__name__}")


class STN:
    """A simple temporal network; see the module docstring."""

    def __init__(self) -> None:
        self._succ: list[dict[int, float]] = [{}]
        self._pred: list[dict[int, float]] = [{}]
        self._lat: list[float] = [0]
        self._ear: list[float] = [0]
        self._pot: list[float] = [0]
        self._names: list[str] = ["origin"]
        self._trail: list[tuple] = []
        self._marks: list[Mark] = []
        self._serial = 0

    # ------------------------------------------------------------------ build
    @property
    def origin(self) -> int:
        """The origin timepoint (time 0)."""
        return 0

    @property
    def num_timepoints(self) -> int:
        """Number of timepoints, the origin included."""
        return len(self._succ)

    @property
    def trail_length(self) -> int:
        """Number of changes recorded since the network was created."""
        return len(self._trail)

    def name(self, tp: int) -> str:
        """The name given to ``tp`` (``tp<N>`` when none was given)."""
        self._check_tp(tp, "tp")
        return self._names[tp]

    def add_timepoint(self, name: str | None = None) -> int:
        """Add an unconstrained timepoint and return its id. O(1)."""
        tp = len(self._succ)
        self._succ.append({})
        self._pred.append({})
        self._lat.append(INF)
        self._ear.append(INF)
        self._pot.append(0)
        self._names.append(name if name is not None else f"tp{tp}")
        self._trail.append((_TP,))
        return tp

    def add_constraint(self, u: int, v: int, lo: float, hi: float) -> None:
        """Post ``lo <= t(v) - t(u) <= hi``.

        Raises :class:`Inconsistent` (network unchanged) if that empties the
        network, ``ValueError``/``TypeError`` (network unchanged) on bad input.
        """
        n = len(self._succ)
        if not (type(u) is int and type(v) is int and 0 <= u < n and 0 <= v < n):
            self._check_tp(u, "u")  # slow path: a precise error, or a numpy int
            self._check_tp(v, "v")
            u, v = int(u), int(v)
        if type(lo) is not int:
            lo = _check_bound(lo, "lo", -INF)
        if type(hi) is not int:
            hi = _check_bound(hi, "hi", INF)
        if lo > hi:
            raise ValueError(f"lo = {lo} > hi = {hi} for t({self._names[v]}) - t({self._names[u]})")
        if u == v:
            if lo > 0 or hi < 0:
                w = hi if hi < 0 else -lo
                raise Inconsistent([(u, u, w)], {u: self._names[u]})
            return
        start = len(self._trail)
        try:
            if hi != INF:
                self._add_edge(u, v, hi)
            if lo != -INF:
                self._add_edge(v, u, -lo)
        except Inconsistent:
            self._undo_to(start)
            raise

    # ----------------------------------------------------------------- query
    def earliest(self, tp: int) -> float:
        """Tightest lower bound of ``t(tp) - t(origin)`` (``-inf`` if none). O(1)."""
        if type(tp) is not int or not 0 <= tp < len(self._ear):
            self._check_tp(tp, "tp")
        e = self._ear[tp]
        return -e if e != INF else -INF

    def latest(self, tp: int) -> float:
        """Tightest upper bound of ``t(tp) - t(origin)`` (``inf`` if none). O(1)."""
        if type(tp) is not int or not 0 <= tp < len(self._lat):
            self._check_tp(tp, "tp")
        return self._lat[tp]

    def distance(self, u: int, v: int) -> float:
        """Tightest implied upper bound on ``t(v) - t(u)``; ``inf`` if none.

        One Dijkstra from ``u`` over reduced weights, stopped at ``v``:
        O(E + V log V) worst case.
        """
        self._check_tp(u, "u")
        self._check_tp(v, "v")
        if u == v:
            return 0
        p, succ = self._p, self._succ
        pu, pv = p(u), p(v)
        dist: dict[int, float] = {u: 0}
        heap: list[tuple[float, int]] = [(0, u)]
        done: set[int] = set()
        while heap:
            red, x = heapq.heappop(heap)
            if x in done:
                continue
            if x == v:
                return red - pu + pv
            done.add(x)
            px = p(x)
            for y, w in succ[x].items():
                r = red + w + px - p(y)
                if r < dist.get(y, INF):
                    dist[y] = r
                    heapq.heappush(heap, (r, y))
        return INF

    def edges(self) -> list[tuple[int, int, float]]:
        """Every distance-graph edge ``(u, v, w)``, meaning ``t(v) - t(u) <= w``.

        A constraint ``lo <= t(v) - t(u) <= hi`` is the edges ``(u, v, hi)`` and
        ``(v, u, -lo)`` (an infinite side has none); only the tightest weight
        per ordered pair is kept, so several constraints on one pair show as at
        most two edges.  A snapshot (a new list), by source then insertion
        order. O(V + E).
        """
        return [(u, v, w) for u, out in enumerate(self._succ) for v, w in out.items()]

    def changed_since(self, position: int) -> set[int]:
        """Timepoints whose earliest or latest time may differ from when the trail
        last had ``position`` records (``position`` read from :attr:`trail_length`).

        A superset: the timepoints of every bound change still on the trail
        after ``position`` (a bound lowered and restored by a rollback in
        between is not reported: it is back to its old value), and the
        timepoints added since.  A rejected add changes nothing.  Exact for the
        ``trail_length`` of a live :class:`Mark` even after rolling back to that
        mark.  If the trail is now shorter than ``position`` (a rollback went
        below it), what changed is no longer recorded and every timepoint is
        returned.  O(changes since ``position``).
        """
        if type(position) is not int or position < 0:
            raise ValueError(f"position must be an int >= 0 (a trail_length), got {position!r}")
        trail = self._trail
        if position > len(trail):
            return set(range(len(self._succ)))
        out: set[int] = set()
        added = 0
        for rec in trail[position:]:
            tag = rec[0]
            if tag == _LAT or tag == _EAR:
                out.add(rec[1])
            elif tag == _TP:
                added += 1
        n = len(self._succ)
        out.update(range(n - added, n))  # the newest ``added`` ids are the new ones
        return out

    def apsp(self) -> np.ndarray:
        """All-pairs shortest distances as an ``n x n`` float matrix.

        ``D[u, v] = distance(u, v)``.  Floyd-Warshall in numpy: O(n^3) time,
        O(n^2) memory; meant for dispatching small networks.
        """
        import numpy as np  # here only: see the module's docstring

        n = self.num_timepoints
        d = np.full((n, n), np.inf)
        np.fill_diagonal(d, 0.0)
        for u, edges in enumerate(self._succ):
            for v, w in edges.items():
                d[u, v] = min(d[u, v], w)
        for k in range(n):
            np.minimum(d, d[:, k, None] + d[None, k, :], out=d)
        return d

    # ------------------------------------------------------------------ undo
    def checkpoint(self) -> Mark:
        """Remember the current state; :meth:`rollback` returns to it. O(1)."""
        self._serial += 1
        mark = Mark(self._serial, len(self._trail), len(self._succ))
        self._marks.append(mark)
        return mark

    def alive(self, mark: Mark) -> bool:
        """Whether ``mark`` can still be rolled back to. O(log live marks)."""
        return self._find(mark) >= 0

    def rollback(self, mark: Mark) -> None:
        """Undo every change since ``mark`` (which stays valid; newer marks die).

        O(changes undone).  Raises ``ValueError`` for a mark that no longer exists.
        """
        i = self._find(mark)
        if i < 0:
            raise ValueError(
                f"mark {mark!r} does not exist any more (rolled back past, or not from this STN)"
            )
        del self._marks[i + 1 :]
        self._undo_to(mark.trail_length)

    def _find(self, mark: Mark) -> int:
        """The index of ``mark`` among the live marks, or -1.  The live marks are
        a stack with increasing serials, so a binary search finds it: a search
        as deep as a day has decisions keeps that many marks alive."""
        if not isinstance(mark, Mark):
            return -1
        marks = self._marks
        i = bisect.bisect_left(marks, mark.serial, key=_serial)
        return i if i < len(marks) and marks[i] is mark else -1

    def _undo_to(self, length: int) -> None:
        trail, succ, pred, lat, ear = self._trail, self._succ, self._pred, self._lat, self._ear
        while len(trail) > length:
            rec = trail.pop()
            tag = rec[0]
            if tag == _LAT:
                lat[rec[1]] = rec[2]
            elif tag == _EAR:
                ear[rec[1]] = rec[2]
            elif tag == _EDGE:
                _, u, v, old = rec
                if old is None:
                    del succ[u][v]
                    del pred[v][u]
                else:
                    succ[u][v] = old
                    pred[v][u] = old
            else:
                succ.pop()
                pred.pop()
                lat.pop()
                ear.pop()
                self._pot.pop()
                self._names.pop()

    # -------------------------------------------------------------- internals
    def _check_tp(self, tp: object, arg: str) -> None:
        if isinstance(tp, bool) or not (isinstance(tp, int) or _is_numpy(tp, "integer")):
            raise TypeError(f"{arg} must be a timepoint id (int), got {tp!r}")
        if not 0 <= tp < len(self._succ):  # type: ignore[operator]
            raise ValueError(
                f"{arg} = {tp} is not a timepoint of this STN (it has {len(self._succ)})"
            )

    def _p(self, x: int) -> float:
        """The potential of ``x``: its latest time when bounded, else ``_pot[x]``."""
        lx = self._lat[x]
        return lx if lx != INF else self._pot[x]

    def _add_edge(self, u: int, v: int, w: float) -> None:
        """Add edge ``u -> v`` (``t(v) - t(u) <= w``) and propagate. Trails changes.

        Raises :class:`Inconsistent` after trailing some changes: the caller
        (:meth:`add_constraint`) undoes them.
        """
        out = self._succ[u]
        old = out.get(v)
        if old is not None and old <= w:
            return
        self._trail.append((_EDGE, u, v, old))
        out[v] = w
        self._pred[v][u] = w
        lat = self._lat
        lu = lat[u]
        if lu != INF:
            if lu + w < lat[v]:
                self._lower_latest(u, v, w)
        else:
            pot = self._pot
            lv = lat[v]
            delta = (lv if lv != INF else pot[v]) - (pot[u] + w)
            if delta > 0:
                self._raise_potential(u, delta, stop=v, edge=(u, v, w))
        ear = self._ear
        ev = ear[v]
        if ev != INF and ev + w < ear[u]:
            self._lower_earliest(u, ev + w)

    def _lower_latest(self, u: int, v: int, w: float) -> None:
        """Propagate latest times from ``v`` after adding ``u -> v``.

        Dijkstra keyed by ``lat_new - P_old`` (reduced distances; ``P_old`` is a
        feasible potential of the old graph).  Two ways to prove a negative cycle
        through the new edge, both checked when a label is lowered: improving
        ``lat[u]`` again (Cesta & Oddi), or lowering some ``lat[y]`` below the
        earliest time of ``y`` (the new path to ``y`` plus ``y``'s earliest-time
        path back to the origin is negative).  The second cuts the propagation
        off at the first timepoint that runs out of slack: without it, a
        constraint that cannot fit lowers the origin's own latest time and floods
        the whole network before coming back to ``u``.  O(k log k) for the k
        timepoints whose latest time drops (or is lowered before the cycle shows).
        """
        lat, succ, trail, pot, ear = self._lat, self._succ, self._trail, self._pot, self._ear
        value = lat[u] + w
        if value >= lat[v]:
            return
        p_old: dict[int, float] = {v: self._p(v)}
        newly = [v] if lat[v] == INF else []
        parent: dict[int, int] = {v: u}
        if value + ear[v] < 0:
            raise self._slack_cycle(u, v, w, v, parent, p_old, newly)
        trail.append((_LAT, v, lat[v]))
        lat[v] = value
        heap = [(value - p_old[v], v)]
        while heap:
            key, x = heapq.heappop(heap)
            lx = lat[x]
            if key != lx - p_old[x]:
                continue
            for y, wy in succ[x].items():
                cand = lx + wy
                if cand < lat[y]:
                    if y == u:
                        parent[u] = x
                        cycle = self._cycle_from(u, v, w, parent)
                        raise Inconsistent(cycle, self._cycle_names(cycle))
                    if y not in p_old:
                        ly = lat[y]
                        if ly == INF:
                            p_old[y] = pot[y]
                            newly.append(y)
                        else:
                            p_old[y] = ly
                    parent[y] = x
                    if cand + ear[y] < 0:
                        raise self._slack_cycle(u, v, w, y, parent, p_old, newly)
                    trail.append((_LAT, y, lat[y]))
                    lat[y] = cand
                    heapq.heappush(heap, (cand - p_old[y], y))
        # Timepoints that just became bounded now use lat as potential: keep the
        # edges into them from unbounded timepoints satisfied (rare).
        pred = self._pred
        for x in newly:
            for z, wz in pred[x].items():
                if lat[z] == INF and lat[x] > pot[z] + wz:
                    self._raise_potential(z, lat[x] - (pot[z] + wz), stop=-1, edge=(z, x, wz))

    def _slack_cycle(
        self,
        u: int,
        v: int,
        w: float,
        y: int,
        parent: dict[int, int],
        p_old: dict[int, float],
        newly: list[int],
    ) -> Inconsistent:
        """The error for a latest time about to drop below the earliest time at ``y``.

        The closed walk ``origin ~> u -> v ~> y ~> origin`` is negative: ``u``'s
        latest-time path, the new edge, the propagation's parent links to ``y``
        and ``y``'s earliest-time path.  Both label paths are found along *tight*
        edges (labels are exact distances in the graph before this edge); loops
        are cut (each has weight >= 0 there), leaving a simple negative cycle
        that starts with the new edge.  Neither path needs the new edge: ``u``
        starts the first search, and an earliest-time path of ``y`` through it
        would have made the check at ``v`` fire first.  O(timepoints searched),
        only on failure.
        """
        old = dict(p_old)  # latest times before this edge, where they have moved
        for z in newly:
            old[z] = INF
        back = self._latest_path(u, old)  # origin ... u
        down = self._earliest_path(y, u, v)  # y ... origin
        mid = [y]
        while mid[-1] != v:
            mid.append(parent[mid[-1]])
        mid.reverse()  # v ... y
        path: list[int] = []
        seen: dict[int, int] = {}
        for x in mid + down[1:] + back[1:]:  # v ... y ... origin ... u
            at = seen.get(x)
            if at is not None:  # a loop (weight >= 0 in the old graph): cut it
                for z in path[at + 1 :]:
                    del seen[z]
                del path[at + 1 :]
            else:
                seen[x] = len(path)
                path.append(x)
        cycle = self._closing((u, v, w), path)
        return Inconsistent(cycle, self._cycle_names(cycle))

    def _earliest_path(self, start: int, skip_from: int, skip_to: int) -> list[int]:
        """Timepoints ``start ... origin`` along edges tight for the earliest times
        (``ear[a] == w + ear[b]``: a shortest path to the origin), never using
        ``skip_from -> skip_to``.

        Depth first, a tight edge straight to the origin taken as soon as one
        shows: usually as many steps as the path has; each timepoint is entered
        at most once.  ``start`` must have a finite earliest time.
        """
        ear, succ = self._ear, self._succ
        if start == 0:
            return [0]
        path, on, todo = [start], {start}, [iter(succ[start].items())]
        while True:
            t = path[-1]
            et = ear[t]
            if succ[t].get(0, INF) == et:  # ear[0] == 0
                path.append(0)
                return path
            for z, wz in todo[-1]:
                if wz + ear[z] == et and z not in on and not (t == skip_from and z == skip_to):
                    on.add(z)
                    path.append(z)
                    todo.append(iter(succ[z].items()))
                    break
            else:  # a dead end: back up (and never enter it again)
                path.pop()
                todo.pop()
                if not path:
                    raise AssertionError(f"no earliest-time path from {self._names[start]}")

    def _latest_path(self, end: int, old: dict[int, float]) -> list[int]:
        """Timepoints ``origin ... end`` along edges tight for the latest times
        (``lat[a] + w == lat[b]``: a shortest path from the origin), reading the
        latest time of ``z`` as ``old[z]`` where given.  As
        :meth:`_earliest_path`, searching backward from ``end``.
        """
        lat, pred = self._lat, self._pred
        if end == 0:
            return [0]
        path, on, todo = [end], {end}, [iter(pred[end].items())]
        while True:
            t = path[-1]
            lt = old.get(t, lat[t])
            if pred[t].get(0, INF) == lt:  # lat[0] == 0
                path.append(0)
                path.reverse()
                return path
            for z, wz in todo[-1]:
                if z not in on and old.get(z, lat[z]) + wz == lt:
                    on.add(z)
                    path.append(z)
                    todo.append(iter(pred[z].items()))
                    break
            else:
                path.pop()
                todo.pop()
                if not path:
                    raise AssertionError(f"no latest-time path to {self._names[end]}")

    def _raise_potential(
        self, start: int, delta: float, stop: int, edge: tuple[int, int, float]
    ) -> None:
        """Raise ``_pot`` from ``start`` backward over in-edges (all unbounded
        timepoints) until every edge holds; reaching ``stop`` is a negative cycle.

        Dijkstra, largest raise first.  On failure ``_pot`` is restored.
        """
        pot, pred, lat = self._pot, self._pred, self._lat
        # Fast path: raise the start alone when none of its in-edges then breaks.
        if start != stop:
            raised = pot[start] + delta
            for y, wy in pred[start].items():
                ly = lat[y]
                if raised - wy > (ly if ly != INF else pot[y]):
                    break
            else:
                pot[start] = raised
                return
        saved: dict[int, float] = {}
        parent: dict[int, int] = {start: stop}
        best = {start: delta}
        heap = [(-delta, start)]
        while heap:
            neg, x = heapq.heappop(heap)
            change = -neg
            if x in saved or best[x] > change:
                continue
            if x == stop:
                for y, old in saved.items():
                    pot[y] = old
                u, v, _ = edge
                path = [v]
                while path[-1] != u:
                    path.append(parent[path[-1]])
                cycle = self._closing(edge, path)
                raise Inconsistent(cycle, self._cycle_names(cycle))
            saved[x] = pot[x]
            px = pot[x] = pot[x] + change
            for y, wy in pred[x].items():
                if y in saved:
                    continue
                ly = lat[y]
                need = px - wy - (ly if ly != INF else pot[y])
                if need > 0 and need > best.get(y, 0):
                    best[y] = need
                    parent[y] = x
                    heapq.heappush(heap, (-need, y))

    def _cycle_from(
        self, u: int, v: int, w: float, parent: dict[int, int]
    ) -> list[tuple[int, int, float]]:
        """The cycle ``u -> v -> ... -> u`` through forward ``parent`` links."""
        path = [u]
        x = parent[u]
        while x != v:
            path.append(x)
            x = parent[x]
        path.append(v)
        path.reverse()  # v ... u
        return self._closing((u, v, w), path)

    def _closing(
        self, edge: tuple[int, int, float], path: list[int]
    ) -> list[tuple[int, int, float]]:
        """The new ``edge`` u -> v followed by the edges along ``path`` (v ... u)."""
        return [edge] + [(a, b, self._succ[a][b]) for a, b in itertools.pairwise(path)]

    def _cycle_names(self, cycle: list[tuple[int, int, float]]) -> dict[int, str]:
        """Names of the timepoints on ``cycle`` (only those: the search may have
        visited many more)."""
        return {a: self._names[a] for a, _, _ in cycle}

    def _lower_earliest(self, start: int, value: float) -> None:
        """Propagate ``ear`` (minus earliest times) backward from ``start``.

        Dijkstra keyed by ``ear + P`` (monotone over non-negative reduced
        weights).  Cannot fail: consistency was settled by the latest-time pass
        or the potential.  Trails changes.
        """
        ear, pred, trail, lat, pot = self._ear, self._pred, self._trail, self._lat, self._pot
        if value >= ear[start]:
            return
        trail.append((_EAR, start, ear[start]))
        ear[start] = value
        # Fast path: relax the start's in-edges before building a heap (most
        # adds in a planner change one or two timepoints).
        heap: list[tuple[float, int]] = []
        for y, wy in pred[start].items():
            cand = value + wy
            if cand < ear[y]:
                trail.append((_EAR, y, ear[y]))
                ear[y] = cand
                ly = lat[y]
                heap.append((cand + (ly if ly != INF else pot[y]), y))
        if len(heap) > 1:
            heapq.heapify(heap)
        while heap:
            key, x = heapq.heappop(heap)
            ex = ear[x]
            lx = lat[x]
            if key != ex + (lx if lx != INF else pot[x]):
                continue
            for y, wy in pred[x].items():
                cand = ex + wy
                if cand < ear[y]:
                    trail.append((_EAR, y, ear[y]))
                    ear[y] = cand
                    ly = lat[y]
                    heapq.heappush(heap, (cand + (ly if ly != INF else pot[y]), y))

    # --------------------------------------------------------------- checking
    def _check(self) -> None:
        """Assert the invariants (O(V + E)); tests call this after every change."""
        n = len(self._succ)
        assert (
            len(self._pred)
            == len(self._lat)
            == len(self._ear)
            == len(self._pot)
            == len(self._names)
            == n
        )
        assert self._lat[0] == 0 and self._ear[0] == 0
        for u in range(n):
            for v, w in self._succ[u].items():
                assert self._pred[v][u] == w, f"pred/succ disagree on {u}->{v}"
                assert self._p(v) <= self._p(u) + w, f"potential violates {u}->{v}"
                assert self._lat[v] <= self._lat[u] + w, f"latest not propagated over {u}->{v}"
                assert self._ear[u] <= self._ear[v] + w, f"earliest not propagated over {u}->{v}"
            for v in self._pred[u]:
                assert u in self._succ[v]
            assert -self._ear[u] <= self._lat[u], f"earliest > latest at {self._names[u]}"
        for m in self._marks:
            assert m.trail_length <= len(self._trail)
        for a, b in itertools.pairwise(self._marks):
            assert a.serial < b.serial and a.trail_length <= b.trail_length, "marks out of order"
