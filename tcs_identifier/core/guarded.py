# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
An identifier run with its safeguards: segments, divergence, loss, and the trust rule.

:class:`Guard` wraps an :class:`~tcs_identifier.core.identifier.Identifier` and is what
the sample session drives, per batch (``tcs-identify``, the bag player) or per sample
(identifier_node):

* at a gap (the gate's ``gap`` verdict, the rule of :mod:`.segments`) the identifier
  keeps its estimates and restarts filters and model outputs from the new sample;
* lost samples (grid slots the stamps skipped, :class:`.segments.StampGrid`: stamp
  jitter is not loss) are counted, per second, so the share lost in the assessment
  window is known;
* messages the middleware reports lost (:meth:`Guard.report_lost`, rclpy's
  ``message_lost`` event live) are counted with them, and the next sample is a segment
  boundary (``loss``), as after a gap: the stamps alone may not show such a loss (a
  topic other than the master, an arrival-time topic, the end of a stream);
* :mod:`.divergence` watches the estimates and prediction errors; on divergence the
  adaptation stops and the last good estimates are restored;
* every disturbance goes into a :class:`~.trust.Ledger`, and :meth:`Guard.trust`
  applies the trust rule of :mod:`.trust`.

Before the first sample :meth:`Guard.check_period` refuses a sample period the model
cannot resolve (ms or ns stamps) and gains that can only diverge (:mod:`.limits`).
``Guard.observer``, if set, is called with the identifier after each chunk (about a second
of data) of a batch: ``tcs-report`` reads the excitation over time there, on the one run.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Sequence
import math
from typing import Callable, Optional

import numpy as np

from .divergence import DivergenceGuard
from .identifier import History, Identifier
from .limits import check_gains, check_period, fastest_rate
from .outputs import marks
from .residuals import reasons as residual_reasons
from .segments import observed_period, StampGrid
from .trust import judge, Ledger, Trust

__all__ = ['Guard', 'LOSS_LIMIT']

LOSS_LIMIT = 0.05
"""Share of the expected samples lost within the assessment window above which no
estimate is trusted (the interpolation over lost samples is then no longer the data)."""

_CHUNK_SECONDS = 1.0


class Guard:
    """
    Segments, divergence and loss around one identifier; the trust rule over its results.

    The session (:mod:`.session`) drives it: its gate decides where the gaps are and
    knows the nominal period.  ``check_every``: live, check for divergence every this
    many samples (50: 0.05 s at 1 kHz).
    """

    def __init__(self, ident: Identifier, check_every: int = 50):
        self.ident = ident
        self.check_every = max(int(check_every), 1)
        self.period: Optional[float] = None
        self.ledger = Ledger()
        self.guard = DivergenceGuard(ident.estimates, ident.parameter_names,
                                     ident.output_names)
        self._lost_marks: deque[tuple[float, int]] = deque()
        self._snaps: deque[tuple[float, np.ndarray]] = deque()
        # Live fit of each equation: (t, e^2, z^2, (e - e_previous)^2) every check (misfits).
        self._fit: deque[tuple[float, np.ndarray, np.ndarray, np.ndarray]] = deque()
        self._prev_e: Optional[np.ndarray] = None
        self._since_check = 0
        self.messages: list[str] = []
        #: Called with the identifier after each chunk of :meth:`run` (module docstring).
        self.observer: Optional[Callable[[Identifier], None]] = None
        self.reported = 0                       # messages the middleware reported lost
        self._pending_loss: Optional[str] = None
        self._stamp_losses: deque[tuple[float, int]] = deque()
        self.rows = 0                           # rows of the batch runs so far
        #: A list: each chunk of :meth:`run` appends (rows so far, :func:`.outputs.marks` of
        #: :meth:`verdict`), the per-row trust of a result bag or CSV history (None: off).
        self.verdicts: Optional[list] = None
        #: The latency found and compensated (:class:`.delays.Compensation`), if judged.
        self.compensation = None
        self.grid = StampGrid()                 # lost samples on the stamps' grid
        #: The residual test of the last window (:func:`.residuals.figures`): set by
        #: ``tcs-identify`` after its run, computed here live (:meth:`why`).
        self.residual = None
        self._ring: Optional[tuple] = None      # live: (t, values, errors) of the last window
        self._ring_count = 0
        self._residual_at: Optional[float] = None

    # -- facts of the model ------------------------------------------------------------------

    def check_period(self, period: Optional[float], hint: bool = True) -> Optional[str]:
        """Return the problem with this sample period for this model and its gains, or None."""
        return admissible(self.ident, period, hint)

    # -- state changes -----------------------------------------------------------------------

    def reset(self, t: Optional[float] = None, why: str = '') -> None:
        """
        Start afresh: initial estimates, adaptation on, no divergence.

        ``t`` None forgets every disturbance too (a new run); with ``t`` the reset is
        recorded (a loop of a bag, a ``~/reset`` call) and the counts are kept.
        """
        self.ident.reset()
        self.ident.adaptation = True
        if t is None:
            self.ledger.clear()
        else:
            self.ledger.diverged = None
            self.ledger.record('reset', t, why)
        self.guard = DivergenceGuard(self.ident.estimates, self.ident.parameter_names,
                                     self.ident.output_names)
        self._lost_marks.clear()
        self._snaps.clear()
        self._fit.clear()
        self._stamp_losses.clear()
        self._pending_loss = None
        self.grid.restart()
        self._forget_window()
        self.ledger.lost = 0 if t is None else self.ledger.lost
        self.reported = 0 if t is None else self.reported

    def restart(self) -> None:
        """Segment boundary: keep the estimates, restart filters and model outputs."""
        self.ident.restart()
        self._forget_window()

    def _forget_window(self) -> None:
        """Drop the kept samples of the residual test (they span a boundary now)."""
        self._ring_count = 0
        self._residual_at = None
        self.residual = None if self._ring is not None else self.residual

    def _keep(self, t: float, values, period: float) -> None:
        """Keep the sample and its prediction errors for the live residual test."""
        ring = self._ring
        if ring is None:
            size = int(min(1.2 * self.window / period, 2e5)) + 2
            ident = self.ident
            ring = self._ring = (np.zeros(size), np.zeros((size, len(ident.signal_names))),
                                 np.zeros((size, len(ident.output_names))))
        i = self._ring_count % ring[0].shape[0]
        ring[0][i] = t
        ring[1][i] = values
        ring[2][i] = self.ident.errors
        self._ring_count += 1

    def _residual_live(self) -> None:
        """Run the residual test on the kept window, every fifth of a window of stamps."""
        from .residuals import figures
        ring, t = self._ring, self.ident.t
        if ring is None or t is None or (self._residual_at is not None and
                                         t - self._residual_at < self.window / 5.0):
            return
        size = ring[0].shape[0]
        n = min(self._ring_count, size)
        order = (np.arange(n) + (self._ring_count - n)) % size
        tt = ring[0][order]
        if not n or tt[-1] - tt[0] < 0.9 * self.window:
            return
        self._residual_at = t
        self.residual = figures(self.ident.model, tt, ring[1][order], ring[2][order],
                                self.window)

    def _diverged(self, at: int, t: np.ndarray) -> None:
        """Stop adaptation, restore the last good estimates, restart the segment."""
        ident = self.ident
        ident.set_estimates(self.guard.last_good())
        ident.adaptation = False
        self.ledger.record('divergence', self.guard.t_bad, self.guard.reason)
        self.messages.append('diverged at t=%.6g s: %s; adaptation stopped, estimates of '
                             't=%.6g s restored' % (self.guard.t_bad, self.guard.reason,
                                                    self.guard.t_bad - self.guard.lag))
        self.restart()

    def _lost(self, t: float, lost: int) -> None:
        self.ledger.lost += lost
        marks = self._lost_marks
        if not marks or t - marks[-1][0] >= 1.0:
            marks.append((t, self.ledger.lost))
        else:
            marks[-1] = (marks[-1][0], self.ledger.lost)
        horizon = 2.0 * (self.ident.model.excitation['window'] + 1.0)
        while len(marks) > 2 and marks[1][0] < t - horizon:
            marks.popleft()

    def report_lost(self, count: int, detail: str = '') -> int:
        """
        Take a loss the middleware reported (``count`` messages); return those newly counted.

        The count joins the lost samples, less the ones the stamp steps of the last second
        already counted (the event usually comes just after the sample that follows the
        hole, whose step showed the same loss): so no sample is counted twice, and a loss
        the stamps cannot show is counted once.  The next sample restarts the segment
        (disturbance ``loss``, trust rule 3), as after a gap; ``detail`` says what was lost.
        """
        count = max(int(count), 0)
        if not count:
            return 0
        self.reported += count
        t = self.ident.t
        recent = self._stamp_losses
        seen = sum(n for ts, n in recent if t is not None and ts >= t - 1.0)
        recent.clear()
        new = max(count - seen, 0)
        if new:
            self._lost(float(t) if t is not None else 0.0, new)
        if t is not None:
            self._pending_loss = detail or '%d message(s) reported lost' % count
        return new

    def _loss_boundary(self, t: float) -> None:
        """Restart the segment at ``t`` after a reported loss (:meth:`report_lost`)."""
        detail, self._pending_loss = self._pending_loss, None
        self.ledger.record('loss', t, detail)
        self.messages.append('%s before t=%.6g s: filters restarted, estimates kept'
                             % (detail, t))
        del self.messages[:-20]
        self.restart()

    def lost_in_window(self, t_end: float) -> int:
        """Return the samples lost in the assessment window ending at ``t_end``."""
        start = t_end - self.ident.model.excitation['window']
        before = 0
        for t, total in self._lost_marks:
            if t < start:
                before = total
        return self.ledger.lost - before

    # -- samples ----------------------------------------------------------------------------

    def run(self, t: np.ndarray, values: np.ndarray, starts: Sequence[int] = (),
            period: Optional[float] = None,
            progress: Optional[Callable[[int, int], None]] = None) -> History:
        """
        Process many samples (a file): segments, divergence checks per second of data.

        ``starts``: indices of the samples after a gap (the gate's ``gap`` verdicts);
        ``period``: the nominal sample period (None: the median step of ``t``).  Returns
        the History of every processed sample, like :meth:`Identifier.run`; a
        :class:`SampleError` stops it the same way (its ``history`` holds the rows
        processed before).
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        values = np.asarray(values, dtype=float)
        period = period or self.period or observed_period(t)
        self.period = period
        if t.shape[0] and self.ledger.since is None:
            self.ledger.record('start', t[0])
        parts = []
        starts = sorted(int(i) for i in starts if 0 < i < t.shape[0])
        start = 0
        for stop in starts + [t.shape[0]]:
            if start > 0:
                self.boundary(float(t[start]), float(t[start] - t[start - 1]))
            parts.append(self._run_segment(t[start:stop], values[start:stop], progress,
                                           start, t.shape[0]))
            start = stop
        if period:
            self._count_lost(t, period, starts)
        if not parts:
            return self.ident.run(t, values)
        return _join(parts)

    def compensate(self, t: float, detail: str) -> None:
        """Restart the segment at ``t``: the latency compensation starts (live, .delays)."""
        if self.ident.t is None:
            return
        self.ledger.record('delay', t, detail)
        self.messages.append('delays compensated from t=%.6g s (%s): filters restarted, '
                             'estimates kept' % (t, detail))
        del self.messages[:-20]
        self.restart()

    def boundary(self, t: float, dt: float) -> None:
        """Record a gap of ``dt`` s before the sample at ``t`` and restart the segment."""
        self.ledger.record('gap', t, 'a step of %.6g s' % dt)
        self.messages.append('gap of %.6g s before t=%.6g s: filters restarted, estimates '
                             'kept' % (dt, t))
        del self.messages[:-20]
        self.restart()

    def _count_lost(self, t: np.ndarray, period: float, starts: Sequence[int]) -> None:
        # A gap is counted as a gap: the grid starts afresh at the sample after it.
        lost = self.grid.run(t, period, starts)
        for i in np.nonzero(lost)[0]:
            self._lost(float(t[i]), int(lost[i]))

    def _run_segment(self, t, values, progress, offset, total) -> History:
        ident = self.ident
        chunk = max(int(_CHUNK_SECONDS / (self.period or 1.0)), 1)
        parts = []
        for a in range(0, t.shape[0], chunk):
            b = min(a + chunk, t.shape[0])
            try:
                hist = ident.run(t[a:b], values[a:b])
            except Exception as exc:      # SampleError: keep the rows processed so far
                done = getattr(exc, 'history', None)
                if done is not None:
                    parts.append(done)
                    exc.history = _join(parts)
                raise
            parts.append(hist)
            self._snapshot(hist.t, hist.theta)
            if ident.adaptation:
                bad = self.guard.observe(hist.t, hist.theta, hist.zhat, hist.errors)
                if bad is not None:
                    self._diverged(bad, hist.t)
            self.rows += hist.t.shape[0]
            if self.verdicts is not None:
                self._keep_verdict(hist)
            if self.observer is not None:
                self.observer(ident)
            if progress is not None:
                progress(offset + b, total)
        return _join(parts)

    def step(self, t: float, values, boundary: bool = False,
             period: Optional[float] = None) -> None:
        """
        Process one sample (live): segment boundary, lost samples, identifier, guard.

        ``boundary``: the gate found a gap before this sample; ``period``: the gate's
        nominal period (lost samples are counted once it is known).  The per-sample path
        of identifier_node: a few float operations; the divergence check runs every
        ``check_every`` samples.
        """
        ident = self.ident
        last = ident.t
        if period:
            self.period = period
        if last is None:
            if self.ledger.since is None:
                self.ledger.record('start', t)
            ident.step(t, values)
            if period:
                self.grid.step(t, period)
            self._snapshot([t], ident.estimates[None, :])
            return
        dt = t - last
        lost = 0
        if boundary:
            self.grid.restart()
        if period:
            lost = self.grid.step(t, period)
        if boundary:
            self._pending_loss = None
            self.boundary(float(t), float(dt))
        elif self._pending_loss is not None:
            self._loss_boundary(float(t))   # the reported loss holds the step's samples
        elif lost:
            self._lost(float(t), lost)
            self._stamp_losses.append((float(t), lost))
            if len(self._stamp_losses) > 64:
                self._stamp_losses.popleft()
        ident.step(t, values)
        if period:
            self._keep(t, values, period)
        self._since_check += 1
        if self._since_check == self.check_every - 1:
            self._prev_e = ident.errors.copy()
        if self._since_check >= self.check_every:
            self._since_check = 0
            theta = ident.estimates[None, :]
            self._snapshot([t], theta)
            self._observe_fit(float(t))
            if ident.adaptation:
                bad = self.guard.observe([t], theta, ident.zhat[None, :],
                                         ident.errors[None, :])
                if bad is not None:
                    self._diverged(bad, np.array([t]))

    def _keep_verdict(self, hist: History) -> None:
        """After a chunk of a batch: the live misfit's sample, then the verdict's marks."""
        if hist.t.shape[0] >= 2:
            self._prev_e = np.array(hist.errors[-2], dtype=float)
        self._observe_fit(float(hist.t[-1]))
        self.verdicts.append((self.rows, marks(self.ident, self.verdict())))

    def _observe_fit(self, t: float) -> None:
        """Keep the prediction error of every equation, one sample per check (live misfit)."""
        ident = self.ident
        e = np.asarray(ident.errors, dtype=float)
        z = np.asarray(ident.zhat, dtype=float) - e
        prev = self._prev_e if self._prev_e is not None else e
        self._prev_e = None
        if not (np.all(np.isfinite(e)) and np.all(np.isfinite(z))):
            return
        self._fit.append((t, e * e, z * z, (e - prev) ** 2))
        while self._fit and self._fit[0][0] <= t - self.window:
            self._fit.popleft()

    def misfits(self) -> set:
        """
        Return the equations whose prediction error is a smooth misfit over the last window.

        The live form of :func:`.summary.misfits` and :func:`.summary.noise_fractions`
        (identifier_node keeps no history): RMS(e) / RMS(z) above :data:`.summary.MISFIT`
        and the noise fraction at most :data:`.summary.NOISY`, from one sample of e and z per
        divergence check (every ``check_every`` samples) and the sample before it.  Empty
        until a window of such samples (at least 10) has been kept since the segment began.
        """
        from .summary import MISFIT, NOISY
        since = self.ledger.since
        rows = [r for r in self._fit if since is None or r[0] >= since.t]
        if len(rows) < 10 or rows[-1][0] - rows[0][0] < 0.9 * self.window:
            return set()
        e2 = np.mean([r[1] for r in rows], axis=0)
        z2 = np.mean([r[2] for r in rows], axis=0)
        d2 = np.mean([r[3] for r in rows], axis=0)
        out = set()
        with np.errstate(all='ignore'):
            for o, name in enumerate(self.ident.output_names):
                fit = math.sqrt(e2[o] / z2[o]) if z2[o] > 0 else float('nan')
                noise = d2[o] / (2.0 * e2[o]) if e2[o] > 0 else 0.0
                if fit > MISFIT and not noise > NOISY:
                    out.add(name)
        return out

    def why(self) -> dict:
        """Return ``['misfit']``, ``['late']``, ``['residual']`` per parameter concerned (live)."""
        bad = self.misfits()
        ident = self.ident
        out: dict = {}
        if bad:
            params = {p for e in ident.model.equations if e.name in bad for p in e.params}
            deps = ident.model.physical_dependencies()
            names = params | {q for q, used in deps.items() if params & set(used)}
            out = {n: ['misfit'] for n in names}
        if self.compensation is not None:
            for name, why in self.compensation.late_parameters(ident.model).items():
                out[name] = out.get(name, []) + why
        self._residual_live()
        for name, why in residual_reasons(ident.model, self.residual).items():
            out[name] = out.get(name, []) + why
        return out

    def _snapshot(self, t, theta) -> None:
        """Keep the newest estimates about window / 50 apart (live :meth:`settled`)."""
        snaps = self._snaps
        if snaps and t[-1] - snaps[-1][0] < self.window / 50.0:
            return
        snaps.append((float(t[-1]), np.array(theta[-1], dtype=float)))
        while len(snaps) > 2 and snaps[1][0] <= t[-1] - 1.5 * self.window:
            snaps.popleft()

    @property
    def window(self) -> float:
        """Return the assessment window in s (the model's ``excitation.window``)."""
        return float(self.ident.model.excitation['window'])

    def settled(self, why: Optional[dict] = None) -> dict:
        """
        Return :func:`.summary.settled` from the kept estimates (live: no history).

        Parameters in ``why`` (:meth:`why`, computed here when not given) have not settled.

        None per parameter while less than two windows have run since the segment began.
        """
        from .summary import settled_between
        ident = self.ident
        names = tuple(ident.parameter_names) + tuple(ident.physical_names)
        since = self.ledger.since
        window = ident.window.span or self.window     # as summarize: the Gram window's span
        # Two whole windows, not two spans: the span of the Gram ring drops by a block each
        # time a block starts (45-50 s for a 50 s window), which made the verdict flicker
        # between 'too short' and a result from 2 x 45 to 2 x 50 s.
        need = 2 * max(window, self.window)
        if ident.t is None or since is None or ident.t - since.t < need:
            return dict.fromkeys(names)
        then = None
        for ts, theta in self._snaps:
            if ts <= ident.t - window:
                then = theta
        if then is None:
            return dict.fromkeys(names)
        out = settled_between(ident, ident.estimates, then)
        for name in (self.why() if why is None else why):
            out[name] = False
        return out

    # -- the rule -------------------------------------------------------------------------

    def verdict(self, identifiable: Optional[dict] = None) -> Trust:
        """
        Return the trust rule's verdict now: the one the diagnostics and the topics carry.

        ``identifiable``: per model parameter (default: the identifier's excitation check
        now); settling and misfits are the live forms (:meth:`settled`, :meth:`why`).
        """
        if identifiable is None:
            identifiable = self.ident.identifiability().identifiable
        why = self.why()
        return self.trust(identifiable, self.settled(why), why)

    def trust(self, identifiable: dict, settled: dict, why: Optional[dict] = None) -> Trust:
        """Apply the trust rule to the identifier's current estimates (``why``: see judge)."""
        ident = self.ident
        values = {}
        with np.errstate(all='ignore'):
            for k, v in list(ident.estimates_dict().items()) + list(
                    ident.physical_dict().items()):
                values[k] = float(v) if math.isfinite(v) else None
        deps = ident.model.physical_dependencies()
        window = float(ident.model.excitation['window'])
        res = judge(values, deps, identifiable, settled, ident.t, self.ledger,
                    ident.law.hold(), window, why)
        if ident.t is not None and self.period:
            lost = self.lost_in_window(ident.t)
            expected = window / self.period
            if lost > LOSS_LIMIT * expected:
                why = 'lost %d of %d samples in the last %g s' % (lost, int(expected), window)
                for k in res.trusted:
                    if res.trusted[k]:
                        res.trusted[k] = False
                        res.reasons[k] = why
        return res


def _join(parts: Sequence[History]) -> History:
    """Return consecutive histories as one."""
    if len(parts) == 1:
        return parts[0]
    return History(*[np.concatenate([getattr(p, f) for p in parts])
                     for f in ('t', 'theta', 'errors', 'zhat')])


def admissible(ident: Identifier, period: Optional[float],
               hint: bool = True) -> Optional[str]:
    """
    Return None if ``ident``'s model and gains suit the sample ``period``, else the problem.

    The checks of :mod:`.limits`: the period resolves the model's fastest rate (else the
    stamps are likely in ms or ns), and the law's gains and power window cannot only
    diverge at this period.  None period: not known yet, nothing to check.  ``hint``:
    suggest a time unit when the period is too long (stamps in ms or ns).
    """
    if period is None:
        return None
    rate = fastest_rate(ident.chi, [f.mu for f in ident.model.filters])
    problem = check_period(period, rate, hint)
    if problem:
        return problem
    opts = ident.law_options
    chi_p = dict(zip(ident.parameter_names, ident.law.chi_p.tolist()))
    gamma = dict(zip(ident.parameter_names, ident.gamma.tolist()))
    return check_gains(period, gamma, chi_p, str(opts.get('gain_scaling')),
                       float(opts.get('power_window', math.inf)), rate)


def health(guard: Guard, identifiable: dict) -> tuple[str, str, list[tuple[str, object]]]:
    """
    Return (level, message, key-values) of the trust rule for a live report.

    ``level`` is ``'ERROR'`` on divergence or when lost samples make the results
    unreliable (rule 7), ``'WARN'`` while any parameter is untrusted, else ``'OK'``;
    ``message`` says why in one line (empty when OK); a loss the middleware reported
    is an ERROR too until warm-up and one window have passed.  Key-values: ``lost
    samples`` (stamp steps and reported losses, each sample once), ``lost messages
    (middleware)`` (as reported), ``diverged``, and per model and physical parameter
    ``trusted <name>`` and, if untrusted, ``reason <name>``.
    """
    trust = guard.verdict(identifiable)
    led = guard.ledger
    pairs: list[tuple[str, object]] = [
        ('signal delays', 'not judged yet' if guard.compensation is None
         else guard.compensation.describe()),
        ('lost samples', led.lost),
        ('lost messages (middleware)', guard.reported),
        ('diverged', 'no' if led.diverged is None else 'at t=%.6g s: %s'
         % (led.diverged.t, led.diverged.detail))]
    pairs += [('trusted ' + k, v) for k, v in trust.trusted.items()]
    pairs += [('reason ' + k, r) for k, r in trust.reasons.items()]
    untrusted = [k for k, ok in trust.trusted.items() if not ok]
    if led.diverged is not None:
        return 'ERROR', 'diverged at t=%.6g s (%s): adaptation stopped, last good estimates ' \
            'restored; ~/reset to start again' % (led.diverged.t, led.diverged.detail), pairs
    lossy = [k for k in untrusted if trust.reasons[k].startswith(('lost ', 'samples lost '))]
    if lossy:
        return 'ERROR', trust.reasons[lossy[0]] + ': results unreliable', pairs
    if untrusted:
        first = trust.reasons[untrusted[0]]
        same = [k for k in untrusted if trust.reasons[k] == first]
        return 'WARN', 'not trusted: %s (%s)' % (
            first, ', '.join(same) if len(same) < len(trust.trusted) else 'all'), pairs
    return 'OK', '', pairs
