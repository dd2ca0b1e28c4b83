"""The raw JSON's shape (required fields, types), checked field by field.

Every object accepts exactly its documented keys and ``notes`` (any JSON value,
kept nowhere: a place for free-form remarks).  Any other key is an error that
names it and suggests the closest known one, so a misspelt ``reminder_duraton``
is never silently replaced by a default.  :func:`translate` turns the errors
found into one :class:`ScenarioError`.

The models are declared like pydantic v2 models and checked as pydantic's
strict mode checks them (``extra="forbid"``): the same errors (kind, location,
input), in the same order, and the same values.  Until issue 11, part 4 they
were pydantic models; importing and building those cost the ``timelines``
command about 0.1 s of start-up, more than the rest of loading a day, so
:class:`RawModel` reads the annotations itself (``str``, ``float``, ``int``,
``bool``, ``Any``, another model, ``list[...]`` of one, ``... | None``) and
``tests/test_raw_shape.py`` holds it to the pydantic models on random days.

* ``str``: a ``str``;  ``int``: an ``int``, not a ``bool``;  ``bool``: a ``bool``;
* ``float``: a ``float``, or any number that converts to one (an ``int``, not
  a ``bool``; one too large for a float is an error);
* a model: a ``dict`` (keys must be strings), each field by its key (the
  field's name, or its ``alias``), then each other key an error;
* ``list[X]``: a ``list``, each item an ``X``;  ``X | None``: ``None`` or an ``X``.

A missing field with a default gets it (a fresh copy of a list); without one
it is an error.  Instances are frozen.
"""

from __future__ import annotations

import difflib
import sys
from collections.abc import Callable
from typing import Any, ClassVar

from .errors import ScenarioError, json_kind, json_path
from .limits import shown
from .types import DEFAULT_REMINDER_DURATION

#: One error, as pydantic's ``ValidationError.errors()`` gives it (its keys
#: ``type``, ``loc``, ``msg`` and ``input``).
Error = dict[str, Any]

Loc = tuple[int | str, ...]


class ShapeError(Exception):
    """The raw JSON does not have the shape of a scenario: :meth:`errors` lists why."""

    def __init__(self, errors: list[Error]) -> None:
        super().__init__(f"{len(errors)} error(s) in the scenario's shape")
        self._errors = errors

    def errors(self) -> list[Error]:
        """Every error, in the order found (each object's fields, then its other keys)."""
        return list(self._errors)


class _Alias:
    """The JSON key of a field that is not its name (``from``)."""

    def __init__(self, key: str) -> None:
        self.key = key


def alias(key: str) -> Any:
    """Declare a required field read from the JSON key ``key``: ``from_: str = alias("from")``."""
    return _Alias(key)


_REQUIRED = object()


class _Field:
    """One field: its name, JSON key, default (``_REQUIRED``) and check."""

    __slots__ = ("check", "default", "key", "model", "name")

    def __init__(self, name: str, annotation: str, default: Any, scope: dict[str, Any]) -> None:
        self.name = name
        self.key = default.key if isinstance(default, _Alias) else name
        self.default = _REQUIRED if isinstance(default, _Alias) else default
        self.check, self.model = _checker(annotation.replace(" ", ""), scope)


Check = Callable[[Any, Loc, list[Error]], Any]


class RawModel:
    """Base of the raw models: strict types (no "10" for 10), no unknown keys but ``notes``."""

    _fields: ClassVar[tuple[_Field, ...]] = ()
    _keys: ClassVar[frozenset[str]] = frozenset()

    notes: Any = None

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        _declare(cls)

    @classmethod
    def model_validate(cls, data: Any) -> Any:
        """``data`` as an instance of this model; :class:`ShapeError` lists what is wrong."""
        errors: list[Error] = []
        result = _model_check(cls)(data, (), errors)
        if errors:
            raise ShapeError(errors)
        return result

    @classmethod
    def known_keys(cls) -> list[str]:
        """The JSON keys this model reads, in order."""
        return [f.key for f in cls._fields]

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError(f"{type(self).__name__} is frozen")

    def __repr__(self) -> str:
        shown_fields = ", ".join(f"{f.name}={getattr(self, f.name)!r}" for f in self._fields)
        return f"{type(self).__name__}({shown_fields})"


def _declare(cls: type[RawModel]) -> None:
    """Read the fields of ``cls`` from its annotations, after its base's (pydantic's order)."""
    scope = vars(sys.modules[cls.__module__])
    base = next((b for b in cls.__mro__[1:] if "_fields" in vars(b)), None)
    inherited: tuple[_Field, ...] = vars(base)["_fields"] if base is not None else ()
    fields = {f.name: f for f in inherited}
    for name, annotation in vars(cls).get("__annotations__", {}).items():
        if not name.startswith("_"):
            fields[name] = _Field(name, annotation, vars(cls).get(name, _REQUIRED), scope)
    cls._fields = tuple(fields.values())
    cls._keys = frozenset(f.key for f in cls._fields)


def _error(kind: str, loc: Loc, value: Any, msg: str) -> Error:
    return {"type": kind, "loc": loc, "msg": msg, "input": value}


def _model_check(cls: type[RawModel]) -> Check:
    """The check of an object of model ``cls``."""

    def check(value: Any, loc: Loc, errors: list[Error]) -> Any:
        if not isinstance(value, dict):
            msg = f"Input should be a valid dictionary or instance of {cls.__name__}"
            errors.append(_error("model_type", loc, value, msg))
            return None
        found = len(errors)
        instance = object.__new__(cls)
        fields = instance.__dict__
        for f in cls._fields:
            if f.key in value:
                fields[f.name] = f.check(value[f.key], (*loc, f.key), errors)
            elif f.default is _REQUIRED:
                errors.append(_error("missing", (*loc, f.key), value, "Field required"))
            else:
                fields[f.name] = list(f.default) if isinstance(f.default, list) else f.default
        for key, item in value.items():
            if not isinstance(key, str):
                errors.append(_error("invalid_key", (*loc, _loc_item(key)), key, _KEY_MSG))
            elif key not in cls._keys:
                errors.append(
                    _error("extra_forbidden", (*loc, key), item, "Extra inputs are not permitted")
                )
        return instance if len(errors) == found else None

    return check


_KEY_MSG = "Keys should be strings"


def _loc_item(key: Any) -> int | str:
    """How pydantic names a key that is not a string in an error's location."""
    if isinstance(key, int) and -(2**63) <= key < 2**63:
        return int(key)
    return str(key)


def _checker(annotation: str, scope: dict[str, Any]) -> tuple[Check, type[RawModel] | None]:
    """The check of an annotation (a string: the module defers its annotations), and
    the model inside it if any (for :func:`known_keys`)."""
    if annotation.endswith("|None"):
        inner, model = _checker(annotation[: -len("|None")], scope)
        return _nullable(inner), model
    if annotation.startswith("list[") and annotation.endswith("]"):
        inner, model = _checker(annotation[len("list[") : -1], scope)
        return _list_of(inner), model
    if annotation in _SCALARS:
        return _SCALARS[annotation], None
    model = scope.get(annotation)
    if not (isinstance(model, type) and issubclass(model, RawModel)):
        raise TypeError(f"raw models: cannot check the annotation {annotation!r}")
    return _model_check(model), model


def _nullable(inner: Check) -> Check:
    def check(value: Any, loc: Loc, errors: list[Error]) -> Any:
        return None if value is None else inner(value, loc, errors)

    return check


def _list_of(inner: Check) -> Check:
    def check(value: Any, loc: Loc, errors: list[Error]) -> Any:
        if not isinstance(value, list):
            errors.append(_error("list_type", loc, value, "Input should be a valid list"))
            return None
        return [inner(item, (*loc, i), errors) for i, item in enumerate(value)]

    return check


def _any(value: Any, loc: Loc, errors: list[Error]) -> Any:
    return value


def _str(value: Any, loc: Loc, errors: list[Error]) -> Any:
    if isinstance(value, str):
        return value if type(value) is str else str.__str__(value)
    errors.append(_error("string_type", loc, value, "Input should be a valid string"))
    return None


def _int(value: Any, loc: Loc, errors: list[Error]) -> Any:
    if isinstance(value, int) and not isinstance(value, bool):
        return value if type(value) is int else int.__index__(value)
    errors.append(_error("int_type", loc, value, "Input should be a valid integer"))
    return None


def _float(value: Any, loc: Loc, errors: list[Error]) -> Any:
    if type(value) is float:
        return value
    kind = type(value)
    if not isinstance(value, bool) and (hasattr(kind, "__float__") or hasattr(kind, "__index__")):
        try:
            return float(value)
        except (TypeError, ValueError, OverflowError):
            pass
    errors.append(_error("float_type", loc, value, "Input should be a valid number"))
    return None


def _bool(value: Any, loc: Loc, errors: list[Error]) -> Any:
    if isinstance(value, bool):
        return value
    errors.append(_error("bool_type", loc, value, "Input should be a valid boolean"))
    return None


_SCALARS: dict[str, Check] = {"Any": _any, "str": _str, "int": _int, "float": _float, "bool": _bool}

_declare(RawModel)  # its ``notes``, now that the checks exist


class RawWindow(RawModel):
    start: Any
    end: Any


class RawUnavailable(RawWindow):
    reason: str = "unavailable"


class RawDistance(RawModel):
    from_: str = alias("from")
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


def translate(err: ShapeError, file: str | None) -> ScenarioError:
    """The shape's errors as one :class:`ScenarioError` (with a count of the rest).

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
    """``(problem, fix)`` for one error."""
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
    """The keys the object at ``loc`` (an error's location) may have."""
    model: type[RawModel] | None = RawScenario
    for part in loc:
        if isinstance(part, int):
            continue  # an item of a list: the list's model, already found
        assert model is not None
        field = next((f for f in model._fields if part in (f.name, f.key)), None)
        model = field.model if field is not None else None
        if model is None:
            return []
    assert model is not None
    return model.known_keys()
