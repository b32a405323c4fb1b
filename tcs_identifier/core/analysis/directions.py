# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Excited and unexcited directions of each equation's parameters (the Gram matrix of P).

For an equation z' = theta^T P (13)-(17), the law (21) moves the estimates only along the
directions P excites: the Gram matrix G = (1/(t1 - t0)) int P P^T dt over the span.  G is
scaled to unit diagonal (C = D^-1 G D^-1, D = diag(sqrt(G_ii))) so regressors of any size
compare, as :func:`tcs_identifier.core.identifiability.assess` does; an eigenvalue of C
below ``threshold`` times the largest spans an unexcited direction v (unit length, sign:
largest weight positive).  Its weights (``parameters``) are on the scaled parameters
D theta (each parameter times its regressor's RMS, so weights compare across
regressors of any size); ``parameters_raw`` gives the same direction in parameter units,
w = D^-1 v normalised.  Moving thetahat along w changes the prediction by (almost)
nothing, so the parameters with weight in v cannot be told apart; only the combinations
orthogonal to the unexcited directions are identified.  The physical parameters computed
from a parameter with weight above :data:`WEIGHT_SHOWN` are named as affected.
"""

from typing import Dict, List, Sequence

import numpy as np

from .windows import mean_over, sliding_means, Span

IMPLEMENTS = ('Gram matrix (1/T) int P P^T dt of each equation over the span (the EC of P in '
              '(8), Theorems 4-5); unexcited = relative eigenvalue of the unit-diagonal Gram '
              'below the threshold')
WEIGHT_SHOWN = 0.05
TIMELINE_POINTS = 100


def _num(x):
    x = float(x)
    return x if np.isfinite(x) else None


def gram_directions(gram: np.ndarray, names: Sequence[str], threshold: float) -> dict:
    """Eigen-analysis of one Gram matrix: eigenvalues, condition, rank, unexcited directions."""
    n = gram.shape[0]
    d = np.sqrt(np.maximum(np.diag(gram), 0.0))
    dead = d <= 1e-150
    ds = np.where(dead, 1.0, d)
    c = gram / np.outer(ds, ds)
    c[dead, :] = 0.0
    c[:, dead] = 0.0
    lam, vec = np.linalg.eigh(c)
    top = lam[-1] if n and lam[-1] > 0 else 1.0
    rel = lam / top
    unexcited = []
    for j in range(n):
        if rel[j] >= threshold:
            continue
        v = vec[:, j]
        if v[np.argmax(np.abs(v))] < 0:
            v = -v
        w = v / ds
        w = w / np.linalg.norm(w)
        unexcited.append({'parameters': {p: round(float(x), 4) for p, x in zip(names, v)
                                         if abs(x) >= WEIGHT_SHOWN},
                          'parameters_raw': {p: float(x) for p, x in zip(names, w)},
                          'eigenvalue': _num(rel[j]),
                          'weights': v})
    lam_g = np.linalg.eigvalsh(gram)
    rank = int(np.sum(rel >= threshold))
    return {'parameters': list(names),
            'eigenvalues': [_num(x) for x in lam_g],
            'relative_eigenvalues': [_num(x) for x in rel],
            'condition_number': _num(rel[-1] / rel[0]) if rel[0] > 0 else None,
            'rank': rank, 'unexcited': unexcited}


def describe(direction: dict) -> str:
    """Return a sentence describing one unexcited direction."""
    terms = ' '.join('%+.2f %s' % (w, p) for p, w in direction['parameters'].items())
    names = list(direction['parameters'])
    if len(names) == 1:
        return ('%s is not excited (relative eigenvalue %.1e): its estimate stays where it '
                'started' % (names[0], direction['eigenvalue']))
    return ('%s are not separately identifiable with this input: the estimates can move '
            'along (%s) without changing the prediction (relative eigenvalue %.1e)'
            % (', '.join(names), terms.lstrip('+'), direction['eigenvalue']))


def directions(t: np.ndarray, phi: np.ndarray, equations: Sequence[tuple],
               physical_deps: Dict[str, Sequence[str]], span: Span, threshold: float) -> dict:
    """
    Build the ``excitation`` part.

    Per equation (name, parameter names, parameter indices): the Gram analysis over
    ``span``, the unexcited directions as named combinations and the physical parameters
    they touch, and a timeline of sliding-window relative eigenvalues.
    """
    sl = slice(span.lo, span.hi)
    tt = t[sl]
    per_eq = {}
    timeline = {}
    all_unexcited: List[dict] = []
    for o, (ename, names, idx) in enumerate(equations):
        p = phi[sl, o][:, idx]
        gram = mean_over(tt, p[:, :, None] * p[:, None, :])
        res = gram_directions(gram, names, threshold)
        touched = set()
        for u in res['unexcited']:
            u['equation'] = ename
            u['text'] = describe(u)
            hit = {q for q, w in zip(names, u['weights']) if abs(w) >= WEIGHT_SHOWN}
            u['physical'] = sorted(k for k, deps in physical_deps.items() if hit & set(deps))
            touched |= set(u['physical'])
            all_unexcited.append(u)
        res['physical_not_identifiable'] = sorted(touched)
        per_eq[ename] = res
        timeline[ename] = _timeline(tt, p, span.window)
    for u in all_unexcited:
        u.pop('weights', None)
    return {'implements': IMPLEMENTS, 'window': span.as_dict(), 'threshold': threshold,
            'equations': per_eq, 'unexcited': all_unexcited, 'timeline': timeline}


def _timeline(t: np.ndarray, p: np.ndarray, window: float) -> dict:
    """Relative eigenvalues of the unit-diagonal window Gram at evenly spaced window ends."""
    starts, grams = sliding_means(t, p[:, :, None] * p[:, None, :], window)
    step = max(1, starts.shape[0] // TIMELINE_POINTS)
    ends, rel = [], []
    for k in range(0, starts.shape[0], step):
        g = grams[k]
        d = np.sqrt(np.maximum(np.diag(g), 1e-300))
        ev = np.linalg.eigvalsh(g / np.outer(d, d))
        ends.append(float(starts[k] + window))
        rel.append((ev / ev[-1]).tolist() if ev[-1] > 0 else [0.0] * ev.shape[0])
    return {'t': ends, 'relative_eigenvalues': rel}
