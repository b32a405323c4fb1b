# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""The Identifier object: one code path, sample by sample or in batches, and its safeguards."""

import numpy as np
import pytest

from tcs_identifier.core.identifier import Identifier, SampleError
from tcs_identifier.core.models import load_model
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs

RICH = inputs('tracking', 'rich')
#: The law and window of the sample-mechanics tests below (written before rls became the
#: default and the window was derived from the data; the mechanics do not depend on them).
MECHANICS = {'law': {'type': 'gradient'}, 'excitation': {'window': 50.0}}


def data(system, duration, inputs=None, rate=100.0, jitter=False):
    plant = make_plant(system, None, inputs)
    t, v = simulate(plant, duration, rate)
    if jitter:    # dt varies from sample to sample: drop a pseudo-random third of the samples
        keep = np.ones(t.shape[0], dtype=bool)
        keep[1:-1] = np.random.default_rng(3).random(t.shape[0] - 2) > 0.33
        t, v = t[keep], v[keep]
    ident = Identifier(system)
    cols = dict(zip(plant.signal_names, v.T))
    return ident, t, np.column_stack([cols[s] for s in ident.signal_names])


@pytest.mark.parametrize('system, inputs', [('tracking', RICH), ('corrector', None)])
def test_step_by_step_equals_batch(system, inputs):
    """The node's path (step per sample) and the offline path (run) give the same numbers."""
    ident, t, v = data(system, 60.0, inputs, jitter=True)
    hist = ident.run(t, v)
    one = Identifier(system)
    for k in range(t.shape[0]):
        one.step(t[k], v[k])
        if k % 997 == 0:
            np.testing.assert_allclose(one.estimates, hist.theta[k], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(one.estimates, ident.estimates, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(one.errors, ident.errors, rtol=1e-9, atol=1e-12)
    # ... and in uneven chunks.
    chunks = Identifier(system)
    for a, b in ((0, 1), (1, 2500), (2500, t.shape[0])):
        chunks.run(t[a:b], v[a:b])
    np.testing.assert_allclose(chunks.estimates, ident.estimates, rtol=1e-12, atol=1e-12)


def test_mapping_samples_and_signal_order():
    ident = Identifier('tracking')
    names = ident.signal_names
    ident.step(0.0, dict.fromkeys(names, 0.0))
    with pytest.raises(SampleError) as info:
        ident.step(0.01, dict.fromkeys(names[1:], 0.0))
    assert info.value.reason == 'missing' and names[0] in str(info.value)


def test_rejected_samples_change_nothing():
    ident, t, v = data('tracking', 30.0, RICH)
    ident.run(t[:2000], v[:2000])
    before = (ident.estimates, ident.errors.copy(), ident.t, ident.samples)
    bad = v[2000].copy()
    bad[1] = np.nan
    cases = [(t[2000], bad, 'non_finite'), (t[1999], v[2000], 'not_newer'),
             (t[1500], v[2000], 'not_newer'), (np.inf, v[2000], 'non_finite'),
             (t[2000], v[2000][:-1], 'missing')]
    for tt, vv, reason in cases:
        with pytest.raises(SampleError) as info:
            ident.step(tt, vv)
        assert info.value.reason == reason
        np.testing.assert_array_equal(ident.estimates, before[0])
        assert (ident.t, ident.samples) == before[2:]
    ident.step(t[2000], v[2000])
    assert ident.samples == before[3] + 1


def test_batch_stops_at_first_bad_sample_and_keeps_the_good_ones():
    ident, t, v = data('tracking', 30.0, RICH)
    v = v.copy()
    v[1234, 2] = np.inf
    with pytest.raises(SampleError) as info:
        ident.run(t, v)
    assert 'sample 1234' in str(info.value)
    assert info.value.history.t.shape[0] == 1234
    ref = Identifier('tracking')
    ref.run(t[:1234], v[:1234])
    np.testing.assert_array_equal(ident.estimates, ref.estimates)


def test_reset_and_adaptation_freeze():
    ident, t, v = data('tracking', 60.0, RICH)
    ident.run(t[:4000], v[:4000])
    frozen = ident.estimates
    ident.adaptation = False
    ident.run(t[4000:5000], v[4000:5000])
    np.testing.assert_array_equal(ident.estimates, frozen)
    assert abs(ident.errors).max() > 0            # the observer kept running
    ident.adaptation = True
    ident.run(t[5000:5100], v[5000:5100])
    assert not np.array_equal(ident.estimates, frozen)
    ident.reset()
    assert ident.samples == 0 and ident.t is None
    np.testing.assert_array_equal(ident.estimates, np.zeros(6))


def test_set_gains_validates_before_changing_anything():
    ident = Identifier('tracking')
    with pytest.raises(ValueError, match="unknown equation 'nope'"):
        ident.set_gains(chi={'nope': 1.0})
    with pytest.raises(ValueError, match=r"gamma\['ahat_x'\] must be a positive number"):
        ident.set_gains(chi={'36.1': 3.0}, gamma={'ahat_x': -1.0})
    assert ident.chi.tolist() == [1.5, 2.0]
    ident.set_gains(chi={'36.1': 3.0}, gamma={'ahat_x': 7.0}, law_options={'warmup': 0.0})
    assert ident.chi.tolist() == [3.0, 2.0]
    assert ident.gamma[0] == 7.0


def test_division_by_zero_in_a_model_is_a_sample_error(tmp_path):
    model = load_model(dict(MECHANICS, name='div', signals=['u', 'z'], equations=[
        {'name': 'e', 'output': 'z', 'chi': 1.0, 'regressors': {'a': '1 / u'}}]))
    ident = Identifier(model)
    ident.step(0.0, [1.0, 0.0])
    ident.step(0.1, [2.0, 0.1])
    with pytest.raises(SampleError) as info:
        ident.step(0.2, [0.0, 0.2])
    assert info.value.reason == 'non_finite_regressor'
    assert ident.samples == 2


def test_hold_interpolation_is_exact_for_inputs_switched_at_samples():
    """A filter of a zero-order-hold input, compared with its closed form."""
    model = load_model(dict(MECHANICS, name='zoh', signals=['u', 'z'],
                            interpolation={'u': 'hold'},
                            equations=[{'name': 'e', 'output': 'filt(u, 2.0)', 'chi': 1.0,
                                        'regressors': {'a': 'z'}}]))
    ident = Identifier(model)
    t = np.arange(0, 201) * 0.05
    u = np.where((t // 1.0) % 2 == 0, 1.0, -1.0)       # switches at t = 1, 2, ... (samples)
    ident.run(t, np.column_stack([u, np.zeros_like(t)]))
    # Exact response of p' = -2 p + u, p(0) = 0, u piecewise constant with left values.
    p = 0.0
    for k in range(t.shape[0] - 1):
        p = p * np.exp(-2 * 0.05) + u[k] * (1 - np.exp(-2 * 0.05)) / 2
    assert ident.outputs[0] == pytest.approx(p, abs=1e-13)


def test_relay_output_is_integrated_piecewise_between_samples():
    """filt(|u| sign(w)) with u, w linear between samples crossing zero inside an interval."""
    model = load_model(dict(MECHANICS, name='relay', signals=['u', 'w', 'z'], equations=[
        {'name': 'e', 'output': 'filt(abs(u) * sign(w), 1.0)', 'chi': 1.0,
         'regressors': {'a': 'z'}}]))
    ident = Identifier(model)
    # u goes 1 -> -1 (zero at t = 0.5), w goes -1 -> 3 (zero at t = 0.25) over one interval.
    ident.run(np.array([0.0, 1.0]), np.array([[1.0, -1.0, 0.0], [-1.0, 3.0, 0.0]]))

    def rhs_integral(a, b, f):     # int_a^b e^{-(1 - s)} f(s) ds for linear pieces, by quadrature
        s = np.linspace(a, b, 200001)
        y = np.exp(-(1.0 - s)) * f(s)
        return float(np.sum((y[1:] + y[:-1]) * 0.5 * np.diff(s)))

    def u_sw(s):
        u = 1.0 - 2.0 * s
        w = -1.0 + 4.0 * s
        return np.abs(u) * np.sign(w)

    exact = rhs_integral(0.0, 0.25, u_sw) + rhs_integral(0.25, 0.5, u_sw) + \
        rhs_integral(0.5, 1.0, u_sw)
    assert ident.outputs[0] == pytest.approx(exact, abs=1e-9)
