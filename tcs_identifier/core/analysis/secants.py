"""
The secant test of the cross-connection type, eq (18) and section 1.2.

For each channel's structure S_{u,y} (declared in the model file's ``structures.pairs``;
Example 1: y against eps1 = g1 - y1 and y1 against eps = g - y) the least-squares secant

    xi = a_xi0 + a_xi1 u                                                        (18)

is fitted to the samples of the stated steady-state window.  Section 1.2's rule: if
|a_xi1,1 - a_xi1,2| <= delta the cross-connections are symmetric ("rigid", the angle
between the secants is small), if it exceeds delta they are antisymmetric.  The test is on
the slopes, as section 1.2 states it; Example 1 quotes intercepts (0.53 and -0.45, Fig. 1)
which no reading tried reproduces (steady-state intercepts of a stable linear system with
zero-mean periodic input are about 0): see ``docs/analysis.md``.  The test assumes both
channels comparably excited: with different inputs per channel the slopes differ even for
a symmetric connection, which is reported as a caveat.
"""

from typing import Optional, Sequence

import numpy as np

from .windows import Span

IMPLEMENTS = ('secants (18) xi = a0 + a1 u of the structures S_{u,y} by least squares; '
              'section 1.2: |a1,1 - a1,2| <= delta -> symmetric, > delta -> antisymmetric')
INPUTS_DIFFER = 0.01   # relative RMS difference above which the channels' inputs differ


def _num(x) -> Optional[float]:
    x = float(x)
    return x if np.isfinite(x) else None


def secant(u: np.ndarray, y: np.ndarray) -> dict:
    """Least-squares line y = a0 + a1 u; slope None (with the reason) when u is constant."""
    if not (np.all(np.isfinite(u)) and np.all(np.isfinite(y))):
        return {'slope': None, 'intercept': None, 'r2': None,
                'reason': 'non-finite values (the system diverged?)'}
    du = u - u.mean()
    su = float(np.sum(du ** 2))
    scale = float(np.sum(u ** 2)) + 1e-300
    if su <= 1e-12 * scale or su == 0.0:
        return {'slope': None, 'intercept': None, 'r2': None,
                'reason': 'u is constant over the window: no secant can be fitted'}
    a1 = float(np.sum(du * (y - y.mean())) / su)
    a0 = float(y.mean() - a1 * u.mean())
    res = y - a0 - a1 * u
    sy = float(np.sum((y - y.mean()) ** 2))
    return {'slope': _num(a1), 'intercept': _num(a0),
            'r2': _num(1 - np.sum(res ** 2) / sy) if sy > 0 else None, 'reason': None}


def secant_test(t: np.ndarray, pairs: Sequence[tuple], span: Span, delta: float,
                inputs: Sequence[Optional[np.ndarray]] = ()) -> dict:
    """
    The ``cross_connection`` part.

    ``pairs``: (name, u text, y text, u samples, y samples) per channel over the whole
    record; ``inputs``: the channels' master inputs (or None) for the caveat.
    """
    sl = slice(span.lo, span.hi)
    fits = []
    for name, u_text, y_text, u, y in pairs:
        f = secant(np.asarray(u)[sl], np.asarray(y)[sl])
        f.update({'name': name, 'u': u_text, 'y': y_text})
        fits.append(f)
    out = {'implements': IMPLEMENTS, 'window': span.as_dict(), 'delta': delta,
           'pairs': fits, 'slopes': [f['slope'] for f in fits],
           'intercepts': [f['intercept'] for f in fits], 'slope_difference': None,
           'verdict': None, 'reason': None, 'caveats': []}
    bad = [f for f in fits if f['slope'] is None]
    if bad:
        out['reason'] = '%s: %s' % (bad[0]['name'], bad[0]['reason'])
        return out
    diff = abs(fits[0]['slope'] - fits[1]['slope'])
    out['slope_difference'] = diff
    out['verdict'] = 'symmetric' if diff <= delta else 'antisymmetric'
    given = [np.asarray(g)[sl] for g in inputs if g is not None]
    if len(given) == 2:
        rms = np.sqrt(0.5 * (np.mean(given[0] ** 2) + np.mean(given[1] ** 2)))
        rel = float(np.sqrt(np.mean((given[0] - given[1]) ** 2)) / rms) if rms > 0 else 0.0
        out['input_difference'] = rel
        if rel > INPUTS_DIFFER:
            out['caveats'].append(
                'the channels have different inputs (relative RMS difference %.2f): the '
                'slopes then differ even for a symmetric connection, so the verdict '
                'reflects the inputs as much as the connection (docs/analysis.md)' % rel)
    if any(abs(f['intercept']) > 0.1 * max(np.std(np.asarray(p[4])[sl]), 1e-300)
           for f, p in zip(fits, pairs)):
        out['caveats'].append('intercepts are not near 0: the window may include a transient '
                              'or the inputs have a mean')
    return out
