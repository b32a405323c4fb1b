# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The fleet summary as files: ``index.html``, ``fleet.csv`` and one figure per model.

Built from a :class:`~.summary.Fleet` and nothing else.  An untrusted value is never
written as a number: the page's cell reads ``n/a (reason)``, the CSV's ``value`` and
``std`` read ``n/a`` and ``reason`` says why, and the figure leaves it out (its title
counts them).  Outliers (:mod:`.summary`) are marked in all three.

``fleet.csv`` has one row per (source, physical parameter), and one row per source whose
run gave no result (``parameter`` empty): ``source, system, model, parameter, value, std,
trusted, reason, outlier, score, fleet_median, fleet_spread, fleet_trusted``.
"""

from __future__ import annotations

import csv
from html import escape
import io
import re
from typing import List, Sequence, Tuple

from .summary import Cell, Centre, Fleet, Group, MIN_SOURCES, THRESHOLD
from ..report.figures import DPI, save, UNIDENTIFIABLE, WIDTH
from ..report.page import STYLE

CSV_COLUMNS = ('source', 'system', 'model', 'parameter', 'value', 'std', 'trusted', 'reason',
               'outlier', 'score', 'fleet_median', 'fleet_spread', 'fleet_trusted')
FLEET_STYLE = STYLE + 'td.outlier { background: #ffd0a0; font-weight: bold; }\n'


def _g(x) -> str:
    return '' if x is None else repr(float(x))


def csv_text(fleet: Fleet) -> str:
    """Return ``fleet.csv``: exact values (repr) for trusted cells, ``n/a`` for the others."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator='\n')
    w.writerow(CSV_COLUMNS)
    for g in fleet.groups:
        for source, cells in g.rows:
            for p in g.parameters:
                c, m = cells[p], g.centres[p]
                w.writerow([source, g.system, g.model, p,
                            _g(c.value) if c.trusted else 'n/a',
                            (_g(c.std) if c.trusted else 'n/a'),
                            'true' if c.trusted else 'false', c.reason or '',
                            '' if c.outlier is None else ('true' if c.outlier else 'false'),
                            _g(c.score), _g(m.median), _g(m.spread), m.trusted])
    for source, error in fleet.failed:
        w.writerow([source, '', '', '', 'n/a', 'n/a', 'false', 'run failed: %s' % error,
                    '', '', '', '', ''])
    return buf.getvalue()


def figure_name(g: Group, fmt: str) -> str:
    """Return the file name of a group's figure (the model name made file-safe)."""
    return 'fleet_%s.%s' % (re.sub(r'[^A-Za-z0-9_.-]+', '_', g.model), fmt)


def draw(g: Group, path: str, fmt: str = 'png') -> Tuple[int, int]:
    """
    Draw a group's figure to ``path``; return its pixel size.

    One panel per physical parameter: each source's trusted value (+- std), the fleet
    median and the outlier band median +- THRESHOLD spreads; outliers in red.
    """
    from matplotlib.figure import Figure
    n = len(g.parameters)
    fig = Figure(figsize=(WIDTH, 1.0 + 2.0 * n), dpi=DPI, layout='constrained')
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    sources = [s for s, _ in g.rows]
    for ax, p in zip(axes, g.parameters):
        cells = [cells[p] for _, cells in g.rows]
        c = g.centres[p]
        ok = [(k, x) for k, x in enumerate(cells) if x.trusted]
        for k, x in ok:
            colour = UNIDENTIFIABLE if x.outlier else 'C0'
            ax.errorbar([k], [x.value], yerr=None if x.std is None else [x.std], fmt='o',
                        color=colour, capsize=3)
        if c.median is not None:
            ax.axhline(c.median, color='k', lw=0.8)
            if c.judged:
                ax.axhspan(c.median - THRESHOLD * c.spread, c.median + THRESHOLD * c.spread,
                           color='0.9', zorder=0)
        hidden = len(cells) - len(ok)
        ax.set_ylabel(p)
        ax.set_title('%s: %d trusted of %d%s%s' % (
            p, len(ok), len(cells), ', %d untrusted not shown' % hidden if hidden else '',
            '' if c.judged else ' (outliers not judged: fewer than %d trusted)' % MIN_SOURCES),
            fontsize=9, loc='left')
    axes[-1].set_xticks(range(len(sources)))
    axes[-1].set_xticklabels([s.rstrip('/').rsplit('/', 1)[-1] for s in sources],
                             rotation=60, ha='right', fontsize=7)
    fig.suptitle('Fleet: %s model (%s), %d sources; band: median +- %g spreads'
                 % (g.model, g.system, len(sources), THRESHOLD))
    return save(fig, path, fmt)


def _cell(c: Cell) -> str:
    if not c.trusted:
        return '<td class="na" style="text-align: left">n/a (%s)</td>' % escape(c.reason or '')
    text = '%.6g' % c.value + ('' if c.std is None else ' \u00b1 %.2g' % c.std)
    if c.outlier:
        return ('<td class="outlier" data-value="%r">%s<br>OUTLIER: %+.1f spreads</td>'
                % (c.value, escape(text), c.score))
    return '<td data-value="%r">%s</td>' % (c.value, escape(text))


def _centre_row(label: str, centres: Sequence[Centre], fn) -> str:
    return '<tr><th style="text-align: left">%s</th>%s</tr>' % (
        escape(label), ''.join('<td>%s</td>' % escape(fn(c)) for c in centres))


def group_html(g: Group, image: str) -> str:
    """Return one group's table (a row per source) and its figure."""
    head = ''.join('<th>%s</th>' % escape(p) for p in g.parameters)
    rows = ['<tr><td class="name">%s</td>%s</tr>' % (
        escape(src), ''.join(_cell(cells[p]) for p in g.parameters)) for src, cells in g.rows]
    centres = [g.centres[p] for p in g.parameters]
    rows.append(_centre_row('fleet median (trusted)', centres,
                            lambda c: '-' if c.median is None else '%.6g' % c.median))
    rows.append(_centre_row('spread (1.4826 MAD, floored)', centres,
                            lambda c: '-' if c.spread is None else '%.3g' % c.spread))
    rows.append(_centre_row('trusted sources', centres,
                            lambda c: '%d%s' % (c.trusted, '' if c.judged else ' (not judged)')))
    out = g.outliers()
    note = ('<p class="note">Outliers: %s.</p>' % escape(', '.join('%s %s' % x for x in out))
            if out else '<p>No outlier among the trusted values.</p>')
    return ('<h2>%s model (%s system): %d sources</h2>\n'
            '<table id="fleet-%s"><tr><th>source</th>%s</tr>\n%s\n</table>\n%s\n'
            '<figure><img src="%s" alt="fleet parameters of %s"><figcaption>Each source\'s '
            'trusted value (+- its std where the law gives one); line: fleet median; band: '
            'median +- %g spreads; red: outliers.</figcaption></figure>'
            % (escape(g.model), escape(g.system), len(g.rows), escape(g.model), head,
               '\n'.join(rows), note, escape(image), escape(g.model), THRESHOLD))


def page(fleet: Fleet, images: List[str], source: str) -> str:
    """Return ``index.html`` of the fleet summary."""
    parts = ['<!DOCTYPE html>', '<html><head><meta charset="utf-8">',
             '<title>Fleet summary</title><style>%s</style></head><body>' % FLEET_STYLE,
             '<h1>Fleet summary</h1>',
             '<p>%d records from <code>%s</code>; per source the physical parameters '
             'identified with <code>tcs-identify</code>. Only trusted values are shown as '
             'numbers; the others read n/a with their reason. An outlier is a trusted value '
             'more than %g spreads from the median of the trusted values (spread: 1.4826 '
             'MAD, at least 0.5 %% of the median; judged with at least %d trusted values; '
             'docs/fleet.md). All rows: <a href="fleet.csv">fleet.csv</a>.</p>'
             % (fleet.records, escape(source), THRESHOLD, MIN_SOURCES)]
    for g, image in zip(fleet.groups, images):
        parts.append(group_html(g, image))
    if fleet.failed:
        parts.append('<h2>Sources without a result</h2>')
        parts.append('<table id="failed"><tr><th>source</th><th>error</th></tr>%s</table>'
                     % ''.join('<tr><td class="name">%s</td><td class="bad" style="text-align:'
                               ' left">%s</td></tr>' % (escape(s), escape(e))
                               for s, e in fleet.failed))
    parts.append('</body></html>')
    return '\n'.join(parts) + '\n'
