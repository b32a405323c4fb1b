# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Benchmark of the adaptation laws (not a test): accuracy, speed of convergence and cost.

Run from the repository after ``. scripts/env.sh``::

    python bench/bench_laws.py                     # both examples, 0 / 1 / 5 % noise
    python bench/bench_laws.py --system tracking --coverage-seeds 8

For each example (tracking 300 s, corrector 1000 s, rich input, 100 Hz, the plant's
default parameters or ``--param NAME=VALUE``) and each noise level (Gaussian, standard
deviation relative to each signal's RMS, as ``tcs-simulate --noise-relative``), the data
are simulated once and every law runs on those same samples:

- ``gradient``, ``normalized-gradient``, ``rls`` with the model file's gains and the
  laws' defaults (the robust defaults: switching sigma, projection onto bounds);
- ``rls no bias comp.``: rls with ``bias_compensation: false`` (docs/laws.md);
- ``rls plain``: rls with every robust modification off (the bias compensation kept);
- ``batch LS``: one least-squares fit of the same filtered regression over the whole
  record (y_o = z_o - chi_o p_z,o on psi_o = phi_o / (s + chi_o), filters stepped with the
  first-order hold, trapezoidal sums): the accuracy limit of plain least squares (noise
  biases it as it biases ``rls no bias comp.``).

Printed per example: one table with the final relative error of each physical
parameter [%], the time after which every parameter stays within 1 % ('never' if the
final error is not), and the cost per sample in us -- ``step``: ``Identifier.step`` once
per sample as identifier_node calls it, ``batch``: ``Identifier.run`` over the record as
tcs-identify calls it (for batch LS the fit alone).  Plus padasip's ``FilterRLS`` cost per
sample on a regression of the model's size, the external reference.  With
``--coverage-seeds N`` the rls standard deviations are checked on N noise seeds: the
share of (parameter, seed) pairs whose error is within 1 and 2 standard deviations.
"""

import argparse
from pathlib import Path
import sys
import time

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_core import padasip_cost  # noqa: E402, I100
from tcs_identifier.core.filters import foh_filter  # noqa: E402
from tcs_identifier.core.identifier import Identifier  # noqa: E402
from tcs_identifier.core.plants import make_plant, simulate  # noqa: E402
from tcs_identifier.core.presets import inputs  # noqa: E402

DURATION = {'tracking': 300.0, 'corrector': 1000.0}
RUNS = (('gradient', {'type': 'gradient'}),
        ('normalized-gradient', {'type': 'normalized-gradient'}),
        ('rls', {'type': 'rls'}),
        ('rls no bias comp.', {'type': 'rls', 'bias_compensation': False}),
        ('rls plain', {'type': 'rls', 'sigma_mode': 'off', 'projection': False}))
STEP_SAMPLES = 3000


def data(system, parameters, relative, seed, rate=100.0):
    """Return (plant, t, values) of the system on its rich input with relative noise."""
    plant = make_plant(system, parameters, inputs(system, 'rich'))
    t, v = simulate(plant, DURATION[system], rate, seed=seed, noise_relative=relative)
    return plant, t, v


def time_to(err, t, limit=0.01):
    """Return the time after which err stays below limit, or None if it ends above."""
    above = np.nonzero(~(err < limit))[0]
    if not above.size:
        return float(t[0])
    if above[-1] + 1 >= t.size:
        return None
    return float(t[above[-1] + 1])


def run_law(system, options, t, vals, truth):
    """Return (final relative errors, time to 1 %, step us, batch us, ident)."""
    ident = Identifier(system, options)
    ident.run(t[:50], vals[:50], record=False)         # compile / load the kernel
    ident.reset()
    start = time.process_time()
    hist = ident.run(t, vals)
    batch = 1e6 * (time.process_time() - start) / t.size
    live = Identifier(system, options)
    rows = vals[:STEP_SAMPLES].tolist()
    start = time.process_time()
    for k in range(len(rows)):
        live.step(t[k], rows[k])
    step = 1e6 * (time.process_time() - start) / len(rows)
    phys = ident.physical(hist.theta)
    rel = (phys - truth) / truth
    return rel[-1], time_to(np.max(np.abs(rel), axis=1), t), step, batch, ident


def regression(system, t, vals):
    """Return the regressors phi (N, m, n) and outputs z (N, m) at the samples."""
    ident = Identifier(system)
    n, m = len(ident.parameter_names), len(ident.output_names)
    phi = np.empty((t.size, m, n))
    z = np.empty((t.size, m))
    for k, row in enumerate(vals.tolist()):
        ident.step(t[k], row)
        phi[k] = ident.regressors
        z[k] = ident.outputs
    return ident, phi, z


def batch_ls(ident, t, phi, z):
    """Return (theta, us per sample) of the batch fit of the filtered regression."""
    h = float(t[1] - t[0])
    start = time.process_time()
    n = phi.shape[2]
    big_r = np.zeros((n, n))
    small_r = np.zeros(n)
    w = np.full(t.size, h)
    w[0] = w[-1] = 0.5 * h
    for o, chi in enumerate(ident.chi):
        pz = foh_filter(z[:, o], chi, h, z[0, o] / chi)
        y = z[:, o] - chi * pz
        psi = np.column_stack([foh_filter(phi[:, o, i], chi, h, 0.0) for i in range(n)])
        big_r += (psi * w[:, None]).T @ psi
        small_r += (psi * w[:, None]).T @ y
    used = np.diag(big_r) > 0
    theta = np.zeros(n)
    theta[used] = np.linalg.solve(big_r[np.ix_(used, used)], small_r[used])
    return theta, 1e6 * (time.process_time() - start) / t.size


def table(system, levels, parameters, seed):
    """Print the table of one example."""
    lines = []
    for relative in levels:
        plant, t, v = data(system, parameters, relative, seed)
        probe = Identifier(system)
        vals = v[:, [plant.signal_names.index(s) for s in probe.signal_names]]
        names = probe.physical_names
        truth = np.array([plant.parameters[k] for k in names])
        if not lines:
            lines.append('%-8s %-20s ' % ('noise', 'law') + ''.join('%9s' % k for k in names)
                         + '%10s %9s %9s' % ('t<1% [s]', 'step us', 'batch us'))
        for label, options in RUNS:
            rel, t1, step, batch, _ = run_law(system, options, t, vals, truth)
            lines.append('%-8s %-20s ' % ('%g %%' % (100 * relative), label)
                         + ''.join('%9.3f' % (100 * e) for e in rel)
                         + '%10s %9.1f %9.2f' % ('never' if t1 is None else '%.1f' % t1,
                                                 step, batch))
        ident, phi, z = regression(system, t, vals)
        theta, cost = batch_ls(ident, t, phi, z)
        rel = ident.physical(theta) / truth - 1
        lines.append('%-8s %-20s ' % ('%g %%' % (100 * relative), 'batch LS')
                     + ''.join('%9.3f' % (100 * e) for e in rel)
                     + '%10s %9s %9.2f' % ('-', '-', cost))
        print('.', end='', file=sys.stderr, flush=True)
    n = len(Identifier(system).parameter_names)
    print(file=sys.stderr)
    print('%s, %g s, rich input, 100 Hz, parameters %s; final relative error [%%]'
          % (system, DURATION[system], parameters or 'default'))
    print('\n'.join(lines))
    cost = padasip_cost(n=n)
    print('padasip FilterRLS(n=%d) predict+adapt: %s us/sample' % (
        n, 'not installed' if cost is None else '%.1f' % cost))
    print()


def coverage(system, levels, parameters, seeds):
    """Print the share of rls errors within 1 and 2 standard deviations over seeds."""
    for relative in levels:
        if not relative:
            continue
        z = []
        for seed in range(seeds):
            plant, t, v = data(system, parameters, relative, 100 + seed)
            ident = Identifier(system, {'type': 'rls'})
            vals = v[:, [plant.signal_names.index(s) for s in ident.signal_names]]
            ident.run(t, vals, record=False)
            truth = np.array([plant.parameters[k] for k in ident.physical_names])
            _, std = ident.standard_deviations()
            z.append((ident.physical() - truth) / std)
        z = np.abs(np.array(z))
        print('%s %g %% noise, rls over %d seeds: |error| < 1 std %.0f %%, < 2 std %.0f %% '
              '(Gaussian: 68 %%, 95 %%); per parameter < 2 std: %s'
              % (system, 100 * relative, seeds, 100 * np.mean(z < 1), 100 * np.mean(z < 2),
                 ', '.join('%s %.0f%%' % (k, 100 * f) for k, f in
                           zip(ident.physical_names, np.mean(z < 2, axis=0)))))


def main(argv=None) -> int:
    """Entry point."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--system', choices=sorted(DURATION), action='append',
                   help='example (repeatable; default both)')
    p.add_argument('--noise', type=float, action='append', metavar='FRACTION',
                   help='relative noise levels (repeatable; default 0, 0.01, 0.05)')
    p.add_argument('--param', action='append', default=[], metavar='NAME=VALUE',
                   help='true parameter of the plant (repeatable)')
    p.add_argument('--seed', type=int, default=1, help='noise seed (default 1)')
    p.add_argument('--coverage-seeds', type=int, default=0, metavar='N',
                   help='also check the rls standard deviations on N noise seeds')
    args = p.parse_args(argv)
    levels = args.noise or [0.0, 0.01, 0.05]
    params = {k: float(v) for k, v in (a.split('=', 1) for a in args.param)} or None
    for system in args.system or sorted(DURATION, reverse=True):
        table(system, levels, params, args.seed)
        if args.coverage_seeds:
            coverage(system, levels, params, args.coverage_seeds)
    return 0


if __name__ == '__main__':
    sys.exit(main())
