"""
The identifier's run with its regressors recorded: the raw material of the analysis.

The analysis needs, per sample, what the law saw: the generalised inputs P_o (the
regressors phi_o of each equation, filters (35) included), the outputs z_o, the estimates
thetahat and the prediction errors e_o.  :func:`record` gets them from the one
:class:`~tcs_identifier.core.identifier.Identifier` (the same object ``tcs-identify`` and
the node run), so the analysis never re-implements filters, interpolation or the law:

* the model's own run gives thetahat and e_o (its :class:`History`);
* a *probe* model, the same file with one equation per regressor (and per output) whose
  output is that regressor's expression, gives the regressors' values at every sample as
  the probe's outputs z = zhat - e.  Same expressions, same filters, same interpolation
  and zero-crossing splitting, so the same numbers, at the kernel's speed.
"""

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..identifier import History, Identifier, SampleError
from ..models import load_model, Model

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
           if k in ('name', 'system', 'signals', 'constants', 'interpolation', 'excitation')}
    eqs = []
    for e in model.equations:
        eqs.append({'name': e.name, 'output': e.output_text, 'regressors': {_UNUSED: '0'}})
        for p, text in zip(e.params, e.regressor_texts):
            eqs.append({'name': '%s:%s' % (e.name, p), 'output': text,
                        'regressors': {_UNUSED: '0'}})
    raw.update({'equations': eqs, 'law': {'gain_scaling': 'none', 'warmup': 0.0}})
    return load_model(raw)


def _run(ident: Identifier, t, values):
    try:
        return ident.run(t, values), None
    except SampleError as exc:
        hist = getattr(exc, 'history', None)
        if hist is None:
            hist = History(t[:0], np.zeros((0, len(ident.parameter_names))),
                           np.zeros((0, len(ident.output_names))),
                           np.zeros((0, len(ident.output_names))))
        return hist, str(exc)


def record(ident: Identifier, t: np.ndarray, values: np.ndarray, progress=None) -> Trace:
    """Run ``ident`` (fresh) over the samples; record estimates, errors and regressors."""
    ident.reset()
    t = np.asarray(t, dtype=float)
    values = np.asarray(values, dtype=float)
    hist, stopped = _run(ident, t, values)
    k = hist.t.shape[0]
    probe = Identifier(probe_model(ident.model))
    col = {s: i for i, s in enumerate(ident.signal_names)}
    pvals = values[:k][:, [col[s] for s in probe.signal_names]]
    ph, _ = _run(probe, t[:k], pvals)
    zs = ph.zhat - ph.errors
    out = {name: zs[:, j] for j, name in enumerate(probe.output_names)}
    m, n = len(ident.output_names), len(ident.parameter_names)
    phi = np.zeros((k, m, n))
    z = np.zeros((k, m))
    pindex = {p: i for i, p in enumerate(ident.parameter_names)}
    for o, e in enumerate(ident.model.equations):
        z[:, o] = out[e.name]
        for p in e.params:
            phi[:, o, pindex[p]] = out['%s:%s' % (e.name, p)]
    if progress is not None:
        progress(k, t.shape[0])
    return Trace(hist.t.copy(), phi, z, hist.theta, hist.errors, stopped)
