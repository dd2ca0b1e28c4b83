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

Every change to edges, bounds and the timepoint count is written on a trail;
:meth:`STN.rollback` pops it.  The potential is *not* trailed: a feasible
assignment of a network stays feasible once constraints are removed, so undo
costs one pop per bound or edge change.

Complexity: an add costs O(k log k) where k is the number of timepoints whose
labels change (typically a handful in a planner); a rollback costs O(changes
undone); :meth:`STN.distance` is one Dijkstra, O(E + V log V) worst case;
:meth:`STN.apsp` is Floyd-Warshall in numpy, O(V^3) (meant for small networks).
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .errors import TimelinesError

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
        total = sum(w for _, _, w in self.cycle)
        steps = ", ".join(
            f"t({names[v]}) - t({names[u]}) <= {_fmt(w)}" for u, v, w in self.cycle
        )
        super().__init__(f"inconsistent temporal constraints (cycle of weight {_fmt(total)}): {steps}")


def _fmt(w: float) -> str:
    return str(int(w)) if w != INF and w != -INF and float(w).is_integer() else str(w)


@dataclass(frozen=True)
class Mark:
    """A checkpoint handed out by :meth:`STN.checkpoint`."""

    serial: int
    trail_length: int
    timepoints: int


def _check_bound(value: object, arg: str, allowed_inf: float) -> float:
    """Validate one bound: an int, or the one infinity allowed for it."""
    if isinstance(value, bool):
        raise TypeError(f"{arg} must be an int, not bool ({value!r})")
    if isinstance(value, int):
        return value
    if isinstance(value, (float, np.floating)):
        f = float(value)
        if math.isnan(f):
            raise ValueError(f"{arg} is NaN; give an int or {'-' if allowed_inf < 0 else ''}math.inf")
        if f == allowed_inf:
            return f
        if math.isinf(f):
            raise ValueError(f"{arg} = {f} is not allowed; only {allowed_inf} may bound this side")
        if f.is_integer():
            return int(f)
        raise TypeError(f"{arg} = {f} is not integral; the STN uses integer time units (round it)")
    if isinstance(value, np.integer):
        return int(value)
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
        self._check_tp(u, "u")
        self._check_tp(v, "v")
        lo = _check_bound(lo, "lo", -INF)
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
        self._check_tp(tp, "tp")
        e = self._ear[tp]
        return -e if e != INF else -INF

    def latest(self, tp: int) -> float:
        """Tightest upper bound of ``t(tp) - t(origin)`` (``inf`` if none). O(1)."""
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
        pot, succ = self._pot, self._succ
        dist: dict[int, float] = {u: 0}
        heap = [(0, u)]
        done: set[int] = set()
        while heap:
            red, x = heapq.heappop(heap)
            if x in done:
                continue
            if x == v:
                return red - pot[u] + pot[v]
            done.add(x)
            px = pot[x]
            for y, w in succ[x].items():
                r = red + w + px - pot[y]
                if r < dist.get(y, INF):
                    dist[y] = r
                    heapq.heappush(heap, (r, y))
        return INF

    def apsp(self) -> np.ndarray:
        """All-pairs shortest distances as an ``n x n`` float matrix.

        ``D[u, v] = distance(u, v)``.  Floyd-Warshall in numpy: O(n^3) time,
        O(n^2) memory; meant for dispatching small networks.
        """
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

    def rollback(self, mark: Mark) -> None:
        """Undo every change since ``mark`` (which stays valid; newer marks die).

        O(changes undone).  Raises ``ValueError`` for a mark that no longer exists.
        """
        marks = self._marks
        i = len(marks) - 1
        while i >= 0 and marks[i] is not mark:
            i -= 1
        if i < 0:
            raise ValueError(f"mark {mark!r} does not exist any more (rolled back past, or not from this STN)")
        del marks[i + 1:]
        self._undo_to(mark.trail_length)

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
        if isinstance(tp, bool) or not isinstance(tp, (int, np.integer)):
            raise TypeError(f"{arg} must be a timepoint id (int), got {tp!r}")
        if not 0 <= tp < len(self._succ):
            raise ValueError(f"{arg} = {tp} is not a timepoint of this STN (it has {len(self._succ)})")

    def _add_edge(self, u: int, v: int, w: float) -> None:
        """Add edge ``u -> v`` (``t(v) - t(u) <= w``) and propagate. Trails changes."""
        old = self._succ[u].get(v)
        if old is not None and old <= w:
            return
        self._repair_potential(u, v, w)
        self._trail.append((_EDGE, u, v, old))
        self._succ[u][v] = w
        self._pred[v][u] = w
        if self._lat[u] != INF:
            self._propagate(v, self._lat[u] + w, self._lat, self._succ, _LAT, forward=True)
        if self._ear[v] != INF:
            self._propagate(u, self._ear[v] + w, self._ear, self._pred, _EAR, forward=False)

    def _repair_potential(self, u: int, v: int, w: float) -> None:
        """Lower ``pot`` from ``v`` so that ``u -> v`` holds; raise on a cycle.

        Dijkstra over reduced weights of the old graph (all >= 0), keyed by how
        much each label drops; reaching ``u`` means a negative cycle.  On failure
        every change to ``pot`` is reverted.
        """
        pot, succ = self._pot, self._succ
        delta = pot[v] - (pot[u] + w)
        if delta <= 0:
            return
        saved: dict[int, float] = {}
        parent: dict[int, int] = {v: u}
        # key: -(amount by which the node's potential must drop)
        heap = [(-delta, v)]
        best = {v: delta}
        while heap:
            neg, x = heapq.heappop(heap)
            drop = -neg
            if best.get(x, 0) > drop or x in saved:
                continue
            if x == u:
                for y, p in saved.items():
                    pot[y] = p
                raise Inconsistent(self._cycle(u, v, w, parent), self._cycle_names(parent))
            saved[x] = pot[x]
            pot[x] = pot[x] - drop
            px = pot[x]
            for y, wy in succ[x].items():
                if y in saved:
                    continue
                need = pot[y] - (px + wy)
                if need > 0 and need > best.get(y, 0):
                    best[y] = need
                    parent[y] = x
                    heapq.heappush(heap, (-need, y))

    def _cycle(self, u: int, v: int, w: float, parent: dict[int, int]) -> list[tuple[int, int, float]]:
        """The cycle ``u -> v -> ... -> u`` found through ``parent`` links."""
        path = [u]
        x = u
        while x != v:
            x = parent[x]
            path.append(x)
        path.reverse()  # v ... u
        edges = [(u, v, w)]
        for a, b in zip(path, path[1:]):
            edges.append((a, b, self._succ[a][b]))
        return edges

    def _cycle_names(self, parent: dict[int, int]) -> dict[int, str]:
        nodes = set(parent) | set(parent.values())
        return {x: self._names[x] for x in nodes}

    def _propagate(self, start: int, value: float, label: list[float],
                   adj: list[dict[int, float]], tag: int, forward: bool) -> None:
        """Lower ``label`` from ``start`` (to ``value``) along ``adj``; trail changes.

        Dijkstra keyed by reduced labels (``label - pot`` forward, ``label + pot``
        backward), which are monotone along non-negative reduced weights.
        """
        if value >= label[start]:
            return
        pot, trail = self._pot, self._trail
        sign = -1 if forward else 1
        trail.append((tag, start, label[start]))
        label[start] = value
        heap = [(value + sign * pot[start], start)]
        while heap:
            key, x = heapq.heappop(heap)
            lx = label[x]
            if key != lx + sign * pot[x]:
                continue
            for y, w in adj[x].items():
                cand = lx + w
                if cand < label[y]:
                    trail.append((tag, y, label[y]))
                    label[y] = cand
                    heapq.heappush(heap, (cand + sign * pot[y], y))

    # --------------------------------------------------------------- checking
    def _check(self) -> None:
        """Assert the invariants (O(V + E)); tests call this after every change."""
        n = len(self._succ)
        assert len(self._pred) == len(self._lat) == len(self._ear) == len(self._pot) == len(self._names) == n
        assert self._lat[0] == 0 and self._ear[0] == 0
        for u in range(n):
            for v, w in self._succ[u].items():
                assert self._pred[v][u] == w, f"pred/succ disagree on {u}->{v}"
                assert self._pot[v] <= self._pot[u] + w, f"potential violates {u}->{v}"
                assert self._lat[v] <= self._lat[u] + w, f"latest not propagated over {u}->{v}"
                assert self._ear[u] <= self._ear[v] + w, f"earliest not propagated over {u}->{v}"
            for v in self._pred[u]:
                assert u in self._succ[v]
            assert -self._ear[u] <= self._lat[u], f"earliest > latest at {self._names[u]}"
        for m in self._marks:
            assert m.trail_length <= len(self._trail)
