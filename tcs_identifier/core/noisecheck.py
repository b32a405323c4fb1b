# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
How much measurement noise biases the estimates: noise level per signal and a SIMEX check.

Noise in the regressors biases every least-squares-like estimate (errors in variables),
and neither the prediction error nor a standard deviation shows it.  This module
measures it on the recorded data by simulation-extrapolation (SIMEX, Cook & Stefanski
1994), offline:

1. the white-noise level sigma_s of each measured signal, from its normalised fourth
   divided differences (var = sigma^2 for white n whatever the intervals; a smooth
   signal sampled fast contributes (h omega)^4, negligible; :mod:`.laws.noiselevel`)
   with a median-absolute-deviation estimate, so that rare steps (a PRBS input) do not
   count;
2. the identification re-run ``repeats`` times on the data with fresh noise of the same
   levels added: the noise variance doubles, so the mean change of the estimates is the
   bias that the noise already in the data causes (first order in sigma^2).

The same module checks the sampling: the estimates from every second and every fourth
sample against those from all give the error the sampling leaves
(:func:`sampling_bias`), and the estimates with every step of a held signal moved to
the other end of its sample interval give the error of step times the samples cannot
show (:func:`step_timing`).  ``tcs-identify`` runs both after the identification and flags
parameters whose estimated bias exceeds 0.5 % (``settled_reasons`` reasons
``noise_bias`` and ``sampling``, docs/laws.md).  It changes no estimate: live, from a
bag and from a CSV the estimates stay the core's.
"""

from typing import Callable, Optional

import numpy as np

from .laws.noiselevel import fourth_differences, MAD_TO_STD


def noise_levels(values: np.ndarray, t: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Return the white-noise standard deviation of each column of ``values`` (N, k).

    ``t``: the stamps, for unequal intervals (fourth divided differences,
    :func:`.laws.noiselevel.fourth_differences`); None: equal intervals.
    """
    v = np.asarray(values, dtype=float)
    if v.shape[0] < 9:
        return np.zeros(v.shape[1])
    d4 = fourth_differences(t, v)
    return np.median(np.abs(d4 - np.median(d4, axis=0)), axis=0) * MAD_TO_STD


def noise_bias(run: Callable[[np.ndarray], np.ndarray], values: np.ndarray,
               base: np.ndarray, levels: Optional[np.ndarray] = None, repeats: int = 2,
               seed: int = 0) -> Optional[np.ndarray]:
    """
    Return the SIMEX estimate of the noise-induced bias of the estimates ``base``, or None.

    ``run`` maps an (N, k) array of samples to the final physical estimates; ``base`` is
    ``run(values)``.  None when no signal carries measurable noise (``levels`` all zero).
    """
    v = np.asarray(values, dtype=float)
    levels = noise_levels(v) if levels is None else np.asarray(levels, dtype=float)
    if not np.any(levels > 0):
        return None
    rng = np.random.default_rng(seed)
    more = [run(v + rng.standard_normal(v.shape) * levels) for _ in range(repeats)]
    return np.mean(more, axis=0) - base


def sampling_bias(run: Callable[[np.ndarray, np.ndarray], np.ndarray], t: np.ndarray,
                  values: np.ndarray, base: np.ndarray) -> Optional[np.ndarray]:
    """
    Return the sampling error of the estimates ``base`` = ``run(t, values)`` (Richardson).

    With d1 and d2 the changes of the estimates from every sample to every second, and
    from every second to every fourth, an error of order p in the sample interval h
    gives d2 = 2^p d1 and an error at the full rate of d1 / (2^p - 1).  Where d2 / d1
    shows an order above 1 (ratio >= 3), the error is d1 / (ratio - 1); otherwise
    (first order, a step the data sample as a ramp or a noisy input whose holds are no
    longer seen; or no clear order) it is taken as d1 itself, the conservative
    choice.  None for fewer than 40 samples.
    """
    if t.shape[0] < 40:
        return None
    half = run(t[::2], values[::2])
    quarter = run(t[::4], values[::4])
    d1 = half - base
    d2 = quarter - half
    with np.errstate(all='ignore'):
        ratio = d2 / d1
    high = np.isfinite(ratio) & (ratio >= 3.0)
    return np.where(high, d1 / np.where(high, ratio - 1.0, 1.0), d1)


def step_timing(run: Callable[[np.ndarray, np.ndarray], np.ndarray], t: np.ndarray,
                values: np.ndarray, base: np.ndarray,
                fixed: Optional[np.ndarray] = None) -> Optional[np.ndarray]:
    """
    Return how much the estimates ``base`` = ``run(t, values)`` move with every step moved.

    A signal held constant that jumps at sample k (v[k-2] == v[k-1] != v[k]) jumped at an
    unknown time between samples k-1 and k; the identifier takes the jump at sample k
    (``auto``/``hold`` interpolation) or as a ramp (``linear``).  Re-running with each
    such jump put at sample k-1 instead gives the other end of what the data allow: the
    error of a step timing the samples cannot show (first order in h, and not halved by
    sampling twice as slow, so :func:`sampling_bias` can miss it).  ``fixed`` (per
    column, True) marks signals declared ``hold``, whose jumps are at the samples: they
    are left alone.  None when no other signal jumps after a hold.
    """
    v = np.asarray(values, dtype=float)
    if v.shape[0] < 3:
        return None
    jump = (v[1:-1] == v[:-2]) & (v[2:] != v[1:-1])
    if fixed is not None:
        jump &= ~np.asarray(fixed, dtype=bool)[None, :]
    if not jump.any():
        return None
    rows, cols = np.nonzero(jump)
    moved = v.copy()
    moved[rows + 1, cols] = v[rows + 2, cols]
    return run(t, moved) - base
