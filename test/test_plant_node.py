# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""plant_node: samples, stamps, /clock, true parameters, reset, parameters, main()."""

import functools
import threading
import time

from conftest import params
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.signals import make_signal
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.params import ConfigError
from tcs_identifier.nodes.plant_node import PlantNode
from tcs_identifier.nodes.sampler import Pacer, PlantSampler, StampSchedule

G = ('{type: multisine, components: [{amplitude: 1.0, omega: 0.2}, {amplitude: 1.0, omega: 0.9},'
     ' {amplitude: 1.0, omega: 5.0}]}')
G1 = '{type: multisine, components: [{amplitude: 1.0, omega: 7.0}, {amplitude: 1.0, omega: 7.7}]}'
RICH = {'g': {'type': 'multisine', 'components': [{'amplitude': 1.0, 'omega': 0.2},
                                                  {'amplitude': 1.0, 'omega': 0.9},
                                                  {'amplitude': 1.0, 'omega': 5.0}]},
        'g1': {'type': 'multisine', 'components': [{'amplitude': 1.0, 'omega': 7.0},
                                                   {'amplitude': 1.0, 'omega': 7.7}]}}


@pytest.fixture
def make_plant_node(nodes):
    """Return a factory of PlantNodes in the test's executor."""
    return functools.partial(nodes, PlantNode)


def stamps_ns(msgs):
    return [m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for m in msgs]


def test_samples_equal_simulate_and_stamps_from_the_counter(make_plant_node, make_collector,
                                                            executor, spin):
    node = make_plant_node(time_scale=50.0, duration=4.0, start_time=12.5, noise_std=0.05,
                           seed=7, inputs__g=G, inputs__g1=G1, wait_for_subscribers=1)
    col = make_collector({'signals': (JointState, qos.sample_qos())})
    msgs = col.messages['signals']
    assert spin.until(executor, lambda: node.finished.done() and len(msgs) >= 401, 20.0)
    spin.for_(executor, 0.2)
    assert len(msgs) == 401 == node.published
    assert all(list(m.name) == ['g', 'g1', 'x', 'x1', 'y', 'y1'] for m in msgs)
    assert stamps_ns(msgs) == [12_500_000_000 + k * 10_000_000 for k in range(401)]
    _, ref = simulate(make_plant('tracking', None, RICH), 4.0, 100.0, noise_std=0.05, seed=7)
    np.testing.assert_array_equal(np.array([m.position for m in msgs]), ref)


def test_relative_noise_equals_simulate(make_plant_node, make_collector, executor, spin):
    node = make_plant_node(time_scale=50.0, duration=4.0, noise_std=0.01, noise_relative=0.05,
                           seed=7, inputs__g=G, inputs__g1=G1, wait_for_subscribers=1)
    col = make_collector({'signals': (JointState, qos.sample_qos())})
    msgs = col.messages['signals']
    assert spin.until(executor, lambda: node.finished.done() and len(msgs) >= 401, 20.0)
    _, ref = simulate(make_plant('tracking', None, RICH), 4.0, 100.0, noise_std=0.01, seed=7,
                      noise_relative=0.05)
    np.testing.assert_array_equal(np.array([m.position for m in msgs]), ref)


def test_clock_and_true_parameters(make_plant_node, make_collector, executor, spin):
    node = make_plant_node(time_scale=20.0, duration=1.0, publish_clock=True, a_x=1.5,
                           wait_for_subscribers=1)
    col = make_collector({'signals': (JointState, qos.sample_qos()),
                          '/clock': (Clock, qos.output_qos(1000)),
                          'true_parameters': (JointState, qos.latched_qos())})
    assert spin.until(executor, lambda: node.finished.done()
                      and len(col.messages['signals']) == 101, 20.0)
    spin.for_(executor, 0.2)
    clocks = [c.clock.sec * 1_000_000_000 + c.clock.nanosec for c in col.messages['/clock']]
    assert clocks and clocks == sorted(clocks) and clocks[-1] == 1_000_000_000
    assert set(clocks) <= set(stamps_ns(col.messages['signals']))
    truth = col.messages['true_parameters'][-1]
    assert dict(zip(truth.name, truth.position)) == {'a_x': 1.5, 'b_x': 2.0, 'a_y': 5.95,
                                                     'b_y': 1.0, 'k': 5.0}


def test_reset_restarts_from_rest_with_stamps_going_on(make_plant_node, make_collector,
                                                       context, executor, spin):
    node = make_plant_node(time_scale=5.0, duration=3.0, noise_std=0.01, seed=3,
                           wait_for_subscribers=1)
    col = make_collector({'signals': (JointState, qos.sample_qos())})
    msgs = col.messages['signals']
    client = col.node.create_client(Trigger, 'plant_node/reset')
    assert client.wait_for_service(timeout_sec=5.0)
    assert spin.until(executor, lambda: len(msgs) >= 100, 10.0)
    future = client.call_async(Trigger.Request())
    assert spin.until(executor, future.done, 5.0)
    assert future.result().success and 'rest' in future.result().message
    k_reset = int(future.result().message.split('at sample ')[1].split()[0])
    assert spin.until(executor, node.finished.done, 20.0)
    spin.for_(executor, 0.2)
    assert len(msgs) == 301
    assert stamps_ns(msgs) == [k * 10_000_000 for k in range(301)]
    _, ref = simulate(make_plant('tracking'), 3.0, 100.0, noise_std=0.01, seed=3)
    got = np.array([m.position for m in msgs])
    np.testing.assert_array_equal(got[:k_reset], ref[:k_reset])
    np.testing.assert_array_equal(got[k_reset:], ref[:301 - k_reset])


def test_parameter_changes_are_validated(make_plant_node, make_collector, executor, spin):
    node = make_plant_node(time_scale=1.0)
    col = make_collector({'true_parameters': (JointState, qos.latched_qos())})

    def rejected(name, value, *words):
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful, (name, value)
        for w in words:
            assert w in result.reason, (w, result.reason)

    rejected('rate', 200.0)
    rejected('system', 'corrector')
    rejected('time_scale', 0.0)
    rejected('time_scale', 5)
    rejected('duration', -1.0)
    rejected('noise_std', -0.1)
    rejected('inputs.g', '{type: sine}', 'inputs.g', 'omega')
    rejected('inputs.g', '{type: sine, omega: 1', 'inputs.g', 'YAML')
    rejected('inputs.g1', '{type: chirp, omega0: 1.0, omega1: 2.0}', 'inputs.g1', 'duration')
    rejected('a_x', float('nan'), 'a_x')
    assert node.plant.parameters['a_x'] == 1.2
    ok = node.set_parameters([Parameter('a_x', value=1.5),
                              Parameter('inputs.g', value='{type: square, omega: 2.0}')])
    assert all(r.successful for r in ok)
    assert node.plant.parameters['a_x'] == 1.5
    assert node.plant.inputs['g'].spec == make_signal({'type': 'square', 'omega': 2.0}).spec
    assert node.set_parameters([Parameter('time_scale', value=3.0)])[0].successful
    assert spin.until(executor, lambda: any(
        dict(zip(m.name, m.position)).get('a_x') == 1.5
        for m in col.messages['true_parameters']), 5.0)


@pytest.mark.parametrize('overrides, words', [
    ({'system': 'foo'}, ("'system'", 'tracking, corrector, layered')),
    ({'rate': 5000.0}, ("'rate'", '[0.1, 1000]')),
    ({'rate': 50}, ("'rate'", 'double', '50.0')),
    ({'inputs__g': '{type: sine}'}, ("'inputs.g'", 'omega')),
    ({'a_x': float('inf')}, ("'a_x'", 'finite')),
])
def test_bad_configuration_names_the_parameter(context, overrides, words):
    with pytest.raises(ConfigError) as info:
        PlantNode(context=context, parameter_overrides=params(**overrides))
    text = str(info.value)
    assert '\n' not in text
    for w in words:
        assert w in text


@pytest.mark.parametrize('system, names', [('corrector', ['g', 'x1', 'x2', 'x6']),
                                           ('layered', ['g1', 'g2', 'y1_1', 'y2_1', 'y1_2',
                                                        'y2_2'])])
def test_other_systems(make_plant_node, make_collector, executor, spin, system, names):
    node = make_plant_node(system=system, time_scale=10.0, duration=0.5,
                           wait_for_subscribers=1)
    col = make_collector({'signals': (JointState, qos.sample_qos())})
    # The pacing thread publishes the last sample, then the executor marks the run done.
    assert spin.until(executor, lambda: len(col.messages['signals']) == 51
                      and node.finished.done(), 10.0)
    assert list(col.messages['signals'][-1].name) == names


def test_wall_clock_start_time(make_plant_node, make_collector, executor, spin):
    make_plant_node(start_time=-1.0, duration=0.2, wait_for_subscribers=1)
    col = make_collector({'signals': (JointState, qos.sample_qos())})
    assert spin.until(executor, lambda: len(col.messages['signals']) == 21, 10.0)
    first = stamps_ns(col.messages['signals'])[0] * 1e-9
    assert abs(first - time.time()) < 5.0


def test_pacer_catches_up_whatever_the_jitter():
    rng = np.random.default_rng(1)
    rate, scale = 1000.0, 1.0
    pacer = Pacer(rate, scale, wall0=100.0)
    plant = make_plant('tracking', None, RICH)
    sampler = PlantSampler(plant, rate, 0.02, 5, PlantSampler.last_index(2.0, rate))
    wall, got = 100.0, []
    while not sampler.done:
        wall += rng.exponential(0.002)     # irregular callbacks, often several ms apart
        k0, values = sampler.take(pacer.due(wall))
        got.append(values)
        if wall > 101.0 and pacer.time_scale == scale:
            pacer.rescale(3.0, wall)      # a time_scale change in the middle
    values = np.vstack(got)
    _, ref = simulate(make_plant('tracking', None, RICH), 2.0, rate, noise_std=0.02, seed=5)
    np.testing.assert_array_equal(values, ref)
    sched = StampSchedule(rate, 5_000_000_000)
    expected = [5_000_000_000, 5_001_000_000, 7_001_000_000]
    assert [sched.stamp_ns(k) for k in (0, 1, 2001)] == expected
    assert StampSchedule(3.0, 0).stamp_ns(1) == 333_333_333


def test_prepared_sample_changes_nothing_but_the_timing():
    rate = 100.0
    ref_t, ref = simulate(make_plant('tracking', None, RICH), 3.0, rate, noise_std=0.02, seed=5)
    sampler = PlantSampler(make_plant('tracking', None, RICH), rate, 0.02, 5,
                           PlantSampler.last_index(3.0, rate))
    got, k = [], 0
    while not sampler.done:
        sampler.prepare()                   # as the pacing thread does while it waits
        sampler.prepare()                   # a second call prepares nothing more
        k0, values = sampler.take(k + (k % 3))
        assert k0 == k
        got.append(values)
        k += values.shape[0]
    np.testing.assert_array_equal(np.vstack(got), ref)
    # A prepared sample never outlives a restart, a new noise stream or a shorter run.
    a = PlantSampler(make_plant('tracking', None, RICH), rate, 0.0, None)
    b = PlantSampler(make_plant('tracking', None, RICH), rate, 0.0, None)
    a.take(50)
    b.take(50)
    a.prepare()
    a.restart()
    b.restart()
    np.testing.assert_array_equal(a.take(60)[1], b.take(60)[1])
    a.prepare()
    a.set_noise(0.5, 9)
    b.set_noise(0.5, 9)
    np.testing.assert_array_equal(a.take(61)[1], b.take(61)[1])
    a.prepare()
    a.last_k = 61
    assert a.done and a.take(70)[1].shape == (0, 6)


def test_pacing_thread_publishes_on_time_and_stops(make_plant_node, make_collector, executor,
                                                   spin):
    node = make_plant_node(start_time=-1.0, rate=100.0, duration=0.6, wait_for_subscribers=1)
    arrivals = []
    col = make_collector({'signals': (JointState, qos.sample_qos())})
    col.node.create_subscription(JointState, 'signals', lambda m: arrivals.append(
        (time.time_ns(), stamps_ns([m])[0])), qos.sample_qos())
    assert spin.until(executor, lambda: node.finished.done() and len(arrivals) == 61, 10.0)
    received = np.array([a for a, _ in arrivals])
    late_ms = (received - np.array([s for _, s in arrivals])) * 1e-6
    # Paced in real time, not in bursts: 0.6 s of stamps arrive over about 0.6 s.
    assert (received[-1] - received[0]) * 1e-9 > 0.5
    assert np.median(late_ms) < 20.0, late_ms
    executor.remove_node(node)
    node.destroy_node()
    node.destroy_node = lambda: None        # the fixture destroys it again
    assert not [t for t in threading.enumerate() if t.name == 'plant_node pacing']


def test_main_runs_to_duration_and_exits_cleanly(node_runner):
    rc, out = node_runner('tcs_identifier.nodes.plant_node',
                          ['-p', 'duration:=1.0', '-p', 'time_scale:=10.0'])
    assert rc == 0, out
    assert 'done: published 101 samples' in out and 'Traceback' not in out


def test_main_bad_configuration_is_one_line(node_runner):
    rc, out = node_runner('tcs_identifier.nodes.plant_node', ['-p', 'rate:=5000.0'])
    assert rc == 2
    lines = [ln for ln in out.splitlines() if ln.strip()]
    assert len(lines) == 1 and 'ERROR' in lines[0] and "'rate'" in lines[0], out


def test_main_ctrl_c_is_clean(node_runner):
    rc, out = node_runner('tcs_identifier.nodes.plant_node', [], wait_for='simulating',
                          interrupt_after=15.0)
    assert rc == 0, out
    assert 'Traceback' not in out and 'simulating tracking' in out
