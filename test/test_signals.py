# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Excitation signals: values, exact derivatives, PRBS properties, spec validation."""

import math

import numpy as np
import pytest
from tcs_identifier.core import signals
from tcs_identifier.core.signals import describe, make_signal, SignalSpecError

T = np.linspace(-3.0, 250.0, 2001)


def _central_difference(sig, t, h=1e-5):
    return (sig.value(t + h) - sig.value(t - h)) / (2 * h)


SMOOTH_SPECS = [
    {'type': 'sine', 'amplitude': 1.5, 'omega': 0.7, 'phase': 0.3, 'offset': -0.2},
    {'type': 'multisine', 'components': [{'amplitude': 1, 'omega': 0.2},
                                         {'amplitude': 0.5, 'omega': 5.0, 'phase': 1.0}],
     'offset': 0.1},
    {'type': 'chirp', 'amplitude': 2.0, 'omega0': 0.1, 'omega1': 3.0, 'duration': 100.0},
    {'type': 'chirp', 'amplitude': 1.0, 'omega0': 0.2, 'omega1': 4.0, 'duration': 80.0,
     'method': 'logarithmic', 'phase': 0.5},
    {'type': 'chirp', 'amplitude': 1.0, 'omega0': 3.0, 'omega1': 0.5, 'duration': 50.0},
    {'type': 'sum', 'terms': [1.5, {'type': 'sine', 'omega': 2.0}], 'offset': 0.5},
    3.25,
]


@pytest.mark.parametrize('spec', SMOOTH_SPECS)
def test_derivative_matches_finite_differences(spec):
    sig = make_signal(spec)
    # Away from the chirp's sweep end (a kink of omega(t), where the value stays C1).
    t = T[np.abs(T - 100.0) > 1e-3]
    np.testing.assert_allclose(sig.derivative(t), _central_difference(sig, t), atol=2e-6)


def test_closed_forms():
    t = T
    s = make_signal({'type': 'sine', 'amplitude': 1.5, 'omega': 0.7, 'phase': 0.3,
                     'offset': -0.2})
    np.testing.assert_allclose(s.value(t), 1.5 * np.sin(0.7 * t + 0.3) - 0.2, rtol=0,
                               atol=1e-14)
    np.testing.assert_allclose(s.derivative(t), 1.05 * np.cos(0.7 * t + 0.3), atol=1e-14)
    m = make_signal(SMOOTH_SPECS[1])
    want = 0.1 + np.sin(0.2 * t) + 0.5 * np.sin(5 * t + 1)
    np.testing.assert_allclose(m.value(t), want, atol=1e-14)
    c = make_signal({'type': 'constant', 'value': 2.0, 'offset': 0.5})
    assert c.value(7.0) == 2.5 and c.derivative(7.0) == 0.0


def test_linear_chirp_closed_form_and_hold():
    sig = make_signal(SMOOTH_SPECS[2])
    w0, w1, dur = 0.1, 3.0, 100.0
    t = np.linspace(0, dur, 501)
    theta = w0 * t + (w1 - w0) * t ** 2 / (2 * dur)
    np.testing.assert_allclose(sig.value(t), 2.0 * np.sin(theta), atol=1e-9)
    # After the sweep the frequency holds omega1, phase continuous.
    t2 = np.linspace(dur, dur + 50, 201)
    theta_end = w0 * dur + (w1 - w0) * dur / 2
    np.testing.assert_allclose(sig.value(t2), 2.0 * np.sin(theta_end + w1 * (t2 - dur)),
                               atol=1e-9)
    np.testing.assert_allclose(sig.derivative(t2),
                               2.0 * w1 * np.cos(theta_end + w1 * (t2 - dur)), atol=1e-9)


def test_log_chirp_instantaneous_frequency():
    sig = make_signal(SMOOTH_SPECS[3])
    t = np.linspace(0, 80, 9)
    # theta' = omega0 (omega1/omega0)^(t/T): the derivative's envelope.
    omega = 0.2 * (4.0 / 0.2) ** (t / 80.0)
    theta = 0.2 * 80 / math.log(20.0) * ((4.0 / 0.2) ** (t / 80.0) - 1) + 0.5
    np.testing.assert_allclose(sig.value(t), np.sin(theta), atol=1e-9)
    np.testing.assert_allclose(sig.derivative(t), omega * np.cos(theta), atol=1e-9)


def test_scalar_and_array_shapes():
    sig = make_signal(signals.PAPER_EXAMPLE1_G)
    assert isinstance(sig.value(1.0), float)
    assert isinstance(sig.derivative(np.float64(1.0)), float)
    t = np.arange(12.0).reshape(3, 4)
    assert sig.value(t).shape == (3, 4)
    assert make_signal(2.0).value(t).shape == (3, 4)
    assert make_signal(2.0).derivative(t).shape == (3, 4)


def test_paper_inputs():
    g1 = make_signal(signals.PAPER_EXAMPLE1_G)
    g2 = make_signal(signals.PAPER_EXAMPLE2_G)
    assert g1.value(5.0) == pytest.approx(1.5)          # 1.5 sin(0.1 pi 5)
    assert g1.derivative(0.0) == pytest.approx(1.5 * 0.1 * math.pi)
    assert g2.value(10.0) == pytest.approx(1.0)         # sin(0.05 pi 10)
    assert make_signal(signals.PAPER_EXAMPLE1_G1).value(2.5) == pytest.approx(
        1.5 * math.sin(0.25 * math.pi))


def test_square_wave():
    sig = make_signal({'type': 'square', 'amplitude': 2.0, 'omega': 1.3, 'phase': 0.4,
                       'offset': 0.5})
    t = np.linspace(0, 50, 20001)
    v = sig.value(t)
    assert set(np.unique(v)) == {-1.5, 2.5}
    s = np.sin(1.3 * t + 0.4)
    away = np.abs(s) > 1e-6
    np.testing.assert_array_equal(v[away], 0.5 + 2.0 * np.sign(s[away]))
    assert np.all(sig.derivative(t) == 0.0)
    # Right-continuous: at a rising crossing the value is already +amplitude.
    rising = (2 * math.pi - 0.4) / 1.3
    assert sig.value(rising + 1e-12) == 2.5 and sig.value(rising - 1e-9) == -1.5


def _windows(bits, order):
    n = bits.size
    ext = np.concatenate([bits, bits[:order - 1]]).astype(np.int64)
    w = np.zeros(n, dtype=np.int64)
    for j in range(order):
        w = (w << 1) | ext[j:j + n]
    return w


@pytest.mark.parametrize('order', range(2, 17))
def test_lfsr_is_maximum_length(order):
    sig = make_signal({'type': 'prbs', 'bit_period': 1.0, 'order': order})
    period = 2 ** order - 1
    bits = sig.bits(np.arange(period))
    # A maximum-length sequence shows every nonzero order-bit window exactly once per period.
    w = _windows(bits, order)
    assert np.unique(w).size == period and w.min() > 0
    np.testing.assert_array_equal(sig.bits(np.arange(period, 2 * period)), bits)


def test_prbs_values_seed_and_bit_period():
    spec = {'type': 'prbs', 'amplitude': 0.7, 'bit_period': 0.25, 'order': 9, 'seed': 5,
            'offset': 1.0}
    sig = make_signal(spec)
    t = np.arange(4000) / 100.0
    v = sig.value(t)
    assert set(np.unique(v)) == {1.0 - 0.7, 1.0 + 0.7}
    # Constant within each bit, bit n on [n T_b, (n+1) T_b): 25 samples per bit here.
    per_bit = v.reshape(-1, 25)
    assert np.all(per_bit == per_bit[:, :1])
    np.testing.assert_array_equal(
        per_bit[:, 0], np.where(sig.bits(np.arange(160)), 1.0 + 0.7, 1.0 - 0.7))
    np.testing.assert_array_equal(make_signal(spec).value(t), v)
    other = make_signal(dict(spec, seed=6)).value(t)
    assert np.any(other != v)
    assert np.all(sig.derivative(t) == 0.0)


def test_random_bit_prbs_is_reproducible_and_order_independent():
    spec = {'type': 'prbs', 'amplitude': 1.0, 'bit_period': 0.1, 'seed': 42}
    sig = make_signal(spec)
    t = np.arange(0, 2000, 0.05)
    v = sig.value(t)
    perm = np.random.default_rng(0).permutation(t.size)
    np.testing.assert_array_equal(make_signal(spec).value(t[perm]), v[perm])
    bits = sig.bits(np.arange(20000))
    assert abs(bits.mean() - 0.5) < 0.02
    assert np.any(make_signal(dict(spec, seed=43)).bits(np.arange(200)) != bits[:200])


def test_spec_round_trip():
    for spec in SMOOTH_SPECS + [{'type': 'prbs', 'bit_period': 0.5, 'order': 7, 'seed': 3},
                                {'type': 'square', 'omega': 2.0}]:
        sig = make_signal(spec)
        again = make_signal(sig.spec)
        np.testing.assert_array_equal(again.value(T), sig.value(T))


@pytest.mark.parametrize('spec, message', [
    ({'type': 'multisine', 'components': [{'omega': 1}, {'amplitude': 1, 'omega': -1}]},
     "signal 'g': multisine component 2: 'omega' must be a positive number, got -1"),
    ({'type': 'sinus', 'omega': 1}, "signal 'g': unknown signal type 'sinus'"),
    ({'type': 'sine', 'omega': 1, 'frequency': 2}, "signal 'g': unknown field 'frequency'"),
    ({'type': 'sine'}, "signal 'g': missing required field 'omega'"),
    ({'omega': 1}, "signal 'g': missing required field 'type'"),
    ({'type': 'sine', 'omega': 'fast'}, "'omega' must be a positive number, got 'fast'"),
    ({'type': 'sine', 'omega': 1, 'amplitude': float('nan')}, "'amplitude' must be a finite"),
    ({'type': 'sine', 'omega': 1, 'phase': True}, "'phase' must be a finite number, got True"),
    ({'type': 'square', 'omega': 0}, "'omega' must be a positive number, got 0"),
    ({'type': 'prbs', 'bit_period': -0.1}, "'bit_period' must be a positive number"),
    ({'type': 'prbs', 'bit_period': 0.1, 'order': 1}, "'order' must be an integer from 2"),
    ({'type': 'prbs', 'bit_period': 0.1, 'seed': 1.5}, "'seed' must be a non-negative integer"),
    ({'type': 'chirp', 'omega0': 1, 'omega1': 2, 'duration': 10, 'method': 'cubic'},
     "'method' must be 'linear' or 'logarithmic'"),
    ({'type': 'chirp', 'omega0': 0, 'omega1': 2, 'duration': 10, 'method': 'logarithmic'},
     "'omega0' must be a positive number for a logarithmic chirp"),
    ({'type': 'chirp', 'omega0': 1, 'omega1': 2}, "missing required field 'duration'"),
    ({'type': 'multisine', 'components': []}, "'components' must be a non-empty list"),
    ({'type': 'multisine', 'components': [{'omega': 1, 'offset': 2}]},
     "multisine component 1: unknown field 'offset'"),
    ({'type': 'sum', 'terms': [1, {'type': 'sine', 'omega': 1, 'phase': 'x'}]},
     "signal 'g': sum term 2: 'phase' must be a finite number"),
    ({'type': 'sum', 'terms': 3}, "'terms' must be a non-empty list"),
    ('fast', "signal 'g': a signal spec must be a number or a mapping"),
])
def test_spec_errors_name_the_field(spec, message):
    with pytest.raises(SignalSpecError) as info:
        make_signal(spec, 'g')
    text = str(info.value)
    assert message in text
    assert '\n' not in text
    assert isinstance(info.value, ValueError)


def test_describe():
    assert describe(signals.PAPER_EXAMPLE1_G) == '1.5 sin(0.314159 t)'
    assert describe(2) == '2'
    text = describe({'type': 'prbs', 'bit_period': 0.5, 'order': 10, 'amplitude': 2})
    assert 'PRBS' in text and 'order 10' in text and '0.5 s' in text
    assert 'logarithmic' in describe(SMOOTH_SPECS[3])
    assert describe(SMOOTH_SPECS[1]) == '1 sin(0.2 t) + 0.5 sin(5 t + 1) + 0.1'
    assert 'sign(sin(2 t))' in describe({'type': 'square', 'omega': 2})
    assert make_signal(SMOOTH_SPECS[0]).describe() == describe(SMOOTH_SPECS[0])
