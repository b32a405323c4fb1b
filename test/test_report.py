# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Test tcs-report end to end.

Figures that are valid images of the stated size, an index.html that shows every figure
and carries the numbers of ``tcs-identify --json``, result histories reported without
recomputing, and one-line errors for bad input.
"""

from html.parser import HTMLParser
import json
from pathlib import Path
import struct
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from tcs_identifier.cli import analyze, demo, identify, report, simulate
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.presets import inputs
from tcs_identifier.core.session import Session
from tcs_identifier.data import read_csv, SampleStream, write_bag, write_csv
from tcs_identifier.report import figures as F
from tcs_identifier.report.collect import collect, ExcitationTrace, stamp_gaps
from tcs_identifier.report.compose import clock, mu2_note, MU2_SENSITIVITY, plan
from tcs_identifier.report.page import page

ROOT = Path(__file__).resolve().parents[1]
ALWAYS = {'adaptation', 'model', 'errors', 'excitation', 'loops'}


class Page(HTMLParser):
    """The parts of index.html the tests read: images, figure ids, table cells, the JSON."""

    def __init__(self, text):
        super().__init__()
        self.images, self.figures, self.tables = [], [], {}
        self._table = self._row = self._script = None
        self.summary = None
        self.feed(text)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == 'img':
            self.images.append(a)
        elif tag == 'figure':
            self.figures.append(a['id'])
        elif tag == 'table':
            self._table = self.tables.setdefault(a['id'], [])
        elif tag == 'tr' and self._table is not None:
            self._row = []
            self._table.append(self._row)
        elif tag == 'td' and self._row is not None:
            self._row.append([a.get('data-value'), ''])
        elif tag == 'script' and a.get('id') == 'summary':
            self._script = ''

    def handle_endtag(self, tag):
        if tag == 'table':
            self._table = self._row = None
        elif tag == 'script' and self._script is not None:
            self.summary = json.loads(self._script)
            self._script = None

    def handle_data(self, data):
        if self._script is not None:
            self._script += data
        elif self._row:
            self._row[-1][1] += data


def png_size(path):
    raw = Path(path).read_bytes()
    assert raw[:8] == b'\x89PNG\r\n\x1a\n', path
    assert raw[12:16] == b'IHDR'
    return struct.unpack('>II', raw[16:24])


def make_report(capsys, *argv):
    rc = report.main([str(a) for a in argv] + ['--quiet'])
    out = capsys.readouterr()
    return rc, out


def identify_json(capsys, *argv):
    rc = identify.main([str(a) for a in argv] + ['--json', '--quiet'])
    out = capsys.readouterr()
    assert rc == 0, out.err
    return json.loads(out.out)


def check_page(out_dir, fmt='png'):
    """Check images, references and sizes; return the parsed page."""
    page = Page((out_dir / 'index.html').read_text())
    files = sorted(p.name for p in out_dir.iterdir() if p.suffix == '.' + fmt)
    assert files, 'no figure written'
    assert sorted(i['src'] for i in page.images) == files     # every figure referenced
    for img in page.images:
        w, h = int(img['width']), int(img['height'])
        assert w == F.WIDTH * F.DPI and 300 <= h <= 3000
        if fmt == 'png':
            assert png_size(out_dir / img['src']) == (w, h)
            import matplotlib.image
            pixels = matplotlib.image.imread(out_dir / img['src'])
            assert pixels.shape[:2] == (h, w) and pixels.std() > 0.01   # not blank
        else:
            root = ET.parse(out_dir / img['src']).getroot()
            assert root.tag.endswith('svg')
            assert float(root.get('width').rstrip('pt')) == pytest.approx(w / F.DPI * 72)
            assert float(root.get('height').rstrip('pt')) == pytest.approx(h / F.DPI * 72)
    return page


def check_numbers(page, res, out_dir):
    """Check that the page's tables and summary.json carry exactly the JSON numbers."""
    assert json.loads((out_dir / 'summary.json').read_text()) == res
    assert page.summary == res
    rows = {r[0][1]: r[1:] for r in page.tables['physical'][1:]}
    assert set(rows) == set(res['parameters'])
    truth = res.get('true_parameters')
    for name, cells in rows.items():
        est = cells[1] if truth else cells[0]
        assert json.loads(est[0]) == res['parameters'][name]
        if res['trusted'][name]:
            assert est[1] == '%.6g' % res['parameters'][name]
            assert cells[-1][1].strip() == 'yes'
        else:
            assert est[1] == 'n/a'           # not a result: not shown as a number
            assert cells[-1][1].strip() == 'n/a (%s)' % res['reasons'][name]
        if truth:
            assert json.loads(cells[0][0]) == truth[name]
            assert json.loads(cells[2][0]) == res['relative_errors'][name]
    model = {r[0][1]: r[1:] for r in page.tables['model'][1:]}
    assert {k: json.loads(v[0][0]) for k, v in model.items()} == res['estimates']
    for name, cells in model.items():
        want = 'yes' if res['trusted'][name] else 'n/a (%s)' % res['reasons'][name]
        assert cells[-1][1].strip() == want
    errs = {r[0][1].strip('()'): json.loads(r[1][0]) for r in page.tables['errors'][1:]}
    assert errs == res['prediction_error_rms']
    if res['excitation']:
        exc = {r[0][1]: json.loads(r[1][0]) for r in page.tables['excitation'][1:]}
        assert exc == res['excitation']


def figure_keys(page):
    shown = {k.split('_')[0] for k in page.figures}
    drawn = {i['src'].split('.')[0].split('_')[0] for i in page.images}
    return shown, drawn


@pytest.fixture(scope='module')
def paper_report(tmp_path_factory):
    """
    Return (status, stdout, stderr, out dir) of tcs-report on bags/tracking_paper, run once.

    With the noise and sampling checks (the default); the bag test and the analysis test
    both read this report.
    """
    import contextlib
    import io
    out = tmp_path_factory.mktemp('paper') / 'report'
    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        rc = report.main([str(ROOT / 'bags' / 'tracking_paper'), '--model', 'tracking',
                          '--out', str(out), '--quiet'])
    return rc, stdout.getvalue(), stderr.getvalue(), out


# One bag per system through the report's bag path: the paper's input on tracking (what is
# not identifiable, the noise checks) and the rich input on the corrector; the other two
# (system, input) pairs go through the same report on CSVs (test_report_on_csv_...), and
# every shipped bag's identification is test_bags.py's.
@pytest.mark.parametrize('bag', ['tracking_paper', 'corrector_rich'])
def test_report_on_shipped_bags(bag, tmp_path, capsys, paper_report):
    system = bag.split('_')[0]
    # The noise and sampling checks (five more runs) on the smallest bag only: time.
    quick = [] if bag == 'tracking_paper' else ['--no-noise-check']
    if bag == 'tracking_paper':
        rc, stdout, stderr, out = paper_report
    else:
        out = tmp_path / 'report'
        rc, io = make_report(capsys, ROOT / 'bags' / bag, '--model', system, '--out', out,
                             *quick)
        stdout, stderr = io.out, io.err
    assert rc == 0, stderr
    assert stdout.strip() == str(out / 'index.html')
    page = check_page(out)
    shown, drawn = figure_keys(page)
    # Secants (18): Example 1's model declares the structure pairs, the corrector's none.
    assert ALWAYS | {'phase', 'density'} | ({'secants'} if system == 'tracking' else set()) \
        <= drawn
    assert {'secants', 'lyapunov'} <= shown         # drawn where computed, else the reason
    res = identify_json(capsys, ROOT / 'bags' / bag, '--model', system, *quick)
    assert ('noise_check' in res) == (not quick)
    check_numbers(page, res, out)
    if bag == 'tracking_paper':
        text = (out / 'index.html').read_text()
        assert 'Not identifiable from these data' in text and 'a_y, b_y, k' in text


@pytest.fixture(scope='module')
def simulated(tmp_path_factory):
    """Return CSVs written by tcs-simulate: both systems, rich and paper inputs (short runs)."""
    d = tmp_path_factory.mktemp('sim')
    out = {}
    for system, preset, duration in (('tracking', 'rich', 120), ('corrector', 'paper', 150)):
        path = d / ('%s_%s.csv' % (system, preset))
        argv = [system, '-o', str(path), '--duration', str(duration), '--rate', '50',
                '--quiet']
        for name, spec in (inputs(system, preset) or {}).items():
            argv += ['--input', '%s=%s' % (name, json.dumps(spec))]
        assert simulate.run(argv) == 0
        out[(system, preset)] = path
    return out


@pytest.mark.parametrize('key, fmt', [(('tracking', 'rich'), 'svg'),
                                      (('corrector', 'paper'), 'png')])
def test_report_on_csv_from_tcs_simulate(simulated, key, fmt, tmp_path, capsys):
    out = tmp_path / 'r'
    rc, io = make_report(capsys, simulated[key], '--model', key[0], '--out', out,
                         '--format', fmt, '--no-noise-check')
    assert rc == 0, io.err
    page = check_page(out, fmt)
    assert ALWAYS | {'phase', 'density'} <= figure_keys(page)[1]
    check_numbers(page, identify_json(capsys, simulated[key], '--model', key[0],
                                      '--no-noise-check'), out)


def test_excitation_trace_leaves_the_one_run_as_it_is(simulated):
    stream = read_csv(simulated[('tracking', 'rich')])
    plain, traced = Session(Identifier('tracking')), Session(Identifier('tracking'))
    values = stream.columns(plain.identifier.signal_names)
    h1 = plain.feed_batch(stream.ns, values).history
    trace = ExcitationTrace.attach(traced, len(stream), checks=37)
    h2 = traced.feed_batch(stream.ns, values).history
    for a, b in ((h1.t, h2.t), (h1.theta, h2.theta), (h1.errors, h2.errors)):
        assert np.array_equal(a, b)
    exc = trace.result()
    # Readings about every total/37 samples, at the guard's chunk ends, and one at the end.
    assert 30 <= exc.t.shape[0] <= 40 and exc.t[-1] == h2.t[-1]
    assert np.all(np.diff(exc.t) > 0)
    assert exc.relative.shape == (exc.t.shape[0], 6) and np.all(exc.relative[:, -1] == 1.0)
    assert not exc.unidentifiable[-1].any()        # the rich input excites every parameter


def test_report_from_result_bag_and_history_csv(simulated, tmp_path, capsys):
    data = simulated[('corrector', 'paper')]
    res = identify_json(capsys, data, '--model', 'corrector', '--out-bag', tmp_path / 'res',
                        '--out-csv', tmp_path / 'hist.csv', '--no-noise-check')
    for src, signals in ((tmp_path / 'res', True), (tmp_path / 'hist.csv', False)):
        out = tmp_path / ('r_' + src.stem)
        rc, io = make_report(capsys, src, '--model', 'corrector', '--out', out)
        assert rc == 0, io.err
        page = check_page(out)
        got = json.loads((out / 'summary.json').read_text())
        assert got['excitation'] is None
        assert set(got['identifiable'].values()) == {None}       # not judged, and says so
        recorded = ('system', 'model', 'samples', 't_end', 'estimates', 'parameters', 'law',
                    'prediction_error_rms')
        assert {k: got[k] for k in recorded} == {k: res[k] for k in recorded}   # not rerun
        if signals:
            assert got['relative_errors'] == res['relative_errors']
        shown, drawn = figure_keys(page)
        assert 'excitation' in shown - drawn
        assert ({'phase', 'density'} <= drawn) == signals
        assert 'not judged' in (out / 'index.html').read_text()


def _bad_inputs(tmp_path, simulated):
    empty = tmp_path / 'empty.csv'
    empty.write_text('t,g,g1,x,x1,y,y1\n')
    short = tmp_path / 'short.csv'
    stream = read_csv(simulated[('tracking', 'rich')])
    keep = stream.t < 20.0
    write_csv(short, SampleStream(stream.t[keep], stream.names, stream.values[keep]))
    afile = tmp_path / 'afile'
    afile.write_text('x')
    bag = ROOT / 'bags' / 'tracking_paper'
    return {
        'empty run': ([empty, '--out', tmp_path / 'o1'], 'empty.csv: 0 data rows'),
        'shorter than the window': ([short, '--out', tmp_path / 'o2'],
                                    'shorter than the excitation window'),
        'no sample topic': ([bag, '--topic', 'joints', '--out', tmp_path / 'o3'],
                            "no topic '/joints'"),
        'out is a file': ([bag, '--out', afile], 'exists and is not a folder'),
        'out under a file': ([bag, '--out', afile / 'sub'], 'cannot write'),
    }


@pytest.mark.parametrize('case', ['empty run', 'shorter than the window', 'no sample topic',
                                  'out is a file', 'out under a file'])
def test_bad_input_gives_one_line_and_status_2(case, simulated, tmp_path, capsys):
    argv, expected = _bad_inputs(tmp_path, simulated)[case]
    rc, io = make_report(capsys, *argv, '--model', 'tracking')
    assert rc == 2
    lines = io.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('tcs-report: error: '), io.err
    assert expected in lines[0]
    assert not (tmp_path / 'o1').exists() and not (tmp_path / 'o2').exists()


def test_lost_samples_are_reported_as_gaps():
    t = np.arange(0.0, 100.0, 0.01)
    assert stamp_gaps(t) is None
    gappy = np.delete(t, np.arange(3000, 3050))     # half a second lost after t = 29.99 s
    text = stamp_gaps(gappy)
    assert text.startswith('1 gaps in the sample stamps') and 'after t=29.99 s' in text
    res = {'model': 'm', 'system': 's', 'samples': 1, 't_end': 1.0, 'parameters': {},
           'estimates': {}, 'parameters_identifiable': {}, 'identifiable': {},
           'prediction_error_rms': {}, 'settled': {}, 'excitation': None}
    assert text in page(res, [], 'x.csv', 'samples', problems=[text])


def test_demo_offline_report(tmp_path, capsys, monkeypatch):
    calls = []
    feed = Session.feed_batch

    def counted(self, *a, **k):
        calls.append(1)
        return feed(self, *a, **k)
    monkeypatch.setattr(Session, 'feed_batch', counted)
    rc = demo.main(['--offline', '--system', 'tracking', '--duration', '120', '--rate', '50',
                    '--report', str(tmp_path / 'demo')])
    io = capsys.readouterr()
    assert rc == 0, io.err
    assert len(calls) == 1            # one identification, shared by the table and the report
    page = check_page(tmp_path / 'demo')
    assert ALWAYS | {'phase', 'density'} <= figure_keys(page)[1]
    res = json.loads((tmp_path / 'demo' / 'summary.json').read_text())
    assert res['true_parameters']['k'] == 5.0 and res['samples'] == 6001
    for name in res['parameters']:   # the printed table's trusted column, per parameter
        label = 'yes' if res['trusted'][name] else 'n/a (%s)' % res['reasons'][name]
        assert any(line.split()[:1] == [name] and line.rstrip().endswith(label)
                   for line in io.out.splitlines()), (name, label)


def test_figures_from_plain_arrays(tmp_path):
    t = np.linspace(0.0, 100.0, 50001)
    y = np.sin(t)[:, None] * np.array([1.0, 2.0])
    y[20000] = [9.0, -9.0]                          # a spike decimation must keep
    td, yd = F.decimate(t, y, points=500)
    assert td.shape[0] < 3000 and yd.max(axis=0)[0] == 9.0 and yd.min(axis=0)[1] == -9.0
    assert np.all(np.diff(td) > 0)
    mask = np.array([False, True, True, False, True])
    assert F.intervals(np.arange(5.0), mask) == [(0.0, 2.0), (3.0, 4.0)]
    tt, top = F.envelope(t, np.abs(y[:, 0]), points=100)
    assert top.max() == 9.0 and tt.shape[0] <= 101
    figs = [
        F.parameter_adaptation(t, y, ['a', 'b'], truth=[1.0, None], units=['1/s', None],
                               std=np.full_like(y, 0.1), checks=t[::5000],
                               unidentifiable=np.zeros((11, 2), bool), warmup=10.0),
        F.parameter_adaptation(t, y, ['a', 'b'], std=np.full((11, 2), 0.1), std_t=t[::5000],
                               unjudged=True, unsettled=[True, False], settle_window=20.0),
        F.prediction_errors(t, y, ['1', '2']),
        F.secants([{'u': y[:, 0], 'y': y[:, 1], 'intercept': 0.0, 'slope': 2.0},
                   {'u': y[:, 1], 'y': y[:, 0], 'intercept': 0.1, 'slope': 0.5}],
                  verdict='antisymmetric', delta=0.2),
        F.phase_portraits([y[:, 0], y[:, 1]], y[:, 0], ['u1', 'u2'], 'y'),
        F.density(y[:, 0], y[:, 1], y[:, 0], ['a', 'b', 'c']),
        F.adjustment_loop(t, y, y, ['a', 'b']),
        F.lyapunov(t, {'V_e': y[:, 0] ** 2}, {'V_e': 1.0 + 0 * t}),
        F.excitation(t[::5000], np.tile([1e-6, 1.0], (11, 1)), 1e-4,
                     unidentifiable=np.ones((11, 2), bool), names=['a', 'b']),
    ]
    for i, fig in enumerate(figs):
        path = tmp_path / ('f%d.png' % i)
        size = F.save(fig, str(path))
        assert png_size(path) == size and size[0] == 1000


def test_analysis_figures_and_table_from_tcs_analyze(capsys, paper_report):
    bag = ROOT / 'bags' / 'tracking_paper'
    rc, _, stderr, out = paper_report
    assert rc == 0, stderr
    page = check_page(out)
    assert {'secants', 'lyapunov'} <= figure_keys(page)[1]
    assert analyze.main([str(bag), '--model', 'tracking', '--json', '--quiet']) == 0
    expected = json.loads(capsys.readouterr().out)
    got = json.loads((out / 'analysis.json').read_text())
    assert got['cross_connection'] == expected['cross_connection']
    assert got['summary'] == expected['summary']
    verdict = expected['cross_connection']['verdict']
    assert verdict == 'antisymmetric'
    assert 'Secant test (18) of the cross-connection: <b>%s</b>' % verdict in (
        out / 'index.html').read_text()


def test_foreign_bag_with_wall_clock_stamps_and_other_names(simulated, tmp_path, capsys):
    stream = read_csv(simulated[('tracking', 'rich')])
    names = ['cmd_az', 'cmd_el', 'amp_az', 'amp_el', 'pos_az', 'pos_el']
    write_bag(tmp_path / 'foreign', {'robot/joints': SampleStream(stream.t + 1.79e9, names,
                                                                  stream.values)})
    maps = sum((['--map', '%s=%s' % (m, d)] for m, d in zip(stream.names, names)), [])
    out = tmp_path / 'r'
    rc, io = make_report(capsys, tmp_path / 'foreign', '--model', 'tracking', '--topic',
                         'robot/joints', *maps, '--out', out, '--no-noise-check')
    assert rc == 0, io.err
    page = check_page(out)
    assert ALWAYS | {'phase', 'density'} <= figure_keys(page)[1]
    res = identify_json(capsys, tmp_path / 'foreign', '--model', 'tracking', '--topic',
                        'robot/joints', *maps, '--no-noise-check')
    check_numbers(page, res, out)
    assert res['samples'] == len(stream)
    data = collect(report.build_parser().parse_args(
        [str(tmp_path / 'foreign'), '--model', 'tracking', '--topic', 'robot/joints', *maps,
         '--out', str(out), '--quiet', '--no-noise-check']))
    offset, label = clock(data)
    assert offset == 0.0 and data.origin == 1.79e9 and 'from stamp 1790000000 s' in label
    assert data.history.t[0] == 0.0


def test_demo_live_report(tmp_path, capsys):
    """Two nodes and a recorder; the report, or (samples lost) a clear refusal."""
    out = tmp_path / 'live'
    rc = demo.main(['--duration', '60', '--time-scale', '10', '--report', str(out)])
    io = capsys.readouterr()
    if rc == 1:                      # a machine too busy for the recorder: said, no report
        assert 'the recorder kept' in io.err and not (out / 'index.html').exists()
        return
    assert rc == 0, io.err
    page = check_page(out)
    assert ALWAYS | {'phase', 'density'} <= figure_keys(page)[1]
    res = json.loads((out / 'summary.json').read_text())
    assert res['samples'] == 6001 and res['true_parameters']['k'] == 5.0


def test_model_parameter_figures_and_density_caption(simulated, tmp_path, capsys):
    # Issue 23: the paper's Figs 3 and 11 plot model parameters over time (ahat_py, the
    # thetas of (41)); Fig. 8's r = 0.94 is a fit of mu2, which its caption must say.
    out = tmp_path / 'r'
    rc, io = make_report(capsys, simulated[('corrector', 'paper')], '--model', 'corrector',
                         '--out', out, '--no-noise-check')
    assert rc == 0, io.err
    page = check_page(out)
    assert {'model_39.png', 'model_40.png', 'model_41.png'} <= {i['src'] for i in page.images}
    text = (out / 'index.html').read_text().replace('&#x27;', "'")
    assert 'The model parameters of (41) (alphahat_01, alphahat_px6, alphahat_pu)' in text
    assert "the paper's Fig. 11" in text
    # beside the physical ones: each model figure follows its equation's physical figure
    order = [f for f in page.figures if f.startswith(('adaptation_', 'model_'))]
    assert order == ['adaptation_39', 'model_39', 'adaptation_40', 'model_40',
                     'adaptation_41', 'model_41']
    assert mu2_note({'mu2': 2.7}) in text
    assert '0.997 / 0.977 / 0.940 / 0.884 / 0.654 for mu2 = 0 / 1.5 / 2.7 / 4 / 8' in \
        mu2_note(None)
    # the tracking system's (36.2) figure plots ahat_py
    data = collect(report.build_parser().parse_args(
        [str(simulated[('tracking', 'rich')]), '--model', 'tracking', '--out',
         str(tmp_path / 'x'), '--quiet', '--no-noise-check']))
    draw = {e.key: d for e, d in plan(data)}
    fig = draw['model_36_2']()
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels == ['ahat_y', 'ahat_py', 'ahat_theta', 'ahat_upsilon']


def test_density_caption_states_the_mu2_choice():
    # the figures the caption quotes, recomputed: r(x1, x2) on the paper's input per mu2
    from tcs_identifier.core.plants import make_plant, simulate as run
    for mu2, quoted in MU2_SENSITIVITY:
        plant = make_plant('corrector', {'mu2': mu2})
        t, v = run(plant, 1000.0, 20.0)
        s = dict(zip(plant.signal_names, v.T))
        keep = t >= 50.0
        r = np.corrcoef(s['x1'][keep], s['x2'][keep])[0, 1]
        assert r == pytest.approx(quoted, abs=0.0015), mu2
    assert dict(MU2_SENSITIVITY)[2.7] == 0.940
    from tcs_identifier.core.plants import CORRECTOR_DEFAULTS
    assert CORRECTOR_DEFAULTS['mu2'] == 2.7 and 'mu2 = 2.7' in mu2_note(None)


def span_x(patch):
    """Return the x range of an axvspan patch (matplotlib 3.7: a Polygon; newer: a Rectangle)."""
    x = patch.get_patch_transform().transform(patch.get_path().vertices)[:, 0]
    return round(float(x.min()), 9), round(float(x.max()), 9)


def test_excitation_scale_is_shaded_in_three_shades():
    # not excited: red; weakly excited: pale red; excited: no shading (docs/report.md)
    t = np.linspace(0.0, 100.0, 1001)
    checks = np.linspace(0.0, 100.0, 11)
    levels = np.array([0, 0, 0, 1, 1, 1, 2, 2, 2, 2, 2])[:, None]
    fig = F.parameter_adaptation(t, np.sin(t)[:, None], ['a'], checks=checks, levels=levels)
    spans = [(round(p.get_alpha(), 2), *span_x(p)) for p in fig.axes[0].patches]
    assert sorted(spans) == [(0.06, 20.0, 50.0), (0.18, 0.0, 20.0)]
    labels = [h.get_label() for h in fig.legends[0].legend_handles]
    assert 'not excited (not identifiable)' in labels
    assert 'weakly excited (not identifiable yet)' in labels
    exc = F.excitation(checks, np.tile([1e-5, 1.0], (11, 1)), 1e-4, names=['a'],
                       unidentifiable=levels < 2, levels=levels,
                       weak_threshold=np.full(11, 2e-6))
    bars = exc.axes[1].collections
    assert sorted(round(b.get_alpha(), 2) for b in bars) == [0.2, 0.59]
    assert any(line.get_label().startswith('weakly excited above') for line in
               exc.axes[0].get_lines())
