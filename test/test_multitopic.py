# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Signals from several topics: plant_node publishing apart, identifier_node aligning.

Three topics (JointState commands at 100 Hz, the master; PointStamped outputs at 200 Hz;
JointState states at 66.7 Hz with stamps offset by 5 ms from the master's), identified to
within 1 % and equal to the single-JointState result within the stated interpolation
error; bad mappings give one clear error; a BEST_EFFORT publisher is reported.
"""

from pathlib import Path

import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import JointState
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.models import load_model
from tcs_identifier.core.session import Session
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.messages import status_values, WARN
from tcs_identifier.nodes.params import ConfigError
from tcs_identifier.nodes.plant_node import build_plant, PlantNode
from tcs_identifier.nodes.sampler import PlantSampler

RATE = 200.0
DURATION = 50.0
TIME_SCALE = 2.0
TOPICS = ('{cmd: {signals: [g, g1], every: 2}, '
          'meas: {signals: [y, y1], type: PointStamped}, '
          'internal: {signals: [x, x1], every: 3, phase: 1}}')
SOURCES = {
    'g': ('cmd', 'sensor_msgs/JointState', 'g'),
    'g1': ('cmd', 'sensor_msgs/msg/JointState', 'g1.position'),
    'y': ('meas', 'geometry_msgs/PointStamped', 'point.x'),
    'y1': ('meas', 'geometry_msgs/PointStamped', 'point.y'),
    'x': ('internal', 'sensor_msgs/JointState', 'x'),
}
CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'tracking.yaml'
ARGS = ['--ros-args', '--params-file', str(CONFIG)]
#: Stated in docs/nodes.md: x interpolated from 66.7 Hz moves the final estimates by less
#: than this (relative) from the single-JointState run on the master's stamps.
INTERPOLATION_TOLERANCE = 2e-3


def source_overrides(sources=SOURCES, **extra):
    out = []
    for s, (topic, kind, field) in sources.items():
        out += [Parameter('source.%s.topic' % s, value=topic),
                Parameter('source.%s.type' % s, value=kind),
                Parameter('source.%s.field' % s, value=field)]
    out += [Parameter('align.master', value='cmd')]
    return out + [Parameter(k, value=v) for k, v in extra.items()]


def single_topic_reference(plant):
    """Identify the same plant samples, every signal exact, on the master's 100 Hz stamps."""
    model = load_model('tracking')
    values = {n: plant.get_parameter(n).value for n in plant._names}
    sampler = PlantSampler(build_plant('tracking', values), RATE, 0.0, 0,
                           PlantSampler.last_index(DURATION, RATE))
    _, values = sampler.take(int(DURATION * RATE))
    assert values.shape[0] == int(DURATION * RATE) + 1
    names = list(sampler.plant.signal_names)
    cols = [names.index(s) for s in model.signals]
    k = np.arange(0, values.shape[0], 2)
    session = Session(Identifier(model))
    session.feed_batch(k * 5_000_000, values[k][:, cols])
    return session.identifier


def test_three_topics_identify_within_one_percent(context, executor, spin, make_collector):
    plant = PlantNode(context=context, cli_args=ARGS, parameter_overrides=[
        Parameter('topics', value=TOPICS), Parameter('rate', value=RATE),
        Parameter('time_scale', value=TIME_SCALE), Parameter('duration', value=DURATION),
        Parameter('wait_for_subscribers', value=1)])
    # Outputs every 20th sample, deep queues and a long wait: the three topics, the plant
    # and the identifier share one executor thread here, which takes one message per topic
    # in turn, so on a loaded machine the 200 Hz topic lags behind the others.
    ident = IdentifierNode(context=context, cli_args=ARGS, parameter_overrides=source_overrides(
        publish_every=20, **{'align.max_wait': 30.0, 'qos.depth': 20000}))
    col = make_collector({'true_parameters': (JointState, qos.latched_qos())})
    try:
        for node in (plant, ident):
            executor.add_node(node)
        assert spin.until(executor, lambda: plant.finished.done(), 100.0)
        n_master = int(DURATION * RATE) // 2 + 1
        assert spin.until(executor, lambda: ident.gate.processed >= n_master - 1, 60.0), (
            ident._multi.aligner.counts, ident._multi.aligner.messages, ident.gate.counts)
        spin.for_(executor, 0.3)
        counts = ident._multi.aligner.counts
        # The last master sample waits for an internal message after it: never sent.
        assert counts['aligned'] == ident.gate.processed >= n_master - 1
        assert ident.gate.rejected == 0 and counts['restarts'] == 0
        truth = dict(zip(col.messages['true_parameters'][-1].name,
                         col.messages['true_parameters'][-1].position))
        final = ident.ident.physical_dict()
        errors = {k: abs(final[k] - truth[k]) / abs(truth[k]) for k in truth}
        assert max(errors.values()) < 0.01, errors
        ref = single_topic_reference(plant).physical_dict()
        diff = {k: abs(final[k] - ref[k]) / abs(ref[k]) for k in ref}
        assert max(diff.values()) < INTERPOLATION_TOLERANCE, diff
        kv = status_values(ident.diagnostic_status())
        assert kv['aligned samples'] == str(counts['aligned'])
        assert 'master cmd' in kv['signal sources'] or 'master /cmd' in kv['signal sources']
    finally:
        plant.destroy_node()
        ident.destroy_node()


@pytest.mark.parametrize('signal, change, expected', [
    ('y1', ('meas', 'geometry_msgs/PointStamped', 'point.w'),
     "parameters 'source.y1.*': geometry_msgs/msg/PointStamped has no field 'point.w'"),
    ('y1', ('meas', 'geometry_msgs/PointStampd', 'point.x'),
     "parameters 'source.y1.*': unknown message type 'geometry_msgs/PointStampd'"),
    ('y1', ('meas', 'sensor_msgs/JointState', 'y1'),
     'topic meas is given two message types'),
    ('y1', ('meas', 'geometry_msgs/PointStamped', 'header'),
     "field 'header' of geometry_msgs/msg/PointStamped is not a number"),
])
def test_bad_mapping_is_one_clear_error(context, signal, change, expected):
    sources = dict(SOURCES, **{signal: change})
    with pytest.raises(ConfigError) as err:
        IdentifierNode(context=context, cli_args=ARGS,
                       parameter_overrides=source_overrides(sources))
    assert expected in str(err.value)
    assert '\n' not in str(err.value)


def test_type_mismatch_with_a_publisher_is_an_error(context):
    import rclpy
    other = rclpy.create_node('other_publisher', context=context)
    try:
        other.create_publisher(JointState, 'meas', 10)
        with pytest.raises(ConfigError) as err:
            IdentifierNode(context=context, cli_args=ARGS,
                           parameter_overrides=source_overrides())
        assert ('type mismatch: /meas is published as sensor_msgs/msg/JointState, the '
                'mapping says geometry_msgs/msg/PointStamped') in str(err.value)
    finally:
        other.destroy_node()


def test_unknown_topic_is_reported(context, executor, spin):
    ident = IdentifierNode(context=context, cli_args=ARGS,
                           parameter_overrides=source_overrides())
    try:
        kv = status_values(ident.diagnostic_status())
        problems = [v for k, v in kv.items() if k.startswith('topic problem')]
        assert 'no publisher on /cmd (expected sensor_msgs/msg/JointState)' in problems
    finally:
        ident.destroy_node()


def test_best_effort_publisher_is_reported(context, executor, spin):
    import rclpy
    ident = IdentifierNode(context=context)
    other = rclpy.create_node('sensor_publisher', context=context)
    try:
        other.create_publisher(JointState, 'signals', qos_profile_sensor_data)
        executor.add_node(ident)
        executor.add_node(other)
        assert spin.until(executor, lambda: ident._qos_watch.problems, 10.0)
        status = ident.diagnostic_status()
        assert status.level == WARN
        assert ('incompatible QoS on /signals: a publisher offers reliability BEST_EFFORT, '
                'this subscription requests RELIABLE') in status.message
        assert 'set parameter qos.profile' in status.message
    finally:
        other.destroy_node()
        ident.destroy_node()


def test_shipped_pan_tilt_example_loads(context, tmp_path):
    import yaml
    from tcs_identifier.core.plants import make_plant, simulate
    from tcs_identifier.data import SampleStream, write_csv
    from tcs_identifier.nodes.params import unknown_overrides
    # The example derives its auto values from a recording of the robot (derive_from): here
    # 40 s of the pan_tilt plant, its columns named as the model's signals.
    plant = make_plant('pan_tilt')
    t, v = simulate(plant, 40.0, 200.0)
    write_csv(tmp_path / 'first.csv', SampleStream(t, plant.signal_names, v))
    raw = yaml.safe_load((CONFIG.parent / 'examples' / 'pan_tilt.yaml').read_text())
    raw['/**/identifier_node']['ros__parameters']['derive_from'] = str(tmp_path / 'first.csv')
    path = tmp_path / 'pan_tilt.yaml'
    path.write_text(yaml.safe_dump(raw))
    ident = IdentifierNode(context=context, cli_args=['--ros-args', '-r', '__ns:=/robot1',
                                                      '--params-file', str(path)])
    try:
        assert unknown_overrides(ident) == []
        assert ident.ident.model.name == 'pan_tilt' and not ident.ident.model.auto
        assert sorted(s.topic_name for s in ident._source_subs.values()) == [
            '/joint_states', '/pan_tilt/cmd']
        assert ident._multi.master == '/joint_states'
        assert ident._multi.aligner.max_age_ns == 50_000_000
        described = ident._multi.describe()
        for line in ('g1 <- /pan_tilt/cmd sensor_msgs/msg/JointState pan.position',
                     'y1_1 <- /joint_states sensor_msgs/msg/JointState pan.velocity',
                     'y2_2 <- /joint_states sensor_msgs/msg/JointState tilt.position'):
            assert line in described, described
    finally:
        ident.destroy_node()


def test_float64_source_is_stamped_by_arrival_and_says_so(context):
    sources = dict(SOURCES, x=('internal_x', 'std_msgs/Float64', ''))
    ident = IdentifierNode(context=context, cli_args=ARGS,
                           parameter_overrides=source_overrides(sources))
    try:
        assert ident._multi.unstamped() == ['internal_x']
        kv = status_values(ident.diagnostic_status())
        assert kv['stamp of internal_x'] == 'arrival time (the type has no header)'
        assert 'x <- internal_x std_msgs/msg/Float64 data' in kv['signal sources']
    finally:
        ident.destroy_node()


def test_outputs_carry_the_master_topics_frame_id(context, executor, spin, make_collector):
    """Several topics: the outputs' frame_id is the master's (docs/nodes.md), following it."""
    import rclpy
    from geometry_msgs.msg import PointStamped
    from tcs_identifier.core.plants import make_plant, simulate
    from test_identifier_node import NAMES as PLANT, RICH

    ident = IdentifierNode(context=context, cli_args=ARGS,
                           parameter_overrides=source_overrides())
    feeder = rclpy.create_node('frame_feeder', context=context)
    out = qos.output_qos(1000)
    col = make_collector({'parameters': (JointState, out), 'estimates': (JointState, out)})
    pubs = {t: feeder.create_publisher(kind, t, qos.sample_qos())
            for t, kind in (('cmd', JointState), ('meas', PointStamped),
                            ('internal', JointState))}
    _, v = simulate(make_plant('tracking', None, RICH), 1.0, 100.0)
    col_of = {s: PLANT.index(s) for s in PLANT}
    try:
        for node in (ident, feeder):
            executor.add_node(node)
        assert spin.until(executor, lambda: all(p.get_subscription_count() for p in
                                                pubs.values()), 10.0)
        for k in range(v.shape[0]):
            stamp = k * 10_000_000
            master = 'base' if k < 50 else 'gimbal'
            for topic, frame, names in (('cmd', master, ('g', 'g1')),
                                        ('internal', 'body', ('x',))):
                msg = JointState(name=list(names), position=[v[k, col_of[n]] for n in names])
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, 10 ** 9)
                msg.header.frame_id = frame
                pubs[topic].publish(msg)
            point = PointStamped()
            point.header.stamp.sec, point.header.stamp.nanosec = divmod(stamp, 10 ** 9)
            point.header.frame_id = 'camera'
            point.point.x, point.point.y = v[k, col_of['y']], v[k, col_of['y1']]
            pubs['meas'].publish(point)
            if k % 10 == 9:
                spin.for_(executor, 0.02)
        assert spin.until(executor, lambda: len(col.messages['parameters']) >= 95, 10.0), (
            ident._multi.aligner.counts, ident.gate.counts)
        for topic in ('parameters', 'estimates'):
            frames = [m.header.frame_id for m in col.messages[topic]]
            assert set(frames) == {'base', 'gimbal'}, frames
            first = frames.index('gimbal')
            assert frames[:first] == ['base'] * first and set(frames[first:]) == {'gimbal'}
            # The change shows by the sample after the master's frame changed.
            stamps = [m.header.stamp.nanosec + m.header.stamp.sec * 10 ** 9
                      for m in col.messages[topic]]
            assert 48 * 10_000_000 <= stamps[first] <= 50 * 10_000_000, stamps[first]
    finally:
        feeder.destroy_node()
        ident.destroy_node()
