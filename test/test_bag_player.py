# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
bag_player: live replay into identifier_node equals offline replay; loop, rate, /clock.

The player and identifier_node run in one process and one executor (conftest fixtures:
loopback DDS, a private domain); offline replay is ``Identifier.run`` on the same bag.
"""

import json
import time

from conftest import params, ROOT
import numpy as np
import pytest
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tcs_identifier.cli.identify import main as identify_main
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.data import read_bag, SampleStream, write_bag
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.bag_player import BagPlayer, Pass
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.params import ConfigError
import yaml

SHIPPED = ROOT / 'bags' / 'tracking_rich'


@pytest.fixture(scope='module')
def short_bags(tmp_path_factory):
    """Return bags of the first 20 s and the first 5 s of the shipped tracking_rich bag."""
    folder = tmp_path_factory.mktemp('bags')
    out = {}
    for name, stop in (('20s', 20.0), ('5s', 5.0)):
        stream = read_bag(SHIPPED, stop=stop + 1e-6)
        write_bag(folder / name, stream)
        out[name] = folder / name
    return out


def offline(bag):
    """Return the stream of a bag and its offline History (warm-up 0, as in the node below)."""
    stream = read_bag(bag)
    ident = Identifier('tracking')
    ident.set_gains(law_options={'warmup': 0.0})
    return stream, ident.run(stream.t, stream.columns(ident.signal_names))


def stamps_ns(msgs):
    return np.array([m.header.stamp.sec * 1_000_000_000 + m.header.stamp.nanosec for m in msgs])


def positions(msgs):
    return np.array([m.position for m in msgs])


def test_live_replay_equals_offline(short_bags, nodes, make_collector, executor, spin):
    ident = nodes(IdentifierNode, law__warmup=0.0)
    col = make_collector({'estimates': (JointState, 100000)})
    player = nodes(BagPlayer, bag=str(short_bags['20s']), rate=0.0, wait_for_subscribers=1)
    stream, hist = offline(short_bags['20s'])
    n = len(stream)
    assert spin.until(executor, lambda: player.finished.done(), 60.0)
    assert spin.until(executor, lambda: len(col.messages['estimates']) >= n, 5.0)
    live = col.messages['estimates']
    assert len(live) == n == ident.gate.processed and ident.gate.rejected == 0
    assert np.array_equal(stamps_ns(live), np.round(stream.t * 1e9).astype(np.int64))
    assert tuple(live[0].name) == ident.ident.parameter_names
    assert np.abs(positions(live) - hist.theta).max() <= 1e-9
    assert np.abs(hist.theta[-1]).min() > 0.1       # the estimates did move


@pytest.fixture(scope='module')
def wall_clock_bag(tmp_path_factory):
    """Return a 1 kHz tracking bag stamped from 1.79e9 s (wall clock) and a model file."""
    folder = tmp_path_factory.mktemp('wall')
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, values = simulate(plant, 8.0, 1000.0)
    stamps = 1_790_000_000_123_456_789 + np.arange(len(t), dtype=np.int64) * 1_000_000
    write_bag(folder / 'wall', SampleStream(stamps / 1e9, plant.signal_names, values,
                                            {'system': 'tracking'}, stamps_ns=stamps))
    model = yaml.safe_load((ROOT / 'config' / 'models' / 'tracking.yaml').read_text())
    model['law']['warmup'] = 0.0            # estimates move from the first sample
    (folder / 'model.yaml').write_text(yaml.safe_dump(model))
    return folder / 'wall', folder / 'model.yaml'


def test_wall_clock_bag_live_equals_tcs_identify(wall_clock_bag, nodes, make_collector,
                                                 executor, spin, tmp_path, capsys):
    # The real readers on both sides: bag_player reads and publishes the recorded messages,
    # identifier_node feeds them to its Session; tcs-identify reads the same bag and writes
    # its estimates to a result bag.  Stamps near 1.79e9 s lose no nanoseconds on either.
    bag, model = wall_clock_bag
    assert identify_main([str(bag), '--model', str(model), '--quiet', '--out-bag',
                          str(tmp_path / 'out')]) == 0
    capsys.readouterr()
    offline = read_bag(tmp_path / 'out', 'estimates')
    ident = nodes(IdentifierNode, model=str(model))
    col = make_collector({'estimates': (JointState, 100000)})
    player = nodes(BagPlayer, bag=str(bag), rate=0.0, wait_for_subscribers=1)
    n = len(offline)
    assert n == 8001
    assert spin.until(executor, lambda: player.finished.done(), 60.0)
    assert spin.until(executor, lambda: len(col.messages['estimates']) >= n, 5.0)
    live = col.messages['estimates']
    assert len(live) == n == ident.gate.processed and ident.gate.rejected == 0
    assert np.array_equal(stamps_ns(live), offline.ns)
    assert np.array_equal(offline.ns, read_bag(bag).ns)           # the recorded stamps
    assert np.abs(positions(live) - offline.values).max() <= 1e-9
    assert np.abs(offline.values[-1]).min() > 0.05                # the estimates did move


def test_loop_jumps_back_and_the_identifier_resets(short_bags, nodes, make_collector, executor,
                                                   spin):
    ident = nodes(IdentifierNode, law__warmup=0.0)
    col = make_collector({'estimates': (JointState, 100000), 'signals': (JointState, 100000)})
    player = nodes(BagPlayer, bag=str(short_bags['5s']), rate=0.0, loop=True,
                   wait_for_subscribers=2)
    stream, hist = offline(short_bags['5s'])
    n = len(stream)
    assert spin.until(executor, lambda: len(col.messages['estimates']) >= 2 * n, 60.0)
    assert player.passes >= 2 and ident.gate.counts['loop'] >= 1
    signals = stamps_ns(col.messages['signals'][:2 * n])
    assert np.array_equal(signals[:n], signals[n:])       # the recorded stamps, twice
    live = positions(col.messages['estimates'][:2 * n])
    assert np.abs(live[:n] - hist.theta).max() <= 1e-9
    assert np.abs(live[n:] - hist.theta).max() <= 1e-9   # reset: the same run again


def test_rate_clock_and_meta(short_bags, nodes, make_collector, executor, spin):
    # Deep queues: under load this executor may lag the player by more than 1000 samples.
    col = make_collector({'signals': (JointState, qos.sample_qos('reliable', 100000)),
                          '/clock': (Clock, 100000), '/tcs/meta': (String, qos.latched_qos())})
    player = nodes(BagPlayer, bag=str(short_bags['20s']), rate=10.0, publish_clock=True,
                   wait_for_subscribers=1)
    start = time.monotonic()
    assert spin.until(executor, lambda: player.finished.done(), 30.0)
    took = time.monotonic() - start
    n = len(player.stamps)
    assert spin.until(executor, lambda: len(col.messages['signals']) >= n, 30.0), (
        len(col.messages['signals']), n)
    assert 1.9 < took < 10.0                              # 20 s of samples at rate 10
    assert np.array_equal(stamps_ns(col.messages['signals']), player.stamps)

    def clock_ns():
        clock = col.messages['/clock']
        return clock[-1].clock.sec * 1_000_000_000 + clock[-1].clock.nanosec if clock else None

    # /clock is a separate topic: its last message may arrive after the last sample.
    spin.until(executor, lambda: clock_ns() == player.stamps[-1], 5.0)
    assert clock_ns() == player.stamps[-1]
    meta = json.loads(col.messages['/tcs/meta'][0].data)
    assert meta['/signals'] == read_bag(SHIPPED).meta == read_bag(short_bags['20s']).meta


def test_pacing_of_a_pass():
    run = Pass([0, 10, 20, 30, 40], 2.0, 0.0, 2)      # rate 2: 10 ns of stamps in 5 ns
    assert run.due(0.0) == 1 and run.due(7.5e-9) == 2 and run.due(10e-9) == 3
    assert run.due(1.0) == 5
    ack = Pass([0, 10, 20, 30, 40], 0.0, 0.0, 2)
    assert ack.due(0.0) == 2
    ack.next = 2
    ack.ack(10)
    assert ack.acked == 2 and ack.due(0.0) == 4
    ack.ack(40)                                          # never beyond what was sent
    assert ack.acked == 2


@pytest.mark.parametrize('overrides, message', [
    ({}, "parameter 'bag' must name a bag"),
    ({'bag': '/no/such/bag'}, 'no such file'),
    ({'bag': str(SHIPPED), 'topic': 'tcs/meta'}, 'expected sensor_msgs/msg/JointState'),
    ({'bag': str(SHIPPED), 'rate': 0.0, 'ack_topic': ''}, "needs 'ack_topic'"),
    ({'bag': str(SHIPPED), 'rate': -1.0}, "parameter 'rate' must be in [0, 10000]"),
])
def test_bad_parameters(context, overrides, message):
    with pytest.raises(ConfigError) as info:
        BagPlayer(context=context, parameter_overrides=params(**overrides))
    assert message in str(info.value)


def test_main_exits_at_the_end_and_flags_a_damaged_bag(tmp_path, node_runner, short_bags):
    rc, out = node_runner('tcs_identifier.nodes.bag_player',
                          ['-p', 'bag:=%s' % short_bags['5s'], '-p', 'rate:=50.0'])
    assert rc == 0, out
    assert 'done: published 501 samples' in out
    data = (short_bags['20s'] / '20s.mcap').read_bytes()
    (tmp_path / 'cut.mcap').write_bytes(data[:len(data) // 2])
    rc, out = node_runner('tcs_identifier.nodes.bag_player',
                          ['-p', 'bag:=%s' % (tmp_path / 'cut.mcap'), '-p', 'rate:=100.0'])
    assert rc == 1, out
    assert 'cut off' in out and 'only the good part was played' in out
