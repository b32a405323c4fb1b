"""Human-readable tables of identification results (from :func:`core.summary.summarize`)."""

from typing import List


def _fmt(x, spec='%.6g') -> str:
    return '-' if x is None else spec % x


def _shown(name: str, value, trusted: dict) -> str:
    """Return a value as the tables show it: the number if trusted, else ``n/a``."""
    return _fmt(value, '%.6g') if trusted.get(name) else 'n/a'


def _verdict(name: str, trusted: dict, reasons: dict) -> str:
    """Return the ``trusted`` column: ``yes`` or ``n/a (reason)``."""
    return 'yes' if trusted.get(name) else 'n/a (%s)' % reasons.get(name, 'not trusted')


def format_result(res: dict) -> str:
    """
    Format a result object as the tables ``tcs-identify`` and ``tcs-demo`` print.

    Only trusted estimates (the rule of :mod:`tcs_identifier.core.trust`) are shown as
    numbers; the others read ``n/a (reason)``: for example the law's value of a parameter
    the data did not excite is the initial guess plus a projection (Theorem 4), not a
    result.
    """
    lines: List[str] = []
    lines.append('%s model on %s data: %d samples, t_end = %s s'
                 % (res['model'], res['system'], res['samples'], _fmt(res['t_end'], '%.6g')))
    ident = res['identifiable']
    settled = res.get('settled') or {}
    lines.append('')
    trusted = res.get('trusted') or {}
    reasons = res.get('reasons') or {}
    lines.append('Model parameters')
    lines.append('  %-16s %14s  %-12s  %s' % ('name', 'estimate', 'identifiable', 'trusted'))
    for k, v in res['estimates'].items():
        ok = ident.get(k, False)
        lines.append('  %-16s %14s  %-12s  %s' % (k, _shown(k, v, trusted), 'yes' if ok
                                                  else 'NO', _verdict(k, trusted, reasons)))
    truth = res.get('true_parameters') or {}
    rel = res.get('relative_errors') or {}
    pid = res['parameters_identifiable']
    lines.append('')
    lines.append('Physical parameters')
    if truth:
        lines.append('  %-10s %12s %12s %12s  %-12s  %s' % ('name', 'true', 'estimate', 'error',
                                                            'identifiable', 'trusted'))
    else:
        lines.append('  %-10s %12s  %-12s  %s' % ('name', 'estimate', 'identifiable',
                                                  'trusted'))
    for k, v in res['parameters'].items():
        ok = pid.get(k, False)
        est = _shown(k, v, trusted)
        flag = 'yes' if ok else 'NO'
        why = _verdict(k, trusted, reasons)
        if truth:
            err = ('%+.3f %%' % (100 * rel[k]) if trusted.get(k) and rel.get(k) is not None
                   else '-')
            lines.append('  %-10s %12s %12s %12s  %-12s  %s' % (k, _fmt(truth.get(k)), est, err,
                                                                flag, why))
        else:
            lines.append('  %-10s %12s  %-12s  %s' % (k, est, flag, why))
    lines.append('')
    lines.append('Prediction error RMS (last 10 %% of the run): %s' % ', '.join(
        '%s: %s' % (k, _fmt(v, '%.3g')) for k, v in res['prediction_error_rms'].items()))
    exc = res['excitation']
    lines.append('Excitation (windowed Gram, %g s): min eigenvalue %s, min relative %s '
                 '(threshold %g)' % (exc['window'], _fmt(exc['min_eigenvalue'], '%.3g'),
                                     _fmt(exc['min_relative_eigenvalue'], '%.3g'),
                                     exc['threshold']))
    moving = [k for k, ok in ident.items() if ok and settled.get(k) is False]
    if moving:
        lines.append('')
        lines.append('STILL MOVING: %s changed by more than 1 %% over the last %g s although '
                     'excited: the excitation is weak in their direction, so these estimates '
                     'are not final; run longer or use a richer input.'
                     % (', '.join(moving), exc['window']))
    dist = res.get('disturbances') or {}
    if dist.get('gaps') or dist.get('lost_samples') or dist.get('diverged'):
        lines.append('')
        lines.append('Disturbances: %d gap(s) (filters restarted, estimates kept), %d lost '
                     'sample(s)%s' % (dist.get('gaps', 0), dist.get('lost_samples', 0),
                                      '; DIVERGED at t=%.6g s: %s' % (
                                          dist['diverged']['t'], dist['diverged']['reason'])
                                      if dist.get('diverged') else ''))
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
    return '\n'.join(lines)
