# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Time windows of the analysis: the analysed span and sliding windows of length T.

Every part of the analysis states the span [t0, t1] of data it used (``span``) and, for
the excitation-constancy condition (8), the window length T over which averages are taken.
Integrals are trapezoidal over the samples (non-uniform stamps allowed).
"""

from dataclasses import dataclass
import math

import numpy as np

MAX_WINDOW_POSITIONS = 400   # sliding windows evaluated (evenly spaced starts)


class AnalysisError(ValueError):
    """The data cannot be analysed as asked (too short for the window, ...): one line."""


@dataclass
class Span:
    """The analysed part of the data: samples ``lo:hi`` with t0 = t[lo], t1 = t[hi - 1]."""

    lo: int
    hi: int
    t0: float
    t1: float
    window: float     # T of (8)

    def as_dict(self) -> dict:
        return {'t0': self.t0, 't1': self.t1, 'T': self.window}


def choose_span(t: np.ndarray, window: float, t0=None) -> Span:
    """
    Pick the analysed span, from ``t0`` to the end.

    ``t0`` defaults to one window after the first sample (leaving out the start-up
    transient); the span must hold at least one window.
    """
    if t.shape[0] < 2:
        raise AnalysisError('the data hold %d sample(s); at least two are needed' % t.shape[0])
    if not window > 0:
        raise AnalysisError('--window must be > 0, got %r' % window)
    if t0 is not None and not math.isfinite(t0):
        raise AnalysisError('--t0 must be a finite time [s], got %r' % t0)
    first, last = float(t[0]), float(t[-1])
    start = first + window if t0 is None else float(t0)
    if t0 is None and last - start < window:
        start = first          # short record: analyse all of it (said in the output)
    if last - start < window * (1 - 1e-9):
        raise AnalysisError(
            'the data span %.6g s (t = %.6g .. %.6g); from t0 = %.6g it holds %.6g s, less '
            'than one window of %.6g s: give a shorter --window or an earlier --t0'
            % (last - first, first, last, start, max(last - start, 0.0), window))
    lo = int(np.searchsorted(t, start - 1e-12))
    return Span(lo, t.shape[0], float(t[lo]), last, float(window))


def cumulative(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """Trapezoidal running integral of f (first axis = samples), 0 at t[0]."""
    h = np.diff(t).reshape((-1,) + (1,) * (f.ndim - 1))
    steps = 0.5 * h * (f[1:] + f[:-1])
    return np.concatenate([np.zeros((1,) + f.shape[1:]), np.cumsum(steps, axis=0)])


def sliding_means(t: np.ndarray, f: np.ndarray, window: float):
    """
    Means (1/T) int_tau^{tau+T} f dt over windows inside [t[0], t[-1]].

    Returns (starts, means) for at most :data:`MAX_WINDOW_POSITIONS` evenly spaced starts
    tau (the last window ends at t[-1]).
    """
    c = cumulative(t, f)
    last = t[-1] - window
    count = max(1, min(MAX_WINDOW_POSITIONS, t.shape[0]))
    starts = np.linspace(t[0], max(last, t[0]), count)
    flat = c.reshape(c.shape[0], -1)
    a = np.stack([np.interp(starts, t, flat[:, j]) for j in range(flat.shape[1])], axis=1)
    b = np.stack([np.interp(starts + window, t, flat[:, j]) for j in range(flat.shape[1])],
                 axis=1)
    means = ((b - a) / window).reshape((count,) + f.shape[1:])
    return starts, means


def mean_over(t: np.ndarray, f: np.ndarray) -> np.ndarray:
    """(1/(t1 - t0)) int f dt over the whole of t (trapezoidal)."""
    return cumulative(t, f)[-1] / (t[-1] - t[0])
