"""The scenario's shape check (``domain.scenario.raw``) gives what pydantic gave.

The loader checked the raw JSON with pydantic v2 strict models until issue 11,
part 4; it now checks it itself (pydantic's import and model building were a
third of the ``timelines`` command's start-up).  ``raw_pydantic`` keeps those
models as the oracle: on every input below, valid days and days mutated at
random (hypothesis), the errors (kind, location, message, input, in order),
the message the user reads, and on success every field's value and type must be
the same.
"""

from __future__ import annotations

import copy
import decimal
import fractions
import json
import math
from pathlib import Path
from types import MappingProxyType
from typing import Any

import numpy as np
import pytest
import raw_pydantic
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from pydantic import BaseModel, ValidationError

from domain.generate import generate
from domain.scenario import ScenarioError, parse_scenario
from domain.scenario import raw as ours

ROOT = Path(__file__).resolve().parents[1]
PAPER = json.loads((ROOT / "examples" / "paper-day.json").read_text())
TINY = json.loads((ROOT / "tests" / "data" / "tiny-day.json").read_text())
DAYS = (PAPER, TINY, generate("paper", 2), generate("s40", 1))

MODELS = [name for name in dir(ours) if name.startswith("Raw") and name != "RawModel"]


def same(a: Any, b: Any) -> bool:
    """Equal values of the same type (NaN equal to itself)."""
    if a is b:
        return True
    if type(a) is not type(b):
        return False
    if isinstance(a, float) and math.isnan(a):
        return math.isnan(b)
    if isinstance(a, list):
        return len(a) == len(b) and all(map(same, a, b))
    if isinstance(a, dict):
        return list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    return bool(a == b)


def same_model(ref: Any, got: Any) -> None:
    """Every field of the pydantic instance ``ref`` has the same value in ``got``."""
    assert type(got).__name__ == type(ref).__name__
    for name in type(ref).model_fields:
        a, b = getattr(ref, name), getattr(got, name)
        if isinstance(a, BaseModel):
            same_model(a, b)
        elif isinstance(a, list) and a and isinstance(a[0], BaseModel):
            assert len(a) == len(b)
            for x, y in zip(a, b):
                same_model(x, y)
        else:
            assert same(a, b), (name, a, b)


def check(model: str, data: Any) -> None:
    """``model`` of ours and of pydantic agree on ``data``."""
    reference, mine = getattr(raw_pydantic, model), getattr(ours, model)
    try:
        expected = reference.model_validate(data)
    except ValidationError as err:
        want = [(e["type"], e["loc"], e["msg"], e["input"]) for e in err.errors()]
        with pytest.raises(ours.ShapeError) as got:
            mine.model_validate(data)
        have = [(e["type"], e["loc"], e["msg"], e["input"]) for e in got.value.errors()]
        assert len(have) == len(want), (have, want)
        for h, w in zip(have, want):
            assert h[:3] == w[:3] and (h[3] is w[3] or same(h[3], w[3])), (h, w)
        if model == "RawScenario":
            assert str(ours.translate(got.value, "f.json")) == str(
                raw_pydantic.translate(err, "f.json")
            )
        return
    same_model(expected, mine.model_validate(data))


def test_every_model_has_its_pydantic_twin() -> None:
    for model in MODELS:
        ref = getattr(raw_pydantic, model)
        assert ours.__dict__[model].known_keys() == [
            f.alias or name for name, f in ref.model_fields.items()
        ]


@pytest.mark.parametrize("day", range(len(DAYS)))
def test_valid_days_read_the_same(day: int) -> None:
    check("RawScenario", DAYS[day])


ODD_VALUES: tuple[Any, ...] = (
    None,
    True,
    False,
    0,
    -1,
    7,
    2**53 + 1,
    2**63,
    10**400,
    -(10**400),
    0.5,
    -0.0,
    1e308,
    float("nan"),
    float("inf"),
    "",
    "07:00",
    "x",
    [],
    [1, "a"],
    ["a", "b"],
    {},
    {"start": 1, "end": 2},
    (1, 2),
    decimal.Decimal("2.5"),
    fractions.Fraction(1, 3),
    np.float32(2.5),
    np.float64(1.5),
    np.int64(3),
    np.bool_(True),
    b"bytes",
    MappingProxyType({"start": 1, "end": 2}),
    1j,
)


class Text(str):
    pass


class Whole(int):
    pass


class Real(float):
    pass


class Items(list):  # type: ignore[type-arg]
    pass


class Obj(dict):  # type: ignore[type-arg]
    pass


SUBCLASSED = (Text("room_1"), Whole(3), Real(2.5), Items(["a"]), Obj({"start": 1, "end": 2}))


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("value", [*ODD_VALUES, *SUBCLASSED], ids=repr)
def test_odd_values_in_every_field(model: str, value: Any) -> None:
    """Each field of each model given each odd value (the rest of the object valid
    where a valid object is at hand, else empty)."""
    base = _sample(model)
    check(model, value)
    for key in getattr(ours, model).known_keys():
        check(model, {**base, key: value})
        check(model, {**base, key: [value]})


def test_keys_that_are_not_strings() -> None:
    for key in (1, True, 1.5, None, (2, 3), b"x", 2**70):
        check("RawWindow", {key: 1, "start": 1, "end": 2})
        check("RawWindow", {"start": 1, key: 1})
        check("RawScenario", {**PAPER, key: 1})


def _sample(model: str) -> dict[str, Any]:
    """A valid object of ``model``, from the paper day."""
    samples = {
        "RawScenario": PAPER,
        "RawWindow": PAPER["horizon"],
        "RawUnavailable": {"start": 1, "end": 2, "reason": "cleaning"},
        "RawDistance": PAPER["distances"][0],
        "RawStation": PAPER["charging_stations"][0],
        "RawConsumption": PAPER["robots"][0]["consumption"],
        "RawRobot": PAPER["robots"][0],
        "RawEntry": next(u["schedule"][0] for u in PAPER["users"] if u.get("schedule")),
        "RawUser": PAPER["users"][0],
        "RawRoom": {"id": "r", "unavailable": [{"start": 1, "end": 2}]},
        "RawTelepresence": PAPER["telepresence"][0],
        "RawLead": {"min": 0, "max": 30},
        "RawBingo": PAPER["bingo"][0],
    }
    return dict(samples[model])


# ------------------------------------------------------------------ random days
JSON = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**70), max_value=2**70)
    | st.sampled_from([10**400, 2**63, -(2**63) - 1])
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=6)
    | st.sampled_from(["07:00", "room_1", "from", "notes", "start", "end", "id"]),
    lambda inner: (
        st.lists(inner, max_size=3)
        | st.dictionaries(
            st.sampled_from(["start", "end", "id", "x", "notes", "min"]), inner, max_size=3
        )
    ),
    max_leaves=6,
)


def _paths(value: Any, here: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path to a value inside ``value`` (itself included)."""
    found = [here]
    if isinstance(value, dict):
        for k, v in value.items():
            found += _paths(v, (*here, k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            found += _paths(v, (*here, i))
    return found


@st.composite
def mutants(draw: st.DrawFn) -> Any:
    """A valid day with one to four mutations: a value replaced, a key deleted or
    added (misspelt, unknown, or a known one), a list emptied or an item cloned."""
    day = copy.deepcopy(draw(st.sampled_from(DAYS[:3])))
    for _ in range(draw(st.integers(1, 4))):
        paths = _paths(day)
        path = draw(st.sampled_from(paths))
        if not path:
            continue
        parent = day
        for part in path[:-1]:
            parent = parent[part]
        last = path[-1]
        action = draw(st.sampled_from(["replace", "delete", "add", "clone", "misspell"]))
        if action == "replace":
            parent[last] = draw(JSON)
        elif action == "delete" and isinstance(parent, dict):
            del parent[last]
        elif action == "add" and isinstance(parent, dict):
            key = draw(st.sampled_from(["notes", "id", "start", "duraton", "zzz", "from_", "to"]))
            parent[key] = draw(JSON)
        elif action == "clone" and isinstance(parent, list):
            parent.append(copy.deepcopy(parent[last]))
        elif action == "misspell" and isinstance(parent, dict) and isinstance(last, str):
            parent[last + "s"] = parent.pop(last)
    return day


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(mutants())
def test_mutated_days_read_the_same(day: Any) -> None:
    check("RawScenario", day)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(MODELS), JSON)
def test_any_json_in_any_model(model: str, value: Any) -> None:
    check(model, value)


def test_the_loader_reports_what_pydantic_reported() -> None:
    """The message of ``parse_scenario``, end to end, on a few hand-made mistakes."""
    cases = [
        {**PAPER, "robots": [{**PAPER["robots"][0], "batery": 3}]},
        {**PAPER, "horizon": {"start": "07:00"}},
        {**PAPER, "distances": [{"from_": "a", "to": "b", "meters": "3"}]},
        {**PAPER, "bingo": [{**PAPER["bingo"][0], "min_participants": 2.0}]},
    ]
    for data in cases:
        with pytest.raises(ScenarioError) as err:
            parse_scenario(data, file="f.json")
        with pytest.raises(ValidationError) as ref:
            raw_pydantic.RawScenario.model_validate(data)
        assert str(err.value) == str(raw_pydantic.translate(ref.value, "f.json"))
