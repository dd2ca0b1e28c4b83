"""Running tasks: here, in ``jobs`` local processes, or on a Dask distributed cluster.

Every path calls the same pure function, :func:`~.measure.run_task`, on the same
task dicts and returns the records in the tasks' order, so a run's results do not
depend on where it ran (times aside; ``tests/test_bench.py`` checks a
``LocalCluster`` against a local run).  ``on_done(record)`` is called as each task
finishes, in the order they finish (a progress bar).

* ``jobs=1``: one after the other in this process (the steadiest timings);
* ``jobs=N``: a pool of N processes started with ``spawn`` (no state inherited from a
  parent with threads, e.g. a progress bar's);
* ``cluster="tcp://HOST:PORT"``: a ``distributed.Client`` on that scheduler (the
  optional extra ``[cluster]``); its workers need this version of timelines installed,
  and the suites they run (peers, CP-SAT) installed there too.
"""

from __future__ import annotations

import multiprocessing
import uuid
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from typing import Any

from .measure import run_task

__all__ = ["CLUSTER_HINT", "ClusterError", "run_tasks"]

OnDone = Callable[[dict[str, Any]], None]

#: What installs the cluster client.
CLUSTER_HINT = "pip install 'timelines-planner[cluster]'"
#: How long to wait for the scheduler to answer.
CONNECT_TIMEOUT = "10s"


class ClusterError(RuntimeError):
    """The Dask cluster cannot be used: the extra is not installed, or the scheduler
    cannot be reached (the message says which, and what to do)."""


def run_tasks(
    tasks: Sequence[Mapping[str, Any]],
    *,
    jobs: int = 1,
    cluster: str | None = None,
    on_done: OnDone | None = None,
) -> list[dict[str, Any]]:
    """Run every task; the records, in the order of ``tasks``."""
    done = on_done or (lambda _record: None)
    if cluster is not None:
        return _on_cluster(tasks, cluster, done)
    if jobs <= 1 or len(tasks) <= 1:
        records = []
        for task in tasks:
            records.append(run_task(task))
            done(records[-1])
        return records
    return _in_pool(tasks, jobs, done)


def _in_pool(tasks: Sequence[Mapping[str, Any]], jobs: int, done: OnDone) -> list[dict[str, Any]]:
    records: list[dict[str, Any] | None] = [None] * len(tasks)
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=jobs, mp_context=context) as pool:
        index: dict[Future[dict[str, Any]], int] = {
            pool.submit(run_task, dict(task)): i for i, task in enumerate(tasks)
        }
        pending = set(index)
        try:
            while pending:
                finished, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in finished:
                    records[index[future]] = future.result()
                    done(records[index[future]])  # type: ignore[arg-type]
        except BaseException:
            for future in pending:
                future.cancel()
            raise
    return [r for r in records if r is not None]


def _client(address: str) -> Any:
    try:
        from distributed import Client
    except ImportError as err:
        raise ClusterError(
            f"--cluster needs Dask distributed, which is not installed: {CLUSTER_HINT}"
        ) from err
    try:
        return Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except (OSError, TimeoutError, ValueError) as err:
        raise ClusterError(
            f"--cluster {address}: cannot reach a Dask scheduler there ({err}); start one "
            "(dask scheduler, dask worker ADDRESS) or give the right tcp://HOST:PORT"
        ) from err


def _on_cluster(
    tasks: Sequence[Mapping[str, Any]], address: str, done: OnDone
) -> list[dict[str, Any]]:
    from distributed import as_completed

    client = _client(address)
    run = uuid.uuid4().hex[:8]
    try:
        keys = [f"timelines-bench-{run}-{i}" for i in range(len(tasks))]
        futures = client.map(run_task, [dict(t) for t in tasks], key=keys, pure=False)
        position = {f.key: i for i, f in enumerate(futures)}
        records: list[dict[str, Any] | None] = [None] * len(tasks)
        for future in as_completed(futures, loop=client.loop):
            record = future.result()
            records[position[future.key]] = record
            done(record)
        return [r for r in records if r is not None]
    finally:
        client.close()
