"""Where independent tasks run: in this process, or on a dask.distributed cluster.

Every Monte-Carlo run of robid goes through one :class:`Executor`: the same call
``executor.map(fn, context, items)`` runs ``fn(context, item)`` for every item, in this
process (:class:`SerialExecutor`) or on the workers of a dask.distributed cluster
(:class:`DistributedExecutor`: a ``LocalCluster`` sized to the machine, or an existing
scheduler at ``tcp://HOST:PORT``). ``context`` (the data shared by every task, e.g. a
noise-free simulation) is sent to each worker once; results come back in the order of
``items`` whatever order the tasks finish in, so a run does not depend on where it ran.

``distributed`` is imported only when a cluster is opened.
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from typing import Any, Protocol, TypeVar

C = TypeVar("C")
T = TypeVar("T")
R = TypeVar("R")

#: ``tcp://HOST:PORT`` of an existing dask scheduler.
_ADDRESS = re.compile(r"^tcp://[A-Za-z0-9_.\-\[\]:]+:\d{1,5}$")
SCHEDULERS_HELP = "serial, local or tcp://HOST:PORT"


class Executor(Protocol):
    """Runs ``fn(context, item)`` for every item and returns the results in item order."""

    @property
    def label(self) -> str:
        """What runs the tasks, e.g. ``"serial"`` or ``"local (2 workers)"``."""
        ...

    @property
    def n_workers(self) -> int:
        """Number of processes that run tasks."""
        ...

    def map(self, fn: Callable[[C, T], R], context: C, items: Sequence[T], *,
            progress: Callable[[int], None] | None = None) -> list[R]:
        """``[fn(context, item) for item in items]``; ``progress(k)`` after ``k`` more
        tasks finished."""
        ...


class SerialExecutor:
    """Runs every task in this process, one after the other.

    Examples
    --------
    >>> SerialExecutor().map(lambda c, x: c * x, 10, [1, 2, 3])
    [10, 20, 30]
    """

    label = "serial"
    n_workers = 1

    def map(self, fn: Callable[[C, T], R], context: C, items: Sequence[T], *,
            progress: Callable[[int], None] | None = None) -> list[R]:
        """``[fn(context, item) for item in items]`` (see :class:`Executor`)."""
        out = []
        for item in items:
            out.append(fn(context, item))
            if progress is not None:
                progress(1)
        return out


class DistributedExecutor:
    """Runs the tasks on a dask.distributed cluster through ``client``.

    One task per item; ``context`` is scattered to every worker once (broadcast).
    Open one with :func:`open_executor` (which also closes the cluster it started).
    """

    def __init__(self, client: Any, label: str) -> None:
        self._client = client
        self._label = label

    @property
    def label(self) -> str:
        """``"<label> (<n> workers)"``."""
        return f"{self._label} ({self.n_workers} workers)"

    @property
    def address(self) -> str:
        """``tcp://HOST:PORT`` of the scheduler (another process may connect to it)."""
        return str(self._client.scheduler.address)

    @property
    def n_workers(self) -> int:
        """Workers currently connected to the scheduler."""
        return len(self._client.scheduler_info(n_workers=-1)["workers"])

    def map(self, fn: Callable[[C, T], R], context: C, items: Sequence[T], *,
            progress: Callable[[int], None] | None = None) -> list[R]:
        """``[fn(context, item) for item in items]`` on the cluster (see :class:`Executor`)."""
        from distributed import as_completed

        if not items:
            return []
        shared = self._client.scatter(context, broadcast=True, hash=False)
        futures = [self._client.submit(fn, shared, item, pure=False) for item in items]
        try:
            for _ in as_completed(futures):
                if progress is not None:
                    progress(1)
            return list(self._client.gather(futures))
        finally:
            self._client.cancel([*futures, shared])


def local_workers() -> int:
    """Worker processes of a ``local`` cluster: the CPUs this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def check_scheduler(scheduler: str) -> str:
    """``scheduler`` if it is ``serial``, ``local`` or ``tcp://HOST:PORT``, else ValueError.

    Examples
    --------
    >>> check_scheduler("tcp://127.0.0.1:8786")
    'tcp://127.0.0.1:8786'
    >>> check_scheduler("threads")
    Traceback (most recent call last):
    ...
    ValueError: scheduler must be serial, local or tcp://HOST:PORT, got 'threads'
    """
    if not isinstance(scheduler, str) or not (scheduler in ("serial", "local")
                                              or _ADDRESS.match(scheduler)):
        raise ValueError(f"scheduler must be {SCHEDULERS_HELP}, got {scheduler!r}")
    return scheduler


@contextmanager
def open_executor(scheduler: str = "serial", *, n_workers: int | None = None,
                  connect_timeout: float = 10.0) -> Iterator[Executor]:
    """An :class:`Executor` for ``scheduler``, closed (with its cluster) on exit.

    Parameters
    ----------
    scheduler : {"serial", "local"} or str
        ``"serial"``: this process. ``"local"``: a ``distributed.LocalCluster`` of
        ``n_workers`` single-threaded worker processes on 127.0.0.1, dashboard off.
        ``"tcp://HOST:PORT"``: the workers of an existing dask scheduler (started with
        ``dask scheduler`` and ``dask worker tcp://HOST:PORT``).
    n_workers : int, optional
        Workers of a ``local`` cluster, in ``[1, 256]`` (default: :func:`local_workers`).
    connect_timeout : float
        Seconds to wait for the scheduler at ``tcp://HOST:PORT``, in ``(0, 3600]``.

    Raises
    ------
    ValueError
        An unknown scheduler or a bad ``n_workers``.
    ImportError
        ``local`` or ``tcp://`` without dask.distributed installed (``pip install
        'jacobidiff[dask]'``).
    OSError
        No scheduler answers at the address within ``connect_timeout``.

    Examples
    --------
    >>> with open_executor("serial") as ex:
    ...     ex.map(pow, 2, [1, 2, 3])
    [2, 4, 8]
    """
    check_scheduler(scheduler)
    if n_workers is not None and (isinstance(n_workers, bool) or not isinstance(n_workers, int)
                                  or not 1 <= n_workers <= 256):
        raise ValueError(f"n_workers must be an integer in [1, 256], got {n_workers!r}")
    if not (isinstance(connect_timeout, (int, float)) and 0 < connect_timeout <= 3600):
        raise ValueError(f"connect_timeout must be in (0, 3600] s, got {connect_timeout!r}")
    if scheduler == "serial":
        yield SerialExecutor()
        return
    try:
        from distributed import Client, LocalCluster
    except ImportError as exc:
        raise ImportError(f"scheduler {scheduler!r} needs dask.distributed (pip install "
                          f"'jacobidiff[dask]'): {exc}") from None
    if scheduler == "local":
        # dashboard off; the scheduler's small HTTP server on a free port of 127.0.0.1
        # (its default, 8787, may be taken by another cluster)
        with LocalCluster(n_workers=n_workers or local_workers(), threads_per_worker=1,
                          processes=True, host="127.0.0.1", dashboard_address=None,
                          scheduler_kwargs={"dashboard": False,
                                            "dashboard_address": "127.0.0.1:0"}) as cluster, \
                Client(cluster) as client:
            yield DistributedExecutor(client, "local")
        return
    try:
        client = Client(scheduler, timeout=f"{connect_timeout}s")
    except (OSError, TimeoutError) as exc:
        raise OSError(f"no dask scheduler answers at {scheduler} ({type(exc).__name__})"
                      ) from None
    with client:
        yield DistributedExecutor(client, scheduler)


__all__ = ["DistributedExecutor", "Executor", "SerialExecutor", "check_scheduler",
           "local_workers", "open_executor"]
