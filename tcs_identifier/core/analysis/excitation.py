# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Excitation constancy, condition (8), for scalar signals and generalised inputs P.

(8) as printed asks alpha_min <= g^2(t) <= alpha_max for all t in [t0, t0 + T]; read
pointwise, every zero-mean input fails it (g^2 touches 0 at each zero crossing) and so
does every signal of the paper's examples.  It is read here, as the issue asks and as
excitation conditions usually are, on window averages:

    alpha_min <= (1/T) int_tau^{tau+T} s^2 dt <= alpha_max   for every window in the span,

with alpha_min, alpha_max the smallest and largest window average.  The condition holds
when alpha_max > 0 and alpha_min >= threshold * alpha_max (the model's
``excitation.threshold``): the signal never goes quiet for a window.  The pointwise
bounds of s^2 are reported beside them.

For a vector P (the regressor of an equation: Theorems 1, 4, 5's "P is extremely
nondegenerate"), s^2 becomes P P^T and the bounds are the extreme eigenvalues of the
window Gram matrices (1/T) int P P^T dt: alpha_min = min over windows of lambda_min
(this is pi_P of Theorems 4-5), alpha_max = max of lambda_max.  Relative to the
regressors' own scale (unit-diagonal Gram, as :mod:`tcs_identifier.core.identifiability`
scales it) the smallest eigenvalue ratio is what the identifier's flag tests, but over
the last window only; here every window of the span counts.  A scalar signal satisfying
(8) says only that it has power: a constant does; richness is the vector test.
"""

from typing import Dict, Optional

import numpy as np

from .windows import sliding_means, Span

IMPLEMENTS = ('EC condition (8), read on window averages: alpha_min <= (1/T) int s^2 dt <= '
              'alpha_max over every window of length T in the span; for a vector P the '
              'eigenvalues of (1/T) int P P^T dt')


def _num(x) -> Optional[float]:
    x = float(x)
    return x if np.isfinite(x) else None


def scalar_ec(t: np.ndarray, s: np.ndarray, window: float, threshold: float) -> dict:
    """EC (8) bounds of one signal over the given samples (see module docstring)."""
    _, means = sliding_means(t, s ** 2, window)
    a_min, a_max = float(means.min()), float(means.max())
    holds = bool(a_max > 0 and a_min >= threshold * a_max)
    spread = float(np.ptp(s)) if s.size else 0.0
    out = {'alpha_min': _num(a_min), 'alpha_max': _num(a_max),
           'pointwise_min': _num(np.min(s ** 2)), 'pointwise_max': _num(np.max(s ** 2)),
           'holds': holds,
           'constant': bool(spread <= 1e-12 * max(1.0, float(np.max(np.abs(s))))),
           'reason': None}
    if not a_max > 0:
        out['reason'] = 'the signal is zero over the span'
    elif not holds:
        out['reason'] = ('a window with (1/T) int s^2 = %.3g, below %.0e of the largest (%.3g)'
                         % (a_min, threshold, a_max))
    elif out['constant']:
        out['reason'] = ('constant: (8) holds (a power bound), but a constant excites one '
                         'direction only')
    return out


def vector_ec(t: np.ndarray, p: np.ndarray, window: float, threshold: float) -> dict:
    """EC (8) of a vector P (K, n): window Gram eigenvalue bounds, absolute and relative."""
    _, grams = sliding_means(t, p[:, :, None] * p[:, None, :], window)
    lam = np.linalg.eigvalsh(grams)
    d = np.sqrt(np.maximum(np.einsum('kii->ki', grams), 0.0))
    rel = np.zeros(grams.shape[0])
    for k in range(grams.shape[0]):
        if np.all(d[k] > 0):
            c = grams[k] / np.outer(d[k], d[k])
            ev = np.linalg.eigvalsh(c)
            rel[k] = ev[0] / ev[-1] if ev[-1] > 0 else 0.0
    worst = int(np.argmin(rel))
    holds = bool(rel[worst] >= threshold)
    # A Gram matrix is positive semidefinite: a negative eigenvalue is rounding (about -1e-15).
    return {'alpha_min': _num(max(lam[:, 0].min(), 0.0)), 'alpha_max': _num(lam[:, -1].max()),
            'min_relative_eigenvalue': _num(rel[worst]),
            'pointwise_max_norm2': _num(np.max(np.sum(p ** 2, axis=1))),
            'holds': holds,
            'reason': None if holds else (
                'a window where the unit-diagonal Gram matrix has relative eigenvalue %.2e '
                '< %.0e: P is not exciting in every direction' % (rel[worst], threshold))}


def excitation_constancy(t: np.ndarray, signals: Dict[str, tuple], vectors: Dict[str, np.ndarray],
                         span: Span, threshold: float) -> dict:
    """
    Build the ``excitation_constancy`` part: (8) per signal and per generalised input.

    ``signals`` maps a name to (role, samples over the whole record); ``vectors`` maps an
    equation name to its regressor samples (K, n).  Only samples in ``span`` are used.
    """
    sl = slice(span.lo, span.hi)
    tt = t[sl]
    out_s = {}
    for name, (role, s) in signals.items():
        entry = {'role': role}
        entry.update(scalar_ec(tt, np.asarray(s)[sl], span.window, threshold))
        out_s[name] = entry
    out_v = {name: vector_ec(tt, p[sl], span.window, threshold) for name, p in vectors.items()}
    return {'implements': IMPLEMENTS, 'window': span.as_dict(), 'threshold': threshold,
            'signals': out_s, 'generalised_inputs': out_v}
