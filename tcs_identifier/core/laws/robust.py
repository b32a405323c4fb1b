# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Robust modifications shared by every adaptation law: leakage, dead zone, projection.

Under measurement noise and poor excitation an adaptive law can drift (the classic
parameter drift of Ioannou & Sun, ch. 8).  Three standard modifications, selectable
for every law through its options (docs/laws.md), bound the estimates:

- sigma-modification (leakage) towards the initial estimates theta_ref,

      thetahat_i' = (law) - Gamma_i sigma_i P_i (thetahat_i - theta_ref_i),

  with P_i the regressor power, so that sigma is scale-free.  ``fixed``: sigma_i =
  sigma always (biases the noise-free estimates by about sigma relative);
  ``switching``: sigma_i = sigma clip(u_i - 1, 0, 1), u_i the distance from the centre
  of the parameter's box in half-widths, i.e. no leakage inside the box [lo, hi]
  (the model file's ``bounds``, else theta_ref +- ``sigma_bound`` if that is > 0, else
  no box and no leakage: a default box would encode a scale), full leakage beyond twice
  its half-width (Ioannou's switching-sigma, per parameter);
- dead zone on the prediction error: the law adapts on e - clip(e, -d, d) with
  d = ``dead_zone`` times the running RMS of the output (continuous, so Heun's step
  stays second order);
- projection onto the box [lo, hi] of the model file's ``bounds``: each estimate is
  clipped after each step (the orthogonal projection of a diagonal-gain law onto a
  box).

These helpers are numba functions the laws' piece functions call.
"""

import numba
import numpy as np

from .base import boolean, choice, Option, real

SIGMA_OFF = 0
SIGMA_FIXED = 1
SIGMA_SWITCHING = 2
SIGMA_MODES = {'off': SIGMA_OFF, 'fixed': SIGMA_FIXED, 'switching': SIGMA_SWITCHING}


@numba.njit(cache=True)
def dead_zone(e: float, d: float) -> float:
    """Return e with the band [-d, d] removed (continuous dead zone)."""
    if e > d:
        return e - d
    if e < -d:
        return e + d
    return 0.0


@numba.njit(cache=True)
def leakage(theta_i: float, lo_i: float, hi_i: float, mode: int, sigma: float) -> float:
    """Return the leakage sigma_i of one estimate (see module docstring)."""
    if mode == SIGMA_FIXED:
        return sigma
    if mode == SIGMA_SWITCHING:
        if not (np.isfinite(lo_i) and np.isfinite(hi_i)):
            return 0.0      # no box (no bounds, sigma_bound 0): no switching leakage
        half = 0.5 * (hi_i - lo_i)
        if not half > 0.0:
            return sigma
        u = abs(theta_i - 0.5 * (hi_i + lo_i)) / half
        return sigma * min(max(u - 1.0, 0.0), 1.0)
    return 0.0


@numba.njit(cache=True)
def column_power(p: np.ndarray, i: int) -> float:
    """Return sum_o p[o, i]^2, the instantaneous power of regressor i over the outputs."""
    acc = 0.0
    for o in range(p.shape[0]):
        acc += p[o, i] * p[o, i]
    return acc


@numba.njit(cache=True)
def project(theta: np.ndarray, n: int, lo: np.ndarray, hi: np.ndarray) -> None:
    """Clip theta[:n] into [lo, hi] in place."""
    for i in range(n):
        if theta[i] < lo[i]:
            theta[i] = lo[i]
        elif theta[i] > hi[i]:
            theta[i] = hi[i]


ROBUST_OPTIONS = (
    Option('sigma_mode', 'switching', choice(*SIGMA_MODES),
           "Leakage (sigma-modification): 'off', 'fixed' (always on; biases noise-free "
           "estimates by about sigma) or 'switching' (only outside the parameter box).",
           str, choices=tuple(SIGMA_MODES)),
    real('sigma', 0.1, 'Leakage sigma (>= 0), relative to the regressor power (scale-free).'),
    real('sigma_bound', 0.0, 'Half-width of the box theta_ref +- sigma_bound outside which '
         'switching leakage acts, for parameters without model-file bounds (>= 0; 0: no '
         'box, so no switching leakage, for them).'),
    real('dead_zone', 0.0, 'Dead zone on the prediction error, as a fraction of the running '
         'RMS of the output (>= 0; 0: off).'),
    Option('projection', True, boolean,
           'Clip the estimates into the bounds of the model file (no effect without bounds).',
           bool),
)
"""The options of the robust modifications, declared by every law."""


def robust_params(opts, theta_ref: np.ndarray, lower: np.ndarray,
                  upper: np.ndarray) -> np.ndarray:
    """
    Return the robust part of a law's parameter array.

    [sigma_mode, sigma, dead_zone, theta_ref (n), box_lo (n), box_hi (n), proj_lo (n),
    proj_hi (n)].
    The switching box is [lower, upper] where the model gives bounds, else theta_ref +-
    ``sigma_bound``; the projection box is [lower, upper] (infinite without bounds) when
    ``projection`` is on.
    """
    ref = np.asarray(theta_ref, dtype=float)
    lo = np.asarray(lower, dtype=float)
    hi = np.asarray(upper, dtype=float)
    b = float(opts['sigma_bound'])
    if b > 0.0:
        box_lo = np.where(np.isfinite(lo), lo, ref - b)
        box_hi = np.where(np.isfinite(hi), hi, ref + b)
    else:   # no box where the model gives no bounds: switching leakage off there
        box_lo, box_hi = lo.copy(), hi.copy()
    inf = np.full(ref.shape, np.inf)
    plo, phi = (lo, hi) if opts['projection'] else (-inf, inf)
    return np.concatenate([[float(SIGMA_MODES[opts['sigma_mode']]), float(opts['sigma']),
                            float(opts['dead_zone'])], ref, box_lo, box_hi, plo, phi])
