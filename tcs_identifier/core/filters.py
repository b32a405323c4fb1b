# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
First-order filters p' = -mu p + s (eq 35) stepped exactly between samples.

Between two samples the identifier knows the filter input only at the segment ends; it
takes the input as linear in time in between (first-order hold).  For that input the
filter has the exact solution

    p_b = E p_a + c0 s_a + c1 s_b,   E = exp(-mu h),
    c1 = (mu h - 1 + E) / (mu^2 h),  c0 = (1 - E) / mu - c1,

so the discrete filter adds no error of its own: what is left is the interpolation of
the measured signals (second order in h).  A zero-order hold (s held at s_a) would
add a first-order error, which biases the estimates (method notes, "the hold matters").
"""

from typing import Tuple

import numba
import numpy as np


@numba.njit(cache=True)
def foh_coefficients(mu: float, h: float) -> Tuple[float, float, float]:
    """Return (E, c0, c1) of the exact first-order-hold step of p' = -mu p + s."""
    x = mu * h
    if x < 1e-2:
        # Series: avoids the cancellation in (x - 1 + e^-x) for small x.
        e = np.exp(-x)
        c1 = h * (0.5 - x / 6.0 + x * x / 24.0 - x * x * x / 120.0 + x ** 4 / 720.0)
        c0 = h * (0.5 - x / 3.0 + x * x / 8.0 - x * x * x / 30.0 + x ** 4 / 144.0)
        return e, c0, c1
    e = np.exp(-x)
    one_minus_e = -np.expm1(-x)
    c1 = (x - one_minus_e) / (mu * x)
    c0 = one_minus_e / mu - c1
    return e, c0, c1


@numba.njit(cache=True)
def foh_filter(s: np.ndarray, mu: float, h: float, first: float) -> np.ndarray:
    """Return p at the samples of p' = -mu p + s, s linear between samples h apart, p_0 = first."""
    e, c0, c1 = foh_coefficients(mu, h)
    out = np.empty(s.shape[0])
    out[0] = first
    for k in range(s.shape[0] - 1):
        out[k + 1] = e * out[k] + c0 * s[k] + c1 * s[k + 1]
    return out
