# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Measurement (not a test): Fig. 8's correlation r(x1, x2) of the corrector against mu2.

Run from the repository after ``. scripts/env.sh``::

    python bench/bench_density_mu2.py [--rate 100]

The paper gives no mu2 for (38); the package chose mu2 = 2.7, which reproduces the paper's
r = 0.94.  Printed: r of the report's density figure (x1, x2 after the first excitation
window, 50 s) for the paper's input g = sin(0.05 pi t), 1000 s, at each mu2 of
:data:`tcs_identifier.report.compose.MU2_SENSITIVITY` and the value quoted there.
"""

import argparse

import numpy as np

from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.report.compose import MU2_SENSITIVITY


def correlation(mu2: float, rate: float, duration: float = 1000.0,
                skip: float = 50.0) -> float:
    """Return r(x1, x2) of the corrector with ``mu2`` on the paper's input (after ``skip``)."""
    plant = make_plant('corrector', {'mu2': mu2})
    t, v = simulate(plant, duration, rate)
    s = dict(zip(plant.signal_names, v.T))
    keep = t >= t[0] + skip
    return float(np.corrcoef(s['x1'][keep], s['x2'][keep])[0, 1])


def main() -> None:
    """Print r per mu2 beside the figures the caption quotes."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    p.add_argument('--rate', type=float, default=100.0, help='sample rate [Hz] (100)')
    args = p.parse_args()
    print('%6s %10s %10s' % ('mu2', 'r measured', 'r quoted'))
    for mu2, quoted in MU2_SENSITIVITY:
        print('%6.2f %10.3f %10.3f' % (mu2, correlation(mu2, args.rate), quoted))


if __name__ == '__main__':
    main()
