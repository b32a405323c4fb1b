# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The offline commands on bad data, as a user runs them (docs/bad_input.md, issue 9's last rows).

tcs-report and ``tcs-demo --offline --report`` on the one sample path (the same trust
labels as ``tcs-identify --json``), tcs-analyze with tcs-identify's preflight, outputs
that are never half written nor written over an input, and the cases a demanding user
tried: a gain too small to converge, settings that cannot run.  The rule everywhere:
every physical parameter more than 5 % off has ``trusted: false`` with a reason, or the
command stops with one error line and exit status 2; no traceback; no file changed.
"""

import hashlib
import json
from pathlib import Path
import subprocess
import sys

import pytest

from tcs_identifier.cli import analyze, demo, identify, model as model_cli, report
from tcs_identifier.cli import simulate as simulate_cli
from tcs_identifier.data import DataError, SampleStream, write_bag, write_csv

TRUTH = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}
ROOT = Path(__file__).resolve().parents[1]
MODEL = ROOT / 'config' / 'models' / 'tracking.yaml'


def write(path, t, names, v, meta=True):
    write_csv(path, SampleStream(t, names, v, meta={'system': 'tracking', 'parameters': TRUTH}
                                 if meta else {}))
    return path


def digest(path):
    """Return a hash of a file, or of every file (names and bytes) under a folder."""
    path = Path(path)
    h = hashlib.sha256()
    for p in sorted([path] if path.is_file() else path.rglob('*')):
        if p.is_file():
            h.update(str(p.relative_to(path.parent)).encode() + p.read_bytes())
    return h.hexdigest()


def command(capsys, main, *argv):
    """Run a command's main in this process; return status, stdout, stderr lines."""
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert 'Traceback' not in err
    return status, out, err.strip().splitlines()


def one_line(status, err, prog, *words):
    assert status == 2, err
    assert len(err) == 1 and err[0].startswith('%s: error: ' % prog), err
    for w in words:
        assert w in err[0], err[0]


def assert_rule(res):
    for k, truth in TRUTH.items():
        v = res['parameters'][k]
        if v is None or abs(v - truth) > 0.05 * abs(truth):
            assert res['trusted'][k] is False and res['reasons'][k], (k, v)


def model_file(tmp_path, old, new):
    text = MODEL.read_text()
    assert old in text
    path = tmp_path / 'm.yaml'
    path.write_text(text.replace(old, new))
    return path


# -- tcs-report and tcs-demo --offline --report: the one sample path --------------------------

def report_and_identify(capsys, tmp_path, data, *args):
    """Return (tcs-identify --json, tcs-report's summary.json, the report's index.html)."""
    status, out, err = command(capsys, identify.main, data, '--json', '--quiet',
                               '--no-noise-check', *args)
    assert status == 0, err
    res = json.loads(out)
    rep = tmp_path / 'report'
    rep.mkdir()
    (rep / 'index.html').write_text('an earlier report')      # replaced as a whole file
    status, out, err = command(capsys, report.main, data, '--out', rep, '--json', '--quiet',
                               '--no-noise-check', *args)
    assert status == 0, err
    assert json.loads(out) == json.loads((rep / 'summary.json').read_text())
    assert not [p for p in tmp_path.iterdir() if p.name.startswith('.')]   # no temporary
    return res, json.loads(out), (rep / 'index.html').read_text()


def test_report_agrees_with_identify_after_a_clock_jump(tmp_path, capsys, run300):
    t, names, v = run300
    t, v = t[:12001].copy(), v[:12001]
    t[t >= 80.0] += 3600.0              # 40 s of data after the jump: not enough for a result
    res, got, page = report_and_identify(capsys, tmp_path, write(tmp_path / 'j.csv', t, names,
                                                                 v))
    assert got == res                   # trusted, reasons, disturbances and every number
    assert res['disturbances']['gaps'] == 1 and not any(res['trusted'].values())
    assert_rule(res)
    why = res['reasons']['k']
    assert why.startswith('gap at t=3680 s: filters restarted, not enough data since')
    assert page.count('n/a (%s)' % why) == len(res['trusted'])       # every table row says so
    assert '1 gap(s) in the sample stamps' in page


def test_report_analyses_the_longest_continuous_part(tmp_path, capsys, run300):
    """The report's analysis cuts at a gap as tcs-analyze does (core.analysis.analyze)."""
    t, names, v = run300
    t = t.copy()
    t[t >= 250.0] += 3600.0
    data = write(tmp_path / 'j.csv', t, names, v)
    status, out, err = command(capsys, analyze.main, data, '--json', '--quiet')
    assert status == 0, err
    alone = json.loads(out)
    rep = tmp_path / 'report'
    status, _, err = command(capsys, report.main, data, '--out', rep, '--quiet',
                             '--no-noise-check')
    assert status == 0, err
    got = json.loads((rep / 'analysis.json').read_text())
    assert got['warnings'][0].startswith('the record has 1 gap(s) in its stamps')
    assert got['warnings'][0] == alone['warnings'][0]
    assert got['window'] == alone['window'] and got['window']['t1'] < 250.0
    assert got['excitation_constancy'] == alone['excitation_constancy']
    assert 'analysed its longest continuous part' in (rep / 'index.html').read_text()


def test_report_agrees_with_identify_when_the_law_diverges(tmp_path, capsys, run300):
    t, names, v = run300
    path = write(tmp_path / 'n.csv', t[:12001], names, v[:12001])
    model = model_file(tmp_path, 'gain_scaling: power\n  power_window: 20.0',
                       'gain_scaling: none\n  power_window: 20.0')
    res, got, page = report_and_identify(capsys, tmp_path, path, '--model', model,
                                         '--gamma', '5000')
    assert got == res
    assert res['disturbances']['diverged'] is not None
    assert all(r.startswith('diverged at t=') for r in res['reasons'].values())
    assert 'n/a (%s)' % res['reasons']['a_x'] in page and 'DIVERGED' in page


def test_report_refuses_a_gain_that_can_only_diverge(tmp_path, capsys, run300):
    t, names, v = run300
    path = write(tmp_path / 'g.csv', t[:6001], names, v[:6001])
    status, _, err = command(capsys, report.main, path, '--out', tmp_path / 'r',
                             '--gamma', '1000', '--quiet')
    one_line(status, err, 'tcs-report', 'gamma of ahat_y = 1000', 'can only diverge')
    assert not (tmp_path / 'r').exists()


# -- tcs-analyze: tcs-identify's preflight ----------------------------------------------------

def test_analyze_time_unit(tmp_path, capsys, run300):
    t, names, v = run300
    secs = write(tmp_path / 's.csv', t, names, v)
    ms = write(tmp_path / 'ms.csv', t * 1000.0, names, v)
    status, _, err = command(capsys, analyze.main, ms, '--json', '--quiet')
    one_line(status, err, 'tcs-analyze', 'are the stamps in ms? then give --time-unit ms')
    status, out_ms, err = command(capsys, analyze.main, ms, '--time-unit', 'ms', '--json',
                                  '--quiet')
    assert status == 0, err
    status, out_s, err = command(capsys, analyze.main, secs, '--json', '--quiet')
    assert status == 0, err
    assert out_ms == out_s               # through integer ns: the very same stamps
    r = subprocess.run([sys.executable, '-m', 'tcs_identifier.cli.analyze', str(ms)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and 'Traceback' not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and '--time-unit ms' in r.stderr


def test_time_unit_ms_on_wall_clock_stamps_is_exact(tmp_path, capsys, run300):
    """Wall-clock stamps in ms keep their nanoseconds (a bag holds them as integers)."""
    import numpy as np
    t, names, v = run300
    n = 2001
    ns = 1_765_432_100 * 10**9 + np.arange(n, dtype=np.int64) * 10_000_000
    bag = tmp_path / 'bag'
    meta = {'system': 'tracking', 'parameters': TRUTH}
    write_bag(bag, SampleStream(ns / 1e9, names, v[:n], meta=meta, stamps_ns=ns))
    ms = write(tmp_path / 'ms.csv', (ns // 10**6).astype(float), names, v[:n])
    outs = []
    for argv in ([bag], [ms, '--time-unit', 'ms']):
        status, out, err = command(capsys, identify.main, *argv, '--json', '--quiet',
                                   '--no-noise-check')
        assert status == 0, err
        outs.append(json.loads(out))
    assert outs[0] == outs[1]


def test_analyze_refuses_gains_that_can_only_diverge(tmp_path, capsys, run300):
    t, names, v = run300
    path = write(tmp_path / 'p.csv', t, names, v)
    model = model_file(tmp_path, 'power_window: 20.0', 'power_window: 0.1')
    status, _, err = command(capsys, analyze.main, path, '--model', model, '--quiet')
    one_line(status, err, 'tcs-analyze', 'law.power_window')
    slow = write(tmp_path / 'ten.csv', t[::10], names, v[::10])        # 10 Hz: gamma 3 > 1.8
    status, _, err = command(capsys, analyze.main, slow, '--quiet')
    one_line(status, err, 'tcs-analyze', 'gamma of ahat_y = 3', 'can only diverge')
    status, _, err = command(capsys, analyze.main, path, '--gap-factor', '1', '--quiet')
    one_line(status, err, 'tcs-analyze', '--gap-factor must be a number > 1.5')


def test_analyze_record_with_a_gap(tmp_path, capsys, run300):
    t, names, v = run300
    t = t.copy()
    t[t >= 250.0] += 3600.0
    status, out, err = command(capsys, analyze.main, write(tmp_path / 'j.csv', t, names, v),
                               '--json', '--quiet')
    assert status == 0, err
    res = json.loads(out)
    assert res['warnings'][0].startswith('the record has 1 gap(s) in its stamps')
    assert res['window']['t1'] < 250.0             # no window across the hour of pause
    # Rich input: (8) holds for P of both equations (across the gap it failed: alpha_min 0).
    assert all(e['holds'] for e in res['excitation_constancy']['generalised_inputs'].values())
    keep = (t < 30.0) | (t >= 35.0)
    short = write(tmp_path / 'd.csv', t[keep & (t <= 60.0)], names, v[keep & (t <= 60.0)])
    status, _, err = command(capsys, analyze.main, short, '--quiet')
    one_line(status, err, 'tcs-analyze', 'less than one window', 'the record has 1 gap(s)')


# -- configuration a user chose --------------------------------------------------------------

@pytest.mark.parametrize('gamma', ['1e-4', '1e-9'])
def test_gain_too_small_to_converge_is_not_trusted(tmp_path, capsys, run300, gamma):
    """Estimates stuck far off stand still: 'settled' alone trusted a_y 75 % off."""
    t, names, v = run300
    status, out, err = command(capsys, identify.main, write(tmp_path / 's.csv', t, names, v),
                               '--gamma', gamma, '--json', '--quiet', '--no-noise-check')
    assert status == 0, err
    res = json.loads(out)
    assert_rule(res)
    assert not any(res['trusted'].values())
    assert ('does not fit the data: the prediction error of its equations is a smooth misfit '
            'over 5 % of their outputs') in res['reasons']['a_y']
    assert res['prediction_error_misfit']['36.2'] > 0.05


def test_converged_run_fits(tmp_path, capsys, run300):
    t, names, v = run300
    status, out, err = command(capsys, identify.main, write(tmp_path / 'c.csv', t, names, v),
                               '--json', '--quiet', '--no-noise-check')
    res = json.loads(out)
    assert status == 0 and all(res['trusted'].values()), res['reasons']
    assert all(m < 0.01 for m in res['prediction_error_misfit'].values())


def test_gap_factor_below_the_lost_factor(tmp_path, capsys, run300):
    t, names, v = run300
    status, _, err = command(capsys, identify.main, write(tmp_path / 'c.csv', t[:300], names,
                                                          v[:300]), '--gap-factor', '1')
    one_line(status, err, 'tcs-identify', '--gap-factor must be a number > 1.5, got 1.0')


@pytest.mark.parametrize('args, words', [
    (['--rate', '1'], ['--rate 1: sample period 1 s is too long for this model']),
    (['--rate', '5'], ['gamma of ahat_y = 3 is too large', 'can only diverge']),
    (['--duration', '0'], ['--duration must be > 0']),
    (['--rate', '0'], ['--rate must be > 0']),
    (['--duration', 'inf'], ['duration must be a finite number']),
    (['--noise', 'nan'], ['noise std must be a finite number']),
    (['--duration', '1e12'], ['1e+14 samples', 'at most 1e+08']),
])
def test_demo_offline_refuses_runs_it_cannot_make(tmp_path, capsys, args, words):
    old = tmp_path / 'old'
    old.mkdir()
    (old / 'index.html').write_text('an earlier report')
    before = digest(old)
    status, out, err = command(capsys, demo.main, '--offline', *args, '--report', old)
    one_line(status, err, 'tcs-demo', *words)
    assert out == '' and digest(old) == before


def test_simulate_refuses_a_run_too_large(tmp_path, capsys):
    status, _, err = command(capsys, simulate_cli.run, 'tracking', '--duration', '1e12', '-o',
                             tmp_path / 'x.csv', '--quiet')
    one_line(status, err, 'tcs-simulate', 'more than a run can hold in memory')


# -- files: never half written, never over an input ------------------------------------------

class Boom(RuntimeError):
    pass


@pytest.mark.parametrize('error', [Boom, KeyboardInterrupt])
def test_failing_bag_writes_leave_nothing(tmp_path, capsys, run300, monkeypatch, error):
    from tcs_identifier.data import bagwriter
    t, names, v = run300
    path = write(tmp_path / 'in.csv', t[:3001], names, v[:3001])
    written = []

    def fail(self, topic, stamp, raw):
        written.append(1)
        if len(written) > 100:
            raise error('disk full')
        return write_one(self, topic, stamp, raw)
    write_one = bagwriter.BagWriter.write
    monkeypatch.setattr(bagwriter.BagWriter, 'write', fail)
    with pytest.raises((Boom, KeyboardInterrupt)):
        identify.run(identify.build_parser().parse_args(
            [str(path), '--out-bag', str(tmp_path / 'res'), '--quiet', '--no-noise-check']))
    written.clear()
    with pytest.raises((DataError, KeyboardInterrupt)):     # the bag writer says why
        write_bag(tmp_path / 'samples', SampleStream(t[:3001], names, v[:3001]))
    capsys.readouterr()
    assert sorted(p.name for p in tmp_path.iterdir()) == ['in.csv']   # no bag, no temporary


def test_result_bag_is_renamed_whole_and_named_as_recorded(tmp_path, capsys, run300):
    t, names, v = run300
    path = write(tmp_path / 'in.csv', t[:3001], names, v[:3001])
    status, _, err = command(capsys, identify.main, path, '--out-bag', tmp_path / 'res',
                             '--quiet', '--no-noise-check')
    assert status == 0, err
    assert sorted(p.name for p in tmp_path.iterdir()) == ['in.csv', 'res']
    assert sorted(p.name for p in (tmp_path / 'res').iterdir()) == ['metadata.yaml',
                                                                    'res.mcap']
    assert 'res.mcap' in (tmp_path / 'res' / 'metadata.yaml').read_text()


def test_failing_report_leaves_the_earlier_report(tmp_path, capsys, run300, monkeypatch):
    t, names, v = run300
    out = tmp_path / 'rep'
    out.mkdir()
    for name in ('index.html', 'summary.json', 'errors.png'):
        (out / name).write_text('the earlier report: %s' % name)
    before = digest(out)
    ms = write(tmp_path / 'ms.csv', t[:6001] * 1000.0, names, v[:6001])
    status, _, err = command(capsys, report.main, ms, '--out', out, '--quiet')
    one_line(status, err, 'tcs-report', '--time-unit ms')
    assert digest(out) == before
    from tcs_identifier.report import compose

    def broken(data, folder, *a, **k):       # a figure written, then the disk is full
        (Path(folder) / 'errors.png').write_text('half a figure')
        raise OSError(28, 'No space left on device')
    monkeypatch.setattr(compose, 'write_figures', broken)
    good = write(tmp_path / 'good.csv', t[:6001], names, v[:6001])
    status, _, err = command(capsys, report.main, good, '--out', out, '--quiet',
                             '--no-noise-check')
    one_line(status, err, 'tcs-report', 'No space left on device')
    assert digest(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ['good.csv', 'ms.csv', 'rep']


def test_outputs_over_inputs_are_refused(tmp_path, capsys, run300):
    t, names, v = run300
    data = write(tmp_path / 'd.csv', t[:3001], names, v[:3001])
    bag = tmp_path / 'bag'
    write_bag(bag, SampleStream(t[:3001], names, v[:3001], meta={'system': 'tracking'}))
    config = tmp_path / 'c.yaml'
    config.write_text('system: tracking\nduration: 10\n')
    system = tmp_path / 'sys.yaml'
    system.write_text((ROOT / 'config' / 'systems' / 'two_layer.yaml').read_text())
    saved = tmp_path / 'saved.yaml'
    assert command(capsys, identify.main, data, '--save', saved, '--quiet',
                   '--no-noise-check')[0] == 0
    files = [data, bag, config, system, saved]
    before = [digest(f) for f in files]
    cases = [
        (identify.main, [data, '--save', data], 'tcs-identify', '--save'),
        (identify.main, [data, '--initial', saved, '--save', saved], 'tcs-identify', '--save'),
        (identify.main, [bag / 'bag.mcap', '--out-csv', bag / 'r.csv'], 'tcs-identify',
         '--out-csv'),
        (identify.main, [bag, '--out-bag', bag], 'tcs-identify', '--out-bag'),
        (report.main, [bag, '--out', bag], 'tcs-report', '--out'),
        (report.main, [bag, '--out', bag / 'rep'], 'tcs-report', '--out'),
        (simulate_cli.run, ['--config', config, '-o', config], 'tcs-simulate', '--output'),
        (model_cli.main, ['generate', system, '-o', system, '--force'], 'tcs-model',
         '--output'),
    ]
    for main, argv, prog, option in cases:
        status, _, err = command(capsys, main, *argv)
        one_line(status, err, prog, option, 'is also an input of this command')
    assert [digest(f) for f in files] == before


def test_report_of_a_result_history_says_not_judged(tmp_path, capsys, run300):
    t, names, v = run300
    data = write(tmp_path / 'd.csv', t[:12001], names, v[:12001])    # past warm-up + window
    hist = tmp_path / 'hist.csv'
    assert command(capsys, identify.main, data, '--out-csv', hist, '--quiet',
                   '--no-noise-check')[0] == 0
    status, out, err = command(capsys, report.main, hist, '--model', 'tracking', '--out',
                               tmp_path / 'r', '--json', '--quiet')
    assert status == 0, err
    res = json.loads(out)
    assert not any(res['trusted'].values())
    assert set(res['reasons'].values()) == {'excitation not judged (a recorded history '
                                            'holds no regressors)'}
