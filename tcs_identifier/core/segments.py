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
* a step ``1.5 h < dt <= gap_factor * h`` is integrated as usual, and counts
  ``round(dt / h) - 1`` **lost samples**;
* both are counted (a boundary as a gap, with its length, not as lost samples: a pause
  of an hour lost nothing).

The sample gate (:mod:`.samples`, ``gap`` verdicts) applies the rule, with its nominal
period, to files and live streams alike; :class:`~.guarded.Guard` restarts the
identifier and counts the losses.
"""

from __future__ import annotations

from typing import Optional

import numpy as np

__all__ = ['DEFAULT_GAP_FACTOR', 'LOST_FACTOR', 'lost_in_step', 'observed_period']

DEFAULT_GAP_FACTOR = 10.0
LOST_FACTOR = 1.5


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
