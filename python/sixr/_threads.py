"""Thread control: ``sixr.threads(n)``, the one way to choose how many threads the
Rust core's batch calls use.

>>> import numpy as np, sixr
>>> robot = sixr.Robot.ur5()
>>> with sixr.threads(2):
...     T = robot.fk(np.zeros((10_000, 6)))    # on a pool of 2 threads
>>> sixr.threads.current() is None             # back to the default
True

Inside the ``with`` block every batch call made by this thread (or by an asyncio task
that inherits the context) runs on a pool of ``n`` threads: ``Robot.fk``,
``jacobian``, ``ik``, ``select``, ``ik_nearest``, ``Trajectory.sample`` /
``positions``, ``sixr.cartesian`` paths, ``sixr.stream`` and ``sixr.dask`` (whose
block tasks carry the number taken when the graph is built). ``n = 1`` runs on the
calling thread; ``None`` restores the default: ``RAYON_NUM_THREADS`` when set, else
all cores. At most ``max(8, 2 × cores)`` threads start (see ``threads.in_use()``).
Results are bit for bit the same for every ``n``: the kernels split work into chunks
of a fixed number of rows, whatever the number of threads.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import AbstractContextManager, contextmanager
from contextvars import ContextVar

__all__ = ["MAX_THREADS", "threads"]

#: The largest ``n`` accepted (the core's bound, far above any core count).
MAX_THREADS = 1024

_REQUEST: ContextVar[int | None] = ContextVar("sixr_threads", default=None)


def _check(n: object) -> int | None:
    if n is None:
        return None
    if isinstance(n, bool) or not isinstance(n, int):
        raise TypeError(f"threads: expected an int from 1 to {MAX_THREADS} or None, got {n!r}")
    if not 1 <= n <= MAX_THREADS:
        raise ValueError(f"threads: expected 1 to {MAX_THREADS} threads or None, got {n}")
    return n


class _Threads:
    """``sixr.threads(n)``: a context manager running the core's batch calls made
    inside it on ``n`` threads (``None``: the default). ``sixr.threads.current()`` is
    the number asked for here (``None``: the default), ``sixr.threads.in_use()`` the
    number a call made here runs on."""

    MAX = MAX_THREADS

    @staticmethod
    @contextmanager
    def _scope(n: int | None) -> Iterator[None]:
        token = _REQUEST.set(n)
        try:
            yield
        finally:
            _REQUEST.reset(token)

    def __call__(self, n: int | None) -> AbstractContextManager[None]:
        return self._scope(_check(n))

    @staticmethod
    def current() -> int | None:
        """The number of threads asked for in the innermost ``sixr.threads`` block of
        this context (``None``: the default, ``RAYON_NUM_THREADS`` or all cores)."""
        return _REQUEST.get()

    @staticmethod
    def in_use() -> int:
        """The number of threads a batch call made here runs on: the request, as far
        as the system could start them (a pool that cannot start is retried with half
        the threads, down to the calling thread alone: 1)."""
        from . import _core

        return _core.thread_count(_REQUEST.get())

    def __repr__(self) -> str:
        return "<sixr.threads: a context manager; sixr.threads(n) with n threads>"


threads = _Threads()


def current() -> int | None:
    """Shorthand of :meth:`sixr.threads.current` for the wrappers."""
    return _REQUEST.get()
