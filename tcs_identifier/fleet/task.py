# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
One input of a batch: identified as ``tcs-identify DATA --json`` does, as one record.

:func:`identify_source` is the unit of work of every executor (:mod:`.pool`): the same
function runs in the command's own process, in a local worker process and on a Dask
worker, so every executor gives the same record for the same input.  It never raises:
bad input, a damaged file or an internal error becomes the record's ``error`` key, so
one failing input does not stop a batch.  What the run would print on stderr (warnings,
dropped samples) is returned with the record, for the command to print in order.

The compiled model kernels stay loaded in the worker between tasks (the process-level
caches of :func:`tcs_identifier.core.kernel.load_generated` and
``Identifier._warm``, keyed by the kernel's generated source): a worker compiles, or
loads from numba's on-disk cache, each (model, law) once, whatever the number of inputs.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
from dataclasses import dataclass, field
import io
import os
import threading
import time
from typing import List, Optional

from ..core import kernel
from ..errors import TcsError


@dataclass
class Outcome:
    """The record of one input and what its run said on stderr."""

    record: dict                    # {'source': ..., the --json keys} or {'source', 'error'}
    messages: List[str] = field(default_factory=list)
    seconds: float = 0.0            # wall time of the task in the worker
    cpu: float = 0.0                # CPU time of the task in the worker (process_time)
    kernels: int = 0                # kernels loaded in the worker's process after the task
    worker: int = 0                 # the process id of the worker that ran it


def error_text(exc: BaseException) -> str:
    """Return the one-line message of a failed input (as ``tcs-identify`` prints it)."""
    from ..cli.identify import INPUT_ERRORS
    if isinstance(exc, (TcsError,) + INPUT_ERRORS):
        text = str(exc)
    else:
        text = 'internal error: %s: %s' % (type(exc).__name__, exc)
    return ' '.join(text.split())


_FOLDER = threading.Lock()
"""Held while a task runs in another folder than its process's (the folder is per process)."""
_START = os.getcwd()
"""The folder this process started in (a Dask worker's may not be the command's)."""


@contextlib.contextmanager
def _in_folder(base: Optional[str]):
    """Run the block in ``base`` (the submitting command's folder) if the process is elsewhere."""
    if base is None or os.path.abspath(base) == _START:
        yield
        return
    if not os.path.isdir(base):
        raise TcsError('the folder %s of the batch does not exist on this worker (relative '
                       'paths are read from the folder tcs-identify ran in)' % base)
    with _FOLDER, contextlib.chdir(base):
        yield


def identify_source(options: argparse.Namespace, source: str,
                    base: Optional[str] = None) -> Outcome:
    """
    Identify ``source`` with the options of ``tcs-identify`` (``options``: its parsed args).

    The record is ``{'source': source}`` followed by the ``--json`` object of a
    single-input run; when the run stopped early or could not start, it has ``error``
    (one line).  Options that write files per run (``--out-csv``, ``--out-bag``,
    ``--save``) are the caller's to refuse.  ``base``: the folder relative paths (the
    source, ``--model``, ``--initial``, ``--sources``) are read from, the submitting
    command's; a worker elsewhere runs the task there (one task at a time per process).
    """
    from ..cli.identify import identify, prepare, PROG, result
    start, cpu = time.monotonic(), time.process_time()
    args = copy.copy(options)
    args.data = source
    args.map = list(options.map)
    args.quiet = True
    record: dict = {'source': source}
    err = io.StringIO()
    try:
        with _in_folder(base), contextlib.redirect_stderr(err):
            prep = prepare(args, PROG)
            done = identify(args, prep, PROG)
            record.update(result(args, prep, done, PROG))
    except KeyboardInterrupt:
        raise
    except Exception as exc:  # noqa: B902 - one input's failure is its record, never a crash
        record['error'] = error_text(exc)
    messages = [line for line in err.getvalue().splitlines() if line.strip()]
    return Outcome(record, messages, time.monotonic() - start, time.process_time() - cpu,
                   kernel.loaded(), os.getpid())


def run_item(options: argparse.Namespace, item) -> Outcome:
    """Run one ``(source, base)`` item of a batch (the function the executors call)."""
    source, base = item
    return identify_source(options, source, base)


def failed(item, exc: BaseException) -> Outcome:
    """Return the outcome of an item whose task the executor lost (a worker died)."""
    return Outcome({'source': item[0], 'error': error_text(exc)})
