# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Messages the middleware reports lost (rclpy's message_lost event) reach the guard.

Through the session (the guard's bookkeeping: each lost sample counted once, whether the
event comes before or after the sample that follows the hole; the next sample restarts the
segment) and through identifier_node (its subscription registers the event; a reported
loss is counted, restarts the filters and makes the diagnostics ERROR).  Whether the rmw
delivers the event at all is said in docs/trust.md (Loss).
"""

from types import SimpleNamespace

import numpy as np
import pytest
from rclpy.event_handler import QoSSubscriptionEventType

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.session import Session
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.messages import level_name, status_values
from test_identifier_node import model_values, RICH, Stream

PERIOD_NS = 10_000_000


@pytest.fixture(scope='module')
def run40():
    """Return (stamps in ns, values in plant order) of 40 s of the tracking plant at 100 Hz."""
    t, v = simulate(make_plant('tracking', None, RICH), 40.0, 100.0)
    return np.arange(t.size, dtype=np.int64) * PERIOD_NS, v


def feed(session, stamps, values, rows):
    for k in rows:
        session.feed(int(stamps[k]), values[k])


def session_of(run40):
    session = Session(Identifier('tracking'))
    return session, model_values(run40[1], session.identifier)


def test_loss_reported_before_the_next_sample(run40):
    """The event first, then the step that shows the same 5 samples: counted once."""
    stamps, _ = run40
    session, values = session_of(run40)
    feed(session, stamps, values, range(0, 3001))
    assert session.report_lost(5, '5 message(s) on /signals reported lost') == 5
    feed(session, stamps, values, range(3006, 3200))
    led = session.guard.ledger
    assert led.lost == 5 and session.guard.reported == 5
    assert led.counts.get('loss') == 1 and led.since.kind == 'loss'
    assert led.since.t == pytest.approx(30.06)
    trust = session.guard.trust(dict.fromkeys(session.identifier.parameter_names, True), {})
    assert set(trust.reasons.values()) == {
        'samples lost at t=30.06 s: filters restarted, not enough data since (1.93 of 70 s)'}


def test_loss_reported_after_the_next_sample(run40):
    """The step showed 5 lost first; the event of the same 5 adds none, restarts still."""
    stamps, _ = run40
    session, values = session_of(run40)
    feed(session, stamps, values, list(range(0, 3001)) + [3006])
    assert session.guard.ledger.lost == 5
    assert session.report_lost(5) == 0
    feed(session, stamps, values, range(3007, 3100))
    led = session.guard.ledger
    assert led.lost == 5 and led.counts.get('loss') == 1
    assert led.since.t == pytest.approx(30.07)


def test_loss_the_stamps_cannot_show_is_counted(run40):
    """A loss elsewhere (another topic, the stream's end): counted; the next sample restarts."""
    stamps, _ = run40
    session, values = session_of(run40)
    feed(session, stamps, values, range(0, 2000))
    estimates = session.identifier.estimates.copy()
    assert session.report_lost(3) == 3
    assert session.guard.ledger.lost == 3 and session.guard.ledger.counts.get('loss') is None
    feed(session, stamps, values, range(2000, 2001))
    assert session.guard.ledger.counts.get('loss') == 1
    # Restarted like a gap: estimates kept (the law holds them through its warm-up).
    np.testing.assert_allclose(session.identifier.estimates, estimates, rtol=0, atol=1e-12)
    # A step that showed 2 lost half a second before the report: the same 2.
    feed(session, stamps, values, list(range(2001, 2500)) + [2502])
    feed(session, stamps, values, range(2503, 2550))
    assert session.guard.ledger.lost == 5
    assert session.report_lost(2) == 0
    # More than 1 s of stamps after any step that showed a loss: a new loss.
    feed(session, stamps, values, range(2550, 2700))
    assert session.report_lost(4) == 4 and session.guard.ledger.lost == 9
    assert session.guard.reported == 9


def test_node_registers_the_event_and_reports_the_loss(nodes, feeder, executor, spin, run40):
    stamps, values = run40
    node = nodes(IdentifierNode)
    kinds = [h.event_type for h in node._sub.event_handlers]
    assert QoSSubscriptionEventType.RCL_SUBSCRIPTION_MESSAGE_LOST in kinds
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    stream.send(stamps[:3001], values[:3001], chunk=500)
    # What rclpy hands the callback (rmw_message_lost_status_t): 4 lost since the last.
    node.on_message_lost('/signals', SimpleNamespace(total_count=4, total_count_change=4))
    node.on_message_lost('/signals', SimpleNamespace(total_count=4, total_count_change=0))
    stream.send(stamps[3001:3500], values[3001:3500], chunk=500)
    status = node.diagnostic_status()
    kv = status_values(status)
    assert kv['lost messages (middleware)'] == '4' and kv['lost samples'] == '4'
    assert level_name(status.level) == 'ERROR'
    assert status.message.startswith('samples lost at t=30.01 s: filters restarted, not '
                                     'enough data since'), status.message
    assert 'results unreliable' in status.message
    assert all(kv['trusted ' + k] == 'false' for k in ('a_x', 'b_x', 'a_y', 'b_y', 'k'))
