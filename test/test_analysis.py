# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""The paper's analysis (core/analysis): EC (8), directions, advice, secants (18), Theorem 4."""

import math

import numpy as np
import pytest
from tcs_identifier.core.analysis import AnalysisError, analyze, needed_signals, true_thetas
from tcs_identifier.core.analysis.excitation import scalar_ec, vector_ec
from tcs_identifier.core.analysis.live import LiveAnalysis
from tcs_identifier.core.analysis.recording import record
from tcs_identifier.core.analysis.windows import sliding_means
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.models import find_model, load_model
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
import yaml


def _analyze(model, plant, duration=200.0, rate=50.0, **kw):
    t, v = simulate(plant, duration, rate)
    sig = dict(zip(plant.signal_names, v.T))
    truth = dict(plant.parameters)
    return analyze(model, t, {n: sig[n] for n in needed_signals(model)}, truth, **kw)


@pytest.fixture(scope='module')
def tracking():
    return load_model('tracking')


@pytest.fixture(scope='module')
def paper(tracking):
    return _analyze(tracking, make_plant('tracking', None, inputs('tracking', 'paper')))


@pytest.fixture(scope='module')
def rich(tracking):
    return _analyze(tracking, make_plant('tracking', None, inputs('tracking', 'rich')))


# -- excited directions ---------------------------------------------------------------------

def test_paper_input_leaves_two_unexcited_directions_in_36_2(paper):
    exc = paper.result['excitation']
    assert exc['equations']['36.1']['unexcited'] == []
    assert exc['equations']['36.1']['rank'] == 2
    un = exc['equations']['36.2']['unexcited']
    assert len(un) == 2
    assert exc['equations']['36.2']['rank'] == 2
    assert [u['equation'] for u in exc['unexcited']] == ['36.2', '36.2']
    for u in un:
        assert u['eigenvalue'] < 1e-8
        assert set(u['parameters']) <= {'ahat_y', 'ahat_py', 'ahat_theta', 'ahat_upsilon'}
        assert len(u['parameters']) >= 2
        assert 'not separately identifiable' in u['text']
        w = np.array(list(u['parameters'].values()))
        assert np.linalg.norm(w) == pytest.approx(1.0, abs=0.05)   # unit direction
    # the weakest direction is the one of the issue: 0.71 ahat_y - 0.70 ahat_py (+ a little)
    first = un[0]['parameters']
    assert first['ahat_y'] == pytest.approx(0.7, abs=0.05)
    assert first['ahat_py'] == pytest.approx(-0.7, abs=0.05)
    assert exc['equations']['36.2']['physical_not_identifiable'] == ['a_y', 'b_y', 'k']
    assert paper.result['summary']['36.2']['unexcited'] == 2
    assert paper.result['summary']['36.1']['unexcited'] == 0
    assert paper.result['summary']['36.1']['c1y_identifiable'] is True
    assert paper.result['summary']['36.2']['c1y_identifiable'] is False
    assert paper.result['summary']['input_s_synchronising'] is False


def test_unexcited_directions_leave_the_prediction_unchanged(paper):
    # Moving the (36.2) estimates along an unexcited direction (raw units) changes
    # theta^T P by a negligible amount over the span, against a unit move of one parameter.
    tr = paper.trace
    sl = tr.t >= paper.result['window']['t0']
    idx = [2, 3, 4, 5]
    p = tr.phi[sl, 1][:, idx]
    for u in paper.result['excitation']['equations']['36.2']['unexcited']:
        names = ('ahat_y', 'ahat_py', 'ahat_theta', 'ahat_upsilon')
        w = np.array([u['parameters_raw'][n] for n in names])
        moved = np.sqrt(np.mean((p @ w) ** 2))
        assert moved < 1e-6 * np.sqrt(np.mean(p[:, 0] ** 2))


def test_rich_input_excites_every_direction(rich):
    exc = rich.result['excitation']
    assert exc['unexcited'] == []
    assert exc['equations']['36.2']['rank'] == 4
    assert exc['equations']['36.2']['condition_number'] < 1e3
    assert rich.result['advice']['needed'] is False
    assert rich.result['summary']['input_s_synchronising'] is True
    assert all(rich.result['excitation_constancy']['generalised_inputs'][e]['holds']
               for e in ('36.1', '36.2'))


def test_paper_input_fails_ec_of_p_and_theorem_5(paper):
    ec = paper.result['excitation_constancy']
    assert ec['generalised_inputs']['36.1']['holds'] is True
    assert ec['generalised_inputs']['36.2']['holds'] is False
    assert ec['signals']['g']['holds'] is True       # a sinusoid has power: (8) holds for g
    th = paper.result['theorems_4_5']['equations']['36.2']
    assert th['theorem'] == 5 and th['holds'] is False
    assert th['pi_P'] == pytest.approx(0.0, abs=1e-9)
    assert 'biased estimates' in th['meaning']


# -- EC (8) against a hand computation -------------------------------------------------------

def test_ec_bounds_match_hand_computation():
    # s = c + A sin(w t): (1/T) int_tau^{tau+T} s^2 dt in closed form.
    c, a, w, big_t = 0.5, 2.0, 1.3, 4.0
    t = np.linspace(0.0, 60.0, 60001)
    s = c + a * np.sin(w * t)
    res = scalar_ec(t, s, big_t, 1e-4)
    starts, _ = sliding_means(t, s ** 2, big_t)

    def mean(tau):
        b = tau + big_t
        return (c ** 2 + a ** 2 / 2 - a ** 2 / (4 * w * big_t) * (np.sin(2 * w * b)
                                                                  - np.sin(2 * w * tau))
                + 2 * a * c / (w * big_t) * (np.cos(w * tau) - np.cos(w * b)))
    exact = mean(starts)
    assert res['alpha_min'] == pytest.approx(exact.min(), rel=1e-6)
    assert res['alpha_max'] == pytest.approx(exact.max(), rel=1e-6)
    assert res['pointwise_max'] == pytest.approx((c + a) ** 2, rel=1e-6)
    assert res['pointwise_min'] == pytest.approx(0.0, abs=1e-6)   # s crosses zero
    assert res['holds'] is True


def test_ec_of_constant_zero_and_decaying_signals():
    t = np.linspace(0.0, 100.0, 10001)
    const = scalar_ec(t, np.full_like(t, 2.0), 10.0, 1e-4)
    assert const['holds'] is True and const['constant'] is True
    assert const['alpha_min'] == pytest.approx(4.0) and const['alpha_max'] == pytest.approx(4.0)
    assert 'constant' in const['reason']
    zero = scalar_ec(t, np.zeros_like(t), 10.0, 1e-4)
    assert zero['holds'] is False and 'zero' in zero['reason']
    decay = scalar_ec(t, np.exp(-t), 10.0, 1e-4)
    assert decay['holds'] is False


def test_vector_ec_of_quadrature_pair():
    t = np.linspace(0.0, 20 * math.pi, 40001)
    p = np.column_stack([np.sin(t), np.cos(t)])
    res = vector_ec(t, p, 2 * math.pi, 1e-4)     # whole periods: Gram = I / 2 in every window
    assert res['alpha_min'] == pytest.approx(0.5, rel=1e-4)
    assert res['alpha_max'] == pytest.approx(0.5, rel=1e-4)
    assert res['holds'] is True
    one = vector_ec(t, np.column_stack([np.sin(t), 2 * np.sin(t)]), 2 * math.pi, 1e-4)
    assert one['holds'] is False and one['alpha_min'] == pytest.approx(0.0, abs=1e-9)


# -- trace: the analysis sees what the identifier sees ---------------------------------------

def test_trace_regressors_equal_the_identifiers(tracking):
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, v = simulate(plant, 20.0, 50.0)
    ident = Identifier(tracking)
    values = v[:, [plant.signal_names.index(s) for s in ident.signal_names]]
    tr = record(ident, t, values)
    other = Identifier(tracking)
    for k in (0, 1, 250, t.shape[0] - 1):
        other.reset()
        other.run(t[:k + 1], values[:k + 1])
        np.testing.assert_allclose(tr.phi[k], other.regressors, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(tr.theta[k], other.estimates, rtol=0, atol=0)


# -- Theorem 4 ---------------------------------------------------------------------------------

def test_theorem4_bound_holds_when_the_condition_does():
    raw = yaml.safe_load(find_model('tracking').read_text())
    raw['equations'][0]['chi'] = 8.0     # chi_x = 8: the (linear) condition of Theorem 4 holds
    model = load_model(raw)
    res = _analyze(model, make_plant('tracking', None, inputs('tracking', 'rich')),
                   duration=250.0, rate=100.0)
    th = res.result['theorems_4_5']['equations']['36.1']
    assert th['theorem'] == 4 and th['reading'] == 'linear'
    assert th['holds'] is True and th['comparison_hurwitz'] is True
    assert th['lhs'] > 32 * th['theta_P']         # A_S Hurwitz exactly above 32 theta_P
    assert 0 < th['upsilon'] < 0.5
    s = th['series']
    assert len(s['t']) == len(s['V_e']) == len(s['bound_V_e'])
    # The consistent reading's bound holds over the whole span, from s(t0) = V(t0) ...
    assert th['bound_held'] is True and th['bound_violated_fraction'] == 0.0
    assert th['verdict'] == 'held'
    assert th['V_Delta_final'] <= th['bound_final'][1]
    # ... while the printed eta (lambda_min squared, 25x larger here) promises a decay the
    # data break on a large part of the span, from either start: it is contradicted.
    printed = th['readings']['printed']
    assert printed['eta'] == pytest.approx(th['eta'] * th['lambda_min_gamma'])
    assert printed['guaranteed'] is True and printed['verdict'] == 'violated'
    assert printed['bound_violated_fraction'] > 0.2
    assert printed['bound_held_from_window_max'] is False


def test_theorem4_fails_as_reported_for_the_shipped_gains(rich):
    th = rich.result['theorems_4_5']['equations']['36.1']
    assert th['holds'] is False and th['verdict'] == 'vacuous'
    assert th['lhs'] == pytest.approx(1.5 ** 2 * th['eta'])
    assert th['eta'] == pytest.approx(th['pi_P'] * th['lambda_min_gamma'])
    assert th['rhs'] == pytest.approx(8 * th['theta_P'])
    assert 'would hold with' in th['meaning'] and 'not guaranteed' in th['meaning']
    printed = th['readings']['printed']
    assert printed['eta'] == pytest.approx(th['pi_P'] * th['lambda_min_gamma'] ** 2)
    assert printed['lhs'] == pytest.approx(1.5 ** 2 * printed['eta'])
    # Theorem 5 prints eta linear: one reading
    th5 = rich.result['theorems_4_5']['equations']['36.2']
    assert list(th5['readings']) == ['linear']
    assert th5['eta'] == pytest.approx(th5['pi_P'] * th5['lambda_min_gamma'])


def test_theorem4_linear_reading_agrees_with_V_Delta_on_the_corrector_paper_input():
    # Issue 23: model (40) with the paper's input g = sin(0.05 pi t), 1000 s at 100 Hz
    # (tcs-simulate corrector; tcs-demo --offline --input paper).  As printed the condition
    # holds and A_S is Hurwitz, so the theorem would promise V_Delta below a bound that falls
    # to ~5e-8; V_Delta falls from 2e-2 only to 2e-3.  Linear in lambda_min the condition
    # fails: no guarantee, and the decay rate its comparison system claims is below the
    # measured one, while the printed one claims 25x faster than the data decay.
    model = load_model('corrector')
    res = _analyze(model, make_plant('corrector', None, inputs('corrector', 'paper')),
                   duration=1000.0, rate=100.0)
    th = res.result['theorems_4_5']['equations']['40']
    printed, linear = th['readings']['printed'], th['readings']['linear']
    assert th['theorem'] == 4 and th['lambda_min_gamma'] > 100
    assert printed['holds'] is True and printed['comparison_hurwitz'] is True
    assert printed['verdict'] == 'violated' and printed['bound_violated_fraction'] > 0.99
    assert linear['holds'] is False and linear['verdict'] == 'vacuous' == th['verdict']
    assert th['bound_held'] is True        # the (growing) linear bound is not broken
    s = th['series']
    assert s['V_Delta'][-1] < 0.2 * s['V_Delta'][0]       # V_Delta does decay, slowly
    rate = th['V_Delta_decay_rate']
    assert linear['V_Delta_rate_claimed'] < rate < printed['V_Delta_rate_claimed'] / 10
    assert res.result['summary']['40']['verdict'] == 'vacuous'
    assert res.result['summary']['40']['verdict_printed'] == 'violated'


# -- true values ---------------------------------------------------------------------------------

@pytest.mark.parametrize('name, truth', [
    ('tracking', {'a_x': 0.8, 'b_x': 1.5, 'a_y': 4.0, 'b_y': 2.0, 'k': 1.5}),
    ('corrector', {'alpha1': 1.05, 'beta1': 3.5, 'alpha2': 2.2, 'mu2': 2.7, 'beta2': 2.2,
                   'alpha01': 3.0, 'alpha02': 5.03, 'beta0': 5.2}),
])
def test_true_values_invert_the_parameter_map(name, truth):
    model = load_model(name)
    th = true_thetas(model, truth)
    ident = Identifier(model)
    back = ident.physical(np.array([th[p] for p in model.params]))
    np.testing.assert_allclose(back, [truth[k] for k in ident.physical_names], rtol=1e-12)


# -- bad input -----------------------------------------------------------------------------------

def test_data_too_short_for_the_window(tracking):
    plant = make_plant('tracking')
    with pytest.raises(AnalysisError, match='less than one window'):
        _analyze(tracking, plant, duration=30.0, rate=20.0, window=50.0, t0=0.0)


def test_model_without_pairs_gives_null_verdict_with_reason():
    model = load_model('corrector')
    res = _analyze(model, make_plant('corrector'), duration=120.0, rate=20.0)
    cc = res.result['cross_connection']
    assert cc['verdict'] is None
    assert 'declares no structure pairs' in cc['reason']


# -- live -------------------------------------------------------------------------------------

@pytest.mark.parametrize('preset', ['paper', 'rich'])
def test_live_analysis_agrees_with_offline(tracking, preset, paper, rich):
    offline = {'paper': paper, 'rich': rich}[preset].result
    plant = make_plant('tracking', None, inputs('tracking', preset))
    t, v = simulate(plant, 200.0, 50.0)
    ident = Identifier(tracking)
    values = v[:, [plant.signal_names.index(s) for s in ident.signal_names]]
    live = LiveAnalysis(tracking)
    for k in range(t.shape[0]):
        ident.step(t[k], values[k])
        live.add(t[k], values[k], ident)
        if k == 3000:       # 60 s: not yet a window of steady-state data
            assert live.status(ident)['cross_connection']['verdict'] is None
            assert 'waiting' in live.status(ident)['cross_connection']['reason']
    st = live.status(ident)
    for eq in ('36.1', '36.2'):
        assert len(st[eq]['unexcited']) == len(offline['excitation']['equations'][eq]['unexcited'])
        assert st[eq]['ec_holds'] == offline['excitation_constancy']['generalised_inputs'][eq][
            'holds']
        assert st[eq]['theorem'] == offline['theorems_4_5']['equations'][eq]['theorem']
        assert st[eq]['condition_holds'] is False
    cc = st['cross_connection']
    assert cc['verdict'] == offline['cross_connection']['verdict'] == 'antisymmetric'
    np.testing.assert_allclose(cc['slopes'], offline['cross_connection']['slopes'], rtol=1e-9)
    kv = dict(live.key_values(ident))
    assert kv['(36.2) unexcited directions'] == (2 if preset == 'paper' else 0)
    assert kv['cross-connection (18)'].startswith('antisymmetric')
    assert kv['(36.2) Theorem 5 condition'].startswith('fails')
    # a reset of the identifier starts the live analysis afresh
    ident.reset()
    ident.step(t[0], values[0])
    live.add(t[0], values[0], ident)
    assert live.status(ident)['cross_connection']['verdict'] is None


def test_every_part_states_what_it_implements_and_its_window(paper):
    r = paper.result
    for part in ('excitation_constancy', 'excitation', 'advice', 'cross_connection',
                 'theorems_4_5', 'theorems_1_3'):
        assert r[part]['implements'], part
        assert r[part]['window'] == {'t0': 50.0, 't1': 200.0, 'T': 50.0}, part
    assert '(8)' in r['excitation_constancy']['implements']
    assert '(18)' in r['cross_connection']['implements']
    th = r['theorems_1_3']['equations']
    assert th['36.1']['evaluated'] is True and '(9)' in th['36.1']['implements']
    assert th['36.1']['A'] == ['ahat_x'] and th['36.1']['B'] == ['bhat_x']
    assert 0.0 <= th['36.1']['fraction_of_span_held'] <= 1.0
    assert th['36.2']['evaluated'] is False and 'state vector' in th['36.2']['missing']
