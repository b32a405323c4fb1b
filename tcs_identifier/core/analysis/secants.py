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

When both channels have the same input (the pairs' ``input`` signals agree), the channels
being identical (section 1.1), a symmetric connection makes the two structures coincide
exactly (y = y1, eps = eps1) and an antisymmetric one does not.  The slope rule misses
weakly coupled antisymmetric systems (slope differences 0.02-0.12 measured, below
delta = 0.2), so the verdict then follows the structures' relative distance (tolerance
:data:`STRUCTURES_COINCIDE`, or twice the inputs' own relative distance when measurement
noise makes them differ), and a disagreeing slope rule is reported as a caveat.  Inputs
count as the same when their relative RMS distance is at most :data:`INPUTS_DIFFER`.
"""

from typing import Optional, Sequence

import numpy as np

from .windows import Span

IMPLEMENTS = ('secants (18) xi = a0 + a1 u of the structures S_{u,y} by least squares; '
              'section 1.2: |a1,1 - a1,2| <= delta -> symmetric, > delta -> antisymmetric')
INPUTS_DIFFER = 0.1    # relative RMS difference above which the channels' inputs differ
STRUCTURES_COINCIDE = 0.05   # relative distance below which two structures are one
U_STILL = 1e-3         # u varying by less than this fraction of RMS(u, y): constant
NOISE_MARGIN = 2.0     # ... or below this many times the inputs' own distance (noise)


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
    level = float(np.sqrt(np.mean(u ** 2) + np.mean(y ** 2)))
    if su == 0.0 or np.sqrt(su / u.shape[0]) <= U_STILL * level:
        return {'slope': None, 'intercept': None, 'r2': None,
                'reason': 'u is constant over the window (its RMS variation is below %g of '
                          'the RMS of u and y; a constant input?): no secant can be fitted'
                          % U_STILL}
    a1 = float(np.sum(du * (y - y.mean())) / su)
    a0 = float(y.mean() - a1 * u.mean())
    res = y - a0 - a1 * u
    sy = float(np.sum((y - y.mean()) ** 2))
    return {'slope': _num(a1), 'intercept': _num(a0),
            'r2': _num(1 - np.sum(res ** 2) / sy) if sy > 0 else None, 'reason': None}


def _relative_distance(a, b) -> float:
    """RMS of a - b over the RMS of a and b (lists of equally long arrays)."""
    num = sum(float(np.mean((x - y) ** 2)) for x, y in zip(a, b))
    den = sum(0.5 * float(np.mean(x ** 2) + np.mean(y ** 2)) for x, y in zip(a, b))
    return float(np.sqrt(num / den)) if den > 0 else 0.0


def _structure_test(out: dict, us, ys, input_distance: float) -> None:
    """
    Decide by comparing the structures (identical inputs).

    With identical inputs the structures of a symmetric connection coincide (identical
    channels, same input: y = y1, eps = eps1), those of an antisymmetric one do not.
    The verdict then follows that comparison; a disagreeing slope test is a caveat.
    """
    dist = _relative_distance([us[0], ys[0]], [us[1], ys[1]])
    tol = max(STRUCTURES_COINCIDE, NOISE_MARGIN * input_distance)
    out['structure_distance'] = dist
    out['structure_tolerance'] = tol
    verdict = 'symmetric' if dist <= tol else 'antisymmetric'
    out['verdict'] = verdict
    out['decided_by'] = 'structures with identical inputs (slopes (18) agree)'
    if verdict != out['slope_verdict']:
        out['decided_by'] = 'structures with identical inputs (slopes (18) disagree)'
        out['caveats'].append(
            'the slope test (18) alone says %s (|slope difference| %.3g vs delta %.3g), but '
            'with identical inputs the two structures %s (relative distance %.3g): the '
            'verdict follows the structures (docs/analysis.md)'
            % (out['slope_verdict'], out['slope_difference'], out['delta'],
               'coincide' if verdict == 'symmetric' else 'differ', dist))


def secant_test(t: np.ndarray, pairs: Sequence[tuple], span: Span, delta: float,
                inputs: Sequence[Optional[np.ndarray]] = ()) -> dict:
    """
    Build the ``cross_connection`` part.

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
    slope_verdict = 'symmetric' if diff <= delta else 'antisymmetric'
    out['slope_verdict'] = slope_verdict
    out['verdict'] = slope_verdict
    out['decided_by'] = 'slopes (18)'
    given = [np.asarray(g)[sl] for g in inputs if g is not None]
    out['input_difference'] = None
    out['structure_distance'] = None
    if len(given) == 2:
        rel = _relative_distance([given[0]], [given[1]])
        out['input_difference'] = rel
        if rel > INPUTS_DIFFER:
            out['caveats'].append(
                'the channels have different inputs (relative RMS difference %.2f): the '
                'slopes then differ even for a symmetric connection, so the verdict '
                'reflects the inputs as much as the connection (docs/analysis.md)' % rel)
        else:
            _structure_test(out, [np.asarray(p[3])[sl] for p in pairs],
                            [np.asarray(p[4])[sl] for p in pairs], rel)
    if any(abs(f['intercept']) > 0.1 * max(np.std(np.asarray(p[4])[sl]), 1e-300)
           for f, p in zip(fits, pairs)):
        out['caveats'].append('intercepts are not near 0: the window may include a transient '
                              'or the inputs have a mean')
    return out
