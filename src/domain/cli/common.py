"""What the commands share: exit codes, the errors that map to them, loading input
files, checking and writing output files.

Every command imports this module, ``--version`` and ``--help`` included, so the
scenario's loader and ``importlib.metadata`` are imported by the functions that
use them, not here (``plan``, whose time limit leaves the imports out, imports
``domain.scenario`` at its top, before its clock starts).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..outputs.files import MissingDirectoryError, write_atomic

if TYPE_CHECKING:
    from ..scenario import Scenario

#: Every request served (``plan``); the plan is valid (``validate``); done (the others).
EXIT_OK = 0
#: A valid plan, written, that leaves some requests unserved (``unscheduled`` says why).
EXIT_PARTIAL = 1
#: Bad input (a file, an option): the message names it and the fix; nothing written.
EXIT_INPUT = 2
#: The validator rejected a plan: from ``plan`` a bug (nothing written); from
#: ``validate`` the given plan breaks the rules listed.
EXIT_REJECTED = 3
#: An internal error (a bug): the message says how to report it (traceback with --debug).
EXIT_INTERNAL = 4
#: No plan at all, not even the fallback (the time limit ran out first): nothing written.
EXIT_GAVE_UP = 5
#: Stopped by the user (Ctrl-C).
EXIT_INTERRUPTED = 130

#: The earlier name of :data:`EXIT_REJECTED`.
EXIT_BUG = EXIT_REJECTED

#: The exit codes as ``--help`` shows them.
EXIT_CODES_HELP = (
    f"Exit codes: {EXIT_OK} done (plan: every request served; validate: the plan is valid); "
    f"{EXIT_PARTIAL} a valid plan written, some requests not served ('unscheduled' says why); "
    f"{EXIT_INPUT} bad input, nothing written; "
    f"{EXIT_REJECTED} the validator rejected a plan (plan: a bug, nothing written; "
    "validate: the violations are listed); "
    f"{EXIT_INTERNAL} internal error (a bug; --debug shows the traceback); "
    f"{EXIT_GAVE_UP} gave up: no plan at all within the time limit, nothing written."
)


#: The name the package is installed under (``pip install timelines-planner``); the
#: import package and the command are both ``timelines``.
DISTRIBUTION = "timelines-planner"

#: How to report a bug, for the messages of exit codes 3 and 4.
REPORT_HINT = (
    "please report it to the timelines maintainers (the project's issue tracker) with the "
    "command line, the input files and what the same command prints with --debug"
)


def package_version() -> str:
    """The installed distribution's version, else the import package's ``__version__``."""
    import importlib.metadata

    try:
        return importlib.metadata.version(DISTRIBUTION)
    except importlib.metadata.PackageNotFoundError:
        import timelines

        return str(timelines.__version__)


class InputError(Exception):
    """Bad command-line input: a message for the user, exit 2."""


class GaveUp(Exception):
    """No plan at all, not even the fallback: a message for the user, exit 5."""


#: The engine name of our own planner (``--engine``; ``domain.peers.OURS``).
OURS = "timelines"


def is_peer(engine: str) -> bool:
    """Whether ``--engine NAME[:ENCODING]`` names a peer, not ours: what
    ``domain.peers.parse_engine`` reads, without importing the peers (start-up)."""
    return engine.partition(":")[0].strip().lower() != OURS


def load(path: str) -> Scenario:
    """The scenario at ``path``; a file that cannot be used is bad input."""
    return load_with_data(path)[1]


def load_with_data(path: str) -> tuple[dict[str, Any], Scenario]:
    """The scenario file's JSON object (read once, for the validator) and the scenario."""
    from ..scenario import ScenarioError, parse_scenario, read_json

    try:
        data = read_json(path)
        return data, parse_scenario(data, file=path)
    except ScenarioError as err:
        raise InputError(str(err)) from err


def read_document(path: str) -> Any:
    """The JSON document at ``path`` (a plan or a trace), read like a scenario: UTF-8
    JSON up to :data:`~domain.scenario.MAX_BYTES`; a file that cannot be read is bad input."""
    from ..scenario import ScenarioError, read_json

    try:
        return read_json(path)
    except ScenarioError as err:
        raise InputError(str(err)) from err


def check_out(path: str | None) -> None:
    """Fail early (before any work) if ``path`` cannot be written."""
    if path is None:
        return
    if Path(path).is_dir():
        raise InputError(f"{path} is a directory; give a file name")
    if not Path(path).resolve().parent.is_dir():
        raise InputError(f"{path}: directory {Path(path).parent} does not exist; create it first")


def write_out(path: str, text: str) -> None:
    """Write ``text`` to ``path`` atomically; a file that cannot be written is bad
    input (the target is left as it was)."""
    try:
        write_atomic(path, text)
    except MissingDirectoryError as err:
        raise InputError(str(err)) from err
    except OSError as err:
        raise InputError(f"{path}: cannot write ({err.strerror or err}); nothing written") from err
