# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
plant_node and identifier_node together.

In one executor with the shipped config files, and as processes: Ctrl-C, logging each
bad-sample case once, a failing node in the live main job (the main job itself:
test_demo_live.py).
"""

import math
from pathlib import Path
import signal
import subprocess
import sys
import tempfile

from conftest import assert_identified
import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from tcs_identifier.core.models import load_model
from tcs_identifier.core.plants import make_plant
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.params import unknown_overrides
from tcs_identifier.nodes.plant_node import PlantNode
import yaml

OUT = qos.output_qos(20000)
CONFIG = Path(__file__).resolve().parents[1] / 'config'


def config_args(system):
    return ['--ros-args', '--params-file', str(CONFIG / ('%s.yaml' % system))]


def overrides(**kwargs):
    return [Parameter(k, value=v) for k, v in kwargs.items()]


@pytest.fixture
def nodes(context, executor):
    """Return a factory (system, plant overrides) -> (plant node, identifier node)."""
    made = []

    def make(system, ident_overrides=None, **plant_overrides):
        plant = PlantNode(context=context, cli_args=config_args(system),
                          parameter_overrides=overrides(**plant_overrides))
        ident = IdentifierNode(context=context, cli_args=config_args(system),
                               parameter_overrides=overrides(**(ident_overrides or {})))
        for node in (plant, ident):
            executor.add_node(node)
            made.append(node)
        return plant, ident

    yield make
    for node in made:
        node.destroy_node()


def test_tracking_converges_within_one_percent(nodes, make_collector, executor, spin):
    # One executor thread serves the identifier and the collector: a queue deeper than the
    # whole run (8001 samples) on both, so a loaded machine delays the run but loses nothing.
    plant, ident = nodes('tracking', {'qos.depth': 20000}, time_scale=10.0, duration=80.0,
                         wait_for_subscribers=1)
    col = make_collector({'parameters': (JointState, OUT),
                          'true_parameters': (JointState, qos.latched_qos())})
    est = col.messages['parameters']
    assert spin.until(executor, lambda: plant.finished.done(), 60.0)
    # Wait on the node's own count first, then on what arrived here.
    assert spin.until(executor, lambda: ident.gate.received == plant.published == 8001,
                      60.0), (plant.published, ident.gate.counts)
    assert spin.until(executor, lambda: len(est) == 8001, 30.0), (len(est), ident.gate.counts)
    assert ident.gate.processed == 8001 and ident.gate.rejected == 0
    assert ident.gate.counts['gap'] == 0
    stamps = [m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for m in est]
    assert stamps == [k * 10_000_000 for k in range(8001)]
    truth = dict(zip(col.messages['true_parameters'][-1].name,
                     col.messages['true_parameters'][-1].position))
    final = dict(zip(est[-1].name, est[-1].position))
    assert set(final) == set(truth) == {'a_x', 'b_x', 'a_y', 'b_y', 'k'}
    assert_identified(ident, final, truth)


def test_corrector_config_runs(nodes, executor, spin):
    plant, ident = nodes('corrector', time_scale=10.0, duration=3.0, wait_for_subscribers=1)
    assert set(ident.ident.signal_names) <= set(plant.plant.signal_names)
    assert spin.until(executor, lambda: plant.finished.done() and ident.gate.received == 301,
                      20.0)
    assert ident.gate.processed == 301 and ident.gate.rejected == 0


@pytest.mark.parametrize('system', ['tracking', 'corrector'])
def test_config_files_are_complete_and_truthful(context, system):
    text = (CONFIG / ('%s.yaml' % system)).read_text()
    data = yaml.safe_load(text)
    plant_cfg = data['/**/plant_node']['ros__parameters']
    ident_cfg = data['/**/identifier_node']['ros__parameters']
    assert plant_cfg['system'] == system and ident_cfg['model'] == system
    defaults = make_plant(system).parameters
    assert {k: plant_cfg[k] for k in defaults} == defaults
    model = load_model(system)
    assert ident_cfg['signal_map'] == {s: s for s in model.signals}
    plant = PlantNode(context=context, cli_args=config_args(system))
    ident = IdentifierNode(context=context, cli_args=config_args(system))
    try:
        assert unknown_overrides(plant) == [] and unknown_overrides(ident) == []
        # The gains left to the model file are the model file's.
        assert list(ident.ident.gamma) == [model.gamma[p] for p in model.params]
        assert list(ident.ident.chi) == [e.chi for e in model.equations]
        assert ident.ident.model.constants == model.constants
    finally:
        plant.destroy_node()
        ident.destroy_node()
    for line in text.splitlines():
        stripped = line.strip()
        if stripped and not stripped.startswith('#') and not stripped.endswith(':') and (
                not line.startswith('      ')):
            assert '#' in stripped, 'no comment on: %s' % line


def test_gains_from_a_params_file(context, tmp_path):
    path = tmp_path / 'gains.yaml'
    path.write_text(
        "identifier_node:\n  ros__parameters:\n    chi: {'36.1': 2.5}\n"
        '    gamma: {ahat_y: 7.0}\n    law: {warmup: 5.0}\n    constants: {mu1: 2.0}\n')
    ident = IdentifierNode(context=context, cli_args=['--ros-args', '--params-file',
                                                      str(path)])
    try:
        assert ident.ident.chi[0] == 2.5 and ident.ident.gamma[2] == 7.0
        assert ident.ident.model.constants['mu1'] == 2.0
        assert ident.get_parameter('law.warmup').value == 5.0
    finally:
        ident.destroy_node()


def _run_identifier_process(env, executor_kind):
    cmd = ['timeout', '-k', '5', '40', sys.executable, '-m',
           'tcs_identifier.nodes.identifier_node', '--ros-args', '-p',
           'executor:=%s' % executor_kind]
    log = tempfile.TemporaryFile()
    return subprocess.Popen(cmd, env=env, stdout=log, stderr=subprocess.STDOUT), log


@pytest.mark.parametrize('executor_kind', ['single', 'events'])
def test_process_logs_each_case_once_and_stops_on_ctrl_c(feeder, executor, spin,
                                                         subprocess_env, executor_kind):
    proc, log = _run_identifier_process(subprocess_env, executor_kind)
    try:
        assert spin.until(executor, lambda: feeder.pub.get_subscription_count() > 0, 20.0)
        names = ('g', 'g1', 'x', 'x1', 'y', 'y1')
        for k in range(200):
            feeder.publish(feeder.message(k * 10_000_000, names, [math.sin(0.01 * k)] * 6))
        for k in range(3):
            feeder.publish(feeder.message((200 + k) * 10_000_000, names, [math.nan] * 6))
            feeder.publish(feeder.message(199 * 10_000_000, names, [0.0] * 6))
        spin.for_(executor, 1.5)
        proc.send_signal(signal.SIGINT)
        rc = proc.wait(20)
    finally:
        if proc.poll() is None:
            proc.kill()
    log.seek(0)
    out = log.read().decode(errors='replace')
    assert rc == 0, out
    assert 'Traceback' not in out
    assert out.count('[non_finite: logged once') == 1, out
    assert out.count('[duplicate: logged once') == 1, out


def test_live_reports_a_failing_node(tmp_path, subprocess_env):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('plant_node:\n  ros__parameters:\n    rate: 0.01\n')
    run = subprocess.run(['timeout', '-k', '5', '60', sys.executable, '-m',
                          'tcs_identifier.cli.live', '--params-file', str(bad), '--duration',
                          '5', '--log-dir', str(tmp_path)],
                         env=subprocess_env, capture_output=True, text=True, timeout=90)
    assert run.returncode == 2, run.stdout + run.stderr
    assert "'rate'" in run.stderr and 'plant_node failed' in run.stderr
    np.testing.assert_equal('Traceback' in run.stderr, False)
