# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Measurement (not a test): compile time and memory of a model's kernel against its size.

Run from the repository after ``. scripts/env.sh``::

    python bench/bench_model_size.py [TERMS ...]      # default: 10 50 100 200 400

For each size, a model of the tracking signals with that many regressor terms (products
of two signals, spread over two equations) is written to a temporary folder and built by
``Identifier`` in a fresh process with an empty kernel cache (``TCS_KERNEL_CACHE``), so
the figure is the first run's numba compilation.  Printed: terms, seconds to build, peak
resident memory [MB].  The limit ``MODEL_TERMS_MAX`` (core/limits.py, docs/models.md)
comes from these figures; a model above it is refused before anything is compiled.
"""

import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

SIGNALS = ('g', 'g1', 'x', 'x1', 'y', 'y1')
BUILD = ('import resource, sys, time\n'
         't = time.monotonic()\n'
         'from tcs_identifier.core.identifier import Identifier\n'
         'Identifier(sys.argv[1])\n'
         'print(time.monotonic() - t, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)\n')


def model_text(terms: int) -> str:
    """Return a model file with ``terms`` regressor terms over two equations."""
    lines = ['name: size%d' % terms, 'system: tracking', 'signals: [%s]' % ', '.join(SIGNALS),
             'law: {type: gradient, gamma: 1.0, gain_scaling: power, power_window: 20.0}',
             'excitation: {window: 50.0, threshold: 1.0e-4}', 'equations:']
    k = 0
    for e, output in enumerate(('x', 'y')):
        lines += ["  - name: 'e%d'" % e, '    output: %s' % output, '    chi: 1.5',
                  '    regressors:']
        for _ in range(terms // 2 if e == 0 else terms - terms // 2):
            a, b = SIGNALS[k % 6], SIGNALS[(k // 6) % 6]
            lines.append('      th%d: %s * %s * %g' % (k, a, b, 1 + k * 0.001))
            k += 1
    return '\n'.join(lines) + '\n'


def main(argv) -> int:
    """Print the table."""
    sizes = [int(a) for a in argv] or [10, 50, 100, 200, 400]
    print('%8s %10s %10s' % ('terms', 'build [s]', 'peak [MB]'))
    with tempfile.TemporaryDirectory() as tmp:
        for n in sizes:
            path = Path(tmp) / ('size%d.yaml' % n)
            path.write_text(model_text(n))
            env = dict(os.environ, TCS_KERNEL_CACHE=str(Path(tmp) / ('cache%d' % n)))
            start = time.monotonic()
            out = subprocess.run([sys.executable, '-c', BUILD, str(path)], env=env,
                                 capture_output=True, text=True)
            if out.returncode:
                print('%8d refused or failed in %.2f s: %s' % (
                    n, time.monotonic() - start, out.stderr.strip().splitlines()[-1]))
                continue
            took, rss_kb = out.stdout.split()
            print('%8d %10.1f %10.0f' % (n, float(took), float(rss_kb) / 1024))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
