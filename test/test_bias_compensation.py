# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Bias compensation of the rls law (core/laws/biascomp.py) and the live noise level."""

import json
import subprocess
import sys

import numpy as np
import pytest

from tcs_identifier.core.identifier import Identifier, INTERVAL_SAMPLES
from tcs_identifier.core.laws.biascomp import _regression, noise_response
from tcs_identifier.core.laws.noiselevel import noise_level, NOISE_SIZE, noise_update
from tcs_identifier.core.noisecheck import noise_levels
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.systems import multisine
from tcs_identifier.data import SampleStream, write_csv

# Two components per channel: a weakly exciting input where 10 % noise biases least
# squares by 3-6 % (a_y, b_y).
WEAK = {'g': multisine((1.0, 0.3), (0.8, 1.1)), 'g1': multisine((1.0, 0.5), (0.6, 2.0))}


def _data(inputs, seed, relative, duration=300.0, parameters=None):
    plant = make_plant('tracking', parameters, inputs)
    t, v = simulate(plant, duration, 100.0, seed=seed, noise_relative=relative)
    probe = Identifier('tracking')
    cols = [plant.signal_names.index(s) for s in probe.signal_names]
    truth = np.array([plant.parameters[k] for k in probe.physical_names])
    return t, v[:, cols], truth


def _errors(t, v, truth, **options):
    ident = Identifier('tracking', dict(options, type='rls'))
    ident.run(t, v, record=False)
    return ident.physical() / truth - 1.0, ident


def test_compensation_removes_the_noise_bias_of_least_squares():
    plain, comp = [], []
    for seed in (1, 2, 3, 4):
        t, v, truth = _data(WEAK, seed, 0.10)
        e0, _ = _errors(t, v, truth, bias_compensation=False)
        e1, ident = _errors(t, v, truth)
        assert ident.bias_status() == 'applied'
        plain.append(e0)
        comp.append(e1)
    plain, comp = np.mean(plain, axis=0), np.mean(comp, axis=0)
    names = Identifier('tracking').physical_names
    for name in ('a_y', 'b_y'):
        i = names.index(name)
        assert plain[i] < -0.025                # the errors-in-variables bias: -3 to -6 %
        assert abs(comp[i]) < 0.012             # removed, up to the spread of 4 seeds
        assert abs(comp[i]) < abs(plain[i]) / 3


def test_noise_free_estimates_do_not_change():
    t, v, truth = _data(WEAK, 1, 0.0, duration=120.0)
    e0, _ = _errors(t, v, truth, bias_compensation=False)
    e1, ident = _errors(t, v, truth)
    assert np.max(np.abs(e1)) < 1e-3
    assert np.max(np.abs(e1 - e0)) < 1e-7


def test_noise_response_matches_monte_carlo():
    ident = Identifier('tracking', {'type': 'rls'})
    h = 0.01
    chi = tuple(float(c) for c in ident.chi)
    resp = noise_response(ident._kernel, chi, h, ident.law._slowest())
    assert resp.linear.all()                    # the tracking model is linear in its signals
    rng = np.random.default_rng(11)
    count = 200000
    sigma = np.array([0.5, 1.0, 0.2, 0.8, 0.3])
    psi, y = _regression(ident._kernel, rng.standard_normal((count, 5)) * sigma, h, chi)
    n = psi.shape[2]
    big = np.zeros((n, n))
    small = np.zeros(n)
    for o in range(psi.shape[1]):
        big += h * psi[:, o].T @ psi[:, o]
        small += h * psi[:, o].T @ y[:, o]
    want = count * np.einsum('s,sij->ij', sigma ** 2, resp.a)
    want_c = count * np.einsum('s,si->i', sigma ** 2, resp.c)
    used = np.diag(want) > 0
    # Monte Carlo error: the filtered noise is correlated over about 2 s (200 samples), so
    # 200000 samples are about 1000 independent ones, a relative error of about 3 %.
    assert np.allclose(np.diag(big)[used], np.diag(want)[used], rtol=0.1)
    scale = np.sqrt(np.outer(np.diag(want), np.diag(want)))
    assert np.max(np.abs(big - want)[np.ix_(used, used)] / scale[np.ix_(used, used)]) < 0.1
    big_c = np.abs(want_c) > 0.1 * np.max(np.abs(want_c))
    assert np.allclose(small[big_c], want_c[big_c], rtol=0.15)


def test_relay_equations_are_left_out():
    ident = Identifier('corrector', {'type': 'rls'})
    resp = noise_response(ident._kernel, tuple(float(c) for c in ident.chi), 0.01,
                          ident.law._slowest())
    with_sign = [any('sign' in r for r in e.regressor_texts) for e in ident.model.equations]
    assert any(with_sign)
    for o, has in enumerate(with_sign):
        if has:
            assert not resp.linear[o]


def test_a_tight_limit_refuses_and_reports_least_squares():
    t, v, truth = _data(WEAK, 1, 0.10, duration=120.0)
    e0, _ = _errors(t, v, truth, bias_compensation=False)
    e1, ident = _errors(t, v, truth, bias_limit=1e-9)
    assert ident.bias_status().startswith('refused')
    assert np.array_equal(e0, e1)


@pytest.mark.parametrize('value', [0.0, -1.0, 1.5, 'x'])
def test_bad_bias_limit_is_refused_by_name(value):
    with pytest.raises(ValueError, match='bias_limit'):
        Identifier('tracking', {'type': 'rls', 'bias_limit': value})


def test_online_equals_offline_with_compensation_and_a_restart():
    t, v, _ = _data(WEAK, 2, 0.05, duration=40.0)
    batch = Identifier('tracking', {'type': 'rls'})
    half = t.size // 2
    h1 = batch.run(t[:half], v[:half])
    batch.restart()
    h2 = batch.run(t[half:] + 100.0, v[half:])
    live = Identifier('tracking', {'type': 'rls'})
    rows = []
    for k in range(half):
        live.step(t[k], v[k])
        rows.append(live.estimates)
    live.restart()
    for k in range(half, t.size):
        live.step(t[k] + 100.0, v[k])
        rows.append(live.estimates)
    assert batch.bias_status() == 'applied'
    assert np.max(np.abs(np.vstack([h1.theta, h2.theta]) - np.array(rows))) < 1e-9


def test_interval_and_correction_survive_export_and_restore():
    t, v, _ = _data(WEAK, 3, 0.05, duration=30.0)
    a = Identifier('tracking', {'type': 'rls'})
    a.run(t[:1500], v[:1500], record=False)
    b = Identifier('tracking', {'type': 'rls'})
    b.restore_state(a.export_state())
    a.run(t[1500:], v[1500:], record=False)
    b.run(t[1500:], v[1500:], record=False)
    assert np.array_equal(a.estimates, b.estimates)
    early = Identifier('tracking', {'type': 'rls'})
    early.run(t[:INTERVAL_SAMPLES // 2], v[:INTERVAL_SAMPLES // 2], record=False)
    c = Identifier('tracking', {'type': 'rls'})
    c.restore_state(early.export_state())
    early.run(t[INTERVAL_SAMPLES // 2:], v[INTERVAL_SAMPLES // 2:], record=False)
    c.run(t[INTERVAL_SAMPLES // 2:], v[INTERVAL_SAMPLES // 2:], record=False)
    assert np.array_equal(early.estimates, c.estimates)


def test_set_estimates_reaches_the_recursion():
    t, v, _ = _data(WEAK, 1, 0.05, duration=20.0)
    ident = Identifier('tracking', {'type': 'rls'})
    ident.run(t[:1000], v[:1000], record=False)
    theta = ident.estimates * 0.5
    ident.set_estimates(theta)
    assert np.array_equal(ident.estimates, theta)
    tl = ident.law._offset('theta_ls')
    assert np.array_equal(ident._ls[tl:tl + theta.size], theta)


def _level(t, x):
    st = np.zeros(NOISE_SIZE)
    out = np.empty(1)
    for k in range(t.size):
        out[0] = x[k]
        noise_update(out, st, 0, 1, t[k] - t[k - 1] if k else 0.0)
    return noise_level(st, 0, 0)


def test_noise_level_is_not_fooled_by_jittered_stamps():
    rng = np.random.default_rng(3)
    n = 3000
    t = np.cumsum(0.01 * (1.0 + 0.3 * rng.uniform(-1.0, 1.0, n)))
    smooth = np.sin(1.3 * t) + 0.5 * np.sin(4.0 * t)
    # Uniform binomial differences of these samples would read about 1e-3 of "noise".
    d4 = np.diff(smooth, 4) / np.sqrt(70.0)
    assert np.median(np.abs(d4)) * 1.4826 > 5e-4
    assert _level(t, smooth) < 1e-5
    noisy = smooth + 0.02 * rng.standard_normal(n)
    assert _level(t, noisy) == pytest.approx(0.02, rel=0.06)
    # The offline estimate of tcs-identify's noise check reads the stamps the same way.
    both = np.column_stack([smooth, noisy])
    assert noise_levels(both)[0] > 5e-4
    offline = noise_levels(both, t)
    assert offline[0] < 1e-5
    assert offline[1] == pytest.approx(0.02, rel=0.06)


def test_tcs_identify_reports_the_compensated_estimates(tmp_path):
    plant = make_plant('tracking', None, WEAK)
    t, v = simulate(plant, 120.0, 100.0, seed=4, noise_relative=0.10)
    path = tmp_path / 'noisy.csv'
    write_csv(path, SampleStream(t, plant.signal_names, v, meta={'system': 'tracking'}))
    res = []
    for extra in ((), ('--no-noise-check',)):
        r = subprocess.run([sys.executable, '-m', 'tcs_identifier.cli.identify', str(path),
                            '--model', 'tracking', '--law', 'rls', '--json', '--quiet',
                            *extra], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, r.stderr
        res.append(json.loads(r.stdout))
    ident = Identifier('tracking', {'type': 'rls'})
    ident.run(t, v[:, [plant.signal_names.index(s) for s in ident.signal_names]],
              record=False)
    for out in res:
        assert out['bias_compensation'] == 'applied'
        for k, value in ident.physical_dict().items():
            assert out['parameters'][k] == pytest.approx(value, rel=1e-12)
    r = subprocess.run([sys.executable, '-m', 'tcs_identifier.cli.identify', str(path),
                        '--model', 'tracking', '--json', '--quiet', '--no-noise-check'],
                       capture_output=True, text=True, timeout=120)
    assert json.loads(r.stdout)['bias_compensation'] is None       # the gradient law
