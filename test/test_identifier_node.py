# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
identifier_node fed by a test publisher: outputs, equivalence with offline, bad input.

Samples come from the core's ``simulate()``; a test node publishes them in chunks and
waits for the identifier to take each chunk, so nothing depends on timing.
"""

import functools
import math
import time

from conftest import params
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.qos import ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.session import origin_of, seconds as session_seconds
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.messages import level_name, status_values
from tcs_identifier.nodes.params import ConfigError

RICH = {'g': {'type': 'multisine', 'components': [{'amplitude': 1.0, 'omega': 0.2},
                                                  {'amplitude': 1.0, 'omega': 0.9},
                                                  {'amplitude': 1.0, 'omega': 5.0}]},
        'g1': {'type': 'multisine', 'components': [{'amplitude': 1.0, 'omega': 7.0},
                                                   {'amplitude': 1.0, 'omega': 7.7}]}}
NAMES = ('g', 'g1', 'x', 'x1', 'y', 'y1')
OUT = qos.output_qos(10000)
WALL = 1_790_000_000_000_000_000   # stamps near today's wall clock (ns)


@pytest.fixture(scope='module')
def rich():
    """Return (stamps in ns, values) of 60 s of the tracking plant at 100 Hz, with noise."""
    t, v = simulate(make_plant('tracking', None, RICH), 60.0, 100.0, noise_std=0.002, seed=4)
    return np.arange(t.size, dtype=np.int64) * 10_000_000, v


@pytest.fixture
def make_node(nodes):
    """Return a factory of IdentifierNodes in the test's executor."""
    return functools.partial(nodes, IdentifierNode)


class Stream:
    """Publish samples to a node and wait until it took them."""

    def __init__(self, feeder, node, executor, spin, names=NAMES):
        self.feeder, self.node, self.executor, self.spin = feeder, node, executor, spin
        self.names = names
        self.sent = 0

    def wait_matched(self):
        assert self.spin.until(self.executor,
                               lambda: self.feeder.pub.get_subscription_count() > 0, 5.0)

    def send(self, stamp_ns, values, names=None, chunk=200):
        """Publish one sample per row; wait for the node after every chunk."""
        names = names or self.names
        for i, (s, v) in enumerate(zip(stamp_ns, values)):
            self.feeder.publish(self.feeder.message(s, names, v))
            self.sent += 1
            if (i + 1) % chunk == 0:
                self.sync()
        self.sync()

    def send_msg(self, msg):
        self.feeder.publish(msg)
        self.sent += 1
        self.sync()

    def sync(self):
        target = self.sent
        assert self.spin.until(self.executor, lambda: self.node.gate.received >= target, 20.0)


def seconds(stamps_ns):
    """Return the identifier's times for integer-ns stamps: the session's one rule."""
    stamps = np.asarray(stamps_ns, dtype=np.int64)
    return session_seconds(stamps, origin_of(int(stamps[0])))


def model_values(values, ident):
    return values[:, [NAMES.index(s) for s in ident.signal_names]]


def js_ns(msg):
    return msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec


def test_outputs_contents_names_stamps(make_node, make_collector, feeder, executor, spin,
                                       rich):
    stamps, values = rich
    stamps, values = stamps[:1500], values[:1500]
    # model_outputs (zhat) is one entry of the output registry, published on request.
    node = make_node(publish__model_outputs=True)
    col = make_collector({'estimates': (JointState, OUT), 'parameters': (JointState, OUT),
                          'prediction_errors': (JointState, OUT),
                          'model_outputs': (JointState, OUT)})
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    stream.send(stamps, values)
    got = col.messages
    assert spin.until(executor, lambda: all(len(got[k]) == 1500 for k in got), 10.0)
    ref = Identifier('tracking')
    hist = ref.run(seconds(stamps), model_values(values, ref))
    for topic, names, expected in (
            ('estimates', ref.parameter_names, hist.theta),
            ('parameters', ref.physical_names, ref.physical(hist.theta)),
            ('prediction_errors', ('36.1', '36.2'), hist.errors),
            ('model_outputs', ('36.1', '36.2'), hist.zhat)):
        msgs = got[topic]
        assert all(tuple(m.name) == tuple(names) for m in msgs), topic
        assert [js_ns(m) for m in msgs] == stamps.tolist(), topic
        # 15 s: warming up, so every value is marked untrusted (test_trust_topics.py)
        assert all(len(m.velocity) == len(m.effort) == len(names) for m in msgs), topic
        assert all(set(m.effort) == {0.0} for m in msgs), topic
        np.testing.assert_allclose(np.array([m.position for m in msgs]), expected, rtol=0,
                                   atol=1e-9, equal_nan=True, err_msg=topic)


def test_online_equals_offline_on_the_same_stream(make_node, make_collector, feeder, executor,
                                                  spin, rich):
    stamps, values = rich
    stamps = stamps[:4000] + WALL
    values = values[:4000]
    node = make_node()
    col = make_collector({'estimates': (JointState, OUT)})
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    stream.send(stamps, values)
    assert spin.until(executor, lambda: len(col.messages['estimates']) == 4000, 10.0)
    ref = Identifier('tracking')
    hist = ref.run(seconds(stamps), model_values(values, ref))
    online = np.array([m.position for m in col.messages['estimates']])
    assert np.max(np.abs(online - hist.theta)) < 1e-9
    np.testing.assert_allclose(node.ident.estimates, ref.estimates, rtol=0, atol=1e-9)
    assert node.gate.processed == 4000 and node.gate.rejected == 0


def test_bad_samples_counted_estimates_untouched(make_node, make_collector, feeder, executor,
                                                 spin, rich):
    stamps, values = rich
    node = make_node()
    col = make_collector({'estimates': (JointState, OUT)})
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    stream.send(stamps[:1000], values[:1000])
    before = node.ident.estimates.copy()
    last, nxt = int(stamps[999]), int(stamps[1000])
    f = feeder
    row = values[1000]
    bad = [
        f.message(nxt, NAMES, np.where(np.arange(6) == 2, math.nan, row)),
        f.message(nxt, NAMES, np.where(np.arange(6) == 4, math.inf, row)),
        f.message(nxt, NAMES, np.where(np.arange(6) == 0, -math.inf, row)),
        f.message(nxt, ('g', 'g1', 'x', 'x1', 'y1'), np.delete(row, 4)),
        f.message(nxt, ('g', 'g1', 'x', 'x1', 'yy', 'y1'), row),
        f.message(nxt, NAMES, row[:4]),
        f.message(last, NAMES, row),
        f.message(last - 300_000_000, NAMES, row),
        f.message(last - 10_000_000, NAMES, row),
    ]
    for msg in bad:
        stream.send_msg(msg)
    assert spin.until(executor, lambda: len(col.messages['estimates']) >= 1000, 5.0)
    spin.for_(executor, 0.2)
    assert len(col.messages['estimates']) == 1000      # nothing published for the drops
    np.testing.assert_array_equal(node.ident.estimates, before)
    counts = node.gate.counts
    assert (counts['non_finite'], counts['missing'], counts['duplicate'],
            counts['older']) == (3, 3, 1, 2)
    # A gap of 20 samples, then a backwards jump (a bag played again from its start).
    kept = list(range(1000, 1500)) + list(range(1520, 2500))
    stream.send(stamps[kept], values[kept])
    assert node.gate.counts['gap'] == 1
    stream.send(stamps[:800], values[:800])
    assert node.gate.counts['loop'] == 1 and node.ident.samples == 800
    status = status_values(node.diagnostic_status())
    assert status['rejected non_finite'] == '3' and status['rejected missing'] == '3'
    assert status['rejected duplicate'] == '1' and status['rejected older'] == '2'
    assert status['gaps'] == '1' and status['loop resets'] == '1'
    assert status['samples received'] == str(1000 + 9 + len(kept) + 800)
    ref = Identifier('tracking')
    ref.run(seconds(stamps)[:800], model_values(values[:800], ref))
    np.testing.assert_allclose(node.ident.estimates, ref.estimates, rtol=0, atol=1e-9)
    expected = 1000 + len(kept) + 800
    assert spin.until(executor, lambda: len(col.messages['estimates']) == expected, 5.0)


def call(executor, spin, client, request):
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(request)
    assert spin.until(executor, future.done, 5.0)
    return future.result()


def test_reset_and_enable_adaptation(make_node, make_collector, feeder, executor, spin, rich):
    stamps, values = rich
    node = make_node()
    col = make_collector({'estimates': (JointState, OUT),
                          'prediction_errors': (JointState, OUT)})
    enable = col.node.create_client(SetBool, 'identifier_node/enable_adaptation')
    reset = col.node.create_client(Trigger, 'identifier_node/reset')
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    stream.send(stamps[:2500], values[:2500])
    reply = call(executor, spin, enable, SetBool.Request(data=False))
    assert reply.success and 'frozen' in reply.message
    stream.send(stamps[2500:2800], values[2500:2800])
    assert spin.until(executor, lambda: len(col.messages['estimates']) == 2800, 5.0)
    frozen = np.array([m.position for m in col.messages['estimates'][2499:2800]])
    assert np.all(frozen == frozen[0])
    errors = np.array([m.position for m in col.messages['prediction_errors'][2500:2800]])
    assert np.ptp(errors, axis=0).max() > 0
    assert 'frozen' in node.diagnostic_status().message
    assert call(executor, spin, enable, SetBool.Request(data=True)).success
    stream.send(stamps[2800:3100], values[2800:3100])
    ref = Identifier('tracking')
    t, v = seconds(stamps), model_values(values, ref)
    ref.run(t[:2500], v[:2500])
    ref.adaptation = False
    ref.run(t[2500:2800], v[2500:2800])
    ref.adaptation = True
    ref.run(t[2800:3100], v[2800:3100])
    np.testing.assert_allclose(node.ident.estimates, ref.estimates, rtol=0, atol=1e-9)
    assert not np.allclose(node.ident.estimates, frozen[0])
    reply = call(executor, spin, reset, Trigger.Request())
    assert reply.success and 'initial' in reply.message
    stream.send(stamps[3100:3600], values[3100:3600])
    assert node.ident.samples == 500
    assert spin.until(executor, lambda: len(col.messages['estimates']) == 3600, 5.0)
    assert list(col.messages['estimates'][3100].position) == [0.0] * 6
    fresh = Identifier('tracking')
    fresh.run(t[3100:3600], v[3100:3600])
    np.testing.assert_allclose(node.ident.estimates, fresh.estimates, rtol=0, atol=1e-9)


def test_gains_and_constants_at_run_time(make_node, make_collector, feeder, executor, spin,
                                         rich):
    stamps, values = rich
    node = make_node()
    col = make_collector({'estimates': (JointState, OUT)})
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    stream.send(stamps[:2000], values[:2000])

    def rejected(name, value, *words):
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful, (name, value)
        for w in words:
            assert w in result.reason, (w, result.reason)

    gains = (node.ident.chi.copy(), node.ident.gamma.copy())
    rejected('chi.36.1', 0.0, 'chi.36.1', 'positive')
    rejected('chi.36.1', -1.0)
    rejected('gamma.ahat_y', float('nan'), 'gamma.ahat_y')
    rejected('law.gain_scaling', 'bogus', 'gain_scaling')
    rejected('law.power_window', 0.0, 'power_window')
    rejected('constants.mu1', 0.0, 'constants.mu1')
    rejected('model', 'corrector')
    rejected('qos.depth', 10)
    rejected('signal_map.x', '', 'signal_map.x')
    np.testing.assert_array_equal(node.ident.chi, gains[0])
    np.testing.assert_array_equal(node.ident.gamma, gains[1])
    before = node.ident.estimates.copy()
    assert node.set_parameters([Parameter('gamma.ahat_x', value=10.0),
                                Parameter('chi.36.2', value=3.0)])[0].successful
    np.testing.assert_array_equal(node.ident.estimates, before)
    stream.send(stamps[2000:3000], values[2000:3000])
    ref = Identifier('tracking')
    t, v = seconds(stamps), model_values(values, ref)
    ref.run(t[:2000], v[:2000])
    ref.set_gains(chi={'36.2': 3.0}, gamma={'ahat_x': 10.0})
    ref.run(t[2000:3000], v[2000:3000])
    np.testing.assert_allclose(node.ident.estimates, ref.estimates, rtol=0, atol=1e-9)
    # publish_every: outputs after every 10th sample only.
    assert node.set_parameters([Parameter('publish_every', value=10)])[0].successful
    assert spin.until(executor, lambda: len(col.messages['estimates']) == 3000, 5.0)
    n0 = 3000
    stream.send(stamps[3000:3100], values[3000:3100])
    assert spin.until(executor, lambda: len(col.messages['estimates']) == n0 + 10, 5.0)
    # A filter pole: the identifier is rebuilt and starts afresh.
    assert node.set_parameters([Parameter('constants.mu1', value=2.0)])[0].successful
    assert node.ident.model.constants['mu1'] == 2.0 and node.ident.samples == 0
    assert node.ident.gamma[0] == 10.0
    stream.send(stamps[3100:3500], values[3100:3500])
    assert node.ident.samples == 400


def test_signal_map_for_a_users_plant(make_node, feeder, executor, spin, rich):
    stamps, values = rich
    node = make_node(signal_map__y='pitch', signal_map__x='yaw')
    renamed = ('g', 'g1', 'yaw', 'x1', 'pitch', 'y1')
    stream = Stream(feeder, node, executor, spin, names=renamed)
    stream.wait_matched()
    stream.send(stamps[:1000], values[:1000])
    assert node.gate.processed == 1000
    stream.send(stamps[1000:1010], values[1000:1010], names=NAMES)
    assert node.gate.counts['missing'] == 10
    assert node.set_parameters([Parameter('signal_map.y', value='y'),
                                Parameter('signal_map.x', value='x')])[0].successful
    stream.send(stamps[1010:1500], values[1010:1500], names=NAMES)
    assert node.gate.processed == 1490
    ref = Identifier('tracking')
    keep = list(range(1000)) + list(range(1010, 1500))
    ref.run(seconds(stamps)[keep], model_values(values[keep], ref))
    np.testing.assert_allclose(node.ident.estimates, ref.estimates, rtol=0, atol=1e-9)


def test_diagnostics(make_node, make_collector, feeder, executor, spin, rich):
    stamps, values = rich
    node = make_node(diagnostics_period=0.2)
    col = make_collector({'/diagnostics': (DiagnosticArray, OUT)})
    diags = col.messages['/diagnostics']
    assert spin.until(executor, lambda: len(diags) >= 1, 5.0)
    status = diags[-1].status[0]
    assert status.level == DiagnosticStatus.WARN and 'no samples' in status.message
    assert status.name == '/identifier_node: tracking'
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    stream.send(stamps, values)
    status = node.diagnostic_status()
    kv = status_values(status)
    # 60 s of data: identifiable, but shorter than warm-up + window (docs/trust.md).
    assert level_name(status.level) == 'WARN', status.message
    assert status.message.startswith('not trusted: warming up: 60 of 70 s'), status.message
    assert kv['trusted a_x'] == 'false' and kv['reason a_x'].startswith('warming up')
    for name in ('ahat_x', 'bhat_x', 'ahat_y', 'ahat_py', 'ahat_theta', 'ahat_upsilon', 'a_x',
                 'b_x', 'a_y', 'b_y', 'k'):
        assert kv['identifiable ' + name] == 'true'
    assert float(kv['regressor excitation (min eigenvalue)']) > 0
    assert kv['samples processed'] == str(len(stamps)) and kv['rejected samples'] == '0'
    assert float(kv['nominal sample rate [Hz]']) == pytest.approx(100.0)
    assert float(kv['last stamp [s]']) == pytest.approx(stamps[-1] * 1e-9)
    assert abs(float(kv['estimate a_x']) - 1.2) < 0.01
    # Stamps counted from 0 s are not on the system clock: no latency figure.
    assert kv['latency p99 since start [ms]'] == kv['latency median [ms]'] == 'n/a'
    n = len(diags)
    assert spin.until(executor, lambda: len(diags) > n + 1, 5.0)
    # Every sample of a period rejected (a wrong signal_map): ERROR.
    stream.send(stamps[-1:] + 10_000_000 * np.arange(1, 6), values[:5],
                names=('a', 'b', 'c', 'd', 'e', 'f'))
    status = node.diagnostic_status()
    assert status.level == DiagnosticStatus.ERROR and 'rejected' in status.message


def test_latency_of_wall_clock_stamps(make_node, feeder, executor, spin, rich):
    _, values = rich
    node = make_node(diagnostics_period=60.0)
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    first = time.time_ns()
    for v in values[:300]:
        stream.feeder.publish(stream.feeder.message(time.time_ns(), NAMES, v))
        stream.sent += 1
    stream.sync()
    kv = status_values(node.diagnostic_status())
    elapsed_ms = (time.time_ns() - first) * 1e-6
    median, p99, top = (float(kv['latency %s since start [ms]' % q])
                        for q in ('median', 'p99', 'max'))
    # Stamped when sent, published when processed: positive, and never longer than the
    # time since the first sample was sent.
    assert 0.0 < median <= p99 <= top + 0.01
    assert top <= elapsed_ms
    assert float(kv['latency max [ms]']) == pytest.approx(top)
    later = status_values(node.diagnostic_status())    # a new window: nothing in it
    assert later['latency max [ms]'] == 'n/a' and later['latency max since start [ms]'] != 'n/a'


def test_single_sine_is_reported_not_identifiable(make_node, feeder, executor, spin):
    t, values = simulate(make_plant('tracking'), 70.0, 100.0)
    node = make_node()
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    stream.send(np.arange(t.size, dtype=np.int64) * 10_000_000, values)
    status = node.diagnostic_status()
    kv = status_values(status)
    assert status.level == DiagnosticStatus.WARN and 'not identifiable' in status.message
    assert kv['identifiable ahat_x'] == 'true' and kv['identifiable a_x'] == 'true'
    assert kv['identifiable k'] == 'false'


def test_qos_namespace_and_remapping(make_node, make_feeder, executor, spin, rich):
    reliable = make_node()
    assert reliable._sub.qos_profile.reliability == ReliabilityPolicy.RELIABLE
    assert reliable._sub.qos_profile.depth == 1000
    best = make_node(namespace='/robot1', qos__profile='sensor_data', qos__depth=50)
    assert best._sub.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
    assert best._sub.topic_name == '/robot1/signals'
    assert best.output_publishers['parameters'].topic_name == '/robot1/parameters'
    assert 'model_outputs' not in best.output_publishers       # off unless asked for
    assert best._diag_pub.topic_name == '/diagnostics'
    remapped = make_node(cli_args=['--ros-args', '-r', 'signals:=/plant/samples', '-r',
                                   '__node:=ident2'])
    assert remapped._sub.topic_name == '/plant/samples'
    assert remapped.get_name() == 'ident2'
    feeder = make_feeder(topic='/plant/samples', name='remap_feeder')
    stamps, values = rich
    stream = Stream(feeder, remapped, executor, spin)
    stream.wait_matched()
    stream.send(stamps[:100], values[:100])
    assert remapped.gate.processed == 100


@pytest.mark.parametrize('overrides, words', [
    ({'model': 'nope'}, ("'model'", 'nope')),
    ({'qos__profile': 'fast'}, ("'qos.profile'", 'sensor_data')),
    ({'executor': 'multi'}, ("'executor'",)),
    ({'signal_map__g': ''}, ("'signal_map.g'",)),
    ({'chi__36.1': -1.0}, ("'chi.36.1'",)),
    ({'gamma__ahat_x': 0.0}, ("'gamma.ahat_x'", 'positive')),
    ({'law__gain_scaling': 'x'}, ("'law.gain_scaling'",)),
    ({'publish_every': 0}, ("'publish_every'",)),
])
def test_bad_configuration_names_the_parameter(context, overrides, words):
    with pytest.raises(ConfigError) as info:
        IdentifierNode(context=context, parameter_overrides=params(**overrides))
    for w in words:
        assert w in str(info.value)


def test_main_bad_configuration_is_one_line(node_runner):
    rc, out = node_runner('tcs_identifier.nodes.identifier_node', ['-p', 'model:=nope'])
    assert rc == 2
    lines = [ln for ln in out.splitlines() if ln.strip()]
    assert len(lines) == 1 and 'ERROR' in lines[0] and "'model'" in lines[0], out
