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
prints or exits.  One module per command (``plan``, ``validate``,
``generate``, ``export_pddl``), each with ``register(subparsers)`` and its
``run(args)``; ``common`` holds what they share (exit codes, the errors that
map to them, loading files, checking and writing output files), ``budget`` the
time limit of a command.  A new command is a new module listed in
:data:`COMMANDS`.
"""

from __future__ import annotations

import argparse
import sys
import time
import traceback
from collections.abc import Sequence

from . import bench, db, export_pddl, generate, plan, serve, simulate, validate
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

#: The commands, in the order ``timelines --help`` lists them.
COMMANDS = (plan, simulate, validate, generate, export_pddl, db, serve, bench)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (exposed for tests and docs)."""
    p = argparse.ArgumentParser(
        prog="timelines",
        description="Plan, check and export the day of a team of assistive robots "
        "in a retirement home (timeline-based planning).",
        epilog=EXIT_CODES_HELP,
    )
    p.add_argument("--version", action="version", version=f"%(prog)s {package_version()}")
    p.add_argument("--debug", action="store_true", help="on an internal error, show the traceback")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.register(sub)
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
    parser = build_parser()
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
