# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Clean relay windows for the rls law: a live noise level, window events, nuisance terms.

Under measurement noise the relay ``sign(arg)`` (eq 38's u = |x1| sign(x2) in model
(41)) is wrong wherever |arg| lies inside the noise band, and the filters carrying u
carry the error on (docs/laws.md, "The (41) relay bias").  The rls law therefore uses,
for every equation o whose regression contains a ``sign`` (:mod:`..relays`), only the
pieces of *clean windows*: maximal runs of pieces with |arg| >= ``relay_band`` times
the noise level of arg at both ends.  Inside a window sign(arg) is right, so the
error carried in from before is a free response of the filter cascade,
sum_j c_j tau^k_j e^{-mu_j tau} (tau since the window opened): nuisance parameters
c_j, appended to the regression when the window opens and eliminated when it closes
(Schur complement of the information matrix; thetahat keeps its value).

The noise level of each switching argument is the causal estimate of :mod:`.noiselevel`
(fourth divided differences, block medians; unknown for the first ``BLOCK`` + 4
samples, when the plain regression is used).  A level at or below ``relay_floor``
times the argument's running RMS counts as noise-free (a smooth signal's fourth
difference is (h omega)^4 of it, about 1e-5 at 100 Hz): then nothing changes, and the
law's step is exactly the plain one.
"""

import numba
import numpy as np

from .noiselevel import noise_level, running_rms


@numba.njit(cache=True)
def threshold(st: np.ndarray, off: int, k: int, band: float, floor: float) -> float:
    """
    Return band x the noise level of switching argument k; 0 if noise-free, -1 if unknown.

    Noise-free: the level is at most ``floor`` times the argument's running RMS.
    """
    level = noise_level(st, off, k)
    if level < 0.0:
        return -1.0
    rms = running_rms(st, off, k)
    if not level > floor * rms:
        return 0.0
    return band * level


@numba.njit(cache=True)
def nuisance(tau: float, poles: np.ndarray, powers: np.ndarray, j0: int, count: int,
             out: np.ndarray, at: int) -> None:
    """Write the nuisance terms tau^k e^{-mu tau} of terms j0 .. j0+count into out[at:]."""
    for j in range(count):
        v = np.exp(-poles[j0 + j] * tau)
        for _ in range(int(powers[j0 + j])):
            v *= tau
        out[at + j] = v


@numba.njit(cache=True)
def gather(ls: np.ndarray, rr: int, rtc: int, rcc: int, n: int, nk: int) -> np.ndarray:
    """Return the augmented information matrix [[R, R_tc], [R_tc^T, R_cc]] from the state."""
    d = n + nk
    f = np.empty((d, d))
    for i in range(n):
        for k in range(n):
            f[i, k] = ls[rr + i * n + k]
        for k in range(nk):
            f[i, n + k] = ls[rtc + i * nk + k]
            f[n + k, i] = ls[rtc + i * nk + k]
    for i in range(nk):
        for k in range(nk):
            f[n + i, n + k] = ls[rcc + i * nk + k]
    return f


@numba.njit(cache=True)
def scatter(f: np.ndarray, ls: np.ndarray, rr: int, rtc: int, rcc: int, n: int,
            nk: int) -> None:
    """Store the augmented information matrix ``f`` back into the state (inverse of gather)."""
    for i in range(n):
        for k in range(n):
            ls[rr + i * n + k] = f[i, k]
        for k in range(nk):
            ls[rtc + i * nk + k] = f[i, n + k]
    for i in range(nk):
        for k in range(nk):
            ls[rcc + i * nk + k] = f[n + i, n + k]


@numba.njit(cache=True)
def eliminate(f: np.ndarray, n: int, j0: int, count: int, r0: float) -> None:
    """
    Eliminate nuisance terms j0 .. j0+count from ``f`` (Schur complement), in place.

    The remaining rows and columns get F_rest - F_rj F_jj^-1 F_jr; the eliminated block
    is left closed: F_jj = r0 I, no coupling.
    """
    d = f.shape[0]
    a = n + j0
    fjj = np.empty((count, count))
    for i in range(count):
        for k in range(count):
            fjj[i, k] = f[a + i, a + k]
    inv = np.linalg.inv(fjj)
    coup = np.empty((d, count))
    for r in range(d):
        for k in range(count):
            acc = 0.0
            for i in range(count):
                acc += f[r, a + i] * inv[i, k]
            coup[r, k] = acc
    for r in range(d):
        if a <= r < a + count:
            continue
        for s in range(d):
            if a <= s < a + count:
                continue
            acc = 0.0
            for k in range(count):
                acc += coup[r, k] * f[a + k, s]
            f[r, s] -= acc
    for r in range(d):
        for k in range(count):
            f[r, a + k] = 0.0
            f[a + k, r] = 0.0
    for k in range(count):
        f[a + k, a + k] = r0
