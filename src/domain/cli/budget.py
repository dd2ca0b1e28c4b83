"""The time limit of a command, covering all of it: loading, planning, checking.

A :class:`Budget` runs from ``started`` (default: when it is made).  Inside
:meth:`Budget.enforced` an interval timer (``SIGALRM``) interrupts whatever is
running shortly before the time is up (:data:`MARGIN` is left to unwind, report
and exit), raising :class:`OutOfTime` (a ``BaseException``, so no ``except
Exception`` in a library swallows it) that names the phase the command was in.  Where there
is no such timer (Windows, a thread other than the main one), the command
checks the clock between phases instead (:meth:`Budget.check`).
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

#: The share of the time limit (at most a quarter of a second) kept for unwinding
#: after the timer fires: freeing a half-built model of a large day takes a moment.
MARGIN = 0.05

#: Seconds after which the timer fires again when its :class:`OutOfTime` was lost.
REARM = 0.02


class OutOfTime(BaseException):
    """The command's time limit ran out; ``phase`` says during what."""

    def __init__(self, phase: str) -> None:
        super().__init__(phase)
        self.phase = phase


class Budget:
    """``seconds`` from now, and what the command is doing meanwhile (``phase``)."""

    def __init__(self, seconds: float, started: float | None = None) -> None:
        self.seconds = seconds
        self.deadline = (time.monotonic() if started is None else started) + seconds
        self.phase = "starting"

    def left(self) -> float:
        """Seconds until the deadline (negative once it has passed)."""
        return self.deadline - time.monotonic()

    def enter(self, phase: str) -> None:
        """Start ``phase``: out of time already is :class:`OutOfTime` for it."""
        self.phase = phase
        self.check()

    def check(self) -> None:
        """Raise :class:`OutOfTime` if the deadline has passed."""
        if self.left() <= 0:
            raise OutOfTime(self.phase)

    @contextmanager
    def enforced(self) -> Iterator[None]:
        """Interrupt the block with :class:`OutOfTime` at the deadline, where the
        platform allows; the timer is always cancelled on the way out."""
        self.check()
        if (
            not hasattr(signal, "setitimer")
            or threading.current_thread() is not threading.main_thread()
        ):
            yield
            return

        def alarm(signum: int, frame: FrameType | None) -> None:
            # Raised where Python cannot pass it on (in a garbage-collector callback or a
            # __del__) the exception is only reported, so the timer fires again shortly:
            # until it gets through, and the ``finally`` below stops it.
            signal.setitimer(signal.ITIMER_REAL, REARM)
            raise OutOfTime(self.phase)

        previous = signal.signal(signal.SIGALRM, alarm)
        try:
            margin = min(MARGIN * self.seconds, 0.25)
            signal.setitimer(signal.ITIMER_REAL, max(self.left() - margin, 1e-6))
            yield
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, previous)
