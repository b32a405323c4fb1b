# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Bias compensation for the rls law: the errors-in-variables bias of white measurement noise.

White noise n_s on a measured signal s (standard deviation sigma_s, independent between
signals and samples) enters the filtered regression of :mod:`.rls` (y_o = theta^T psi_o)
on both sides: psi = psi_0 + psi_n, y = y_0 + y_n.  Least squares then sees, on
average, an information matrix larger than the noise-free one by N and a right-hand
side larger by c,

    N = C sum_s sigma_s^2 A_s,   c = C sum_s sigma_s^2 a_s,
    A_s = sum_k h sum_o psi_o^(s)(k) psi_o^(s)(k)^T,   a_s = sum_k h sum_o psi_o^(s)(k) y_o^(s)(k),

with psi^(s), y^(s) the response of the regression (the model's filters and
regressors, then rls's own filters 1/(s + chi_o)) to a unit value of signal s at one
sample, and C the forgetting-weighted number of samples.  This shrinks the estimates
(a few per cent at 5 % noise, more with weak excitation or strong coupling) and no
amount of data removes it.  Bias-compensated least squares (Stoica & Soderstrom 1982,
Zheng 1998) solves (R - N) theta = b - c instead of R theta = b; with the rls estimate
theta_LS that is

    theta_BC = theta_LS + (R - N)^-1 (N theta_LS - c).

The rls recursion itself is unchanged: it runs on theta_LS, and the law reports
theta_BC (the first n entries of its state) at every sample.

- A_s, a_s (:func:`noise_response`) are computed once per sample interval h, by running
  the model's compiled regression on an impulse; an equation whose regression is not
  linear in the signals (a relay sign(x2) |x1|, a product), checked by running the
  impulse on top of a random background, is left out (its noise bias is not
  compensated).  The interval is the median of the first intervals of a segment
  (:data:`tcs_identifier.core.identifier.INTERVAL_SAMPLES`).
- sigma_s is the live noise level of :mod:`.noiselevel` (fourth divided differences;
  a smooth noise-free signal gives about 1e-5 of its amplitude, so the correction is
  then negligible, and zero on held or quantised data).
- The correction is applied only while it is small against the information:
  lambda_max(R^-1 N) < ``bias_limit``; else, before the noise levels and the interval
  are known, with a dead zone (which reweights the samples), and with
  ``bias_compensation: false`` the plain theta_LS is reported.  While a relay window
  of the law is open the last correction is kept.
- Coloured noise, noise correlated between signals and noise on a signal that enters
  nonlinearly are not compensated (only the white part a fourth difference sees).
"""

from dataclasses import dataclass
import functools
from typing import Tuple

import numba
import numpy as np

from .linalg import cholesky_solve, positive_definite
from .noiselevel import noise_level
from ..filters import foh_filter

DECAY = 1e-6
"""An impulse response has died out when its last quarter is below DECAY x its peak (its
square, which A_s sums, then below 1e-12 of it)."""

MAX_SAMPLES = 1 << 17
"""Longest impulse response tried [samples]; a slower one is not compensated."""

LINEAR_TOLERANCE = 1e-7
"""Relative difference up to which an equation's regression counts as linear."""

STATUS = {0: 'off', 1: 'applied', 2: 'waiting for the noise levels', 3: 'refused: '
          'lambda_max(R^-1 N) above bias_limit', 4: 'nothing to compensate'}
"""What the bias compensation did at the last sample (the law's ``bias_status``)."""


@dataclass(frozen=True)
class NoiseResponse:
    """
    The regression's response to unit white noise on each signal (module docstring).

    ``a`` (S, n, n), ``c`` (S, n): A_s and a_s per signal s; ``linear`` (m,): the
    equations included.
    """

    a: np.ndarray
    c: np.ndarray
    linear: np.ndarray


def _regression(kernel, values: np.ndarray, h: float,
                chi: Tuple[float, ...]) -> Tuple[np.ndarray, np.ndarray]:
    """Return (psi (L, m, n), y (L, m)) of rls's filtered regression on samples ``values``."""
    count = values.shape[0]
    m, n = kernel.M, kernel.N
    phi = np.zeros((count, m, n))
    z = np.zeros((count, m))
    pn = np.zeros(max(kernel.NF, 1))
    with np.errstate(all='ignore'):
        kernel.initialize(np.ascontiguousarray(values[0]), pn, z[0], phi[0])
        hold = kernel.INTERP == kernel.HOLD
        ends = np.ascontiguousarray(np.where(hold[None, :], values[:-1], values[1:]))
        kernel.pieces_run(np.ascontiguousarray(values[:-1]), ends, h, pn, phi, z)
    psi = np.zeros((count, m, n))
    y = np.zeros((count, m))
    for o in range(m):
        for i in range(n):
            psi[:, o, i] = foh_filter(phi[:, o, i], chi[o], h, 0.0)
        y[:, o] = z[:, o] - chi[o] * foh_filter(z[:, o], chi[o], h, z[0, o] / chi[o])
    return psi, y


def prepare(kernel) -> None:
    """
    Compile what :func:`noise_response` runs, on a few samples (once per kernel).

    Called when the law is built, so that the first response, computed in the middle of
    a live stream, does not wait for the compiler (seconds on a machine's first run).
    """
    if kernel not in _PREPARED:
        _regression(kernel, np.zeros((4, kernel.NSIG)), 0.01, (1.0,) * kernel.M)
        _PREPARED.add(kernel)


_PREPARED: set = set()


def _decayed(psi: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Per equation: the response's last quarter is below DECAY x its peak (and finite)."""
    tail = psi.shape[0] * 3 // 4
    out = np.empty(psi.shape[1], dtype=bool)
    for o in range(psi.shape[1]):
        whole = max(np.max(np.abs(psi[:, o])), np.max(np.abs(y[:, o])))
        end = max(np.max(np.abs(psi[tail:, o])), np.max(np.abs(y[tail:, o])))
        out[o] = bool(np.isfinite(whole)) and end <= DECAY * whole
    return out


@functools.lru_cache(maxsize=16)
def noise_response(kernel, chi: Tuple[float, ...], h: float,
                   slowest: float) -> NoiseResponse:
    """
    Return A_s, a_s of every signal of ``kernel``'s model at interval ``h`` (cached).

    ``chi`` are rls's filter poles per equation, ``slowest`` the smallest pole of the
    regression (the model's filters and chi): the response is run long enough for it to
    die out to :data:`DECAY`, longer if need be.  Equations whose response is not linear
    in the signals, or has not died out after :data:`MAX_SAMPLES`, are left out.
    """
    nsig, m, n = kernel.NSIG, kernel.M, kernel.N
    count = int(min(MAX_SAMPLES, 64 + 1.5 * np.log(1.0 / DECAY) / (slowest * h)))
    linear = np.ones(m, dtype=bool)
    rng = np.random.default_rng(0)
    while True:
        background = rng.standard_normal((count, nsig))
        base = _regression(kernel, background, h, chi)
        resp = []
        done = np.ones(m, dtype=bool)
        for s in range(nsig):
            unit = np.zeros((count, nsig))
            unit[1, s] = 1.0
            psi, y = _regression(kernel, unit, h, chi)
            both = _regression(kernel, background + unit, h, chi)
            for o in range(m):
                scale = max(np.max(np.abs(psi[:, o])), np.max(np.abs(y[:, o])), 1e-300)
                diff = max(np.max(np.abs(both[0][:, o] - base[0][:, o] - psi[:, o])),
                           np.max(np.abs(both[1][:, o] - base[1][:, o] - y[:, o])))
                if not diff <= LINEAR_TOLERANCE * max(scale, 1.0):
                    linear[o] = False
            done &= _decayed(psi, y) | ~linear
            resp.append((psi, y))
        if done.all() or count >= MAX_SAMPLES:
            linear &= done
            break
        count = min(MAX_SAMPLES, 2 * count)
    a = np.zeros((nsig, n, n))
    c = np.zeros((nsig, n))
    for s, (psi, y) in enumerate(resp):
        for o in np.nonzero(linear)[0]:
            a[s] += h * psi[:, o].T @ psi[:, o]
            c[s] += h * psi[:, o].T @ y[:, o]
    a.setflags(write=False)
    c.setflags(write=False)
    linear.setflags(write=False)
    return NoiseResponse(a, c, linear)


@numba.njit(cache=True)
def correction(ls: np.ndarray, lp: np.ndarray, bp: int, n: int, rr: int, nzs: int,
               cnt: int, dl: int, st: int, window_open: bool, dead_zone: bool) -> None:
    """
    Set the correction delta = theta_BC - theta_LS (state ``dl``) at the end of a sample.

    ``lp[bp:]``: [on, bias_limit, S, bound, A (S n n), a (S n)]; ``ls[rr]`` the
    information R, ``ls[nzs]`` the signals' noise estimators, ``ls[cnt]`` C, ``ls[st]``
    the status (:data:`STATUS`).  theta_LS is ``ls[:n]``.
    """
    nsig = int(lp[bp + 2])
    if lp[bp] < 0.5 or dead_zone:
        for i in range(n):
            ls[dl + i] = 0.0
        ls[st] = 0.0
        return
    if window_open:
        return
    limit = lp[bp + 1]
    ready = lp[bp + 3] > 0.5
    sig2 = np.zeros(nsig)
    for s in range(nsig):
        lev = noise_level(ls, nzs, s)
        if lev < 0.0:
            ready = False
        else:
            sig2[s] = lev * lev
    if not ready:
        for i in range(n):
            ls[dl + i] = 0.0
        ls[st] = 2.0
        return
    ao = bp + 4
    co = ao + nsig * n * n
    c = ls[cnt]
    nm = np.zeros((n, n))
    cv = np.zeros(n)
    for s in range(nsig):
        w = c * sig2[s]
        if w == 0.0:
            continue
        for i in range(n):
            cv[i] += w * lp[co + s * n + i]
            for k in range(n):
                nm[i, k] += w * lp[ao + (s * n + i) * n + k]
    rhs = np.empty(n)
    anything = False
    for i in range(n):
        acc = -cv[i]
        for k in range(n):
            acc += nm[i, k] * ls[k]
        rhs[i] = acc
        anything = anything or acc != 0.0
    if not anything:
        for i in range(n):
            ls[dl + i] = 0.0
        ls[st] = 4.0
        return
    # lambda_max(R^-1 N) < limit  <=>  R - N / limit positive definite.
    test = np.empty((n, n))
    work = np.empty((n, n))
    for i in range(n):
        for k in range(n):
            r = ls[rr + i * n + k]
            test[i, k] = r - nm[i, k] / limit
            work[i, k] = r - nm[i, k]
    if not (positive_definite(test, n) and cholesky_solve(work, rhs, n)):
        for i in range(n):
            ls[dl + i] = 0.0
        ls[st] = 3.0
        return
    for i in range(n):
        ls[dl + i] = rhs[i]
    ls[st] = 1.0
