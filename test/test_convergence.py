# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Convergence to known parameters with the shipped model files' defaults unchanged.

Example 1 (tracking, eqs 31-36): a multi-sine input with several frequencies per channel
and g1 != g identifies all of (36.1) and (36.2) within 1 % in 300 s at 100 Hz, for the
paper's parameters and two other sets; the paper's single sinusoid identifies (36.1) but
leaves (36.2) rank-deficient, and the identifier says so.  Example 2 (corrector, eq 38):
all eight physical parameters within 5 % in 1000 s at 100 Hz on a few sines.
"""

import numpy as np
import pytest

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.core.signals import make_signal


RICH = inputs('tracking', 'rich')
PRBS = {'g': {'type': 'prbs', 'amplitude': 1.0, 'bit_period': 0.5, 'seed': 1},
        'g1': {'type': 'prbs', 'amplitude': 1.0, 'bit_period': 0.7, 'seed': 2}}
TRACKING_SETS = {
    'paper': None,
    'slow': {'a_x': 0.8, 'b_x': 1.5, 'a_y': 4.0, 'b_y': 2.0, 'k': 2.0},
    'fast': {'a_x': 2.5, 'b_x': 0.7, 'a_y': 8.0, 'b_y': 0.5, 'k': 8.0},
}
CORRECTOR_SETS = {
    'paper': None,
    'other': {'alpha1': 2.0, 'beta1': 1.5, 'alpha2': 1.5, 'mu2': 4.0, 'beta2': 3.0,
              'alpha01': 2.0, 'alpha02': 3.0, 'beta0': 2.0},
}


def identify(system, parameters, excitation, duration, rate=100.0):
    plant = make_plant(system, parameters, excitation)
    t, v = simulate(plant, duration, rate)
    ident = Identifier(system)
    cols = dict(zip(plant.signal_names, v.T))
    hist = ident.run(t, np.column_stack([cols[s] for s in ident.signal_names]))
    return plant, ident, hist


def model_truth(p, mu1=1.5):
    """(36.1) and (36.2) parameters from the physical ones (method notes)."""
    return {'ahat_x': -p['a_x'], 'bhat_x': p['b_x'], 'ahat_y': mu1 - p['a_y'],
            'ahat_py': mu1 * (p['a_y'] - mu1), 'ahat_theta': p['b_y'],
            'ahat_upsilon': -p['b_y'] * p['k']}


def relative_errors(estimates, truth):
    return {k: abs(estimates[k] - v) / abs(v) for k, v in truth.items()}


@pytest.mark.parametrize('name', sorted(TRACKING_SETS))
def test_tracking_rich_input_identifies_everything_within_one_percent(name):
    plant, ident, _ = identify('tracking', TRACKING_SETS[name], RICH, 300.0)
    model_err = relative_errors(ident.estimates_dict(), model_truth(plant.parameters))
    phys_err = relative_errors(ident.physical_dict(), plant.parameters)
    assert max(model_err.values()) < 0.01, model_err
    assert max(phys_err.values()) < 0.01, phys_err
    assert all(ident.identifiability().identifiable.values())


def test_tracking_prbs_input_identifies_everything_within_one_percent():
    plant, ident, _ = identify('tracking', None, PRBS, 300.0)
    phys_err = relative_errors(ident.physical_dict(), plant.parameters)
    assert max(phys_err.values()) < 0.01, phys_err


def test_paper_single_sinusoid_identifies_36_1_and_flags_36_2():
    plant, ident, hist = identify('tracking', None, None, 300.0)
    # The plant's default input is the paper's: g = g1 = 1.5 sin(0.1 pi t).
    paper = make_signal({'type': 'sine', 'amplitude': 1.5, 'omega': 0.1 * np.pi})
    plant.reset()
    plant.advance(2.5)
    g, g1 = plant.sample()[:2]
    assert g == pytest.approx(paper.value(2.5)) and g1 == pytest.approx(paper.value(2.5))
    truth = model_truth(plant.parameters)
    est = ident.estimates_dict()
    err = relative_errors(est, truth)
    assert err['ahat_x'] < 0.01 and err['bhat_x'] < 0.01
    flags = ident.identifiability().identifiable
    assert flags['ahat_x'] and flags['bhat_x']
    assert not any(flags[p] for p in ('ahat_y', 'ahat_py', 'ahat_theta', 'ahat_upsilon'))
    # The flag is right: the (36.2) estimates are wrong although the prediction error is tiny.
    assert max(err[p] for p in ('ahat_y', 'ahat_py', 'ahat_theta', 'ahat_upsilon')) > 0.5
    tail = hist.t > 270.0
    assert np.sqrt(np.mean(hist.errors[tail, 1] ** 2)) < 1e-3


@pytest.mark.parametrize('name', sorted(CORRECTOR_SETS))
def test_corrector_few_sines_identifies_all_eight_within_five_percent(name):
    plant, ident, _ = identify('corrector', CORRECTOR_SETS[name], inputs('corrector', 'rich'),
                               1000.0)
    phys_err = relative_errors(ident.physical_dict(), plant.parameters)
    assert set(phys_err) == {'alpha1', 'beta1', 'alpha2', 'mu2', 'beta2', 'alpha01',
                             'alpha02', 'beta0'}
    assert max(phys_err.values()) < 0.05, phys_err
    assert all(ident.identifiability().identifiable.values())
