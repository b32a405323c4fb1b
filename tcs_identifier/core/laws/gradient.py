# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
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

The robust modifications (:mod:`.robust`) have no leakage box by default (``sigma_bound``
0): a box of a fixed size would encode a scale, and a servo's gain of 400 is not large.

The class :class:`GradientLaw` declares the options of the model file's ``law:`` block
for ``type: gradient`` (the contract of a law: :mod:`.base`).
"""

from typing import Dict, Tuple

import numba
import numpy as np

from .base import choice, GAMMA, Law, Option, real, register
from .robust import column_power, dead_zone, leakage, project, ROBUST_OPTIONS, robust_params


PEAK_RATIO_INV = 0.1


@numba.njit(cache=True)
def _gain(gamma_i: float, chi_i: float, scaling: bool, p_i: float, inst: float) -> float:
    if not scaling:
        return gamma_i
    d = max(p_i, inst * PEAK_RATIO_INV)
    return gamma_i * chi_i / d if d > 1e-300 else 0.0


@numba.njit(cache=True)
def _leak(theta_i: float, i: int, n: int, lp: np.ndarray, ref: int, smode: int, sigma: float,
          power_i: float) -> float:
    """Return sigma_i P_i (theta_i - theta_ref_i), the leakage term of :mod:`.robust`."""
    lo = lp[ref + n + i]
    hi = lp[ref + 2 * n + i]
    return leakage(theta_i, lo, hi, smode, sigma) * power_i * (theta_i - lp[ref + i])


@numba.njit(cache=True)
def _dead_zoned(e: np.ndarray, dz: float, ls: np.ndarray, zq: int, w: float) -> np.ndarray:
    """Return e_o - clip(e_o, -d_o, d_o), d_o = dz sqrt(S_z,o / w) (e itself when dz = 0)."""
    if not dz > 0.0:
        return e
    out = np.empty(e.shape[0])
    for o in range(e.shape[0]):
        out[o] = dead_zone(e[o], dz * np.sqrt(ls[zq + o] / w))
    return out


@numba.njit(cache=True)
def gradient_piece(h: float, pa: np.ndarray, pb: np.ndarray, za: np.ndarray, zb: np.ndarray,
                   ls: np.ndarray, lp: np.ndarray, adapt: bool) -> None:
    """
    One Heun step of the gradient law over a piece of length ``h``.

    ``pa``/``pb`` (m, n) and ``za``/``zb`` (m,) are regressors and outputs at the piece's
    ends.  State ``ls`` = [theta (n), zhat (m), S (n), W, clock, S_z (m)]: P_i = S_i / W
    is the bias-corrected EWMA of phi_i^2, S_z / W that of z_o^2.  Parameters ``lp`` =
    [chi (m), gamma (n), chi_i (n), scaling, power_window, warmup, normalisation,
    sigma_mode, sigma, dead_zone, theta_ref (n), box_lo (n), box_hi (n), proj_lo (n),
    proj_hi (n)] (normalisation 0: none, 1: by (1 + phi^T P^-1 phi) / (1 + n), 2: by
    1 + phi^T phi;
    the robust modifications: :mod:`.robust`).
    """
    m = pa.shape[0]
    n = pa.shape[1]
    zo = n
    so = n + m
    wo = so + n
    co = wo + 1
    zq = co + 1
    go = m
    ko = m + n
    scaling = lp[ko + n] > 0.5
    tau = lp[ko + n + 1]
    warm = lp[ko + n + 2]
    norm = int(lp[ko + n + 3])
    smode = int(lp[ko + n + 4])
    sigma = lp[ko + n + 5]
    dz = lp[ko + n + 6]
    ref = ko + n + 7
    plo = ref + 3 * n
    phi_ = plo + n
    live = adapt and ls[co] >= warm
    # Regressor power, trapezoidal EWMA with exact decay; gains at both ends.
    lam = np.exp(-h / tau)
    w_a = ls[wo]
    w_b = lam * w_a + 0.5 * h * (lam + 1.0)
    ga = np.empty(n)
    gb = np.empty(n)
    na = 1.0
    nb = 1.0
    for i in range(n):
        qa = column_power(pa, i)
        qb = column_power(pb, i)
        s_a = ls[so + i]
        s_b = lam * s_a + 0.5 * h * (lam * qa + qb)
        pwa = s_a / w_a if w_a > 0.0 else 0.0
        pwb = s_b / w_b
        ga[i] = _gain(lp[go + i], lp[ko + i], scaling, pwa, qa)
        gb[i] = _gain(lp[go + i], lp[ko + i], scaling, pwb, qb)
        ls[so + i] = s_b
        if norm == 1:
            da = max(pwa, qa * PEAK_RATIO_INV)
            db = max(pwb, qb * PEAK_RATIO_INV)
            na += qa / da if da > 1e-300 else 0.0
            nb += qb / db if db > 1e-300 else 0.0
        elif norm == 2:
            na += qa
            nb += qb
    if norm > 0:
        if norm == 1:
            na /= 1.0 + n
            nb /= 1.0 + n
        for i in range(n):
            ga[i] /= na
            gb[i] /= nb
    for o in range(m):
        ls[zq + o] = lam * ls[zq + o] + 0.5 * h * (lam * za[o] * za[o] + zb[o] * zb[o])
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
    u1 = _dead_zoned(e1, dz, ls, zq, w_b)
    dth1 = np.zeros(n)
    ths = np.empty(n)
    for i in range(n):
        if live:
            acc = 0.0
            for o in range(m):
                acc += u1[o] * pa[o, i]
            if smode > 0:
                acc += _leak(ls[i], i, n, lp, ref, smode, sigma, ls[so + i] / w_b)
            dth1[i] = -ga[i] * acc
        ths[i] = ls[i] + h * dth1[i]
    project(ths, n, lp[plo:plo + n], lp[phi_:phi_ + n])
    e2 = np.empty(m)
    for o in range(m):
        e2[o] = zs[o] - zb[o]
        acc = -lp[o] * e2[o]
        for i in range(n):
            acc += ths[i] * pb[o, i]
        ls[zo + o] = ls[zo + o] + 0.5 * h * (dz1[o] + acc)
    if live:
        u2 = _dead_zoned(e2, dz, ls, zq, w_b)
        for i in range(n):
            acc = 0.0
            for o in range(m):
                acc += u2[o] * pb[o, i]
            if smode > 0:
                acc += _leak(ths[i], i, n, lp, ref, smode, sigma, ls[so + i] / w_b)
            ls[i] = ls[i] + 0.5 * h * (dth1[i] - gb[i] * acc)
        project(ls, n, lp[plo:plo + n], lp[phi_:phi_ + n])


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
        real('power_window', 20.0,
             'Window of the regressor power used by gain_scaling power [s] (> 0).', strict=True),
        real('warmup', None, 'Estimates are held for this long after the first sample [s] '
             '(>= 0; default: power_window with gain_scaling power, else 0).'),
    ) + ROBUST_OPTIONS
    normalisation = 0
    """0: the paper's law; the normalised gradient law (:mod:`.normalized_gradient`) sets it."""

    @classmethod
    def complete(cls, options: Dict[str, object]) -> None:
        """Warm-up defaults to the power window when gains are power-normalised."""
        if options.get('warmup') is None:
            power = options.get('gain_scaling') == 'power'
            options['warmup'] = options.get('power_window') if power else 0.0

    def state_layout(self) -> Tuple[Tuple[str, int], ...]:
        """Return theta, zhat, then S (EWMA sums of phi_i^2), W (their weight), the clock."""
        return (('theta', self.n), ('zhat', self.m), ('S', self.n), ('W', 1), ('clock', 1),
                ('S_z', self.m))

    def params(self) -> np.ndarray:
        """Return the parameter array :func:`gradient_piece` reads."""
        o = self.opts
        return np.concatenate([self.chi, self.gamma, self.chi_p,
                               [1.0 if o['gain_scaling'] == 'power' else 0.0,
                                float(o['power_window']), float(o['warmup']),
                                float(self.normalisation)],
                               robust_params(o, self.theta_ref, self.lower, self.upper)])
