# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""tcs-identify on a bag whose signals are on three topics (--map TOPIC:TYPE:FIELD, --sources)."""

import json
from pathlib import Path

from cli_helpers import POINT, point_raw
import numpy as np
import pytest
from tcs_identifier.cli.identify import main
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.core.session import Session
from tcs_identifier.data.bagwriter import BagWriter
from tcs_identifier.data.jointstate import encode, JOINT_STATE, split_ns
import yaml

MAPS = ['g=/cmd:sensor_msgs/JointState:g', 'g1=/cmd:sensor_msgs/JointState:g1',
        'y=/meas:geometry_msgs/PointStamped:point.x',
        'y1=/meas:geometry_msgs/PointStamped:point.y',
        'x=/internal:sensor_msgs/JointState:x.position']
#: As in test_multitopic.py and docs/nodes.md: x interpolated from 66.7 Hz.
INTERPOLATION_TOLERANCE = 2e-3


@pytest.fixture(scope='module')
def split_bag(tmp_path_factory):
    """Write a 200 Hz simulation as /cmd (100 Hz), /meas (200 Hz), /internal (66.7 Hz)."""
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, values = simulate(plant, 80.0, 200.0)
    col = {s: plant.signal_names.index(s) for s in plant.signal_names}
    stamps = np.round(t * 1e9).astype(np.int64)
    path = tmp_path_factory.mktemp('bags') / 'split'
    sec, nsec = split_ns(stamps)
    cmd = encode(['g', 'g1'], sec, nsec, values[:, [col['g'], col['g1']]])
    internal = encode(['x', 'x1'], sec, nsec, values[:, [col['x'], col['x1']]])
    with BagWriter(path) as bag:
        bag.add_topic('/cmd', JOINT_STATE)
        bag.add_topic('/meas', POINT)
        bag.add_topic('/internal', JOINT_STATE)
        for k, stamp in enumerate(stamps.tolist()):
            if k % 2 == 0:
                bag.write('/cmd', stamp + 200_000, cmd[k])
            bag.write('/meas', stamp + 300_000,
                      point_raw(stamp, values[k, col['y']], values[k, col['y1']]))
            if k % 3 == 1:
                bag.write('/internal', stamp + 100_000, internal[k])
    ident = Identifier('tracking')
    order = [col[s] for s in ident.signal_names]
    k = np.arange(0, stamps.shape[0], 2)
    Session(ident).feed_batch(stamps[k], values[k][:, order])
    return path, ident.physical_dict(), plant.parameters


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_three_topics_of_a_bag(capsys, split_bag):
    path, reference, truth = split_bag
    args = [str(path), '--model', 'tracking', '--json', '--master', '/cmd']
    for m in MAPS:
        args += ['--map', m]
    code, out, err = run(capsys, *args)
    assert code == 0, err
    res = json.loads(out)
    got = res['parameters']
    assert max(abs(got[k] - truth[k]) / abs(truth[k]) for k in truth) < 0.01
    assert max(abs(got[k] - reference[k]) / abs(reference[k])
               for k in reference) < INTERPOLATION_TOLERANCE
    assert 'aligned 8000 samples on /cmd' in err       # the first has no /internal before


def test_sources_from_a_params_file(capsys, split_bag, tmp_path):
    path, reference, _ = split_bag
    params = tmp_path / 'p.yaml'
    lines = ['/**/identifier_node:', '  ros__parameters:', '    align:',
             '      master: /cmd', '    source:']
    for m in MAPS:
        signal, _, spec = m.partition('=')
        topic, kind, field = spec.split(':')
        lines += ['      %s: {topic: %s, type: %s, field: %s}' % (signal, topic, kind, field)]
    params.write_text('\n'.join(lines) + '\n')
    code, out, err = run(capsys, str(path), '--model', 'tracking', '--json',
                         '--sources', str(params))
    assert code == 0, err
    got = json.loads(out)['parameters']
    assert max(abs(got[k] - reference[k]) / abs(reference[k])
               for k in reference) < INTERPOLATION_TOLERANCE


@pytest.mark.parametrize('bad, expected', [
    ('y=/nope:geometry_msgs/PointStamped:point.x', "no topic '/nope' (mapped for y); the bag "
     'has: /cmd (sensor_msgs/msg/JointState), /internal'),
    ('y=/meas:geometry_msgs/PointStamped:point.q', "parameters 'source.y.*': geometry_msgs/"
     "msg/PointStamped has no field 'point.q'"),
    ('y=/internal:geometry_msgs/PointStamped:point.x', 'topic /internal is given two message '
     'types'),
    ('y=/meas:geometry_msgs/PointStampd:point.x', "parameters 'source.y.*': unknown message "
     "type 'geometry_msgs/PointStampd'"),
])
def test_bad_mappings_are_one_line(capsys, split_bag, bad, expected):
    path, _, _ = split_bag
    args = [str(path), '--model', 'tracking']
    for m in MAPS + [bad]:
        args += ['--map', m]
    code, out, err = run(capsys, *args)
    assert code == 2
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and expected in lines[0], err


def test_type_mismatch_with_the_bag(capsys, split_bag):
    path, _, _ = split_bag
    maps = [m for m in MAPS if not m.startswith('y')] + [
        'y=/meas:sensor_msgs/JointState:y', 'y1=/meas:sensor_msgs/JointState:y1']
    args = [str(path), '--model', 'tracking']
    for m in maps:
        args += ['--map', m]
    code, _, err = run(capsys, *args)
    assert code == 2
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1
    assert ("topic '/meas' has type geometry_msgs/msg/PointStamped, the mapping of y, y1 says "
            'sensor_msgs/msg/JointState') in lines[0]


def test_save_then_initial(capsys, split_bag, tmp_path):
    path, _, _ = split_bag
    saved = tmp_path / 'est.yaml'
    args = [str(path), '--model', 'tracking', '--json']
    for m in MAPS:
        args += ['--map', m]
    code, out, err = run(capsys, *args, '--save', str(saved))
    assert code == 0, err
    data = yaml.safe_load(saved.read_text())
    final = json.loads(out)
    assert data['physical'] == final['parameters']
    # The estimates alone (state removed): a new pass over the bag starts from them.
    del data['state']
    saved.write_text(yaml.safe_dump(data))
    csv = tmp_path / 'out.csv'
    code, out, err = run(capsys, *args, '--initial', str(saved), '--out-csv', str(csv))
    assert code == 0, err
    header, first = [line for line in csv.read_text().splitlines()
                     if not line.startswith('#')][:2]
    row = dict(zip(header.split(','), first.split(',')))
    for p, v in data['estimates'].items():
        assert float(row['est_' + p]) == pytest.approx(v, rel=1e-12)


def test_one_topic_mapped_as_sources_equals_the_plain_run(capsys):
    bag = str(Path(__file__).resolve().parents[1] / 'bags' / 'tracking_paper')
    code, plain, err = run(capsys, bag, '--json', '-q')
    assert code == 0, err
    code, mapped, err = run(capsys, bag, '--model', 'tracking', '--json', '-q',
                            '--map', 'y=/signals:sensor_msgs/JointState:y')
    assert code == 0, err
    # Every stamp of the other "topic" equals a master stamp: nothing is interpolated.
    assert json.loads(mapped)['estimates'] == json.loads(plain)['estimates']


def test_no_aligned_sample_is_an_error(capsys):
    bag = str(Path(__file__).resolve().parents[1] / 'bags' / 'tracking_paper')
    code, _, err = run(capsys, bag, '--model', 'tracking', '-q',
                       '--map', 'y=/signals:sensor_msgs/JointState:nope')
    assert code == 2
    assert 'no sample could be aligned on signals' in err
    assert "JointState has no position of joint 'nope'" in err
