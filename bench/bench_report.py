# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Time tcs-report on a 100k-sample bag: reading and identifying, then each figure.

Prints wall and CPU seconds per phase and per figure, and the load average (the machine is
shared: compare CPU seconds).  Usage: ``python bench/bench_report.py [BAG] [--model M]``.
"""

import argparse
import os
from pathlib import Path
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]


class Clock:
    """Wall and CPU seconds since the last lap."""

    def __init__(self):
        self.rows = []
        self.wall, self.cpu = time.monotonic(), time.process_time()

    def lap(self, name):
        wall, cpu = time.monotonic(), time.process_time()
        self.rows.append((name, wall - self.wall, cpu - self.cpu))
        self.wall, self.cpu = wall, cpu


def main() -> int:
    """Run the benchmark and print its table."""
    p = argparse.ArgumentParser(description='Time tcs-report on a bag.')
    p.add_argument('bag', nargs='?', default=str(ROOT / 'bags' / 'corrector_rich'))
    p.add_argument('--model', default='corrector')
    args = p.parse_args()
    start = Clock()
    clock = Clock()
    from tcs_identifier.cli.report import build_parser, write_report
    from tcs_identifier.report.collect import collect
    clock.lap('import')
    out = tempfile.mkdtemp(prefix='bench_report_')
    data = collect(build_parser().parse_args([args.bag, '--model', args.model, '--out', out,
                                              '--quiet']))
    clock.lap('read, identify, analyse (%d samples)' % data.history.t.shape[0])
    write_report(data, Path(out), on_figure=lambda e: clock.lap('  figure ' + e.key))
    clock.lap('  summary.json, index.html')
    start.lap('total')
    print('%-40s %8s %8s' % ('phase', 'wall s', 'CPU s'))
    for name, wall, cpu in clock.rows + start.rows:
        print('%-40s %8.2f %8.2f' % (name, wall, cpu))
    print('load average %.2f %.2f %.2f on %d cores' % (os.getloadavg() + (os.cpu_count(),)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
