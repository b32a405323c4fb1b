# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Sensor latency: how late each signal is relative to the others, found from the data.

A real sensor reports late (a filter in the driver, a bus, a stamp taken at publication):
the value stamped t was measured at t - d.  The identifier takes every signal of a sample
at the same instant, so a late signal is a model error the law absorbs into wrong
estimates (y one sample late at 100 Hz: a_y, b_y 14 % off on an independent simulation,
with a prediction error under 1 % of the output).

**Estimate.**  Per equation o of the model, z_o' = theta_o^T phi_o (the model the
observer (15) is built on).  Filtered by F = 1/(s + chi_o) it is the linear regression

    Y_o = z_o - chi_o F[z_o] = F[phi_o]^T theta_o    (after the filters' transient),

whose regressors and outputs are the model's own (:class:`.analysis.recording.Probe`: the
same expressions, filters (35), interpolation; F is stepped exactly for a first-order
hold, :func:`.filters.foh_filter`).  A signal s used d_s later than the others shifts
both sides; to first order in d_s, by d_s times their sensitivity to a shift of s
(central differences over one sample).  The delays and the parameters are fitted
together (Gauss-Newton, the parameters solved per equation, the delays over all
equations, each equation's rows scaled by its output's RMS); when a delay exceeds half
a sample the data are shifted by it and the fit repeated once, so the linearisation
holds for delays of several samples.  A common delay of every signal changes nothing
(the equations are time-invariant): delays are **relative**, the earliest signal is 0.
A signal no equation uses (tracking's ``x1``) is not judged.

The fit uses the last :data:`SPAN` excitation windows, moves a delay by at most 2 samples
per step, and judges nothing when a delay ends beyond :data:`MAX_DELAY` samples or the data
cannot tell a delay from the parameters (:data:`MAX_INFLATION`).

**Significant** when larger than 4 standard deviations (from the fit's residual, with
the samples counted per time constant of the filter, since the residual is coloured)
and than :data:`RESOLUTION` sample periods.  Cost: 1 + 2 S runs of the probe per round
(S the signals used), about a third of one identification each.

**Compensation** (:func:`shift`): the samples of signal s at t take its value at
t + d_s, interpolated as the model interpolates s between samples (linear, or held for
``hold``); the last samples, where t + d_s is past the data, are dropped.  No rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Dict, Mapping, Optional, Sequence

import numpy as np

from .filters import foh_filter
from .models import Model

__all__ = ['Compensation', 'Delays', 'estimate', 'held', 'Latency', 'RESOLUTION', 'settings',
           'shift', 'SIGNIFICANT']

RESOLUTION = 0.1
"""A delay under this many sample periods is not significant (nor compensated)."""
SIGNIFICANT = 4.0
"""... nor one under this many standard deviations."""
MAX_DELAY = 25.0
"""Delays judged at most, in sample periods (a fit beyond: not judged)."""
MAX_INFLATION = 1e4
"""Largest variance inflation of a delay's column by the parameters' (identifiability)."""
_STEP = 2.0     # samples a Gauss-Newton step may move a delay
SPAN = 2.0
"""Excitation windows of data (the last ones) the delays are estimated on."""
JUMP = 20.0
"""A sample step this many times a signal's median step is a jump (:func:`held`)."""
JUMPS = 3
"""... and this many such jumps make a stepping signal."""
_ITERATIONS = 10
_ROUNDS = 4       # further rounds at most, each on the data shifted by the delays so far
_SPAN = 3       # samples each side of the central differences (noise: not one)
_MIN_SAMPLES = 200


@dataclass
class Delays:
    """
    The delays of a model's signals found in data (module docstring).

    ``delay`` and ``std`` per signal in s (NaN where not judged: no equation uses it, or
    too few samples); ``uses`` (equations, signals) says which equation a signal enters;
    ``period`` the data's sample period; ``explained`` per equation (``outputs``), the
    RMS of the filtered equation error the delays remove, relative to the RMS of its
    output (0: none, or worse with them).
    """

    signals: tuple
    delay: np.ndarray
    std: np.ndarray
    uses: np.ndarray
    period: float
    explained: Dict[str, float]
    outputs: tuple = ()

    @property
    def judged(self) -> np.ndarray:
        """Return, per signal, whether its delay was estimated."""
        return np.isfinite(self.delay)

    @property
    def credible(self) -> np.ndarray:
        """
        Return, per signal, whether every equation it enters fits better with the delays.

        A sensor's latency is in every equation that uses the signal; a "delay" that one
        equation wants and the others do not is that equation's own model error (a relay
        switching between samples, corrector_paper's (41) at 20 Hz), not latency.
        """
        better = np.array([self.explained.get(o, 0.0) > 0 for o in self.outputs])
        return np.array([bool(np.all(better[self.uses[:, j]])) if self.uses[:, j].any()
                         else False for j in range(len(self.signals))])

    @property
    def significant(self) -> np.ndarray:
        """Return, per signal, whether the delay found counts (the module docstring's rule)."""
        with np.errstate(invalid='ignore'):
            return self.judged & (np.abs(self.delay) > RESOLUTION * self.period) & (
                np.abs(self.delay) > SIGNIFICANT * self.std) & self.credible

    def by_name(self) -> Dict[str, Optional[float]]:
        """Return the delay per signal (None where not judged)."""
        return {s: (float(d) if math.isfinite(d) else None)
                for s, d in zip(self.signals, self.delay.tolist())}


def held(model: Model, values: np.ndarray) -> np.ndarray:
    """
    Return, per signal, whether it is held between samples (``hold``, or it steps).

    A signal declared ``hold``, or one with :data:`JUMPS` sample steps of more than
    :data:`JUMP` times its median step (a PRBS or steps, whose median step is 0; a state
    a step input drives through a direct feedthrough, the corrector's x2 under a PRBS):
    the equations it enters are not used for the delays (:func:`estimate`).
    """
    v = np.asarray(values, dtype=float)
    out = np.array([model.interpolation.get(s, 'linear') == 'hold' for s in model.signals])
    if v.shape[0] >= 3:
        step = np.abs(np.diff(v, axis=0))
        out |= np.sum(step > JUMP * np.median(step, axis=0), axis=0) >= JUMPS
    return out


def _none(model: Model, period: float) -> Delays:
    n = len(model.signals)
    return Delays(tuple(model.signals), np.full(n, np.nan), np.full(n, np.nan),
                  np.zeros((len(model.equations), n), dtype=bool), float(period),
                  dict.fromkeys(model.output_names, 0.0), tuple(model.output_names))


def shift(t: np.ndarray, values: np.ndarray, delays: Sequence[float],
          hold: Sequence[bool] = ()) -> tuple[np.ndarray, np.ndarray]:
    """
    Return (t, values) with signal j taken at t + delays[j] (compensation; module docstring).

    ``hold[j]`` True: signal j is held between samples (zero-order), else linear.  The
    samples whose t + max(delay) is past the last stamp are dropped; a negative delay
    takes values before the first stamp as the first value.
    """
    t = np.asarray(t, dtype=float)
    v = np.array(values, dtype=float)
    d = np.asarray(delays, dtype=float)
    if not t.shape[0] or not np.any(d != 0):
        return t, v
    keep = t + max(float(np.max(d)), 0.0) <= t[-1]
    for j, dj in enumerate(d.tolist()):
        if dj == 0:
            continue
        at = t + dj
        if j < len(hold) and hold[j]:
            i = np.clip(np.searchsorted(t, at, side='right') - 1, 0, t.shape[0] - 1)
            v[:, j] = v[i, j]
        else:
            v[:, j] = np.interp(at, t, v[:, j])
    return t[keep], v[keep]


def _filtered(cols: np.ndarray, rate: float, h: float) -> np.ndarray:
    """Return F[cols] column by column, F = 1/(s + rate), first-order hold, at rest."""
    out = np.empty_like(cols)
    for j in range(cols.shape[1]):
        out[:, j] = foh_filter(np.ascontiguousarray(cols[:, j]), rate, h, 0.0)
    return out


def _regression(model: Model, probe, t: np.ndarray, values: np.ndarray, h: float,
                skip: int):
    """Return per equation (Y, X) of the filtered regression (module docstring)."""
    phi, z = probe.feed(t, values)
    probe.reset()
    index = {p: i for i, p in enumerate(model.params)}
    out = []
    for o, e in enumerate(model.equations):
        cols = np.column_stack([z[:, o]] + [phi[:, o, index[p]] for p in e.params])
        f = _filtered(cols, e.chi, h)
        f[:, 0] = cols[:, 0] - e.chi * f[:, 0]
        out.append((f[skip:, 0], f[skip:, 1:]))
    return out


def _moved(values: np.ndarray, j: int, step: int) -> np.ndarray:
    v = values.copy()
    if step > 0:
        v[:-step, j] = values[step:, j]
        v[-step:, j] = values[-1, j]
    else:
        v[-step:, j] = values[:step, j]
        v[:-step, j] = values[0, j]
    return v


# Products of the tall regression matrices by einsum's own loops, not BLAS: BLAS splits
# them over its threads, and the rounding then depends on how many there are (a Dask
# worker has one, a command as many as cores), so the same data would give delays that
# differ in their last digits from one machine or worker to the next.

def _gram(a: np.ndarray) -> np.ndarray:
    """Return a^T a, the same to the last bit whatever BLAS's threads."""
    return np.einsum('ij,ik->jk', a, a)


def _tmv(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return a^T b (``b`` a vector), the same to the last bit whatever BLAS's threads."""
    return np.einsum('ij,i->j', a, b)


def _mv(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Return a x (``x`` a vector), the same to the last bit whatever BLAS's threads."""
    return np.einsum('ij,j->i', a, x)


def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return the least-squares solution of a x = b (normal equations, columns scaled)."""
    norm = np.sqrt(np.einsum('ij,ij->j', a, a))
    norm[norm == 0] = 1.0
    an = a / norm
    return np.linalg.lstsq(_gram(an), _tmv(an, b), rcond=None)[0] / norm


def _sensitivities(model: Model, probe, t, values, h, skip):
    """Return (sens, uses): per equation and signal d(Y, X)/d(shift) or None; who uses what."""
    m, n = len(model.equations), len(model.signals)
    sens = [[None] * n for _ in range(m)]
    uses = np.zeros((m, n), dtype=bool)
    for j in range(n):
        plus = _regression(model, probe, t, _moved(values, j, _SPAN), h, skip)
        minus = _regression(model, probe, t, _moved(values, j, -_SPAN), h, skip)
        for o in range(m):
            dy = (plus[o][0] - minus[o][0]) / (2 * _SPAN * h)
            dx = (plus[o][1] - minus[o][1]) / (2 * _SPAN * h)
            if np.any(dy != 0) or np.any(dx != 0):
                uses[o, j] = True
                sens[o][j] = (dy, dx)
    return sens, uses


def _round(model: Model, probe, t, values, h, skip, sens, uses):
    """
    One Gauss-Newton fit of the delays around the data as given: (delay, cov, explained).

    ``sens``, ``uses``: :func:`_sensitivities` (of the data as first given: they change
    little with a shift of a few samples, so later rounds reuse them).
    """
    base = _regression(model, probe, t, values, h, skip)
    m, n = len(model.equations), len(model.signals)
    k = base[0][0].shape[0]         # a shifted run lost its last samples
    sens = [[None if d is None else (d[0][:k], d[1][:k]) for d in row] for row in sens]
    used = [j for j in range(n) if uses[:, j].any()]
    if len(used) < 2:
        return None
    free = used[1:]                 # the first is the reference: its shift is 0
    scale = [1.0 / max(float(np.sqrt(np.mean(y ** 2))), 1e-300) for y, _ in base]
    c = np.zeros(n)

    def current(o):
        y, x = base[o]
        y = y.copy()
        x = x.copy()
        for j in free:
            if sens[o][j] is not None and c[j]:
                y += c[j] * sens[o][j][0]
                x += c[j] * sens[o][j][1]
        return y, x

    theta = []
    for o in range(m):
        y, x = base[o]
        theta.append(_solve(x, y) if x.shape[1] else np.zeros(0))
    sizes = [th.shape[0] for th in theta]
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
    width = int(offsets[-1]) + len(free)
    for _ in range(_ITERATIONS):
        # Gauss-Newton on (theta, c) together: r_o = Y_o(c) - X_o(c) theta_o.
        rows, target = [], []
        for o in range(m):
            y, x = current(o)
            r = y - _mv(x, theta[o])
            jac = np.zeros((y.shape[0], width))
            jac[:, offsets[o]:offsets[o + 1]] = -x
            for i, j in enumerate(free):
                if sens[o][j] is not None:
                    dy, dx = sens[o][j]
                    jac[:, offsets[-1] + i] = dy - _mv(dx, theta[o])
            rows.append(jac * scale[o])
            target.append(-r * scale[o])
        a = np.vstack(rows)
        b = np.concatenate(target)
        step = _solve(a, b)
        move = step[offsets[-1]:]
        big = float(np.max(np.abs(move))) if move.size else 0.0
        if big > _STEP * h:         # a trust region: the linearisation holds over samples
            step = step * (_STEP * h / big)
            move = step[offsets[-1]:]
        for o in range(m):
            theta[o] = theta[o] + step[offsets[o]:offsets[o + 1]]
        c[free] += move
        if np.max(np.abs(step[offsets[-1]:])) < 1e-4 * h:
            break
    res = b - _mv(a, step)
    # The residual is coloured by F: count one sample per filter time constant.  The
    # delays' covariance is taken with the parameters' (a delay the parameters can
    # mimic, as under one sinusoid, is uncertain, not significant).
    corr = max(1.0, 1.0 / (min(e.chi for e in model.equations) * h))
    dof = max(a.shape[0] / corr - a.shape[1], 1.0)
    sigma2 = float(np.einsum('i,i->', res, res)) / dof
    cov = np.zeros((n, n))
    norm = np.sqrt(np.einsum('ij,ij->j', a, a))
    norm[norm == 0] = 1.0
    an = a / norm
    with np.errstate(all='ignore'):
        inverse = np.linalg.pinv(_gram(an))
        full = inverse / np.outer(norm, norm) * sigma2
    block = full[offsets[-1]:, offsets[-1]:]
    cov[np.ix_(free, free)] = np.where(np.isfinite(block), block, np.inf)
    # How much of each delay's column the parameters' (and the other delays') explain: a
    # variance inflation over MAX_INFLATION means the data cannot tell that delay from a
    # change of the parameters (one sinusoid: a shift is a phase, a parameter does it too).
    inflation = np.full(n, np.nan)
    inflation[free] = np.diag(inverse)[offsets[-1]:]
    delay = np.full(n, np.nan)
    delay[used] = c[used]
    explained = {}
    for o, e in enumerate(model.equations):
        y0, x0 = base[o]
        t0 = _solve(x0, y0) if x0.shape[1] else np.zeros(0)
        before = float(np.mean((y0 - _mv(x0, t0)) ** 2))
        y, x = current(o)
        after = float(np.mean((y - _mv(x, theta[o])) ** 2))
        scale2 = float(np.mean(y0 ** 2)) or 1.0
        explained[e.name] = math.sqrt(max(before - after, 0.0) / scale2)
    return delay, cov, explained, inflation


def estimate(model: Model, t: np.ndarray, values: np.ndarray) -> Delays:
    """
    Return the delays of ``model``'s signals in the samples ``t`` (s), ``values`` (N, signals).

    Judged on the last :data:`SPAN` excitation windows (a latency is a constant of the
    sensor; the cost grows with the samples).  Rows with a non-finite value or a stamp not
    after the previous one are left out.  Not judged (NaN) with fewer than 200 usable
    samples after the filters' transient.
    """
    from .analysis.recording import Probe

    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.shape[0] and np.isfinite(t[-1]):
        first = int(np.searchsorted(t, t[-1] - SPAN * float(model.excitation['window'])))
        t, v = t[first:], v[first:]
    ok = np.all(np.isfinite(v), axis=1) & np.isfinite(t)
    t, v = t[ok], v[ok]
    if t.shape[0] > 1:
        newer = np.concatenate([[True], t[1:] > np.maximum.accumulate(t)[:-1]])
        t, v = t[newer], v[newer]
    steps = np.diff(t)
    h = float(np.median(steps)) if steps.size else math.nan
    if not (h > 0):
        return _none(model, h if math.isfinite(h) else 0.0)
    slowest = min([e.chi for e in model.equations] + [f.mu for f in model.filters])
    skip = int(math.ceil(5.0 / (slowest * h)))
    if t.shape[0] - skip < _MIN_SAMPLES:
        return _none(model, h)
    probe = Probe(model)
    sens, uses = _sensitivities(model, probe, t, v, h, skip)
    # An equation with a held (stepping) signal is left out: when its steps fell within a
    # sample interval (up to one sample, the step check's ``steps``) and a latency of
    # another signal cannot be told apart (a PRBS on the samples "made" x 0.47 samples late).
    stepping = held(model, v)
    uses[(uses & stepping[None, :]).any(axis=1), :] = False
    got = _round(model, probe, t, v, h, skip, sens, uses)
    if got is None:
        return _none(model, h)
    delay, cov, explained, inflation = got
    for _ in range(_ROUNDS):
        move = np.nan_to_num(delay)
        if np.max(np.abs(move - np.min(move[np.isfinite(delay)]))) <= 0.05 * h:
            break
        again = _round(model, probe, *shift(t, v, move), h, skip, sens, uses)
        if again is None:
            break
        step = np.nan_to_num(again[0])
        delay = delay + step
        cov, inflation = again[1], again[3]
        if np.max(np.abs(step)) <= 0.05 * h:
            break
    if not np.all(np.abs(delay[np.isfinite(delay)]) <= MAX_DELAY * h) or np.any(
            inflation[np.isfinite(inflation)] > MAX_INFLATION):
        return _none(model, h)      # no fit within MAX_DELAY samples, or not identifiable
    low = int(np.nanargmin(delay))
    var = np.diag(cov) + cov[low, low] - 2.0 * cov[:, low]
    std = np.where(np.isfinite(delay), np.sqrt(np.maximum(var, 0.0)), np.nan)
    return Delays(tuple(model.signals), delay - delay[low], std, uses, h, explained,
                  tuple(model.output_names))


def settings(model: Model, given: Mapping[str, object]) -> Dict[str, object]:
    """
    Return the delay setting per signal: ``'auto'`` or a number of seconds (``given``).

    ``given`` maps signal names to ``'auto'``, a number (``0``: none) or its text; the
    others are ``'auto'``.  ValueError naming the signal for an unknown one or a bad value.
    """
    out: Dict[str, object] = dict.fromkeys(model.signals, 'auto')
    for name, value in given.items():
        if name not in out:
            raise ValueError("delay: model '%s' has no signal '%s' (signals: %s)"
                             % (model.name, name, ', '.join(model.signals)))
        out[name] = parse(value, 'delay of %s' % name)
    return out


def parse(value: object, field: str) -> object:
    """Return ``'auto'`` or a finite number of seconds >= 0; ValueError naming ``field``."""
    if isinstance(value, str):
        text = value.strip()
        if text == 'auto':
            return 'auto'
        try:
            value = float(text)
        except ValueError:
            raise ValueError("%s must be 'auto' or a number of seconds >= 0, got %r"
                             % (field, text)) from None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and 0 <= value <= 10.0):
        raise ValueError("%s must be 'auto' or a number of seconds in [0, 10], got %r"
                         % (field, value))
    return float(value)


@dataclass
class Compensation:
    """
    What was done about latency in a run: the delays found, the settings, what was applied.

    ``found`` are the delays in the data as received; ``setting`` per signal ``'auto'``
    or seconds; ``applied`` per signal the shift taken (s): the found delay where it is
    ``auto`` and significant, the setting where it is a number, else 0.
    """

    found: Delays
    setting: Dict[str, object]
    applied: np.ndarray

    @classmethod
    def decide(cls, found: Delays, setting: Mapping[str, object]) -> 'Compensation':
        """Return the compensation of ``found`` under ``setting`` (per signal)."""
        sig = found.significant
        applied = np.zeros(len(found.signals))
        for j, s in enumerate(found.signals):
            value = setting.get(s, 'auto')
            if value == 'auto':
                applied[j] = found.delay[j] if sig[j] else 0.0
            else:
                applied[j] = float(value)
        return cls(found, dict(setting), applied)

    def late(self) -> np.ndarray:
        """Return, per signal, whether a significant delay is left after the compensation."""
        found = self.found
        left = found.delay - self.applied
        if not np.any(np.isfinite(left)):
            return np.zeros(left.shape, dtype=bool)
        left = left - np.nanmin(left)
        with np.errstate(invalid='ignore'):
            return found.judged & (np.abs(left) > RESOLUTION * found.period) & (
                np.abs(left) > SIGNIFICANT * found.std) & found.credible

    def late_parameters(self, model: Model) -> Dict[str, list]:
        """Return ``['late']`` per model and physical parameter a late signal's equations use."""
        late = self.late()
        if not late.any():
            return {}
        params = {p for o, e in enumerate(model.equations)
                  if (self.found.uses[o] & late).any() for p in e.params}
        deps = model.physical_dependencies()
        names = params | {q for q, used in deps.items() if params & set(used)}
        return {n: ['late'] for n in names}

    def late_signals(self) -> list:
        """Return the names of the signals left late."""
        return [s for s, bad in zip(self.found.signals, self.late().tolist()) if bad]

    def report(self) -> Dict[str, Optional[dict]]:
        """Return ``signal_delays`` of the result (docs: per signal, or None if not judged)."""
        found = self.found
        late = self.late()
        out: Dict[str, Optional[dict]] = {}
        for j, s in enumerate(found.signals):
            d = found.delay[j]
            setting = self.setting.get(s, 'auto')
            if not math.isfinite(d) and setting == 'auto':
                out[s] = None
                continue
            out[s] = {'estimate': float(d) if math.isfinite(d) else None,
                      'std': float(found.std[j]) if math.isfinite(found.std[j]) else None,
                      'setting': setting, 'applied': float(self.applied[j]),
                      'late': bool(late[j])}
        return out

    def describe(self) -> str:
        """Return the delays in one line for the diagnostics, e.g. ``y 10 ms (compensated)``."""
        late = self.late()
        parts = []
        for j, s in enumerate(self.found.signals):
            d = self.found.delay[j]
            if not math.isfinite(d):
                continue
            text = '%s %.3g ms' % (s, 1e3 * d)
            if self.applied[j]:
                text += ' (compensated %.3g ms)' % (1e3 * self.applied[j])
            if late[j]:
                text += ' (LATE, not compensated)'
            parts.append(text)
        return ', '.join(parts) if parts else 'not judged'


class Latency:
    """
    Latency live: estimated over a start-up window of samples, then compensated.

    identifier_node cannot see the future, nor the whole run: it buffers the samples of
    its first ``startup`` seconds (the model's excitation window; a gap starts the buffer
    afresh), estimates the delays on them (:func:`estimate`, once: a few tenths of a
    second for 5000 samples), decides the compensation under ``setting``
    (:meth:`Compensation.decide`) and from then on feeds each sample once the samples
    its delayed signals need have arrived: the identifier lags the stream by the largest
    delay.  The first compensated sample restarts the segment (disturbance ``delay``:
    estimates kept, warm-up plus one window of compensated data before a result).  At a
    gap the samples waiting for their future are dropped (at most the largest delay).
    """

    def __init__(self, model: Model, setting: Mapping[str, object], startup: float):
        self.model = model
        self.setting = dict(setting)
        self.startup = float(startup)
        self.hold = [model.interpolation.get(s, 'linear') == 'hold' for s in model.signals]
        self.clear()

    def clear(self) -> None:
        """Forget the delays and the buffers (a new run)."""
        self.compensation: Optional[Compensation] = None
        self._t: list = []
        self._v: list = []
        self._line: list = []
        self._started = False     # the first compensated sample has been fed
        self._boundary = False

    @property
    def active(self) -> bool:
        """Return True once a compensation shifts some signal."""
        return self.compensation is not None and bool(np.any(self.compensation.applied))

    def status(self) -> str:
        """Return what the latency stage is doing, in one line."""
        if self.compensation is None:
            have = self._t[-1] - self._t[0] if self._t else 0.0
            return 'estimating (%.3g of %.3g s of samples)' % (have, self.startup)
        return self.compensation.describe()

    def restart(self) -> None:
        """Drop the waiting samples, keep the delays (a reset or a loop of the stream)."""
        self._line.clear()
        self._boundary = True
        if self.compensation is None:
            self._t.clear()
            self._v.clear()

    def push(self, t: float, values, gap: bool) -> list:
        """
        Take one accepted sample; return the samples to identify as (t, values, gap).

        ``gap``: the gate found a gap before it.  The first compensated sample comes
        with ``gap`` ``'delay'`` (a segment boundary of its own).
        """
        if self.compensation is None:
            if gap:
                self._t.clear()
                self._v.clear()
            self._t.append(float(t))
            self._v.append(list(values))
            if self._t[-1] - self._t[0] >= self.startup:
                found = estimate(self.model, np.array(self._t), np.array(self._v))
                self.compensation = Compensation.decide(found, self.setting)
                self._t, self._v = [], []
            return [(t, values, gap)]
        if not self.active:
            return [(t, values, gap)]
        if gap:
            self._line.clear()
            self._boundary = True
        self._line.append((float(t), np.asarray(values, dtype=float)))
        return self._emit()

    def _emit(self) -> list:
        d = self.compensation.applied
        reach = float(np.max(d))
        line = self._line
        newest = line[-1][0]
        out = []
        while line and line[0][0] + reach <= newest:
            t0, v0 = line[0]
            v = v0.copy()
            for j, dj in enumerate(d.tolist()):
                if dj:
                    v[j] = self._at(t0 + dj, j)
            kind = 'delay' if not self._started else self._boundary
            self._started = True
            self._boundary = False
            out.append((t0, v, kind))
            line.pop(0)
        return out

    def _at(self, x: float, j: int) -> float:
        """Return signal j at time x from the waiting samples (linear, or held)."""
        line = self._line
        for i in range(1, len(line)):
            tb = line[i][0]
            if tb >= x:
                ta, va = line[i - 1][0], line[i - 1][1][j]
                if tb == x:
                    return float(line[i][1][j])
                if self.hold[j]:
                    return float(va)
                vb = line[i][1][j]
                return float(va + (x - ta) / (tb - ta) * (vb - va))
        return float(line[-1][1][j])
