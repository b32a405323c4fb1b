# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
tcs-report: the paper's figures and the result tables of a run, as files and ``index.html``.

``tcs-report DATA --model NAME_OR_PATH --out DIR [--law NAME] [--format png|svg]`` reads
DATA as ``tcs-identify`` does (a CSV or a bag of samples: identified here, with the same
options and the same numbers as ``tcs-identify --json``), or takes a recorded result
history (a ``tcs-identify --out-bag`` result bag or an ``--out-csv`` file) as it is, and
writes into DIR one image per figure, ``summary.json`` (the ``--json`` object) and
``index.html`` (docs/report.md).  ``tcs-report --fleet RUNS.jsonl --out DIR`` writes the
fleet summary of a batch instead (:mod:`.fleet`, docs/fleet.md).  Bad input: one line
``tcs-report: error: ...`` and exit status 2.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys
import time

from .common import CliError, fail, run_main
from .fleet import add_fleet_arguments, run_fleet
from .identify import add_source_arguments, INPUT_ERRORS
from ..data.atomic import atomic_files, check_outputs

PROG = 'tcs-report'
ABOUT = ("Write the paper's figures and the result tables of an identification run (samples, "
         'a result bag or an --out-csv history) to a folder with an index.html.')


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser (the data options are tcs-identify's)."""
    p = argparse.ArgumentParser(prog=PROG, description=ABOUT)
    add_source_arguments(p, '?')
    add_fleet_arguments(p)
    p.add_argument('--out', '-o', required=True, metavar='DIR',
                   help='folder for the figures, summary.json and index.html (created; '
                   'files of an earlier report there are replaced)')
    p.add_argument('--format', choices=('png', 'svg'), default='png',
                   help='image format of the figures (default png)')
    return p


def check_out(path: str, inputs=()) -> Path:
    """
    Refuse an output folder that cannot be created or written, before any work is done.

    Also refused: a folder that is an input or lies inside an input bag (``inputs``,
    :func:`~tcs_identifier.data.atomic.check_outputs`).  Nothing is created yet (a bad
    input then leaves no empty folder behind): :func:`write_report` writes the report
    aside and moves it in once it is complete.
    """
    out = Path(path)
    if out.exists() and not out.is_dir():
        raise CliError('--out: %s exists and is not a folder' % path)
    check_outputs({'--out': out}, inputs)
    parent = out
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir() or not os.access(parent, os.W_OK | os.X_OK):
        raise CliError('--out: %s: cannot write in %s' % (path, parent))
    return out


def write_report(data, out: Path, fmt: str = 'png', on_figure=None, inputs=()) -> Path:
    """
    Write the figures, ``summary.json`` and ``index.html`` of ``data``; return the page.

    Everything is written to a temporary folder beside ``out`` and moved in when complete
    (:func:`~tcs_identifier.data.atomic.atomic_files`): a failing report leaves an earlier
    one in ``out`` as it was; a file of the report that is one of ``inputs`` is refused.
    """
    from ..report.compose import write_figures
    from ..report.page import page
    try:
        with atomic_files(out, inputs) as tmp:
            entries = write_figures(data, str(tmp), fmt, on_figure)
            (tmp / 'summary.json').write_text(json.dumps(data.summary, indent=2) + '\n',
                                              encoding='utf-8')
            if data.analysis is not None:
                (tmp / 'analysis.json').write_text(json.dumps(data.analysis.result, indent=2)
                                                   + '\n', encoding='utf-8')
            (tmp / 'index.html').write_text(page(data.summary, entries, data.source, data.kind,
                                                 data.stopped, data.warnings, data.analysis),
                                            encoding='utf-8')
    except OSError as exc:
        raise CliError('--out: %s: cannot write: %s' % (out, exc.strerror or exc)) from None
    return out / 'index.html'


def inputs_of(args) -> list:
    """Return the files the command reads (the data, a model file): never an output."""
    return [args.data] + [x for x in (getattr(args, 'model', None),
                                      getattr(args, 'initial', None),
                                      getattr(args, 'sources', None))
                          if x and Path(x).exists()]


def run(args) -> int:
    """Collect the run, draw it, write the page."""
    from ..report.collect import collect
    if args.fleet is not None:
        return run_fleet(args, build_parser(), PROG)
    if args.data is None:
        raise CliError('give DATA (the run to report) or --fleet RUNS.jsonl')
    start = time.monotonic()
    out = check_out(args.out, inputs_of(args))
    data = collect(args)
    index = write_report(data, out, args.format, inputs=inputs_of(args))
    for warning in data.warnings:
        print('%s: warning: %s' % (PROG, warning), file=sys.stderr)
    if not args.quiet:
        print('%s: wrote %s (%d samples, %.1f s)'
              % (PROG, index, data.summary['samples'], time.monotonic() - start),
              file=sys.stderr)
    print(json.dumps(data.summary, indent=2) if args.json else os.fspath(index))
    if not data.stopped:
        return 0
    return fail(PROG, '%s; the report covers the %d samples before it'
                % (data.stopped, data.summary['samples']))


def main(argv=None) -> int:
    """Entry point of ``tcs-report``."""
    return run_main(PROG, run, build_parser().parse_args(argv), INPUT_ERRORS)


if __name__ == '__main__':
    sys.exit(main())
