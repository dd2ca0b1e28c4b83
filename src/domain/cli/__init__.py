"""The ``timelines`` command.

Exit codes (:mod:`.common` defines them; ``--help`` and the README list them):
0 done (``plan``: every request served; ``validate``: the plan is valid);
1 a valid plan, written, that leaves some requests unserved (``unscheduled``
says why); 2 bad input (the message names the file, the field and the fix;
nothing written); 3 the validator rejected a plan (from ``plan`` a bug, nothing
written; from ``validate`` the violations are listed); 4 an internal error (a
bug: the message says how to report it, ``--debug`` shows the traceback);
5 gave up: no plan at all, not even the fallback, within the time limit
(nothing written); 130 interrupted.

:func:`main` catches everything and maps it to these codes; no library code
prints or exits.  One module per command (``plan``, ``simulate``,
``validate``, ``generate``, ``export_pddl``, ``db``, ``serve``, ``bench``), each with
``register(subparsers)`` and its ``run(args)``; ``common`` holds what they
share (exit codes, the errors that map to them, loading files, checking and
writing output files), ``budget`` the time limit of a command.  A new command
is a new module with a row in :data:`COMMANDS` (its name, its module, the
one-line help its ``register`` gives it).

Start-up: a process runs one command, so :func:`main` imports that command's
module only, and with it what the command needs (the planner, the executive,
the server...), while it builds the parser: before the command's clock starts.
The other commands are named in the parser (from :data:`COMMANDS`) but not
imported, and ``--version`` looks the version up only when asked.  Importing
this package costs little more than argparse (``tests/test_startup.py``;
``benchmarks/startup.py`` times the commands).
"""

from __future__ import annotations

import argparse
import importlib
import sys
import time
import traceback
from collections.abc import Sequence
from types import ModuleType
from typing import Any

from .common import (
    EXIT_CODES_HELP,
    EXIT_GAVE_UP,
    EXIT_INPUT,
    EXIT_INTERNAL,
    EXIT_INTERRUPTED,
    REPORT_HINT,
    GaveUp,
    InputError,
    package_version,
)

#: The commands, in the order ``timelines --help`` lists them: the name, its module
#: (``domain.cli.<module>``, imported only to run it or show its help) and the one-line
#: help that module's ``register`` gives it (``tests/test_startup.py`` keeps them equal).
COMMANDS: tuple[tuple[str, str, str], ...] = (
    ("plan", "plan", "plan a day and print the schedule"),
    ("simulate", "simulate", "execute a day on simulated robots, with disturbances, and log it"),
    ("validate", "validate", "check a plan or an executed day (trace) against a scenario"),
    ("generate", "generate", "write a seeded generated day"),
    (
        "export-pddl",
        "export_pddl",
        "write PDDL 2.2 domain and problem files (and a plan as a PDDL plan)",
    ),
    ("db", "db", "import a scenario into the server's database, or export it"),
    ("serve", "serve", "serve the administrators' web page and API"),
    ("bench", "bench", "benchmark the planner on suites of days, against CP-SAT and peers"),
)

#: :func:`build_parser`'s default: every command's options.
ALL = "all"


def command_module(module: str) -> ModuleType:
    """The module ``domain.cli.<module>`` of a command, imported now."""
    return importlib.import_module(f"{__name__}.{module}")


def build_parser(command: str | None = ALL) -> argparse.ArgumentParser:
    """The argument parser (exposed for tests and docs): every command's options, or
    only ``command``'s (``None``: no command's); the others are named, with their
    help, for ``--help`` and for argparse's "invalid choice" message, and their
    modules are not imported."""
    p = argparse.ArgumentParser(
        prog="timelines",
        description="Plan, check and export the day of a team of assistive robots "
        "in a retirement home (timeline-based planning).",
        epilog=EXIT_CODES_HELP,
    )
    p.add_argument("--version", action=_Version, help="show program's version number and exit")
    p.add_argument("--debug", action="store_true", help="on an internal error, show the traceback")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name, module, help_line in COMMANDS:
        if command in (ALL, name):
            command_module(module).register(sub)
        else:
            sub.add_parser(name, help=help_line)
    for command_parser in sub.choices.values():
        # --debug after the command too; SUPPRESS keeps the command from resetting it
        command_parser.add_argument(
            "--debug", action="store_true", default=argparse.SUPPRESS, help=argparse.SUPPRESS
        )
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``timelines`` console script: run a command, return its exit code.

    Never raises: every outcome, a crash included, is one of the exit codes above.
    ``argv`` ``None`` means this process is the command (``sys.argv``).  The
    command's clock (``args.started``, for a time limit) starts once its options
    are parsed, when its work starts (e.g. reading the scenario): Python's
    start-up, the imports and building the parser are not counted.
    """
    words = sys.argv[1:] if argv is None else list(argv)
    try:
        parser = build_parser(_command(words))  # imports the command's module
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BaseException as err:  # noqa: BLE001 - a command that cannot be imported is a bug
        return _internal_error(err, debug="--debug" in words)
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help, --version, or a usage error argparse has reported
        return stop.code if isinstance(stop.code, int) else EXIT_INPUT
    args.started = time.monotonic()
    try:
        return int(args.func(args))
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_INPUT
    except GaveUp as err:
        print(f"error: {err}", file=sys.stderr)
        return EXIT_GAVE_UP
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BaseException as err:  # noqa: BLE001 - the top: every crash becomes exit 4
        return _internal_error(err, debug=getattr(args, "debug", False))


def _command(argv: Sequence[str]) -> str | None:
    """The command ``argv`` names, as argparse will read it: the first argument that is
    not an option (``timelines`` itself takes only options without a value), or ``None``."""
    return next((a for a in argv if not a.startswith("-")), None)


class _Version(argparse.Action):
    """``--version``: print ``timelines VERSION`` and exit, like argparse's own action,
    but look the version up only when asked (``importlib.metadata`` alone costs more
    than the rest of building the parser)."""

    def __init__(self, option_strings: Sequence[str], dest: str, **kwargs: Any) -> None:
        kwargs.update(nargs=0, default=argparse.SUPPRESS)
        super().__init__(option_strings, argparse.SUPPRESS, **kwargs)

    def __call__(self, parser: argparse.ArgumentParser, *_: Any) -> None:
        sys.stdout.write(f"{parser.prog} {package_version()}\n")
        parser.exit()


def _internal_error(err: BaseException, *, debug: bool) -> int:
    """Report a crash as the bug it is: what happened, how to report it, and the
    traceback only under ``--debug``."""
    if debug:
        traceback.print_exception(type(err), err, err.__traceback__, file=sys.stderr)
    try:
        lines = str(err).splitlines()
    except Exception:  # noqa: BLE001 - an exception that cannot even say what it is
        lines = []
    text = lines[0][:300] if lines else ""
    print(
        f"internal error: {type(err).__name__}{': ' + text if text else ''}\n"
        f"This is a bug in timelines {package_version()}, not a problem with the input: "
        f"{REPORT_HINT}.",
        file=sys.stderr,
    )
    return EXIT_INTERNAL
