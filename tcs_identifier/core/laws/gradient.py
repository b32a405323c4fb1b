"""
Adaptation laws behind one small interface, found by name in :data:`LAWS`.

The gradient law of the paper (eqs 15, 19, 21, 22, 36, 37, 39-42) for outputs z_o with
z_o' = theta^T phi_o:

    zhat_o' = -chi_o e_o + thetahat^T phi_o,       e_o = zhat_o - z_o,
    thetahat' = -Gamma sum_o e_o phi_o,            Gamma = diag(gamma_i) > 0.

Parameters shared by several outputs (two identical channels, Note 4) get the sum of
their gradients.  With ``gain_scaling: power`` each gain is normalised by the power of
its regressor,

    Gamma_i = gamma_i chi_i / max(P_i, phi_i^2 / 10),  P_i = EWMA of phi_i^2 (window tau_P),

which makes the law invariant to signal scale (a user's plant has other signal levels).
P_i varies slowly, so Gamma is nearly constant over a signal period and the Lyapunov
argument of the constant-gain law carries over; the max() only acts when a regressor
jumps far above its recent power (a signal that was silent), capping
Gamma_i phi_i^2 <= 10 gamma_i chi_i.  The true parameter stays an equilibrium.
The estimates are held for the first ``warmup`` seconds (default: ``power_window``)
while P_i settles: during start-up the regressors are orders of magnitude below their
steady-state power, and gains normalised by that tiny power throw the estimates far
off before the data says anything (a decision of ours; the paper is silent).

The law runs in continuous time; between samples a Heun (trapezoidal) step uses the
regressors at both ends of each segment (method notes: hold-and-Euler biases the
estimates by about 7 % at 100 Hz).

The class :class:`GradientLaw` declares the options of the model file's ``law:`` block
for ``type: gradient`` (the contract of a law: :mod:`.base`).
"""

from typing import Dict, Tuple

import numba
import numpy as np

from .base import choice, GAMMA, Law, number, Option, POSITIVE, register


PEAK_RATIO_INV = 0.1


@numba.njit(cache=True)
def _gain(gamma_i: float, chi_i: float, scaling: bool, p_i: float, inst: float) -> float:
    if not scaling:
        return gamma_i
    d = max(p_i, inst * PEAK_RATIO_INV)
    return gamma_i * chi_i / d if d > 1e-300 else 0.0


@numba.njit(cache=True)
def gradient_piece(h: float, pa: np.ndarray, pb: np.ndarray, za: np.ndarray, zb: np.ndarray,
                   ls: np.ndarray, lp: np.ndarray, adapt: bool) -> None:
    """
    One Heun step of the gradient law over a piece of length ``h``.

    ``pa``/``pb`` (m, n) and ``za``/``zb`` (m,) are regressors and outputs at the piece's
    ends.  State ``ls`` = [theta (n), zhat (m), S (n), W, clock]: P_i = S_i / W is the
    bias-corrected EWMA of phi_i^2.  Parameters ``lp`` = [chi (m), gamma (n), chi_i (n),
    scaling, power_window, warmup].
    """
    m = pa.shape[0]
    n = pa.shape[1]
    zo = n
    so = n + m
    wo = so + n
    co = wo + 1
    go = m
    ko = m + n
    scaling = lp[ko + n] > 0.5
    tau = lp[ko + n + 1]
    warm = lp[ko + n + 2]
    live = adapt and ls[co] >= warm
    # Regressor power, trapezoidal EWMA with exact decay; gains at both ends.
    lam = np.exp(-h / tau)
    w_a = ls[wo]
    w_b = lam * w_a + 0.5 * h * (lam + 1.0)
    ga = np.empty(n)
    gb = np.empty(n)
    for i in range(n):
        qa = 0.0
        qb = 0.0
        for o in range(m):
            qa += pa[o, i] * pa[o, i]
            qb += pb[o, i] * pb[o, i]
        s_a = ls[so + i]
        s_b = lam * s_a + 0.5 * h * (lam * qa + qb)
        ga[i] = _gain(lp[go + i], lp[ko + i], scaling, s_a / w_a if w_a > 0.0 else 0.0, qa)
        gb[i] = _gain(lp[go + i], lp[ko + i], scaling, s_b / w_b, qb)
        ls[so + i] = s_b
    ls[wo] = w_b
    ls[co] += h
    # Heun: predictor with the regressors at a, corrector with those at b.
    e1 = np.empty(m)
    zs = np.empty(m)
    dz1 = np.empty(m)
    for o in range(m):
        e1[o] = ls[zo + o] - za[o]
        acc = -lp[o] * e1[o]
        for i in range(n):
            acc += ls[i] * pa[o, i]
        dz1[o] = acc
        zs[o] = ls[zo + o] + h * acc
    dth1 = np.zeros(n)
    ths = np.empty(n)
    for i in range(n):
        if live:
            acc = 0.0
            for o in range(m):
                acc += e1[o] * pa[o, i]
            dth1[i] = -ga[i] * acc
        ths[i] = ls[i] + h * dth1[i]
    e2 = np.empty(m)
    for o in range(m):
        e2[o] = zs[o] - zb[o]
        acc = -lp[o] * e2[o]
        for i in range(n):
            acc += ths[i] * pb[o, i]
        ls[zo + o] = ls[zo + o] + 0.5 * h * (dz1[o] + acc)
    if live:
        for i in range(n):
            acc = 0.0
            for o in range(m):
                acc += e2[o] * pb[o, i]
            ls[i] = ls[i] + 0.5 * h * (dth1[i] - gb[i] * acc)


@register
class GradientLaw(Law):
    """The paper's gradient law (21), (22), (37), (42), optionally power-normalised."""

    name = 'gradient'
    step = gradient_piece
    options = (
        GAMMA,
        Option('gain_scaling', 'power', choice('power', 'none'),
               "'power': gains normalised by the regressor power; 'none': fixed gains.",
               str, choices=('power', 'none')),
        Option('power_window', 20.0, number(0.0, strict=True),
               'Window of the regressor power used by gain_scaling power [s] (> 0).',
               float, POSITIVE),
        Option('warmup', None, number(0.0),
               'Estimates are held for this long after the first sample [s] (>= 0; '
               'default: power_window with gain_scaling power, else 0).', float, POSITIVE),
    )

    @classmethod
    def complete(cls, options: Dict[str, object]) -> None:
        """Warm-up defaults to the power window when gains are power-normalised."""
        if options.get('warmup') is None:
            power = options.get('gain_scaling') == 'power'
            options['warmup'] = options.get('power_window') if power else 0.0

    def state_layout(self) -> Tuple[Tuple[str, int], ...]:
        """Return theta, zhat, then S (EWMA sums of phi_i^2), W (their weight), the clock."""
        return (('theta', self.n), ('zhat', self.m), ('S', self.n), ('W', 1), ('clock', 1))

    def params(self) -> np.ndarray:
        """Return [chi (m), gamma (n), chi_i (n), scaling, power_window, warmup]."""
        o = self.opts
        return np.concatenate([self.chi, self.gamma, self.chi_p,
                               [1.0 if o['gain_scaling'] == 'power' else 0.0,
                                float(o['power_window']), float(o['warmup'])]])
