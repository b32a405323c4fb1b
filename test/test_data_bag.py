# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""rosbag2 sample bags: round trips, rclpy compatibility, fast decoding, damaged bags."""

import shutil

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from sensor_msgs.msg import JointState
from tcs_identifier.data import (
    bag_topics, DataError, PartialDataError, read_bag, read_data, SampleStream, write_bag)
from tcs_identifier.data import bagfile, jointstate
from tcs_identifier.data.bagwriter import BagWriter, META_TOPIC, SAMPLES_QOS
import yaml

STORAGES = ['mcap', 'sqlite3']
META = {'system': 'tracking', 'parameters': {'a1': 2.0, 'b1': 0.5}, 'inputs': {'u': 'sine'}}


def stream(n=300, names=('u', 'y'), meta=None, t0=0.25):
    t = t0 + np.arange(n) * 0.001
    values = np.column_stack([np.sin(t * (k + 1)) / 3 for k in range(len(names))])
    return SampleStream(t, names, values, dict(meta or {}))


def storage_file(path):
    return next(x for x in path.iterdir() if x.suffix in ('.mcap', '.db3'))


def joint_state(sec, nsec, names, position, frame_id='', velocity=()):
    types = jointstate.typestore().types
    return types[jointstate.JOINT_STATE](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=sec, nanosec=nsec), frame_id=frame_id),
        name=list(names), position=np.array(position, dtype=float),
        velocity=np.array(velocity, dtype=float), effort=np.zeros(0))


def cdr(*args, **kwargs):
    return bytes(jointstate.typestore().serialize_cdr(joint_state(*args, **kwargs),
                                                      jointstate.JOINT_STATE))


def write_raw(path, raws, topic='/signals', msgtype=jointstate.JOINT_STATE):
    """Write raw messages with rosbags directly, one per millisecond."""
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(topic, msgtype, typestore=jointstate.typestore(),
                                     offered_qos_profiles=[SAMPLES_QOS])
        for i, raw in enumerate(raws):
            writer.write(conn, (i + 1) * 1_000_000, raw)
    return path


def one_line(info):
    message = str(info.value)
    assert '\n' not in message
    return message


@pytest.mark.parametrize('storage', STORAGES)
def test_round_trip(tmp_path, storage):
    original = stream(meta=META)
    write_bag(tmp_path / 'bag', original, storage=storage)
    back = read_bag(tmp_path / 'bag')
    assert back.names == original.names
    assert np.array_equal(back.values, original.values)
    assert np.abs(back.t - original.t).max() < 1e-12
    assert back.meta == META
    write_bag(tmp_path / 'again', back, storage=storage)
    again = read_bag(tmp_path / 'again')
    assert np.array_equal(again.t, back.t) and np.array_equal(again.values, back.values)
    assert read_data(tmp_path / 'bag').names == ('u', 'y')
    assert read_data(storage_file(tmp_path / 'bag')).meta == META


def test_stamps_are_whole_nanoseconds(tmp_path):
    t = np.array([0.0, 0.9999999999, 1.5, 1_700_000_000.123456789])
    write_bag(tmp_path / 'bag', SampleStream(t, ('u',), np.zeros((4, 1))))
    with Reader(tmp_path / 'bag') as reader:
        msgs = [jointstate.typestore().deserialize_cdr(raw, jointstate.JOINT_STATE)
                for _, _, raw in reader.messages()]
    stamps = [(m.header.stamp.sec, m.header.stamp.nanosec) for m in msgs]
    assert stamps[:3] == [(0, 0), (1, 0), (1, 500_000_000)]
    assert stamps[3][0] == 1_700_000_000 and abs(stamps[3][1] - 123_456_789) < 300
    with pytest.raises(DataError, match=r'samples 0 and 1 \(t=1e-10\) fall on the same nano'):
        write_bag(tmp_path / 'close', SampleStream([0.0, 1e-10], ('u',), np.zeros((2, 1))))


@pytest.mark.parametrize('storage', STORAGES)
def test_metadata_version_storage_and_qos(tmp_path, storage):
    write_bag(tmp_path / 'bag', stream(), storage=storage, meta=META)
    info = yaml.safe_load((tmp_path / 'bag' / 'metadata.yaml').read_text())
    info = info['rosbag2_bagfile_information']
    assert info['version'] == 9
    assert info['storage_identifier'] == storage
    topics = {x['topic_metadata']['name']: x for x in info['topics_with_message_count']}
    assert topics['/signals']['message_count'] == 300
    qos, = topics['/signals']['topic_metadata']['offered_qos_profiles']
    assert (qos['reliability'], qos['durability'], qos['history']) == (
        'reliable', 'volatile', 'keep_last')
    assert qos['deadline'] == {'sec': 9223372036, 'nsec': 854775807}
    qos, = topics[META_TOPIC]['topic_metadata']['offered_qos_profiles']
    assert (qos['durability'], qos['depth']) == ('transient_local', 1)
    assert bag_topics(tmp_path / 'bag') == {
        '/signals': 'sensor_msgs/msg/JointState', META_TOPIC: 'std_msgs/msg/String'}


@pytest.mark.parametrize('storage', STORAGES)
def test_rclpy_deserializes_written_messages(tmp_path, storage):
    original = stream(n=50, names=('u1', 'u2', 'y'))
    write_bag(tmp_path / 'bag', original, storage=storage)
    back = read_bag(tmp_path / 'bag')
    with Reader(tmp_path / 'bag') as reader:
        conns = [x for x in reader.connections if x.topic == '/signals']
        msgs = [deserialize_message(raw, JointState) for _, _, raw in reader.messages(conns)]
    assert len(msgs) == 50
    for i, msg in enumerate(msgs):
        assert msg.header.frame_id == '' and list(msg.name) == ['u1', 'u2', 'y']
        assert msg.header.stamp.sec + msg.header.stamp.nanosec / 1e9 == back.t[i]
        assert list(msg.position) == back.values[i].tolist()
        assert len(msg.velocity) == 0 and len(msg.effort) == 0


def rclpy_raws(n, names=('u', 'y')):
    raws = []
    for i in range(n):
        msg = JointState()
        msg.header.stamp.sec = 3 + i // 1000
        msg.header.stamp.nanosec = (i % 1000) * 1_000_000
        msg.header.frame_id = 'plant'
        msg.name = list(names)
        msg.position = [i * 0.5, -i / 3.0][:len(names)]
        raws.append(serialize_message(msg))
    return raws


def test_rclpy_recorded_messages_take_the_fast_path(tmp_path, monkeypatch):
    raws = rclpy_raws(400)
    calls = []
    full = jointstate.Decoder._full
    monkeypatch.setattr(jointstate.Decoder, '_full',
                        lambda self, raw: calls.append(1) or full(self, raw))
    sec, nsec, values, bad = jointstate.Decoder().decode(raws)
    assert bad is None and len(calls) == 1
    assert values[:, 0].tolist() == [i * 0.5 for i in range(400)]
    monkeypatch.undo()
    write_raw(tmp_path / 'bag', raws)
    fast, slow = read_bag(tmp_path / 'bag'), read_bag(tmp_path / 'bag', fast=False)
    assert np.array_equal(fast.t, slow.t) and np.array_equal(fast.values, slow.values)
    assert fast.t[1] == 3.001 and fast.values[3].tolist() == [1.5, -1.0]


def test_fast_and_typestore_decoding_agree_on_mixed_layouts():
    names = ('a', 'bb', 'c')
    raws = [cdr(1, i, names, [i, 2 * i, 3.5]) for i in range(20)]
    raws[3] = cdr(1, 3, names, [3, 6, 3.5], frame_id='other')
    raws[5] = cdr(1, 5, names, [5, 10, 3.5], velocity=[1.0, 2.0, 3.0])
    raws[7] = cdr(1, 7, names, [7, 14, 3.5], velocity=[1.0])
    raws[9] = bytes(jointstate.typestore().serialize_cdr(
        joint_state(1, 9, names, [9, 18, 3.5]), jointstate.JOINT_STATE, little_endian=False))
    fast = jointstate.Decoder(fast=True).decode(raws)
    slow = jointstate.Decoder(fast=False).decode(raws)
    assert fast[3] is None and slow[3] is None
    for a, b in zip(fast[:3], slow[:3]):
        assert np.array_equal(a, b)
    assert fast[2][:, 1].tolist() == [2.0 * i for i in range(20)]


def test_several_topics_and_per_topic_meta(tmp_path):
    first, second = stream(meta={'system': 'one'}), stream(n=100, names=('x',), t0=0.2)
    write_bag(tmp_path / 'bag', {'signals': first, '/plant/state': second},
              meta={'run': 7}, storage='sqlite3')
    assert set(bag_topics(tmp_path / 'bag')) == {'/signals', '/plant/state', META_TOPIC}
    back = read_bag(tmp_path / 'bag', topic='/plant/state')
    assert back.names == ('x',) and np.array_equal(back.values, second.values)
    assert back.meta == {'run': 7}
    assert read_bag(tmp_path / 'bag').meta == {'system': 'one', 'run': 7}
    with Reader(tmp_path / 'bag') as reader:
        stamps = [stamp for _, stamp, _ in reader.messages()]
    assert stamps == sorted(stamps)


def test_time_window(tmp_path):
    write_bag(tmp_path / 'bag', stream())
    part = read_bag(tmp_path / 'bag', start=0.3, stop=0.4)
    assert len(part) == 100 and part.t[0] == 0.3 and part.t[-1] == 0.399
    with pytest.raises(DataError, match=r'has 0 samples in \[5, None\)'):
        read_bag(tmp_path / 'bag', start=5)
    with pytest.raises(DataError, match='empty time window'):
        read_bag(tmp_path / 'bag', start=1, stop=1)


def test_missing_path_and_things_that_are_not_bags(tmp_path):
    with pytest.raises(DataError) as info:
        read_bag(tmp_path / 'none')
    assert one_line(info) == f'{tmp_path / "none"}: no such file or directory'
    (tmp_path / 'empty').mkdir()
    (tmp_path / 'x.txt').write_text('hello')
    (tmp_path / 'x.mcap').write_bytes(b'not an mcap file at all')
    (tmp_path / 'x.db3').write_bytes(b'not a database either' * 100)
    for name in ['empty', 'x.txt', 'x.mcap', 'x.db3']:
        with pytest.raises(DataError) as info:
            read_bag(tmp_path / name)
        assert one_line(info).startswith(f'{tmp_path / name}: not a')
    with pytest.raises(DataError, match='unknown kind of data file'):
        read_data(tmp_path / 'x.txt')


def test_missing_topic_lists_topics_and_wrong_type(tmp_path):
    write_bag(tmp_path / 'bag', stream(), meta=META)
    with pytest.raises(DataError) as info:
        read_bag(tmp_path / 'bag', topic='joint_states')
    assert one_line(info) == (
        f"{tmp_path / 'bag'}: no topic '/joint_states'; the bag has: "
        '/signals (sensor_msgs/msg/JointState), /tcs/meta (std_msgs/msg/String)')
    with pytest.raises(DataError) as info:
        read_bag(tmp_path / 'bag', topic=META_TOPIC)
    assert one_line(info) == (f"{tmp_path / 'bag'}: topic '/tcs/meta' has type "
                              'std_msgs/msg/String, expected sensor_msgs/msg/JointState')


def test_message_without_names(tmp_path):
    write_raw(tmp_path / 'bag', [cdr(0, i, [], []) for i in range(5)])
    with pytest.raises(DataError) as info:
        read_bag(tmp_path / 'bag')
    assert not isinstance(info.value, PartialDataError)
    assert "topic '/signals' message 0 (recorded at 0.001000000 s) has no joint names" in (
        one_line(info))


@pytest.mark.parametrize('bad, expected', [
    (cdr(0, 7, ['u', 'x'], [1.0, 2.0]),
     "message 7 (recorded at 0.008000000 s) has names ['u', 'x'] instead of ['u', 'y'] "
     "(missing 'y'; extra 'x')"),
    (cdr(0, 7, ['y', 'u'], [1.0, 2.0]), '(same names in another order)'),
    (cdr(0, 7, [], []), 'message 7 (recorded at 0.008000000 s) has no joint names'),
    (cdr(0, 7, ['u', 'y'], [1.0]), 'message 7 (recorded at 0.008000000 s) has 2 names but 1 '),
    (b'\x00\x01\x00\x00\x01', 'message 7 (recorded at 0.008000000 s) cannot be deserialized'),
])
def test_bad_message_keeps_the_good_prefix(tmp_path, bad, expected):
    raws = [cdr(0, i, ['u', 'y'], [i, -i]) for i in range(12)]
    raws[7] = bad
    write_raw(tmp_path / 'bag', raws)
    for fast in (True, False):
        with pytest.raises(PartialDataError) as info:
            read_bag(tmp_path / 'bag', fast=fast)
        assert expected in one_line(info)
        assert 'kept the 7 samples before it, up to t=6e-09 s' in one_line(info)
        assert info.value.stream.values[:, 0].tolist() == list(range(7))


@pytest.mark.parametrize('fast', [True, False])
def test_bad_samples_are_read_as_recorded(tmp_path, fast):
    # NaN and a repeated stamp are not format errors: the reader hands them over with the
    # exact integer stamps, and the session that identifies them decides (test_session).
    raws = [cdr(0, i, ['u', 'y'], [i, -i]) for i in range(12)]
    raws[7] = cdr(0, 7, ['u', 'y'], [1.0, np.nan])
    raws[9] = cdr(0, 8, ['u', 'y'], [1.0, 2.0])
    write_raw(tmp_path / 'bag', raws)
    back = read_bag(tmp_path / 'bag', fast=fast)
    assert back.ns.tolist() == [0, 1, 2, 3, 4, 5, 6, 7, 8, 8, 10, 11]
    assert np.isnan(back.values[7, 1]) and back.values[9].tolist() == [1.0, 2.0]
    np.testing.assert_array_equal(back.t, back.ns / 1e9)


def test_problem_after_the_window_is_no_error(tmp_path):
    raws = [cdr(i, 0, ['u'], [i]) for i in range(10)]
    raws[8] = cdr(8, 0, ['v'], [8])
    write_raw(tmp_path / 'bag', raws)
    assert read_bag(tmp_path / 'bag', stop=7).t.tolist() == list(range(7))
    with pytest.raises(PartialDataError):
        read_bag(tmp_path / 'bag', stop=7.5)
    with pytest.raises(DataError, match=r'no samples before it in \[8.5, None\)'):
        read_bag(tmp_path / 'bag', start=8.5)


def big_bag(tmp_path, storage='mcap'):
    original = stream(n=20000)
    write_bag(tmp_path / 'bag', original, storage=storage, meta=META)
    return original, tmp_path / 'bag', storage_file(tmp_path / 'bag')


def assert_prefix(info, original, at_least=1):
    part = info.value.stream
    assert len(part) >= at_least
    assert np.array_equal(part.values, original.values[:len(part)])
    assert np.abs(part.t - original.t[:len(part)]).max() < 1e-12
    assert part.meta == META
    assert f'kept the {len(part)} samples before it' in one_line(info)
    return len(part)


@pytest.mark.parametrize('fraction', [0.999, 0.6, 0.02])
def test_truncated_mcap_gives_the_good_prefix(tmp_path, fraction):
    original, bag, data = big_bag(tmp_path)
    size = data.stat().st_size
    with data.open('r+b') as f:
        f.truncate(int(size * fraction))
    with pytest.raises(PartialDataError) as info:
        read_bag(bag)
    assert 'damaged bag' in one_line(info) and 'cut off' in one_line(info)
    kept = assert_prefix(info, original, at_least=int(20000 * fraction * 0.8))
    with pytest.raises(PartialDataError) as again:
        read_bag(data)
    assert len(again.value.stream) == kept
    with pytest.raises(DataError, match='damaged bag'):
        bag_topics(bag)


def test_corrupt_message_bytes_give_the_good_prefix(tmp_path):
    original, bag, data = big_bag(tmp_path)
    target = jointstate.encode(original.names, *jointstate.split_stamps(original.t[[12345]]),
                               original.values[[12345]])[0]
    contents = bytearray(data.read_bytes())
    where = contents.find(target)
    contents[where:where + 4] = b'\xde\xad\xbe\xef'
    data.write_bytes(bytes(contents))
    with pytest.raises(PartialDataError) as info:
        read_bag(bag)
    assert 'message 12345 (recorded at 12.595000000 s) cannot be deserialized' in one_line(info)
    assert assert_prefix(info, original) == 12345


def test_silently_skipped_record_is_found_by_strict_scan(tmp_path):
    original, bag, data = big_bag(tmp_path)
    target = jointstate.encode(original.names, *jointstate.split_stamps(original.t[[5000]]),
                               original.values[[5000]])[0]
    contents = bytearray(data.read_bytes())
    header = contents.find(target) - 31
    assert contents[header] == 0x05
    contents[header] = 0x42  # rosbags skips unknown records by their length
    data.write_bytes(bytes(contents))
    with pytest.raises(PartialDataError) as info:
        read_bag(bag)
    assert 'unexpected record kind 0x42' in one_line(info)
    assert assert_prefix(info, original) == 5000


def test_missing_metadata_yaml_reads_the_storage_file(tmp_path):
    for storage in STORAGES:
        original, bag, _ = big_bag(tmp_path / storage, storage)
        (bag / 'metadata.yaml').unlink()
        with pytest.raises(PartialDataError) as info:
            read_bag(bag)
        assert 'metadata.yaml is missing' in one_line(info)
        assert assert_prefix(info, original) == 20000


def test_truncated_sqlite_is_refused_whole(tmp_path):
    _, bag, data = big_bag(tmp_path, 'sqlite3')
    with data.open('r+b') as f:
        f.truncate(data.stat().st_size // 2)
    with pytest.raises(DataError) as info:
        read_bag(bag)
    assert 'not a readable rosbag2 bag' in one_line(info)
    assert 'malformed' in one_line(info)


def test_bad_meta_message_warns_and_keeps_the_data(tmp_path):
    write_bag(tmp_path / 'bag', stream())
    store = jointstate.typestore()
    text = store.types[jointstate.STRING](data='{not json')
    with Writer(tmp_path / 'meta', version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(META_TOPIC, jointstate.STRING, typestore=store)
        writer.write(conn, 1, bytes(store.serialize_cdr(text, jointstate.STRING)))
        conn = writer.add_connection('/signals', jointstate.JOINT_STATE, typestore=store)
        with Reader(tmp_path / 'bag') as reader:
            for _, stamp, raw in reader.messages():
                writer.write(conn, stamp, raw)
    with pytest.warns(UserWarning, match='/tcs/meta message 0 ignored'):
        back = read_bag(tmp_path / 'meta')
    assert len(back) == 300 and back.meta == {}


def test_write_errors(tmp_path):
    good = stream()
    write_bag(tmp_path / 'bag', good)
    for kwargs, expected in [
        ({}, 'already exists; not overwriting'),
        ({'storage': 'rosbag1'}, "unknown storage 'rosbag1'; use mcap or sqlite3"),
    ]:
        with pytest.raises(DataError, match=expected):
            write_bag(tmp_path / 'bag', good, **kwargs)
    cases = [
        (SampleStream([-1.0, 0.0], ('u',), [[0.0], [1.0]]), r'stamps must lie in \[0, 2\*\*31\)'),
        ({'/tcs/meta': good}, 'is given twice or is reserved'),
        ({'a': good, '/a': good}, 'is given twice or is reserved'),
        ({}, 'no streams to write'),
        (stream(meta={1: 2}), 'metadata key 1 is not a name'),
    ]
    for i, (streams, expected) in enumerate(cases):
        with pytest.raises(DataError, match=expected):
            write_bag(tmp_path / f'new{i}', streams)
        assert not (tmp_path / f'new{i}').exists()


def test_salvage_of_split_bag_directory(tmp_path):
    first, second = stream(n=1000, meta=META), stream(n=1000, meta=META, t0=1.25)
    write_bag(tmp_path / 'a', first)
    write_bag(tmp_path / 'b', second)
    (tmp_path / 'split').mkdir()
    shutil.move(storage_file(tmp_path / 'b'), tmp_path / 'split' / 'split_10.mcap')
    shutil.move(storage_file(tmp_path / 'a'), tmp_path / 'split' / 'split_9.mcap')
    with pytest.raises(PartialDataError) as info:
        read_bag(tmp_path / 'split')
    assert 'metadata.yaml is missing' in one_line(info)
    part = info.value.stream
    assert np.array_equal(part.values, np.vstack([first.values, second.values]))
    assert part.meta == META


@pytest.mark.parametrize('compress', [False, True])
def test_direct_mcap_read_equals_rosbags(tmp_path, compress, monkeypatch):
    # The one-pass MCAP read (data/mcapdirect.py) against rosbags' message iteration on
    # two interleaved topics, chunks of both and, compressed, zstd chunks.
    first, second = stream(n=3000, meta=META), stream(n=2000, meta=META, t0=0.0005)
    with BagWriter(tmp_path / 'bag', compress=compress) as writer:
        writer.write_meta({'/a': META, '/b': META}, 0)
        stamps = np.concatenate([first.ns, second.ns])
        order = np.argsort(stamps, kind='stable')
        writer.write_samples({'/a': (first.names, first.values)}, first.ns[:0])
        raws = {'/a': jointstate.encode(first.names, *jointstate.split_ns(first.ns),
                                        first.values),
                '/b': jointstate.encode(second.names, *jointstate.split_ns(second.ns),
                                        second.values)}
        writer.add_topic('/b', jointstate.JOINT_STATE)
        for i in order.tolist():
            topic, k = ('/a', i) if i < len(first) else ('/b', i - len(first))
            writer.write(topic, int(stamps[i]), raws[topic][k])
    direct = {t: read_bag(tmp_path / 'bag', t, raw=True) for t in ('a', 'b')}
    monkeypatch.setattr(bagfile, 'DIRECT_LIMIT', 0)
    slow = {t: read_bag(tmp_path / 'bag', t, raw=True) for t in ('a', 'b')}
    for t in ('a', 'b'):
        assert np.array_equal(direct[t].ns, slow[t].ns)
        assert np.array_equal(direct[t].values, slow[t].values)
        assert direct[t].meta == slow[t].meta == META and direct[t].raws == slow[t].raws
    assert len(direct['a']) == 3000 and len(direct['b']) == 2000
