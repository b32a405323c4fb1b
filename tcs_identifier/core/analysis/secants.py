# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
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

from typing import List, Optional, Sequence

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


class SecantSums:
    """
    Running sums of the two structures (and the channels' inputs) over a window.

    The offline test adds the whole span at once, the node adds chunks as samples arrive;
    :meth:`result` gives the same ``cross_connection`` dict from either.  Per pair: n, sum
    u, sum y, sum u^2, sum u y, sum y^2; between the pairs: sum (u1 - u2)^2, sum (y1 - y2)^2;
    between the inputs: sum (g1 - g2)^2, sum g1^2, sum g2^2.
    """

    def __init__(self, with_inputs: bool):
        self.with_inputs = with_inputs
        self.pair = np.zeros((2, 6))
        self.cross = np.zeros(2)
        self.inputs = np.zeros(3)
        self.finite = True

    @property
    def samples(self) -> int:
        return int(self.pair[0, 0])

    def add(self, us: Sequence[np.ndarray], ys: Sequence[np.ndarray],
            gs: Sequence[np.ndarray] = ()) -> None:
        """Add samples: u and y of both pairs (and both inputs)."""
        arrays = list(us) + list(ys) + list(gs)
        if not all(np.all(np.isfinite(a)) for a in arrays):
            self.finite = False
            return
        for j in range(2):
            u, y = us[j], ys[j]
            self.pair[j] += [u.shape[0], u.sum(), y.sum(), u @ u, u @ y, y @ y]
        self.cross += [np.sum((us[0] - us[1]) ** 2), np.sum((ys[0] - ys[1]) ** 2)]
        if self.with_inputs and len(gs) == 2:
            self.inputs += [np.sum((gs[0] - gs[1]) ** 2), gs[0] @ gs[0], gs[1] @ gs[1]]

    def fit(self, j: int) -> dict:
        """Least-squares line y = a0 + a1 u of pair j; None (with the reason) if u is constant."""
        n, su, sy, suu, suy, syy = self.pair[j]
        none = {'slope': None, 'intercept': None, 'r2': None}
        if not self.finite:
            return dict(none, reason='non-finite values (the system diverged?)')
        if n < 2:
            return dict(none, reason='fewer than two samples in the window')
        var_u = suu / n - (su / n) ** 2
        var_y = syy / n - (sy / n) ** 2
        cov = suy / n - su * sy / n ** 2
        level2 = (suu + syy) / n
        if var_u <= (U_STILL ** 2) * level2 or var_u <= 0.0:
            return dict(none, reason='u is constant over the window (its RMS variation is '
                        'below %g of the RMS of u and y; a constant input?): no secant can '
                        'be fitted' % U_STILL)
        a1 = cov / var_u
        a0 = sy / n - a1 * su / n
        return {'slope': _num(a1), 'intercept': _num(a0),
                'r2': _num(cov ** 2 / (var_u * var_y)) if var_y > 0 else None, 'reason': None,
                'y_std': float(np.sqrt(max(var_y, 0.0)))}

    def distances(self):
        """Relative RMS distances of the inputs (or None) and of the two structures."""
        n = self.pair[0, 0]
        den = 0.5 * (self.pair[0, 3] + self.pair[1, 3] + self.pair[0, 5] + self.pair[1, 5])
        structure = float(np.sqrt(self.cross.sum() / den)) if den > 0 else 0.0
        inputs = None
        if self.with_inputs and n > 0:
            d = 0.5 * (self.inputs[1] + self.inputs[2])
            inputs = float(np.sqrt(self.inputs[0] / d)) if d > 0 else 0.0
        return inputs, structure

    def result(self, names: Sequence[tuple], delta: float, window: dict) -> dict:
        """Return the ``cross_connection`` dict (``names``: (name, u, y text) per pair)."""
        fits = []
        for j, (name, u_text, y_text) in enumerate(names):
            f = self.fit(j)
            f.update({'name': name, 'u': u_text, 'y': y_text})
            fits.append(f)
        out = {'implements': IMPLEMENTS, 'window': window, 'delta': delta,
               'pairs': fits, 'slopes': [f['slope'] for f in fits],
               'intercepts': [f['intercept'] for f in fits], 'slope_difference': None,
               'slope_verdict': None, 'verdict': None, 'decided_by': None,
               'input_difference': None, 'structure_distance': None, 'reason': None,
               'caveats': []}
        bad = [f for f in fits if f['slope'] is None]
        if bad:
            out['reason'] = '%s: %s' % (bad[0]['name'], bad[0]['reason'])
            return out
        diff = abs(fits[0]['slope'] - fits[1]['slope'])
        out['slope_difference'] = diff
        out['slope_verdict'] = out['verdict'] = 'symmetric' if diff <= delta else 'antisymmetric'
        out['decided_by'] = 'slopes (18)'
        inputs, structure = self.distances()
        out['input_difference'] = inputs
        if inputs is not None and inputs > INPUTS_DIFFER:
            out['caveats'].append(
                'the channels have different inputs (relative RMS difference %.2f): the '
                'slopes then differ even for a symmetric connection, so the verdict '
                'reflects the inputs as much as the connection (docs/analysis.md)' % inputs)
        elif inputs is not None:
            _structure_test(out, structure, inputs)
        if any(abs(f['intercept']) > 0.1 * max(f['y_std'], 1e-300) for f in fits):
            out['caveats'].append('intercepts are not near 0: the window may include a '
                                  'transient or the inputs have a mean')
        for f in fits:
            f.pop('y_std', None)
        return out


def _structure_test(out: dict, dist: float, input_distance: float) -> None:
    """
    Decide by comparing the structures (identical inputs).

    With identical inputs the structures of a symmetric connection coincide (identical
    channels, same input: y = y1, eps = eps1), those of an antisymmetric one do not.
    The verdict then follows that comparison; a disagreeing slope test is a caveat.
    """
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
    record; ``inputs``: the channels' master inputs (or None) for the identical-input test.
    """
    sl = slice(span.lo, span.hi)
    given: List[np.ndarray] = [np.asarray(g)[sl] for g in inputs if g is not None]
    sums = SecantSums(len(given) == 2)
    sums.add([np.asarray(p[3])[sl] for p in pairs], [np.asarray(p[4])[sl] for p in pairs],
             given)
    return sums.result([p[:3] for p in pairs], delta, span.as_dict())
