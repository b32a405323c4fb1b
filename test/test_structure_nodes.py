# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Described systems live (docs/systems.md).

plant_node simulates them by name, identifier_node runs their generated models, with the
shipped parameter files.
"""

from pathlib import Path

from conftest import assert_identified
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from tcs_identifier.core.models import load_model
from tcs_identifier.core.structure.description import load_system
from tcs_identifier.core.structure.representation import build
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.params import unknown_overrides
from tcs_identifier.nodes.plant_node import PlantNode
import yaml

OUT = qos.output_qos(40000)
CONFIG = Path(__file__).resolve().parents[1] / 'config'


def _args(system):
    return ['--ros-args', '--params-file', str(CONFIG / ('%s.yaml' % system))]


# The generated models' own (gradient) law converges offline in 300 s
# (test_structure.py::test_shipped_examples_...); here the live path is under test, and on
# two_layer the gradient law needs 180 s simulated (23 s of wall clock) where rls needs 10 s.
@pytest.mark.parametrize('system, duration, law', [('two_layer', 60.0, 'rls'),
                                                   ('three_channel', 60.0, None)])
def test_described_system_identified_live_within_one_percent(nodes, make_collector, executor,
                                                             spin, system, duration, law):
    # 50 Hz at 8 times real time: 400 messages/s, which one process keeps up with even on a
    # loaded machine (at 800/s and a load of 7 on 2 cores the plant's writer dropped samples)
    plant = nodes(PlantNode, _args(system), rate=50.0, time_scale=8.0, duration=duration,
                  wait_for_subscribers=1)
    # a deep queue: on a loaded machine the in-process identifier may lag behind the plant
    # for a while; it must still see every sample (this is not a timing test)
    ident = nodes(IdentifierNode, _args(system), qos__depth=20000,
                  **({'law': law} if law else {}))
    n = int(duration * 50) + 1
    col = make_collector({'parameters': (JointState, OUT),
                          'true_parameters': (JointState, qos.latched_qos())})
    est = col.messages['parameters']
    assert spin.until(executor, lambda: plant.finished.done(), 60.0)
    assert spin.until(executor, lambda: len(est) == plant.published == n, 60.0), (
        len(est), plant.published, ident.gate.processed, ident.gate.counts)
    assert ident.gate.processed == n and ident.gate.rejected == 0
    truth = dict(zip(col.messages['true_parameters'][-1].name,
                     col.messages['true_parameters'][-1].position))
    final = dict(zip(est[-1].name, est[-1].position))
    rep = build(load_system(system))
    assert set(final) == set(rep.physical)            # only the recoverable ones
    assert set(truth) == set(rep.system.parameters)
    assert_identified(ident, final, truth)


@pytest.mark.parametrize('system', ['two_layer', 'three_channel'])
def test_described_config_files_are_complete(context, system):
    data = yaml.safe_load((CONFIG / ('%s.yaml' % system)).read_text())
    plant_cfg = data['/**/plant_node']['ros__parameters']
    ident_cfg = data['/**/identifier_node']['ros__parameters']
    assert plant_cfg['system'] == system and ident_cfg['model'] == system
    described = load_system(system)
    assert {k: plant_cfg[k] for k in described.parameters} == described.parameters
    assert ident_cfg['signal_map'] == {s: s for s in load_model(system).signals}
    plant = PlantNode(context=context, cli_args=_args(system))
    ident = IdentifierNode(context=context, cli_args=_args(system))
    try:
        assert unknown_overrides(plant) == [] and unknown_overrides(ident) == []
        assert plant.plant.signal_names == described.signal_names
    finally:
        plant.destroy_node()
        ident.destroy_node()


def test_unknown_described_system_is_one_line(context, tmp_path):
    from tcs_identifier.nodes.params import ConfigError
    with pytest.raises(ConfigError) as info:
        PlantNode(context=context, parameter_overrides=[Parameter('system', value='nope')])
    text = str(info.value)
    assert "parameter 'system' must be one of tracking, corrector, layered, pan_tilt, " \
        'three_channel, two_layer or a system description file (docs/systems.md), ' \
        "got 'nope'" in text
    assert '\n' not in text
    bad = tmp_path / 'bad.yaml'
    bad.write_text('layers: [{A: [[-1]], B: [1], C: [1]}]\ninputs: {g1: 1.0}\n')
    with pytest.raises(ConfigError) as info:
        PlantNode(context=context, parameter_overrides=[Parameter('system', value=str(bad))])
    assert str(info.value) == ("parameter 'system': %s: system 'bad': inputs.g2 is missing "
                               '(every input needs a default signal spec)' % bad)
