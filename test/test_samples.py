# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""SampleGate in a Session: every case of a stream is classified, counted, never corrupts."""

import math

import numpy as np
import pytest

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.models import load_model
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.samples import DROP, PROCESS, REASONS, RESET, SampleGate
from tcs_identifier.core.session import Session

RICH = {
    'g': {'type': 'multisine', 'components': [{'amplitude': 1.0, 'omega': 0.2},
                                              {'amplitude': 1.0, 'omega': 0.9},
                                              {'amplitude': 1.0, 'omega': 5.0}]},
    'g1': {'type': 'multisine', 'components': [{'amplitude': 1.0, 'omega': 7.0},
                                               {'amplitude': 1.0, 'omega': 7.7}]},
}


@pytest.fixture(scope='module')
def stream():
    """Return (t, rows as dicts by name) of 30 s of the tracking plant at 100 Hz."""
    plant = make_plant('tracking', None, RICH)
    t, values = simulate(plant, 30.0, 100.0)
    rows = [dict(zip(plant.signal_names, v)) for v in values.tolist()]
    return t, rows


def ns(t):
    """Return a stamp in seconds as integer nanoseconds (what a message carries)."""
    return int(round(float(t) * 1e9))


def offline(t, rows, ident=None):
    """Return an Identifier run offline on the rows (in the model's signal order)."""
    ident = ident or Identifier('tracking')
    values = np.array([[r[s] for s in ident.signal_names] for r in rows])
    ident.run(np.asarray(t), values)
    return ident


def new_session(**gate_options):
    """Return (identifier, gate, session) of the tracking model, the gate with these options."""
    ident = Identifier('tracking')
    gate = SampleGate(ident.signal_names, **gate_options)
    return ident, gate, Session(ident, gate)


def test_clean_stream_matches_offline(stream):
    t, rows = stream
    ident, gate, session = new_session()
    for tk, row in zip(t, rows):
        verdict = session.feed(ns(tk), row)
        assert verdict.reason == 'ok' and verdict.action == PROCESS
    assert gate.counts['ok'] == len(t) and gate.received == gate.processed == len(t)
    assert gate.rejected == 0
    assert gate.nominal_period == pytest.approx(0.01)
    ref = offline(t, rows)
    np.testing.assert_allclose(ident.estimates, ref.estimates, rtol=0, atol=1e-12)


def test_sequence_in_signal_order(stream):
    t, rows = stream
    ident, gate, session = new_session()
    for tk, row in zip(t[:50], rows[:50]):
        assert session.feed(ns(tk), [row[s] for s in ident.signal_names]).reason == 'ok'
    bad = session.feed(ns(t[50]), [1.0, 2.0])
    assert bad.reason == 'missing' and bad.action == DROP


def test_every_bad_case_is_counted_and_changes_nothing(stream):
    t, rows = stream
    ident, gate, session = new_session(loop_threshold=1.0)
    for tk, row in zip(t[:1000], rows[:1000]):
        session.feed(ns(tk), row)
    before = ident.estimates.copy()
    samples = ident.samples
    last = t[999]
    nan_row = dict(rows[1000], x=math.nan)
    inf_row = dict(rows[1000], y=math.inf)
    no_y = {k: v for k, v in rows[1000].items() if k != 'y'}
    cases = [
        (t[1000], nan_row, 'non_finite'),
        (t[1000], inf_row, 'non_finite'),
        (t[1000], no_y, 'missing'),
        (t[1000], dict(rows[1000], x='text'), 'non_finite'),
        (last, rows[1000], 'duplicate'),
        (last - 0.5, rows[1000], 'older'),
        (last - 0.5, rows[1000], 'older'),
    ]
    for tk, row, reason in cases:
        verdict = session.feed(ns(tk), row)
        assert verdict.reason == reason and verdict.action == DROP, (tk, reason)
        assert verdict.message
    np.testing.assert_array_equal(ident.estimates, before)
    assert ident.samples == samples and ident.t == last
    assert gate.counts['non_finite'] == 3 and gate.counts['missing'] == 1
    assert gate.counts['duplicate'] == 1 and gate.counts['older'] == 2
    assert gate.rejected == 7 and gate.processed == 1000
    # A stamp that is not a number cannot come as integer ns; the gate still refuses one.
    assert gate.check(math.nan, rows[1000]).reason == 'non_finite'
    # The stream goes on as if nothing happened: same result as offline on the good samples.
    for tk, row in zip(t[1000:2000], rows[1000:2000]):
        assert session.feed(ns(tk), row).reason == 'ok'
    ref = offline(t[:2000], rows[:2000])
    np.testing.assert_allclose(ident.estimates, ref.estimates, rtol=0, atol=1e-12)


def test_first_flag_once_per_reason(stream):
    t, rows = stream
    ident, gate, session = new_session()
    session.feed(ns(t[0]), rows[0])
    flags = [session.feed(ns(t[0]), rows[0]).first for _ in range(3)]
    assert flags == [True, False, False]


def test_gap_is_processed_and_counted(stream):
    t, rows = stream
    ident, gate, session = new_session(gap_factor=3.0)
    kept = list(range(0, 500)) + list(range(510, 1000))
    reasons = [session.feed(ns(t[k]), rows[k]).reason for k in kept]
    assert reasons.count('gap') == 1 and reasons[500] == 'gap'
    assert gate.counts['gap'] == 1 and gate.processed == len(kept)
    ref = offline(t[kept], [rows[k] for k in kept])
    np.testing.assert_allclose(ident.estimates, ref.estimates, rtol=0, atol=1e-12)


def test_backwards_jump_resets(stream):
    t, rows = stream
    ident, gate, session = new_session(loop_threshold=1.0)
    for tk, row in zip(t[:1500], rows[:1500]):
        session.feed(ns(tk), row)
    verdict = session.feed(ns(t[0]), rows[0])
    assert verdict.reason == 'loop' and verdict.action == RESET and verdict.processed
    assert 'reset' in verdict.message
    assert ident.samples == 1 and ident.t == t[0]
    for tk, row in zip(t[1:800], rows[1:800]):
        assert session.feed(ns(tk), row).reason == 'ok'
    ref = offline(t[:800], rows[:800])
    np.testing.assert_allclose(ident.estimates, ref.estimates, rtol=0, atol=1e-12)
    assert gate.counts['loop'] == 1 and gate.processed == 1500 + 800


def test_non_finite_regressor_from_the_identifier():
    model = load_model({
        'name': 'ratio', 'signals': ['u', 'z'],
        'equations': [{'name': 'e1', 'output': 'z', 'chi': 1.0, 'regressors': {'a': 'u / z'}}],
        'parameters': {'a_phys': 'a'}, 'law': {'type': 'gradient'}, 'excitation': {'window': 50.0},
    })
    ident = Identifier(model)
    gate = SampleGate(ident.signal_names)
    session = Session(ident, gate)
    assert session.feed(ns(0.0), {'u': 1.0, 'z': 1.0}).reason == 'ok'
    assert session.feed(ns(0.01), {'u': 1.0, 'z': 2.0}).reason == 'ok'
    before = ident.estimates.copy()
    verdict = session.feed(ns(0.02), {'u': 1.0, 'z': 0.0})
    assert verdict.reason == 'non_finite_regressor' and verdict.action == DROP
    np.testing.assert_array_equal(ident.estimates, before)
    assert ident.t == 0.01 and gate.last_t == 0.01
    assert session.feed(ns(0.03), {'u': 1.0, 'z': 2.0}).reason == 'ok'
    assert gate.counts['non_finite_regressor'] == 1


def test_given_nominal_period_and_clear(stream):
    t, rows = stream
    ident, gate, session = new_session(nominal_period=0.001, gap_factor=5.0)
    session.feed(ns(t[0]), rows[0])
    assert session.feed(ns(t[1]), rows[1]).reason == 'gap'
    gate.clear()
    assert gate.received == 0 and gate.last_t is None and set(gate.counts) == set(REASONS)


@pytest.mark.parametrize('kwargs', [{'loop_threshold': 0.0}, {'loop_threshold': math.inf},
                                    {'gap_factor': 1.0}, {'gap_factor': 'x'},
                                    {'nominal_period': -1.0}])
def test_bad_settings(kwargs):
    with pytest.raises(ValueError):
        SampleGate(('x',), **kwargs)
