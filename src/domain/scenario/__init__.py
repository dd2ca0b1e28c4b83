"""Load and validate a retirement-home scenario (``formats.md``) into typed objects.

The public types are plain frozen dataclasses (``types``). Parsing (``load``)
goes in two steps:

0. ``jsonfile`` reads the file: UTF-8 JSON of at most 20 MB, nested at most
   64 deep, numbers that fit a float, no NaN, no key twice, no lone surrogate.
1. models (``raw``, declared and checked like pydantic v2 strict models, without
   importing pydantic: start-up) check the *shape* of the raw JSON: required
   fields, types, and no unknown key (the error suggests the closest known
   one); every object may carry free-form ``notes``, which are ignored.
2. A converter (``convert``) turns the raw models into the public dataclasses
   and checks the *meaning*: times, ordering, references between objects,
   ranges (``limits``: times inside 00:00-24:00, durations up to the horizon,
   physical quantities in sensible ranges), and that the floor is connected
   (``corridors``: shortest paths and connected parts without networkx).

``times`` reads and writes times, ``serialise`` turns a scenario back into
JSON, ``errors`` holds :class:`ScenarioError`.  Import from this package:
the modules inside are its own business.

Every problem is reported as a :class:`ScenarioError` naming the file, the JSON
path (``users[3].schedule[1].end``), what is wrong, and how to fix it.

Defaults: a Bingo game without ``location`` is played in the scenario's
``games_room``; a missing ``reminder_duration`` is 2 minutes; no
``reminder_lead`` lets a reminder end any time before its game; missing
``interests`` is empty; missing ``rooms``, ``telepresence`` and ``bingo`` lists
are empty. Times are minutes since midnight, or ``"HH:MM"``/``"HH:MM:SS"``
strings; durations are minutes (strings like ``"00:30"`` are accepted too).
"""

from __future__ import annotations

from .errors import ScenarioError
from .jsonfile import MAX_BYTES, MAX_DEPTH, read_json
from .limits import DAY_END, RANGES
from .load import load_scenario, parse_scenario
from .serialise import scenario_to_dict
from .times import format_time, parse_time
from .types import (
    CONSUMPTION_KEYS,
    DEFAULT_REMINDER_DURATION,
    Bingo,
    ReminderLead,
    Robot,
    RoomInfo,
    Scenario,
    ScheduleEntry,
    Station,
    Telepresence,
    User,
    Window,
)

__all__ = [
    "CONSUMPTION_KEYS",
    "DAY_END",
    "DEFAULT_REMINDER_DURATION",
    "MAX_BYTES",
    "MAX_DEPTH",
    "RANGES",
    "Bingo",
    "ReminderLead",
    "Robot",
    "RoomInfo",
    "Scenario",
    "ScenarioError",
    "ScheduleEntry",
    "Station",
    "Telepresence",
    "User",
    "Window",
    "format_time",
    "load_scenario",
    "parse_scenario",
    "parse_time",
    "read_json",
    "scenario_to_dict",
]
