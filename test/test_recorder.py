# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
recorder: round trips through live topics, identifier outputs, clean close on Ctrl-C.

A recorded bag reads back with the same decoded contents as the bag that was played
into it, with rosbags (``read_bag``) and with rclpy (``deserialize_message``); the result
bags (recorded from identifier_node, or written by ``tcs-identify --out-bag``) hold
topics that rclpy deserializes.
"""

import subprocess
import sys

from conftest import params, ROOT, ros_env
from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rosbags.interfaces import QosDurability, QosReliability
from rosbags.rosbag2 import Reader
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from tcs_identifier.cli.identify import main as tcs_identify
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.data import read_bag, write_bag
from tcs_identifier.nodes.bag_player import BagPlayer
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.params import ConfigError
from tcs_identifier.nodes.recorder import clean_cdr, Recorder

SHIPPED = ROOT / 'bags' / 'tracking_rich'
TYPES = {'sensor_msgs/msg/JointState': JointState, 'std_msgs/msg/String': String,
         'diagnostic_msgs/msg/DiagnosticArray': DiagnosticArray}


@pytest.fixture(scope='module')
def source(tmp_path_factory):
    """Return a 10 s bag cut from the shipped tracking_rich bag (1001 samples)."""
    path = tmp_path_factory.mktemp('src') / 'src'
    write_bag(path, read_bag(SHIPPED, stop=10.0 + 1e-6))
    return path


def raw_messages(bag):
    """Return {topic: (type, [raw, ...])} of a bag, in recording order."""
    out = {}
    with Reader(bag) as reader:
        for conn, _, raw in reader.messages():
            out.setdefault(conn.topic, (conn.msgtype, []))[1].append(bytes(raw))
    return out


def qos_of(bag):
    with Reader(bag) as reader:
        return {c.topic: c.ext.offered_qos_profiles[0] for c in reader.connections}


def same_joint_states(a, b):
    return (a.header.stamp == b.header.stamp and a.header.frame_id == b.header.frame_id
            and list(a.name) == list(b.name) and list(a.position) == list(b.position)
            and list(a.velocity) == list(b.velocity) and list(a.effort) == list(b.effort))


@pytest.mark.parametrize('storage, compress', [('mcap', False), ('sqlite3', False),
                                               ('mcap', True)])
def test_round_trip(tmp_path, source, nodes, executor, spin, storage, compress):
    out = tmp_path / 'rec'
    n = len(read_bag(source))
    rec = nodes(Recorder, output=str(out), storage=storage, compress=compress, max_samples=n)
    player = nodes(BagPlayer, bag=str(source), rate=20.0, wait_for_subscribers=1)
    assert spin.until(executor, lambda: player.finished.done() and rec.finished.done(), 30.0)
    assert rec.finished.result() and rec.writer.closed
    a, b = read_bag(source), read_bag(out)
    assert a.names == b.names and a.meta == b.meta and a.meta['system'] == 'tracking'
    assert np.array_equal(a.t, b.t) and np.array_equal(a.values, b.values)
    played, recorded = raw_messages(source), raw_messages(out)
    assert {k: v[0] for k, v in recorded.items()} == {k: v[0] for k, v in played.items()}
    for x, y in zip(played['/signals'][1], recorded['/signals'][1], strict=True):
        assert same_joint_states(deserialize_message(x, JointState),
                                 deserialize_message(y, JointState))
    offered = qos_of(out)
    assert offered['/tcs/meta'].durability == QosDurability.TRANSIENT_LOCAL
    assert offered['/signals'].reliability == QosReliability.RELIABLE


def test_recorded_identifier_outputs_deserialize_with_rclpy(tmp_path, source, nodes, executor,
                                                            spin):
    out = tmp_path / 'rec'
    n = len(read_bag(source))
    rec = nodes(Recorder, output=str(out), record_outputs=True)
    ident = nodes(IdentifierNode, law__warmup=0.0, diagnostics_period=0.05)
    player = nodes(BagPlayer, bag=str(source), rate=0.0, wait_for_subscribers=2)
    done = {'/signals': n, '/estimates': n, '/parameters': n, '/prediction_errors': n,
            '/diagnostics': 2}
    assert spin.until(executor, lambda: player.finished.done() and all(
        rec.writer.counts.get(k, 0) >= v for k, v in done.items()), 60.0)
    rec.close()
    assert ident.gate.processed == n
    recorded = raw_messages(out)
    assert set(recorded) == set(done) | {'/tcs/meta'}
    for topic, (msgtype, raws) in recorded.items():
        for raw in raws:
            deserialize_message(raw, TYPES[msgtype])
    live = np.array([deserialize_message(r, JointState).position
                     for r in recorded['/estimates'][1]])
    stream = read_bag(out)
    offline = Identifier('tracking')
    offline.set_gains(law_options={'warmup': 0.0})
    hist = offline.run(stream.t, stream.columns(offline.signal_names))
    assert np.abs(live - hist.theta).max() <= 1e-9
    assert np.array_equal(read_bag(out, 'estimates').t, stream.t)


def test_result_bag_of_tcs_identify_deserializes_with_rclpy(tmp_path, source, capsys):
    assert tcs_identify([str(source), '-q', '--out-bag', str(tmp_path / 'out')]) == 0
    capsys.readouterr()
    offered = qos_of(tmp_path / 'out')
    for topic, (msgtype, raws) in raw_messages(tmp_path / 'out').items():
        assert len(raws) == (1 if topic == '/tcs/meta' else 1001)
        msgs = [deserialize_message(raw, TYPES[msgtype]) for raw in raws]
        if topic != '/tcs/meta':
            assert offered[topic].reliability == QosReliability.RELIABLE
            assert [m.header.stamp.nanosec for m in msgs[:3]] == [0, 10_000_000, 20_000_000]
    parameters = [deserialize_message(r, JointState)
                  for r in raw_messages(tmp_path / 'out')['/parameters'][1]]
    assert list(parameters[0].name) == ['a_x', 'b_x', 'a_y', 'b_y', 'k']


def test_clean_cdr_removes_trailing_bytes():
    from rclpy.serialization import serialize_message
    msg = JointState(name=['a', 'b'], position=[1.0, 2.0])
    raw = bytes(serialize_message(msg))
    clean = clean_cdr(raw + b'\x00' * 8, 'sensor_msgs/msg/JointState')
    assert same_joint_states(deserialize_message(clean, JointState), msg)
    assert clean_cdr(clean, 'sensor_msgs/msg/JointState') == clean


@pytest.mark.parametrize('overrides, message', [
    ({'storage': 'zip'}, "parameter 'storage' must be 'mcap' or 'sqlite3'"),
    ({'storage': 'sqlite3', 'compress': True}, 'compression needs the mcap storage'),
    ({'qos.profile': 'fast'}, "parameter 'qos.profile' must be one of"),
    ({'output': str(SHIPPED)}, 'already exists; not overwriting'),
])
def test_bad_parameters(context, tmp_path, overrides, message):
    overrides.setdefault('output', str(tmp_path / 'rec'))
    with pytest.raises(ConfigError) as info:
        Recorder(context=context, parameter_overrides=params(**overrides))
    assert message in str(info.value)
    assert not (tmp_path / 'rec').exists()


def test_ctrl_c_closes_the_bag(tmp_path, node_runner):
    player = subprocess.Popen(
        ['timeout', '-k', '5', '60', sys.executable, '-m', 'tcs_identifier.nodes.bag_player',
         '--ros-args', '-p', 'bag:=%s' % SHIPPED, '-p', 'rate:=5.0'],
        env=ros_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        rc, out = node_runner('tcs_identifier.nodes.recorder',
                              ['-p', 'output:=%s' % (tmp_path / 'rec')], timeout=30.0,
                              interrupt_after=6.0)
    finally:
        player.send_signal(2)
        player.wait(20)
    assert rc == 0, out
    assert 'wrote' in out and (tmp_path / 'rec' / 'metadata.yaml').exists()
    recorded, shipped = read_bag(tmp_path / 'rec'), read_bag(SHIPPED)
    assert len(recorded) > 100 and recorded.meta == shipped.meta
    k = int(np.searchsorted(shipped.t, recorded.t[0]))
    assert np.array_equal(recorded.values, shipped.values[k:k + len(recorded)])


SEVERAL = ('{cmd: {signals: [g, g1, x, x1]}, '
           'meas: {signals: [y, y1], type: PointStamped}}')


def test_several_topics_record_then_tcs_identify_sources(tmp_path, nodes, executor, spin,
                                                         make_collector, capsys):
    # A robot publishing on two topics of two types (plant_node's `topics`): the recorder
    # takes the topics, types and QoS from the identifier's parameter file (`sources`),
    # and `tcs-identify --sources` identifies the recording within 1 %, every value trusted.
    import json

    import yaml

    from tcs_identifier.nodes import qos
    from tcs_identifier.nodes.plant_node import PlantNode

    sources = tmp_path / 'robot.yaml'
    sources.write_text(yaml.safe_dump({'/**/identifier_node': {'ros__parameters': {
        'model': 'tracking',
        'source': {'g': {'topic': 'cmd', 'field': 'g'}, 'g1': {'topic': 'cmd', 'field': 'g1'},
                   'x': {'topic': 'cmd', 'field': 'x'},
                   'y': {'topic': 'meas', 'type': 'geometry_msgs/msg/PointStamped',
                         'field': 'point.x'},
                   'y1': {'topic': 'meas', 'type': 'geometry_msgs/msg/PointStamped',
                          'field': 'point.y'}},
        'align': {'master': 'meas'}, 'qos': {'profile': 'reliable', 'depth': 20000}}}}))
    duration, rate = 110.0, 100.0
    n = int(duration * rate) + 1
    rec = nodes(Recorder, output=str(tmp_path / 'rec'), sources=str(sources))
    assert sorted(rec._topics)[:2] == ['/cmd', '/meas']
    col = make_collector({'true_parameters': (JointState, qos.latched_qos())})
    cfg = ROOT / 'config' / 'tracking.yaml'
    plant = nodes(PlantNode, cli_args=['--ros-args', '--params-file', str(cfg)],
                  topics=SEVERAL, rate=rate, time_scale=5.0, duration=duration,
                  wait_for_subscribers=1)
    got = rec.writer.counts
    assert spin.until(executor, lambda: plant.finished.done() and got.get('/cmd') == n
                      and got.get('/meas') == n, 120.0), got
    rec.close()
    assert rec.finished.result()
    with Reader(tmp_path / 'rec') as reader:
        counts = {c.topic: (c.msgtype, c.msgcount) for c in reader.connections}
    assert counts['/cmd'] == ('sensor_msgs/msg/JointState', n)
    assert counts['/meas'] == ('geometry_msgs/msg/PointStamped', n)
    assert tcs_identify([str(tmp_path / 'rec'), '--model', 'tracking', '--sources',
                         str(sources), '--law', 'rls', '--json', '--quiet',
                         '--no-noise-check']) == 0
    res = json.loads(capsys.readouterr().out)
    assert res['samples'] == n
    truth = dict(zip(col.messages['true_parameters'][-1].name,
                     col.messages['true_parameters'][-1].position))
    for name, value in truth.items():
        assert abs(res['parameters'][name] - value) <= 0.01 * abs(value), name
        assert res['trusted'][name] is True, (name, res['reasons'].get(name))


@pytest.mark.parametrize('overrides, message', [
    ({'topics': '{a: {type: geometry_msgs/msg/PointStampd}}'},
     'unknown to the bag writer'),
    ({'topics': '{a: {qos: fast}}'}, 'qos must be one of'),
    ({'topics': '{a: {deep: 3}}'}, 'unknown key deep'),
    ({'topics': '[a, b]'}, "parameter 'topics' must be a YAML mapping"),
    ({'topics': '{a: {}}', 'sources': 'x.yaml'}, 'give one of them, not both'),
    ({'sources': '/nonexistent/robot.yaml'}, "parameter 'sources'"),
])
def test_bad_several_topics_parameters(context, tmp_path, overrides, message):
    out = tmp_path / 'never'
    with pytest.raises(ConfigError, match=message.replace('(', r'\(')):
        Recorder(context=context, parameter_overrides=params(output=str(out), **overrides))
    assert not out.exists()


def test_topics_mapping_subscribes_each_topic_with_its_type_and_qos(context, tmp_path):
    from geometry_msgs.msg import PointStamped
    from rclpy.qos import ReliabilityPolicy

    rec = Recorder(context=context, parameter_overrides=params(
        output=str(tmp_path / 'rec'), **{'qos.depth': 300},
        topics='{/joint_states: {qos: sensor_data, depth: 50}, meas: geometry_msgs/PointStamped,'
               ' cmd: {}}'))
    try:
        subs = {s.topic_name: s for s in rec.subscriptions}
        assert rec.sample_topic == '/joint_states'          # max_samples counts the first
        got = {t: (subs[t].msg_type, subs[t].qos_profile.reliability, subs[t].qos_profile.depth)
               for t in ('/joint_states', '/meas', '/cmd')}
    finally:
        rec.destroy_node()
    assert got == {'/joint_states': (JointState, ReliabilityPolicy.BEST_EFFORT, 50),
                   '/meas': (PointStamped, ReliabilityPolicy.RELIABLE, 300),
                   '/cmd': (JointState, ReliabilityPolicy.RELIABLE, 300)}
