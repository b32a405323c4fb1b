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
def noise_update(x: np.ndarray, st: np.ndarray, off: int, count: int, dt: float) -> None:
    """Add the sample values ``x`` (count,), ``dt`` after the last sample, to the estimators."""
    for k in range(count):
        b = off + k * NOISE_SIZE
        v = x[k]
        seen = st[b + 4]
        if seen >= 4.0:
            # Times of the last five samples relative to the newest: 0, -h4, ...
            t1 = -dt
            t2 = t1 - st[b + 12]
            t3 = t2 - st[b + 11]
            t4 = t3 - st[b + 10]
            w0 = 1.0 / ((0.0 - t1) * (0.0 - t2) * (0.0 - t3) * (0.0 - t4))
            w1 = 1.0 / ((t1 - 0.0) * (t1 - t2) * (t1 - t3) * (t1 - t4))
            w2 = 1.0 / ((t2 - 0.0) * (t2 - t1) * (t2 - t3) * (t2 - t4))
            w3 = 1.0 / ((t3 - 0.0) * (t3 - t1) * (t3 - t2) * (t3 - t4))
            w4 = 1.0 / ((t4 - 0.0) * (t4 - t1) * (t4 - t2) * (t4 - t3))
            d4 = w0 * v + w1 * st[b + 3] + w2 * st[b + 2] + w3 * st[b + 1] + w4 * st[b]
            d4 /= np.sqrt(w0 * w0 + w1 * w1 + w2 * w2 + w3 * w3 + w4 * w4)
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


def fourth_differences(t: Optional[np.ndarray], values: np.ndarray) -> np.ndarray:
    """
    Return the normalised fourth divided differences d (N - 4, k) of ``values`` (N, k).

    The same differences as :func:`noise_update`, for a whole record at once (offline);
    ``t`` None: equal intervals, (1, -4, 6, -4, 1) / sqrt(70).
    """
    v = np.asarray(values, dtype=float)
    count = v.shape[0] - 4
    if t is None:
        w = np.tile(np.array([1.0, -4.0, 6.0, -4.0, 1.0]) / np.sqrt(70.0), (count, 1))
    else:
        ts = np.asarray(t, dtype=float)
        stamps = np.stack([ts[j:j + count] for j in range(5)], axis=1)
        w = np.ones((count, 5))
        for j in range(5):
            for i in range(5):
                if i != j:
                    w[:, j] /= stamps[:, j] - stamps[:, i]
        w /= np.sqrt(np.sum(w * w, axis=1, keepdims=True))
    return sum(w[:, j, None] * v[j:j + count] for j in range(5))
