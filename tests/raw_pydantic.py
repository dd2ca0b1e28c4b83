"""The oracle of ``tests/test_raw_shape.py``: the scenario's raw models as pydantic v2
models, as ``src/domain/scenario/raw.py`` defined them until issue 11, part 4 (now
that module checks the same shape without pydantic, for start-up time).  Kept
verbatim but for the imports: the loader must keep giving what these give.

The raw JSON's shape, checked by pydantic v2 models (required fields, types).

Every object accepts exactly its documented keys and ``notes`` (any JSON value,
kept nowhere: a place for free-form remarks).  Any other key is an error that
names it and suggests the closest known one, so a misspelt ``reminder_duraton``
is never silently replaced by a default.  :func:`translate` turns pydantic's
errors into one :class:`ScenarioError`.
"""

from __future__ import annotations

import difflib
import types
import typing
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError

from domain.scenario.errors import ScenarioError, json_kind, json_path
from domain.scenario.limits import shown
from domain.scenario.types import DEFAULT_REMINDER_DURATION


class RawModel(BaseModel):
    """Base of the raw models: strict types (no "10" for 10), no unknown keys but ``notes``."""

    model_config = ConfigDict(strict=True, extra="forbid", frozen=True)

    notes: Any = None


class RawWindow(RawModel):
    start: Any
    end: Any


class RawUnavailable(RawWindow):
    reason: str = "unavailable"


class RawDistance(RawModel):
    from_: str = Field(alias="from")
    to: str
    meters: float


class RawStation(RawModel):
    id: str
    location: str


class RawConsumption(RawModel):
    """The rates of :data:`~domain.scenario.types.CONSUMPTION_KEYS` (V/min)."""

    move: float
    telepresence: float
    bingo: float
    remind: float


class RawRobot(RawModel):
    id: str
    location: str
    battery: float
    battery_min: float
    battery_max: float
    speed: float
    recharge_rate: float
    consumption: RawConsumption


class RawEntry(RawModel):
    start: Any
    end: Any
    activity: str
    location: str | None
    interruptible: bool


class RawUser(RawModel):
    id: str
    room: str
    interests: list[str] = []
    schedule: list[RawEntry] = []


class RawRoom(RawModel):
    id: str
    unavailable: list[RawUnavailable] = []


class RawTelepresence(RawModel):
    id: str
    user: str
    duration: Any
    windows: list[RawWindow] = []


class RawLead(RawModel):
    """A reminder's lead: it ends between ``min`` and ``max`` minutes before the game."""

    min: Any
    max: Any


class RawBingo(RawModel):
    id: str
    location: str | None = None
    duration: Any
    reminder_duration: Any = DEFAULT_REMINDER_DURATION
    reminder_lead: RawLead | None = None
    interested: list[str]
    min_participants: int
    max_participants: int
    windows: list[RawWindow] = []


class RawScenario(RawModel):
    name: str
    horizon: RawWindow
    locations: list[str]
    games_room: str | None = None
    distances: list[RawDistance]
    charging_stations: list[RawStation]
    robots: list[RawRobot]
    users: list[RawUser]
    rooms: list[RawRoom] = []
    telepresence: list[RawTelepresence] = []
    bingo: list[RawBingo] = []


TYPE_WORDS = {
    "float_type": ("a number", "write a number"),
    "int_type": ("an integer", "write a whole number"),
    "string_type": ("a string", "write a quoted string"),
    "bool_type": ("true or false", "write true or false"),
    "list_type": ("a list", "write a JSON list [...]"),
    "dict_type": ("an object", "write a JSON object {...}"),
    "model_type": ("an object", "write a JSON object {...}"),
}

_NOTES_HINT = 'free-form remarks go under "notes"'


def translate(err: ValidationError, file: str | None) -> ScenarioError:
    """Pydantic's errors as one :class:`ScenarioError` (with a count of the rest).

    An unknown key is reported before anything else: a misspelt required key
    also shows up as a missing one, and the misspelling is the news.
    """
    errors = err.errors()
    unknown = [e for e in errors if e["type"] == "extra_forbidden"]
    first = unknown[0] if unknown else errors[0]
    loc = tuple(first["loc"])
    problem, fix = _describe(first, loc)
    if len(errors) > 1:
        problem += f" (and {len(errors) - 1} more problem{'s' if len(errors) > 2 else ''})"
    return ScenarioError(file, json_path(loc), problem, fix)


def _describe(error: Any, loc: tuple[int | str, ...]) -> tuple[str, str]:
    """``(problem, fix)`` for one pydantic error."""
    kind = error["type"]
    given = error.get("input")
    if kind == "extra_forbidden":
        return f"unknown key {loc[-1]!r}", _suggest(str(loc[-1]), known_keys(loc[:-1]))
    if kind == "missing":
        return f"missing required field {loc[-1]!r}", f"add {loc[-1]!r}"
    if kind == "float_type" and isinstance(given, int) and not isinstance(given, bool):
        return f"number {shown(given)} is too large", "write a number below 1.8e308"
    if kind in TYPE_WORDS:
        want, fix = TYPE_WORDS[kind]
        return f"expected {want}, got {json_kind(given)} {shown(given)}", fix
    if kind == "finite_number":
        return f"{shown(given)} is not a finite number", "write a finite number"
    return str(error["msg"]), "correct this value (see formats.md)"


def _suggest(key: str, known: list[str]) -> str:
    """``did you mean 'reminder_duration'? ...`` or the list of known keys."""
    close = difflib.get_close_matches(key, known, n=1, cutoff=0.6)
    if close:
        return f"did you mean {close[0]!r}? ({_NOTES_HINT})"
    listed = ", ".join(repr(k) for k in known if k != "notes")
    return f"remove it, or use one of {listed} ({_NOTES_HINT})"


def known_keys(loc: tuple[int | str, ...]) -> list[str]:
    """The keys the object at ``loc`` (a pydantic location) may have."""
    model: Any = RawScenario
    for part in loc:
        if isinstance(part, int):
            continue  # an item of a list: the list's model, already found
        field = model.model_fields.get(part) or next(
            (f for f in model.model_fields.values() if f.alias == part), None
        )
        model = _model_in(field.annotation) if field is not None else None
        if model is None:
            return []
    return [f.alias or name for name, f in model.model_fields.items()]


def _model_in(annotation: Any) -> type[RawModel] | None:
    """The raw model inside ``list[RawX]``, ``RawX | None`` or ``RawX``."""
    if isinstance(annotation, type) and issubclass(annotation, RawModel):
        return annotation
    origin = typing.get_origin(annotation)
    if origin in (list, typing.Union, types.UnionType):
        for arg in typing.get_args(annotation):
            found = _model_in(arg)
            if found is not None:
                return found
    return None
