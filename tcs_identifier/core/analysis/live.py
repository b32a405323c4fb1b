# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The analysis while samples arrive: what identifier_node puts in ``/diagnostics``.

:class:`LiveAnalysis` is fed every processed sample (:meth:`LiveAnalysis.add`: the stamp
and values appended to a list, nothing else on the sample path) and evaluated when
diagnostics are due (:meth:`LiveAnalysis.status`, :meth:`LiveAnalysis.key_values`), when
the buffered samples go through a :class:`.recording.Probe` (the model's regressors, at the
kernel's speed) and into the running sums.  Per equation, from
the identifier's own sliding-window Gram matrix (``excitation.window``; an equation's block
of it, exact when equations share no parameter, as in the shipped models) and its current
gains (chi, gamma as set at run time):

* the EC verdict of its generalised input P (8): the block's relative smallest eigenvalue
  against ``excitation.threshold``;
* the number and names of unexcited directions (:func:`.directions.gram_directions`);
* the Theorem 4/5 condition (:mod:`.theorems`; eta linear in lambda_min(Gamma), the
  consistent reading, and for Theorem 4 also as printed), with pi_P the block's smallest
  eigenvalue, theta_P the largest ||P||^2 over the window, and the gains at the window's
  regressor power.

And the secant test (18) (:class:`.secants.SecantSums`, the same code as offline) over the
steady-state data: samples from one window after the first (the start-up transient left out,
as offline), reported once a further window has passed.  A fresh identifier (its first
sample after a reset or a loop) starts everything afresh.
"""

from collections import deque
from typing import Dict, List, Optional, Tuple

import numpy as np

from .directions import gram_directions
from .recording import Probe
from .secants import SecantSums
from .theorems import effective_gains
from .. import expressions as ex

_CHUNK = 8192     # samples buffered before they are processed (also at each status)


class LiveAnalysis:
    """Streaming analysis of one identifier (see module docstring)."""

    def __init__(self, model, window: Optional[float] = None, delta: Optional[float] = None):
        self.model = model
        st = model.structures
        self.window = float(window or model.excitation['window'])
        self.delta = float(delta if delta is not None else (st.delta if st else 0.2))
        self.threshold = model.excitation['threshold']
        pidx = {p: i for i, p in enumerate(model.params)}
        self.blocks = [(e.name, list(e.params), [pidx[p] for p in e.params], e.chi)
                       for e in model.equations]
        self.layers = dict(st.layers) if st else {}
        self.pairs = list(st.pairs) if st else []
        names = set(model.signals)
        self.secant_reason = None
        if not self.pairs:
            self.secant_reason = 'the model declares no structure pairs'
        elif any(not (p.u.names() | p.y.names()) <= names for p in self.pairs):
            self.secant_reason = 'a structure pair uses signals the model does not read'
        self.inputs = [p.channel_input for p in self.pairs]
        self.with_inputs = bool(self.pairs) and all(g in names for g in self.inputs if g) \
            and all(self.inputs)
        self.probe = Probe(model)
        self._warm_up()
        self.reset()

    def _warm_up(self) -> None:
        """Load the probe's compiled kernel now, not at the first diagnostics."""
        n = len(self.model.signals)
        ramp = 0.5 + 0.1 * np.arange(3)[:, None] + 0.01 * np.arange(n)[None, :]
        try:
            self.probe.feed(np.array([0.0, 0.01, 0.02]), ramp)
        except ValueError:   # a model that divides by zero on the ramp: loads at first use
            pass

    def reset(self) -> None:
        """Forget everything (the identifier was reset)."""
        self._t: List[float] = []
        self._v: List[object] = []
        self.probe.reset()
        self.t_first = None
        self.t_last = None
        self.sums = SecantSums(self.with_inputs)
        self.steady_from = None
        self.p2_blocks: deque = deque()

    def add(self, t: float, values, ident) -> None:
        """Record one processed sample (``values`` in the model's signal order)."""
        if ident.samples <= 1 or (self.t_last is not None and t <= self.t_last):
            self.reset()
        if self.t_first is None:
            self.t_first = t
        self.t_last = t
        self._t.append(t)
        self._v.append(values)
        if len(self._t) >= _CHUNK:
            self._flush()

    def _flush(self) -> None:
        if not self._t:
            return
        t = np.array(self._t)
        v = np.array(self._v, dtype=float)
        self._t, self._v = [], []
        phi, _ = self.probe.feed(t, v)
        p2 = np.einsum('kon,kon->ko', phi, phi)
        self.p2_blocks.append((float(t[-1]), p2.max(axis=0)))
        while self.p2_blocks and self.p2_blocks[0][0] < t[-1] - self.window:
            self.p2_blocks.popleft()
        start = self.t_first + self.window
        keep = t >= start
        if self.secant_reason is None and keep.any():
            if self.steady_from is None:
                self.steady_from = float(t[keep][0])
            sig = {s: v[keep, j] for j, s in enumerate(self.model.signals)}
            with np.errstate(all='ignore'):
                us = [np.broadcast_to(ex.evaluate_point(p.u, sig), (int(keep.sum()),))
                      for p in self.pairs]
                ys = [np.broadcast_to(ex.evaluate_point(p.y, sig), (int(keep.sum()),))
                      for p in self.pairs]
            gs = [sig[g] for g in self.inputs] if self.with_inputs else []
            self.sums.add([np.asarray(u, dtype=float) for u in us],
                          [np.asarray(y, dtype=float) for y in ys], gs)

    # -- evaluation --------------------------------------------------------------------------

    def status(self, ident) -> Dict[str, object]:
        """Per equation and for the cross-connection: verdicts as plain data."""
        self._flush()
        gram = ident.window.gram()
        span = ident.window.span
        theta_p = (np.max([b for _, b in self.p2_blocks], axis=0) if self.p2_blocks
                   else np.zeros(len(self.blocks)))
        out: Dict[str, object] = {'window': span}
        gains = effective_gains(ident.law, ident.gamma, np.diag(gram))
        for o, (name, params, idx, _) in enumerate(self.blocks):
            chi = float(ident.chi[o])
            g = gram[np.ix_(idx, idx)]
            res = gram_directions(g, params, self.threshold)
            rel = res['relative_eigenvalues'][0] or 0.0
            pi_p = max(float(np.linalg.eigvalsh(g)[0]), 0.0) if span > 0 else 0.0
            which = 4 if self.layers.get(name, 1) == 1 else 5
            lmin = float(np.min(gains[idx]))
            eta = pi_p * lmin             # the consistent reading (docs/analysis.md)
            factor = 8.0 if which == 4 else 32.0
            rhs = factor * float(theta_p[o])
            out[name] = {'ec_holds': bool(span > 0 and rel >= self.threshold),
                         'relative_eigenvalue': rel, 'unexcited': res['unexcited'],
                         'theorem': which, 'lhs': chi ** 2 * eta, 'rhs': rhs,
                         'condition_holds': bool(chi ** 2 * eta > rhs)}
            if which == 4:                # as (24) prints it: eta = pi_P lambda_min^2
                out[name]['lhs_printed'] = chi ** 2 * eta * lmin
                out[name]['condition_holds_printed'] = bool(chi ** 2 * eta * lmin > rhs)
        out['cross_connection'] = self._cross()
        return out

    def _cross(self) -> dict:
        if self.secant_reason is not None:
            return {'verdict': None, 'reason': self.secant_reason}
        if self.steady_from is None or self.t_last - self.steady_from < self.window:
            have = 0.0 if self.steady_from is None else self.t_last - self.steady_from
            return {'verdict': None,
                    'reason': 'waiting for steady-state data: %.3g of %.3g s (after the '
                              'first %.3g s)' % (have, self.window, self.window)}
        names = [(p.name, p.u_text, p.y_text) for p in self.pairs]
        return self.sums.result(names, self.delta, {'t0': self.steady_from,
                                                    't1': self.t_last, 'T': self.window})

    def key_values(self, ident) -> List[Tuple[str, object]]:
        """Diagnostic key-value pairs (docs/nodes.md)."""
        st = self.status(ident)
        pairs: List[Tuple[str, object]] = []
        for name, *_ in self.blocks:
            s = st[name]
            pairs.append(('(%s) EC of P (8)' % name, '%s (relative eigenvalue %.2g over %.3g s)'
                          % ('holds' if s['ec_holds'] else 'fails', s['relative_eigenvalue'],
                             st['window'])))
            un = s['unexcited']
            pairs.append(('(%s) unexcited directions' % name, len(un)))
            if un:
                pairs.append(('(%s) unexcited' % name, '; '.join(
                    ' '.join('%+.2f %s' % (w, p) for p, w in u['parameters'].items())
                    for u in un)))
            text = ('%s: chi^2 eta = %.3g %s %g theta_P = %.3g%s'
                    % ('holds' if s['condition_holds'] else 'fails',
                       s['lhs'], '>' if s['condition_holds'] else '<=',
                       8 if s['theorem'] == 4 else 32, s['rhs'],
                       '' if s['condition_holds'] else ' (bound not guaranteed)'))
            if 'lhs_printed' in s:
                text += ('; as printed (eta = pi_P lambda_min^2): %s, %.3g'
                         % ('holds' if s['condition_holds_printed'] else 'fails',
                            s['lhs_printed']))
            pairs.append(('(%s) Theorem %d condition' % (name, s['theorem']), text))
        cc = st['cross_connection']
        if cc['verdict'] is None:
            text = 'none: %s' % cc['reason']
        else:
            text = '%s (slopes %.4g, %.4g; |difference| %.3g, delta %g; %s; t = %.6g..%.6g s)' % (
                cc['verdict'], cc['slopes'][0], cc['slopes'][1], cc['slope_difference'],
                cc['delta'], cc['decided_by'], cc['window']['t0'], cc['window']['t1'])
        pairs.append(('cross-connection (18)', text))
        return pairs
