# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Segments of a sample stream: gaps, stamp jumps and lost samples, one rule offline and live.

The identifier integrates the filters (35), the observer (15) and the law (21) between
consecutive samples, taking the signals as linear in between.  Across a pause, a clock
jumping forward or a burst of lost samples that is not true: integrating an hour of an
interpolated line drives the estimates anywhere (1e11 ... 1e15 before this rule).

Rule, with h the nominal sample period (given, or the median step of the data):

* a step ``dt > gap_factor * h`` (default 10) is a **segment boundary**: the identifier
  keeps its estimates, and restarts its filters and model outputs from the new sample
  (as at the first sample: p = 0, zhat = z); the law holds the estimates for its
  warm-up again while the filters' transient dies out, then adapts; the trust rule
  (:mod:`.trust`) wants warm-up plus one window of data after the boundary;
* shorter steps are integrated as usual; the samples a step skipped are **lost samples**,
  counted on the sample grid the stamps follow (:class:`StampGrid`), so that stamp
  jitter is not loss: a stamp up to 0.4 h early or late (a driver stamping at
  publication) falls on its grid slot, a skipped slot is one lost sample;
* both are counted (a boundary as a gap, with its length, not as lost samples: a pause
  of an hour lost nothing).

The sample gate (:mod:`.samples`, ``gap`` verdicts) applies the rule, with its nominal
period, to files and live streams alike; :class:`~.guarded.Guard` restarts the
identifier and counts the losses.
"""

from __future__ import annotations

from typing import Optional

import numba
import numpy as np

__all__ = ['DEFAULT_GAP_FACTOR', 'LOST_FACTOR', 'observed_period', 'StampGrid']

DEFAULT_GAP_FACTOR = 10.0
LOST_FACTOR = 1.5


def observed_period(t: np.ndarray) -> Optional[float]:
    """Return the median positive step of the stamps ``t`` (s), or None if there is none."""
    dt = np.diff(np.asarray(t, dtype=float))
    dt = dt[np.isfinite(dt) & (dt > 0)]
    return float(np.median(dt)) if dt.size else None


GRID_ALPHA = 0.02
"""Smallest phase gain of the grid tracker (:class:`StampGrid`): about 100 samples of memory."""
GRID_RETUNE = 0.2
"""The tracker takes the gate's period afresh when its own differs from it by more."""


@numba.njit(cache=True)
def _grid_step(state: np.ndarray, t: float, period: float) -> int:
    """
    Advance the grid tracker ``state`` = [x, v, k] by the stamp ``t``; return samples lost.

    x is the grid time of the last sample, v the grid period, k the stamps tracked.  An
    alpha-beta tracker whose gains are those of a least-squares line through the stamps
    (growing memory) down to GRID_ALPHA (fading memory).
    """
    if state[2] < 1.0 or not (abs(state[1] - period) <= GRID_RETUNE * period):
        state[0] = t
        state[1] = period
        state[2] = 1.0
        return 0
    x, v = state[0], state[1]
    n = max(int(np.floor((t - x) / v + 0.5)), 1)
    r = t - (x + n * v)
    k = state[2] + 1.0
    alpha = max(2.0 * (2.0 * k - 1.0) / (k * (k + 1.0)), GRID_ALPHA)
    beta = max(6.0 / (k * (k + 1.0)), GRID_ALPHA * GRID_ALPHA / (2.0 - GRID_ALPHA))
    state[0] = x + n * v + alpha * r
    state[1] = v + beta * r / n
    state[2] = k
    return n - 1


@numba.njit(cache=True)
def _grid_run(state: np.ndarray, t: np.ndarray, period: float, restart: np.ndarray,
              lost: np.ndarray) -> None:
    for i in range(t.shape[0]):
        if restart[i]:
            state[2] = 0.0
        lost[i] = _grid_step(state, t[i], period)


class StampGrid:
    """
    Lost samples counted on the grid the stamps follow: jitter is not loss.

    A sampled stream's stamps are t_k = t_0 + k h + j_k, j_k the jitter of the stamp
    (when the driver took it).  A step of the stamps over 1.5 h is therefore not proof of
    a loss (two stamps 0.3 h late then early make a step of 1.6 h; +-30 % jitter of a
    100 Hz stream counted 445 of 30000 samples lost that way).  The tracker follows the
    grid (x, h) through the stamps (:func:`_grid_step`: a least-squares line, then a
    fading memory of about 100 samples) and puts each stamp in its grid slot
    round((t - x) / h); slots skipped are lost samples.  A stamp within 0.4 h of its slot
    counts right; a change of the sample rate (the gate's median period moving by more
    than 20 % from the tracker's) starts the grid afresh.  The same compiled step runs
    per sample (live) and over a batch (a file).
    """

    def __init__(self) -> None:
        self.state = np.zeros(3)

    def restart(self) -> None:
        """Start a new grid at the next stamp (a gap, a reset)."""
        self.state[2] = 0.0

    def step(self, t: float, period: float) -> int:
        """Return the samples lost before the stamp ``t`` (s); ``period``: the gate's."""
        return int(_grid_step(self.state, float(t), float(period)))

    def run(self, t: np.ndarray, period: float, restarts=()) -> np.ndarray:
        """Return the samples lost before each stamp of ``t``; a new grid at ``restarts``."""
        t = np.ascontiguousarray(t, dtype=np.float64)
        restart = np.zeros(t.shape[0], dtype=np.bool_)
        idx = [int(i) for i in restarts if 0 <= int(i) < t.shape[0]]
        restart[idx] = True
        lost = np.zeros(t.shape[0], dtype=np.int64)
        _grid_run(self.state, t, float(period), restart, lost)
        return lost
