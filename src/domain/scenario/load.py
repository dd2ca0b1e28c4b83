"""Reading a scenario: a file or a JSON object in, a validated :class:`Scenario` out."""

from __future__ import annotations

import os
from typing import Any

from .convert import convert
from .errors import ScenarioError, json_kind
from .jsonfile import read_json
from .raw import RawScenario, ShapeError, translate
from .types import Scenario


def load_scenario(path: str | os.PathLike[str]) -> Scenario:
    """Read, parse and validate the scenario file at ``path``.

    Raises :class:`ScenarioError` if the file is missing, too large, not UTF-8,
    not JSON (the message gives line:column), or not a valid scenario.
    """
    file = os.fspath(path)
    return parse_scenario(read_json(file), file=file)


def parse_scenario(data: Any, file: str | None = None) -> Scenario:
    """Validate the scenario JSON object ``data`` (a dict); ``file`` is used in errors."""
    if not isinstance(data, dict):
        raise ScenarioError(
            file,
            "",
            f"expected a JSON object, got {json_kind(data)}",
            "write one object with name, horizon, ... (see formats.md)",
        )
    try:
        raw = RawScenario.model_validate(data)
    except ShapeError as err:
        raise translate(err, file) from None
    try:
        return convert(raw)
    except ScenarioError as err:
        raise err.with_file(file) from None
