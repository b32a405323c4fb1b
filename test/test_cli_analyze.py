# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""tcs-analyze end to end: secant verdicts, advice through tcs-simulate, one-line errors."""

import json
import shlex
import subprocess
import sys

import pytest

from tcs_identifier.cli.analyze import main as analyze_main
from tcs_identifier.cli.simulate import run as simulate_run

SINE = '{type: sine, amplitude: 1.0, omega: 0.5}'
MULTI = '{type: multisine, components: [{omega: 0.3}, {omega: 1.7}]}'


def simulate(path, *args, duration=200, rate=50):
    assert simulate_run(['tracking', '--duration', str(duration), '--rate', str(rate),
                         '--quiet', '-o', str(path)] + list(args)) == 0
    return path


def analyze(capsys, *args):
    status = analyze_main([str(a) for a in args] + ['--json', '--quiet'])
    out, err = capsys.readouterr()
    return status, (json.loads(out) if out.strip() else None), err


def params(p):
    return [x for k, v in p.items() for x in ('--param', '%s=%s' % (k, v))]


WEAK = {'a_x': 1.0, 'b_x': 1.5, 'a_y': 4.0, 'b_y': 1.0, 'k': 0.4}
OTHER = {'a_x': 0.5, 'b_x': 3.0, 'a_y': 6.0, 'b_y': 2.0, 'k': 0.2}


@pytest.mark.parametrize('p, spec', [(WEAK, SINE), (OTHER, MULTI),
                                     ({'b_y': 0.2, 'k': 0.5, 'a_y': 4.0}, SINE)])
@pytest.mark.parametrize('cross', ['antisymmetric', 'symmetric'])
def test_secant_verdict_on_both_variants(tmp_path, capsys, p, spec, cross):
    # Identical inputs in both channels, parameters other than the paper's (weak coupling,
    # where the symmetric variant is stable).
    csv = simulate(tmp_path / 'v.csv', *params(p), '--param', 'cross=%s' % cross,
                   '--input', 'g=%s' % spec, '--input', 'g1=%s' % spec)
    status, res, err = analyze(capsys, csv, '--model', 'tracking')
    assert status == 0, err
    cc = res['cross_connection']
    assert cc['verdict'] == cross
    assert cc['delta'] == 0.2
    assert len(cc['slopes']) == 2 and len(cc['intercepts']) == 2
    assert cc['window']['t0'] == 50.0 and cc['window']['t1'] == 200.0
    assert [q['name'] for q in cc['pairs']] == ['y ~ eps1', 'y1 ~ eps']
    if cross == 'symmetric':
        assert cc['slopes'][0] == pytest.approx(cc['slopes'][1], abs=1e-9)   # y = y1 exactly


def test_weak_antisymmetric_coupling_the_slope_rule_misses(tmp_path, capsys):
    csv = simulate(tmp_path / 'v.csv', *params(OTHER), '--input', 'g=%s' % MULTI,
                   '--input', 'g1=%s' % MULTI)
    status, res, _ = analyze(capsys, csv, '--model', 'tracking')
    cc = res['cross_connection']
    assert cc['slope_verdict'] == 'symmetric' and cc['slope_difference'] < 0.2
    assert cc['verdict'] == 'antisymmetric'
    assert any('slope test (18) alone says symmetric' in c for c in cc['caveats'])


def test_paper_example_1(tmp_path, capsys):
    csv = simulate(tmp_path / 'paper.csv', duration=300, rate=20)
    status, res, err = analyze(capsys, csv, '--model', 'tracking')
    assert status == 0, err
    cc = res['cross_connection']
    assert cc['verdict'] == 'antisymmetric'
    assert cc['slope_difference'] > 1.0          # about 3.6 (method notes)
    assert all(abs(a) < 0.05 for a in cc['intercepts'])   # not Fig. 1's 0.53 / -0.45
    assert res['truth']['ahat_x'] == -1.2        # from the CSV's recorded parameters


def test_different_inputs_give_a_caveat(tmp_path, capsys):
    csv = simulate(tmp_path / 'v.csv', *params(WEAK), '--param', 'cross=symmetric',
                   '--input', 'g=%s' % SINE, '--input', 'g1=%s' % MULTI)
    status, res, _ = analyze(capsys, csv, '--model', 'tracking')
    cc = res['cross_connection']
    assert cc['input_difference'] > 0.1
    assert any('different inputs' in c for c in cc['caveats'])


def test_delta_and_window_options(tmp_path, capsys):
    csv = simulate(tmp_path / 'paper.csv', duration=300, rate=20)
    status, res, _ = analyze(capsys, csv, '--model', 'tracking', '--delta', '5',
                             '--t0', '100', '--window', '40')
    cc = res['cross_connection']
    assert cc['delta'] == 5.0 and cc['slope_verdict'] == 'symmetric'   # 3.6 <= 5
    assert cc['window'] == {'t0': 100.0, 't1': 300.0, 'T': 40.0}
    assert res['excitation_constancy']['window']['T'] == 40.0


def test_advice_followed_removes_the_unexcited_directions(tmp_path, capsys):
    csv = simulate(tmp_path / 'paper.csv', duration=250, rate=50)
    status, res, _ = analyze(capsys, csv, '--model', 'tracking')
    assert len(res['excitation']['unexcited']) == 2
    adv = res['advice']
    assert adv['needed'] is True and adv['frequencies_per_input'] == 3
    args = shlex.split(adv['command'])
    assert args[0] == '--input' and args[2] == '--input'
    advised = simulate(tmp_path / 'advised.csv', *args, duration=250, rate=50)
    status, res2, err = analyze(capsys, advised, '--model', 'tracking')
    assert status == 0, err
    assert res2['excitation']['unexcited'] == []
    assert res2['excitation']['equations']['36.2']['rank'] == 4
    assert res2['advice']['needed'] is False


def test_constant_input_gives_null_secants_with_reason(tmp_path, capsys):
    csv = simulate(tmp_path / 'c.csv', '--input', 'g=1.0', '--input', 'g1=1.0',
                   duration=150, rate=20)
    status, res, err = analyze(capsys, csv, '--model', 'tracking')
    assert status == 0, err
    cc = res['cross_connection']
    assert cc['verdict'] is None and 'constant' in cc['reason']
    assert res['excitation_constancy']['signals']['g']['constant'] is True
    assert res['advice']['needed'] is True


@pytest.mark.parametrize('args, message', [
    (['--window', '500'], 'less than one window'),
    (['--t0', '290', '--window', '50'], 'less than one window'),
    (['--window', '0'], 'must be > 0'),
])
def test_bad_windows_are_one_line_errors(tmp_path, capsys, args, message):
    csv = simulate(tmp_path / 'short.csv', duration=100, rate=20)
    status, res, err = analyze(capsys, csv, '--model', 'tracking', *args)
    assert status == 2 and res is None
    assert err.count('\n') == 1 and err.startswith('tcs-analyze: error: ') and message in err


def test_no_traceback_for_a_bad_model_file(tmp_path):
    model = tmp_path / 'm.yaml'
    model.write_text('equations: [{name: e, output: y, regressors: {a: y}}]\n'
                     'structures: {pairs: [{u: q, y: y}, {u: y, y: y}]}\n')
    csv = simulate(tmp_path / 's.csv', duration=60, rate=10)
    r = subprocess.run([sys.executable, '-m', 'tcs_identifier.cli.analyze', str(csv),
                        '--model', str(model)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2
    assert 'Traceback' not in r.stderr and r.stderr.count('\n') == 1
    assert 'structures: pairs[0]: u' in r.stderr


def test_diverging_symmetric_variant_still_gets_its_verdict(tmp_path, capsys):
    # Strong coupling: the symmetric variant is unstable and exceeds 1e60 within the record.
    strong = {'a_x': 2.3, 'b_x': 1.1, 'a_y': 4.6, 'b_y': 2.5, 'k': 2.9}
    csv = simulate(tmp_path / 'u.csv', *params(strong), '--param', 'cross=symmetric',
                   '--input', 'g=%s' % MULTI, '--input', 'g1=%s' % MULTI, '--allow-unstable',
                   duration=150)
    status, res, err = analyze(capsys, csv, '--model', 'tracking')
    assert status == 0, err
    assert 'the data diverge' in err and 'warning' in err
    assert any('diverge' in w for w in res['warnings'])
    assert res['cross_connection']['verdict'] == 'symmetric'
    assert res['window']['t1'] < 150.0
