# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The rls law's clean relay windows (docs/laws.md, "The (41) relay windows").

On a corrector parameter set and an input that the shipped files do not use, 1 %
relative noise: the windows bring (41) within 2 % where the plain regression is tens of
percent off; noise-free they cure the sampled relay; per sample through the Session
equals one batch to 1e-9 with the windows active; a model without a relay is untouched
bit for bit; the pieces (relay information, noise level, Schur elimination) do what
they say.
"""

import numpy as np
import pytest

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.laws.noiselevel import NOISE_SIZE, noise_update
from tcs_identifier.core.laws.relaywindows import eliminate, threshold
from tcs_identifier.core.models import load_model
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs, multisine
from tcs_identifier.core.relays import relays
from tcs_identifier.core.session import Session

THIRD = {'alpha1': 0.7, 'beta1': 2.5, 'alpha2': 3.0, 'mu2': 2.0, 'beta2': 1.2,
         'alpha01': 4.0, 'alpha02': 6.0, 'beta0': 3.0}
MS2 = {'g': multisine((1.0, 0.2), (0.8, 0.7), (0.5, 1.9))}


def record(parameters, spec, duration, noise, seed=1):
    """Return (plant, t, values in the corrector model's signal order)."""
    plant = make_plant('corrector', parameters, spec)
    t, v = simulate(plant, duration, 100.0, seed=seed, noise_relative=noise)
    order = [plant.signal_names.index(s) for s in load_model('corrector').signals]
    return plant, t, np.ascontiguousarray(v[:, order])


def worst(ident, truth):
    """Return the largest relative error of the physical parameters."""
    phys = ident.physical_dict()
    return max(abs(phys[k] / truth[k] - 1.0) for k in phys)


@pytest.fixture(scope='module')
def third_ms2_noisy():
    return record(THIRD, MS2, 120.0, 0.01)


def test_windows_bring_the_relay_model_within_two_percent_at_one_percent_noise(
        third_ms2_noisy):
    plant, t, v = third_ms2_noisy
    errors = {}
    for on in (True, False):
        ident = Identifier('corrector', {'type': 'rls', 'relay_windows': on})
        ident.run(t, v, record=False)
        errors[on] = worst(ident, plant.parameters)
    assert errors[True] < 0.02
    assert errors[False] > 0.2          # the plain regression: the relay bias


def test_windows_cure_the_sampled_relay_noise_free():
    plant, t, v = record(THIRD, inputs('corrector', 'rich'), 60.0, 0.0)
    errors = {}
    for on in (True, False):
        ident = Identifier('corrector', {'type': 'rls', 'relay_windows': on})
        ident.run(t, v, record=False)
        errors[on] = worst(ident, plant.parameters)
    assert errors[True] < 1e-3
    assert errors[False] > 0.01


def test_session_per_sample_equals_one_batch_with_windows_active(third_ms2_noisy):
    plant, t, v = third_ms2_noisy
    k = 3000                               # 30 s: windows from 2 s on
    stamps = (t[:k] * 1e9).round().astype(np.int64)
    batch = Session(Identifier('corrector', {'type': 'rls'})).feed_batch(stamps, v[:k])
    live = Session(Identifier('corrector', {'type': 'rls'}))
    for i in range(k):
        live.feed(int(stamps[i]), v[i])
        np.testing.assert_allclose(live.identifier.estimates, batch.history.theta[i],
                                   rtol=0, atol=1e-9)
    ident = live.identifier
    plain = Identifier('corrector', {'type': 'rls', 'relay_windows': False})
    plain.run(t[:k], v[:k], record=False)
    assert np.max(np.abs(plain.estimates - ident.estimates)) > 1e-3   # windows acted
    std, _ = ident.standard_deviations()
    assert std is not None and np.all(np.isfinite(std)) and np.all(std > 0)


def test_a_model_without_a_relay_is_untouched():
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, v = simulate(plant, 20.0, 100.0, seed=1, noise_relative=0.01)
    ident = Identifier('tracking', {'type': 'rls'})
    v = np.ascontiguousarray(v[:, [plant.signal_names.index(s) for s in ident.signal_names]])
    a = ident.run(t, v)
    off = Identifier('tracking', {'type': 'rls', 'relay_windows': False})
    b = off.run(t, v)
    assert np.array_equal(a.theta, b.theta) and np.array_equal(a.zhat, b.zhat)
    assert relays(ident.model, ident.chi).count == 0


def test_relay_information_of_the_corrector():
    model = load_model('corrector')
    r = relays(model, np.array([2.0, 2.0, 2.0]))
    keys = [a.key for a in model.switching]
    signs = {keys[k] for k in np.flatnonzero(r.signs[2])}
    assert r.signs[:2].sum() == 0 and len(signs) == 1 and 'x2' in signs.pop()
    assert r.terms[2] == ((2.0, 0), (3.0, 0))      # chi of (41) and the filter pole mu6
    r = relays(model, np.array([2.0, 2.0, 3.0]))   # chi = mu6: tau e^{-3 tau} as well
    assert r.terms[2] == ((3.0, 0), (3.0, 1))


def test_live_noise_level_of_a_switching_argument():
    rng = np.random.default_rng(4)
    n = 4000
    x = np.sin(np.arange(n) * 0.01 * 1.3) + 0.02 * rng.standard_normal(n)
    st = np.zeros(NOISE_SIZE)
    out = np.empty(1)
    for i in range(n):
        if i == 100:
            assert threshold(st, 0, 0, 3.0, 0.0) == -1.0     # warm-up: not known yet
        out[0] = x[i]
        noise_update(out, st, 0, 1, 0.01)
    level = threshold(st, 0, 0, 1.0, 0.0)
    assert level == pytest.approx(0.02, rel=0.05)
    assert threshold(st, 0, 0, 1.0, 0.1) == 0.0              # below the floor: noise-free


def test_schur_elimination_of_a_nuisance_block():
    rng = np.random.default_rng(2)
    a = rng.standard_normal((7, 7))
    f = a @ a.T + 7 * np.eye(7)
    keep = [0, 1, 2, 3, 6]
    want = f[np.ix_(keep, keep)] - f[np.ix_(keep, [4, 5])] @ np.linalg.solve(
        f[4:6, 4:6], f[np.ix_([4, 5], keep)])
    g = f.copy()
    eliminate(g, 4, 0, 2, 1e-8)
    np.testing.assert_allclose(g[np.ix_(keep, keep)], want, rtol=1e-12, atol=1e-12)
    assert np.array_equal(g[4:6, 4:6], 1e-8 * np.eye(2)) and not g[4:6, keep].any()


def test_run_time_changes_keep_the_windows_consistent(third_ms2_noisy):
    """Set chi of (41) to mu6 at run time (a double pole: tau e^{-3 tau}), then windows off."""
    plant, t, v = third_ms2_noisy
    ident = Identifier('corrector', {'type': 'rls'})
    ident.run(t[:2000], v[:2000], record=False)
    theta = ident.estimates
    ident.set_gains(chi={'41': 3.0})
    assert np.array_equal(ident.estimates, theta)
    ident.run(t[2000:6000], v[2000:6000], record=False)
    ident.set_gains(law_options={'relay_windows': False})
    ident.run(t[6000:8000], v[6000:8000], record=False)
    law = ident.law
    assert not ident._ls[law._offset('window_open'):law._offset('window_tau')].any()
    assert np.all(np.isfinite(ident.estimates))
    std, _ = ident.standard_deviations()
    assert std is not None and np.all(np.isfinite(std))
