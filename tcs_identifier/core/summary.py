# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The result of an identification run as plain data (what ``tcs-identify --json`` prints).

One function builds it from an :class:`~tcs_identifier.core.identifier.Identifier` and
its :class:`~tcs_identifier.core.identifier.History`, so the offline command, the live
main job and the tests report the same figures.
"""

import math
from typing import Dict, Mapping, Optional, Set

import numpy as np

from .identifiability import LEVELS, lowest_level
from .identifier import History, Identifier
from .residuals import reasons as residual_reasons
from .trust import judge, Ledger

RMS_TAIL = 0.1   # prediction-error RMS over the last 10 % of the run
SETTLED = 0.01   # an estimate has settled when it moved less than 1 % over the last window
WANDER = 0.02   # ... and strayed less than 2 % from its final value within that window
NOISY = 0.5      # a prediction error more than half sample-to-sample noise is noise-dominated
MISFIT = 0.05    # a smooth prediction error above 5 % of the output's RMS: the model does not fit


def _num(x) -> Optional[float]:
    """Return ``x`` as a float, or None where it is None or not finite."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def physical_identifiable(ident: Identifier, identifiable: Mapping[str, bool]) -> Dict[str, bool]:
    """Return, per physical parameter, whether every model parameter it uses is identifiable."""
    deps = ident.model.physical_dependencies()
    return {k: all(identifiable.get(p, False) for p in deps[k]) for k in ident.physical_names}


def excitation_levels(ident: Identifier, idf) -> Dict[str, Optional[str]]:
    """
    Return the excitation scale per model and physical parameter (None: not judged).

    A physical parameter takes the lowest level of the model parameters it uses
    (:mod:`.identifiability`, docs/models.md "The excitation scale").
    """
    names = list(ident.parameter_names) + list(ident.physical_names)
    if idf is None:
        return dict.fromkeys(names)
    deps = ident.model.physical_dependencies()
    out: Dict[str, Optional[str]] = dict(idf.levels)
    for k in ident.physical_names:
        out[k] = lowest_level([idf.levels.get(p, LEVELS[0]) for p in deps[k]])
    return out


def _tail(ident: Identifier, history: Optional[History], window: float):
    """
    Return (None per output, e, z) over the last ``window`` seconds of ``history``.

    ``e`` the prediction errors, ``z = zhat - e`` the outputs there; both None without
    three rows in the window.
    """
    out: Dict[str, Optional[float]] = dict.fromkeys(ident.output_names)
    if history is None or history.t.shape[0] < 3:
        return out, None, None
    k = int(np.searchsorted(history.t, history.t[-1] - window))
    if history.t.shape[0] - k < 3:
        return out, None, None
    e = history.errors[k:]
    return out, e, history.zhat[k:] - e


def noise_fractions(ident: Identifier, history: Optional[History],
                    window: float) -> Dict[str, Optional[float]]:
    """
    Return, per output, the fraction of the prediction error that is sample-to-sample noise.

    Over the last ``window`` seconds, mean((e_k+1 - e_k)^2) / (2 mean(e_k^2)), clipped to
    [0, 1]: about 1 when e is white measurement noise (the noise of z passes into e
    unfiltered), about 0 when e is a smooth model mismatch (a noise-free run).  Above
    :data:`NOISY` the prediction error is dominated by noise: it no longer shows whether
    the estimates are right.  None without two samples in the window.
    """
    out, e, _ = _tail(ident, history, window)
    if e is None:
        return out
    with np.errstate(all='ignore'):
        ms = np.mean(e ** 2, axis=0)
        fr = np.mean(np.diff(e, axis=0) ** 2, axis=0) / (2.0 * ms)
    for o, name in enumerate(ident.output_names):
        out[name] = float(min(max(fr[o], 0.0), 1.0)) if ms[o] > 0 else 0.0
    return out


def misfits(ident: Identifier, history: Optional[History],
            window: float) -> Dict[str, Optional[float]]:
    """
    Return, per output, RMS(e) / RMS(z) over the last ``window`` seconds: how badly it fits.

    ``z = zhat - e`` is the equation's output.  About 1e-4 ... 5e-3 for a converged
    noise-free run; 0.5 for estimates stuck far from the truth (a gain of 1e-4); None
    without three samples in the window or where z is zero there.
    """
    out, e, z = _tail(ident, history, window)
    if e is None:
        return out
    with np.errstate(all='ignore'):
        ez = np.sqrt(np.mean(e ** 2, axis=0))
        zz = np.sqrt(np.mean(z ** 2, axis=0))
    for o, name in enumerate(ident.output_names):
        if zz[o] > 0 and math.isfinite(ez[o] / zz[o]):
            out[name] = float(ez[o] / zz[o])
    return out


def joint_movers(ident: Identifier, moving: Set[str]) -> Set[str]:
    """
    Return ``moving`` widened to whole equations: what is not final because its equation moves.

    The law solves an equation's estimates together, and its slowest mode is a combination
    of them: while one still moves, the others have not converged either, even when they
    change by less than 1 % per window (a weakly excited direction: on the corrector with
    g = sin 2t, mu2 moved 0.5 % per 50 s while 6.5 % off, alpha2 and beta2 of the same (40)
    still moving).  An equation moves when a physical parameter computed from it moves, or
    a model parameter of it that no physical parameter uses; then every model parameter of
    it and every physical parameter computed from them is moving.  ``moving`` holds model
    and physical parameter names.
    """
    deps = ident.model.physical_dependencies()
    users: Dict[str, list] = {p: [q for q, used in deps.items() if p in used]
                              for p in ident.parameter_names}
    out = set(moving)
    for e in ident.model.equations:
        if any(q in moving for p in e.params for q in users[p]) or \
                any(p in moving and not users[p] for p in e.params):
            for p in e.params:
                out.add(p)
                out.update(users[p])
    return out


def settled_reasons(ident: Identifier, history: Optional[History], window: float,
                    std: Optional[np.ndarray] = None, bias: Optional[np.ndarray] = None,
                    sampling: Optional[np.ndarray] = None,
                    steps: Optional[np.ndarray] = None) -> Dict[str, Optional[list]]:
    """
    Return, per model and physical parameter, why its estimate is not final (empty: final).

    Reasons, each judged on the physical parameters (the scale a user reads):

    - ``moving``: it changed by more than 1 % of its final magnitude over the last
      ``window`` seconds (it still converges), or strayed from its final value by more
      than 2 % within them (it wanders, e.g. under noise);
    - ``uncertain``: its standard deviation ``std`` (physical, when the law gives one)
      is more than 0.5 % of its magnitude, i.e. +-2 std wider than +-1 %, or that of
      another physical parameter computed from the same equation is (one equation's
      estimates are solved together and share their errors);
    - ``noise``: the law gives no standard deviation and the prediction error of an
      equation it depends on is dominated by noise (:func:`noise_fractions`), so the
      data cannot confirm the estimate;
    - ``noise_bias``: the estimated noise-induced bias ``bias`` (physical, from
      :mod:`.noisecheck`, when given) is more than 0.5 % of its magnitude;
    - ``sampling``: the sampling error ``sampling`` (:func:`.noisecheck.sampling_bias`,
      from the estimates on every second and fourth sample) is more than 0.5 % of its
      magnitude, and more than 3 standard deviations where there is one;
    - ``steps``: the step-timing change ``steps`` (:func:`.noisecheck.step_timing`: the
      estimates with every step of a held signal put at the other end of its sample
      interval) is more than 0.5 % of its magnitude, and more than 3 standard deviations;
    - ``misfit``: the prediction error of an equation it depends on is more than
      :data:`MISFIT` of that equation's output (:func:`misfits`) and not noise
      (:func:`noise_fractions` at most :data:`NOISY`): the estimates do not describe
      the data, however still they stand (a law too slow to converge in the run, or a
      model that does not fit the plant).

    A model parameter gets the reasons of every physical parameter computed from it (or,
    if none is, its own by the same tests).  None when the run is shorter than two
    windows (``window`` or the model's ``excitation.window``, the longer).  An
    identifiable parameter that is not final needs a longer run, a richer input, less
    noise or a law with a standard deviation (``rls``).
    """
    names = tuple(ident.parameter_names) + tuple(ident.physical_names)
    if history is None or history.t.shape[0] < 2 or not window > 0:
        return dict.fromkeys(names)
    t = history.t
    # Two whole windows of the model: the Gram window's span (``window`` here) drops by a
    # block each time one starts, and a verdict must not come and go with it.
    if t[-1] - t[0] < 2 * max(window, float(ident.model.excitation['window'])):
        return dict.fromkeys(names)
    k = int(np.searchsorted(t, t[-1] - window))
    with np.errstate(all='ignore'):
        tail = np.hstack([history.theta[k:], ident.physical(history.theta[k:])])
        now = tail[-1]
        moved = np.abs(tail[0] - now) / np.abs(now)
        strayed = np.max(np.abs(tail - now), axis=0) / np.abs(now)
    own = {n: (['moving'] if not (moved[i] < SETTLED and strayed[i] < WANDER) else [])
           for i, n in enumerate(names)}
    for n in joint_movers(ident, {n for n, r in own.items() if r}) - {n for n in own if own[n]}:
        own[n].append('moving')
    if std is not None:
        with np.errstate(all='ignore'):
            rel = np.asarray(std, dtype=float) / np.abs(now[len(ident.parameter_names):])
        loose = set()
        for q, r in zip(ident.physical_names, rel.tolist()):
            if not r <= 0.5 * SETTLED:
                loose.update(ident.model.physical_dependencies()[q])
        # One equation's estimates are solved together and share their errors: when one
        # is loose, none of that equation is final.
        for e in ident.model.equations:
            if loose & set(e.params):
                loose.update(e.params)
        for q, used in ident.model.physical_dependencies().items():
            if loose & set(used):
                own[q].append('uncertain')
    else:
        noisy = {o for o, f in noise_fractions(ident, history, window).items()
                 if f is not None and f > NOISY}
        for e in ident.model.equations:
            if e.name in noisy:
                for p in e.params:
                    if 'noise' not in own[p]:
                        own[p].append('noise')
    if bias is not None:
        with np.errstate(all='ignore'):
            rb = np.abs(np.asarray(bias, dtype=float)) / np.abs(now[len(ident.parameter_names):])
        for q, r in zip(ident.physical_names, rb.tolist()):
            if not r <= 0.5 * SETTLED:
                own[q].append('noise_bias')
    for reason, change in (('sampling', sampling), ('steps', steps)):
        if change is None:
            continue
        with np.errstate(all='ignore'):
            move = np.abs(np.asarray(change, dtype=float))
            rs = move / np.abs(now[len(ident.parameter_names):])
            loose = move > 3.0 * np.asarray(std, dtype=float) if std is not None else \
                np.ones(move.shape, dtype=bool)
        for q, r, big in zip(ident.physical_names, rs.tolist(), loose.tolist()):
            if not r <= 0.5 * SETTLED and big:
                own[q].append(reason)
    fractions = noise_fractions(ident, history, window)
    fits = misfits(ident, history, window)
    for e in ident.model.equations:
        bad = fits.get(e.name)
        if bad is not None and bad > MISFIT and not (fractions.get(e.name) or 0.0) > NOISY:
            for p in e.params:
                if 'misfit' not in own[p]:
                    own[p].append('misfit')
    deps = ident.model.physical_dependencies()
    for q in ident.physical_names:
        for p in deps[q]:
            for r in ('noise', 'misfit'):
                if r in own[p] and r not in own[q]:
                    own[q].append(r)
    users: Dict[str, list] = {p: [] for p in ident.parameter_names}
    for phys, used in deps.items():
        for p in used:
            users[p].append(phys)
    out: Dict[str, Optional[list]] = {}
    for p in ident.parameter_names:
        if users[p]:
            out[p] = sorted({r for q in users[p] for r in own[q]})
        else:
            out[p] = own[p]
    out.update({q: own[q] for q in ident.physical_names})
    return out


def settled(ident: Identifier, history: Optional[History], window: float,
            std: Optional[np.ndarray] = None) -> Dict[str, Optional[bool]]:
    """Return, per parameter, whether its estimate is final (:func:`settled_reasons` empty)."""
    return {k: (None if r is None else not r)
            for k, r in settled_reasons(ident, history, window, std).items()}


def settled_between(ident: Identifier, theta_now: np.ndarray,
                    theta_then: np.ndarray) -> Dict[str, Optional[bool]]:
    """
    Return the ``moving`` test of :func:`settled_reasons` from two estimates (live).

    identifier_node keeps no history: it compares the estimates now with those one
    window before (kept by :class:`~.guarded.Guard`).  A physical parameter has settled
    when it moved by less than 1 % of its magnitude; a model parameter when every
    physical parameter computed from it has (or by the same test on itself).
    """
    names = tuple(ident.parameter_names) + tuple(ident.physical_names)
    with np.errstate(all='ignore'):
        now = np.concatenate([theta_now, ident.physical(theta_now)])
        then = np.concatenate([theta_then, ident.physical(theta_then)])
        moved = np.abs(now - then) / np.abs(now)
    own = {n: bool(m < SETTLED) for n, m in zip(names, moved.tolist())}
    for n in joint_movers(ident, {n for n, ok in own.items() if not ok}):
        own[n] = False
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
        return guard.trust(res['identifiable'], res['settled'], res.get('settled_reasons'))
    ledger = Ledger()
    if history is not None and history.t.shape[0]:
        ledger.record('start', float(history.t[0]))
    elif ident.t is not None:
        ledger.record('start', float(ident.t))
    values = dict(res['estimates'], **res['parameters'])
    t_end = res.get('t_end') if ident.t is None else ident.t      # a recorded history: its end
    return judge(values, ident.model.physical_dependencies(), res['identifiable'],
                 res['settled'], t_end, ledger, ident.law.hold(),
                 float(ident.model.excitation['window']), res.get('settled_reasons'))


def disturbances(guard=None) -> dict:
    """Return what disturbed a run: counts of gaps and resets, lost samples, divergence."""
    if guard is None:
        return {'gaps': 0, 'resets': 0, 'lost_samples': 0, 'diverged': None}
    led = guard.ledger
    div = led.diverged
    return {'gaps': led.counts.get('gap', 0), 'resets': led.counts.get('reset', 0),
            'lost_samples': led.lost,
            'diverged': None if div is None else {'t': div.t, 'reason': div.detail}}


def _std_dict(names, values) -> Dict[str, Optional[float]]:
    if values is None:
        return dict.fromkeys(names)
    return {k: _num(v) for k, v in zip(names, values.tolist())}


def summarize(ident: Identifier, history: Optional[History],
              truth: Optional[Mapping[str, float]] = None,
              noise: Optional[Mapping[str, object]] = None, guard=None) -> dict:
    """
    Build the result object of a run.

    Keys: ``system``, ``model``, ``samples``, ``t_end``, ``estimates`` (model parameters),
    ``parameters`` (physical), ``law``, ``bias_compensation`` (what rls's compensation
    did at the last sample, None for other laws), ``estimates_std`` and
    ``parameters_std`` (standard deviations, None where the law gives none,
    :mod:`.uncertainty`),
    ``prediction_error_rms`` (per output, last 10 % of the run), ``identifiable`` (per
    model parameter), ``parameters_identifiable`` (per physical parameter), ``settled``
    and ``settled_reasons`` (per model and physical parameter, see
    :func:`settled_reasons`), ``prediction_error_noise_fraction`` (per output,
    :func:`noise_fractions`), ``excitation`` (windowed Gram figures), with ``noise``
    (:mod:`.noisecheck` results: ``levels`` per signal, ``bias`` and ``sampling`` per
    physical parameter)
    ``noise_check``, ``trusted`` and ``reasons`` (per model and physical parameter: may
    the value be read as a result, and if not, why; :mod:`.trust`), ``disturbances``
    (gaps, lost samples, resets and divergence seen) and, when ``truth`` is given,
    ``true_parameters``, ``relative_errors`` and ``not_in_model`` (true parameters the
    model does not estimate, e.g. those a generated model cannot recover,
    docs/systems.md).  Non-finite numbers become None.  ``guard``: the run's
    :class:`~.guarded.Guard`, if it had one.
    """
    std_est, std_phys = ident.standard_deviations()
    t_end = ident.t if ident.t is not None else None
    return _result(ident, history, ident.estimates, int(ident.samples), t_end,
                   ident.identifiability(), truth, noise, std_est, std_phys, guard)


def summarize_history(ident: Identifier, history: History,
                      truth: Optional[Mapping[str, float]] = None) -> dict:
    """
    Build the result object from a recorded history alone (a result bag, ``--out-csv``).

    The same keys and figures as :func:`summarize` for the same run, except what the
    history does not record: the regressors' Gram matrix and the law's covariance.
    ``identifiable`` and ``parameters_identifiable`` are None per parameter (not judged),
    ``excitation`` is None, the standard deviations are None, and ``settled`` and
    ``prediction_error_noise_fraction`` are judged over the model's ``excitation.window``
    (a run's summary uses the span its Gram window covered) without the noise checks.
    """
    k = history.t.shape[0]
    theta = history.theta[-1] if k else ident.estimates
    return _result(ident, history, theta, k, history.t[-1] if k else None, None, truth,
                   None, None, None)


def _result(ident: Identifier, history: Optional[History], theta: np.ndarray, samples: int,
            t_end: Optional[float], idf, truth: Optional[Mapping[str, float]],
            noise: Optional[Mapping[str, object]], std_est, std_phys, guard=None) -> dict:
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
    bias = None if not noise else noise.get('bias')
    sampling = None if not noise else noise.get('sampling')
    steps = None if not noise else noise.get('steps')
    if idf is None:         # a recorded history: no regressors, nothing judged
        window = float(ident.model.excitation['window'])
        identifiable = dict.fromkeys(ident.parameter_names)
        phys_identifiable = dict.fromkeys(ident.physical_names)
        excitation = None
    else:
        window = idf.window
        identifiable = dict(idf.identifiable)
        phys_identifiable = physical_identifiable(ident, idf.identifiable)
        excitation = {
            'window': idf.window,
            'min_eigenvalue': _num(idf.min_eigenvalue),
            'min_relative_eigenvalue': (_num(idf.relative_eigenvalues[0])
                                        if idf.relative_eigenvalues.size else None),
            'threshold': ident.model.excitation['threshold'],
            'weak_threshold': _num(idf.weak_threshold),
            'seen': _num(idf.seen),
        }
    reasons = settled_reasons(ident, history, window, std_phys, bias, sampling, steps)
    comp = getattr(guard, 'compensation', None)
    found = getattr(guard, 'residual', None)
    more = [comp.late_parameters(ident.model) if comp is not None else {},
            residual_reasons(ident.model, found)]
    for extra in more:
        for name, why in extra.items():
            if reasons.get(name) is not None and why[0] not in reasons[name]:
                reasons[name] = reasons[name] + why
    out = {
        'system': ident.model.system,
        'model': ident.model.name,
        'samples': samples,
        't_end': _num(t_end) if t_end is not None else None,
        'estimates': {k: _num(v) for k, v in zip(ident.parameter_names, theta.tolist())},
        'parameters': {k: _num(v) for k, v in phys.items()},
        'prediction_error_rms': rms,
        'identifiable': identifiable,
        'parameters_identifiable': phys_identifiable,
        'law': ident.law_name,
        'bias_compensation': None if idf is None else ident.bias_status(),
        'estimates_std': _std_dict(ident.parameter_names, std_est),
        'parameters_std': _std_dict(ident.physical_names, std_phys),
        'settled': {k: (None if r is None else not r) for k, r in reasons.items()},
        'settled_reasons': reasons,
        'prediction_error_noise_fraction': noise_fractions(ident, history, window),
        'prediction_error_misfit': misfits(ident, history, window),
        'excitation': excitation,
        'excitation_level': excitation_levels(ident, idf),
        'signal_delays': None if comp is None else comp.report(),
        'residual_test': found,
    }
    if noise:
        out['noise_check'] = {
            'signal_noise_std': {k: _num(v) for k, v in
                                 zip(ident.signal_names, noise['levels'].tolist())},
            'parameters_noise_bias': _std_dict(ident.physical_names, bias),
            'parameters_sampling_change': _std_dict(ident.physical_names, sampling),
            'parameters_step_timing_change': _std_dict(ident.physical_names,
                                                       noise.get('steps')),
        }
    trust = trust_of(ident, history, out, guard)
    out['trusted'] = trust.trusted
    out['reasons'] = trust.reasons
    out['disturbances'] = disturbances(guard)
    if truth:
        known = {k: float(v) for k, v in truth.items() if k in phys}
        out['true_parameters'] = known
        out['not_in_model'] = [k for k in truth if k not in phys]
        out['relative_errors'] = {
            k: (_num((phys[k] - v) / v) if v != 0 else _num(phys[k] - v))
            for k, v in known.items()}
    return out
