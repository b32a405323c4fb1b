# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Bad input through the commands, as a user runs them (docs/bad_input.md, offline rows).

The rule checked everywhere: every physical parameter more than 5 % off its true value
has ``trusted: false`` (or is null), or the command stops with one error line and exit
status 2; a run without any estimate says why; no traceback; no file changed.
"""

import json
import os
from pathlib import Path
import subprocess
import sys
import time

import pytest

from tcs_identifier.cli import identify, simulate as simulate_cli
from tcs_identifier.data import SampleStream, write_csv

TRUTH = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}
MODEL = Path(__file__).resolve().parents[1] / 'config' / 'models' / 'tracking.yaml'


def write(path, t, names, v, meta=None):
    meta = {'system': 'tracking', 'parameters': TRUTH} if meta is None else meta
    write_csv(path, SampleStream(t, names, v, meta=meta))
    return path


def identify_json(capsys, *args):
    """Run tcs-identify in this process; return status, result (or None), stderr lines."""
    status = identify.main([str(a) for a in args] + ['--json', '--quiet'])
    out, err = capsys.readouterr()
    assert 'Traceback' not in err
    return status, (json.loads(out) if out.strip() else None), err.strip().splitlines()


def assert_rule(status, res, err):
    """Check the rule of the module docstring."""
    if status == 2 and res is None:
        assert len(err) == 1 and err[0].startswith('tcs-identify: error: '), err
        return
    assert res is not None, err
    for k, truth in TRUTH.items():
        v = res['parameters'][k]
        if v is None or abs(v - truth) > 0.05 * abs(truth):
            assert res['trusted'][k] is False, (k, v)
            assert res['reasons'][k]


def one_error(status, res, err, *words):
    assert status == 2 and res is None
    assert len(err) == 1 and err[0].startswith('tcs-identify: error: '), err
    for w in words:
        assert w in err[0], err[0]


# -- stamps --------------------------------------------------------------------------------

@pytest.mark.parametrize('at', [30.0, 150.0, 270.0])
@pytest.mark.parametrize('jump', [3600.0, 86400.0])
def test_pause_or_clock_jump(tmp_path, capsys, run300, at, jump):
    t, names, v = run300
    t = t.copy()
    t[t >= at] += jump
    status, res, err = identify_json(capsys, write(tmp_path / 'j.csv', t, names, v))
    assert status == 0, err
    assert_rule(status, res, err)
    assert res['disturbances']['gaps'] == 1
    for k, truth in TRUTH.items():
        assert abs(res['parameters'][k] - truth) < 0.05 * truth   # no 1e11 .. 1e15
    if 300.0 - at < 70.0:
        assert not any(res['trusted'].values())
        assert res['reasons']['k'].startswith('gap at t=%g s: filters restarted, not enough '
                                              'data since' % (at + jump))
    else:
        assert all(res['trusted'].values())


def test_dropout_in_a_60_s_run(tmp_path, capsys, run300):
    t, names, v = run300
    keep = (t <= 60.0) & ((t < 30.0) | (t >= 35.0))
    status, res, err = identify_json(capsys, write(tmp_path / 'd.csv', t[keep], names, v[keep]))
    assert_rule(status, res, err)
    assert not any(res['trusted'].values())


def test_one_sample_says_why(tmp_path, capsys):
    path = tmp_path / 'one.csv'
    path.write_text('t,g,g1,x,x1,y,y1\n0.0,0,0,0,0,0,0\n')
    status, res, err = identify_json(capsys, path, '--model', 'tracking')
    one_error(status, res, err, 'need at least 2 samples')


@pytest.mark.parametrize('seconds', [0.01, 10.0, 60.0])
def test_short_runs_say_warming_up(tmp_path, capsys, run300, seconds):
    t, names, v = run300
    n = int(round(seconds * 100)) + 1
    status, res, err = identify_json(capsys, write(tmp_path / 's.csv', t[:n], names, v[:n]))
    assert status == 0
    assert_rule(status, res, err)
    assert not any(res['trusted'].values())
    assert all(r.startswith('warming up: ') for r in res['reasons'].values())


@pytest.mark.parametrize('unit,factor', [('ms', 1e3), ('ns', 1e9)])
def test_time_column_in_ms_or_ns(tmp_path, capsys, run300, unit, factor):
    t, names, v = run300
    path = write(tmp_path / 'ms.csv', t * factor, names, v)
    status, res, err = identify_json(capsys, path)
    one_error(status, res, err, '--time-unit %s' % unit)
    status, res, err = identify_json(capsys, path, '--time-unit', unit)
    assert status == 0 and all(res['trusted'].values())
    for k, truth in TRUTH.items():
        assert res['parameters'][k] == pytest.approx(truth, rel=0.01)


# -- values --------------------------------------------------------------------------------

@pytest.mark.parametrize('value', [1e308, -1e13])
def test_values_beyond_the_range(tmp_path, capsys, run300, value):
    t, names, v = run300
    v = v.copy()
    v[100, 2] = value
    status, res, err = identify_json(capsys, write(tmp_path / 'v.csv', t, names, v))
    one_error(status, res, err, 'admissible range', names[2])


@pytest.mark.parametrize('meta', ['[1, 2, 3]', '{"a_x": "abc"}', '"x"'])
def test_recorded_parameters_of_the_wrong_shape(tmp_path, capsys, run300, meta):
    t, names, v = run300
    path = write(tmp_path / 'm.csv', t[:200], names, v[:200])
    text = path.read_text().replace('# parameters: %s' % json.dumps(TRUTH),
                                    '# parameters: %s' % meta)
    path.write_text(text)
    status, res, err = identify_json(capsys, path)
    one_error(status, res, err, 'parameters')


# -- configuration -------------------------------------------------------------------------

@pytest.mark.parametrize('gamma', ['1000', '300'])
def test_gains_that_can_only_diverge_are_refused(tmp_path, capsys, run300, gamma):
    t, names, v = run300
    path = write(tmp_path / 'g.csv', t, names, v)
    status, res, err = identify_json(capsys, path, '--gamma', gamma)
    one_error(status, res, err, 'can only diverge')


def model_file(tmp_path, old, new, name='m.yaml'):
    text = MODEL.read_text()
    assert old in text
    path = tmp_path / name
    path.write_text(text.replace(old, new))
    return path


def test_power_window_that_can_only_diverge(tmp_path, capsys, run300):
    t, names, v = run300
    path = write(tmp_path / 'p.csv', t, names, v)
    model = model_file(tmp_path, 'power_window: 20.0', 'power_window: 0.1')
    status, res, err = identify_json(capsys, path, '--model', model)
    one_error(status, res, err, 'power_window', 'can only diverge')


def test_unnormalised_gain_diverges_and_is_reported(tmp_path, capsys, run300):
    t, names, v = run300
    path = write(tmp_path / 'n.csv', t, names, v)
    model = model_file(tmp_path, 'gain_scaling: power\n  power_window: 20.0',
                       'gain_scaling: none\n  power_window: 20.0')
    status, res, err = identify_json(capsys, path, '--model', model, '--gamma', '5000')
    assert status == 0, err
    assert_rule(status, res, err)
    assert res['disturbances']['diverged'] is not None
    assert all(r.startswith('diverged at t=') for r in res['reasons'].values())
    assert all(x is None or abs(x) < 1e12 for x in res['estimates'].values())


@pytest.mark.parametrize('text', ['window: 1e300', 'window: 1.0e10'])
def test_windows_beyond_the_range(tmp_path, capsys, run300, text):
    t, names, v = run300
    path = write(tmp_path / 'w.csv', t[:300], names, v[:300])
    model = model_file(tmp_path, 'window: 50.0', text)
    status, res, err = identify_json(capsys, path, '--model', model)
    one_error(status, res, err, 'window', 'range')


# -- models --------------------------------------------------------------------------------

def bomb(indent):
    """Return 9 nested anchors: 10**9 elements once expanded (the billion laughs)."""
    rows = ['- &a0 [x, x, x, x, x, x, x, x, x, x]'] + [
        '- &a%d [%s]' % (i, ', '.join(['*a%d' % (i - 1)] * 10)) for i in range(1, 9)]
    return ''.join('\n' + ' ' * indent + r for r in rows)


@pytest.mark.parametrize('where', ['description', 'initial'])
def test_alias_bomb_in_a_model(tmp_path, capsys, run300, where):
    t, names, v = run300
    path = write(tmp_path / 'b.csv', t[:300], names, v[:300])
    lines = MODEL.read_text().splitlines()
    if where == 'description':
        i = lines.index('description: >-')
        lines[i:i + 3] = ['description:' + bomb(2)]
    else:
        lines[lines.index('initial: {}         # all estimates start at 0')] = (
            'initial:\n  ahat_x:' + bomb(4))
    model = tmp_path / 'bomb.yaml'
    model.write_text('\n'.join(lines) + '\n')
    start = time.monotonic()
    status, res, err = identify_json(capsys, path, '--model', model)
    assert time.monotonic() - start < 10.0
    one_error(status, res, err, 'alias')


def test_model_file_not_utf8(tmp_path, capsys, run300):
    t, names, v = run300
    path = write(tmp_path / 'u.csv', t[:300], names, v[:300])
    model = tmp_path / 'latin.yaml'
    model.write_bytes(MODEL.read_text().replace('Two-channel', 'Zw\xf6lf').encode('latin-1'))
    status, res, err = identify_json(capsys, path, '--model', model)
    one_error(status, res, err, 'not UTF-8')


@pytest.mark.parametrize('expr', ['-' * 10000 + 'x', ' + '.join(['x'] * 100000)])
def test_huge_expressions(tmp_path, capsys, run300, expr):
    t, names, v = run300
    path = write(tmp_path / 'e.csv', t[:300], names, v[:300])
    model = model_file(tmp_path, 'ahat_x: x\n', 'ahat_x: %s\n' % expr)
    status, res, err = identify_json(capsys, path, '--model', model)
    one_error(status, res, err, 'expression')
    assert len(err[0]) < 300


@pytest.mark.parametrize('old,new', [('initial: {}', 'initial: {ahat_x: 1.0e308}'),
                                     ('mu1: 1.5 ', 'mu1: 1.0e300 ')])
def test_model_values_beyond_the_range(tmp_path, capsys, run300, old, new):
    t, names, v = run300
    path = write(tmp_path / 'r.csv', t[:300], names, v[:300])
    model = model_file(tmp_path, old, new)
    status, res, err = identify_json(capsys, path, '--model', model)
    one_error(status, res, err, 'range')


# -- files ---------------------------------------------------------------------------------

def test_output_equal_to_the_input_is_refused(tmp_path, capsys, run300):
    t, names, v = run300
    path = write(tmp_path / 'x.csv', t[:300], names, v[:300])
    before = path.read_bytes()
    for out in (path, tmp_path / '.' / 'x.csv'):
        status, res, err = identify_json(capsys, path, '--out-csv', out)
        one_error(status, res, err, 'also an input')
        assert path.read_bytes() == before


def test_failing_identify_leaves_an_existing_output(tmp_path, capsys, run300):
    t, names, v = run300
    path = write(tmp_path / 'in.csv', t[:300], names, v[:300])
    out = tmp_path / 'out.csv'
    out.write_text('precious')
    status, res, err = identify_json(capsys, path, '--out-csv', out, '--constant', 'nope=1')
    assert status == 2 and out.read_text() == 'precious'


def simulate_status(capsys, *args):
    status = simulate_cli.run([str(a) for a in args] + ['--quiet'])
    out, err = capsys.readouterr()
    assert 'Traceback' not in err
    return status, err.strip().splitlines()


@pytest.mark.parametrize('bad', [['--param', 'a_x=abc'], ['--param', 'nope=1'],
                                 ['--input', 'g={type: nothing}'],
                                 ['--param', 'a_x=-100']])
def test_failing_simulate_leaves_an_existing_file(tmp_path, capsys, bad):
    out = tmp_path / 'run.csv'
    out.write_text('precious')
    status, err = simulate_status(capsys, 'tracking', '--duration', '20', '-o', out, *bad)
    assert status == 2 and len(err) == 1, err
    assert out.read_text() == 'precious'
    assert sorted(os.listdir(tmp_path)) == ['run.csv']


def test_unstable_plant_stops_with_the_time(tmp_path, capsys):
    status, err = simulate_status(capsys, 'tracking', '--param', 'a_x=-100', '-o',
                                  tmp_path / 'u.csv')
    assert status == 2 and len(err) == 1
    assert 'unstable' in err[0] and 'at t=' in err[0]
    assert not (tmp_path / 'u.csv').exists()


def test_scientific_notation_is_a_number(tmp_path, capsys):
    out = tmp_path / 'k.csv'
    status, err = simulate_status(capsys, 'tracking', '--duration', '1', '--param', 'k=1e1',
                                  '-o', out)
    assert status == 0, err
    assert '"k": 10.0' in out.read_text()


def test_commands_as_processes_exit_2_without_traceback(tmp_path, run300):
    """Refuse the same way through the console scripts' processes."""
    t, names, v = run300
    path = write(tmp_path / 'x.csv', t * 1000.0, names, v)
    r = subprocess.run([sys.executable, '-m', 'tcs_identifier.cli.identify', str(path),
                        '--out-csv', str(path)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and 'Traceback' not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


# -- bags ----------------------------------------------------------------------------------

def test_bag_with_a_pause_and_wall_clock_stamps(tmp_path, capsys, run300):
    """A recording paused for a day, stamped with the wall clock, read from a bag."""
    from tcs_identifier.data import write_bag
    t, names, v = run300
    t = t + 1.79e9
    t[t >= 1.79e9 + 270.0] += 86400.0
    bag = tmp_path / 'paused'
    write_bag(bag, SampleStream(t, names, v, meta={'system': 'tracking',
                                                   'parameters': TRUTH}))
    status, res, err = identify_json(capsys, bag)
    assert status == 0, err
    assert_rule(status, res, err)
    assert res['disturbances']['gaps'] == 1
    assert not any(res['trusted'].values())
    assert res['reasons']['a_x'].startswith('gap at t=')
