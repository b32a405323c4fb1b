"""
The identifier: one object that turns stamped samples into parameter estimates.

:class:`Identifier` is the only code path from samples to estimates: the ROS node
calls :meth:`Identifier.step` per message, ``tcs-identify`` calls
:meth:`Identifier.run` on a CSV or a bag, and both produce the same numbers because
``run`` is ``step`` applied to many samples at once (same segments, same arithmetic).

Between two samples the measured signals are taken as linear in time.  The interval
is split where the argument of an ``abs``/``sign`` crosses zero (so relay outputs such
as u = |x1| sign(x2) of eq (38) are integrated piecewise), filters (35) are stepped
exactly for that input (:mod:`.filters`), and the law (:mod:`.laws`) takes a Heun step
over each piece.  dt comes from the stamps and may vary from sample to sample.
"""

from dataclasses import dataclass
import math
from typing import Dict, Mapping, Optional, Union

import numpy as np

from . import expressions as ex
from .filters import run_filter
from .identifiability import assess, GramWindow, Identifiability
from .laws import LAWS, LawState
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
        self._holds = [(self._sig_index[s], mode) for s, mode in m.interpolation.items()
                       if mode != 'linear' and s in self._sig_index]
        self._pindex = {p: i for i, p in enumerate(m.params)}
        self._phys_fns = dict(m.physical)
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
        self._pstate = np.zeros(len(self.model.filters))
        self._theta0 = np.array([self.model.initial[p] for p in self.parameter_names])
        self.state: LawState = self.law.new_state(np.zeros(len(self.output_names)),
                                                  self._theta0)
        self.window = GramWindow.new(len(self.parameter_names), self.model.excitation['window'])
        self.errors = np.zeros(len(self.output_names))
        self.regressors = np.zeros((len(self.output_names), len(self.parameter_names)))
        self.outputs = np.zeros(len(self.output_names))

    @property
    def estimates(self) -> np.ndarray:
        """Return the model parameter estimates thetahat, in :attr:`parameter_names` order."""
        return self.state.theta.copy()

    def estimates_dict(self) -> Dict[str, float]:
        return dict(zip(self.parameter_names, self.state.theta.tolist()))

    def physical(self, theta: Optional[np.ndarray] = None) -> np.ndarray:
        """Physical parameters from the model parameters (the model file's ``parameters``)."""
        th = self.state.theta if theta is None else np.asarray(theta, dtype=float)
        values = {p: th[..., i] for p, i in self._pindex.items()}
        with np.errstate(all='ignore'):
            out = [np.asarray(ex.evaluate_point(n, values), dtype=float) * np.ones(th.shape[:-1])
                   for n in self._phys_fns.values()]
        return np.stack(out, axis=-1) if out else np.zeros(th.shape[:-1] + (0,))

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
        if stop > 0 and self._last is None:
            self._initialize(t[0], values[0])
            if record:
                hist.theta[0], hist.errors[0], hist.zhat[0] = (self.state.theta, self.errors,
                                                               self.state.zhat)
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
        if stop < t.shape[0]:
            if record:
                hist = History(hist.t[:stop], hist.theta[:stop], hist.errors[:stop],
                               hist.zhat[:stop])
            reason = 'non_finite' if not (np.isfinite(t[stop])
                                          and np.all(np.isfinite(values[stop]))) else 'not_newer'
            what = ('has a NaN or Inf value' if reason == 'non_finite'
                    else 'is not after the previous stamp')
            err = SampleError(reason, 'sample %d (t=%r) %s' % (stop, t[stop], what))
            err.history = hist
            raise err
        return hist

    # -- numerics --------------------------------------------------------------------------

    def _evaluator(self, sa: np.ndarray, sb: np.ndarray, filters):
        return ex.SegmentEvaluator({s: sa[:, i] for s, i in self._sig_index.items()},
                                   {s: sb[:, i] for s, i in self._sig_index.items()}, filters)

    def _initialize(self, t0: float, v0: np.ndarray) -> None:
        v = v0[None, :]
        filters: Dict[int, tuple] = {}
        ev = self._evaluator(v, v, filters)
        for f in self.model.filters:
            if f.init_input:
                a, _ = ev(f.arg)
                p0 = float(np.broadcast_to(a, (1,))[0]) / f.mu
            else:
                p0 = 0.0
            self._pstate[f.index] = p0
            filters[f.index] = (np.array([p0]), np.array([p0]))
        z = np.array([float(np.broadcast_to(ev(e.output)[0], (1,))[0])
                      for e in self.model.equations])
        if not np.all(np.isfinite(z)) or not np.all(np.isfinite(self._pstate)):
            raise SampleError('non_finite', 'first sample at t=%r gives a non-finite model '
                              'output or filter state' % t0)
        self.state = self.law.new_state(z, self._theta0)
        self.outputs = z
        self.errors = np.zeros_like(z)
        self.t = float(t0)
        self._last = v0.copy()
        self.samples = 1

    def _segments(self, t: np.ndarray, v: np.ndarray):
        """Split sample intervals at zero crossings of abs/sign arguments."""
        k = t.shape[0] - 1
        idx = [np.arange(k + 1)]
        frac = [np.zeros(k + 1)]
        if self.model.switching:
            cols = {s: v[:, i] for s, i in self._sig_index.items()}
            with np.errstate(all='ignore'):
                for arg in self.model.switching:
                    a = np.broadcast_to(np.asarray(ex.evaluate_point(arg, cols), dtype=float),
                                        (k + 1,))
                    cross = np.nonzero(a[:-1] * a[1:] < 0)[0]
                    if cross.size:
                        f = a[cross] / (a[cross] - a[cross + 1])
                        ok = (f > 1e-12) & (f < 1 - 1e-12)
                        idx.append(cross[ok])
                        frac.append(f[ok])
        if len(idx) == 1:
            i_all = idx[0]
            return t, self._held(v, i_all[:-1], v[:-1]), self._held(v, i_all[:-1], v[1:]), \
                np.ones(k, dtype=np.bool_)
        i_all = np.concatenate(idx)
        f_all = np.concatenate(frac)
        order = np.lexsort((f_all, i_all))
        i_all, f_all = i_all[order], f_all[order]
        keep = np.ones(i_all.shape[0], dtype=bool)
        keep[1:] = ~((i_all[1:] == i_all[:-1]) & (f_all[1:] - f_all[:-1] < 1e-12))
        i_all, f_all = i_all[keep], f_all[keep]
        nxt = np.minimum(i_all + 1, k)
        tp = t[i_all] + f_all * (t[nxt] - t[i_all])
        vp = v[i_all] + f_all[:, None] * (v[nxt] - v[i_all])
        base = f_all == 0.0
        tp[base] = t[i_all[base]]
        vp[base] = v[i_all[base]]
        seg = i_all[:-1]
        return tp, self._held(v, seg, vp[:-1]), self._held(v, seg, vp[1:]), base[1:]

    def _held(self, v: np.ndarray, seg: np.ndarray, ends: np.ndarray) -> np.ndarray:
        """
        Apply each signal's interpolation to segment-end values.

        ``linear``: as interpolated.  ``hold``: the value of the sample that starts the
        interval, up to the next sample (zero-order hold, a DAC output).  ``auto``: hold
        a change that follows an interval over which the signal did not change (PRBS,
        square waves, steps switched at sample instants), linear otherwise.
        """
        if not self._holds:
            return ends
        out = ends.copy()
        k = v.shape[0] - 1
        for c, mode in self._holds:
            if mode == 'hold':
                flag = np.ones(k, dtype=bool)
            else:
                before = np.empty(k)
                before[0] = self._prev[c] if self._prev is not None else np.nan
                before[1:] = v[:-2, c]
                flag = (v[:-1, c] != v[1:, c]) & (before == v[:-1, c])
            f = flag[seg]
            out[f, c] = v[seg[f], c]
        return out

    def _advance(self, t: np.ndarray, v: np.ndarray, out) -> None:
        tp, va, vb, rec = self._segments(t, v)
        h = np.diff(tp)
        s = h.shape[0]
        filters: Dict[int, tuple] = {}
        ev = self._evaluator(va, vb, filters)
        new_p = self._pstate.copy()
        with np.errstate(all='ignore'):
            for f in self.model.filters:
                a, b = ev(f.arg)
                pa = np.empty(s)
                pb = np.empty(s)
                new_p[f.index] = run_filter(self._pstate[f.index], f.mu, h,
                                            np.ascontiguousarray(np.broadcast_to(a, (s,))),
                                            np.ascontiguousarray(np.broadcast_to(b, (s,))),
                                            pa, pb)
                filters[f.index] = (pa, pb)
            m, n = len(self.output_names), len(self.parameter_names)
            phi_a = np.zeros((s, m, n))
            phi_b = np.zeros((s, m, n))
            z_a = np.empty((s, m))
            z_b = np.empty((s, m))
            for o, e in enumerate(self.model.equations):
                za, zb = ev(e.output)
                z_a[:, o] = za
                z_b[:, o] = zb
                for p, node in zip(e.params, e.regressors):
                    a, b = ev(node)
                    phi_a[:, o, self._pindex[p]] = a
                    phi_b[:, o, self._pindex[p]] = b
        finite = (np.all(np.isfinite(phi_b), axis=(1, 2)) & np.all(np.isfinite(z_b), axis=1)
                  & np.all(np.isfinite(phi_a), axis=(1, 2)) & np.all(np.isfinite(z_a), axis=1))
        if not finite.all():
            self._fail_non_finite(t, v, out, rec, finite, filters, h, phi_a, phi_b, z_a, z_b)
        k = int(rec.sum())
        if out is None:
            out = (np.empty((k, n)), np.empty((k, m)), np.empty((k, m)))
        self.law.run(self.state, h, phi_a, phi_b, z_a, z_b, rec, self.adaptation, *out)
        self.window.add(h, phi_a, phi_b)
        self._pstate = new_p
        self.t = float(t[-1])
        self._prev = v[-2].copy()
        self._last = v[-1].copy()
        self.samples += k
        self.errors = out[1][-1].copy()
        self.outputs = z_b[-1].copy()
        self.regressors = phi_b[-1].copy()

    def _fail_non_finite(self, t, v, out, rec, finite, filters, h, phi_a, phi_b, z_a, z_b):
        """Process the samples before the first non-finite regressor, then raise."""
        bad_seg = int(np.argmin(finite))
        # Sample interval of the bad segment: recorded ends before it.
        done = int(rec[:bad_seg].sum())
        starts = np.concatenate([[0], np.nonzero(rec)[0] + 1])
        first = int(starts[done])      # first segment of the bad interval
        if first > 0:
            sl = slice(0, first)
            kk = done
            o = out if out is not None else (np.empty((kk, len(self.parameter_names))),
                                             np.empty((kk, len(self.output_names))),
                                             np.empty((kk, len(self.output_names))))
            o = tuple(a[:kk] for a in o)
            self.law.run(self.state, h[sl], phi_a[sl], phi_b[sl], z_a[sl], z_b[sl], rec[sl],
                         self.adaptation, *o)
            self.window.add(h[sl], phi_a[sl], phi_b[sl])
            for idx, (pa, _) in filters.items():
                self._pstate[idx] = pa[first]
            self.t = float(t[done])
            self._prev = v[done - 1].copy()
            self._last = v[done].copy()
            self.samples += done
            self.errors = o[1][-1].copy()
        raise SampleError('non_finite_regressor',
                          'sample at t=%r gives a non-finite regressor or output '
                          '(division by zero in the model?)' % float(t[done + 1]))

    # -- identifiability -------------------------------------------------------------------

    def gram(self) -> np.ndarray:
        """Sliding-window Gram matrix (1/T) int sum_o phi_o phi_o^T over ``excitation.window``."""
        return self.window.gram()

    def identifiability(self) -> Identifiability:
        """Which parameters the data excited (:func:`.identifiability.assess`)."""
        exc = self.model.excitation
        return assess(self.window.gram(), self.parameter_names, exc['threshold'],
                      exc['direction_tolerance'], self.window.span)
