"""The typed day: plain frozen dataclasses a validated scenario is made of."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from .corridors import Adjacency, ChainPlace, adjacency, chain_distance, chains, shortest_from

if TYPE_CHECKING:
    import networkx as nx

#: Consumption rates every robot must declare (V/min; ``move`` is per minute of travel).
CONSUMPTION_KEYS: tuple[str, ...] = ("move", "telepresence", "bingo", "remind")

#: Reminder duration (minutes) used when a Bingo game does not give one.
DEFAULT_REMINDER_DURATION: float = 2.0


@dataclass(frozen=True)
class Window:
    """A time interval ``[start, end]`` in minutes since midnight."""

    start: float
    end: float

    @property
    def duration(self) -> float:
        """Length of the window in minutes."""
        return self.end - self.start

    def contains(self, start: float, end: float) -> bool:
        """True if ``[start, end]`` lies wholly inside this window."""
        return self.start <= start and end <= self.end


@dataclass(frozen=True)
class ScheduleEntry:
    """A fixed entry of a resident's day; ``location`` ``None`` means off this floor."""

    start: float
    end: float
    activity: str
    location: str | None
    interruptible: bool


@dataclass(frozen=True)
class User:
    """A resident; ``schedule`` is sorted by start and has no overlaps."""

    id: str
    room: str
    interests: tuple[str, ...]
    schedule: tuple[ScheduleEntry, ...]


@dataclass(frozen=True)
class Station:
    """A charging station (holds one robot at a time)."""

    id: str
    location: str


class FrozenMap(Mapping[str, float]):
    """A small immutable, hashable mapping (used for consumption rates)."""

    __slots__ = ("_data",)

    def __init__(self, data: Mapping[str, float] | Iterable[tuple[str, float]] = ()) -> None:
        self._data: dict[str, float] = dict(data)

    def __getitem__(self, key: str) -> float:
        return self._data[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._data)

    def __len__(self) -> int:
        return len(self._data)

    def __hash__(self) -> int:
        return hash(frozenset(self._data.items()))

    def __repr__(self) -> str:
        return f"FrozenMap({self._data!r})"


@dataclass(frozen=True)
class Robot:
    """A robot: start location, battery (V), speed (m/min), rates (V/min)."""

    id: str
    location: str
    battery: float
    battery_min: float
    battery_max: float
    speed: float
    recharge_rate: float
    consumption: Mapping[str, float]


@dataclass(frozen=True)
class RoomInfo:
    """Per-room availability: ``unavailable`` holds ``(window, reason)`` pairs, sorted."""

    id: str
    unavailable: tuple[tuple[Window, str], ...]


@dataclass(frozen=True)
class Telepresence:
    """A telepresence request; empty ``windows`` means anywhere in the horizon."""

    id: str
    user: str
    duration: float
    windows: tuple[Window, ...]


@dataclass(frozen=True)
class ReminderLead:
    """How long before a game its reminders may end: between ``min`` and ``max`` minutes."""

    min: float
    max: float


@dataclass(frozen=True)
class Bingo:
    """A Bingo game request; empty ``windows`` means anywhere in the horizon.

    ``min_participants`` may exceed ``len(interested)``: such a game is valid
    input but cannot be scheduled.  ``reminder_lead`` ``None``: a reminder may
    end any time before the game.
    """

    id: str
    location: str
    duration: float
    reminder_duration: float
    interested: tuple[str, ...]
    min_participants: int
    max_participants: int
    windows: tuple[Window, ...]
    reminder_lead: ReminderLead | None = None


@dataclass(frozen=True)
class Scenario:
    """A validated day on one floor. Lookup helpers raise ``KeyError`` on unknown ids."""

    name: str
    horizon: Window
    locations: tuple[str, ...]
    games_room: str | None
    distances: tuple[tuple[str, str, float], ...]
    stations: tuple[Station, ...]
    robots: tuple[Robot, ...]
    users: tuple[User, ...]
    rooms: tuple[RoomInfo, ...]
    telepresence: tuple[Telepresence, ...]
    bingo: tuple[Bingo, ...]
    _cache: dict[str, Any] = field(
        default_factory=dict, init=False, repr=False, compare=False, hash=False
    )

    def travel_distance(self, a: str, b: str) -> float:
        """Shortest corridor distance (m) from ``a`` to ``b``; ``math.inf`` if disconnected.

        Most locations of a floor lie inside a chain of corridors (a run of
        rooms with two neighbours each, :func:`~.corridors.chains`): from one
        of them the distance is the better way out of the chain, through
        either end, or along it.  So a Dijkstra (O(E log V)) is run only from
        the chains' ends and the other locations asked from, the first time
        each is needed, and cached; O(1) after that.  (With the standard
        library: see ``corridors``.)
        """
        graph, rows = self._shortest_rows()
        if b not in graph:
            raise KeyError(f"unknown location {b!r}")
        if a == b and a in graph:
            return 0  # an int 0, as networkx gives
        places = self._chain_places()
        place = places.get(a)
        if place is None:
            return self._row(graph, rows, a).get(b, math.inf)  # KeyError for an unknown a
        ends = (self._row(graph, rows, place[0]), self._row(graph, rows, place[2]))
        return chain_distance(place, b, places.get(b), ends)

    @staticmethod
    def _row(graph: Adjacency, rows: dict[str, dict[str, float]], a: str) -> dict[str, float]:
        row = rows.get(a)
        if row is None:
            row = rows[a] = shortest_from(graph, a)
        return row

    def _chain_places(self) -> dict[str, ChainPlace]:
        if "chains" not in self._cache:
            self._cache["chains"] = chains(self._shortest_rows()[0])
        result: dict[str, ChainPlace] = self._cache["chains"]
        return result

    def charger_reserve(self, robot: Robot, location: str) -> float:
        """The battery ``robot`` needs to drive from ``location`` to the nearest
        charging station (``math.inf`` when no corridor path leads to one).
        O(stations) once the distances from ``location`` are known."""
        metres = min(self.travel_distance(location, st.location) for st in self.stations)
        return metres / robot.speed * robot.consumption["move"]

    def corridor_graph(self) -> nx.Graph:
        """A fresh undirected networkx graph of the corridors (edge attribute ``meters``)."""
        return corridor_graph(self.locations, self.distances)

    def user(self, uid: str) -> User:
        """The user with id ``uid``."""
        return self._index("users", self.users)[uid]

    def robot(self, rid: str) -> Robot:
        """The robot with id ``rid``."""
        return self._index("robots", self.robots)[rid]

    def session(self, sid: str) -> Telepresence:
        """The telepresence session with id ``sid``. O(1) after the first call."""
        return self._index("telepresence", self.telepresence)[sid]

    def game(self, gid: str) -> Bingo:
        """The Bingo game with id ``gid``. O(1) after the first call."""
        return self._index("bingo", self.bingo)[gid]

    def request(self, rid: str) -> Telepresence | Bingo | None:
        """The session or game with id ``rid`` (``None`` if there is none)."""
        found = self._index("telepresence", self.telepresence).get(rid)
        return found if found is not None else self._index("bingo", self.bingo).get(rid)

    def room_info(self, loc: str) -> RoomInfo | None:
        """Availability info of room ``loc``, or ``None`` if the room has none."""
        return self._index("rooms", self.rooms).get(loc)

    def windows_or_horizon(self, windows: Sequence[Window]) -> tuple[Window, ...]:
        """``windows`` as a tuple, or ``(horizon,)`` when there are none."""
        return tuple(windows) if windows else (self.horizon,)

    def without_corridor(self, a: str, b: str) -> Scenario:
        """A copy with the corridor between ``a`` and ``b`` (either direction) removed.

        The copy is not re-validated: parts of the floor may become unreachable
        (``travel_distance`` then returns ``math.inf``).
        """
        kept = tuple(d for d in self.distances if {d[0], d[1]} != {a, b})
        if len(kept) == len(self.distances):
            raise KeyError(f"no corridor between {a!r} and {b!r}")
        return dataclasses.replace(self, distances=kept)

    def _index(self, name: str, items: Iterable[Any]) -> dict[str, Any]:
        key = f"index:{name}"
        if key not in self._cache:
            self._cache[key] = {item.id: item for item in items}
        result: dict[str, Any] = self._cache[key]
        return result

    def _shortest_rows(self) -> tuple[Adjacency, dict[str, dict[str, float]]]:
        """The corridor graph and the distance rows computed so far (by source). O(1)."""
        if "rows" not in self._cache:
            self._cache["rows"] = (adjacency(self.locations, self.distances), {})
        result: tuple[Adjacency, dict[str, dict[str, float]]] = self._cache["rows"]
        return result


def corridor_graph(
    locations: Iterable[str], distances: Iterable[tuple[str, str, float]]
) -> nx.Graph:
    """An undirected networkx graph of the corridors (edge attribute ``meters``).

    networkx is imported here, not with the module: loading and planning a day
    do without it (``corridors``).
    """
    import networkx as nx

    graph = nx.Graph()
    graph.add_nodes_from(locations)
    for a, b, meters in distances:
        graph.add_edge(a, b, meters=meters)
    return graph
