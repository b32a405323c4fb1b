# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Measurement (not a test): the (41) relay bias under noise, and a regression that removes it.

Run from the repository after ``. scripts/env.sh``::

    python bench/bench_relay_windows.py              # 3 parameter sets, 2 inputs, 3 seeds
    python bench/bench_relay_windows.py --noise 0.05 --seeds 1

Model (41), x6' = th1 x6 + th2 p_x6 + th3 p_u with u = |x1| sign(x2) (eq 38), filtered
through 1/(s + chi) as the rls law does (docs/laws.md): y = x6 - chi p_z = theta^T psi.
Under measurement noise sign(x2) is wrong wherever |x2| is inside the noise band; on
the paper's parameters the relay chatters around x2 = 0 (12 % of the time within 2
noise standard deviations), so p_u carries an error that batch least squares cannot
average out (docs/laws.md, "What holds").  Two batch fits on the same samples:

- ``all``: least squares over every sample (what rls converges to);
- ``windows``: only samples in *clean windows*, maximal runs of samples with
  |x2| >= ``band`` times the noise level of x2 (:func:`..noisecheck.noise_levels`).
  Inside a window sign(x2) is right, so the error that p_u and psi carry in from
  before the window is a free response of the filter cascade: the residual gains
  c1 e^{-mu6 tau} + c2 e^{-chi tau} (tau: time since the window's start), two nuisance
  parameters per window, which are projected out window by window.  Noise-free, the
  band is 0 and the one window is the whole record.

With ``--identify`` it runs instead the real path on the same cases: ``tcs-simulate``
writes a CSV (``--noise-relative``, ``--seed``), and ``tcs-identify CSV --model corrector
--law rls --json`` identifies it (the rls law with its relay windows, docs/laws.md).
Printed per case: the worst relative error [%] of the eight physical parameters, the
parameter, and how many parameters more than 1 % and 5 % off were reported settled or
trusted (both should be 0)::

    python bench/bench_relay_windows.py --identify --duration 300

The filters are the first-order-hold steps of :mod:`tcs_identifier.core.filters`, but
without the identifier's splitting at zero crossings, so the noise-free ``all`` figures
are somewhat worse than the identifier's.  Printed: the relative error [%] of alpha01,
alpha02, beta0 for each fit, and the share of samples the windows keep.
"""

import argparse
import contextlib
import io
import json
import os
import tempfile
from typing import Dict, List, Optional, Tuple

import numpy as np

from tcs_identifier.cli import identify
from tcs_identifier.cli import simulate as simulate_cli
from tcs_identifier.core.filters import foh_filter
from tcs_identifier.core.noisecheck import noise_levels
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs, multisine

RATE = 100.0
MU6 = 3.0   # filter pole of (41), config/models/corrector.yaml
CHI = 2.0   # chi of (41)
SETS: Dict[str, Optional[Dict[str, float]]] = {
    'paper': None,
    'other': {'alpha1': 2.0, 'beta1': 1.5, 'alpha2': 1.5, 'mu2': 4.0, 'beta2': 3.0,
              'alpha01': 2.0, 'alpha02': 3.0, 'beta0': 2.0},
    'third': {'alpha1': 0.7, 'beta1': 2.5, 'alpha2': 3.0, 'mu2': 2.0, 'beta2': 1.2,
              'alpha01': 4.0, 'alpha02': 6.0, 'beta0': 3.0},
}
INPUTS = {
    'rich': inputs('corrector', 'rich'),
    'ms2': {'g': multisine((1.0, 0.2), (0.8, 0.7), (0.5, 1.9))},
}


def regression(x1: np.ndarray, x2: np.ndarray, x6: np.ndarray,
               h: float) -> Tuple[np.ndarray, np.ndarray]:
    """Return (psi (N, 3), y (N,)) of the filtered (41) regression."""
    u = np.abs(x1) * np.sign(x2)
    phi = (x6, foh_filter(x6, MU6, h, 0.0), foh_filter(u, MU6, h, 0.0))
    psi = np.column_stack([foh_filter(p, CHI, h, 0.0) for p in phi])
    return psi, x6 - CHI * foh_filter(x6, CHI, h, x6[0] / CHI)


def physical(th: np.ndarray) -> np.ndarray:
    """Return (alpha01, alpha02, beta0) from (th1, th2, th3) (config/models/corrector.yaml)."""
    a01 = MU6 - th[0]
    return np.array([a01, a01 * MU6 - MU6 * MU6 - th[1], th[2]])


def fit_all(psi: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Return the least-squares theta over every sample."""
    return np.linalg.lstsq(psi, y, rcond=None)[0]


def fit_windows(psi: np.ndarray, y: np.ndarray, clean: np.ndarray,
                h: float) -> Tuple[np.ndarray, float]:
    """Return (theta, share kept): least squares over clean windows, nuisance projected out."""
    edges = np.flatnonzero(np.diff(np.r_[0, clean.astype(int), 0])).reshape(-1, 2)
    a = np.zeros((3, 3))
    b = np.zeros(3)
    kept = 0
    for s, e in edges:
        if e - s < 4:
            continue
        tau = np.arange(e - s) * h
        q, _ = np.linalg.qr(np.column_stack([np.exp(-MU6 * tau), np.exp(-CHI * tau)]))
        xs = psi[s:e] - q @ (q.T @ psi[s:e])
        ys = y[s:e] - q @ (q.T @ y[s:e])
        a += xs.T @ xs
        b += xs.T @ ys
        kept += e - s
    return np.linalg.solve(a, b), kept / y.shape[0]


def case(pset: str, inp: str, noise: float, seed: int, band: float,
         duration: float) -> List[str]:
    """Return one printed row per fit of one simulated record."""
    plant = make_plant('corrector', SETS[pset], INPUTS[inp])
    t, v = simulate(plant, duration, RATE)
    rms = np.sqrt(np.mean(v * v, axis=0))
    v = v + np.random.default_rng(seed).standard_normal(v.shape) * rms * noise
    c = dict(zip(plant.signal_names, v.T))
    truth = np.array([plant.parameters[k] for k in ('alpha01', 'alpha02', 'beta0')])
    h = 1.0 / RATE
    psi, y = regression(c['x1'], c['x2'], c['x6'], h)
    level = noise_levels(v)[plant.signal_names.index('x2')]
    th_w, kept = fit_windows(psi, y, np.abs(c['x2']) >= band * level, h)
    head = '%-6s %-5s %4.0f %% %4d' % (pset, inp, 100 * noise, seed)
    rows = []
    for name, th, share in (('all', fit_all(psi, y), 1.0), ('windows', th_w, kept)):
        err = 100.0 * (physical(th) / truth - 1.0)
        rows.append('%s  %-8s %8.3f %8.3f %8.3f  %5.2f' % ((head, name) + tuple(err) + (share,)))
    return rows


def identify_case(pset: str, inp: str, noise: float, seed: int, duration: float,
                  folder: str) -> str:
    """Return one printed row: ``tcs-simulate`` then ``tcs-identify --law rls --json``."""
    path = os.path.join(folder, 'run.csv')
    argv = ['corrector', '--duration', str(duration), '--quiet', '-o', path, '--seed',
            str(seed), '--noise-relative', str(noise)]
    for name, spec in INPUTS[inp].items():
        argv += ['--input', '%s=%s' % (name, json.dumps(spec))]
    for name, value in (SETS[pset] or {}).items():
        argv += ['--param', '%s=%r' % (name, value)]
    if os.path.exists(path):
        os.remove(path)
    assert simulate_cli.run(argv) == 0
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert identify.main([path, '--model', 'corrector', '--law', 'rls', '--json',
                              '--quiet']) == 0
    res = json.loads(out.getvalue())
    err = {k: 100.0 * v for k, v in res['relative_errors'].items()}
    worst = max(err, key=lambda k: abs(err[k]))
    bad = []
    for limit in (1.0, 5.0):
        off = [k for k, e in err.items() if abs(e) > limit]
        bad.append(sum(bool(res['settled'][k]) for k in off))
        bad.append(sum(bool(res['trusted'][k]) for k in off))
    return '%-6s %-5s %4.0f %% %4d  %7.3f %-8s %3d %3d %3d %3d' % (
        (pset, inp, 100 * noise, seed, abs(err[worst]), worst) + tuple(bad))


def main() -> None:
    """Print the table (module docstring)."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--noise', type=float, action='append', metavar='FRACTION',
                   help='relative noise level (repeatable; default 0, 0.01, 0.05)')
    p.add_argument('--seeds', type=int, default=3, help='noise seeds 1..N (default 3)')
    p.add_argument('--band', type=float, default=3.0,
                   help='clean window: |x2| >= band x noise level of x2 (default 3)')
    p.add_argument('--duration', type=float, default=1000.0, help='seconds (default 1000)')
    p.add_argument('--identify', action='store_true',
                   help='run tcs-simulate and tcs-identify --law rls instead of the batch fits')
    a = p.parse_args()
    if a.identify:
        print('set    input noise seed  worst[%] of      settled/trusted >1 %  >5 %')
        with tempfile.TemporaryDirectory() as folder:
            for noise in a.noise or [0.0, 0.01, 0.05]:
                for pset in SETS:
                    for inp in INPUTS:
                        for seed in range(1, (a.seeds if noise > 0 else 1) + 1):
                            print(identify_case(pset, inp, noise, seed, a.duration, folder),
                                  flush=True)
        return
    print('set    input noise seed  fit       alpha01  alpha02    beta0   kept')
    for noise in a.noise or [0.0, 0.01, 0.05]:
        for pset in SETS:
            for inp in INPUTS:
                for seed in range(1, (a.seeds if noise > 0 else 1) + 1):
                    print('\n'.join(case(pset, inp, noise, seed, a.band, a.duration)),
                          flush=True)


if __name__ == '__main__':
    main()
