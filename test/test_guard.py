# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The trust rule and its safeguards on the core (core/guarded.py, trust, segments, divergence).

One noise-free 300 s run of Example 1 at 100 Hz is damaged the ways recorded data are
(a pause, a clock jump, a dropout, a short run, millisecond stamps, gains that diverge);
each time every physical parameter more than 5 % off must be untrusted with a reason,
and the undamaged parts must still give trusted results within 1 %.
"""

import numpy as np
import pytest

from tcs_identifier.core.guarded import Guard
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.models import load_model
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.core.session import Session
from tcs_identifier.core.summary import summarize
from tcs_identifier.core.trust import judge, Ledger
from tcs_identifier.data.jointstate import seconds_to_ns

TRUTH = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}


@pytest.fixture(scope='module')
def data():
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, v = simulate(plant, 300.0, 100.0)
    cols = dict(zip(plant.signal_names, v.T))
    names = Identifier('tracking').signal_names
    return t, np.column_stack([cols[s] for s in names])


def run_guarded(t, v, law=None, per_sample=False):
    """Run the samples through a Session (the one sample path); return guard, result, trust."""
    model = load_model('tracking')
    if law:
        model = load_model(model.source, {'law': dict(model.raw['law'], **law)})
    session = Session(Identifier(model))
    ns = seconds_to_ns(t)
    if per_sample:
        for tk, vk in zip(ns.tolist(), v.tolist()):
            session.feed(tk, vk)
        hist = None
    else:
        hist = session.feed_batch(ns, v).history
    guard, ident = session.guard, session.identifier
    res = summarize(ident, hist, TRUTH, guard=guard)
    trust = guard.trust(res['identifiable'], res['settled']) if hist is not None else None
    return guard, res, trust


def assert_never_wrong_and_trusted(res, trust):
    """Every physical parameter more than 5 % off is untrusted, with a reason."""
    for k, truth in TRUTH.items():
        v = res['parameters'][k]
        off = v is None or abs(v - truth) > 0.05 * abs(truth)
        if off:
            assert trust.trusted[k] is False, (k, v)
            assert trust.reasons[k]


def test_clean_run_is_trusted_within_one_percent(data):
    t, v = data
    guard, res, trust = run_guarded(t, v)
    assert trust.all_trusted, trust.reasons
    for k, truth in TRUTH.items():
        assert abs(res['parameters'][k] - truth) < 0.01 * truth
    assert guard.ledger.counts == {'start': 1}


@pytest.mark.parametrize('at', [30.0, 150.0, 270.0])
@pytest.mark.parametrize('jump', [3600.0, 86400.0])
def test_pause_or_clock_jump_restarts_and_is_judged(data, at, jump):
    t, v = data
    t = t.copy()
    t[t >= at] += jump
    guard, res, trust = run_guarded(t, v)
    assert guard.ledger.counts.get('gap') == 1
    assert_never_wrong_and_trusted(res, trust)
    for k, truth in TRUTH.items():      # the estimates were kept: no 1e11 .. 1e15
        assert abs(res['parameters'][k] - truth) < 0.05 * truth
    if 300.0 - at < 70.0:               # warm-up 20 s + window 50 s since the gap
        assert not any(trust.trusted.values())
        assert trust.reasons['k'].startswith('gap at t=%g s: filters restarted' % (at + jump))
    else:
        assert trust.all_trusted, trust.reasons


def test_dropout_of_five_seconds(data):
    t, v = data
    keep = (t < 30.0) | (t >= 35.0)
    guard, res, trust = run_guarded(t[keep], v[keep])
    assert guard.ledger.counts.get('gap') == 1
    assert_never_wrong_and_trusted(res, trust)
    assert trust.all_trusted


@pytest.mark.parametrize('seconds', [0.0, 5.0, 30.0, 69.0])
def test_short_runs_are_warming_up(data, seconds):
    t, v = data
    n = int(seconds * 100) + 1
    guard, res, trust = run_guarded(t[:n], v[:n])
    assert not any(trust.trusted.values())
    assert all(r.startswith('warming up: ') for r in trust.reasons.values()), trust.reasons


def test_no_sample_says_so():
    trust = judge({'a': 1.0}, {}, {'a': True}, {'a': True}, None, Ledger(), 20.0, 50.0)
    assert trust.trusted == {'a': False}
    assert trust.reasons == {'a': 'no sample processed'}


def test_millisecond_stamps_are_refused_with_a_hint(data):
    t, _ = data
    guard = Guard(Identifier('tracking'))
    problem = guard.check_period(float(np.median(np.diff(t * 1000.0))))
    assert 'give --time-unit ms' in problem
    assert guard.check_period(float(np.median(np.diff(t)))) is None
    problem = guard.check_period(float(np.median(np.diff(t * 1e9))))
    assert 'give --time-unit ns' in problem


@pytest.mark.parametrize('law', [{'gamma': 1000.0}, {'gamma': 300.0}, {'power_window': 0.1}])
def test_diverging_gains_are_refused_up_front(law):
    model = load_model('tracking')
    model = load_model(model.source, {'law': dict(model.raw['law'], **law)})
    problem = Guard(Identifier(model)).check_period(0.01)
    assert problem and 'can only diverge' in problem


def test_divergence_stops_adaptation_and_restores(data):
    """gain_scaling none has no up-front bound: --gamma 5000 diverges and is caught."""
    t, v = data
    guard, res, trust = run_guarded(t, v, {'gain_scaling': 'none', 'gamma': 5000.0})
    assert guard.ledger.diverged is not None
    assert not guard.ident.adaptation
    assert not any(trust.trusted.values())
    assert all(r.startswith('diverged at t=') for r in trust.reasons.values())
    assert all(np.isfinite(guard.ident.estimates))
    assert np.max(np.abs(guard.ident.estimates)) < 1e6     # restored, not 1e24


@pytest.mark.parametrize('law', [{'gamma': 300.0}, {'gamma': 1000.0}, {'power_window': 0.1}])
def test_gains_past_the_bound_are_never_trusted_wrong(data, law):
    """Past the stated bound the robust defaults keep the law bounded but wrong: untrusted."""
    t, v = data
    guard, res, trust = run_guarded(t, v, law)
    assert_never_wrong_and_trusted(res, trust)
    assert not all(trust.trusted.values())


def test_admissible_gain_is_not_refused_and_converges(data):
    t, v = data
    assert Guard(Identifier('tracking')).check_period(0.01) is None
    guard, res, trust = run_guarded(t, v, {'gamma': 100.0})
    assert guard.ledger.diverged is None
    assert trust.all_trusted


def test_live_steps_equal_the_batch(data):
    t, v = data
    t = t[:8001].copy()
    v = v[:8001]
    t[t >= 40.0] += 600.0
    batch, res_b, _ = run_guarded(t, v)
    live, res_l, _ = run_guarded(t, v, per_sample=True)
    assert live.ledger.counts == batch.ledger.counts == {'start': 1, 'gap': 1}
    np.testing.assert_allclose(live.ident.estimates, batch.ident.estimates, rtol=1e-9,
                               atol=1e-12)


def test_gaps_and_lost_samples_are_counted_alike_in_batch_and_live():
    """One rule (the gate's nominal period): a 8 s pause is a gap, 3 missing samples lost."""
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, v = simulate(plant, 3.0, 100.0)
    v = v[:, :5]
    t = np.concatenate([t[:100], 1.03 + t[:100], 10.0 + t[:100]])
    v = np.concatenate([v[:100], v[:100], v[:100]])
    for per_sample in (False, True):
        guard, _, _ = run_guarded(t, v, per_sample=per_sample)
        assert guard.ledger.counts == {'start': 1, 'gap': 1}, per_sample
        assert guard.ledger.lost == 3            # 1.00, 1.01, 1.02
        assert guard.period == pytest.approx(0.01)


def test_lost_samples_in_the_window_make_results_untrusted(data):
    t, v = data
    keep = np.ones(t.shape[0], dtype=bool)
    keep[-5000::3] = False          # a third of the last 50 s lost, in steps of 2 periods
    guard, res, trust = run_guarded(t[keep], v[keep])
    assert guard.ledger.lost > 1000
    assert not any(trust.trusted.values())
    assert all(r.startswith('lost ') for r in trust.reasons.values()), trust.reasons


def test_live_settled_agrees_with_the_history(data):
    """Without a history (the node) the kept estimates give the same verdicts."""
    t, v = data
    for n in (30001, 15001, 9001):
        guard, res, _ = run_guarded(t[:n], v[:n])
        assert guard.settled() == res['settled'], n
    guard, res, _ = run_guarded(t[:6001], v[:6001])
    assert set(guard.settled().values()) == {None} == set(res['settled'].values())


def test_health_levels(data):
    from tcs_identifier.core.guarded import health
    t, v = data
    guard, res, _ = run_guarded(t, v)
    level, message, pairs = health(guard, res['identifiable'])
    assert (level, message) == ('OK', '')
    assert dict(pairs)['trusted k'] is True and dict(pairs)['lost samples'] == 0
    guard, res, _ = run_guarded(t[:2001], v[:2001])
    level, message, pairs = health(guard, res['identifiable'])
    assert level == 'WARN' and message.startswith('not trusted: warming up: 20 of 70 s')
    assert message.endswith('(all)')
    assert dict(pairs)['reason a_x'].startswith('warming up')
    guard, res, _ = run_guarded(t, v, {'gain_scaling': 'none', 'gamma': 5000.0})
    level, message, pairs = health(guard, res['identifiable'])
    assert level == 'ERROR' and message.startswith('diverged at t=')
    keep = np.ones(t.shape[0], dtype=bool)
    keep[-5000::3] = False
    guard, res, _ = run_guarded(t[keep], v[keep])
    level, message, _ = health(guard, res['identifiable'])
    assert level == 'ERROR' and 'lost' in message


def test_live_misfit_untrusts_estimates_stuck_by_a_tiny_gain(data):
    """
    A gain too small to converge leaves estimates that stand still far off (live, no history).

    The node's per-sample path keeps one prediction error per check: the smooth misfit
    (RMS(e) / RMS(z) above 5 %) makes them untrusted as offline; a converged run is not
    touched.
    """
    from tcs_identifier.core.guarded import health
    t, v = data
    guard, res, _ = run_guarded(t, v, {'gamma': 1e-4}, per_sample=True)
    level, message, pairs = health(guard, res['identifiable'])
    pairs = dict(pairs)
    off = [k for k, truth in TRUTH.items()
           if abs(res['parameters'][k] - truth) > 0.05 * abs(truth)]
    assert off, 'the case must leave estimates far off'
    assert guard.misfits()
    for k in off:
        assert pairs['trusted ' + k] is False, k
        assert 'does not fit the data' in pairs['reason ' + k], pairs['reason ' + k]
    assert level == 'WARN'
    guard, res, _ = run_guarded(t, v, per_sample=True)
    assert guard.misfits() == set()
    level, message, pairs = health(guard, res['identifiable'])
    assert (level, message) == ('OK', '')


def test_live_misfit_ignores_noise_dominated_errors(data):
    """At 5 % measurement noise the prediction error is noise, not a misfit."""
    from tcs_identifier.core.guarded import health
    t, v = data
    rng = np.random.default_rng(3)
    noisy = v + 0.05 * np.sqrt(np.mean(v ** 2, axis=0)) * rng.standard_normal(v.shape)
    guard, res, _ = run_guarded(t, noisy, per_sample=True)
    assert guard.misfits() == set()
    _, _, pairs = health(guard, res['identifiable'])
    assert not any('does not fit' in str(r) for k, r in pairs if k.startswith('reason '))
