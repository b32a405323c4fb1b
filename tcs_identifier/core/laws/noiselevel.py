# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
A causal white-noise level of sampled values, for the rls law (relay windows, bias compensation).

The level of each value is estimated from its normalised fourth divided differences

    d_k = sum_j w_j v_{k-j} / sqrt(sum_j w_j^2),   w_j = 1 / prod_{i != j} (t_j - t_i)

over the last five samples: the divided difference annihilates cubics, so a smooth signal
sampled fast contributes about (h omega)^4 of itself (1e-5 at 100 Hz), and for white
noise of standard deviation sigma, var(d_k) = sigma^2 whatever the sample intervals (a
jittered stamp does not count as noise).  With equal intervals the weights are the
binomial (1, -4, 6, -4, 1) / sqrt(70), as in :func:`tcs_identifier.core.noisecheck.noise_levels`
offline.  The median of |d_k| over blocks of ``BLOCK`` samples, times 1.4826, is a
block's level (the median ignores rare steps and kinks); the level is the mean over all
blocks so far.  Until the first block is full (``BLOCK`` + 4 samples, 2 s at 100 Hz) it
is unknown.

State per value (``NOISE_SIZE`` floats): the last four values, the count of samples, the
fill of the block, the number of blocks, the sum of the block medians, the sum of
squares, the last four sample intervals, and the block buffer.
"""

from typing import Optional

import numba
import numpy as np

BLOCK = 200
"""Samples per block of the noise estimator."""

NOISE_SIZE = 13 + BLOCK
"""Floats of the noise estimator per value."""

MAD_TO_STD = 1.4826


@numba.njit(cache=True)
def weights(h1: float, h2: float, h3: float, h4: float, w: np.ndarray) -> None:
    """
    Write into w (5,) the normalised fourth divided difference weights of five samples.

    h1 .. h4 are the intervals from the newest sample back (h1 between the newest and the
    one before); w[0] weighs the newest.  sum w^2 = 1, so white noise of standard deviation
    sigma gives differences of standard deviation sigma.
    """
    t1 = -h1
    t2 = t1 - h2
    t3 = t2 - h3
    t4 = t3 - h4
    w[0] = 1.0 / ((0.0 - t1) * (0.0 - t2) * (0.0 - t3) * (0.0 - t4))
    w[1] = 1.0 / ((t1 - 0.0) * (t1 - t2) * (t1 - t3) * (t1 - t4))
    w[2] = 1.0 / ((t2 - 0.0) * (t2 - t1) * (t2 - t3) * (t2 - t4))
    w[3] = 1.0 / ((t3 - 0.0) * (t3 - t1) * (t3 - t2) * (t3 - t4))
    w[4] = 1.0 / ((t4 - 0.0) * (t4 - t1) * (t4 - t2) * (t4 - t3))
    norm = np.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2] + w[3] * w[3] + w[4] * w[4])
    for j in range(5):
        w[j] /= norm


@numba.njit(cache=True)
def noise_update(x: np.ndarray, st: np.ndarray, off: int, count: int, dt: float) -> None:
    """Add the sample values ``x`` (count,), ``dt`` after the last sample, to the estimators."""
    w = np.empty(5)
    for k in range(count):
        b = off + k * NOISE_SIZE
        v = x[k]
        seen = st[b + 4]
        if seen >= 4.0:
            weights(dt, st[b + 12], st[b + 11], st[b + 10], w)
            d4 = w[0] * v + w[1] * st[b + 3] + w[2] * st[b + 2] + w[3] * st[b + 1] + w[4] * st[b]
            fill = int(st[b + 5])
            st[b + 13 + fill] = abs(d4)
            fill += 1
            if fill == BLOCK:
                st[b + 7] += np.median(st[b + 13:b + 13 + BLOCK])
                st[b + 6] += 1.0
                fill = 0
            st[b + 5] = fill
        st[b] = st[b + 1]
        st[b + 1] = st[b + 2]
        st[b + 2] = st[b + 3]
        st[b + 3] = v
        st[b + 9] = st[b + 10]
        st[b + 10] = st[b + 11]
        st[b + 11] = st[b + 12]
        st[b + 12] = dt
        st[b + 4] = seen + 1.0
        st[b + 8] += v * v


@numba.njit(cache=True)
def noise_level(st: np.ndarray, off: int, k: int) -> float:
    """Return the noise standard deviation of value k; -1 while it is not known yet."""
    b = off + k * NOISE_SIZE
    if st[b + 6] < 1.0:
        return -1.0
    return st[b + 7] / st[b + 6] * MAD_TO_STD


@numba.njit(cache=True)
def running_rms(st: np.ndarray, off: int, k: int) -> float:
    """Return the RMS of value k over all its samples so far (0 before the first)."""
    b = off + k * NOISE_SIZE
    if st[b + 4] < 1.0:
        return 0.0
    return np.sqrt(st[b + 8] / st[b + 4])


@numba.njit(cache=True)
def _divided(t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Return the normalised fourth divided differences of ``v`` (N, k) at stamps ``t``."""
    count = v.shape[0] - 4
    out = np.empty((count, v.shape[1]))
    w = np.empty(5)
    for r in range(count):
        e = r + 4
        weights(t[e] - t[e - 1], t[e - 1] - t[e - 2], t[e - 2] - t[e - 3], t[e - 3] - t[e - 4],
                w)
        for c in range(v.shape[1]):
            acc = 0.0
            for j in range(5):
                acc += w[j] * v[e - j, c]
            out[r, c] = acc
    return out


def fourth_differences(t: Optional[np.ndarray], values: np.ndarray) -> np.ndarray:
    """
    Return the normalised fourth divided differences d (N - 4, k) of ``values`` (N, k).

    The differences of :func:`noise_update` (:func:`weights`), for a whole record at once
    (offline); ``t`` None: equal intervals, (1, -4, 6, -4, 1) / sqrt(70).
    """
    v = np.ascontiguousarray(values, dtype=float)
    if t is None:
        t = np.arange(v.shape[0], dtype=float)
    return _divided(np.ascontiguousarray(t, dtype=float), v)
