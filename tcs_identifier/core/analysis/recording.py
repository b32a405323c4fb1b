# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The identifier's run with its regressors recorded: the raw material of the analysis.

The analysis needs, per sample, what the law saw: the generalised inputs P_o (the
regressors phi_o of each equation, filters (35) included), the outputs z_o, the estimates
thetahat and the prediction errors e_o.  :func:`record` gets them from the one sample
path, a :class:`~tcs_identifier.core.session.Session` around the
:class:`~tcs_identifier.core.identifier.Identifier` (what ``tcs-identify`` and the node run:
integer-nanosecond stamps, the session's time origin, the gate's checks, the ``stop``
policy of ``tcs-identify``), so the analysis never re-implements filters, interpolation,
time or the law:

* the model's own run gives thetahat and e_o (its :class:`History`);
* a *probe* model, the same file with one equation per regressor (and per output) whose
  output is that regressor's expression, gives the regressors' values at every sample as
  the probe's outputs z = zhat - e.  Same expressions, same filters, same interpolation
  and zero-crossing splitting, so the same numbers, at the kernel's speed.
"""

from dataclasses import dataclass
import math
from typing import Optional

import numpy as np

from ..identifier import History, Identifier
from ..models import load_model, Model
from ..samples import SampleGate
from ..segments import DEFAULT_GAP_FACTOR
from ..session import Session

_UNUSED = 'probe_unused'


@dataclass
class Trace:
    """Per-sample record of an identifier run (K samples, m equations, n parameters)."""

    t: np.ndarray        # (K,)
    phi: np.ndarray      # (K, m, n) regressors P_o (zero where a parameter is not in o)
    z: np.ndarray        # (K, m) outputs z_o
    theta: np.ndarray    # (K, n) estimates
    errors: np.ndarray   # (K, m) prediction errors e_o = zhat_o - z_o
    stopped: Optional[str] = None   # why the run stopped early (a rejected sample)


def probe_model(model: Model) -> Model:
    """Return the probe: one equation per regressor ('o:p') and per output ('o')."""
    raw = {k: v for k, v in model.raw.items()
           if k in ('name', 'system', 'signals', 'interpolation')}
    # the model's numbers (its auto values derived), a fixed-gain law that never adapts
    raw.update({'constants': dict(model.constants), 'excitation': dict(model.excitation)})
    eqs = []
    for e in model.equations:
        eqs.append({'name': e.name, 'output': e.output_text, 'chi': 1.0,
                    'regressors': {_UNUSED: '0'}})
        for p, text in zip(e.params, e.regressor_texts):
            eqs.append({'name': '%s:%s' % (e.name, p), 'output': text, 'chi': 1.0,
                        'regressors': {_UNUSED: '0'}})
    raw.update({'equations': eqs,
                'law': {'type': 'gradient', 'gain_scaling': 'none', 'warmup': 0.0}})
    return load_model(raw)


class Probe:
    """
    A model's regressors P_o and outputs z_o at given samples: the probe model's run.

    Stateful like the identifier (its filters carry on from one :meth:`feed` to the next),
    so the node can feed it chunk by chunk and the offline record all at once.
    """

    def __init__(self, model: Model):
        self.model = model
        self.ident = Identifier(probe_model(model))
        self._cols = [model.signals.index(s) for s in self.ident.signal_names]
        self._pindex = {p: i for i, p in enumerate(model.params)}

    def reset(self) -> None:
        """Start afresh (filters at rest)."""
        self.ident.reset()

    def feed(self, t: np.ndarray, values: np.ndarray):
        """Return (phi (K, m, n), z (K, m)) at times ``t`` [s] of ``values`` (model order)."""
        hist = self.ident.run(np.asarray(t, dtype=float),
                              np.asarray(values, dtype=float)[:, self._cols])
        zs = hist.zhat - hist.errors
        out = {name: zs[:, j] for j, name in enumerate(self.ident.output_names)}
        k, m, n = zs.shape[0], len(self.model.equations), len(self.model.params)
        phi = np.zeros((k, m, n))
        z = np.zeros((k, m))
        for o, e in enumerate(self.model.equations):
            z[:, o] = out[e.name]
            for p in e.params:
                phi[:, o, self._pindex[p]] = out['%s:%s' % (e.name, p)]
        return phi, z


def record(ident: Identifier, t: np.ndarray, values: np.ndarray, progress=None,
           stamps_ns: Optional[np.ndarray] = None, history: Optional[History] = None,
           gap_factor: float = DEFAULT_GAP_FACTOR) -> Trace:
    """
    Run ``ident`` (fresh) over the samples; record estimates, errors and regressors.

    ``t`` are the data's times [s] (reported); ``stamps_ns`` the recorded integer stamps
    the session integrates on (default: ``t`` in ns).  The record ends at the first
    sample the session refuses (``stopped`` says which and why).  ``history``: a run of
    the session already made on these samples (one row per sample, ``tcs-report``):
    its estimates and errors are taken as they are, only the regressors are traced.
    ``gap_factor``: the sample gate's (:mod:`..segments`).
    """
    t = np.asarray(t, dtype=float)
    values = np.asarray(values, dtype=float)
    stopped = None
    if history is not None:
        hist = history
    else:
        ident.reset()
        ns = (np.round(t * 1e9).astype(np.int64) if stamps_ns is None
              else np.asarray(stamps_ns, dtype=np.int64))
        # No range limit: the report cuts a diverging record at DIVERGED itself.
        gate = SampleGate(ident.signal_names, gap_factor=gap_factor)
        batch = Session(ident, gate, policy='stop', limit=math.inf).feed_batch(ns, values)
        hist = batch.history
        stopped = batch.stop.message if batch.stop is not None else None
    k = hist.t.shape[0]
    phi, z = Probe(ident.model).feed(hist.t, values[:k])   # the session's times
    if progress is not None:
        progress(k, t.shape[0])
    return Trace(t[:k].copy(), phi, z, hist.theta, hist.errors, stopped)
