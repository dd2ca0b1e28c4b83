"""Planning with the cyclic garbage collector paused."""

from __future__ import annotations

import contextlib
import gc
from collections.abc import Iterator


@contextlib.contextmanager
def no_gc_pause() -> Iterator[None]:
    """The cyclic garbage collector off for the duration (then back as it was).

    Planning allocates many small objects that live as long as the plan (the
    model's goals and options, tokens, trail records, resolvers): each full
    collection walks all of them again, so with the collector on, a day costs
    more than in proportion to its size (measured: 26-29 % of the CPU time of
    an s200-s400 day, 7 % of a paper day).  Reference counting still frees
    everything that is not in a cycle; what is left is collected after the
    pause, once.  A full collection in the middle of a replan costs more than
    the replan (115 ms against 10 ms on a paper day in a process holding a few
    plans)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()
