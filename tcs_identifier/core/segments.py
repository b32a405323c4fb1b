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
* a step ``1.5 h < dt <= gap_factor * h`` is integrated as usual, and counts
  ``round(dt / h) - 1`` **lost samples**;
* both are counted (a boundary as a gap, with its length, not as lost samples: a pause
  of an hour lost nothing).

:func:`find_segments` applies the rule to the stamps of a file; :class:`StepClassifier`
to one stamp at a time (the live node), with the period taken from the first steps.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Optional

import numpy as np

__all__ = ['DEFAULT_GAP_FACTOR', 'find_segments', 'LOST_FACTOR', 'observed_period',
           'Segments', 'StepClassifier', 'Step']

DEFAULT_GAP_FACTOR = 10.0
LOST_FACTOR = 1.5
_PERIOD_STEPS = 32


def observed_period(t: np.ndarray) -> Optional[float]:
    """Return the median positive step of the stamps ``t`` (s), or None if there is none."""
    dt = np.diff(np.asarray(t, dtype=float))
    dt = dt[np.isfinite(dt) & (dt > 0)]
    return float(np.median(dt)) if dt.size else None


def lost_in_step(dt: float, period: float) -> int:
    """Return the samples a step of ``dt`` s lost at the nominal ``period``."""
    if not dt > LOST_FACTOR * period:
        return 0
    return max(int(round(dt / period)) - 1, 1)


@dataclass
class Segments:
    """Where a stream restarts: ``starts`` (sample indices, 0 first) and what was lost."""

    period: Optional[float]
    starts: list[int]
    lost: int
    gap_steps: list[float]  # the step (s) before each start after the first


def find_segments(t: np.ndarray, gap_factor: float = DEFAULT_GAP_FACTOR,
                  period: Optional[float] = None) -> Segments:
    """Apply the module's rule to increasing stamps ``t`` (s); ``period`` None: observed."""
    t = np.asarray(t, dtype=float)
    h = period if period is not None else observed_period(t)
    if h is None or t.shape[0] < 2:
        return Segments(h, [0] if t.shape[0] else [], 0, [])
    dt = np.diff(t)
    with np.errstate(invalid='ignore'):
        jump = dt > gap_factor * h
        slow = (dt > LOST_FACTOR * h) & ~jump
    lost = int(np.sum(np.maximum(np.rint(dt[slow] / h) - 1, 1))) if slow.any() else 0
    idx = np.nonzero(jump)[0]
    return Segments(h, [0] + (idx + 1).tolist(), lost, dt[idx].tolist())


@dataclass
class Step:
    """What :meth:`StepClassifier.step` found about one stamp."""

    boundary: bool
    lost: int
    dt: float


class StepClassifier:
    """
    The rule of the module, one stamp at a time (for the live node).

    Until ``_PERIOD_STEPS`` steps were seen (or a ``period`` is given) the period is the
    median of the steps so far; a step is only a boundary once at least 4 steps set the
    period (a pause in the first few samples restarts nothing: there is nothing to keep).
    """

    def __init__(self, gap_factor: float = DEFAULT_GAP_FACTOR,
                 period: Optional[float] = None):
        if not (gap_factor > LOST_FACTOR and math.isfinite(gap_factor)):
            raise ValueError('gap_factor must be a number > %g, got %r'
                             % (LOST_FACTOR, gap_factor))
        self.gap_factor = float(gap_factor)
        self.given = period
        self.clear()

    def clear(self) -> None:
        """Forget the last stamp and the period (not a given period)."""
        self.last: Optional[float] = None
        self._steps: list[float] = []
        self.period: Optional[float] = self.given

    def step(self, t: float) -> Step:
        """Classify the step to stamp ``t`` (s, increasing) and take ``t`` as the last."""
        last, self.last = self.last, float(t)
        if last is None:
            return Step(False, 0, 0.0)
        dt = self.last - last
        h = self.period
        if h is None or (self.given is None and len(self._steps) < 4):
            self._learn(dt)
            return Step(False, 0, dt)
        if dt > self.gap_factor * h:
            return Step(True, 0, dt)
        if self.given is None and len(self._steps) < _PERIOD_STEPS:
            self._learn(dt)
        return Step(False, lost_in_step(dt, h), dt)

    def _learn(self, dt: float) -> None:
        if dt > 0:
            self._steps.append(dt)
            s = sorted(self._steps)
            self.period = s[len(s) // 2]
