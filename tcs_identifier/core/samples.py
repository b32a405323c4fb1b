# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Classify stamped samples before they reach the identifier (the sample gate of a session).

A live system (or a bag) sends samples the identifier must not integrate: a NaN or Inf
value, a message without one of the model's signals, a stamp that repeats or goes back.
:class:`SampleGate` sorts every sample into one of these cases and counts each:

=========================  ==========  ================================================
reason                     action      meaning
=========================  ==========  ================================================
``ok``                     process     newer than the last accepted sample
``gap``                    process     newer, but more than ``gap_factor`` nominal
                                       periods after the last one: a segment boundary
                                       (core/segments.py; filters restarted, counted)
``loop``                   reset       the stamp jumped back by more than
                                       ``loop_threshold`` s (a bag replayed in a loop):
                                       the identifier starts afresh from this sample
``missing``                drop        a signal the model needs is not in the sample
``non_finite``             drop        a value or the stamp is NaN or Inf, or a value is
                                       beyond the admissible range (core/limits.py)
``duplicate``              drop        the same stamp as the last accepted sample
``older``                  drop        older than the last accepted sample, by no more
                                       than ``loop_threshold`` s
``non_finite_regressor``   drop        accepted here, rejected by the identifier (the
                                       model divides by zero on this sample)
``bad_names``              drop        the message names a signal twice (live; the bag
                                       readers refuse such a message)
=========================  ==========  ================================================

The nominal sample period is the median of the last stamp differences (or given).
The gate only classifies and counts; :class:`~tcs_identifier.core.session.Session` owns it
and is the one path from samples into the identifier, live (:meth:`SampleGate.check`, one
sample) and offline (:meth:`SampleGate.check_batch`, many).  No rclpy.
"""

from collections import deque
from collections.abc import Mapping
import math
from typing import Dict, List, Optional, Sequence

import numpy as np

from .limits import SIGNAL_MAX
from .segments import DEFAULT_GAP_FACTOR

__all__ = ['CODES', 'DROP', 'PROCESS', 'REASONS', 'REJECTED', 'RESET', 'SampleGate', 'Verdict']

PROCESS = 'process'
DROP = 'drop'
RESET = 'reset'

REASONS = ('ok', 'gap', 'loop', 'missing', 'non_finite', 'duplicate', 'older',
           'non_finite_regressor', 'bad_names')
REJECTED = ('missing', 'non_finite', 'duplicate', 'older', 'non_finite_regressor',
            'bad_names')
#: The index of each reason in :data:`REASONS` (the codes of :meth:`SampleGate.check_batch`).
CODES = {r: i for i, r in enumerate(REASONS)}
_PROCESSED = (CODES['ok'], CODES['gap'], CODES['loop'])

_PERIOD_HISTORY = 31


class Verdict:
    """
    What the gate decided about one sample.

    ``reason`` is one of :data:`REASONS`, ``action`` one of :data:`PROCESS`, :data:`DROP`,
    :data:`RESET`; ``values`` holds the sample as a list of floats in the gate's signal
    order (None when it is dropped); ``message`` says what happened in one line; ``first``
    is True the first time the gate counted this reason (log it once; later ones are only
    counted).
    """

    __slots__ = ('reason', 'action', 'values', 'message', 'first')

    def __init__(self, reason: str, action: str, values: Optional[List[float]] = None,
                 message: str = ''):
        self.reason = reason
        self.action = action
        self.values = values
        self.message = message
        self.first = False

    @property
    def processed(self) -> bool:
        """Return True if the sample reached the identifier and was integrated."""
        return self.action != DROP

    def __repr__(self):
        return 'Verdict(%r, %r, first=%r)' % (self.reason, self.action, self.first)


class SampleGate:
    """
    Sort stamped samples into the cases of the module docstring and count them.

    ``signal_names`` are the names a sample must provide (``Identifier.signal_names``).
    ``loop_threshold`` (s): a stamp further back than this resets instead of being dropped.
    ``gap_factor``: a step longer than this many nominal periods is a gap (default 10).
    ``nominal_period`` (s): the expected sample period; None estimates it from the stamps.
    """

    def __init__(self, signal_names: Sequence[str], loop_threshold: float = 1.0,
                 gap_factor: float = DEFAULT_GAP_FACTOR, nominal_period: Optional[float] = None):
        self.signal_names = tuple(signal_names)
        self.loop_threshold = _positive(loop_threshold, 'loop_threshold')
        self.gap_factor = _positive(gap_factor, 'gap_factor')
        if gap_factor <= 1.0:
            raise ValueError('gap_factor must be > 1, got %r' % (gap_factor,))
        self._given_period = (None if nominal_period is None
                              else _positive(nominal_period, 'nominal_period'))
        self.clear()

    def clear(self) -> None:
        """Forget the last stamp, the period estimate and all counts."""
        self.last_t: Optional[float] = None
        self.counts: Dict[str, int] = dict.fromkeys(REASONS, 0)
        self._dts = deque(maxlen=_PERIOD_HISTORY)
        self._commits = 0
        self._period = self._given_period

    # -- counts -----------------------------------------------------------------------------

    @property
    def received(self) -> int:
        """Return the number of samples seen (every reason)."""
        return sum(self.counts.values())

    @property
    def processed(self) -> int:
        """Return the number of samples integrated by the identifier (ok, gap, loop)."""
        return self.counts['ok'] + self.counts['gap'] + self.counts['loop']

    @property
    def rejected(self) -> int:
        """Return the number of samples dropped (every reason in :data:`REJECTED`)."""
        return sum(self.counts[r] for r in REJECTED)

    @property
    def nominal_period(self) -> Optional[float]:
        """Return the sample period in s (given, or the median of recent steps), or None."""
        return self._period

    # -- classification ---------------------------------------------------------------------

    def check(self, t: float, values) -> Verdict:
        """
        Classify one sample; changes nothing (see :meth:`record` and :meth:`commit`).

        ``values`` is a mapping by name or a sequence in :attr:`signal_names` order.
        """
        names = self.signal_names
        if isinstance(values, Mapping):
            try:
                raw = [values[s] for s in names]
            except KeyError:
                missing = [s for s in names if s not in values]
                return Verdict('missing', DROP, None,
                               'sample at t=%s lacks %s (needs %s)'
                               % (_fmt(t), ', '.join(missing), ', '.join(names)))
        else:
            raw = values
        try:
            v = [float(x) for x in raw]
        except (TypeError, ValueError):
            return Verdict('non_finite', DROP, None,
                           'sample at t=%s has a value that is not a number' % _fmt(t))
        if len(v) != len(names):
            return Verdict('missing', DROP, None,
                           'sample at t=%s has %d values, needs %d (%s)'
                           % (_fmt(t), len(v), len(names), ', '.join(names)))
        try:
            t = float(t)
        except (TypeError, ValueError):
            t = math.nan
        if not math.isfinite(t):
            return Verdict('non_finite', DROP, None, 'sample stamp %r is not finite' % t)
        if not all(map(math.isfinite, v)):
            bad = [n for n, x in zip(names, v) if not math.isfinite(x)]
            return Verdict('non_finite', DROP, None,
                           'sample at t=%s has NaN or Inf in %s'
                           % (_fmt(t), ', '.join(bad)))
        if v and max(map(abs, v)) > SIGNAL_MAX:
            bad = [n for n, x in zip(names, v) if abs(x) > SIGNAL_MAX]
            return Verdict('non_finite', DROP, None,
                           'sample at t=%s has %s beyond the admissible range |v| <= %g'
                           % (_fmt(t), ', '.join(bad), SIGNAL_MAX))
        last = self.last_t
        if last is None or t > last:
            period = self._period
            if last is not None and period is not None and t - last > self.gap_factor * period:
                return Verdict('gap', PROCESS, v,
                               'gap of %s s (%.1f nominal periods of %s s) before t=%s: '
                               'filters restarted, estimates kept'
                               % (_fmt(t - last), (t - last) / period, _fmt(period), _fmt(t)))
            return Verdict('ok', PROCESS, v)
        if t == last:
            return Verdict('duplicate', DROP, None,
                           'sample at t=%s repeats the last stamp; dropped' % _fmt(t))
        if last - t <= self.loop_threshold:
            return Verdict('older', DROP, None,
                           'sample at t=%s is older than the last one (t=%s); dropped'
                           % (_fmt(t), _fmt(last)))
        return Verdict('loop', RESET, v,
                       'stamp jumped back from t=%s to t=%s (more than loop_threshold = %s s):'
                       ' the stream restarted (a bag replayed in a loop?); identifier reset'
                       % (_fmt(last), _fmt(t), _fmt(self.loop_threshold)))

    def record(self, verdict: Verdict) -> Verdict:
        """Count a verdict; sets ``verdict.first`` if its reason had not been counted yet."""
        n = self.counts[verdict.reason]
        verdict.first = n == 0
        self.counts[verdict.reason] = n + 1
        return verdict

    def commit(self, t: float) -> None:
        """Take ``t`` as the stamp of the last processed sample (updates the period)."""
        t = float(t)
        last = self.last_t
        self.last_t = t
        if last is None or t <= last:
            return
        self._dts.append(t - last)
        self._commits += 1
        if self._given_period is None and (self._commits <= 8 or self._commits % 16 == 0):
            s = sorted(self._dts)
            self._period = s[len(s) // 2]

    def check_batch(self, t: np.ndarray, finite: np.ndarray) -> np.ndarray:
        """
        Classify many samples at once; changes nothing (see :meth:`commit_batch`).

        ``t`` are the stamps (s), ``finite`` is True where every value of a sample is
        finite.  Returns the index into :data:`REASONS` of each sample, as :meth:`check`
        would classify it if every earlier sample of the batch had been fed before it
        (a ``loop`` resets: the samples after the first ``loop`` must be classified
        again once it is processed).  Gaps are judged against the nominal period known
        at the start of the batch (estimated from the batch's first steps if none yet).
        """
        t = np.asarray(t, dtype=np.float64)
        ok = finite & np.isfinite(t)
        last = -math.inf if self.last_t is None else self.last_t
        best = np.maximum.accumulate(np.concatenate([[last], np.where(ok, t, -math.inf)]))
        before = best[:-1]
        codes = np.full(t.shape[0], CODES['ok'], np.int8)
        newer = t > before
        back = before - t
        codes[~newer & (t == before)] = CODES['duplicate']
        codes[~newer & (back > 0) & (back <= self.loop_threshold)] = CODES['older']
        codes[~newer & (back > self.loop_threshold)] = CODES['loop']
        period = self._period
        if period is None:
            steps = np.diff(t[ok][:_PERIOD_HISTORY + 1])
            steps = steps[steps > 0]
            period = float(np.sort(steps)[len(steps) // 2]) if steps.size else None
        if period is not None:
            codes[newer & np.isfinite(before) & (t - before > self.gap_factor * period)] = \
                CODES['gap']
        codes[~ok] = CODES['non_finite']
        return codes

    def commit_batch(self, t: np.ndarray, codes: np.ndarray) -> None:
        """Count classified samples (``codes`` of :meth:`check_batch`); commit the processed."""
        for code, n in zip(*np.unique(codes, return_counts=True)):
            self.counts[REASONS[code]] += int(n)
        kept = t[np.isin(codes, _PROCESSED)]
        if not kept.size:
            return
        if self.last_t is not None and kept[0] > self.last_t:
            kept = np.concatenate([[self.last_t], kept])
        steps = np.diff(kept[-_PERIOD_HISTORY - 1:])
        self._dts.extend(steps[steps > 0].tolist())
        self._commits += len(kept)
        self.last_t = float(kept[-1])
        if self._given_period is None and self._dts:
            s = sorted(self._dts)
            self._period = s[len(s) // 2]


def _positive(x, name) -> float:
    try:
        v = float(x)
    except (TypeError, ValueError):
        v = math.nan
    if isinstance(x, bool) or not (math.isfinite(v) and v > 0):
        raise ValueError('%s must be a positive number, got %r' % (name, x))
    return v


def _fmt(x) -> str:
    return '%.9g' % x
