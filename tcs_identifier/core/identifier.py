# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The identifier: one object that turns stamped samples into parameter estimates.

:class:`Identifier` is the only code path from samples to estimates: the ROS node
calls :meth:`Identifier.step` per message, ``tcs-identify`` calls
:meth:`Identifier.run` on a CSV or a bag, and both produce the same numbers because
``run`` is ``step`` applied to many samples at once (same segments, same arithmetic).

Between two samples the measured signals are taken as linear in time (or held, per
the model's ``interpolation``).  The interval is split where the argument of an
``abs``/``sign`` crosses zero (so relay outputs such as u = |x1| sign(x2) of eq (38) are
integrated piecewise), filters (35) are stepped exactly for that input (:mod:`.filters`),
and the law (:mod:`.laws`) takes its step over each piece; all of it runs in one
kernel compiled per model and law (:mod:`.kernel`, loop :mod:`.sampleloop`), whatever
the gains.  dt comes from the stamps and may vary.

``step`` and ``run`` are the low-level calls: they refuse a NaN/Inf value, a stamp not
after the last one or a non-finite regressor with a :class:`SampleError` (nothing
changes), but keep no time origin and no policy for bad samples; the nodes and
commands reach them through the sample gate, which owns both.
"""

from dataclasses import dataclass
import math
from types import ModuleType
from typing import Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

from .identifiability import assess, BLOCKS, GramWindow, Identifiability
from .kernel import compile_kernel
from .laws import LAWS
from .models import load_model, Model, ModelError, unresolved
from .relays import relays
from .sampleloop import layout, REASONS
from .uncertainty import standard_deviations
from ..dependencies import require
from ..errors import TcsError


def _positive(group: str, key: str, value: object) -> float:
    """Return ``value`` as a float if it is a finite number > 0; ValueError otherwise."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and value > 0):
        raise ValueError("%s['%s'] must be a positive number, got %r" % (group, key, value))
    return float(value)


SampleValues = Union[Sequence[float], np.ndarray, Mapping[str, float]]
"""A sample's values: in :attr:`Identifier.signal_names` order, or by name."""


class SampleError(TcsError, ValueError):
    """
    A sample was rejected; nothing in the identifier changed.  ``reason`` is a short code.

    ``history`` (set by :meth:`Identifier.run`) holds the samples processed before it.
    """

    fields = ('reason', 'history')

    def __init__(self, reason: str, message: str) -> None:
        """Store the one-line message and the reason code."""
        super().__init__(message, reason=reason)


@dataclass
class History:
    """Estimates and prediction errors after each processed sample."""

    t: np.ndarray        # (K,)   (theta, errors, zhat: views of one (K, n + 2m) array)
    theta: np.ndarray    # (K, n) model parameter estimates
    errors: np.ndarray   # (K, m) prediction errors e_o = zhat_o - z_o
    zhat: np.ndarray     # (K, m) model outputs


_CHUNK = 20000

INTERVAL_SAMPLES = 50
"""Samples at the start of a segment whose median interval is its h (Law.bind_interval)."""

_WARM: set = set()
"""Kernels whose sample loop has been compiled in this process (Identifier._warm)."""


class Identifier:
    """
    Online identifier for a :class:`~tcs_identifier.core.models.Model`.

    Samples are ``(t, values)`` with ``values`` in :attr:`signal_names` order (or a
    mapping by name).  The first sample initialises filters (p(t0) = 0, eq 35) and
    model outputs (zhat(t0) = z(t0)); each later sample advances the law.
    """

    def __init__(self, model: Union[Model, str],
                 law_options: Optional[Mapping[str, object]] = None) -> None:
        """Compile ``model`` (a Model, a shipped name or a path); ``law_options`` as set_law."""
        self.model = model if isinstance(model, Model) else load_model(model)
        m = self.model
        if m.auto:
            raise ModelError('%s: model %r: %s is auto: derive it from the data first '
                             '(core/derive.resolve; tcs-identify does)'
                             % (m.source, m.name, unresolved(m)))
        self.signal_names = m.signals
        self.parameter_names = m.params
        self.output_names = m.output_names
        self.physical_names = tuple(m.physical)
        self._sig_index = {s: i for i, s in enumerate(m.signals)}
        self._pindex = {p: i for i, p in enumerate(m.params)}
        self.gamma = np.array([m.gamma[p] for p in m.params])
        self.chi = np.array([e.chi for e in m.equations])
        self._kernels: Dict[Callable, ModuleType] = {}
        self._interval: Optional[float] = None      # h of the segment (Law.bind_interval)
        self._stamps: Optional[List[float]] = None  # its first stamps, until h is known
        self.law_name, self._options = self._law_config(m.law, law_options or {})
        self._make_law()
        self.reset()

    # -- configuration ---------------------------------------------------------------------

    @property
    def law_options(self) -> Dict[str, object]:
        """Return the checked options of the law in use (its ``type`` included)."""
        return dict(self._options, type=self.law_name)

    def _law_config(self, current: Mapping[str, object],
                    changes: Mapping[str, object]) -> Tuple[str, Dict[str, object]]:
        """Return the law name and its checked options after ``changes``; ValueError if bad."""
        name = str(changes.get('type', current.get('type', self.model.law['type'])))
        if name not in LAWS:
            raise ValueError("law type '%s' is not known (known: %s)"
                             % (name, ', '.join(sorted(LAWS))))
        law = LAWS[name]
        own = {o.name for o in law.options}
        base = {k: v for k, v in current.items() if k in own and k != 'type'}
        if name != current.get('type'):
            # Options the new law shares with the model file's block keep the values
            # written there (not values derived for the file's law, such as its warmup).
            written = self.model.raw.get('law') or {}
            base = {k: v for k, v in self.model.law.items()
                    if k in own and k != 'type' and k in written}
            base.update({k: v for k, v in self.model.derived_law.items() if k in own})
            base = law.check_options(base) if base else None
        given = {k: v for k, v in changes.items() if k != 'type'}
        return name, law.check_options(given, base)

    def _make_law(self) -> None:
        """Build the law from the gains and options; its kernel is compiled once per law."""
        m = self.model
        chi_p = np.zeros(len(m.params))
        count = np.zeros(len(m.params))
        for o, e in enumerate(m.equations):
            for p in e.params:
                chi_p[self._pindex[p]] += self.chi[o]
                count[self._pindex[p]] += 1
        chi_p /= np.maximum(count, 1)
        self.law = LAWS[self.law_name](len(m.params), len(m.equations), self.chi,
                                       self.gamma, chi_p, self._options)
        bounds = [m.bounds.get(p, (-math.inf, math.inf)) for p in m.params]
        self.law.bind(np.array([m.initial[p] for p in m.params]),
                      np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds]))
        self.law.bind_relays(relays(m, self.chi))
        self.law.bind_signals(len(m.signals))
        self.law.bind_filters(tuple(f.mu for f in m.filters))
        step = type(self.law).step      # the class's function (an instance would bind it)
        self._kernel = self._kernels.get(step)
        if self._kernel is None:
            for module in type(self.law).requires:
                require(module, 'the %s law' % self.law_name)
            self._kernel = self._kernels[step] = compile_kernel(
                m, step, type(self.law).switching, type(self.law).signals)
        self.law.bind_interval(self._interval, self._kernel)
        self._lp = self.law.params()
        self._warm()

    def _warm(self) -> None:
        """
        Compile the kernel's sample loop now, on two scratch samples (once per kernel).

        numba compiles on first use, which on a machine's first run takes seconds; done
        here, that wait falls on the construction (or the law switch), not on the first
        samples of a live stream, where it would drop messages.
        """
        if self._kernel in _WARM:
            return
        m = self.model
        n, k = len(m.params), len(m.equations)
        parts = layout(len(m.signals), len(m.filters), n, k)
        state = np.zeros(sum(size for _, size in parts.values()))
        ls = self.law.new_state(np.zeros(k), np.zeros(n))
        self._kernel.advance(np.array([1.0, 2.0]), np.zeros((2, len(m.signals))), state, ls,
                             self._lp, np.zeros((0, n + 2 * k)))
        _WARM.add(self._kernel)

    def set_gains(self, chi: Optional[Mapping[str, float]] = None,
                  gamma: Optional[Mapping[str, float]] = None,
                  law_options: Optional[Mapping[str, object]] = None) -> None:
        """
        Change gains at run time without touching the estimates.

        ``chi`` maps equation names to chi_o, ``gamma`` maps parameter names to gamma_i,
        ``law_options`` updates options of the law in use (e.g. ``power_window``; the
        law's own declarations check them, :mod:`.laws`) and may name another law in
        ``type`` (as :meth:`set_law`).  Values are checked first; on error nothing
        changes.  The compiled kernel does not depend on gains: nothing is recompiled.
        """
        new_chi = self.chi.copy()
        new_gamma = self.gamma.copy()
        for k, v in (chi or {}).items():
            if k not in self.output_names:
                raise ValueError("chi: unknown equation '%s' (equations: %s)"
                                 % (k, ', '.join(self.output_names)))
            new_chi[self.output_names.index(k)] = _positive('chi', k, v)
        for k, v in (gamma or {}).items():
            if k not in self._pindex:
                raise ValueError("gamma: unknown parameter '%s' (parameters: %s)"
                                 % (k, ', '.join(self.parameter_names)))
            new_gamma[self._pindex[k]] = _positive('gamma', k, v)
        name, opts = self._law_config(self.law_options, law_options or {})
        switched = name != self.law_name
        self.chi, self.gamma, self.law_name, self._options = new_chi, new_gamma, name, opts
        theta, zhat = self.estimates, self.zhat
        self._make_law()
        if switched or self._ls.shape[0] != self.law.state_size:
            # A new law, or a chi that changes the relay windows' nuisance terms (rls).
            self._ls = self.law.new_state(zhat, theta)

    def set_law(self, name: str, options: Optional[Mapping[str, object]] = None) -> None:
        """
        Switch to law ``name`` (a key of :data:`~.laws.LAWS`) keeping thetahat and zhat.

        The new law's own state (e.g. a covariance) starts afresh; ``options`` are its
        options (unnamed ones: the model file's values where the law shares them, else
        the law's defaults).  Checked first; on error nothing changes.
        """
        self.set_gains(law_options=dict(options or {}, type=name))

    # -- state -----------------------------------------------------------------------------

    def _allocate(self) -> None:
        """Make the state array of :mod:`.sampleloop` and the views the methods read."""
        m = self.model
        n, k = len(m.params), len(m.equations)
        self._parts = layout(len(m.signals), len(m.filters), n, k)
        size = sum(part[1] for part in self._parts.values())
        self._state = np.zeros(size)
        self._slot = {name: off for name, (off, _) in self._parts.items()}
        window = m.excitation['window']
        self.window = GramWindow(self._view('gram').reshape(BLOCKS, n, n),
                                 self._view('durations'), self._view('cursor'),
                                 float(window) / BLOCKS)
        self._tbuf = np.zeros(1)
        self._vbuf = np.zeros((1, len(m.signals)))
        self._nothing = np.zeros((0, n + 2 * k))
        self._nsig = len(m.signals)

    def _view(self, name: str) -> np.ndarray:
        offset, size = self._parts[name]
        return self._state[offset:offset + size]

    def reset(self) -> None:
        """Estimates back to their initial values; the next sample starts afresh."""
        adapt = self.adaptation if hasattr(self, '_state') else True
        if not hasattr(self, '_state'):
            self._allocate()
        self._state[:] = 0.0
        self._state[self._slot['block_length']] = self.window.block_length
        self.adaptation = adapt
        self.samples = 0
        self._started = False
        self.segment_start: Optional[float] = None
        self._fresh = True      # the next sample is taken as the first (reset, restart)
        m = len(self.output_names)
        self._theta0 = getattr(self, '_initial', None)
        if self._theta0 is None:
            self._theta0 = np.array([self.model.initial[p] for p in self.parameter_names])
        self._ls = self.law.new_state(np.zeros(m), self._theta0)

    def set_initial(self, estimates: Mapping[str, float]) -> None:
        """
        Start from ``estimates`` (by model parameter name) instead of the model's ``initial``.

        Kept by :meth:`reset`; an identifier that has not started takes them at once.
        ValueError for an unknown name or a non-finite value.
        """
        theta0 = self._theta0.copy()
        for k, v in estimates.items():
            if k not in self._pindex or not math.isfinite(float(v)):
                raise ValueError('initial estimate %s=%r: not a finite value of a model '
                                 'parameter (parameters: %s)'
                                 % (k, v, ', '.join(self.parameter_names)))
            theta0[self._pindex[k]] = float(v)
        self._initial = theta0
        self._theta0 = theta0
        if not self._started:
            self._ls = self.law.new_state(np.zeros(len(self.output_names)), theta0)

    def export_state(self) -> Dict[str, object]:
        """Return the whole per-sample state (sample loop, law, counts) as plain lists."""
        return {'law_type': self.law_name, 'started': self._started, 'fresh': self._fresh,
                'samples': self.samples, 'loop': self._state.tolist(),
                'segment_start': self.segment_start,
                'law': self._ls.tolist(), 'interval': self._interval,
                'stamps': None if self._stamps is None else list(self._stamps)}

    def restore_state(self, state: Mapping[str, object]) -> None:
        """Take a state from :meth:`export_state`; ValueError if it does not fit."""
        loop = np.asarray(state['loop'], dtype=float)
        law = np.asarray(state['law'], dtype=float)
        if state['law_type'] != self.law_name or loop.shape != self._state.shape or (
                law.shape != self._ls.shape):
            raise ValueError('saved state is of law %s with %d + %d values; this identifier '
                             'has law %s with %d + %d' % (state['law_type'], loop.size,
                                                          law.size, self.law_name,
                                                          self._state.size, self._ls.size))
        self._state[:] = loop
        self._ls = law.copy()
        self._started = bool(state['started'])
        # A restored run goes on from its last sample (unless it was saved right after a
        # reset or a gap's restart, when the next sample starts a segment anyway).
        self._fresh = bool(state.get('fresh', not self._started))
        self.samples = int(state['samples'])
        start = state.get('segment_start')
        self.segment_start = None if start is None else float(start)
        interval = state.get('interval')
        stamps = state.get('stamps')
        self._stamps = None if stamps is None else [float(x) for x in stamps]
        self._set_interval(None if interval is None else float(interval))

    def restart(self) -> None:
        """
        Start a new segment after a gap (:mod:`.segments`): estimates kept, the rest afresh.

        The next sample is taken like the first one: filters p = 0 (eq 35), zhat = z, a new
        law state from the current estimates (so the law's warm-up holds them while the
        filters' transient dies out); the excitation window starts empty.  The sample
        count goes on.
        """
        if not self._started:
            return
        self._theta0 = self.estimates
        for part in ('gram', 'durations', 'cursor'):
            self._view(part)[:] = 0.0
        self._fresh = True

    def set_estimates(self, theta: np.ndarray) -> None:
        """Replace the estimates (the divergence guard restores the last good ones)."""
        n = len(self.parameter_names)
        self.law.set_estimates(self._ls, np.asarray(theta, dtype=float).reshape(n))

    @property
    def adaptation(self) -> bool:
        """Adaptation on (True) or frozen (False: estimates held, observer running)."""
        return bool(self._state[self._slot['adapt']] > 0.5)

    @adaptation.setter
    def adaptation(self, on: bool) -> None:
        self._state[self._slot['adapt']] = 1.0 if on else 0.0

    @property
    def t(self) -> Optional[float]:
        """Return the stamp of the last processed sample [s] (None before the first)."""
        return float(self._state[self._slot['t']]) if self._started else None

    @property
    def errors(self) -> np.ndarray:
        """Return the prediction errors e_o = zhat_o - z_o at the last sample."""
        return self._view('errors').copy()

    @property
    def outputs(self) -> np.ndarray:
        """Return the model outputs z_o (measured side) at the last sample."""
        return self._view('z').copy()

    @property
    def regressors(self) -> np.ndarray:
        """Return the regressors phi (m, n) at the last sample."""
        return self._view('phi').reshape(len(self.output_names), -1).copy()

    @property
    def estimates(self) -> np.ndarray:
        """Return the model parameter estimates thetahat, in :attr:`parameter_names` order."""
        return self._ls[:len(self.parameter_names)].copy()

    @property
    def zhat(self) -> np.ndarray:
        """Return the model outputs zhat, one per equation."""
        n = len(self.parameter_names)
        return self._ls[n:n + len(self.output_names)].copy()

    def estimates_dict(self) -> Dict[str, float]:
        """Return the estimates by model parameter name."""
        return dict(zip(self.parameter_names, self.estimates.tolist()))

    def physical(self, theta: Optional[np.ndarray] = None) -> np.ndarray:
        """Physical parameters from the model parameters (the model file's ``parameters``)."""
        th = self.estimates if theta is None else np.asarray(theta, dtype=float)
        rows = np.ascontiguousarray(th.reshape(-1, len(self.parameter_names)))
        out = np.empty((rows.shape[0], len(self.physical_names)))
        if out.size:
            self._kernel.physical(rows, out)
        return out.reshape(th.shape[:-1] + (len(self.physical_names),))

    def standard_deviations(self) -> Tuple[Optional[np.ndarray], Optional[np.ndarray]]:
        """Return (std of estimates, std of physical parameters) or Nones (:mod:`.uncertainty`)."""
        return standard_deviations(self.law.covariance(self._ls), self.physical, self.estimates)

    def bias_status(self) -> Optional[str]:
        """Return what the law's noise-bias compensation did at the last sample (None: none)."""
        return self.law.bias_status(self._ls)

    def physical_dict(self) -> Dict[str, float]:
        """Return the physical parameters by name."""
        return dict(zip(self.physical_names, self.physical().tolist()))

    # -- samples ---------------------------------------------------------------------------

    def as_vector(self, values: SampleValues) -> np.ndarray:
        """Values in :attr:`signal_names` order from a sequence or a name mapping."""
        if isinstance(values, Mapping):
            try:
                return np.array([float(values[s]) for s in self.signal_names])
            except KeyError as exc:
                raise SampleError('missing', 'sample lacks signal %s (needs %s)'
                                  % (exc, ', '.join(self.signal_names))) from None
        v = np.asarray(values, dtype=float).reshape(-1)
        if v.shape[0] != len(self.signal_names):
            raise SampleError('missing', 'sample has %d values, model needs %d (%s)'
                              % (v.shape[0], len(self.signal_names),
                                 ', '.join(self.signal_names)))
        return v

    def step(self, t: float, values: SampleValues) -> None:
        """
        Process one sample (see class docstring); raises :class:`SampleError` if rejected.

        The low-level per-sample call (identifier_node reaches it through the sample
        gate): a NaN/Inf, a stamp not after the last one, or a non-finite regressor is
        refused with a :class:`SampleError` and changes nothing.
        """
        if self._fresh:
            self._first(t, self.as_vector(values))
            return
        kind = type(values)
        vb = self._vbuf
        if (kind is list or kind is tuple) and len(values) == self._nsig:
            vb[0] = values
        elif kind is np.ndarray and values.shape == vb.shape[1:]:
            vb[0] = values
        else:
            vb[0] = self.as_vector(values)
        self._tbuf[0] = t
        if not self._kernel.advance(self._tbuf, vb, self._state, self._ls, self._lp,
                                    self._nothing):
            raise self._refused(float(self._tbuf[0]), None)
        self.samples += 1
        if self._stamps is not None:
            self._note_stamps(self._tbuf)

    def run(self, t: np.ndarray, values: np.ndarray, record: bool = True,
            progress: Optional[Callable[[int, int], None]] = None) -> Optional[History]:
        """
        Process many samples; the same result as calling :meth:`step` for each.

        ``values`` has shape (N, len(signal_names)).  Returns the :class:`History` of the
        N samples (the first sample of a fresh identifier records its initial state).
        ``progress(done, total)`` is called between chunks.  Stops with
        :class:`SampleError` at the first bad sample, after processing all before it
        (the error's ``history`` holds them).
        """
        t = np.ascontiguousarray(t, dtype=float).reshape(-1)
        values = np.ascontiguousarray(values, dtype=float)
        total = t.shape[0]
        if values.ndim != 2 or values.shape != (total, len(self.signal_names)):
            raise SampleError('missing', 'values must have shape (%d, %d), got %s'
                              % (total, len(self.signal_names), values.shape))
        n, m = len(self.parameter_names), len(self.output_names)
        out = np.empty((total, n + 2 * m)) if record else self._nothing
        k = 0
        try:
            if total and self._fresh:
                self._first(t[0], values[0])
                if record:
                    out[0, :n], out[0, n:n + m], out[0, n + m:] = (self.estimates, self.zhat,
                                                                   self.errors)
                k = 1
            while k < total:
                j = min(total, k + _CHUNK)
                if self._stamps is not None:        # stop where the interval gets known
                    j = min(j, k + INTERVAL_SAMPLES - len(self._stamps))
                done = self._kernel.advance(t[k:j], values[k:j], self._state, self._ls,
                                            self._lp, out[k:j] if record else out)
                self.samples += done
                if self._stamps is not None:
                    self._note_stamps(t[k:k + done])
                k += done
                if k < j:
                    raise self._refused(float(t[k]), k)
                if progress is not None:
                    progress(k, total)
        except SampleError as exc:
            exc.history = _history(t[:k], out[:k], n, m) if record else None
            raise
        return _history(t, out, n, m) if record else None

    # -- numerics --------------------------------------------------------------------------

    def _refused(self, t: float, index: Optional[int]) -> 'SampleError':
        """Return the SampleError of the sample the kernel refused (``index`` in a batch)."""
        reason = REASONS.get(int(self._state[self._slot['reason']]), 'non_finite')
        what = {'non_finite': 'has a NaN or Inf value',
                'not_newer': 'is not after the last one (t=%r)' % self.t,
                'non_finite_regressor': 'gives a non-finite regressor or output (division '
                                        'by zero in the model?)'}[reason]
        where = 'sample at t=%r' % t if index is None else 'sample %d (t=%r)' % (index, t)
        return SampleError(reason, '%s %s' % (where, what))

    def _first(self, t0: float, v0: np.ndarray) -> None:
        """Take the first sample: filters p(t0) (eq 35), zhat(t0) = z(t0), no step."""
        t0 = float(t0)
        v0 = np.asarray(v0, dtype=float)
        if not (math.isfinite(t0) and np.all(np.isfinite(v0))):
            raise SampleError('non_finite', 'sample at t=%r has a NaN or Inf value' % t0)
        m, n = len(self.output_names), len(self.parameter_names)
        p = np.zeros(max(len(self.model.filters), 1))
        z = np.zeros(m)
        phi = np.zeros((m, n))
        with np.errstate(all='ignore'):
            self._kernel.initialize(np.ascontiguousarray(v0), p, z, phi)
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(p)) and np.all(np.isfinite(phi))):
            raise SampleError('non_finite_regressor', 'first sample at t=%r gives a non-finite '
                              'model output, regressor or filter state' % t0)
        self._view('p')[:] = p
        self._view('z')[:] = z
        self._view('phi')[:] = phi.reshape(-1)
        self._view('errors')[:] = 0.0
        self._view('last')[:] = v0
        self._state[self._slot['has_prev']] = 0.0
        self._state[self._slot['t']] = t0
        self.segment_start = t0     # the filters start here (the excitation scale's "seen")
        self._ls = self.law.new_state(z, self._theta0)
        self._started = True
        self._fresh = False
        self.samples += 1       # 1 after reset(); a restart() keeps counting
        self._stamps = [t0]
        self._set_interval(None)

    def _note_stamps(self, t: np.ndarray) -> None:
        """Keep the first stamps of a segment; at INTERVAL_SAMPLES, the interval is known."""
        self._stamps.extend(t.tolist())
        if len(self._stamps) >= INTERVAL_SAMPLES:
            h = float(np.median(np.diff(self._stamps[:INTERVAL_SAMPLES])))
            self._stamps = None
            self._set_interval(h)

    def _set_interval(self, h: Optional[float]) -> None:
        """Give the law the segment's sample interval (:meth:`.laws.base.Law.bind_interval`)."""
        self._interval = h
        self.law.bind_interval(h, self._kernel)
        self._lp = self.law.params()

    # -- identifiability -------------------------------------------------------------------

    def identifiability(self) -> Identifiability:
        """Which parameters the data excited, and how much (:func:`.identifiability.assess`)."""
        exc = self.model.excitation
        span = self.window.span
        t = self.t
        seen = None if t is None or self.segment_start is None else t - self.segment_start
        samples = span / self._interval if self._interval else self.samples
        return assess(self.window.gram(), self.parameter_names, exc['threshold'],
                      exc['direction_tolerance'], span, seen, samples)


def _history(t: np.ndarray, out: np.ndarray, n: int, m: int) -> History:
    """Return the History of rows ``out`` = [thetahat (n), zhat (m), e (m)] at stamps ``t``."""
    return History(t.copy(), out[:, :n], out[:, n + m:], out[:, n:n + m])
