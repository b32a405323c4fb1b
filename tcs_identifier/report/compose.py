# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Which figures a run gets, drawn from its :class:`~.collect.RunData` and written to files.

Per model equation the adaptation of its physical parameters (the paper's Figs 2, 3, 6,
9-11), the prediction errors (Fig. 4), the adjustment loops (Fig. 12), the excitation of
the regressors over time; for the paper's two systems also the phase portraits (Fig. 7)
and the density diagram (Fig. 8) of the output against the two signals that drive it;
the structures with their secants (Figs 1, 5) and the Lyapunov functions against the
Theorem 4/5 bound where the analysis (``tcs-analyze``, issue 11) computed them.  A figure
a run cannot have is listed with the reason instead.
"""

from __future__ import annotations

from dataclasses import dataclass
import os
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import figures as F
from .collect import RunData
from ..core.analysis.report import true_thetas

#: Paper figures per model equation (section 3).
PAPER_FIGURES = {'36.1': 'Figs 2 and 6', '36.2': 'Figs 3 and 5', '39': 'Fig. 9',
                 '40': 'Fig. 10', '41': 'Fig. 11'}
#: Fig. 8 for the corrector: r(x1, x2) against mu2, which the paper does not give (the
#: package chose 2.7, CORRECTOR_DEFAULTS, for r = 0.94 as printed).  Paper input, 1000 s,
#: 100 Hz, after the first 50 s (bench/bench_density_mu2.py; test_report.py recomputes it).
MU2_SENSITIVITY = ((0.0, 0.997), (1.5, 0.977), (2.7, 0.940), (4.0, 0.884), (8.0, 0.654))

#: Paper figures that plot model parameters (ahat_py of (36.2), the thetas of (41)).
MODEL_FIGURES = {'36.1': 'Fig. 2', '36.2': 'Fig. 3', '41': 'Fig. 11'}

Signals = Dict[str, np.ndarray]


@dataclass
class View:
    """What the paper's Figs 7, 8 plot for a system: an output and the two signals driving it."""

    output: Tuple[str, str, Callable[[Signals], np.ndarray]]    # symbol, label, signal
    drivers: Sequence[Tuple[str, str, Callable[[Signals], np.ndarray]]]
    units: Dict[str, str]


#: Per system (a model's ``system``): the output of the plant's last element against the
#: two signals entering its equation: (38) x6 against x1 and x2 (u = |x1| sign(x2));
#: (32) y against x and eps1 = g1 - y1 (the cross-connection).  Units of the physical
#: parameters follow from the equations with t in seconds.
VIEWS: Dict[str, View] = {
    'corrector': View(
        ('x6', 'x6 (object output)', lambda s: s['x6']),
        [('x2', 'x2 (phase channel output)', lambda s: s['x2']),
         ('x1', 'x1 (amplitude channel output)', lambda s: s['x1'])],
        {'alpha1': '1/s', 'beta1': '1/s', 'alpha2': '1/s', 'mu2': '-', 'beta2': '1/s',
         'alpha01': '1/s', 'alpha02': '1/s^2', 'beta0': '1/s^2'}),
    'tracking': View(
        ('y', 'y (servo output, channel 1)', lambda s: s['y']),
        [('x', 'x (amplifier output, channel 1)', lambda s: s['x']),
         ('eps1', 'eps1 = g1 - y1 (mismatch, channel 2)', lambda s: s['g1'] - s['y1'])],
        {'a_x': '1/s', 'b_x': '1/s', 'a_y': '1/s', 'b_y': '1/s^2', 'k': 's'}),
}


@dataclass
class Entry:
    """One figure of the report: its file, or why the run has none."""

    key: str
    title: str
    caption: str
    file: Optional[str] = None
    width: int = 0
    height: int = 0
    reason: Optional[str] = None     # set when the figure is not available


def clock(data: RunData) -> Tuple[float, str]:
    """
    Return (offset, x-axis label) of the time axis.

    ``history.t`` counts seconds from the session's time origin (the whole second at or
    before the first stamp); where that origin is not 0 (wall-clock stamps) the label
    says so.
    """
    if not data.origin:
        return 0.0, 't [s]'
    return 0.0, 't [s] from stamp %.10g s (the whole second before the first sample)' % (
        data.origin)


def _equation_of(data: RunData) -> Dict[str, str]:
    """Map each physical parameter to the first model equation one of its parameters is in."""
    model = data.ident.model
    where = {}
    for q, deps in model.physical_dependencies().items():
        for e in model.equations:
            if set(deps) & set(e.params):
                where[q] = e.name
                break
        else:
            where[q] = model.equations[0].name
    return where


def _steady(data: RunData) -> np.ndarray:
    """Return a mask of the samples after the first excitation window (transient excluded)."""
    t = data.history.t
    window = data.ident.model.excitation['window']
    start = t[0] + min(window, 0.5 * (t[-1] - t[0]))
    return t >= start


def _adaptation(data: RunData, eq: str, names: List[str]) -> Callable:
    """Draw the physical parameters of equation ``eq`` over time (Figs 2, 6, 9, 10)."""
    ident, hist = data.ident, data.history
    idx = [ident.physical_names.index(q) for q in names]
    phys = ident.physical(hist.theta)[:, idx]
    truth = [(data.truth or {}).get(q) for q in names]
    view = VIEWS.get(ident.model.system)
    units = [view.units.get(q) if view else None for q in names]
    deps = ident.model.physical_dependencies()
    exc = data.excitation
    levels = None
    if exc is not None:
        pindex = {p: i for i, p in enumerate(ident.parameter_names)}
        # a physical parameter takes the lowest level of the model parameters it uses
        levels = np.column_stack([exc.levels[:, [pindex[p] for p in deps[q]]].min(axis=1)
                                  for q in names])
    std = exc.std[:, idx] if exc is not None and exc.std is not None else None
    return _adaptation_drawer(data, eq, names, phys, truth, units, levels, std,
                              'Adjusting the parameters of model (%s)' % eq)


def _model_adaptation(data: RunData, eq: str, params: List[str]) -> Callable:
    """Draw the model parameters of equation ``eq`` over time (Figs 3, 11: ahat_py, ...)."""
    ident, hist = data.ident, data.history
    idx = [ident.parameter_names.index(p) for p in params]
    thetas = true_thetas(ident.model, data.truth) or {}
    truth = [thetas.get(p) for p in params]
    exc = data.excitation
    levels = exc.levels[:, idx] if exc is not None else None
    return _adaptation_drawer(data, eq, params, hist.theta[:, idx], truth, None, levels, None,
                              'Model parameters of (%s) over time' % eq)


def _adaptation_drawer(data: RunData, eq: str, names: List[str], values: np.ndarray,
                       truth, units, levels, std, title: str) -> Callable:
    hist, res, exc = data.history, data.summary, data.excitation
    settled = res.get('settled') or {}
    unsettled = [settled.get(q) is False for q in names]
    window = data.ident.model.excitation['window']
    off, xlabel = clock(data)

    def draw():
        return F.parameter_adaptation(
            hist.t - off, values, names, truth=truth, units=units, std=std,
            std_t=exc.t - off if std is not None else None,
            checks=exc.t - off if exc else None, levels=levels, unsettled=unsettled,
            settle_window=window, warmup=window if exc is not None else None,
            unjudged=exc is None, xlabel=xlabel, title=title)
    return draw


SHADING = ('Grey: the first excitation window (%g s), not judged yet; red: the windowed Gram '
           'test found a model parameter the value depends on not excited (Theorem 4: biased '
           'estimate); pale red: weakly excited (below the threshold over one window, but the '
           'data since the filters started hold what the threshold asks of one window: '
           'converging slowly, not identifiable yet); no shading: excited (docs/models.md, '
           '"The excitation scale"); orange hatching: the estimate moved more than 1 %% over '
           'the last window (not settled).')


def plan(data: RunData) -> List[Tuple[Entry, Optional[Callable]]]:
    """Return the report's figures in order, each with the function that draws it."""
    ident, hist, exc = data.ident, data.history, data.excitation
    model = ident.model
    out: List[Tuple[Entry, Optional[Callable]]] = []
    where = _equation_of(data)
    history_note = ('' if exc is not None else ' This report was made from a recorded '
                    'result history, which holds no regressors: identifiability was not '
                    'judged (hatched grey); run tcs-report on the samples to judge it.')
    raw = model.raw.get('equations') or []
    for o, e in enumerate(model.equations):
        names = [q for q in ident.physical_names if where[q] == e.name]
        paper = PAPER_FIGURES.get(e.name)
        text = ' '.join(str(raw[o].get('description') or '').split()) if o < len(raw) else ''
        shading = SHADING % model.excitation['window']
        entry = Entry(
            'adaptation_%s' % _slug(e.name), 'Parameters of model (%s)' % e.name,
            'Physical parameters computed from the estimates of model (%s)%s, over time, as '
            'the %s law adapts them%s. Dashed: the true value where known. %s%s'
            % (e.name, ' [' + text + ']' if text else '', model.law['type'],
               " (the paper's %s)" % paper if paper else '', shading, history_note), )
        out.append((entry, _adaptation(data, e.name, names) if names else None))
        if not names:
            entry.reason = 'model (%s) defines no physical parameter' % e.name
        mpaper = MODEL_FIGURES.get(e.name)
        out.append((Entry(
            'model_%s' % _slug(e.name), 'Model parameters of (%s)' % e.name,
            'The model parameters of (%s) (%s), the estimates the %s law adapts, over time%s. '
            'Dashed: their true values where the truth is known (the structures.true_values '
            'of the model file). %s%s'
            % (e.name, ', '.join(e.params), model.law['type'],
               " (the paper's %s)" % mpaper if mpaper else '', shading, history_note)),
            _model_adaptation(data, e.name, list(e.params))))
    tail = 0.1 * (hist.t[-1] - hist.t[0])
    out.append((Entry('errors', 'Prediction errors',
                      'Prediction error e = zhat - z of each model equation (%s) over time '
                      "(the paper's Fig. 4); right: |e| on a log scale. Green: the last "
                      "10 %% of the run, over which the table's RMS is taken.%s"
                      % (', '.join('(%s)' % n for n in ident.output_names),
                         ' A small prediction error does not show that the estimates are '
                         'right: here some parameters were not identifiable (Theorem 4), and '
                         'the law fits the data with wrong values of them.'
                         if False in data.summary['identifiable'].values() else '')),
                lambda: F.prediction_errors(hist.t - clock(data)[0], hist.errors,
                                            list(ident.output_names), tail=tail,
                                            xlabel=clock(data)[1], title='Prediction errors')))
    out.append(_excitation(data))
    out.append(_loops(data))
    out.extend(_signal_figures(data))
    out.extend(_analysis_figures(data))
    return out


def _slug(name: str) -> str:
    return ''.join(c if c.isalnum() else '_' for c in name)


def _excitation(data: RunData):
    exc = data.excitation
    entry = Entry('excitation', 'Excitation of the regressors',
                  'Eigenvalues of the regressor Gram matrix (1/T) int phi phi^T dt over the '
                  'sliding window of the last T s (scaled to unit diagonal, divided by the '
                  'largest), as the identifier judges it: a direction whose eigenvalue is below '
                  'the threshold is not excited, and the parameters along it are not '
                  'identifiable (the excitation-constancy condition (8) on the generalised '
                  'input P of (13)-(17)). Dotted: the weakly-excited line, threshold x window '
                  '/ data seen since the filters started (docs/models.md, "The excitation '
                  'scale"). Lower panel: when each model parameter was not excited (red) or '
                  'weakly excited (pale red).')
    if exc is None:
        entry.reason = ('a recorded result history holds no regressors: run tcs-report on '
                        'the samples')
        return entry, None
    names = list(data.ident.parameter_names)
    off, xlabel = clock(data)
    return entry, (lambda: F.excitation(exc.t - off, exc.relative, exc.threshold,
                                        window=exc.window, unidentifiable=exc.unidentifiable,
                                        levels=exc.levels, weak_threshold=exc.weak_threshold,
                                        names=names, xlabel=xlabel,
                                        title='Excitation of the regressors'))


def _loops(data: RunData):
    ident, hist = data.ident, data.history
    pairs = []
    for o, e in enumerate(ident.model.equations):
        for p in e.params:
            pairs.append((o, ident.parameter_names.index(p), p, e.name))
    entry = Entry('loops', 'Adjustment loops',
                  "Dynamics of the adjustment loop e' = -chi e + (thetahat - theta)^T phi, "
                  "thetahat' = -Gamma e phi (eqs 20, 21): each model parameter estimate "
                  'against the prediction error of its equation, coloured by time; the star '
                  "is the end of the run (the paper's Fig. 12 shows this for model (41)). "
                  'Panels tinted red: the parameter was not identifiable from these data (its '
                  'end value is not a result).')

    ok = data.summary['identifiable']
    words = {False: 'NOT IDENTIFIABLE', None: 'not judged'}
    flags = [words.get(ok.get(p)) for _, _, p, _ in pairs]

    def draw():
        return F.adjustment_loop(hist.t - clock(data)[0],
                                 hist.errors[:, [o for o, _, _, _ in pairs]],
                                 hist.theta[:, [i for _, i, _, _ in pairs]],
                                 [p for _, _, p, _ in pairs],
                                 error_labels=['e (%s)' % n for _, _, _, n in pairs],
                                 flags=flags, title='Adjustment loops')
    return entry, draw


def _signal_figures(data: RunData):
    view = VIEWS.get(data.ident.model.system)
    phase = Entry('phase', 'Phase portraits',
                  'Phase portraits of the plant output against the two signals that drive it '
                  '(start-up transient, the first excitation window, excluded). For the '
                  "corrector (38): x6(x2) and x6(x1), the paper's Fig. 7; for the tracking "
                  'system (32): y(x) and y(eps1), eps1 = g1 - y1 entering through the '
                  'cross-connection.')
    dens = Entry('density', 'Density diagram',
                 "Joint influence of the two driving signals on the output (the paper's Fig. "
                 '8, x1 and x2 on x6 for the corrector): left, how often each pair of values '
                 'occurs, with their correlation coefficient; right, the mean output in each '
                 'cell (start-up transient excluded).')
    if data.ident.model.system == 'corrector':
        dens.caption += ' ' + mu2_note(data.truth)
    reason = None
    if view is None:
        reason = ('no phase-portrait view for system %r (known: %s)'
                  % (data.ident.model.system, ', '.join(sorted(VIEWS))))
    elif data.signals is None:
        reason = 'the %s holds no measured signals' % data.kind
    if reason is None:
        try:
            out_sym, out_label, out_fn = view.output
            keep = _steady(data)
            y = out_fn(data.signals)[keep]
            xs = [fn(data.signals)[keep] for _, _, fn in view.drivers]
        except KeyError as exc:
            reason = 'the data has no signal %s' % exc
    if reason is not None:
        phase.reason = dens.reason = reason
        return [(phase, None), (dens, None)]
    labels = [lab for _, lab, _ in view.drivers]
    syms = [sym for sym, _, _ in view.drivers]
    return [(phase, lambda: F.phase_portraits(xs, y, labels, out_label,
                                              symbols=[out_sym] + syms,
                                              title='Phase portraits')),
            (dens, lambda: F.density(xs[1], xs[0], y, [labels[1], labels[0], out_label],
                                     symbols=[syms[1], syms[0], out_sym],
                                     title='Density diagram'))]


def mu2_note(truth: Optional[dict]) -> str:
    """Fig. 8's caption for the corrector: the mu2 choice and how r depends on it."""
    mu2 = (truth or {}).get('mu2')
    return ('The paper gives no mu2 for (38): the package chose mu2 = 2.7 (its default), '
            "which reproduces the paper's r = 0.94, so that r is a fit, not a confirmation. "
            "r depends on mu2: %s for mu2 = %s (the paper's input, 1000 s, "
            'bench/bench_density_mu2.py).%s'
            % (' / '.join('%.3f' % r for _, r in MU2_SENSITIVITY),
               ' / '.join('%g' % m for m, _ in MU2_SENSITIVITY),
               '' if mu2 is None else ' This run: mu2 = %g.' % mu2))


def _analysis_figures(data: RunData):
    secant = Entry('secants', 'Structures and secants',
                   'Structures S_(u,y) of both channels (the channel output against the input '
                   'it receives through the cross-connection) over the analysed window, with '
                   'their least-squares secants (18), and the verdict of the test of section '
                   "1.2, |a_xi1,1 - a_xi1,2| > delta: antisymmetric (the paper's Figs 1 and "
                   '5; tcs-analyze, docs/analysis.md).')
    a = data.analysis
    if a is None:
        secant.reason = data.analysis_reason or 'not available'
        lyap = Entry('lyapunov', 'Lyapunov functions', '', reason=secant.reason)
        return [(secant, None), (lyap, None)]
    out = [(secant, _secant_drawer(a, secant))]
    off, xlabel = clock(data)
    for name, th in a.result['theorems_4_5']['equations'].items():
        entry = Entry(
            'lyapunov_%s' % _slug(name), 'Lyapunov functions of model (%s)' % name,
            'V_e = 0.5 e^2 and V_Delta = 0.5 DeltaA^T Gamma^-1 DeltaA of model (%s) against '
            'the solution of the comparison system of Theorem %s (%s), with eta = pi_P '
            'lambda_min(Gamma) as the derivation of dV_Delta/dt gives it (docs/analysis.md): '
            '%s. %s'
            % (name, th.get('theorem'), '24' if th.get('theorem') == 4 else '27',
               theorem_text(th), th.get('meaning', '')))
        series = th.get('series')
        if not series:
            entry.reason = ('needs the true parameters (data recording them, or --truth) for '
                            'V_Delta; condition %s %s' % (th.get('condition'),
                                                          'holds' if th.get('holds') else
                                                          'fails: the bound is not guaranteed'))
            out.append((entry, None))
            continue
        out.append((entry, _lyapunov_drawer(name, th, series, off, xlabel)))
    return out


#: What each verdict of a reading of Theorem 4/5 reads as on the page and in the titles.
VERDICT_WORDS = {'held': 'bound held', 'violated': 'bound violated',
                 'vacuous': 'bound not guaranteed (condition fails)', None: 'bound not checked'}


def theorem_text(th: dict) -> str:
    """Return the verdict of the consistent reading and, for Theorem 4, the printed one."""
    text = 'condition %s %s: %s' % (th.get('condition'), 'holds' if th.get('holds') else
                                    'fails', VERDICT_WORDS.get(th.get('verdict'), '?'))
    printed = (th.get('readings') or {}).get('printed')
    if printed:
        text += ('; as printed (eta = pi_P lambda_min(Gamma)^2): condition %s, %s'
                 % ('holds' if printed.get('holds') else 'fails',
                    VERDICT_WORDS.get(printed.get('verdict'), '?')))
    return text


def _nums(values) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in values], dtype=float)


def _secant_drawer(a, entry: Entry):
    cc = a.result['cross_connection']
    if not cc.get('pairs') or cc.get('slopes') is None or None in cc['slopes']:
        entry.reason = 'tcs-analyze: %s' % (cc.get('reason') or 'no secant test')
        return None
    t = a.arrays['t']
    w = cc['window']
    keep = (t >= w['t0']) & (t <= w['t1'])
    pairs = [{'u': a.arrays['pair:%s:u' % p['name']][keep],
              'y': a.arrays['pair:%s:y' % p['name']][keep],
              'u_label': p['u'], 'y_label': p['y'], 'intercept': p['intercept'],
              'slope': p['slope']} for p in cc['pairs']]
    if cc.get('caveats'):
        entry.caption += ' Caveats: ' + '; '.join(cc['caveats']) + '.'
    return lambda: F.secants(pairs, verdict=cc['verdict'], delta=cc['delta'],
                             title='Structures and secants (18), %g-%g s' % (w['t0'], w['t1']))


def _lyapunov_drawer(name: str, th: dict, series: dict, off: float, xlabel: str):
    t = _nums(series['t']) - off
    actual = {'V_e': _nums(series['V_e']), 'V_Delta': _nums(series['V_Delta'])}
    bound = {'V_e': _nums(series['bound_V_e']), 'V_Delta': _nums(series['bound_V_Delta'])}
    printed = ((th.get('readings') or {}).get('printed') or {}).get('series')
    other = None if not printed else {'V_e': _nums(printed['bound_V_e']),
                                      'V_Delta': _nums(printed['bound_V_Delta'])}
    label = 'bound as printed (eta = pi_P lambda_min^2): %s' % VERDICT_WORDS.get(
        ((th.get('readings') or {}).get('printed') or {}).get('verdict'), '?')
    return lambda: F.lyapunov(t, actual, bound, other=other, other_label=label,
                              bound_label='bound, eta = pi_P lambda_min(Gamma) (the verdict)',
                              xlabel=xlabel,
                              title='Model (%s): Theorem %s %s' % (
                                  name, th.get('theorem'),
                                  VERDICT_WORDS.get(th.get('verdict'), '?')))


def write_figures(data: RunData, out: str, fmt: str = 'png',
                  on_figure: Optional[Callable[[Entry], None]] = None) -> List[Entry]:
    """
    Draw every available figure of ``data`` into ``out``; return the entries.

    ``on_figure(entry)`` is called after each (the benchmark times them).
    """
    entries = []
    for entry, draw in plan(data):
        if draw is not None and entry.reason is None:
            name = '%s.%s' % (entry.key, fmt)
            try:
                fig = draw()
                entry.width, entry.height = F.save(fig, os.path.join(out, name), fmt)
                entry.file = name
            except OSError:
                raise
            except Exception as exc:  # noqa: B902 - one odd figure must not cost the report
                entry.reason = 'could not be drawn from these data (%s: %s)' % (
                    type(exc).__name__, ' '.join(str(exc).split()))
        entries.append(entry)
        if on_figure is not None:
            on_figure(entry)
    return entries
