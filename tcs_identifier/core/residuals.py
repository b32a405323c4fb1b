# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Residual test, a trust condition: the prediction error must not follow the regressors.

System identification tools validate a model on its residuals (MATLAB ``resid``): the
prediction error of a model that describes the data is uncorrelated with the inputs at
every lag.  Here the prediction error e_o = zhat_o - z_o of equation o is compared with
each regressor phi_o,i of that equation, shifted by +-1 ... +-:data:`LAGS` samples:

    rho_o = max over i and lag |corr(e_o(t), phi_o,i(t - lag))|,
    structured_o = rho_o * RMS(e_o) / RMS(z_o)

over the last excitation window (the regressors from the model's probe,
:class:`.analysis.recording.Probe`, the filters' transient left out).  ``structured``
is the RMS of the part of e that the best lagged regressor explains, relative to the
output.  An equation **fails** when rho_o > :data:`RHO` and structured_o >
:data:`STRUCTURED`; its estimates are then not trusted (``settled_reasons``
``residual``).

Decisions (the paper is silent; measured on the tracking plant simulated independently,
test/test_delays.py, and the shipped bags):

- lag 0 is left out: the noise of z is in both e and, where the output is a regressor,
  in phi (a correct model under 5 % noise has corr 0.05 at lag 0, the noise share);
- no whiteness test of e itself: the observer (15) and the filters (35) colour the
  prediction error of a correct model (under noise it is low-passed noise; noise-free
  it is the small, smooth discretisation error), so "not white" says nothing there;
- an equation with a relay ``sign`` (the corrector's (41)) is not tested (None): a relay
  switching between samples leaves a structured prediction error of the size of the
  sampling error (3e-3 of the output under a PRBS with the estimates right to 5e-5);
  the sampling and step checks judge it;
- structure alone is not enough: a converged noise-free run's small residual (the
  discretisation error) is smooth and correlates with the regressors (rho 0.7 ... 0.99)
  at 3e-5 ... 8.4e-4 of the output at 100 Hz (tracking_rich, gradient law) and 2.6e-3
  at 20 Hz (the corrector's (39) under one sinusoid, estimates right to 0.2 %); so the
  structured part must also exceed :data:`STRUCTURED` = 0.5 % of the output.  A signal
  one sample late (uncompensated) gave 5.9e-3, two samples 1.2e-2; 5 % noise with rls
  rho 0.037, well under :data:`RHO`.
"""

from __future__ import annotations

import math
from typing import Dict, Optional, Sequence

import numpy as np

from .models import Model
from .relays import relays

__all__ = ['failing', 'figures', 'LAGS', 'reasons', 'RHO', 'STRUCTURED']

LAGS = 25
"""Lags tested each side, in samples (lag 0 left out), as MATLAB's resid."""
RHO = 0.2
"""Correlation above which the prediction error is structured by a regressor."""
STRUCTURED = 5e-3
"""... and the structured part's RMS relative to the output's above which it matters."""


def figures(model: Model, t: np.ndarray, values: np.ndarray, errors: np.ndarray,
            window: float) -> Dict[str, Optional[dict]]:
    """
    Return per equation ``{'rho', 'lag', 'structured'}`` (module docstring), or None.

    ``t``, ``values`` (model signal order) and ``errors`` (per equation) are the
    samples of a run, one row each; the last ``window`` seconds are judged.  None for an
    equation without enough samples (4 LAGS after the filters' transient).
    """
    from .analysis.recording import Probe

    out: Dict[str, Optional[dict]] = dict.fromkeys(model.output_names)
    t = np.asarray(t, dtype=float)
    if t.shape[0] < 2:
        return out
    start = int(np.searchsorted(t, t[-1] - window))
    slowest = min([e.chi for e in model.equations] + [f.mu for f in model.filters])
    t, values, errors = t[start:], np.asarray(values)[start:], np.asarray(errors)[start:]
    ok = np.all(np.isfinite(values), axis=1) & np.all(np.isfinite(errors), axis=1)
    if not ok.all() or t.shape[0] < 2 or np.any(np.diff(t) <= 0):
        return out
    phi, z = Probe(model).feed(t, values)
    skip = int(np.searchsorted(t, t[0] + 5.0 / slowest))
    if t.shape[0] - skip < 4 * LAGS:
        return out
    index = {p: i for i, p in enumerate(model.params)}
    signs = relays(model, np.array([e.chi for e in model.equations])).signs
    for o, e in enumerate(model.equations):
        if signs.shape[1] and signs[o].any():
            continue                # a relay's sampled switching: the sampling checks'
        out[e.name] = _equation(errors[skip:, o], z[skip:, o],
                                phi[skip:, o, [index[p] for p in e.params]])
    return out


def _equation(e: np.ndarray, z: np.ndarray, phi: np.ndarray) -> Optional[dict]:
    ez = math.sqrt(float(np.mean(e ** 2)))
    zz = math.sqrt(float(np.mean(z ** 2)))
    if not zz > 0:
        return None
    k = e.shape[0]
    core = e[LAGS:k - LAGS] - np.mean(e[LAGS:k - LAGS])
    ce = float(np.einsum('i,i->', core, core))
    best, at = 0.0, 0
    if ce > 0:
        for j in range(phi.shape[1]):
            for lag in range(-LAGS, LAGS + 1):
                if lag == 0:
                    continue
                p = phi[LAGS - lag:k - LAGS - lag, j]
                p = p - np.mean(p)
                cp = float(np.einsum('i,i->', p, p))
                if cp > 0:
                    r = abs(float(np.einsum('i,i->', core, p))) / math.sqrt(ce * cp)
                    if r > best:
                        best, at = r, lag
    return {'rho': best, 'lag': at, 'structured': best * ez / zz}


def failing(found: Dict[str, Optional[dict]]) -> list:
    """Return the equations whose prediction error is structured (module docstring)."""
    return [o for o, f in found.items()
            if f is not None and f['rho'] > RHO and f['structured'] > STRUCTURED]


def reasons(model: Model, found: Optional[Dict[str, Optional[dict]]]) -> Dict[str, list]:
    """Return ``['residual']`` per model and physical parameter of a failing equation."""
    bad: Sequence[str] = failing(found) if found else ()
    if not bad:
        return {}
    params = {p for e in model.equations if e.name in bad for p in e.params}
    deps = model.physical_dependencies()
    names = params | {q for q, used in deps.items() if params & set(used)}
    return {n: ['residual'] for n in names}
