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

Every law implements :class:`Law`: ``new_state`` and ``run`` over arrays of segments.
A new law (normalised gradient, least squares, robust variants) registers in
:data:`LAWS` and is chosen by the model file's ``law.type``.
"""

from dataclasses import dataclass
from typing import Dict, Type

import numba
import numpy as np


@dataclass
class LawState:
    """Everything the gradient law integrates: observer outputs, estimates, power window."""

    zhat: np.ndarray      # (m,) model outputs
    theta: np.ndarray     # (n,) parameter estimates
    power_s: np.ndarray   # (n,) EWMA numerator of phi_i^2
    power_w: np.ndarray   # (1,) EWMA weight (bias correction)
    clock: np.ndarray     # (1,) time since the first sample

    def copy(self) -> 'LawState':
        return LawState(*(a.copy() for a in (self.zhat, self.theta, self.power_s,
                                             self.power_w, self.clock)))


PEAK_RATIO_INV = 0.1


@numba.njit(cache=True)
def _gains(gamma, chi_p, scaling, s, w, phi):
    n = gamma.shape[0]
    m = phi.shape[0]
    g = np.empty(n)
    for i in range(n):
        if scaling:
            inst = 0.0
            for o in range(m):
                inst += phi[o, i] * phi[o, i]
            p = s[i] / w if w > 0.0 else 0.0
            d = max(p, inst * PEAK_RATIO_INV)
            g[i] = gamma[i] * chi_p[i] / d if d > 1e-300 else 0.0
        else:
            g[i] = gamma[i]
    return g


@numba.njit(cache=True)
def _gradient_kernel(h, phi_a, phi_b, z_a, z_b, rec, chi, gamma, chi_p, scaling, adapt,
                     tau_p, warmup, zhat, theta, ps, pw, clock, out_theta, out_e, out_zhat):
    m = zhat.shape[0]
    n = theta.shape[0]
    k = 0
    dz1 = np.empty(m)
    e1 = np.empty(m)
    dth1 = np.empty(n)
    zs = np.empty(m)
    ths = np.empty(n)
    for j in range(h.shape[0]):
        hj = h[j]
        pa = phi_a[j]
        pb = phi_b[j]
        # Power window: trapezoidal EWMA with exact decay.
        lam_p = np.exp(-hj / tau_p)
        g_a = _gains(gamma, chi_p, scaling, ps, pw[0], pa)
        for i in range(n):
            qa = 0.0
            qb = 0.0
            for o in range(m):
                qa += pa[o, i] * pa[o, i]
                qb += pb[o, i] * pb[o, i]
            ps[i] = lam_p * ps[i] + 0.5 * hj * (lam_p * qa + qb)
        pw[0] = lam_p * pw[0] + 0.5 * hj * (lam_p + 1.0)
        g_b = _gains(gamma, chi_p, scaling, ps, pw[0], pb)
        live = adapt and clock[0] >= warmup
        clock[0] += hj
        # Heun step of (zhat, theta) with the regressors at both segment ends.
        for o in range(m):
            e1[o] = zhat[o] - z_a[j, o]
            acc = -chi[o] * e1[o]
            for i in range(n):
                acc += theta[i] * pa[o, i]
            dz1[o] = acc
            zs[o] = zhat[o] + hj * acc
        for i in range(n):
            acc = 0.0
            if live:
                for o in range(m):
                    acc += e1[o] * pa[o, i]
                acc *= -g_a[i]
            dth1[i] = acc
            ths[i] = theta[i] + hj * acc
        for o in range(m):
            e2 = zs[o] - z_b[j, o]
            acc = -chi[o] * e2
            for i in range(n):
                acc += ths[i] * pb[o, i]
            zhat[o] = zhat[o] + 0.5 * hj * (dz1[o] + acc)
            e1[o] = e2
        for i in range(n):
            acc = 0.0
            if live:
                for o in range(m):
                    acc += e1[o] * pb[o, i]
                acc *= -g_b[i]
            theta[i] = theta[i] + 0.5 * hj * (dth1[i] + acc)
        if rec[j]:
            for i in range(n):
                out_theta[k, i] = theta[i]
            for o in range(m):
                out_e[k, o] = zhat[o] - z_b[j, o]
                out_zhat[k, o] = zhat[o]
            k += 1
    return k


class Law:
    """
    Interface of an adaptation law.

    ``options`` come from the model file's ``law`` block; ``run`` advances ``state`` over
    segments and writes the estimates and prediction errors at the recorded segment ends.
    """

    name = ''

    def __init__(self, n_params: int, n_outputs: int, chi: np.ndarray, gamma: np.ndarray,
                 chi_per_param: np.ndarray, options: Dict[str, object]):
        self.n = n_params
        self.m = n_outputs
        self.chi = np.asarray(chi, dtype=float)
        self.gamma = np.asarray(gamma, dtype=float)
        self.chi_p = np.asarray(chi_per_param, dtype=float)
        self.options = dict(options)

    def new_state(self, zhat0: np.ndarray, theta0: np.ndarray) -> LawState:
        n = self.n
        return LawState(np.array(zhat0, dtype=float), np.array(theta0, dtype=float),
                        np.zeros(n), np.zeros(1), np.zeros(1))

    def run(self, state, h, phi_a, phi_b, z_a, z_b, rec, adapt, out_theta, out_e, out_zhat):
        raise NotImplementedError


class GradientLaw(Law):
    """The paper's gradient law (21), (22), (37), (42), optionally power-normalised."""

    name = 'gradient'

    def run(self, state, h, phi_a, phi_b, z_a, z_b, rec, adapt, out_theta, out_e, out_zhat):
        o = self.options
        return _gradient_kernel(
            h, phi_a, phi_b, z_a, z_b, rec, self.chi, self.gamma, self.chi_p,
            o['gain_scaling'] == 'power', bool(adapt), float(o['power_window']),
            float(o['warmup']), state.zhat, state.theta, state.power_s, state.power_w,
            state.clock, out_theta, out_e, out_zhat)


LAWS: Dict[str, Type[Law]] = {GradientLaw.name: GradientLaw}
