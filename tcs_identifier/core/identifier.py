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
and the law (:mod:`.laws`) takes a Heun step over each piece; all of it runs in one
kernel compiled per model (:mod:`.kernel`).  dt comes from the stamps and may vary.
"""

from dataclasses import dataclass
import math
from typing import Dict, Mapping, Optional, Union

import numpy as np

from .identifiability import assess, GramWindow, Identifiability
from .kernel import compile_kernel
from .laws import LAWS
from .models import load_model, Model


class SampleError(ValueError):
    """A sample was rejected; nothing in the identifier changed.  ``reason`` is a short code."""

    def __init__(self, reason: str, message: str):
        super().__init__(message)
        self.reason = reason


@dataclass
class History:
    """Estimates and prediction errors after each processed sample."""

    t: np.ndarray        # (K,)
    theta: np.ndarray    # (K, n) model parameter estimates
    errors: np.ndarray   # (K, m) prediction errors e_o = zhat_o - z_o
    zhat: np.ndarray     # (K, m) model outputs


_CHUNK = 20000


class Identifier:
    """
    Online identifier for a :class:`~tcs_identifier.core.models.Model`.

    Samples are ``(t, values)`` with ``values`` in :attr:`signal_names` order (or a
    mapping by name).  The first sample initialises filters (p(t0) = 0, eq 35) and
    model outputs (zhat(t0) = z(t0)); each later sample advances the law.
    """

    def __init__(self, model: Union[Model, str], law_options: Optional[Mapping] = None):
        self.model = model if isinstance(model, Model) else load_model(model)
        m = self.model
        self.signal_names = m.signals
        self.parameter_names = m.params
        self.output_names = m.output_names
        self.physical_names = tuple(m.physical)
        self._sig_index = {s: i for i, s in enumerate(m.signals)}
        self._pindex = {p: i for i, p in enumerate(m.params)}
        self._options = dict(m.law)
        if law_options:
            self._options.update(law_options)
        self.gamma = np.array([m.gamma[p] for p in m.params])
        self.chi = np.array([e.chi for e in m.equations])
        self.adaptation = True
        self._make_law()
        self.reset()

    # -- configuration ---------------------------------------------------------------------

    def _make_law(self):
        m = self.model
        chi_p = np.zeros(len(m.params))
        count = np.zeros(len(m.params))
        for o, e in enumerate(m.equations):
            for p in e.params:
                chi_p[self._pindex[p]] += self.chi[o]
                count[self._pindex[p]] += 1
        chi_p /= np.maximum(count, 1)
        self.law = LAWS[self._options['type']](len(m.params), len(m.equations), self.chi,
                                               self.gamma, chi_p, self._options)
        self._kernel = compile_kernel(m, 'tcs_identifier.core.laws', self.law.step_function)
        self._lp = self.law.params()

    def set_gains(self, chi: Optional[Mapping[str, float]] = None,
                  gamma: Optional[Mapping[str, float]] = None,
                  law_options: Optional[Mapping[str, object]] = None) -> None:
        """
        Change gains at run time without touching the estimates.

        ``chi`` maps equation names to chi_o, ``gamma`` maps parameter names to gamma_i,
        ``law_options`` updates the law block (e.g. ``power_window``).  Values are checked
        first; on error nothing changes.
        """
        new_chi = self.chi.copy()
        new_gamma = self.gamma.copy()
        for k, v in (chi or {}).items():
            if k not in self.output_names:
                raise ValueError("chi: unknown equation '%s' (equations: %s)"
                                 % (k, ', '.join(self.output_names)))
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError("chi['%s'] must be a positive number, got %r" % (k, v))
            new_chi[self.output_names.index(k)] = float(v)
        for k, v in (gamma or {}).items():
            if k not in self._pindex:
                raise ValueError("gamma: unknown parameter '%s' (parameters: %s)"
                                 % (k, ', '.join(self.parameter_names)))
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError("gamma['%s'] must be a positive number, got %r" % (k, v))
            new_gamma[self._pindex[k]] = float(v)
        opts = dict(self._options)
        for k, v in (law_options or {}).items():
            if k == 'warmup':
                if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                    raise ValueError('warmup must be a number >= 0, got %r' % v)
                opts[k] = float(v)
            elif k == 'power_window':
                if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                    raise ValueError('%s must be a positive number, got %r' % (k, v))
                opts[k] = float(v)
            elif k == 'gain_scaling':
                if v not in ('power', 'none'):
                    raise ValueError("gain_scaling must be 'power' or 'none', got %r" % v)
                opts[k] = v
            else:
                raise ValueError("unknown law option '%s'" % k)
        self.chi, self.gamma, self._options = new_chi, new_gamma, opts
        self._make_law()

    # -- state -----------------------------------------------------------------------------

    def reset(self) -> None:
        """Estimates back to their initial values; the next sample starts afresh."""
        self.t = None
        self.samples = 0
        self._last = None
        self._prev = None
        n, m = len(self.parameter_names), len(self.output_names)
        self._pstate = np.zeros(max(len(self.model.filters), 1))
        self._theta0 = np.array([self.model.initial[p] for p in self.parameter_names])
        self._ls = self.law.new_state(np.zeros(m), self._theta0)
        self.window = GramWindow.new(n, self.model.excitation['window'])
        self.errors = np.zeros(m)
        self.regressors = np.zeros((m, n))
        self.outputs = np.zeros(m)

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
        return dict(zip(self.parameter_names, self.estimates.tolist()))

    def physical(self, theta: Optional[np.ndarray] = None) -> np.ndarray:
        """Physical parameters from the model parameters (the model file's ``parameters``)."""
        th = self.estimates if theta is None else np.asarray(theta, dtype=float)
        rows = np.ascontiguousarray(th.reshape(-1, len(self.parameter_names)))
        out = np.empty((rows.shape[0], len(self.physical_names)))
        if out.size:
            self._kernel.physical(rows, out)
        return out.reshape(th.shape[:-1] + (len(self.physical_names),))

    def physical_dict(self) -> Dict[str, float]:
        return dict(zip(self.physical_names, self.physical().tolist()))

    # -- samples ---------------------------------------------------------------------------

    def as_vector(self, values) -> np.ndarray:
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

    def step(self, t: float, values) -> None:
        """Process one sample (see class docstring); raises :class:`SampleError` if rejected."""
        v = self.as_vector(values)
        t = float(t)
        if not (math.isfinite(t) and np.all(np.isfinite(v))):
            raise SampleError('non_finite', 'sample at t=%r has a NaN or Inf value' % t)
        if self._last is None:
            self._initialize(t, v)
            return
        if not t > self.t:
            raise SampleError('not_newer', 'sample stamp %r is not after the last one (%r)'
                              % (t, self.t))
        self._advance(np.array([self.t, t]), np.vstack([self._last, v]), None)

    def run(self, t: np.ndarray, values: np.ndarray, record: bool = True,
            progress=None) -> Optional[History]:
        """
        Process many samples; the same result as calling :meth:`step` for each.

        ``values`` has shape (N, len(signal_names)).  Returns the :class:`History` of the
        N samples (the first sample of a fresh identifier records its initial state).
        ``progress(done, total)`` is called between chunks.  Stops with
        :class:`SampleError` at the first bad sample, after processing all before it.
        """
        t = np.asarray(t, dtype=float).reshape(-1)
        values = np.asarray(values, dtype=float)
        if values.ndim != 2 or values.shape != (t.shape[0], len(self.signal_names)):
            raise SampleError('missing', 'values must have shape (%d, %d), got %s'
                              % (t.shape[0], len(self.signal_names), values.shape))
        n, m = len(self.parameter_names), len(self.output_names)
        hist = History(t.copy(), np.empty((t.shape[0], n)), np.empty((t.shape[0], m)),
                       np.empty((t.shape[0], m))) if record else None
        bad = ~(np.isfinite(t) & np.all(np.isfinite(values), axis=1))
        prev = self.t if self.t is not None else -math.inf
        steps = np.diff(np.concatenate([[prev], t]))
        bad |= ~(steps > 0)
        stop = int(np.argmax(bad)) if bad.any() else t.shape[0]
        k = 0
        reason = None
        try:
            if stop > 0 and self._last is None:
                self._initialize(t[0], values[0])
                if record:
                    hist.theta[0], hist.errors[0], hist.zhat[0] = (self.estimates, self.errors,
                                                                   self.zhat)
                k = 1
            while k < stop:
                j = min(stop, k + _CHUNK)
                tt = np.concatenate([[self.t], t[k:j]])
                vv = np.vstack([self._last[None, :], values[k:j]])
                out = (hist.theta[k:j], hist.errors[k:j], hist.zhat[k:j]) if record else None
                self._advance(tt, vv, out)
                k = j
                if progress is not None:
                    progress(k, t.shape[0])
        except SampleError as exc:
            stop = k + getattr(exc, 'done', 0)
            reason = exc.reason
        if stop < t.shape[0]:
            if record:
                hist = History(hist.t[:stop], hist.theta[:stop], hist.errors[:stop],
                               hist.zhat[:stop])
            if reason is None:
                reason = 'non_finite' if not (np.isfinite(t[stop]) and
                                              np.all(np.isfinite(values[stop]))) else 'not_newer'
            what = {'non_finite': 'has a NaN or Inf value',
                    'not_newer': 'is not after the previous stamp'}.get(
                        reason, 'gives a non-finite regressor or output (division by zero '
                        'in the model?)')
            err = SampleError(reason, 'sample %d (t=%r) %s' % (stop, t[stop], what))
            err.history = hist
            raise err
        return hist

    # -- numerics --------------------------------------------------------------------------

    def _initialize(self, t0: float, v0: np.ndarray) -> None:
        m, n = len(self.output_names), len(self.parameter_names)
        p = np.zeros_like(self._pstate)
        z = np.zeros(m)
        phi = np.zeros((m, n))
        with np.errstate(all='ignore'):
            self._kernel.initialize(np.ascontiguousarray(v0, dtype=float), p, z, phi)
        if not (np.all(np.isfinite(z)) and np.all(np.isfinite(p)) and np.all(np.isfinite(phi))):
            raise SampleError('non_finite_regressor', 'first sample at t=%r gives a non-finite '
                              'model output, regressor or filter state' % t0)
        self._pstate = p
        self._ls = self.law.new_state(z, self._theta0)
        self.outputs = z
        self.regressors = phi
        self.errors = np.zeros(m)
        self.t = float(t0)
        self._last = v0.copy()
        self._prev = None
        self.samples += 1   # a restart (segment boundary) keeps the count

    def _advance(self, t: np.ndarray, v: np.ndarray, out) -> None:
        """Advance over samples t[1:], v[1:]; t[0], v[0] is the last sample processed."""
        k = t.shape[0] - 1
        m, n = len(self.output_names), len(self.parameter_names)
        if out is None:
            out = (np.empty((k, n)), np.empty((k, m)), np.empty((k, m)))
        w = self.window
        prev = self._prev if self._prev is not None else self._last
        done = self._kernel.advance(
            t, np.ascontiguousarray(v), prev, self._prev is not None, self._pstate, self._ls,
            self._lp, bool(self.adaptation), w.blocks, w.durations, w.cursor, w.block_length,
            out[0], out[1], out[2], self.regressors, self.outputs)
        if done:
            self.t = float(t[done])
            self._prev = v[done - 1].copy()
            self._last = v[done].copy()
            self.samples += done
            self.errors = out[1][done - 1].copy()
        if done < k:
            err = SampleError('non_finite_regressor',
                              'sample at t=%r gives a non-finite regressor or output '
                              '(division by zero in the model?)' % float(t[done + 1]))
            err.done = done
            raise err

    # -- identifiability -------------------------------------------------------------------

    def gram(self) -> np.ndarray:
        """Sliding-window Gram matrix (1/T) int sum_o phi_o phi_o^T over ``excitation.window``."""
        return self.window.gram()

    def identifiability(self) -> Identifiability:
        """Which parameters the data excited (:func:`.identifiability.assess`)."""
        exc = self.model.excitation
        return assess(self.window.gram(), self.parameter_names, exc['threshold'],
                      exc['direction_tolerance'], self.window.span)
