# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Small dense linear algebra for the numba law steps (Cholesky; no allocation)."""

import numba
import numpy as np


@numba.njit(cache=True)
def positive_definite(a: np.ndarray, n: int) -> bool:
    """Return True if the symmetric a[:n, :n] is positive definite (Cholesky; a destroyed)."""
    for j in range(n):
        s = a[j, j]
        for k in range(j):
            s -= a[j, k] * a[j, k]
        if not s > 0.0:
            return False
        d = np.sqrt(s)
        a[j, j] = d
        for i in range(j + 1, n):
            s = a[i, j]
            for k in range(j):
                s -= a[i, k] * a[j, k]
            a[i, j] = s / d
    return True


@numba.njit(cache=True)
def cholesky_solve(a: np.ndarray, b: np.ndarray, n: int) -> bool:
    """Solve a x = b in place (b becomes x) for symmetric positive-definite a; a is destroyed."""
    if not positive_definite(a, n):
        return False
    for i in range(n):
        s = b[i]
        for k in range(i):
            s -= a[i, k] * b[k]
        b[i] = s / a[i, i]
    for i in range(n - 1, -1, -1):
        s = b[i]
        for k in range(i + 1, n):
            s -= a[k, i] * b[k]
        b[i] = s / a[i, i]
    return True
