# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Honest flags under noise, through ``tcs-identify`` as a user runs it (docs/laws.md).

On the tracking example at 5 % relative noise the gradient law is several per cent off:
its estimates must not be final (``noise``); rls is within 0.5 % with a standard deviation
and is final.  The noise check measures the noise level of each signal and reports no
bias on noise-free data.  ``--law`` picks the law; the table prints value +- std.
"""

import json
from pathlib import Path

import numpy as np
import pytest

from tcs_identifier.cli import identify, simulate
from tcs_identifier.core.noisecheck import noise_bias, noise_levels
import yaml

ROOT = Path(__file__).resolve().parents[1]

RICH = ['--input', 'g={type: multisine, components: [{omega: 0.2}, {omega: 0.9}, {omega: 5.0}]}',
        '--input', 'g1={type: multisine, components: [{omega: 7.0}, {omega: 7.7}]}']


@pytest.fixture(scope='module')
def noisy(tmp_path_factory):
    path = tmp_path_factory.mktemp('flags') / 'tracking5.csv'
    argv = ['tracking', '--duration', '150', '--noise-relative', '0.05', '--seed', '2',
            '--quiet', '-o', str(path)]
    assert simulate.run(argv + RICH) == 0
    return path


def result(capsys, path, *args):
    assert identify.main([str(path), '--model', 'tracking', '--json', '--quiet'] + list(args)) == 0
    return json.loads(capsys.readouterr().out)


def test_gradient_under_noise_is_not_final(noisy, capsys):
    res = result(capsys, noisy, '--law', 'gradient')
    assert res['law'] == 'gradient'
    assert max(abs(e) for e in res['relative_errors'].values()) > 0.02
    assert all(v is None for v in res['parameters_std'].values())
    for k in res['parameters']:
        assert res['settled'][k] is False and 'noise' in res['settled_reasons'][k]
    assert all(f > 0.5 for f in res['prediction_error_noise_fraction'].values())


def test_rls_under_noise_is_accurate_with_std_and_final(noisy, capsys):
    res = result(capsys, noisy, '--law', 'rls')
    err = res['relative_errors']
    assert max(abs(e) for e in err.values()) < 0.005
    for k, v in res['parameters'].items():
        std = res['parameters_std'][k]
        assert 0 < std < 0.005 * abs(v)
        assert abs(err[k] * res['true_parameters'][k]) < 4 * std
        assert res['settled'][k] is True, (k, res['settled_reasons'][k])
    levels = res['noise_check']['signal_noise_std']
    assert set(levels) == {'g', 'g1', 'x', 'y', 'y1'}
    assert all(v > 0 for v in levels.values())


def test_table_prints_value_plus_minus_std(noisy, capsys):
    assert identify.main([str(noisy), '--model', 'tracking', '--law', 'rls', '--quiet',
                          '--no-noise-check']) == 0
    out = capsys.readouterr().out
    assert 'law rls' in out and '\u00b1' in out


def test_noise_levels_and_no_bias_without_noise():
    rng = np.random.default_rng(0)
    t = np.arange(20000) / 100.0
    clean = np.column_stack([np.sin(0.9 * t), np.sin(7.7 * t), np.sign(np.sin(0.3 * t))])
    np.testing.assert_allclose(noise_levels(clean)[:2], 0.0, atol=2e-4)
    assert noise_levels(clean)[2] == 0.0          # a square wave's rare steps do not count
    noisy = clean + rng.standard_normal(clean.shape) * np.array([0.01, 0.05, 0.02])
    np.testing.assert_allclose(noise_levels(noisy), [0.01, 0.05, 0.02], rtol=0.05)
    assert noise_bias(lambda v: v.mean(axis=0), np.zeros((100, 2)), np.zeros(2)) is None


def test_bad_law_options_name_the_field(tmp_path, capsys):
    from tcs_identifier.core.models import load_model, ModelError
    with pytest.raises(ModelError, match='law: forgetting must be >= 0, got -1'):
        load_model('tracking', {'law': {'type': 'rls', 'forgetting': -1}})
    with pytest.raises(ModelError, match="law: sigma_mode must be 'off' or 'fixed' or "
                       "'switching', got 'always'"):
        load_model('tracking', {'law': {'type': 'gradient', 'sigma_mode': 'always'}})
    with pytest.raises(ModelError, match="law: unknown key 'forgetting'"):
        load_model('tracking', {'law': {'type': 'gradient', 'forgetting': 0.1}})
    with pytest.raises(SystemExit):
        identify.build_parser().parse_args(['x.csv', '--law', 'kalman'])
    assert "invalid choice: 'kalman'" in capsys.readouterr().err


def test_sampling_check_flags_a_first_order_error(tmp_path, capsys):
    """A PRBS input into the corrector's (40) direct feedthrough, noise-free: x2 steps."""
    path = tmp_path / 'corrector_prbs.csv'
    argv = ['corrector', '--duration', '200', '--quiet', '-o', str(path), '--input',
            'g={type: prbs, amplitude: 1.0, bit_period: 1.0, seed: 3}']
    for pair in ('alpha1=2.0', 'beta1=1.5', 'alpha2=1.5', 'mu2=4.0', 'beta2=3.0',
                 'alpha01=2.0', 'alpha02=3.0', 'beta0=2.0'):
        argv += ['--param', pair]
    assert simulate.run(argv) == 0
    # With the relay windows (default) (41) is right, and settled; (40) stays loose.
    assert identify.main([str(path), '--model', 'corrector', '--law', 'rls', '--json',
                          '--quiet']) == 0
    res = json.loads(capsys.readouterr().out)
    for k in ('alpha01', 'alpha02', 'beta0'):
        assert abs(res['relative_errors'][k]) < 1e-3, k
    for k, e in res['relative_errors'].items():
        assert abs(e) <= 0.01 or res['settled'][k] is False, k
    # Without them the sampled relay leaves a first-order error, which the check finds.
    raw = yaml.safe_load((ROOT / 'config' / 'models' / 'corrector.yaml').read_text())
    raw['law'] = {'type': 'rls', 'relay_windows': False, 'power_window': 20.0}
    model = tmp_path / 'corrector_plain.yaml'
    model.write_text(yaml.safe_dump(raw))
    assert identify.main([str(path), '--model', str(model), '--law', 'rls', '--json',
                          '--quiet']) == 0
    res = json.loads(capsys.readouterr().out)
    off = [k for k, e in res['relative_errors'].items() if abs(e) > 0.01]
    assert {'alpha01', 'alpha02', 'beta0'} <= set(off)
    for k in off:      # none of them final; (40) is also loose (std 3 %)
        assert res['settled'][k] is False, k
    change = res['noise_check']['parameters_sampling_change']
    for k in ('alpha01', 'alpha02', 'beta0'):      # first order: the estimate is the error
        assert 'sampling' in res['settled_reasons'][k]
        assert change[k] == pytest.approx(res['parameters'][k] - res['true_parameters'][k],
                                          rel=0.3)


def test_sampling_check_on_the_shipped_corrector_bag(capsys):
    """The gradient law's (41) depends on the sampling at the 1.5 % level; rls's does not."""
    from pathlib import Path
    bag = Path(__file__).resolve().parents[1] / 'bags' / 'corrector_rich'
    flagged = {}
    for law in ('gradient', 'rls'):
        assert identify.main([str(bag), '--law', law, '--json', '--quiet']) == 0
        res = json.loads(capsys.readouterr().out)
        flagged[law] = {k for k, r in res['settled_reasons'].items() if 'sampling' in r}
    assert flagged['gradient'] == {'alphahat_01', 'alphahat_px6', 'alphahat_pu', 'alpha01',
                                   'alpha02', 'beta0'}
    assert flagged['rls'] == set()


def _prbs_csv(path, offset):
    """Tracking, PRBS inputs (bits of 1 s) simulated at 1 kHz, kept at 100 Hz from ``offset``."""
    from tcs_identifier.core.plants import make_plant, simulate as sim
    from tcs_identifier.data import SampleStream, write_csv
    plant = make_plant('tracking', None, {
        'g': {'type': 'prbs', 'amplitude': 1.0, 'bit_period': 1.0, 'seed': 3},
        'g1': {'type': 'prbs', 'amplitude': 0.7, 'bit_period': 1.0, 'seed': 5}})
    t, v = sim(plant, 150.0, 1000.0)
    write_csv(path, SampleStream(t[offset::10], plant.signal_names, v[offset::10],
                                 meta={'system': 'tracking', 'parameters': plant.parameters}))


def _rls_json(capsys, path, model='tracking'):
    """Return the ``tcs-identify PATH --model MODEL --law rls --json`` result."""
    assert identify.main([str(path), '--model', str(model), '--law', 'rls', '--json',
                          '--quiet']) == 0
    return json.loads(capsys.readouterr().out)


def test_step_timing_check_flags_steps_between_samples(tmp_path, capsys):
    """Noise-free PRBS steps 3 ms after a sample: first-order errors, all flagged `steps`."""
    path = tmp_path / 'between.csv'
    _prbs_csv(path, 3)
    res = _rls_json(capsys, path)
    off = [k for k, e in res['relative_errors'].items() if abs(e) > 0.01]
    assert off                                  # the steps cost more than 1 %
    for k in off:
        assert 'steps' in res['settled_reasons'][k], k
        assert res['trusted'][k] is False, k
    change = res['noise_check']['parameters_step_timing_change']
    assert all(change[k] is not None for k in off)


def test_steps_on_the_samples_declared_hold_are_exact_and_trusted(tmp_path, capsys):
    path = tmp_path / 'on_grid.csv'
    _prbs_csv(path, 0)
    res = _rls_json(capsys, path)
    assert max(abs(e) for e in res['relative_errors'].values()) < 0.005
    # The model's `auto` cannot know the steps fell on the samples: a refusal, not a lie.
    assert any('steps' in r for r in res['settled_reasons'].values())
    raw = yaml.safe_load((ROOT / 'config' / 'models' / 'tracking.yaml').read_text())
    raw['interpolation'] = {'g': 'hold', 'g1': 'hold'}
    model = tmp_path / 'tracking_hold.yaml'
    model.write_text(yaml.safe_dump(raw))
    res = _rls_json(capsys, path, model)
    assert max(abs(e) for e in res['relative_errors'].values()) < 0.005
    assert res['noise_check']['parameters_step_timing_change'] == dict.fromkeys(
        res['parameters'])
    assert not any('steps' in r for r in res['settled_reasons'].values())
    assert all(res['trusted'][k] for k in res['parameters'])
