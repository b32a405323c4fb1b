"""
The result of an identification run as plain data (what ``tcs-identify --json`` prints).

One function builds it from an :class:`~tcs_identifier.core.identifier.Identifier` and
its :class:`~tcs_identifier.core.identifier.History`, so the offline command, the live
main job and the tests report the same figures.
"""

import math
from typing import Dict, Mapping, Optional

import numpy as np

from .identifier import History, Identifier

RMS_TAIL = 0.1   # prediction-error RMS over the last 10 % of the run
SETTLED = 0.01   # an estimate has settled when it moved less than 1 % over the last window


def _num(x) -> Optional[float]:
    x = float(x)
    return x if math.isfinite(x) else None


def physical_identifiable(ident: Identifier, identifiable: Mapping[str, bool]) -> Dict[str, bool]:
    """Return, per physical parameter, whether every model parameter it uses is identifiable."""
    deps = ident.model.physical_dependencies()
    return {k: all(identifiable.get(p, False) for p in deps[k]) for k in ident.physical_names}


def settled(ident: Identifier, history: Optional[History],
            window: float) -> Dict[str, Optional[bool]]:
    """
    Return, per model and physical parameter, whether its estimate has stopped moving.

    A physical parameter has settled when it changed by less than 1 % of its final
    magnitude over the last ``window`` seconds; a model parameter when every physical
    parameter computed from it has (or, if none is, by the same test on itself: model
    parameters may be near zero, physical ones are the scale a user reads).  None when
    the run is shorter than two windows.  An identifiable parameter that has not
    settled needs a longer run (its excitation is weak), whatever its current value.
    """
    names = tuple(ident.parameter_names) + tuple(ident.physical_names)
    if history is None or history.t.shape[0] < 2 or not window > 0:
        return dict.fromkeys(names)
    t = history.t
    if t[-1] - t[0] < 2 * window:
        return dict.fromkeys(names)
    k = int(np.searchsorted(t, t[-1] - window))
    with np.errstate(all='ignore'):
        now = np.concatenate([history.theta[-1], ident.physical(history.theta[-1])])
        then = np.concatenate([history.theta[k], ident.physical(history.theta[k])])
        moved = np.abs(now - then) / np.abs(now)
    own = {n: bool(m < SETTLED) for n, m in zip(names, moved.tolist())}
    users: Dict[str, list] = {p: [] for p in ident.parameter_names}
    for phys, deps in ident.model.physical_dependencies().items():
        for p in deps:
            users[p].append(phys)
    out = {p: (all(own[q] for q in users[p]) if users[p] else own[p])
           for p in ident.parameter_names}
    out.update({q: own[q] for q in ident.physical_names})
    return out


def summarize(ident: Identifier, history: Optional[History],
              truth: Optional[Mapping[str, float]] = None) -> dict:
    """
    Build the result object of a run.

    Keys: ``system``, ``model``, ``samples``, ``t_end``, ``estimates`` (model parameters),
    ``parameters`` (physical), ``prediction_error_rms`` (per output, last 10 % of the
    run), ``identifiable`` (per model parameter), ``parameters_identifiable`` (per
    physical parameter), ``settled`` (per model and physical parameter, see
    :func:`settled`), ``excitation`` (windowed Gram figures) and, when ``truth`` is
    given, ``true_parameters`` and ``relative_errors``.  Non-finite numbers become None.
    """
    t_end = ident.t if ident.t is not None else None
    return _result(ident, history, ident.estimates, int(ident.samples), t_end,
                   ident.identifiability(), truth)


def summarize_history(ident: Identifier, history: History,
                      truth: Optional[Mapping[str, float]] = None) -> dict:
    """
    Build the result object from a recorded history alone (a result bag, ``--out-csv``).

    The same keys and figures as :func:`summarize` for the same run, except what the
    history does not record: the regressors' Gram matrix.  ``identifiable`` and
    ``parameters_identifiable`` are None per parameter (not judged), ``excitation`` is
    None, and ``settled`` is judged over the model's ``excitation.window``.
    """
    k = history.t.shape[0]
    theta = history.theta[-1] if k else ident.estimates
    return _result(ident, history, theta, k, history.t[-1] if k else None, None, truth)


def _result(ident: Identifier, history: Optional[History], theta: np.ndarray, samples: int,
            t_end: Optional[float], idf, truth: Optional[Mapping[str, float]]) -> dict:
    rms = {}
    if history is not None and history.t.shape[0]:
        t = history.t
        t0, t1 = t[0], t[-1]
        tail = t >= t1 - RMS_TAIL * (t1 - t0)
        for o, name in enumerate(ident.output_names):
            rms[name] = _num(np.sqrt(np.mean(history.errors[tail, o] ** 2)))
    else:
        rms = dict.fromkeys(ident.output_names)
    phys = dict(zip(ident.physical_names, ident.physical(theta).tolist()))
    if idf is None:
        identifiable = dict.fromkeys(ident.parameter_names)
        excitation = None
        window = ident.model.excitation['window']
    else:
        identifiable = dict(idf.identifiable)
        window = idf.window
        excitation = {
            'window': idf.window,
            'min_eigenvalue': _num(idf.min_eigenvalue),
            'min_relative_eigenvalue': (_num(idf.relative_eigenvalues[0])
                                        if idf.relative_eigenvalues.size else None),
            'threshold': ident.model.excitation['threshold'],
        }
    out = {
        'system': ident.model.system,
        'model': ident.model.name,
        'samples': samples,
        't_end': _num(t_end) if t_end is not None else None,
        'estimates': {k: _num(v) for k, v in zip(ident.parameter_names, theta.tolist())},
        'parameters': {k: _num(v) for k, v in phys.items()},
        'prediction_error_rms': rms,
        'identifiable': identifiable,
        'parameters_identifiable': (physical_identifiable(ident, identifiable) if idf is not None
                                    else dict.fromkeys(ident.physical_names)),
        'settled': settled(ident, history, window),
        'excitation': excitation,
    }
    if truth:
        known = {k: float(v) for k, v in truth.items() if k in phys}
        out['true_parameters'] = known
        out['relative_errors'] = {
            k: (_num((phys[k] - v) / v) if v != 0 else _num(phys[k] - v))
            for k, v in known.items()}
    return out
