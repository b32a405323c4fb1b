# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""RawSampleReader: reading CDR bytes gives exactly what deserializing them gives."""

import math

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from tcs_identifier.data.jointstate import JOINT_STATE, typestore
from tcs_identifier.nodes.messages import RawSampleReader, SignalMap

SIGNALS = ('g', 'x', 'y')


def joint_state(names, positions, sec=1_790_000_000, nanosec=5, frame='', velocity=()):
    msg = JointState()
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.header.frame_id = frame
    msg.name = list(names)
    msg.position = [float(p) for p in positions]
    msg.velocity = [float(v) for v in velocity]
    return msg


def big_endian(msg):
    """Serialize with the rosbags typestore as a big-endian sender would."""
    store = typestore()
    types = store.types
    m = types[JOINT_STATE](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=msg.header.stamp.sec,
                                                       nanosec=msg.header.stamp.nanosec),
            frame_id=msg.header.frame_id),
        name=list(msg.name), position=np.array(msg.position, dtype=float),
        velocity=np.array(msg.velocity, dtype=float), effort=np.zeros(0))
    return bytes(store.serialize_cdr(m, JOINT_STATE, little_endian=False))


def reference(raw, signal_map):
    msg = deserialize_message(raw, JointState)
    return msg.header.stamp.sec, msg.header.stamp.nanosec, signal_map.values(msg)


def as_dict(values):
    """Return the model signals' values by name (what SampleGate looks at)."""
    if not isinstance(values, dict):
        values = dict(zip(SIGNALS, values))
    return {s: v for s, v in values.items() if s in SIGNALS}


def same(a, b):
    return a.keys() == b.keys() and all(
        (math.isnan(a[k]) and math.isnan(b[k])) or a[k] == b[k] for k in a)


@pytest.mark.parametrize('mapping', [{}, {'y': 'pitch'}])
def test_every_message_reads_as_deserialized(mapping):
    rng = np.random.default_rng(3)
    signal_map = SignalMap(SIGNALS, mapping)
    y = mapping.get('y', 'y')
    names = ['g', 'x', y, 'extra']
    msgs = [joint_state(names, rng.normal(size=4), nanosec=k) for k in range(5)]
    msgs += [
        joint_state(names, [1.0, math.nan, 2.0, math.inf]),           # NaN and Inf values
        joint_state([y, 'x', 'g'], [1.0, 2.0, 3.0]),                  # another order
        joint_state([y, 'x', 'g'], [4.0, 5.0, 6.0], nanosec=9),
        joint_state(names, [1.0, 2.0, 3.0, 4.0], frame='base'),       # another frame_id
        joint_state(names, [1.0, 2.0, 3.0, 4.0], frame='base', velocity=[7.0] * 4),  # + velocity
        joint_state(['g', 'x'], [1.0, 2.0]),                          # a signal missing
        joint_state(names, [1.0, 2.0]),                               # fewer positions
        joint_state(names + [y], [1.0, 2.0, 3.0, 4.0, 5.0]),          # a name twice
        joint_state(names, rng.normal(size=4), sec=1_790_000_001),
        joint_state(names, rng.normal(size=4), sec=1_790_000_002),
    ]
    raws = [serialize_message(m) for m in msgs]
    raws.append(big_endian(msgs[0]))
    raws.append(big_endian(msgs[1]))
    reader = RawSampleReader(signal_map)
    fast = 0
    for raw in raws:
        sec, nanosec, values, msg = reader.read(raw)
        ref = reference(raw, signal_map)
        assert (sec, nanosec) == ref[:2]
        assert same(as_dict(values), as_dict(ref[2])), (values, ref[2])
        fast += msg is None
    # A layout seen just before is read from the buffer: messages 1-5, 7, 9 and the last
    # little-endian one; the others (a new layout, or none usable) are deserialized.
    assert fast == 8


def test_stamp_and_values_from_the_buffer_are_exact():
    reader = RawSampleReader(SignalMap(SIGNALS, {}))
    first = serialize_message(joint_state(SIGNALS, [0.1, 0.2, 0.3]))
    reader.read(first)
    sec, nanosec, values, msg = reader.read(serialize_message(
        joint_state(SIGNALS, [1 / 3, -2.5e-300, 7e300], sec=2_000_000_000, nanosec=999_999_999)))
    assert msg is None
    assert (sec, nanosec) == (2_000_000_000, 999_999_999)
    assert values == [1 / 3, -2.5e-300, 7e300]
