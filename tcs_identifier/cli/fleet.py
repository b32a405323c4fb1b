# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
``tcs-report --fleet RUNS.jsonl --out DIR``: the fleet summary of a batch (docs/fleet.md).

Reads the JSON Lines of ``tcs-identify DATA... --json`` (a file, or ``-`` for standard
input) and writes into DIR ``index.html``, ``fleet.csv`` and one figure per model
(:mod:`tcs_identifier.fleet.page`): per source the physical parameters, their standard
deviations and trust, outliers across the fleet (:mod:`tcs_identifier.fleet.summary`).
The options of a single run's report do not apply and are refused.
"""

from __future__ import annotations

import argparse
import sys
import time

from .common import CliError
from ..data.atomic import atomic_files

#: tcs-report's options that a fleet summary uses; any other one given is refused.
USED = {'fleet', 'out', 'format', 'quiet', 'help'}


def add_fleet_arguments(p: argparse.ArgumentParser) -> None:
    """Add ``--fleet`` (tcs-report)."""
    p.add_argument('--fleet', metavar='RUNS.jsonl',
                   help='instead of DATA: write the fleet summary of the JSON Lines of '
                   "tcs-identify DATA... --json ('-': standard input): each source's "
                   'physical parameters, standard deviations, trust and outliers, as '
                   'index.html, fleet.csv and figures (docs/fleet.md)')


def check(args: argparse.Namespace, parser: argparse.ArgumentParser) -> None:
    """Refuse DATA and the options of a single run's report given with ``--fleet``."""
    if args.data is not None:
        raise CliError('--fleet: give the JSON Lines file, not DATA (%s)' % args.data)
    for action in parser._actions:
        if action.dest in USED or not action.option_strings:
            continue
        if getattr(args, action.dest, action.default) != action.default:
            raise CliError('--fleet: %s does not apply to a fleet summary (it is an option '
                           "of tcs-identify's runs)" % action.option_strings[-1])


def _read(path: str):
    from ..fleet.summary import read_records
    if path == '-':
        return read_records(sys.stdin, '<stdin>')
    try:
        with open(path, encoding='utf-8') as f:
            return read_records(f, path)
    except UnicodeDecodeError as exc:
        raise CliError('--fleet: %s: not UTF-8 text (%s)' % (path, exc.reason)) from None
    except OSError as exc:
        raise CliError('--fleet: %s: %s' % (path, exc.strerror or exc)) from None


def run_fleet(args: argparse.Namespace, parser: argparse.ArgumentParser, prog: str) -> int:
    """Read the records, summarise the fleet, write the page, the CSV and the figures."""
    from .report import check_out
    from ..fleet.page import csv_text, draw, figure_name, page
    from ..fleet.summary import summarize_fleet
    start = time.monotonic()
    check(args, parser)
    inputs = [] if args.fleet == '-' else [args.fleet]
    out = check_out(args.out, inputs)
    fleet = summarize_fleet(_read(args.fleet))
    try:
        with atomic_files(out, inputs) as tmp:
            images = []
            for g in fleet.groups:
                images.append(figure_name(g, args.format))
                draw(g, str(tmp / images[-1]), args.format)
            (tmp / 'fleet.csv').write_text(csv_text(fleet), encoding='utf-8')
            (tmp / 'index.html').write_text(page(fleet, images, args.fleet), encoding='utf-8')
    except OSError as exc:
        raise CliError('--out: %s: cannot write: %s' % (out, exc.strerror or exc)) from None
    if not args.quiet:
        print('%s: wrote %s (%d records, %d models, %d outliers, %d without a result, %.1f s)'
              % (prog, out / 'index.html', fleet.records, len(fleet.groups),
                 sum(len(g.outliers()) for g in fleet.groups), len(fleet.failed),
                 time.monotonic() - start), file=sys.stderr)
    print(out / 'index.html')
    return 0
