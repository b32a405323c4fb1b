# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
``index.html`` of a report: the run's summary in tables and its figures with captions.

The tables are built from the summary object (``tcs-identify --json``'s, see
:func:`tcs_identifier.core.summary.summarize`) and nothing else: every number cell
carries the exact JSON value in ``data-value`` (the text shows it to 6 significant
digits), and the whole object is embedded as ``<script type="application/json"
id="summary">``.  Only values the trust rule (:mod:`tcs_identifier.core.trust`, the
summary's ``trusted`` and ``reasons``) lets be read as results are shown as numbers; the
others read ``n/a`` and the column ``trusted`` says ``n/a (reason)``, exactly as
``tcs-identify`` prints them: the law's value there is not a result.
"""

from __future__ import annotations

from html import escape
import json
from typing import List, Optional, Sequence

from .compose import Entry

STYLE = """
body { font-family: sans-serif; max-width: 1040px; margin: 1em auto; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; }
th, td { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
th { background: #f0f0f0; } td.name { text-align: left; font-family: monospace; }
td.bad { background: #fde0e0; } td.warn { background: #fff0d0; } td.na { color: #888; }
.note { background: #fff6e0; border-left: 4px solid #f0a000; padding: 0.4em 0.8em; }
.error { background: #fde0e0; border-left: 4px solid #d62728; padding: 0.4em 0.8em; }
figure { margin: 1.5em 0; } figcaption { font-size: 0.92em; color: #333; }
img { max-width: 100%; border: 1px solid #ddd; }
"""


def _num(x) -> str:
    """Return a number cell: 6 significant digits shown, the exact JSON value in data-value."""
    if x is None:
        return '<td class="na" data-value="null">-</td>'
    return '<td data-value="%s">%s</td>' % (escape(json.dumps(x)), escape('%.6g' % x))


def _pct(x) -> str:
    """Return a relative-error cell: shown in percent, the exact JSON fraction in data-value."""
    if x is None:
        return '<td class="na" data-value="null">-</td>'
    return '<td data-value="%s">%s %%</td>' % (escape(json.dumps(x)), escape('%.4g' % (100 * x)))


def _hidden(x, why: str) -> str:
    """Return the cell of a number that is not a result: n/a, the value kept in data-value."""
    value = 'null' if x is None else json.dumps(x)
    return '<td class="na" data-value="%s" title="%s">n/a</td>' % (escape(value), escape(why))


def _flag(value: Optional[bool], yes: str, no: str, unknown: str) -> str:
    if value is None:
        return '<td class="warn">%s</td>' % escape(unknown)
    return '<td>%s</td>' % escape(yes) if value else '<td class="bad">%s</td>' % escape(no)


def _no(res: dict, name: str) -> str:
    """Return the ``identifiable`` text of a parameter that is not: its excitation level."""
    level = (res.get('excitation_level') or {}).get(name) or 'not excited'
    return 'NO (%s)' % level


def _row(cells: Sequence[str]) -> str:
    return '<tr>%s</tr>' % ''.join(cells)


def _table(table_id: str, header: Sequence[str], rows: List[str]) -> str:
    return ('<table id="%s"><tr>%s</tr>\n%s\n</table>'
            % (table_id, ''.join('<th>%s</th>' % escape(h) for h in header), '\n'.join(rows)))


def _verdict(res: dict, name: str) -> str:
    """Return the ``trusted`` cell: ``yes``, or ``n/a (reason)`` as ``tcs-identify`` prints it."""
    if (res.get('trusted') or {}).get(name):
        return '<td>yes</td>'
    why = (res.get('reasons') or {}).get(name, 'not trusted')
    return '<td class="bad" style="text-align: left">n/a (%s)</td>' % escape(why)


def _why(res: dict, name: str) -> Optional[str]:
    """Return None if ``name``'s value is a result (trusted), else the reason."""
    if (res.get('trusted') or {}).get(name):
        return None
    return (res.get('reasons') or {}).get(name, 'not trusted')


def physical_table(res: dict) -> str:
    """Physical parameters: true value, estimate, relative error, identifiable, settled, trust."""
    truth = res.get('true_parameters') or {}
    rel = res.get('relative_errors') or {}
    pid = res['parameters_identifiable']
    settled = res.get('settled') or {}
    rows = []
    for k, v in res['parameters'].items():
        why = _why(res, k)
        cells = ['<td class="name">%s</td>' % escape(k)]
        if truth:
            cells.append(_num(truth.get(k)))
        cells.append(_num(v) if why is None else _hidden(v, why))
        if truth:
            cells.append(_pct(rel.get(k)) if why is None else _hidden(rel.get(k), why))
        cells.append(_flag(pid.get(k), 'yes', _no(res, k), 'not judged'))
        cells.append(_flag(settled.get(k), 'yes', 'NO (still moving)', 'unknown'))
        cells.append(_verdict(res, k))
        rows.append(_row(cells))
    header = (['parameter'] + (['true'] if truth else []) + ['estimate']
              + (['relative error [%]'] if truth else [])
              + ['identifiable', 'settled', 'trusted'])
    return _table('physical', header, rows)


def model_table(res: dict) -> str:
    """Model parameters (the law's estimates): estimate, identifiable, settled, trusted."""
    ident = res['identifiable']
    settled = res.get('settled') or {}
    rows = []
    for k, v in res['estimates'].items():
        why = _why(res, k)
        cells = ['<td class="name">%s</td>' % escape(k),
                 _num(v) if why is None else _hidden(v, why),
                 _flag(ident.get(k), 'yes', _no(res, k), 'not judged'),
                 _flag(settled.get(k), 'yes', 'NO (still moving)', 'unknown'),
                 _verdict(res, k)]
        rows.append(_row(cells))
    return _table('model', ['parameter', 'estimate', 'identifiable', 'settled', 'trusted'],
                  rows)


def disturbances_note(res: dict) -> List[str]:
    """Return the page's lines on the run's disturbances (gaps, lost samples, divergence)."""
    dist = res.get('disturbances') or {}
    out = []
    if dist.get('diverged'):
        d = dist['diverged']
        out.append('<p class="error">The law DIVERGED at t=%s s (%s): adaptation stopped and '
                   'the last good estimates were restored; none of them is a result.</p>'
                   % (escape('%.6g' % d['t']), escape(str(d['reason']))))
    if dist.get('resets'):
        out.append('<p class="note">%d reset(s) of the identifier (docs/trust.md).</p>'
                   % dist['resets'])
    why: dict = {}
    for k, ok in (res.get('trusted') or {}).items():
        if not ok and k in res['parameters']:
            why.setdefault((res.get('reasons') or {}).get(k, 'not trusted'), []).append(k)
    if why:
        out.append('<p class="error">Not results (shown as n/a): %s.</p>' % escape('; '.join(
            '%s: %s' % (', '.join(names), reason) for reason, names in why.items())))
    return out


def error_table(res: dict) -> str:
    """Prediction-error RMS per equation over the last 10 % of the run."""
    rows = [_row(['<td class="name">(%s)</td>' % escape(k), _num(v)])
            for k, v in res['prediction_error_rms'].items()]
    return _table('errors', ['equation', 'RMS of e, last 10 % of the run'], rows)


def excitation_table(res: dict) -> str:
    """Return the table of the windowed Gram figures at the end of the run."""
    exc = res.get('excitation')
    if not exc:
        return ('<p class="note">Excitation: not recorded in a result history (no '
                'regressors); identifiability was not judged.</p>')
    names = {'window': 'window [s]', 'min_eigenvalue': 'smallest eigenvalue',
             'min_relative_eigenvalue': 'smallest relative eigenvalue',
             'threshold': 'threshold (relative): excited above',
             'weak_threshold': 'weakly excited above (threshold x window / data seen)',
             'seen': 'data seen since the filters started [s]'}
    rows = [_row(['<td class="name">%s</td>' % escape(k), _num(exc.get(k))]) for k in names]
    return _table('excitation', ['quantity', 'value'], rows)


def _condition(holds: Optional[bool]) -> str:
    """Return a theorem's condition cell: a failing one is not an error, it guarantees nothing."""
    if holds is None:
        return '<td class="warn">?</td>'
    return '<td>holds</td>' if holds else '<td class="warn">fails</td>'


def _bound(verdict: Optional[str], consistent: bool) -> str:
    """
    Return the V bound cell: held, violated (red: consistent reading only), not guaranteed.

    Verdicts of :data:`tcs_identifier.core.analysis.theorems.VERDICTS`.
    """
    if verdict == 'held':
        return '<td>held</td>'
    if verdict == 'violated':
        return ('<td class="bad">violated</td>' if consistent else
                '<td class="warn">violated (this reading is contradicted by the data)</td>')
    if verdict == 'vacuous':
        return '<td class="warn">not guaranteed (condition fails)</td>'
    return '<td class="warn">not checked (truth unknown)</td>'


def _printed(s: dict) -> str:
    """Return the cell of the printed reading of Theorem 4 (Theorem 5 prints eta linear)."""
    if s.get('theorem') != 4:
        return '<td>same (Theorem 5 prints eta linear)</td>'
    cond = s.get('condition_holds_printed')
    cell = _bound(s.get('verdict_printed'), False)
    return cell.replace('">', '">condition %s; ' % ('holds' if cond else 'fails'), 1) \
        if cell.startswith('<td class') else cell.replace(
            '<td>', '<td>condition %s; ' % ('holds' if cond else 'fails'), 1)


def analysis_table(analysis) -> str:
    """Return tcs-analyze's per-equation summary (EC (8), directions, Theorems 4/5) as a table."""
    if analysis is None:
        return ''
    summary = analysis.result.get('summary') or {}
    rows = []
    for name, s in summary.items():
        if not (isinstance(s, dict) and 'theorem' in s):      # per-equation entries only
            continue
        rows.append(_row([
            '<td class="name">(%s)</td>' % escape(name),
            _flag(s.get('ec_holds'), 'yes', 'NO', '?'),
            _flag(s.get('c1y_identifiable'), 'yes', 'NO', '?'),
            '<td>%s</td>' % escape(', '.join(s.get('unexcited_parameters') or []) or 'none'),
            '<td>%s</td>' % escape('Theorem %s: %s' % (s.get('theorem'), s.get('condition'))),
            _condition(s.get('condition_holds')),
            _bound(s.get('verdict'), True),
            _printed(s)]))
    cc = summary.get('cross_connection') or {}
    table = _table('analysis', ['equation', 'EC (8) holds', 'C_1,y-identifiable',
                                'unexcited parameters', 'condition (eta linear in lambda_min)',
                                'holds', 'V bound', 'as printed (Theorem 4: lambda_min^2)'],
                   rows)
    verdict = cc.get('verdict') or 'none (%s)' % (cc.get('reason') or '?')
    sync = summary.get('input_s_synchronising')
    notes = ''.join('<p class="note">%s</p>' % escape(str(w))
                    for w in analysis.result.get('warnings') or [])
    return table + ('<p id="cross">Secant test (18) of the cross-connection: <b>%s</b></p>'
                    % escape(str(verdict))) + (
        '<p>Input S-synchronising: %s</p>' % ('yes' if sync else 'no')
        if sync is not None else '') + notes


def _warnings(res: dict, kind: str, stopped: Optional[str],
              problems: Sequence[str] = ()) -> List[str]:
    out = ['<p class="error">%s.</p>' % escape(p) for p in problems]
    if stopped:
        out.append('<p class="error">The run stopped early: %s. The figures and tables cover '
                   'the samples before it.</p>' % escape(stopped))
    out += disturbances_note(res)
    bad = [k for k, v in res['parameters_identifiable'].items() if v is False]
    level = res.get('excitation_level') or {}
    weak = [k for k in bad if level.get(k) == 'weakly excited']
    bad = [k for k in bad if k not in weak]
    if bad:
        out.append('<p class="error">Not identifiable from these data (shown as n/a): %s. '
                   'Their directions were not excited by the input (Theorem 4: the law then '
                   'gives biased estimates); a richer input is needed.</p>'
                   % escape(', '.join(bad)))
    if weak:
        out.append('<p class="note">Weakly excited, not identifiable yet (shown as n/a): %s. '
                   'The input excites their directions below the threshold over one window, '
                   'but the data since the filters started hold what the threshold asks of '
                   'one window: they converge slowly; a longer run or a richer input would '
                   'make them identifiable (the excitation scale, docs/models.md).</p>'
                   % escape(', '.join(weak)))
    moving = [k for k, v in (res.get('settled') or {}).items()
              if v is False and k in res['parameters']]
    if moving:
        out.append('<p class="note">Not settled (moved more than 1 %% over the last excitation '
                   'window; a longer run is needed): %s.</p>' % escape(', '.join(moving)))
    if kind != 'samples':
        out.append('<p class="note">Made from a recorded %s: estimates and errors as recorded, '
                   'nothing recomputed; identifiability is not recorded there and was not '
                   'judged.</p>' % escape(kind))
    return out


def _figure_html(e: Entry, number: int) -> str:
    if e.file is None:
        return ('<figure id="%s"><p class="note"><b>%s</b>: %s</p></figure>'
                % (escape(e.key), escape(e.title), escape(e.reason or 'not available')))
    return ('<figure id="%s"><img src="%s" width="%d" height="%d" alt="%s">'
            '<figcaption><b>Figure %d. %s.</b> %s</figcaption></figure>'
            % (escape(e.key), escape(e.file), e.width, e.height, escape(e.title), number,
               escape(e.title), escape(e.caption)))


def page(res: dict, entries: Sequence[Entry], source: str, kind: str,
         stopped: Optional[str] = None, problems: Sequence[str] = (),
         analysis=None) -> str:
    """Return the whole ``index.html``."""
    title = 'tcs-report: %s model on %s' % (res['model'], source)
    head = ('<p>Model <b>%s</b> (system %s) on <code>%s</code> (%s): %d samples, t_end = %s s.'
            '</p>' % (escape(str(res['model'])), escape(str(res['system'])), escape(source),
                      escape(kind), res['samples'],
                      escape('%.6g' % res['t_end']) if res['t_end'] is not None else '-'))
    parts = ['<!DOCTYPE html>', '<html lang="en"><head><meta charset="utf-8">',
             '<title>%s</title><style>%s</style></head><body>' % (escape(title), STYLE),
             '<h1>%s</h1>' % escape(title), head]
    parts += _warnings(res, kind, stopped, problems)
    parts += ['<h2>Physical parameters</h2>', physical_table(res),
              '<h2>Model parameters</h2>', model_table(res),
              '<h2>Prediction errors</h2>', error_table(res),
              '<h2>Excitation at the end of the run</h2>', excitation_table(res)]
    if analysis is not None:
        parts += ['<h2>Analysis (tcs-analyze)</h2>', analysis_table(analysis)]
    parts += ['<h2>Figures</h2>']
    number = 0
    for e in entries:
        if e.file is not None:
            number += 1
        parts.append(_figure_html(e, number))
    parts.append('<script type="application/json" id="summary">%s</script>'
                 % json.dumps(res).replace('</', '<\\/'))
    parts.append('</body></html>')
    return '\n'.join(parts) + '\n'
