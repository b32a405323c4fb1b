# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
tcs-identify on bags: result bags, and every kind of bad bag.

A bad bag gives one line ``tcs-identify: error: ...`` and exit status 2.  When part of
it is good (a truncated file, a message that cannot be decoded, names that change, a
NaN, a sample the identifier rejects) that part is identified, --out-csv and --out-bag
hold every sample up to the last good one, and the error line says where it stopped.
"""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from rosbags.rosbag2 import Reader, StoragePlugin, Writer

from tcs_identifier.cli.identify import main
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.data import PartialDataError, read_bag, SampleStream, write_bag
from tcs_identifier.data.bagwriter import SAMPLES_QOS
from tcs_identifier.data.jointstate import encode, JOINT_STATE, split_stamps, typestore

BAD_AT = 1500


@pytest.fixture(scope='module')
def run30():
    """Return 30 s of the tracking system on the rich input at 100 Hz, as a stream."""
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, values = simulate(plant, 30.0, 100.0)
    return SampleStream(t, plant.signal_names, values,
                        {'system': 'tracking', 'parameters': plant.parameters})


@pytest.fixture(scope='module')
def good(run30, tmp_path_factory):
    path = tmp_path_factory.mktemp('bags') / 'good'
    write_bag(path, run30)
    return path


def write_raw(path, raws, topic='/signals'):
    """Write serialized JointState messages with rosbags, recorded at their index in ms."""
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(topic, JOINT_STATE, typestore=typestore(),
                                     offered_qos_profiles=[SAMPLES_QOS])
        for i, raw in enumerate(raws):
            writer.write(conn, (i + 1) * 1_000_000, raw)
    return path


def messages(stream, names=None, columns=None):
    sec, nsec = split_stamps(stream.t)
    values = stream.values if columns is None else stream.values[:, columns]
    return encode(names or stream.names, sec, nsec, values)


def read_input(bag):
    """Return what tcs-identify reads from a bag: all of it, or its good part."""
    try:
        return read_bag(bag)
    except PartialDataError as exc:
        return exc.stream


def identify(capsys, *args):
    status = main([str(a) for a in args] + ['--quiet'])
    out, err = capsys.readouterr()
    return status, out, err


def error_line(status, err):
    assert status == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith('tcs-identify: error: ')
    assert 'Traceback' not in err
    return lines[0]


def out_rows(path):
    with open(path) as f:
        return list(csv.reader(x for x in f if not x.startswith('#')))[1:]


def check_partial(tmp_path, bag, good_samples, out, line, read=None):
    """
    Check that the outputs hold the first good_samples samples and the line says so.

    ``read``: how many samples the reader hands over (default good_samples: the bag is
    damaged there; more when the session rejected a sample the reader read).
    """
    k = good_samples
    stream = read_input(bag)
    assert len(stream) == (k if read is None else read)
    stream = stream.rows(np.arange(k))
    res = json.loads(out)
    assert res['samples'] == k and res['t_end'] == pytest.approx(stream.t[k - 1])
    assert 'error' in res
    assert 'up to sample %d, t=%r s' % (k - 1, float(stream.t[k - 1])) in line
    rows = out_rows(tmp_path / 'out.csv')
    assert len(rows) == k and float(rows[-1][0]) == stream.t[k - 1]
    estimates = read_bag(tmp_path / 'out', 'estimates')
    assert len(estimates) == k
    assert np.array_equal(estimates.t, stream.t[:k])
    assert np.array_equal(estimates.values[-1], [float(x) for x in rows[-1][1:7]])
    copy = read_bag(tmp_path / 'out', 'signals')
    assert np.array_equal(copy.values, stream.values[:k]) and copy.meta == stream.meta
    assert 'stopped' in estimates.meta


def identify_partial(capsys, tmp_path, bag, *extra):
    return identify(capsys, bag, '--json', '--out-csv', tmp_path / 'out.csv', '--out-bag',
                    tmp_path / 'out', *extra)


def test_result_bag_of_a_good_bag(capsys, tmp_path, good, run30):
    status, out, err = identify(capsys, good, '--json', '--out-bag', tmp_path / 'out')
    assert status == 0, err
    assert json.loads(out)['samples'] == len(run30)
    with Reader(tmp_path / 'out') as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert topics == {'/signals': JOINT_STATE, '/estimates': JOINT_STATE,
                      '/parameters': JOINT_STATE, '/prediction_errors': JOINT_STATE,
                      '/model_outputs': JOINT_STATE, '/tcs/meta': 'std_msgs/msg/String'}
    assert counts['/tcs/meta'] == 1
    assert {counts[t] for t in topics if t != '/tcs/meta'} == {len(run30)}
    errors = read_bag(tmp_path / 'out', 'prediction_errors')
    assert errors.names == ('36.1', '36.2') and np.array_equal(errors.t, read_bag(good).t)
    assert errors.meta['model'] == 'tracking' and errors.meta['source'] == str(good)
    zhat = read_bag(tmp_path / 'out', 'model_outputs')        # the registry's zhat entry
    assert zhat.names == ('36.1', '36.2')
    np.testing.assert_allclose(zhat.values - errors.values, read_bag(good).columns(('x', 'y')),
                               rtol=0, atol=1e-12)                # e = zhat - z (eq 36)
    status, _, err = identify(capsys, good, '--out-bag', tmp_path / 'out')
    assert 'already exists' in error_line(status, err)


def test_missing_bag(capsys, tmp_path):
    status, _, err = identify(capsys, tmp_path / 'nothing', '--out-bag', tmp_path / 'out')
    line = error_line(status, err)
    assert str(tmp_path / 'nothing') in line and 'no such file' in line
    assert not (tmp_path / 'out').exists()


def test_storage_file_that_is_not_a_bag(capsys, tmp_path):
    (tmp_path / 'junk.mcap').write_bytes(b'\x89MCAP0\r\n' + bytes(range(256)) * 8)
    status, _, err = identify(capsys, tmp_path / 'junk.mcap', '--out-bag', tmp_path / 'out')
    assert 'junk.mcap' in error_line(status, err)
    assert not (tmp_path / 'out').exists()


def test_truncated_bag(capsys, tmp_path, good, run30):
    data = (good / 'good.mcap').read_bytes()
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:len(data) * 6 // 10])
    with pytest.raises(PartialDataError) as info:
        read_bag(cut)
    kept = len(info.value.stream)
    assert 100 < kept < len(run30)
    status, out, err = identify_partial(capsys, tmp_path, cut, '--model', 'tracking')
    line = error_line(status, err)
    assert 'cut off' in line and 'kept the %d samples' % kept in line
    check_partial(tmp_path, cut, kept, out, line)


def test_corrupt_message(capsys, tmp_path, run30):
    raws = messages(run30)
    raws[BAD_AT] = raws[BAD_AT][:40] + b'\xff' * 8
    bag = write_raw(tmp_path / 'corrupt', raws)
    status, out, err = identify_partial(capsys, tmp_path, bag, '--model', 'tracking')
    line = error_line(status, err)
    assert 'message %d (recorded at' % BAD_AT in line and 'cannot be deserialized' in line
    check_partial(tmp_path, bag, BAD_AT, out, line)


def test_bag_without_the_topic(capsys, tmp_path, run30):
    write_bag(tmp_path / 'other', run30, topic='/plant/joints')
    status, _, err = identify(capsys, tmp_path / 'other', '--out-bag', tmp_path / 'out')
    line = error_line(status, err)
    assert "no topic '/signals'" in line
    assert '/plant/joints (sensor_msgs/msg/JointState)' in line and '/tcs/meta' in line
    assert not (tmp_path / 'out').exists()
    status, out, err = identify(capsys, tmp_path / 'other', '--topic', 'plant/joints', '--json')
    assert status == 0, err


def test_topic_of_another_type(capsys, good):
    status, _, err = identify(capsys, good, '--topic', 'tcs/meta')
    line = error_line(status, err)
    assert "'/tcs/meta' has type std_msgs/msg/String, expected sensor_msgs/msg/JointState" in line


def test_messages_without_a_required_name(capsys, tmp_path, run30):
    names = run30.names[:-1]
    bag = write_raw(tmp_path / 'no_y1', messages(run30, names, list(range(len(names)))))
    status, _, err = identify(capsys, bag, '--model', 'tracking', '--out-bag', tmp_path / 'out')
    line = error_line(status, err)
    assert "no signal 'y1'" in line and ', '.join(names) in line
    assert not (tmp_path / 'out').exists()


def test_names_change_part_way(capsys, tmp_path, run30):
    names = run30.names[:-1]
    head = SampleStream(run30.t[:BAD_AT], run30.names, run30.values[:BAD_AT])
    tail = SampleStream(run30.t[BAD_AT:], names, run30.values[BAD_AT:, :-1])
    bag = write_raw(tmp_path / 'renamed', messages(head) + messages(tail))
    status, out, err = identify_partial(capsys, tmp_path, bag, '--model', 'tracking')
    line = error_line(status, err)
    assert 'message %d' % BAD_AT in line and "missing 'y1'" in line
    check_partial(tmp_path, bag, BAD_AT, out, line)


def test_nan_part_way(capsys, tmp_path, run30):
    values = run30.values.copy()
    values[BAD_AT, 2] = np.nan
    bag = write_raw(tmp_path / 'nan', messages(SampleStream(run30.t, run30.names, values)))
    status, out, err = identify_partial(capsys, tmp_path, bag, '--model', 'tracking')
    line = error_line(status, err)
    assert 'message %d: sample %d' % (BAD_AT, BAD_AT) in line and 'NaN or Inf in x' in line
    check_partial(tmp_path, bag, BAD_AT, out, line, read=len(run30))


def test_sample_the_identifier_rejects(capsys, tmp_path):
    model = tmp_path / 'inverse.yaml'
    model.write_text('name: inverse\nsystem: inverse\nequations:\n  - name: e\n    output: z\n'
                     '    chi: 1.0\n    regressors: {a: 1 / (u - 2)}\n')
    t = np.arange(300) * 0.01
    u = 1.0 + t / t[BAD_AT // 10]
    stream = SampleStream(t, ('u', 'z'), np.column_stack([u, np.sin(t)]), {})
    assert u[BAD_AT // 10] == 2.0
    write_bag(tmp_path / 'run', stream)
    status, out, err = identify(capsys, tmp_path / 'run', '--model', model, '--json',
                                '--out-bag', tmp_path / 'out', '--out-csv', tmp_path / 'out.csv')
    line = error_line(status, err)
    k = BAD_AT // 10
    assert 'message %d: sample %d (t=' % (k, k) in line and 'up to sample %d' % (k - 1) in line
    assert json.loads(out)['samples'] == k
    assert len(out_rows(tmp_path / 'out.csv')) == k
    assert len(read_bag(tmp_path / 'out', 'estimates')) == k


def test_command_line_exit_status(tmp_path, good):
    data = (good / 'good.mcap').read_bytes()
    (tmp_path / 'cut.mcap').write_bytes(data[:len(data) // 2])
    r = subprocess.run([sys.executable, '-m', 'tcs_identifier.cli.identify', tmp_path / 'cut.mcap',
                        '--model', 'tracking', '-q', '--out-bag', tmp_path / 'out'],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and 'Traceback' not in r.stderr
    line, = r.stderr.strip().splitlines()
    assert line.startswith('tcs-identify: error: ') and 'up to sample' in line
    assert 'Physical parameters' in r.stdout
    assert len(read_bag(tmp_path / 'out', 'estimates')) > 100
