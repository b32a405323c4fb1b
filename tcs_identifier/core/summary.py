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
from .trust import judge, Ledger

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
    return settled_between(ident, history.theta[-1], history.theta[k])


def settled_between(ident: Identifier, theta_now: np.ndarray,
                    theta_then: np.ndarray) -> Dict[str, Optional[bool]]:
    """Return :func:`settled` from the estimates now and one window before (live or offline)."""
    names = tuple(ident.parameter_names) + tuple(ident.physical_names)
    with np.errstate(all='ignore'):
        now = np.concatenate([theta_now, ident.physical(theta_now)])
        then = np.concatenate([theta_then, ident.physical(theta_then)])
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


def trust_of(ident: Identifier, history: Optional[History], res: Mapping, guard=None):
    """
    Return the :class:`~.trust.Trust` of a run (the rule of :mod:`.trust`).

    ``guard`` is the run's :class:`~.guarded.Guard` (its disturbances, divergence and
    loss); without one the run counts as one undisturbed segment from its first sample.
    """
    if guard is not None:
        return guard.trust(res['identifiable'], res['settled'])
    ledger = Ledger()
    if history is not None and history.t.shape[0]:
        ledger.record('start', float(history.t[0]))
    elif ident.t is not None:
        ledger.record('start', float(ident.t))
    values = dict(res['estimates'], **res['parameters'])
    law = ident.law_options
    return judge(values, ident.model.physical_dependencies(), res['identifiable'],
                 res['settled'], ident.t, ledger, float(law.get('warmup', 0.0)),
                 float(ident.model.excitation['window']))


def summarize(ident: Identifier, history: Optional[History],
              truth: Optional[Mapping[str, float]] = None, guard=None) -> dict:
    """
    Build the result object of a run.

    Keys: ``system``, ``model``, ``samples``, ``t_end``, ``estimates`` (model parameters),
    ``parameters`` (physical), ``prediction_error_rms`` (per output, last 10 % of the
    run), ``identifiable`` (per model parameter), ``parameters_identifiable`` (per
    physical parameter), ``settled`` (per model and physical parameter, see
    :func:`settled`), ``excitation`` (windowed Gram figures), ``trusted`` and
    ``reasons`` (per model and physical parameter: may the value be read as a result,
    and if not, why; :mod:`.trust`), ``disturbances`` (gaps, lost samples, resets and
    divergence seen) and, when ``truth`` is given, ``true_parameters`` and
    ``relative_errors``.  Non-finite numbers become None.  ``guard``: the run's
    :class:`~.guarded.Guard`, if it had one.
    """
    idf = ident.identifiability()
    rms = {}
    if history is not None and history.t.shape[0]:
        t = history.t
        t0, t1 = t[0], t[-1]
        tail = t >= t1 - RMS_TAIL * (t1 - t0)
        for o, name in enumerate(ident.output_names):
            rms[name] = _num(np.sqrt(np.mean(history.errors[tail, o] ** 2)))
    else:
        rms = dict.fromkeys(ident.output_names)
    phys = ident.physical_dict()
    out = {
        'system': ident.model.system,
        'model': ident.model.name,
        'samples': int(ident.samples),
        't_end': _num(ident.t) if ident.t is not None else None,
        'estimates': {k: _num(v) for k, v in ident.estimates_dict().items()},
        'parameters': {k: _num(v) for k, v in phys.items()},
        'prediction_error_rms': rms,
        'identifiable': dict(idf.identifiable),
        'parameters_identifiable': physical_identifiable(ident, idf.identifiable),
        'settled': settled(ident, history, float(ident.model.excitation['window'])),
        'excitation': {
            'window': idf.window,
            'min_eigenvalue': _num(idf.min_eigenvalue),
            'min_relative_eigenvalue': (_num(idf.relative_eigenvalues[0])
                                        if idf.relative_eigenvalues.size else None),
            'threshold': ident.model.excitation['threshold'],
        },
    }
    trust = trust_of(ident, history, out, guard)
    out['trusted'] = trust.trusted
    out['reasons'] = trust.reasons
    out['disturbances'] = disturbances(guard)
    if truth:
        known = {k: float(v) for k, v in truth.items() if k in phys}
        out['true_parameters'] = known
        out['relative_errors'] = {
            k: (_num((phys[k] - v) / v) if v != 0 else _num(phys[k] - v))
            for k, v in known.items()}
    return out


def disturbances(guard=None) -> dict:
    """Return what disturbed a run: counts of gaps and resets, lost samples, divergence."""
    if guard is None:
        return {'gaps': 0, 'resets': 0, 'lost_samples': 0, 'diverged': None}
    led = guard.ledger
    div = led.diverged
    return {'gaps': led.counts.get('gap', 0), 'resets': led.counts.get('reset', 0),
            'lost_samples': led.lost,
            'diverged': None if div is None else {'t': div.t, 'reason': div.detail}}
