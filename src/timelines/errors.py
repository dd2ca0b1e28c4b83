"""The engine's exception hierarchy.

Every error the engine raises on purpose derives from :class:`TimelinesError`, so a
caller can catch the library's failures without catching programming errors.
Messages name the culprit (the timepoint, token, timeline or goal) and, where there
is one, the fix.
"""

from __future__ import annotations


class TimelinesError(Exception):
    """Base class of every error raised by :mod:`timelines`."""


class ModelError(TimelinesError, ValueError):
    """A problem was built wrongly: unknown timeline, bad value, bad bounds..."""
