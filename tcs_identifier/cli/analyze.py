# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
tcs-analyze: the paper's analysis of recorded data (CSV or rosbag2), offline.

Reads the data exactly as ``tcs-identify`` does, runs the same identifier, and reports
the excitation-constancy condition (8), the excited and unexcited directions of each
equation, excitation advice, the secant test (18) of the cross-connection type and
Theorems 1-5 (:mod:`tcs_identifier.core.analysis`; ``docs/analysis.md``).  Tables by
default, one JSON object with ``--json``.  Before anything is traced it makes the
preflight checks of ``tcs-identify`` (:mod:`.preflight`, the same code): ``--time-unit``,
a sample period the model cannot resolve (stamps in ms or ns), gains and windows that
can only diverge, ``--gap-factor``.  A record with gaps (a pause, a clock jump) is
analysed on its longest continuous part, with a warning.  Bad input: one error line,
exit status 2.
"""

import argparse
import json
import sys

from .common import add_data_arguments, CliError, key_values, Progress, run_main
from .identify import _read, derive_model
from .preflight import (add_options, check_bag_options, check_gap_factor, check_map,
                        check_stream, merge_truth)
from ..core.analysis import AnalysisError, analyze_stream
from ..core.expressions import ExpressionError
from ..core.guarded import Guard
from ..core.identifier import Identifier
from ..core.models import load_model, ModelError
from ..core.structures import delta_problem
from ..data import DataError

PROG = 'tcs-analyze'


def build_parser() -> argparse.ArgumentParser:
    """Return the argparse parser of tcs-analyze."""
    p = argparse.ArgumentParser(
        prog=PROG, description="The paper's analysis of recorded samples: excitation "
        'constancy (8), excited directions, excitation advice, the secant test (18) of the '
        'cross-connections, Theorems 1-5.')
    add_data_arguments(p, 'for V_e, V_Delta and the true thetas')
    p.add_argument('--window', type=float, metavar='S', help='window T of (8) and of the '
                   "sliding Gram matrices [s] (default: the model's excitation.window)")
    p.add_argument('--t0', type=float, metavar='S', help='start of the analysed (steady-state) '
                   'span [s] (default: one window after the first sample)')
    p.add_argument('--delta', type=float, metavar='D', help='slope threshold of the secant '
                   "test (default: the model's structures.delta, 0.2)")
    p.add_argument('--quiet', '-q', action='store_true', help='no progress messages')
    add_options(p)
    return p


def _fmt(x, spec='%.4g') -> str:
    return 'n/a' if x is None else (spec % x)


def format_report(r: dict) -> str:
    """Human-readable tables of an analysis result."""
    w = r['window']
    lines = ['model %s, system %s; analysed t = %.6g .. %.6g s (%d samples), window T = %g s'
             % (r['model'], r['system'], w['t0'], w['t1'], r['data']['analysed_samples'],
                w['T'])]
    ec = r['excitation_constancy']
    lines += ['', 'Excitation constancy (8): (1/T) int s^2 over windows of T = %g s' % w['T'],
              '  %-22s %-34s %11s %11s  %s' % ('signal', 'role', 'alpha_min', 'alpha_max',
                                               'holds')]
    rows = [(name, e['role'], e) for name, e in ec['signals'].items()]
    rows += [('P of (%s)' % name, 'generalised input', e)
             for name, e in ec['generalised_inputs'].items()]
    for name, role, e in rows:
        lines.append('  %-22s %-34s %11s %11s  %s' % (
            name, role[:34], _fmt(e['alpha_min']), _fmt(e['alpha_max']),
            'yes' if e['holds'] else 'NO'))
    lines += ['', 'Excited directions (Gram matrix of P over the span):']
    for name, g in r['excitation']['equations'].items():
        lines.append('  (%s) rank %d of %d, condition %s, relative eigenvalues %s'
                     % (name, g['rank'], len(g['parameters']), _fmt(g['condition_number']),
                        ' '.join(_fmt(x, '%.2g') for x in g['relative_eigenvalues'])))
        for u in g['unexcited']:
            lines.append('    - ' + u['text'])
            if u['physical']:
                lines.append('      physical parameters affected: ' + ', '.join(u['physical']))
    adv = r['advice']
    lines += ['', 'Advice: ' + (adv.get('text') or adv['reason'])]
    cc = r['cross_connection']
    lines += ['', 'Secant test (18), delta = %s:' % _fmt(cc['delta'])]
    for p in cc['pairs'] or []:
        lines.append('  %-12s %s against %s: slope %s, intercept %s'
                     % (p['name'], p['y'], p['u'], _fmt(p['slope']), _fmt(p['intercept'])))
    lines.append('  verdict: %s' % (cc['verdict'] or 'none (%s)' % cc['reason']))
    if cc['verdict']:
        lines[-1] += ' (|slope difference| %.4g)' % cc['slope_difference']
    for c in cc.get('caveats') or []:
        lines.append('  caveat: ' + c)
    lines += ['', 'Theorems 4-5 (verdicts: held, violated, vacuous = not guaranteed; '
              'docs/analysis.md):']
    for name, th in r['theorems_4_5']['equations'].items():
        lines.append('  (%s) Theorem %d: lambda_min(Gamma) %s, pi_P %s, theta_P %s, upsilon %s'
                     % (name, th['theorem'], _fmt(th['lambda_min_gamma']), _fmt(th['pi_P']),
                        _fmt(th['theta_P']), _fmt(th['upsilon'])))
        for key, rd in th['readings'].items():
            lines.append('    %-8s %s: %s: %s vs %s: %s; A_S %s; bound %s'
                         % (key, rd['reading'].split(' (')[0], th['condition'],
                            _fmt(rd['lhs']), _fmt(rd['rhs']),
                            'holds' if rd['holds'] else 'fails',
                            'Hurwitz' if rd['comparison_hurwitz'] else 'not Hurwitz',
                            _bound_text(rd)))
        lines.append('    verdict (linear reading): %s' % (th['verdict'] or 'not checked'))
        lines.append('    ' + th['meaning'])
    lines += ['', 'Theorems 1-3:']
    for name, th in r['theorems_1_3']['equations'].items():
        if th['evaluated']:
            lines.append('  (%s) %s: held over %.0f %% of the span'
                         % (name, th['implements'], 100 * th['fraction_of_span_held']))
        else:
            lines.append('  (%s) not evaluated: missing %s' % (name, th['missing']))
    return '\n'.join(lines)


def _bound_text(rd: dict) -> str:
    """Return a reading's verdict with the bound check behind it."""
    verdict = {'vacuous': 'not guaranteed (vacuous)'}.get(
        rd.get('verdict'), rd.get('verdict') or 'not checked (truth unknown)')
    if rd.get('bound_held') is None:
        return verdict
    if rd['bound_held']:
        return verdict + ', V below the bound over the span'
    return verdict + ', V above the bound on %.2g %% of the span (t = %.6g .. %.6g s)' % (
        100 * rd['bound_violated_fraction'], rd['bound_first_violation_t'],
        rd['bound_last_violation_t'])


def run(args) -> int:
    """Analyse the data of ``args`` and print the result; return the exit status."""
    check_bag_options(args, several=False)
    problem = delta_problem(args.delta) if args.delta is not None else None
    if problem:
        raise CliError('--delta %s' % problem)
    stream, stopped, took = _read(args)
    name = args.model or stream.meta.get('system')
    if not name:
        raise CliError('no --model given and the data records no system')
    model = load_model(str(name))
    check_map(args.map, model)
    truth = merge_truth(args.truth, stream.meta.get('parameters'), str(args.data),
                        tuple(model.physical), model.name)
    if not args.quiet and took > 1.0:
        print('%s: read %d samples from %s in %.1f s' % (PROG, len(stream), args.data, took),
              file=sys.stderr, flush=True)
    mapping = key_values(args.map, '--map', numeric=False)
    check_gap_factor(args.gap_factor)
    model = derive_model(model, stream, stream.columns(model.signals, mapping))[0]
    # The analysis reads a diverging record up to where it diverges: no range on values.
    check_stream(args, stream, Guard(Identifier(model)), limit=None)
    progress = Progress(PROG, 'traced', enabled=not args.quiet)
    try:
        a = analyze_stream(model, stream, mapping, truth, args.window, args.t0, args.delta,
                           progress, args.gap_factor)
    except (AnalysisError, DataError, ModelError):
        raise
    except Exception as exc:   # never a traceback: name what failed on one line
        raise CliError('internal error while analysing: %s: %s' % (type(exc).__name__, exc))
    for w in a.result['warnings']:
        print('%s: warning: %s' % (PROG, w), file=sys.stderr)
    res = a.result
    if stopped:
        res['data']['stopped'] = stopped
    print(json.dumps(res, indent=2) if args.json else format_report(res))
    if stopped:
        raise CliError('%s; the analysis covers the samples before' % stopped)
    return 0


def main(argv=None) -> int:
    """Entry point of ``tcs-analyze``."""
    return run_main(PROG, run, build_parser().parse_args(argv),
                    (DataError, ModelError, ExpressionError, AnalysisError))


if __name__ == '__main__':
    sys.exit(main())
