# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
One sample path: a session turns stamped samples into identifier steps, live or offline.

A :class:`Session` owns the :class:`~tcs_identifier.core.identifier.Identifier`, the
:class:`~tcs_identifier.core.samples.SampleGate`, the time origin and the bad-sample
policy.  identifier_node calls :meth:`Session.feed` per message; ``tcs-identify`` (and any
offline replay) calls :meth:`Session.feed_batch` per batch.  Both take stamps as integer
nanoseconds, as recorded, and both run the same checks with the same reasons
(:data:`~tcs_identifier.core.samples.REASONS`), so live and offline estimates agree.

**Time origin** (one rule): the identifier integrates in seconds counted from a whole
second, ``origin_ns``: the whole second at or before the first stamp the session received
(after construction or :meth:`clear`).  A sample stamped ``ns`` is at
``t = (ns - origin_ns) / 1e9`` s (:func:`seconds`), computed from integers, so wall-clock
stamps (about 1.79e9 s) keep their nanoseconds and a bag starting at 0 s keeps its times.
The origin stays while the session lives (a reset of the identifier or a loop of a bag
keeps it); only the differences of the stamps enter the law (dt of eqs 35-37).

**Bad-sample policy**: ``drop`` (live, and offline on request): a rejected sample is
counted under its reason and skipped, the next one goes on from the last good sample;
``stop`` (offline default): the batch stops at the first rejected sample, after every
sample before it was identified.  A ``loop`` (the stamps jump back by more than the gate's
``loop_threshold``) resets the identifier under ``drop`` and stops under ``stop``.

**Safeguards** (docs/trust.md): the session's :class:`~.guarded.Guard` sits between the
gate and the identifier on both paths.  A ``gap`` verdict (a step over ``gap_factor``
nominal periods) restarts the identifier's filters and model outputs with the estimates
kept; steps of 1.5 ... ``gap_factor`` periods count lost samples, and so do messages the
middleware reports lost (:meth:`Session.report_lost`); divergence stops the
adaptation and restores the last good estimates; a loop or :meth:`reset` is recorded.
``summarize(..., guard=session.guard)`` applies the trust rule.  No rclpy.
"""

from dataclasses import dataclass, fields
from typing import Callable, List, Optional, Sequence, Union

import numpy as np

from .guarded import Guard
from .identifier import History, Identifier, SampleError
from .limits import SIGNAL_MAX
from .samples import CODES, DROP, REASONS, REJECTED, RESET, SampleGate, Verdict

__all__ = ['NS_PER_S', 'POLICIES', 'Batch', 'Session', 'Stop', 'origin_of', 'seconds']

NS_PER_S = 1_000_000_000
#: Bad-sample policies (module docstring).
POLICIES = ('drop', 'stop')

_OK = (CODES['ok'], CODES['gap'])


def origin_of(stamp_ns: int) -> int:
    """Return the time origin for a first stamp: the whole second at or before it (ns)."""
    stamp_ns = int(stamp_ns)
    return stamp_ns - stamp_ns % NS_PER_S


def seconds(stamps_ns: Union[int, np.ndarray], origin_ns: int) -> Union[float, np.ndarray]:
    """Return stamps (integer ns) as seconds from ``origin_ns``: the session's one rule."""
    if isinstance(stamps_ns, np.ndarray):
        return (stamps_ns.astype(np.int64) - np.int64(origin_ns)) / 1e9
    return (int(stamps_ns) - origin_ns) / 1e9


@dataclass
class Stop:
    """Why a ``stop`` batch ended early: the sample's index in the batch, reason, message."""

    index: int
    reason: str
    message: str


@dataclass
class Batch:
    """
    What :meth:`Session.feed_batch` did.

    ``history`` has one row per processed sample, ``index`` the
    batch index of each processed sample, ``stop`` why a ``stop`` batch ended early
    (None if it did not).
    """

    history: History
    index: np.ndarray
    stop: Optional[Stop]


class Session:
    """
    The identifier with its sample gate, time origin and bad-sample policy (module docstring).

    ``identifier`` is an :class:`Identifier` (or a model for one); ``gate`` a
    :class:`SampleGate` over its signals (default: a gate with default thresholds).
    """

    def __init__(self, identifier: Union[Identifier, object], gate: Optional[SampleGate] = None,
                 policy: str = 'drop', limit: float = SIGNAL_MAX, latency=None) -> None:
        """
        Create a session; ValueError for an unknown ``policy``.

        ``limit``: batches reject a value beyond it like a NaN (default the admissible
        range of :mod:`.limits`; the analysis of diverging records reads further).
        ``latency``: a :class:`.delays.Latency` between the gate and the identifier of
        :meth:`feed` (live: delays estimated over a start-up window, then compensated);
        ``tcs-identify`` compensates the whole file before its batch instead.
        """
        self.latency = latency
        self.limit = float(limit)
        ident = identifier if isinstance(identifier, Identifier) else Identifier(identifier)
        self.gate = gate or SampleGate(ident.signal_names)
        self.identifier = ident
        if policy not in POLICIES:
            raise ValueError('bad-sample policy must be one of %s, got %r'
                             % (', '.join(POLICIES), policy))
        self.policy = policy
        self.origin_ns: Optional[int] = None

    @property
    def identifier(self) -> Identifier:
        """Return the identifier; setting a new one starts its safeguards afresh."""
        return self._identifier

    @identifier.setter
    def identifier(self, ident: Identifier) -> None:
        self._identifier = ident
        self.guard = Guard(ident)

    def reset(self, why: str = 'reset') -> None:
        """Start the identifier afresh (``~/reset``), recorded as a disturbance; counts kept."""
        last = self.gate.last_t
        self.guard.reset(last if last is not None else 0.0, why)
        if self.latency is not None:
            self.latency.restart()

    def report_lost(self, count: int, detail: str = '') -> int:
        """
        Take ``count`` messages the middleware reported lost (live); return those counted.

        :meth:`.guarded.Guard.report_lost`: counted with the lost samples (each once), and
        the next sample fed restarts the segment, as after a gap.
        """
        return self.guard.report_lost(count, detail)

    def clear(self) -> None:
        """Start afresh: the identifier reset, the gate's counts and the origin forgotten."""
        self.guard.reset()
        self.guard.compensation = None
        if self.latency is not None:
            self.latency.clear()
        self.gate.clear()
        self.origin_ns = None

    def seconds(self, stamps_ns: Union[int, np.ndarray]) -> Union[float, np.ndarray]:
        """Return stamps (ns) as the identifier's times (s), fixing the origin on first use."""
        if self.origin_ns is None:
            first = stamps_ns if not isinstance(stamps_ns, np.ndarray) else stamps_ns[0]
            self.origin_ns = origin_of(first)
        return seconds(stamps_ns, self.origin_ns)

    # -- one sample (live) -------------------------------------------------------------------

    def feed(self, stamp_ns: int, values) -> Verdict:
        """
        Run one sample through the gate and into the identifier; return the counted verdict.

        ``values`` is a mapping by signal name or a sequence in the identifier's signal
        order.  Dropped samples never reach the identifier; on a ``loop`` the identifier
        is reset first; a :class:`SampleError` from the identifier (which then changed
        nothing) is counted under its reason.  The policy is always ``drop`` here: one
        sample either goes in or is counted out.
        """
        gate = self.gate
        t = self.seconds(stamp_ns)
        verdict = gate.check(t, values)
        if verdict.action == DROP:
            return gate.record(verdict)
        if verdict.action == RESET:
            self.guard.reset(t, 'the stamps jumped back')
            if self.latency is not None:
                self.latency.restart()
        if self.latency is None:
            todo = [(t, verdict.values, verdict.reason == 'gap')]
        else:
            todo = self.latency.push(t, verdict.values, verdict.reason == 'gap')
            self.guard.compensation = self.latency.compensation
        try:
            for tq, vq, gap in todo:
                if gap == 'delay':
                    self.guard.compensate(tq, self.latency.compensation.describe())
                self.guard.step(tq, vq, gap is True, gate.nominal_period)
        except SampleError as exc:
            reason = exc.reason if exc.reason in REJECTED else 'non_finite'
            return gate.record(Verdict(reason, DROP, None, '%s; dropped' % exc))
        gate.commit(t)
        return gate.record(verdict)

    # -- many samples (offline) --------------------------------------------------------------

    def feed_batch(self, stamps_ns: np.ndarray, values: np.ndarray,
                   progress: Optional[Callable[[int, int], None]] = None) -> Batch:
        """
        Run many samples through the gate and into the identifier (module docstring).

        ``stamps_ns`` (N,) are integer nanoseconds, ``values`` (N, signals) in the
        identifier's signal order.  The result equals :meth:`feed` applied to each sample
        under ``drop``; under ``stop`` it ends at the first rejected sample.
        ``progress(done, total)`` is called now and then.
        """
        stamps = np.asarray(stamps_ns, dtype=np.int64).reshape(-1)
        values = np.asarray(values, dtype=np.float64)
        names = self.identifier.signal_names
        if values.shape != (stamps.shape[0], len(names)):
            raise ValueError('values must have shape (%d, %d), got %s'
                             % (stamps.shape[0], len(names), values.shape))
        total = stamps.shape[0]
        parts: List[History] = []
        index: List[np.ndarray] = []
        stop = None
        if not total:
            return Batch(self._join(parts), np.zeros(0, np.intp), None)
        t = self.seconds(stamps)
        with np.errstate(invalid='ignore'):    # NaN: not within the range either
            finite = (np.abs(values) <= self.limit).all(axis=1)
        gate = self.gate
        k = 0
        while k < total and stop is None:
            codes = gate.check_batch(t[k:], finite[k:])
            bad = np.flatnonzero(~np.isin(codes, _OK))
            if self.policy == 'stop' or not bad.size:
                end = k + int(bad[0]) if bad.size else total
            else:
                # Drops do not change what the gate knows: classify up to the next loop.
                loops = np.flatnonzero(codes == CODES['loop'])
                end = k + int(loops[0]) if loops.size else total
            good = k + np.flatnonzero(np.isin(codes[:end - k], _OK))
            gaps = np.flatnonzero(codes[good - k] == CODES['gap'])
            failed = self._run(t, values, good, parts, index, progress, total, gaps)
            if failed is not None:
                # The identifier refused sample ``failed`` and changed nothing.
                gate.commit_batch(t[k:failed], codes[:failed - k])
                gate.record(Verdict('non_finite_regressor', DROP))
                if self.policy == 'stop':
                    stop = Stop(failed, 'non_finite_regressor',
                                self._describe(failed, t, 'non_finite_regressor'))
                k = failed + 1
                continue
            gate.commit_batch(t[k:end], codes[:end - k])
            if end >= total:
                break
            reason = REASONS[codes[end - k]]
            if self.policy == 'stop':
                stop = Stop(end, reason, self._describe(end, t, reason, values))
                break
            # A loop under drop: the stream restarted; reset and go on from this sample.
            self.guard.reset(float(t[end]), 'the stamps jumped back')
            gate.last_t = None
            gate.counts['loop'] += 1
            if self._run(t, values, np.array([end]), parts, index, progress, total) is None:
                gate.commit(float(t[end]))
            else:
                gate.record(Verdict('non_finite_regressor', DROP))
            k = end + 1
        hist = self._join(parts)
        idx = np.concatenate(index) if index else np.zeros(0, np.intp)
        return Batch(hist, idx, stop)

    def _run(self, t: np.ndarray, values: np.ndarray, good: np.ndarray,
             parts: List[History], index: List[np.ndarray],
             progress: Optional[Callable[[int, int], None]], total: int,
             gaps: Sequence[int] = ()) -> Optional[int]:
        """
        Identify the samples ``good`` (finite, stamps increasing); return a refused index.

        ``gaps``: positions in ``good`` of the samples after a gap (segment boundaries).
        """
        if not good.size:
            return None
        ident = self.identifier
        offset = int(good[0])

        def report(done: int, _: int) -> None:
            if progress is not None:
                progress(offset + done, total)

        before = ident.samples
        failed = None
        try:
            hist = self.guard.run(t[good], values[good], gaps, self.gate.nominal_period,
                                  progress=report)
        except SampleError as exc:
            hist = exc.history
            failed = int(good[ident.samples - before])
        done = hist.t.shape[0]
        parts.append(hist)
        index.append(good[:done])
        return failed

    def _join(self, parts: Sequence[History]) -> History:
        """Return the histories of consecutive runs as one."""
        if len(parts) == 1:
            return parts[0]
        ident = self.identifier
        n, m = len(ident.parameter_names), len(ident.output_names)
        empty = (np.zeros(0), np.zeros((0, n)), np.zeros((0, m)), np.zeros((0, m)))
        return History(*[np.concatenate([getattr(p, f.name) for p in parts] or [e])
                         for f, e in zip(fields(History), empty)])

    def _describe(self, i: int, t: np.ndarray, reason: str,
                  values: Optional[np.ndarray] = None) -> str:
        """Say in one line why sample ``i`` of a batch stopped it."""
        where = 'sample %d (t=%r s)' % (i, float(t[i]))
        if reason == 'non_finite' and values is not None:
            bad = [n for n, x in zip(self.identifier.signal_names, values[i])
                   if not np.isfinite(x)]
            if not bad:
                return '%s has a value beyond the admissible range |v| <= %g' % (
                    where, self.limit)
            return '%s has NaN or Inf in %s' % (where, ', '.join(bad))
        last = self.gate.last_t
        return where + {
            'duplicate': ' repeats the previous stamp',
            'older': ' is before the previous stamp (t=%r s)' % last,
            'loop': ' jumps back from t=%r s (more than loop_threshold = %g s)'
                    % (last, self.gate.loop_threshold),
            'non_finite_regressor': ' gives a non-finite regressor or output (division by '
                                    'zero in the model?)',
        }.get(reason, ' is rejected (%s)' % reason)
