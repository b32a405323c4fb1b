# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Session: one sample path, live (per sample) and offline (per batch) give the same result."""

from conftest import rich_tracking
import numpy as np
import pytest

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.models import load_model
from tcs_identifier.core.samples import SampleGate
from tcs_identifier.core.session import origin_of, seconds, Session

WALL = 1_790_000_000_123_456_789     # a wall-clock stamp (ns), off the whole second


@pytest.fixture(scope='module')
def rich():
    """Return (stamps in ns from WALL, values in the tracking model's signal order)."""
    return rich_tracking(30.0, WALL)


def spoiled(stamps, values):
    """Return the stream with a NaN, a repeated stamp, an older one and a replay (loop)."""
    stamps, values = stamps.copy(), values.copy()
    values[500, 2] = np.nan
    stamps[700] = stamps[699]
    stamps[900] = stamps[899] - 5_000_000
    return np.concatenate([stamps, stamps[:800]]), np.vstack([values, values[:800]])


def live(stamps, values, model='tracking'):
    """Feed sample by sample; return the session and the estimates after each processed one."""
    session = Session(Identifier(model))
    theta = []
    for stamp, row in zip(stamps.tolist(), values):
        if session.feed(stamp, row).processed:
            theta.append(session.identifier.estimates)
    return session, np.array(theta)


def test_time_origin_rule():
    assert origin_of(WALL) == 1_790_000_000_000_000_000
    assert origin_of(-1) == -1_000_000_000
    assert seconds(WALL + 1, origin_of(WALL)) == 0.123456790
    got = seconds(np.array([WALL, WALL + 1]), origin_of(WALL))
    assert got.tolist() == [seconds(WALL, origin_of(WALL)), 0.123456790]
    session = Session(Identifier('tracking'))
    assert session.seconds(WALL + 2_000_000_000) == 0.123456789    # fixes the origin
    assert session.seconds(WALL) == 0.123456789 - 2.0 == (WALL % 10**9 - 2 * 10**9) / 1e9
    session.identifier.reset()
    assert session.origin_ns == origin_of(WALL + 2_000_000_000)    # a reset keeps it
    session.clear()
    assert session.origin_ns is None


def test_batch_equals_per_sample_under_drop(rich):
    stamps, values = spoiled(*rich)
    one, theta = live(stamps, values)
    batch_session = Session(Identifier('tracking'))
    batch = batch_session.feed_batch(stamps, values)
    assert theta.shape == batch.history.theta.shape and batch.stop is None
    assert np.array_equal(theta, batch.history.theta)           # the same arithmetic
    assert one.gate.counts == batch_session.gate.counts
    counts = one.gate.counts
    # The replay (loop) repeats the NaN and the repeated stamp of its first 800 samples.
    assert (counts['non_finite'], counts['duplicate'], counts['older'], counts['loop']) == (
        2, 2, 1, 1)
    assert batch.index.shape[0] == len(stamps) - 5
    np.testing.assert_array_equal(batch.history.t,
                                  seconds(stamps[batch.index], origin_of(WALL)))


def test_batches_in_pieces_equal_one_batch(rich):
    stamps, values = spoiled(*rich)
    whole = Session(Identifier('tracking')).feed_batch(stamps, values)
    pieces = Session(Identifier('tracking'))
    parts = [pieces.feed_batch(stamps[a:a + 613], values[a:a + 613])
             for a in range(0, len(stamps), 613)]
    assert np.array_equal(np.vstack([p.history.theta for p in parts]), whole.history.theta)


@pytest.mark.parametrize('at, reason', [(500, 'non_finite'), (700, 'duplicate'),
                                        (900, 'older'), (3001, 'loop')])
def test_stop_policy_stops_at_the_first_bad_sample(rich, at, reason):
    stamps, values = spoiled(*rich)
    keep = np.ones(len(stamps), bool)
    keep[[i for i in (500, 700, 900) if i < at]] = False      # only the one under test
    stamps, values = stamps[keep], values[keep]
    at -= int(np.sum(~keep[:at]))
    session = Session(Identifier('tracking'), policy='stop')
    batch = session.feed_batch(stamps, values)
    assert batch.stop.index == at and batch.stop.reason == reason
    assert batch.index.tolist() == list(range(at))
    assert 'sample %d' % at in batch.stop.message
    ref = Session(Identifier('tracking')).feed_batch(stamps[:at], values[:at])
    assert np.array_equal(batch.history.theta, ref.history.theta)


def test_non_finite_regressor_dropped_alike():
    model = load_model({
        'name': 'ratio', 'signals': ['u', 'z'],
        'equations': [{'name': 'e1', 'output': 'z', 'chi': 1.0, 'regressors': {'a': 'u / z'}}],
        'parameters': {'a_phys': 'a'}, 'law': {'type': 'gradient'}, 'excitation': {'window': 50.0},
    })
    stamps = np.arange(40, dtype=np.int64) * 10_000_000 + WALL
    values = np.column_stack([np.ones(40), 1.0 + np.sin(np.arange(40))])
    values[[0, 17], 1] = 0.0                     # the first sample, and one later
    one, theta = live(stamps, values, model)
    other = Session(Identifier(model))
    batch = other.feed_batch(stamps, values)
    assert np.array_equal(theta, batch.history.theta)
    assert other.gate.counts == one.gate.counts
    assert other.gate.counts['non_finite_regressor'] == 2
    assert 17 not in batch.index and 0 not in batch.index
    stop = Session(Identifier(model), policy='stop').feed_batch(stamps, values)
    assert stop.stop.index == 0 and stop.stop.reason == 'non_finite_regressor'


def test_bad_policy_and_shapes():
    with pytest.raises(ValueError, match='bad-sample policy must be one of drop, stop'):
        Session(Identifier('tracking'), policy='ignore')
    ident = Identifier('tracking')
    session = Session(ident, SampleGate(ident.signal_names))
    with pytest.raises(ValueError, match='values must have shape'):
        session.feed_batch(np.zeros(3, np.int64), np.zeros((3, 2)))
    empty = session.feed_batch(np.zeros(0, np.int64), np.zeros((0, len(ident.signal_names))))
    assert empty.history.theta.shape == (0, 6) and empty.stop is None
