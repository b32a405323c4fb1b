# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""tcs-identify end to end: the JSON it prints, and one-line errors for bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.data import SampleStream, write_csv


def tcs_identify(*args):
    return subprocess.run([sys.executable, '-m', 'tcs_identifier.cli.identify', *map(str, args)],
                          capture_output=True, text=True, timeout=120)


@pytest.fixture(scope='module')
def csv_files(tmp_path_factory):
    d = tmp_path_factory.mktemp('csv')
    out = {}
    for name in ('rich', 'paper'):
        plant = make_plant('tracking', None, inputs('tracking', name))
        t, v = simulate(plant, 300.0, 100.0)
        path = d / ('%s.csv' % name)
        write_csv(path, SampleStream(t, plant.signal_names, v,
                                     meta={'system': 'tracking',
                                           'parameters': plant.parameters}))
        out[name] = path
    return out


def test_json_result_of_a_rich_run(csv_files):
    r = tcs_identify(csv_files['rich'], '--model', 'tracking', '--json', '--quiet')
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert res['system'] == 'tracking'
    assert res['samples'] == 30001
    assert res['t_end'] == 300.0
    assert list(res['parameters']) == ['a_x', 'b_x', 'a_y', 'b_y', 'k']
    assert list(res['estimates']) == ['ahat_x', 'bhat_x', 'ahat_y', 'ahat_py', 'ahat_theta',
                                      'ahat_upsilon']
    assert set(res['prediction_error_rms']) == {'36.1', '36.2'}
    assert all(res['identifiable'].values())
    truth = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}
    for k, v in truth.items():
        assert res['parameters'][k] == pytest.approx(v, rel=0.01)
        assert res['true_parameters'][k] == v       # read from the CSV's comment lines


def test_paper_input_reports_what_is_not_identifiable(csv_files):
    r = tcs_identify(csv_files['paper'], '--model', 'tracking', '--quiet')
    assert r.returncode == 0, r.stderr
    assert 'NOT IDENTIFIABLE' in r.stdout
    lines = {ln.split()[0]: ln for ln in r.stdout.splitlines() if ln.startswith('  ')}
    for p in ('ahat_y', 'ahat_py', 'ahat_theta', 'ahat_upsilon', 'a_y', 'b_y', 'k'):
        assert 'n/a' in lines[p] and 'NO' in lines[p]
    for p in ('ahat_x', 'bhat_x', 'a_x', 'b_x'):
        assert 'yes' in lines[p]
    res = json.loads(tcs_identify(csv_files['paper'], '--json', '-q').stdout)
    assert res['identifiable'] == {'ahat_x': True, 'bhat_x': True, 'ahat_y': False,
                                   'ahat_py': False, 'ahat_theta': False,
                                   'ahat_upsilon': False}


def bad_csv(tmp_path, text, name='bad.csv'):
    p = tmp_path / name
    p.write_text(text)
    return p


HEADER = 't,g,g1,x,x1,y,y1\n'
ROW = '0.0,0,0,0,0,0,0\n0.01,0.1,0.1,0,0,0,0\n'


@pytest.mark.parametrize('text, message', [
    ('t,g,g1,x,x1,y\n' + '0.0,0,0,0,0,0\n0.01,0,0,0,0,0\n', 'y1'),
    (HEADER + ROW + '0.02,0.1,abc,0,0,0,0\n', 'abc'),
    (HEADER + ROW + '0.02,0.1,nan,0,0,0,0\n', 'NaN'),
    (HEADER + ROW + '0.01,0.1,0.2,0,0,0,0\n', 'repeats the previous stamp'),
    ('', 'empty'),
])
def test_bad_csv_gives_one_line_error(tmp_path, text, message):
    r = tcs_identify(bad_csv(tmp_path, text), '--model', 'tracking')
    assert r.returncode != 0
    assert 'Traceback' not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith('tcs-identify: error: ')
    assert message.lower() in lines[0].lower()


def test_malformed_model_file_gives_one_line_error(tmp_path, csv_files):
    model = tmp_path / 'm.yaml'
    model.write_text('name: m\nequations:\n  - name: e\n    output: x\n'
                     '    regressors: {a: x ++* y}\n')
    r = tcs_identify(csv_files['rich'], '--model', model)
    assert r.returncode != 0 and 'Traceback' not in r.stderr
    line, = r.stderr.strip().splitlines()
    assert str(model) in line and "equation 'e'" in line and 'syntax error' in line


def test_unknown_model_and_missing_file(tmp_path, csv_files):
    r = tcs_identify(csv_files['rich'], '--model', 'nosuchmodel')
    assert r.returncode == 2 and "unknown model 'nosuchmodel'" in r.stderr
    r = tcs_identify(tmp_path / 'none.csv', '--model', 'tracking')
    assert r.returncode == 2 and 'none.csv' in r.stderr and 'Traceback' not in r.stderr


def test_signal_map_and_history_csv(tmp_path, csv_files):
    text = csv_files['rich'].read_text().replace('t,g,g1,x,x1,y,y1', 't,u,u1,a,a1,b,b1')
    renamed = bad_csv(tmp_path, text, 'renamed.csv')
    out = tmp_path / 'hist.csv'
    r = tcs_identify(renamed, '--model', 'tracking', '--json', '-q', '--map', 'g=u',
                     '--map', 'g1=u1', '--map', 'x=a', '--map', 'y=b', '--map', 'y1=b1',
                     '--out-csv', out)
    assert r.returncode == 0, r.stderr
    res = json.loads(r.stdout)
    assert res['parameters']['k'] == pytest.approx(5.0, rel=0.01)
    header = [ln for ln in out.read_text().splitlines() if not ln.startswith('#')][0]
    assert header.split(',')[:3] == ['t', 'est_ahat_x', 'est_bhat_x']
    assert 'par_k' in header and 'err_36.2' in header
    last = np.array(out.read_text().strip().splitlines()[-1].split(','), dtype=float)
    assert last[0] == 300.0


def test_weakly_excited_estimates_are_reported_as_still_moving():
    """The paper's slow input: (40) is excited, but weakly; its estimates have not settled."""
    bags = __import__('pathlib').Path(__file__).resolve().parents[1] / 'bags'
    res = json.loads(tcs_identify(bags / 'corrector_paper', '--json', '-q').stdout)
    assert res['identifiable']['alphahat_2'] and not res['settled']['alphahat_2']
    assert not res['settled']['alpha2'] and not res['settled']['beta2']
    assert res['settled']['alpha1'] and res['settled']['beta1']
    text = tcs_identify(bags / 'corrector_paper', '-q').stdout
    assert 'STILL MOVING: alphahat_2, muhat_2, betahat_2' in text
    rich = json.loads(tcs_identify(bags / 'corrector_rich', '--json', '-q',
                                   '--no-noise-check').stdout)
    assert all(rich['settled'].values())
