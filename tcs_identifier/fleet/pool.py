# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Where the tasks of a batch run: this process, a local process pool, a Dask cluster.

Each executor takes a picklable function of one item and the items, and yields the
results in the items' order as soon as each one and those before it are done (a long
batch streams its output).  The pools take the items in ``order`` (by default as given;
:func:`largest_first` puts the biggest inputs first, so that the last tasks are short and
the workers finish together).  A task that raised in the executor itself (a worker process
that died, a task the cluster lost) yields ``on_error(item, exc)`` in its place and the
batch goes on.

- :func:`serial`: in this process, one after the other.
- :func:`processes`: a ``concurrent.futures.ProcessPoolExecutor`` of ``jobs`` worker
  processes started with ``spawn`` (a fresh interpreter: nothing of numba's or LLVM's
  state is forked); each worker keeps its imports and compiled kernels between tasks.
- :func:`cluster`: a Dask distributed cluster (``distributed.Client(address)``), one item
  per task; the workers must import the same tcs_identifier (the same environment).
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
import multiprocessing
import os
from typing import Callable, Iterable, Iterator, List, Optional, Sequence, TypeVar

from ..errors import TcsError

T = TypeVar('T')
R = TypeVar('R')

#: Seconds to wait for a Dask scheduler to answer.
CONNECT_TIMEOUT = 10.0
#: How to install Dask distributed, in the one-line error when it is missing.
INSTALL = 'pip install -c constraints.txt distributed'


class PoolError(TcsError):
    """An executor could not start (no such scheduler, Dask not installed)."""


def _size(path: str) -> int:
    """Return the bytes of a file, or of the files in a folder (a bag); 0 if unreadable."""
    try:
        if os.path.isdir(path):
            return sum(e.stat().st_size for e in os.scandir(path) if e.is_file())
        return os.path.getsize(path)
    except OSError:
        return 0


def largest_first(paths: Sequence[str]) -> List[int]:
    """Return the indices of ``paths``, biggest input first (ties: in the given order)."""
    sizes = [_size(p) for p in paths]
    return sorted(range(len(paths)), key=lambda k: -sizes[k])


def _submit(submit, items: list, order: Optional[Sequence[int]]) -> list:
    """Submit every item in ``order``; return the futures in the items' order."""
    futures: list = [None] * len(items)
    for k in (range(len(items)) if order is None else order):
        futures[k] = submit(items[k])
    return futures


def serial(fn: Callable[[T], R], items: Iterable[T],
           on_error: Callable[[T, BaseException], R]) -> Iterator[R]:
    """Yield ``fn(item)`` for each item, in this process."""
    for item in items:
        try:
            yield fn(item)
        except Exception as exc:  # noqa: B902 - the batch goes on
            yield on_error(item, exc)


def processes(fn: Callable[[T], R], items: Iterable[T], jobs: int,
              on_error: Callable[[T, BaseException], R],
              order: Optional[Sequence[int]] = None) -> Iterator[R]:
    """Yield ``fn(item)`` for each item, run on ``jobs`` local worker processes."""
    items = list(items)
    context = multiprocessing.get_context('spawn')
    pool = ProcessPoolExecutor(max_workers=max(1, min(jobs, len(items) or 1)),
                               mp_context=context)
    try:
        futures = _submit(lambda item: pool.submit(fn, item), items, order)
        for item, future in zip(items, futures):
            try:
                yield future.result()
            except Exception as exc:  # noqa: B902 - a worker died: its item fails, not all
                yield on_error(item, exc)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def connect(address: str):
    """Return a ``distributed.Client`` of the scheduler at ``address``; PoolError if none."""
    try:
        from distributed import Client
    except ImportError:
        raise PoolError('--scheduler needs the Python package distributed (%s)'
                        % INSTALL) from None
    try:
        return Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except Exception as exc:  # noqa: B902 - a bad address or no scheduler: one line
        raise PoolError('--scheduler: cannot connect to %s: %s: %s'
                        % (address, type(exc).__name__, exc)) from None


def cluster(fn: Callable[[T], R], items: Iterable[T], address: str,
            on_error: Callable[[T, BaseException], R],
            order: Optional[Sequence[int]] = None) -> Iterator[R]:
    """Yield ``fn(item)`` for each item, one Dask task per item on the cluster at ``address``."""
    items = list(items)
    client = connect(address)
    try:
        futures = _submit(lambda item: client.submit(fn, item, pure=False), items, order)
        for item, future in zip(items, futures):
            try:
                yield future.result()
            except Exception as exc:  # noqa: B902 - a lost task: its item fails, not all
                yield on_error(item, exc)
            future.release()
    finally:
        client.close()
