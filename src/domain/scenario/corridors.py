"""Shortest paths and connected parts of the corridor graph, in the standard library.

Loading a scenario needs only these (is the floor connected, can each robot
reach a charger, the travel distance between every two locations), and they
are a few lines of Dijkstra: importing networkx for them would cost a
``timelines`` command more than the rest of its start-up.  networkx stays for
what needs a graph object (:meth:`Scenario.corridor_graph`, the executive's
routes); ``tests/test_startup.py`` checks these functions against it.

A floor is mostly chains of rooms with two neighbours each (:func:`chains`):
distances from inside one follow from its two ends' (:func:`chain_distance`),
so a planner asking from hundreds of rooms runs a search from a few dozen.

The graph is an adjacency map ``{location: {neighbour: metres}}``, undirected,
built like networkx builds its ``Graph``: a corridor given twice keeps its last
length.
"""

from __future__ import annotations

import heapq
import itertools
import math
from collections.abc import Iterable, Iterator

Adjacency = dict[str, dict[str, float]]


def adjacency(locations: Iterable[str], distances: Iterable[tuple[str, str, float]]) -> Adjacency:
    """The undirected corridor graph of ``distances`` over ``locations``.  O(V + E)."""
    graph: Adjacency = {loc: {} for loc in locations}
    for a, b, meters in distances:
        graph.setdefault(a, {})[b] = meters
        graph.setdefault(b, {})[a] = meters
    return graph


def shortest_from(graph: Adjacency, source: str) -> dict[str, float]:
    """Shortest distances (m) from ``source`` to every location it reaches (itself: 0).

    Dijkstra with a binary heap, O(E log V); raises ``KeyError`` for an unknown source.
    """
    if source not in graph:
        raise KeyError(f"unknown location {source!r}")
    best: dict[str, float] = {source: 0}  # an int 0, as networkx gives
    heap: list[tuple[float, str]] = [(0, source)]
    pop, push, inf = heapq.heappop, heapq.heappush, math.inf
    while heap:
        dist, node = pop(heap)
        if dist > best[node]:
            continue  # settled already, by a shorter way (entries only improve strictly)
        for nxt, meters in graph[node].items():
            candidate = dist + meters
            if candidate < best.get(nxt, inf):  # never true of a settled node: lengths >= 0
                best[nxt] = candidate
                push(heap, (candidate, nxt))
    return best


#: Where a location lies inside a chain of the graph (see :func:`chains`): one
#: end and the distance to it along the chain, the other end and the distance
#: to it, and the chain's number.
ChainPlace = tuple[str, float, str, float, int]


def chains(graph: Adjacency) -> dict[str, ChainPlace]:
    """The locations with exactly two neighbours, each placed on its chain:
    the run of such locations between two others (its *ends*; one location of
    a ring of them stands in as both ends).  A path from inside a chain to a
    place off it leaves through one of the ends, so distances from the chain
    follow from the ends' (:func:`chain_distance`).  O(V + E)."""
    ends = {v for v, near in graph.items() if len(near) != 2}
    out: dict[str, ChainPlace] = {}
    for end in list(ends):
        _walk_from(graph, ends, end, out)
    for v in graph:  # what is left lies on rings: one of each stands in as their end
        if v not in ends and v not in out:
            ends.add(v)
            _walk_from(graph, ends, v, out)
    return out


def _walk_from(graph: Adjacency, ends: set[str], end: str, out: dict[str, ChainPlace]) -> None:
    """Place every chain leaving ``end`` not placed yet."""
    for first in graph[end]:
        if first not in ends and first not in out:
            _place_chain(graph, ends, end, first, out)


def _place_chain(
    graph: Adjacency, ends: set[str], start: str, first: str, out: dict[str, ChainPlace]
) -> None:
    """Walk the chain leaving ``start`` towards ``first`` and place its inside.
    The distances to each end are sums from that end, as a search from it
    would add them."""
    inside, steps, prev, cur = [], [], start, first
    while cur not in ends:
        inside.append(cur)
        steps.append(graph[prev][cur])
        prev, cur = cur, next(n for n in graph[cur] if n != prev)
    steps.append(graph[prev][cur])
    number = len(out)
    from_start = itertools.accumulate(steps[:-1])
    from_end = reversed(list(itertools.accumulate(reversed(steps[1:]))))
    for v, a, b in zip(inside, from_start, from_end, strict=True):
        out[v] = (start, a, cur, b, number)


def chain_distance(
    place: ChainPlace,
    target: str,
    target_place: ChainPlace | None,
    rows: tuple[dict[str, float], dict[str, float]],
) -> float:
    """The distance from a location placed at ``place`` to ``target``: through
    either end (``rows``: the distances from each), or along the chain when
    ``target`` is on it too; ``math.inf`` if it cannot be reached."""
    _a, to_a, _b, to_b, number = place
    best = min(to_a + rows[0].get(target, math.inf), to_b + rows[1].get(target, math.inf))
    if target_place is not None and target_place[4] == number:  # along it: both from one end
        best = min(best, abs(to_a - target_place[1]))
    return best


def all_pairs(graph: Adjacency) -> dict[str, dict[str, float]]:
    """:func:`shortest_from` every location.  O(V E log V)."""
    return {source: shortest_from(graph, source) for source in graph}


def components(graph: Adjacency) -> Iterator[set[str]]:
    """The connected parts of the floor, each a set of locations.  O(V + E)."""
    seen: set[str] = set()
    for start in graph:
        if start in seen:
            continue
        part = {start}
        todo = [start]
        while todo:
            for nxt in graph[todo.pop()]:
                if nxt not in part:
                    part.add(nxt)
                    todo.append(nxt)
        seen |= part
        yield part
