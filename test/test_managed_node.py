# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
managed_identifier_node: the lifecycle transitions, in process.

configure loads and compiles the model (no subscription yet); activate subscribes and
publishes; deactivate stops taking samples, adapting and publishing while keeping the
estimates; cleanup drops them; a bad parameter makes configure fail with its one-line
error.  The estimates are compared with the offline core on the samples the node took.
"""

import functools

from lifecycle_msgs.msg import State
import numpy as np
import pytest
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.nodes.managed_identifier_node import ManagedIdentifierNode
from test_identifier_node import model_values, NAMES, OUT, rich, seconds, Stream  # noqa: F401

SUCCESS, FAILURE = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE


@pytest.fixture
def make_node(nodes):
    """Return a factory of ManagedIdentifierNodes in the test's executor."""
    return functools.partial(nodes, ManagedIdentifierNode)


def state(node):
    """Return the lifecycle state id."""
    return node._state_machine.current_state[0]


def offline(stamps, values):
    ref = Identifier('tracking')
    ref.run(seconds(stamps), model_values(values, ref))
    return ref.estimates


def test_transitions(make_node, make_collector, feeder, executor, spin, rich):  # noqa: F811
    stamps, values = rich
    node = make_node()
    col = make_collector({'estimates': (JointState, OUT)})
    est = col.messages['estimates']
    assert state(node) == State.PRIMARY_STATE_UNCONFIGURED and node.session is None
    assert node.get_publishers_info_by_topic('/estimates') == []

    # configure: model loaded and compiled, parameters declared; nothing subscribed yet.
    assert node.trigger_configure() == SUCCESS
    assert state(node) == State.PRIMARY_STATE_INACTIVE
    assert node.ident.model.name == 'tracking' and node.ident.samples == 0
    assert node.get_parameter('model').value == 'tracking'
    spin.for_(executor, 0.3)
    assert feeder.pub.get_subscription_count() == 0

    # activate: subscribes and publishes; the estimates are the offline core's.
    assert node.trigger_activate() == SUCCESS
    assert state(node) == State.PRIMARY_STATE_ACTIVE
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    stream.send(stamps[:1000], values[:1000])
    assert spin.until(executor, lambda: len(est) == 1000, 5.0)
    np.testing.assert_allclose(node.ident.estimates, offline(stamps[:1000], values[:1000]),
                               rtol=0, atol=1e-9)

    # deactivate: no subscription, nothing adapts or is published; estimates held.
    assert node.trigger_deactivate() == SUCCESS
    assert state(node) == State.PRIMARY_STATE_INACTIVE
    held = node.ident.estimates.copy()
    assert spin.until(executor, lambda: feeder.pub.get_subscription_count() == 0, 5.0)
    for s, v in zip(stamps[1000:1200], values[1000:1200]):
        feeder.publish(feeder.message(s + 500_000_000_000, NAMES, v))
    spin.for_(executor, 0.5)
    assert node.gate.received == 1000 and len(est) == 1000
    np.testing.assert_array_equal(node.ident.estimates, held)

    # activate again: continues from the held estimates, as if never interrupted.
    assert node.trigger_activate() == SUCCESS
    stream.wait_matched()
    stream.send(stamps[1000:2000], values[1000:2000])
    assert spin.until(executor, lambda: len(est) == 2000, 5.0)
    np.testing.assert_allclose(node.ident.estimates, offline(stamps[:2000], values[:2000]),
                               rtol=0, atol=1e-9)

    # deactivate + cleanup: estimates dropped; configure again starts afresh.
    assert node.trigger_deactivate() == SUCCESS
    assert node.trigger_cleanup() == SUCCESS
    assert state(node) == State.PRIMARY_STATE_UNCONFIGURED and node.session is None
    assert node.trigger_configure() == SUCCESS
    assert node.ident.samples == 0
    np.testing.assert_array_equal(node.ident.estimates, Identifier('tracking').estimates)

    # shutdown from active.
    assert node.trigger_activate() == SUCCESS
    assert node.trigger_shutdown() == SUCCESS
    assert state(node) == State.PRIMARY_STATE_FINALIZED
    assert spin.until(executor, lambda: feeder.pub.get_subscription_count() == 0, 5.0)


def test_parameter_changes_while_unconfigured_apply_at_configure(make_node):
    node = make_node(publish_every=3)
    assert node.trigger_configure() == SUCCESS
    assert node.trigger_cleanup() == SUCCESS
    assert node.set_parameters([Parameter('publish_every', value=5)])[0].successful
    assert node.trigger_configure() == SUCCESS
    assert node._publish_every == 5


def test_bad_parameter_fails_configure(make_node, caplog):
    node = make_node(model='no_such_model')
    assert node.trigger_configure() == FAILURE
    assert state(node) == State.PRIMARY_STATE_UNCONFIGURED and node.session is None


def test_composable_names(make_node):
    node = make_node()
    assert node.get_fully_qualified_name() == '/identifier_node'
    other = ManagedIdentifierNode('gimbal_identifier', namespace='/robot2',
                                  context=node.context)
    try:
        assert other.get_fully_qualified_name() == '/robot2/gimbal_identifier'
        assert other.trigger_configure() == SUCCESS
    finally:
        other.destroy_node()
