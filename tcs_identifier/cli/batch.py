# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
``tcs-identify DATA... [--jobs N | --scheduler ADDRESS]``: a batch of inputs (docs/fleet.md).

Every input is identified as a single ``tcs-identify DATA`` run would
(:func:`tcs_identifier.fleet.task.identify_source`), in this process, on ``--jobs N``
local worker processes or on a Dask cluster (``--scheduler``).  The results come out in
input order: with ``--json`` one JSON object per line (JSON Lines), each with ``source``
first; else per input a header line ``== SOURCE ==`` and its tables.  A failing input is
its own line (with ``error``) and the batch goes on.  Exit status: 0 when every input ran
and every estimate is trusted, 3 when some estimate is not trusted, 2 when some input
failed (:func:`status`).
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import sys
import time
from typing import Sequence

from .common import CliError, Progress
from .table import format_result
from ..fleet import pool
from ..fleet.task import failed, run_item

#: Options that write one file per run: refused for a batch (which run's would it be?).
PER_RUN = (('out_csv', '--out-csv'), ('out_bag', '--out-bag'), ('save', '--save'))
#: Exit statuses of a batch.
ALL_TRUSTED, FAILED, UNTRUSTED = 0, 2, 3


def add_batch_arguments(p: argparse.ArgumentParser) -> None:
    """Add ``--jobs`` and ``--scheduler`` (tcs-identify)."""
    p.add_argument('--jobs', '-j', type=int, metavar='N',
                   help='identify the inputs on N local worker processes (a batch: JSON Lines '
                   'with --json, exit status 0/3/2; docs/fleet.md)')
    p.add_argument('--scheduler', metavar='ADDRESS',
                   help='identify the inputs on the Dask distributed cluster whose scheduler '
                   'is at ADDRESS (e.g. tcp://10.0.0.5:8786), one task per input; the '
                   'workers need this package and the files at the same paths')


def is_batch(args: argparse.Namespace) -> bool:
    """Return True if the command line asks for a batch (several DATA, --jobs, --scheduler)."""
    return len(args.data) > 1 or args.jobs is not None or args.scheduler is not None


def check(args: argparse.Namespace) -> None:
    """Refuse the options a batch cannot honour, before any input is read."""
    if args.jobs is not None and args.scheduler is not None:
        raise CliError('--jobs and --scheduler: give one (local processes or a Dask cluster)')
    if args.jobs is not None and args.jobs < 1:
        raise CliError('--jobs must be >= 1, got %d' % args.jobs)
    if args.scheduler is not None and not args.scheduler.strip():
        raise CliError('--scheduler: empty address')
    for dest, option in PER_RUN:
        if getattr(args, dest):
            raise CliError("%s writes one run's results: give one DATA (without --jobs and "
                           '--scheduler) to use it' % option)


def untrusted(record: dict) -> bool:
    """Return True if some estimate of a record is not trusted (or the record has none)."""
    trusted = record.get('trusted')
    return not trusted or not all(v is True for v in trusted.values())


def status(failed: int, weak: int) -> int:
    """Return the exit status of a batch: 2 if an input failed, 3 if some value is untrusted."""
    return FAILED if failed else UNTRUSTED if weak else ALL_TRUSTED


def outcomes(args: argparse.Namespace, sources: Sequence[str]):
    """Yield the outcome of each source, in order, from the executor the options name."""
    options = argparse.Namespace(**vars(args))
    options.data = None
    base = os.getcwd()
    items = [(source, base) for source in sources]
    fn = functools.partial(run_item, options)
    if args.scheduler is not None:
        return pool.cluster(fn, items, args.scheduler, failed, pool.largest_first(sources))
    if args.jobs is not None and args.jobs > 1:
        return pool.processes(fn, items, args.jobs, failed, pool.largest_first(sources))
    return pool.serial(fn, items, failed)


def _print(prog: str, args, record: dict, messages) -> None:
    source = record['source']
    for line in messages:
        text = line[len(prog) + 2:] if line.startswith(prog + ': ') else line
        print('%s: %s: %s' % (prog, source, text), file=sys.stderr)
    error = record.get('error')
    if error:
        print('%s: error: %s' % (prog, error if error.startswith(source) else '%s: %s'
                                 % (source, error)), file=sys.stderr)
    if args.json:
        print(json.dumps(record), flush=True)
        return
    print('== %s ==' % source)
    if 'estimates' in record:
        print(format_result(record))
    else:
        print('error: %s' % record['error'])
    print('', flush=True)


def run_batch(args: argparse.Namespace, prog: str) -> int:
    """Identify every DATA; print the records in input order; return the batch's status."""
    check(args)
    sources = list(args.data)
    start = time.monotonic()
    progress = Progress(prog, 'batch:', enabled=not args.quiet, unit='inputs')
    progress(0, len(sources))
    bad = weak = 0          # counts only: a batch of 10,000 inputs keeps no records
    for k, outcome in enumerate(outcomes(args, sources), 1):
        record = outcome.record
        _print(prog, args, record, outcome.messages)
        if record.get('error'):
            bad += 1
        elif untrusted(record):
            weak += 1
        progress(k, len(sources))
    if not args.quiet:
        print('%s: %d inputs in %.1f s: %d with every estimate trusted, %d with untrusted '
              'estimates, %d failed' % (prog, len(sources), time.monotonic() - start,
                                        len(sources) - bad - weak, weak, bad),
              file=sys.stderr)
    return status(bad, weak)
