# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Measurement (not a test): the filters' start-up transient of rls, and the hold against it.

Run from the repository after ``. scripts/env.sh``::

    python bench/bench_startup.py

Noise-free data, 200 s at 100 Hz, from the project's simulator: tracking with the rich
input and with binary PRBS inputs (bits of 1 s), the corrector with the rich input.  Each
is identified by rls from t = 0 and from t = 30 s (a recording that starts while the plant
moves), holding for 0, 3, 5, 8 and 12 time constants of the slowest filter
(``transient_skip``; 8 is the default).  Printed: the worst relative error [%] of the
physical parameters at the end (docs/laws.md, "Start-up transient").
"""

import numpy as np

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs

PRBS = {'g': {'type': 'prbs', 'amplitude': 1.0, 'bit_period': 1.0, 'seed': 3},
        'g1': {'type': 'prbs', 'amplitude': 0.7, 'bit_period': 1.0, 'seed': 5}}
CASES = (('tracking', 'rich', inputs('tracking', 'rich')), ('tracking', 'prbs', PRBS),
         ('corrector', 'rich', inputs('corrector', 'rich')))
CONSTANTS = (0.0, 3.0, 5.0, 8.0, 12.0)
STARTS = (0.0, 30.0)


def main() -> int:
    """Print the table."""
    print('%-10s %-6s %8s' % ('system', 'input', 'from [s]')
          + ''.join('%10s' % ('skip %g' % c) for c in CONSTANTS))
    for system, label, spec in CASES:
        plant = make_plant(system, None, spec)
        t, v = simulate(plant, 200.0, 100.0)
        probe = Identifier(system)
        v = v[:, [plant.signal_names.index(s) for s in probe.signal_names]]
        truth = np.array([plant.parameters[k] for k in probe.physical_names])
        for start in STARTS:
            k = int(round(start * 100.0))
            row = []
            for c in CONSTANTS:
                ident = Identifier(system, {'type': 'rls', 'transient_skip': c})
                ident.run(t[k:], v[k:], record=False)
                row.append(100.0 * np.max(np.abs(ident.physical() / truth - 1.0)))
            print('%-10s %-6s %8g' % (system, label, start) + ''.join('%10.3f' % e for e in row))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
