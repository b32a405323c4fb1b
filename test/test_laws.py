# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The laws gradient, normalized-gradient and rls, and the robust modifications (docs/laws.md).

Each law converges on a rich input and gives the same numbers sample by sample as in one
run; the robust modifications bound the gradient law where it drifts (noise, single
sinusoid); RLS does not wind up over a long silence and recovers after it; the
standard deviations exist exactly for rls and cover its error on noisy data.
"""

import numpy as np
import pytest

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.laws import LAWS
from tcs_identifier.core.models import load_model, ModelError
from tcs_identifier.core.plants import make_plant, signal_noise_std, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.core.signals import make_signal

LAW_NAMES = ('gradient', 'normalized-gradient', 'rls')


def columns(plant, ident, v):
    """Return the columns of ``v`` in the identifier's signal order."""
    return v[:, [plant.signal_names.index(s) for s in ident.signal_names]]


def sim(system, duration, preset='rich', parameters=None, relative=0.0, seed=1):
    plant = make_plant(system, parameters, inputs(system, preset))
    t, v = simulate(plant, duration, 100.0, seed=seed, noise_relative=relative)
    return plant, t, v


def run(system, law, plant, t, v, **options):
    ident = Identifier(system, dict(type=law, **options))
    hist = ident.run(t, columns(plant, ident, v))
    return ident, hist


def worst(ident, theta, truth):
    phys = ident.physical(theta)
    true = np.array([truth[k] for k in ident.physical_names])
    return np.max(np.abs(phys - true) / np.abs(true), axis=-1)


@pytest.fixture(scope='module')
def tracking_rich():
    return sim('tracking', 150.0)


@pytest.fixture(scope='module')
def tracking_paper_noisy():
    return sim('tracking', 400.0, preset='paper', relative=0.05)


def test_laws_are_registered_with_robust_options():
    for name in LAW_NAMES:
        opts = {o.name for o in LAWS[name].options}
        assert {'sigma_mode', 'sigma', 'sigma_bound', 'dead_zone', 'projection'} <= opts
    rls = {o.name for o in LAWS['rls'].options}
    assert {'forgetting', 'initial_covariance', 'std_block'} <= rls


@pytest.mark.parametrize('law', LAW_NAMES)
def test_each_law_converges_on_a_rich_input(tracking_rich, law):
    plant, t, v = tracking_rich
    ident, hist = run('tracking', law, plant, t, v)
    assert worst(ident, hist.theta[-1], plant.parameters) < 0.01


def test_rls_is_within_one_percent_in_seconds(tracking_rich):
    plant, t, v = tracking_rich
    ident, hist = run('tracking', 'rls', plant, t, v)
    err = worst(ident, hist.theta, plant.parameters)
    hold = ident.law.hold()                     # the filters' start-up transient (8 / 1.5 s)
    assert hold == pytest.approx(8.0 / 1.5)
    assert np.all(ident.physical(hist.theta[t < hold - 0.01]) != ident.physical(
        hist.theta[-1]))                        # held at the initial estimates until then
    assert np.all(err[t >= hold + 1.0] < 0.01)
    assert err[-1] < 1e-3


OTHER_CORRECTOR = {'alpha1': 2.0, 'beta1': 1.5, 'alpha2': 1.5, 'mu2': 4.0, 'beta2': 3.0,
                   'alpha01': 2.0, 'alpha02': 3.0, 'beta0': 2.0}


@pytest.mark.parametrize('parameters', [None, OTHER_CORRECTOR], ids=['paper', 'other'])
def test_rls_corrector_noise_free_within_one_percent_from_20_s(parameters):
    plant, t, v = sim('corrector', 200.0, parameters=parameters)
    ident, hist = run('corrector', 'rls', plant, t, v)
    err = worst(ident, hist.theta, plant.parameters)
    assert np.all(err[t >= 20.0] < 0.01)


@pytest.mark.parametrize('law', LAW_NAMES)
def test_online_equals_offline(tracking_rich, law):
    plant, t, v = tracking_rich
    k = 1500
    offline, hist = run('tracking', law, plant, t[:k], v[:k])
    online = Identifier('tracking', {'type': law})
    vals = columns(plant, online, v[:k])
    for i in range(k):
        online.step(t[i], vals[i])
        np.testing.assert_allclose(online.estimates, hist.theta[i], rtol=0, atol=1e-9)
    np.testing.assert_allclose(online.zhat, offline.zhat, rtol=0, atol=1e-9)


def test_plain_gradient_drifts_and_each_modification_bounds_it(tracking_paper_noisy):
    """Single sinusoid and 5 % noise: (36.2) has unexcited directions the noise drives."""
    plant, t, v = tracking_paper_noisy
    _, plain = run('tracking', 'gradient', plant, t, v, sigma_mode='off')
    drift = np.max(np.abs(plain.theta))
    assert drift > 4.0
    for options in ({'sigma_mode': 'fixed', 'sigma': 0.1},
                    {'sigma_mode': 'switching', 'sigma_bound': 1.0},
                    {'sigma_mode': 'off', 'dead_zone': 0.05}):
        _, hist = run('tracking', 'gradient', plant, t, v, **options)
        assert np.max(np.abs(hist.theta)) < 0.7 * drift, options


def test_projection_keeps_estimates_in_the_model_bounds(tracking_paper_noisy, tmp_path):
    plant, t, v = tracking_paper_noisy
    model = load_model('tracking', {'bounds': {'ahat_py': [-2.0, 2.0], 'ahat_y': [-1, None]}})
    for law in LAW_NAMES:
        ident = Identifier(model, {'type': law, 'sigma_mode': 'off'})
        hist = ident.run(t, columns(plant, ident, v))
        assert np.all(np.abs(hist.theta[:, ident.parameter_names.index('ahat_py')]) <= 2.0)
        assert np.all(hist.theta[:, ident.parameter_names.index('ahat_y')] >= -1.0)
    with pytest.raises(ModelError, match='bounds: ahat_y: low must be < high'):
        load_model('tracking', {'bounds': {'ahat_y': [1.0, -1.0]}})
    with pytest.raises(ModelError, match='initial estimate 0.0 is outside'):
        load_model('tracking', {'bounds': {'ahat_y': [1.0, 2.0]}})
    with pytest.raises(ModelError, match="'nope' is not a model parameter"):
        load_model('tracking', {'bounds': {'nope': [1.0, 2.0]}})


def test_switching_sigma_leaves_noise_free_convergence_alone(tracking_rich):
    plant, t, v = tracking_rich
    _, off = run('tracking', 'gradient', plant, t, v, sigma_mode='off')
    _, on = run('tracking', 'gradient', plant, t, v)
    np.testing.assert_array_equal(on.theta[-1], off.theta[-1])


def test_rls_does_not_wind_up_over_a_long_silence_and_recovers():
    """Rich input for 60 s, zero input for 400 s (the plant comes to rest), rich again."""
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    rich = dict(plant.inputs)
    still = {name: make_signal(0.0) for name in rich}
    t = np.arange(0, 100001) / 100.0
    cuts = (6000, 46000)
    parts = []
    for a, b, sig in ((0, cuts[0], rich), (cuts[0], cuts[1], still), (cuts[1], t.size - 1, rich)):
        plant.inputs = sig
        parts.append(plant.run(t[a:b + 1])[:-1] if b < t.size - 1 else plant.run(t[a:b + 1]))
    v = np.vstack(parts)
    ident = Identifier('tracking', {'type': 'rls', 'forgetting': 0.05})
    vals = columns(plant, ident, v)
    n = len(ident.parameter_names)
    ident.run(t[:cuts[0]], vals[:cuts[0]])
    before = ident.estimates
    assert worst(ident, before, plant.parameters) < 0.01
    hist = ident.run(t[cuts[0]:cuts[1]], vals[cuts[0]:cuts[1]])
    assert np.all(worst(ident, hist.theta, plant.parameters) < 0.01)
    layout = ident.law.state_layout()
    offset = sum(size for _, size in layout[:4])
    r = ident._ls[offset:offset + n * n].reshape(n, n)
    p = np.linalg.inv(r)
    # The bound is the prior R0 = diag(P_psi) / P0 (relative to the regressors' power,
    # docs/laws.md): in its metric, R0^(1/2) P R0^(1/2) <= I.
    start = ident.law._offset('R0')
    r0 = ident._ls[start:start + n]
    assert np.all(r0 > 0) and np.any(r0 != 1.0 / ident.law.opts['initial_covariance'])
    scaled = np.sqrt(r0)[:, None] * p * np.sqrt(r0)[None, :]
    assert np.max(np.linalg.eigvalsh(scaled)) <= 1 + 1e-9
    assert np.max(np.linalg.eigvalsh(scaled)) > 0.5             # excitation was really lost
    hist = ident.run(t[cuts[1]:], vals[cuts[1]:])
    err = worst(ident, hist.theta, plant.parameters)
    assert np.all(err[hist.t >= hist.t[0] + 30.0] < 0.01)


def test_standard_deviations_only_for_rls(tracking_rich):
    plant, t, v = tracking_rich
    for law in LAW_NAMES:
        ident, _ = run('tracking', law, plant, t, v)
        est, phys = ident.standard_deviations()
        if law == 'rls':
            assert est.shape == (6,) and phys.shape == (5,)
            assert np.all(phys > 0) and np.all(phys < 1e-3 * np.abs(ident.physical()))
        else:
            assert est is None and phys is None


def test_rls_standard_deviation_covers_the_error_at_five_percent_noise():
    """Over four noise seeds, |error| < 3 std for at least 90 % of the 20 estimates."""
    inside = []
    for seed in range(4):
        plant, t, v = sim('tracking', 150.0, relative=0.05, seed=seed + 10)
        ident, _ = run('tracking', 'rls', plant, t, v)
        _, std = ident.standard_deviations()
        true = np.array([plant.parameters[k] for k in ident.physical_names])
        inside += list(np.abs(ident.physical() - true) < 3.0 * std)
    assert np.mean(inside) >= 0.9


def test_relative_noise_is_a_fraction_of_each_signal_rms():
    values = np.column_stack([np.full(1000, 2.0), np.full(1000, 0.5)])
    np.testing.assert_allclose(signal_noise_std(values, 0.0, 0.1), [0.2, 0.05])
    np.testing.assert_allclose(signal_noise_std(values, 0.3, 0.1),
                               np.sqrt(0.09 + np.array([0.04, 0.0025])))
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, clean = simulate(plant, 50.0, 100.0)
    _, noisy = simulate(plant, 50.0, 100.0, seed=3, noise_relative=0.05)
    ratio = np.std(noisy - clean, axis=0) / np.sqrt(np.mean(clean ** 2, axis=0))
    np.testing.assert_allclose(ratio, 0.05, rtol=0.05)
