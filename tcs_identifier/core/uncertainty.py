# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Standard deviations of the estimates, for model and physical parameters.

A law that can say how uncertain its estimates are implements ``covariance(state)``
returning Cov(thetahat) (n, n), or None when it cannot yet (the RLS law: the
covariance R^-1 M R^-1 of its batch means, :mod:`.laws.rls`).  The gradient laws do
not: their estimate is not a least-squares solution, its error under noise depends on
the gains and on how the estimate wanders, and no formula from the state bounds it;
they report None (docs/laws.md, "Uncertainty").

Physical parameters get the delta method through the model's physical map f:
Cov(f(thetahat)) = J Cov(thetahat) J^T, J = df/dtheta by central differences of the
compiled map (``Identifier.physical``).
"""

from typing import Callable, Optional, Tuple

import numpy as np


def jacobian(f: Callable[[np.ndarray], np.ndarray], theta: np.ndarray) -> np.ndarray:
    """Return df/dtheta (k, n) by central differences, steps 1e-6 max(|theta_i|, 1)."""
    theta = np.asarray(theta, dtype=float)
    n = theta.shape[0]
    step = 1e-6 * np.maximum(np.abs(theta), 1.0)
    rows = np.repeat(theta[None, :], 2 * n, axis=0)
    for i in range(n):
        rows[2 * i, i] += step[i]
        rows[2 * i + 1, i] -= step[i]
    with np.errstate(all='ignore'):
        vals = f(rows)
    return ((vals[0::2] - vals[1::2]) / (2.0 * step[:, None])).T


def standard_deviations(cov: Optional[np.ndarray], f: Callable[[np.ndarray], np.ndarray],
                        theta: np.ndarray) -> Tuple[Optional[np.ndarray], Optional[np.ndarray]]:
    """Return (std of theta, std of f(theta)) from Cov(theta), or (None, None) without one."""
    if cov is None or not np.all(np.isfinite(cov)):
        return None, None
    d = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    j = jacobian(f, theta)
    with np.errstate(all='ignore'):
        cp = j @ cov @ j.T
    return d, np.sqrt(np.clip(np.diag(cp), 0.0, None))
