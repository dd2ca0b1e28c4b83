"""Shortest paths and connected parts of the corridor graph, in the standard library.

Loading a scenario needs only these (is the floor connected, can each robot
reach a charger, the travel distance between every two locations), and they
are a few lines of Dijkstra: importing networkx for them would cost a
``timelines`` command more than the rest of its start-up.  networkx stays for
what needs a graph object (:meth:`Scenario.corridor_graph`, the executive's
routes); ``tests/test_startup.py`` checks these functions against it.

The graph is an adjacency map ``{location: {neighbour: metres}}``, undirected,
built like networkx builds its ``Graph``: a corridor given twice keeps its last
length.
"""

from __future__ import annotations

import heapq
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
