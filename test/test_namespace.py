# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Both nodes under a namespace with the shipped parameter files; names, frames, tcs/meta.

The shipped files are keyed ``/**/plant_node:`` and ``/**/identifier_node:``, so
``-r __ns:=/robot1 --params-file config/tracking.yaml`` applies them (with plain keys the
inputs stayed empty and nothing was identifiable).  Every node takes ``node_name`` and
``namespace`` (composition); the inputs' frame_id goes on the outputs; ``tcs/meta`` is
relative.
"""

import json

from conftest import CONFIG, params, ROOT
import pytest
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tcs_identifier.data import read_bag, write_bag
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.bag_player import BagPlayer
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.messages import status_values
from tcs_identifier.nodes.plant_node import PlantNode
from tcs_identifier.nodes.recorder import Recorder
from test_identifier_node import NAMES, OUT, rich, Stream  # noqa: F401
import yaml

NS_ARGS = ['--ros-args', '-r', '__ns:=/robot1', '--params-file', str(CONFIG / 'tracking.yaml')]


def test_both_nodes_under_a_namespace_with_the_shipped_file_converge(
        nodes, make_collector, executor, spin):
    # 60 s: the shipped (gradient) law is within 0.4 % by then (1 % asserted)
    plant = nodes(PlantNode, cli_args=NS_ARGS, time_scale=4.0, duration=60.0,
                  wait_for_subscribers=1)
    ident = nodes(IdentifierNode, cli_args=NS_ARGS)
    assert plant.get_fully_qualified_name() == '/robot1/plant_node'
    assert ident.get_fully_qualified_name() == '/robot1/identifier_node'
    # The file applied: its inputs (not the default empty ones) and its signal map.
    assert plant.get_parameter('inputs.g').value.startswith('{type: multisine')
    assert ident._sub.topic_name == '/robot1/signals'
    col = make_collector({'parameters': (JointState, OUT),
                          'true_parameters': (JointState, qos.latched_qos())},
                         namespace='/robot1')
    est = col.messages['parameters']
    assert spin.until(executor, lambda: plant.finished.done(), 60.0)
    assert spin.until(executor, lambda: len(est) == plant.published == 6001, 10.0), (
        len(est), plant.published, ident.gate.received, ident.gate.counts)
    truth = col.messages['true_parameters'][-1]
    true = dict(zip(truth.name, truth.position))
    final = dict(zip(est[-1].name, est[-1].position))
    errors = {k: abs(final[k] - true[k]) / abs(true[k]) for k in true}
    assert set(errors) == {'a_x', 'b_x', 'a_y', 'b_y', 'k'}
    assert max(errors.values()) < 0.01, errors
    # The trust verdict of a run is docs/trust.md's business (test_nodes_integration);
    # here: the status names the namespaced node and the topic it reads.
    status = ident.diagnostic_status()
    assert status.name.startswith('/robot1/identifier_node: tracking')
    assert status_values(status)['signals topic'] == '/robot1/signals'


@pytest.mark.parametrize('cls, extra', [
    (PlantNode, {}), (IdentifierNode, {}),
    (BagPlayer, {'bag': str(ROOT / 'bags' / 'tracking_rich')}),
    (Recorder, {})])
def test_node_name_and_namespace_keywords(cls, extra, context, tmp_path):
    if cls is Recorder:
        extra = {'output': str(tmp_path / 'rec')}
    node = cls('renamed', namespace='/robot2', context=context,
               parameter_overrides=params(**extra))
    try:
        assert node.get_fully_qualified_name() == '/robot2/renamed'
    finally:
        node.destroy_node()


def test_frame_id_goes_to_the_outputs(nodes, make_collector, feeder, executor, spin,
                                      rich):  # noqa: F811
    stamps, values = rich
    node = nodes(IdentifierNode)
    col = make_collector({'estimates': (JointState, OUT), 'parameters': (JointState, OUT)})
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    for frame, rows in (('gimbal', range(0, 50)), ('', range(50, 60)),
                        ('pan_tilt', range(60, 100))):
        for k in rows:
            msg = feeder.message(stamps[k], NAMES, values[k])
            msg.header.frame_id = frame
            stream.send_msg(msg)
    assert spin.until(executor, lambda: len(col.messages['parameters']) == 100, 5.0)
    for topic in ('estimates', 'parameters'):
        frames = [m.header.frame_id for m in col.messages[topic]]
        assert frames == ['gimbal'] * 50 + [''] * 10 + ['pan_tilt'] * 40


def test_meta_topic_moves_with_the_namespace(nodes, make_collector, executor, spin):
    col = make_collector({'/robot1/tcs/meta': (String, qos.latched_qos()),
                          '/tcs/meta': (String, qos.latched_qos())})
    player = nodes(BagPlayer, namespace='/robot1', bag=str(ROOT / 'bags' / 'tracking_rich'),
                   rate=50.0, wait_for_subscribers=0)
    assert spin.until(executor, lambda: col.messages['/robot1/tcs/meta'], 10.0)
    meta = json.loads(col.messages['/robot1/tcs/meta'][0].data)
    assert list(meta) == ['/robot1/signals']
    assert meta['/robot1/signals'] == read_bag(ROOT / 'bags' / 'tracking_rich').meta
    assert col.messages['/tcs/meta'] == []
    assert player.get_namespace() == '/robot1'


def test_recorder_under_a_namespace_keeps_the_bag_layout(tmp_path, nodes, executor, spin):
    source = tmp_path / 'src'
    write_bag(source, read_bag(ROOT / 'bags' / 'tracking_rich', stop=10.0 + 1e-6))
    n = len(read_bag(source))
    out = tmp_path / 'rec'
    rec = nodes(Recorder, namespace='/robot1', output=str(out), max_samples=n)
    player = nodes(BagPlayer, namespace='/robot1', bag=str(source), rate=20.0,
                   wait_for_subscribers=1)
    assert spin.until(executor, lambda: player.finished.done() and rec.finished.done(), 60.0)
    assert rec.finished.result()
    recorded = read_bag(out, '/robot1/signals')
    assert recorded.meta == read_bag(source).meta and len(recorded) == n == 1001


def test_every_shipped_parameter_file_applies_under_any_namespace():
    files = sorted(CONFIG.glob('*.yaml'))
    assert {'tracking.yaml', 'corrector.yaml'} <= {f.name for f in files}
    for path in files:
        sections = [k for k, v in yaml.safe_load(path.read_text()).items()
                    if isinstance(v, dict) and 'ros__parameters' in v]
        assert sections, path
        assert all(k.startswith('/**/') for k in sections), (path.name, sections)
