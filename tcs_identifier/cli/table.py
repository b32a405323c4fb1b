# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Human-readable tables of identification results (from :func:`core.summary.summarize`)."""

from typing import List, Optional

WEAK = 'weakly excited'

NOT_FINAL = (
    ('moving', 'STILL MOVING: %s changed by more than 1 %% over the last %g s (or strayed '
     'by more than 2 %% within them) although excited: the excitation is weak in their '
     'direction, or noise makes them wander, so these estimates are not final; run longer, '
     'use a richer input or a law with a standard deviation (--law rls).'),
    ('uncertain', 'UNCERTAIN: %s have a standard deviation above 0.5 %% (window %g s): the '
     'data leave them loose by more than +-1 %% at two standard deviations; not final.'),
    ('noise_bias', 'NOISE-BIASED: %s move by more than 0.5 %% when noise of the level '
     'measured in the data is added (the check of docs/laws.md; window %g s): measurement '
     'noise biases them, so they are not final; reduce the noise or filter the signals.'),
    ('sampling', 'SAMPLING-BIASED: %s carry a sampling error above 0.5 %% (estimated from '
     'every second and fourth sample, docs/laws.md; window %g s): the sampling rate or the '
     'interpolation of steps biases them, so they are not final; sample faster, or mark '
     'stepped inputs interpolation: hold/auto in the model file.'),
    ('steps', 'STEP-TIMING: %s move by more than 0.5 %% when every step of a held signal '
     'is put at the other end of its sample interval (docs/laws.md; window %g s): the '
     'samples cannot show when the steps happened, so these estimates are not final; sample '
     'faster, or declare interpolation: hold for an input whose steps fall on the samples.'),
    ('misfit', 'NOT FITTING: the prediction error of the equations of %s is a smooth misfit '
     'above 5 %% of their outputs (over the last %g s): these estimates do not describe the '
     'data, however still they stand; the law has not converged (a gain too small?) or the '
     'model does not fit the plant.'),
    ('residual', 'STRUCTURED RESIDUAL: the prediction error of the equations of %s follows '
     'one of their regressors at some lag (residual_test, over the last %g s): the model '
     'does not describe the data (a late signal? a missing term?); not final.'),
    ('late', 'LATE SIGNAL: a signal of the equations of %s is late (signal_delays, window '
     '%g s) and not compensated (delay: 0): the latency biases them; let --delay auto '
     'compensate it.'),
    ('noise', 'NOISE-DOMINATED: the prediction error of the equations of %s is mostly '
     'measurement noise (over the last %g s), so the data cannot confirm these estimates '
     'and this law gives no standard deviation; treat them as not final, or use --law rls.'),
)


def _fmt(x, spec='%.6g') -> str:
    return '-' if x is None else spec % x


def _pm(value, std, ok) -> str:
    """Return 'value +- std' (or the value alone without a std; 'n/a' if not trusted)."""
    if not ok:
        return 'n/a'
    if std is None or value is None:
        return _fmt(value, '%.6g')
    return '%.6g \u00b1 %.2g' % (value, std)


def _flag(ok, level) -> str:
    """Return the ``identifiable`` column: ``yes``, ``NO (weak)`` (weakly excited) or ``NO``."""
    return 'yes' if ok else ('NO (weak)' if level == WEAK else 'NO')


def _verdict(name: str, trusted: dict, reasons: dict) -> str:
    """Return the ``trusted`` column: ``yes`` or ``n/a (reason)``."""
    return 'yes' if trusted.get(name) else 'n/a (%s)' % reasons.get(name, 'not trusted')


def delays_line(delays: dict) -> str:
    """Return the header line of ``signal_delays``: found and compensated, in ms."""
    parts = []
    for s, d in delays.items():
        if not d or d.get('estimate') is None:
            continue
        text = '%s %.3g ms' % (s, 1e3 * d['estimate'])
        if d['applied']:
            text += ' (compensated %.3g ms)' % (1e3 * d['applied'])
        if d['late']:
            text += ' (LATE, not compensated)'
        parts.append(text)
    return 'signal delays: ' + (', '.join(parts) if parts else 'not judged')


def format_result(res: dict) -> str:
    """
    Format a result object as the tables ``tcs-identify`` and ``tcs-demo`` print.

    Only trusted estimates (the rule of :mod:`tcs_identifier.core.trust`) are shown as
    numbers; the others read ``n/a`` and the column ``trusted`` says ``n/a (reason)``:
    for example the law's value of a parameter the data did not excite is the initial
    guess plus a projection (Theorem 4), not a result.
    """
    lines: List[str] = []
    lines.append('%s model on %s data: %d samples, t_end = %s s, law %s%s'
                 % (res['model'], res['system'], res['samples'], _fmt(res['t_end'], '%.6g'),
                    res.get('law', '-'),
                    ' (noise-bias compensation: %s)' % res['bias_compensation']
                    if res.get('bias_compensation') else ''))
    delays = res.get('signal_delays')
    if delays:
        lines.append(delays_line(delays))
    ident = res['identifiable']
    settled = res.get('settled') or {}
    lines.append('')
    lines.append('Model parameters')
    est_std = res.get('estimates_std') or {}
    par_std = res.get('parameters_std') or {}
    trusted = res.get('trusted') or {}
    because = res.get('reasons') or {}
    level = res.get('excitation_level') or {}
    lines.append('  %-16s %22s  %-12s  %s' % ('name', 'estimate', 'identifiable', 'trusted'))
    for k, v in res['estimates'].items():
        ok = ident.get(k, False)
        lines.append('  %-16s %22s  %-12s  %s' % (
            k, _pm(v, est_std.get(k), trusted.get(k)), _flag(ok, level.get(k)),
            _verdict(k, trusted, because)))
    truth = res.get('true_parameters') or {}
    rel = res.get('relative_errors') or {}
    pid = res['parameters_identifiable']
    lines.append('')
    lines.append('Physical parameters')
    if truth:
        lines.append('  %-10s %12s %22s %12s  %-12s  %s' % ('name', 'true', 'estimate', 'error',
                                                            'identifiable', 'trusted'))
    else:
        lines.append('  %-10s %22s  %-12s  %s' % ('name', 'estimate', 'identifiable',
                                                  'trusted'))
    for k, v in res['parameters'].items():
        ok = pid.get(k, False)
        est = _pm(v, par_std.get(k), trusted.get(k))
        flag = _flag(ok, level.get(k))
        why = _verdict(k, trusted, because)
        if truth:
            err = ('%+.3f %%' % (100 * rel[k]) if trusted.get(k) and rel.get(k) is not None
                   else '-')
            lines.append('  %-10s %12s %22s %12s  %-12s  %s' % (
                k, _fmt(truth.get(k)), est, err, flag, why))
        else:
            lines.append('  %-10s %22s  %-12s  %s' % (k, est, flag, why))
    lines.append('')
    lines.append('Prediction error RMS (last 10 %% of the run): %s' % ', '.join(
        '%s: %s' % (k, _fmt(v, '%.3g')) for k, v in res['prediction_error_rms'].items()))
    exc = res['excitation']
    lines.append('Excitation (windowed Gram, %g s): min eigenvalue %s, min relative %s '
                 '(threshold %g)' % (exc['window'], _fmt(exc['min_eigenvalue'], '%.3g'),
                                     _fmt(exc['min_relative_eigenvalue'], '%.3g'),
                                     exc['threshold']))
    reasons = res.get('settled_reasons') or {}
    why = {}
    for k, ok in ident.items():
        if ok and settled.get(k) is False:
            for r in reasons.get(k) or ['moving']:
                why.setdefault(r, []).append(k)
    for reason, text in NOT_FINAL:
        if why.get(reason):
            lines.append('')
            lines.append(text % (', '.join(why[reason]), exc['window']))
    dist = res.get('disturbances') or {}
    if dist.get('gaps') or dist.get('lost_samples') or dist.get('diverged'):
        lines.append('')
        lines.append('Disturbances: %d gap(s) (filters restarted, estimates kept), %d lost '
                     'sample(s)%s' % (dist.get('gaps', 0), dist.get('lost_samples', 0),
                                      '; DIVERGED at t=%.6g s: %s' % (
                                          dist['diverged']['t'], dist['diverged']['reason'])
                                      if dist.get('diverged') else ''))
    if res.get('alignment') and res['alignment']['rejected']:
        lines.append('')
        lines += alignment_lines(res['alignment'], res.get('t_end'))
    absent = res.get('not_in_model') or []
    if absent:
        lines.append('')
        lines.append('NOT IN THE MODEL: %s (true parameters of the data that this model does '
                     'not estimate; a generated model says why in its comments, or run '
                     '`tcs-model show SYSTEM`).' % ', '.join(absent))
    bad = [k for k, ok in ident.items() if not ok]
    if bad:
        lines.append('')
        lines.append('NOT IDENTIFIABLE from these data: %s. The regressor Gram matrix is '
                     '(nearly) rank-deficient in their directions (relative eigenvalue below '
                     'the threshold), so their estimates (and %s) are not results: a small '
                     'prediction error proves nothing here. Use a richer input (several '
                     'frequencies per channel).'
                     % (', '.join(bad), ', '.join(k for k, ok in pid.items() if not ok)
                        or 'no physical parameter'))
        weak = [k for k in bad if level.get(k) == WEAK]
        if weak:
            lines.append('WEAKLY EXCITED among them: %s: excited below the threshold over one '
                         'window, but the data since the filters started hold what the '
                         'threshold asks of one window in their directions (weak threshold '
                         '%s): they converge slowly; a longer run or a richer input would '
                         'make them identifiable (docs/models.md, "The excitation scale").'
                         % (', '.join(weak), _fmt(exc.get('weak_threshold'), '%.3g')))
    return '\n'.join(lines)


def alignment_lines(alignment: Optional[dict], t_end: Optional[float] = None) -> List[str]:
    """
    Return the lines on the master samples the alignment of several topics rejected.

    ``alignment`` is :func:`~tcs_identifier.core.align.rejection_summary`; one line with
    the count, then one per cause with its count and its first and last stamp.  Nothing
    when none was rejected.
    """
    if not alignment or not alignment['rejected']:
        return []
    a = alignment
    head = ('REJECTED %d of %d samples of the master topic %s (alignment of several topics, '
            'docs/nodes.md)' % (a['rejected'], a['master_samples'], a['master']))
    if t_end is not None:
        head += ': the results are from the %d aligned samples, up to t = %.6g s' % (
            a['aligned'], t_end)
    lines = [head]
    for c in a['causes']:
        lines.append('  %d: %s, t = %.6g .. %.6g s' % (c['count'], c['cause'], c['first_t'],
                                                       c['last_t']))
    return lines
