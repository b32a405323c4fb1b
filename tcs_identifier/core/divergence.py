# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Divergence of the law: detected, adaptation stopped, the last good estimates restored.

The gradient law (21) is stable in continuous time for any gains (Theorem 4), but its
discrete realisation is not: a gain far above what the sample period resolves (say
``--gamma 1000`` at 100 Hz), a power window shorter than the signals' periods, or a
model that does not describe the data make the estimates grow without bound, and the
numbers that come out (1e21 ... 1e150, then inf and NaN) must never be shown as results.

:class:`DivergenceGuard` watches, after each processed sample or batch,

* that every estimate thetahat, model output zhat and prediction error e = zhat - z is
  finite;
* that no estimate exceeds :data:`THETA_MAX` in magnitude;
* that no prediction error exceeds :data:`ERROR_RATIO` times the largest magnitude of
  its measured output z so far (the observer (15) keeps |e| of the order of |z| while the
  law is stable; a thousandfold excess means zhat ran away).

On the first violation it reports one line; the caller stops adaptation for that model
(estimates held) and restores :meth:`DivergenceGuard.last_good`: the newest estimates
observed at least ``lag`` seconds before the violation (the ones just before it are
already on the way out).  The trust rule then marks every parameter ``n/a (diverged)``.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
from typing import Optional

import numpy as np

__all__ = ['DivergenceGuard', 'ERROR_RATIO', 'THETA_MAX']

THETA_MAX = 1e12
"""Largest magnitude of a model-parameter estimate before it counts as diverged."""

ERROR_RATIO = 1e3
"""Largest |e_o| / max |z_o| before the model output counts as diverged."""

_FLOOR = 1e-12


class DivergenceGuard:
    """
    Check estimates, outputs and errors for divergence; keep recent good estimates.

    ``theta0`` are the initial estimates (restored if the law diverges before ``lag``
    seconds of good data), ``names`` the parameter names and ``outputs`` the equation
    names (for the message).
    """

    def __init__(self, theta0: Sequence[float], names: Sequence[str], outputs: Sequence[str],
                 lag: float = 1.0, ratio: float = ERROR_RATIO, theta_max: float = THETA_MAX):
        self.theta0 = np.array(theta0, dtype=float)
        self.names = tuple(names)
        self.outputs = tuple(outputs)
        self.lag = float(lag)
        self.ratio = float(ratio)
        self.theta_max = float(theta_max)
        self.clear()

    def clear(self) -> None:
        """Forget the output scale, the kept estimates and any divergence."""
        self.scale = np.full(len(self.outputs), _FLOOR)
        self._good: deque[tuple[float, np.ndarray]] = deque()
        self.t_bad: Optional[float] = None
        self.reason: Optional[str] = None

    @property
    def diverged(self) -> bool:
        """Return True once a divergence was seen (until :meth:`clear`)."""
        return self.reason is not None

    def observe(self, t: np.ndarray, theta: np.ndarray, zhat: np.ndarray,
                errors: np.ndarray) -> Optional[int]:
        """
        Check rows of stamps (K,), estimates (K, n), outputs and errors (K, m).

        Returns None if every row is healthy (the rows are then kept as good), else the
        index of the first bad row; :attr:`reason` and :attr:`t_bad` say what and when.
        Rows after a divergence are not looked at.
        """
        if self.diverged:
            return 0
        if len(t) == 1 and self._healthy_row(float(t[0]), np.asarray(theta[0]).tolist(),
                                             np.asarray(zhat[0]).tolist(),
                                             np.asarray(errors[0]).tolist()):
            return None             # the live path: one row, checked without numpy
        t = np.asarray(t, dtype=float).reshape(-1)
        if not t.shape[0]:
            return None
        theta = np.asarray(theta, dtype=float).reshape(t.shape[0], -1)
        zhat = np.asarray(zhat, dtype=float).reshape(t.shape[0], -1)
        errors = np.asarray(errors, dtype=float).reshape(t.shape[0], -1)
        with np.errstate(all='ignore'):
            z = np.abs(zhat - errors)
            scale = np.maximum(np.maximum.accumulate(np.where(np.isfinite(z), z, 0.0), axis=0),
                               self.scale[None, :])
            finite = (np.isfinite(theta).all(axis=1) & np.isfinite(zhat).all(axis=1)
                      & np.isfinite(errors).all(axis=1))
            big = np.abs(theta) > self.theta_max
            runaway = np.abs(errors) > self.ratio * scale
        bad = ~finite | big.any(axis=1) | runaway.any(axis=1)
        if not bad.any():
            self.scale = scale[-1].copy()
            self._keep(t, theta)
            return None
        k = int(np.argmax(bad))
        if k:
            self._keep(t[:k], theta[:k])
        self.t_bad = float(t[k])
        if not finite[k]:
            self.reason = 'an estimate, model output or prediction error is not finite'
        elif big[k].any():
            i = int(np.argmax(big[k]))
            self.reason = '|%s| = %.3g exceeds %.3g' % (self.names[i], abs(theta[k, i]),
                                                        self.theta_max)
        else:
            o = int(np.argmax(runaway[k] / np.maximum(scale[k], _FLOOR)))
            self.reason = ('prediction error of %s = %.3g, over %.0f times the largest '
                           '|output| so far (%.3g)' % (self.outputs[o], errors[k, o],
                                                       self.ratio, scale[k, o]))
        return k

    def _healthy_row(self, t: float, theta, zhat, errors) -> bool:
        """Check one row in plain Python; keep it if healthy (False: let numpy say why)."""
        limit = self.theta_max
        for x in theta:
            if not (abs(x) <= limit):
                return False
        scale = self.scale
        new = scale.copy()
        for o, (zh, e) in enumerate(zip(zhat, errors)):
            z = abs(zh - e)
            if not (z == z and abs(e) <= self.ratio * max(scale[o], z)):
                return False
            if z > new[o]:
                new[o] = z
        self.scale = new
        good = self._good
        if not good or t - good[-1][0] >= self.lag / 4.0:
            good.append((t, np.array(theta, dtype=float)))
            while len(good) > 2 and good[1][0] <= t - self.lag:
                good.popleft()
        return True

    def _keep(self, t: np.ndarray, theta: np.ndarray) -> None:
        """Keep rows about lag / 4 apart, reaching at least ``lag`` back from the newest."""
        good = self._good
        step = self.lag / 4.0
        last = good[-1][0] if good else -np.inf
        lo = int(np.searchsorted(t, t[-1] - 2.0 * self.lag))
        start = max(last + step, float(t[lo]))
        if start <= t[-1]:
            rows = np.unique(np.searchsorted(t, np.arange(start, t[-1] + step, step)))
            for i in rows[rows < t.shape[0]]:
                good.append((float(t[i]), theta[i].copy()))
        while len(good) > 2 and good[1][0] <= t[-1] - self.lag:
            good.popleft()

    def last_good(self) -> np.ndarray:
        """Return the newest kept estimates at least ``lag`` s before the divergence."""
        t_bad = self.t_bad if self.t_bad is not None else np.inf
        best = None
        for t, theta in self._good:
            if t <= t_bad - self.lag:
                best = theta
        if best is None:
            best = self._good[0][1] if self._good else self.theta0
        return best.copy()
