# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The whole analysis of one record: :func:`analyze` returns what ``tcs-analyze --json`` prints.

Parts (each states the equation or theorem it implements and the span it used):
``excitation_constancy`` (8), ``excitation`` (Gram directions), ``advice``,
``cross_connection`` (secants (18)), ``theorems_4_5``, ``theorems_1_3`` and a per-equation
``summary``.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, Mapping, Optional

import numpy as np

from .advice import advise
from .directions import directions
from .excitation import excitation_constancy
from .recording import record, Trace
from .secants import secant_test
from .theorems import effective_gains, IMPLEMENTS_45, theorem45, theorems13
from .windows import AnalysisError, choose_span, mean_over
from .. import expressions as ex
from ..identifier import History, Identifier
from ..models import Model
from ..samples import CODES, SampleGate
from ..segments import DEFAULT_GAP_FACTOR


DIVERGED = 1e60   # beyond this a record is taken as diverging (squares stay finite)


@dataclass
class Analysis:
    """The result of :func:`analyze`: ``result`` (the JSON dict), ``trace`` and arrays."""

    result: dict
    trace: Trace
    arrays: Dict[str, np.ndarray] = field(default_factory=dict)


def needed_signals(model: Model) -> tuple:
    """Signals the analysis reads: the model's, and those of the structure pairs."""
    out = list(model.signals)
    st = model.structures
    if st is not None:
        for p in st.pairs:
            extra = [p.channel_input] if p.channel_input else []
            for n in sorted(p.u.names() | p.y.names()) + extra:
                if n not in out:
                    out.append(n)
        for n in st.inputs:
            if n not in out:
                out.append(n)
    return tuple(out)


def true_thetas(model: Model, truth: Optional[Mapping[str, float]]) -> Optional[Dict[str, float]]:
    """Return the true model parameters from known physical ones (``true_values``)."""
    st = model.structures
    if not truth or st is None or not st.true_values:
        return None
    values = dict(model.constants)
    values.update({k: float(v) for k, v in truth.items()
                   if isinstance(v, (int, float)) and not isinstance(v, bool)})
    out = {}
    for p, node in st.true_values.items():
        try:
            out[p] = float(ex.evaluate_point(node, values))
        except KeyError:
            return None
    return out


def analyze(model: Model, t: np.ndarray, signals: Mapping[str, np.ndarray],
            truth: Optional[Mapping[str, float]] = None, window: Optional[float] = None,
            t0: Optional[float] = None, delta: Optional[float] = None,
            progress=None, stamps_ns: Optional[np.ndarray] = None,
            history: Optional[History] = None,
            gap_factor: float = DEFAULT_GAP_FACTOR) -> Analysis:
    """
    Analyse one record (see module docstring); a record with gaps on its longest part.

    ``signals`` maps each name of :func:`needed_signals` to its samples, ``t`` their
    times [s] (``stamps_ns``: the recorded integer stamps, if any).  ``history``: the
    session's run on these samples, if one was made (``tcs-report``): it is not run
    again (:func:`.recording.record`); ``gap_factor``: the sample gate's (a longer step
    restarts the filters, docs/trust.md).  Windows of (8) and secants across a pause
    would average an interpolated line, so a record with gaps is analysed on its longest
    continuous part (:func:`longest_part`), with the first warning saying so; the same
    for ``tcs-analyze`` and ``tcs-report``.  Raises :class:`AnalysisError` (one line)
    when the data cannot be analysed as asked.
    """
    t = np.asarray(t, dtype=float)
    a, b, cut = longest_part(t, gap_factor)
    if cut:
        t = t[a:b]
        signals = {n: np.asarray(v)[a:b] for n, v in signals.items()}
        stamps_ns = None if stamps_ns is None else np.asarray(stamps_ns)[a:b]
        if history is not None and history.t.shape[0] >= b:
            history = History(history.t[a:b], history.theta[a:b], history.errors[a:b],
                              history.zhat[a:b])
        else:
            history = None
    try:
        res = _analyze(model, t, signals, truth, window, t0, delta, progress, stamps_ns,
                       history, gap_factor)
    except AnalysisError as exc:
        if cut:             # say that the record was cut at a gap, on the same line
            raise AnalysisError('%s (%s)' % (exc, cut)) from None
        raise
    if cut:
        res.result['warnings'].insert(0, cut)
    return res


def longest_part(t: np.ndarray, gap_factor: float = DEFAULT_GAP_FACTOR):
    """
    Return (a, b, warning): rows a:b are the longest continuous part of stamps ``t`` [s].

    Gaps are the sample gate's (:mod:`tcs_identifier.core.segments`: a step over
    ``gap_factor`` nominal periods), the rule ``tcs-identify`` restarts its filters at.
    No gap: (0, len(t), None).
    """
    t = np.asarray(t, dtype=float)
    codes = SampleGate(('t',), gap_factor=gap_factor).check_batch(t, np.ones(t.shape, bool))
    cuts = np.flatnonzero(codes == CODES['gap'])
    if not cuts.size:
        return 0, t.shape[0], None
    edges = np.concatenate([[0], cuts, [t.shape[0]]])
    spans = [(t[b - 1] - t[a], a, b) for a, b in zip(edges[:-1], edges[1:]) if b > a]
    _, a, b = max(spans)
    steps = t[cuts] - t[cuts - 1]
    worst = int(np.argmax(steps))
    return int(a), int(b), (
        'the record has %d gap(s) in its stamps (the longest %.6g s before t=%.6g s): '
        'analysed its longest continuous part, t = %.6g .. %.6g s (%d samples)'
        % (cuts.size, steps[worst], t[cuts[worst]], t[a], t[b - 1], b - a))


def _analyze(model: Model, t: np.ndarray, signals: Mapping[str, np.ndarray],
             truth: Optional[Mapping[str, float]] = None, window: Optional[float] = None,
             t0: Optional[float] = None, delta: Optional[float] = None,
             progress=None, stamps_ns: Optional[np.ndarray] = None,
             history: Optional[History] = None,
             gap_factor: float = DEFAULT_GAP_FACTOR) -> Analysis:
    """
    Analyse one continuous record (:func:`analyze`).

    ``signals`` maps each name of :func:`needed_signals` to its samples, ``t`` their
    times [s] (``stamps_ns``: the recorded integer stamps, if any).  ``history``: the
    session's run on these samples, if one was made (``tcs-report``): it is not run
    again (:func:`.recording.record`); ``gap_factor``: the sample gate's (a longer step
    restarts the filters, docs/trust.md).  Raises :class:`AnalysisError` (one line) when
    the data cannot be analysed as asked.
    """
    ident = Identifier(model)
    values = np.column_stack([np.asarray(signals[s], dtype=float) for s in ident.signal_names])
    tr = record(ident, t, values, progress, stamps_ns, history, gap_factor)
    warnings = []
    tr = _until_divergence(tr, signals, warnings)
    if tr.t.shape[0] < 2:
        raise AnalysisError('no sample could be processed: %s' % (tr.stopped or 'no data'))
    k = tr.t.shape[0]
    sig = {n: np.asarray(v, dtype=float)[:k] for n, v in signals.items()}
    given = window is not None
    window = float(window if given else model.excitation['window'])
    length = float(tr.t[-1] - tr.t[0])
    if warnings and not given and t0 is None and length < 2 * window:
        window = length / 2          # diverging data: the span the record allows
        warnings.append('window shortened to %.6g s (half of the record before it diverges)'
                        % window)
    span = choose_span(tr.t, window, t0)
    thr = model.excitation['threshold']
    st = model.structures
    inputs = st.inputs if st else ()
    pindex = {p: i for i, p in enumerate(model.params)}

    ec_signals = {}
    for s in model.signals:
        ec_signals[s] = ('input g_i' if s in inputs else 'measured', sig[s])
    pair_u = []
    for p in (st.pairs if st else ()):
        with np.errstate(all='ignore'):
            u = np.broadcast_to(ex.evaluate_point(p.u, sig), (k,)).astype(float)
            y = np.broadcast_to(ex.evaluate_point(p.y, sig), (k,)).astype(float)
        pair_u.append((p, u, y))
        ec_signals.setdefault(p.u_text, ('cross-connection input v_i (pair %s)' % p.name, u))
    vectors = {}
    eq_list = []
    for o, e in enumerate(model.equations):
        idx = [pindex[p] for p in e.params]
        eq_list.append((e.name, list(e.params), idx))
        vectors[e.name] = tr.phi[:, o][:, idx]
        for j, p in enumerate(e.params):
            role = 'regressor P (%s)' % e.regressor_texts[j]
            ec_signals['%s:%s' % (e.name, p)] = (role, tr.phi[:, o, pindex[p]])
    ec = excitation_constancy(tr.t, ec_signals, vectors, span, thr)
    exc = directions(tr.t, tr.phi, eq_list, model.physical_dependencies(), span, thr)

    sl = slice(span.lo, span.hi)
    under = {e: len(exc['equations'][e]['parameters']) for e in exc['equations']
             if exc['equations'][e]['unexcited']}
    rms = {n: float(np.sqrt(np.mean(sig[n][sl] ** 2))) for n in inputs}
    adv = advise(model, under, rms, window)

    if st is None or not st.pairs:
        cross = {'verdict': None, 'slopes': None, 'intercepts': None,
                 'delta': delta if delta is not None else (st.delta if st else None),
                 'window': span.as_dict(), 'pairs': None,
                 'reason': 'model %r declares no structure pairs (structures.pairs in the '
                           'model file, docs/models.md): the secant test (18) needs them'
                           % model.name}
    else:
        d = float(delta if delta is not None else st.delta)
        given = [sig[p.channel_input] if p.channel_input else None for p, _, _ in pair_u]
        cross = secant_test(tr.t, [(p.name, p.u_text, p.y_text, u, y) for p, u, y in pair_u],
                            span, d, given)

    thetas = true_thetas(model, truth)
    power = mean_over(tr.t[sl], np.sum(tr.phi[sl] ** 2, axis=1))
    gains = effective_gains(ident.law, ident.gamma, power)
    th45 = {'implements': IMPLEMENTS_45, 'window': span.as_dict(), 'equations': {},
            'law': ident.law_name, 'note': None}
    if ident.law_name != 'gradient':
        th45['note'] = ('Theorems 4-5 are stated for the gradient law (21); the model uses %r, '
                        'so Gamma is read from its gamma only as a reference' % ident.law_name)
    for o, (name, params, idx) in enumerate(eq_list):
        known = None
        if thetas is not None and all(p in thetas for p in params):
            known = np.array([thetas[p] for p in params])
        layer = st.layers.get(name, 1) if st else 1
        th45['equations'][name] = theorem45(
            name, layer, tr.t[sl], vectors[name][sl], tr.errors[sl, o], tr.theta[sl][:, idx],
            float(ident.chi[o]), gains[idx], ec['generalised_inputs'][name]['alpha_min'] or 0,
            known, window)
        th45['equations'][name]['gains'] = dict(zip(params, [float(g) for g in gains[idx]]))
    th13 = {'implements': 'Theorems 1-3, conditions (9), (11), (12)', 'window': span.as_dict(),
            'equations': theorems13(model, model.signals, st.layers if st else {},
                                    ec['signals'], tr.t[sl], tr.errors[sl], tr.theta[sl],
                                    thetas, pindex)}
    adv['window'] = span.as_dict()

    result = {
        'model': model.name, 'system': model.system,
        'data': {'samples': int(t.shape[0]), 'analysed_samples': int(span.hi - span.lo),
                 't_start': float(tr.t[0]), 't_end': float(tr.t[-1]), 'stopped': tr.stopped},
        'window': span.as_dict(),
        'warnings': warnings,
        'truth': dict(thetas) if thetas else None,
        'excitation_constancy': ec, 'excitation': exc, 'advice': adv,
        'cross_connection': cross, 'theorems_4_5': th45, 'theorems_1_3': th13,
    }
    result['summary'] = summary(result)
    arrays = {'t': tr.t, 'theta': tr.theta, 'errors': tr.errors}
    for p, u, y in pair_u:
        arrays['pair:%s:u' % p.name] = u
        arrays['pair:%s:y' % p.name] = y
    return Analysis(_clean(result), tr, arrays)


def _until_divergence(tr: Trace, signals: Mapping[str, np.ndarray], warnings: list) -> Trace:
    """Cut the record where a signal or regressor exceeds :data:`DIVERGED` (unstable data)."""
    k = tr.t.shape[0]
    big = np.zeros(k, dtype=bool)
    with np.errstate(invalid='ignore'):
        for v in signals.values():
            big |= ~(np.abs(np.asarray(v, dtype=float)[:k]) <= DIVERGED)
        big |= ~np.all(np.abs(tr.phi.reshape(k, -1)) <= DIVERGED, axis=1)
    if not big.any():
        return tr
    j = int(np.argmax(big))
    warnings.append('the data diverge (a signal or regressor exceeds %.0e at t = %.6g s): the '
                    'system is unstable; analysed up to there' % (DIVERGED, tr.t[j]))
    return Trace(tr.t[:j], tr.phi[:j], tr.z[:j], tr.theta[:j], tr.errors[:j],
                 tr.stopped or 'diverged at t = %.6g s' % tr.t[j])


def analyze_stream(model: Model, stream, mapping: Optional[Mapping[str, str]] = None,
                   truth: Optional[Mapping[str, float]] = None, window: Optional[float] = None,
                   t0: Optional[float] = None, delta: Optional[float] = None,
                   progress=None, gap_factor: float = DEFAULT_GAP_FACTOR) -> Analysis:
    """
    Analyse a :class:`~tcs_identifier.data.SampleStream` (what ``tcs-analyze`` does).

    ``mapping`` maps model signals to the data's names (``--map``); ``truth`` defaults to
    the parameters recorded in the stream's metadata.
    """
    names = needed_signals(model)
    cols = stream.columns(names, mapping)
    if truth is None:
        truth = stream.meta.get('parameters') or None
    return analyze(model, stream.t, {n: cols[:, i] for i, n in enumerate(names)}, truth,
                   window, t0, delta, progress, stream.ns, gap_factor=gap_factor)


def summary(result: dict) -> Dict[str, dict]:
    """Per equation: EC verdict, unexcited directions, the theorem's condition, and verdict."""
    out = {}
    exc = result['excitation']['equations']
    for name, th in result['theorems_4_5']['equations'].items():
        ecv = result['excitation_constancy']['generalised_inputs'][name]
        un = exc[name]['unexcited']
        out[name] = {
            'ec_holds': ecv['holds'],
            'c1y_identifiable': bool(ecv['holds'] and not un),
            'unexcited': len(un),
            'unexcited_parameters': sorted({p for u in un for p in u['parameters']}),
            'physical_not_identifiable': exc[name]['physical_not_identifiable'],
            'theorem': th['theorem'], 'condition': th['condition'],
            'condition_holds': th['holds'], 'bound_held': th.get('bound_held'),
            'verdict': th.get('verdict'),
            'verdict_printed': (th['readings'].get('printed') or {}).get('verdict'),
            'condition_holds_printed': (th['readings'].get('printed') or {}).get('holds'),
        }
    out['input_s_synchronising'] = all(v['c1y_identifiable'] for v in out.values())
    out['cross_connection'] = {'verdict': result['cross_connection']['verdict'],
                               'reason': result['cross_connection'].get('reason')}
    return out


def _clean(x):
    """Replace non-finite floats by None (JSON has no NaN)."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, np.floating):
        return _clean(float(x))
    if isinstance(x, np.bool_):
        return bool(x)
    if isinstance(x, np.integer):
        return int(x)
    return x
