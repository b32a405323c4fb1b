# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Bad input live, through identifier_node as a user runs it (docs/bad_input.md, live rows).

In-process nodes fed by a test publisher (as test_identifier_node.py), and node processes
for what only a process shows (log lines, Ctrl-C under load).  The rule: an estimate more
than 5 % off is never reported trusted; the diagnostics WARN or ERROR with the reason.
"""

import time

from conftest import run_node
import numpy as np
import pytest
from rclpy.parameter import Parameter

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.session import Session
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.messages import level_name, status_values
from tcs_identifier.nodes.processes import NodeProcess, ros_env
from test_identifier_node import model_values, NAMES, RICH, Stream

TRUTH = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}


@pytest.fixture(scope='module')
def long_run():
    """Return (stamps in ns, values) of 200 s of the tracking plant at 100 Hz, noise-free."""
    t, v = simulate(make_plant('tracking', None, RICH), 200.0, 100.0)
    return np.arange(t.size, dtype=np.int64) * 10_000_000, v


def started(nodes, feeder, executor, spin, **overrides):
    """Return (identifier_node, Stream) with the test publisher matched."""
    node = nodes(IdentifierNode, **overrides)
    stream = Stream(feeder, node, executor, spin)
    stream.wait_matched()
    return node, stream


def diagnostics(node):
    status = node.diagnostic_status()
    return level_name(status.level), status.message, status_values(status)


def assert_rule(kv):
    for k, truth in TRUTH.items():
        v = float(kv['estimate ' + k])
        if not (abs(v - truth) <= 0.05 * abs(truth)):
            assert kv['trusted ' + k] == 'false', (k, v)
            assert kv['reason ' + k]


def test_clock_jump_live_is_a_gap_like_offline(nodes, feeder, executor, spin, long_run):
    stamps, values = long_run
    stamps = stamps.copy()
    stamps[stamps >= 150 * 10**9] += 3600 * 10**9
    node, stream = started(nodes, feeder, executor, spin)
    stream.send(stamps, values, chunk=500)
    level, message, kv = diagnostics(node)
    assert kv['gaps'] == '1' and kv['lost samples'] == '0'
    assert_rule(kv)
    assert level == 'WARN' and message.startswith('not trusted: gap at t=3750 s: filters '
                                                  'restarted, not enough data since')
    for k, truth in TRUTH.items():          # estimates kept: no 1e11 .. 1e15
        assert abs(float(kv['estimate ' + k]) - truth) < 0.05 * truth
    # The same stamps offline (the session's batch path): the same gap, the same numbers.
    ref = Session(Identifier('tracking'))
    ref.feed_batch(stamps, model_values(values, ref.identifier))
    assert ref.guard.ledger.counts.get('gap') == 1
    np.testing.assert_allclose(node.ident.estimates, ref.identifier.estimates, rtol=0,
                               atol=1e-9)


def test_short_live_run_is_warming_up(nodes, feeder, executor, spin, long_run):
    stamps, values = long_run
    node, stream = started(nodes, feeder, executor, spin)
    stream.send(stamps[:2001], values[:2001])
    level, message, kv = diagnostics(node)
    assert level == 'WARN' and message.startswith('not trusted: warming up: 20 of 70 s')
    assert all(kv['trusted ' + k] == 'false' for k in TRUTH)


def test_lost_samples_are_counted_and_error(nodes, feeder, executor, spin, long_run):
    """A publisher that outran the node: every third sample of the last 60 s never came."""
    stamps, values = long_run
    keep = np.ones(stamps.shape[0], dtype=bool)
    keep[-6000::3] = False
    node, stream = started(nodes, feeder, executor, spin)
    stream.send(stamps[keep], values[keep], chunk=500)
    level, message, kv = diagnostics(node)
    assert int(kv['lost samples']) == 2000
    assert level == 'ERROR' and 'lost' in message and 'unreliable' in message
    assert not any(kv['trusted ' + k] == 'true' for k in TRUTH)


def test_gains_that_can_only_diverge_live(nodes, feeder, executor, spin, long_run):
    stamps, values = long_run
    node, stream = started(nodes, feeder, executor, spin, gamma__ahat_y=300.0)
    stream.send(stamps[:8000], values[:8000], chunk=500)
    level, message, kv = diagnostics(node)
    assert level == 'ERROR' and 'can only diverge' in message
    assert_rule(kv)
    assert all(np.isfinite(node.ident.estimates))
    assert np.max(np.abs(node.ident.estimates)) < 1e6
    # Set at run time, now that the rate is known: refused with the reason.
    for name, value in (('gamma.ahat_x', 1000.0), ('law.power_window', 0.1)):
        result = node.set_parameters([Parameter(name, value=value)])[0]
        assert not result.successful and 'can only diverge' in result.reason, result.reason


def test_duplicate_joint_state_names_are_refused(nodes, feeder, executor, spin, long_run):
    stamps, values = long_run
    node, stream = started(nodes, feeder, executor, spin)
    stream.send(stamps[:500], values[:500])
    before = node.ident.estimates.copy()
    stream.send_msg(feeder.message(stamps[500], NAMES + ('x',), list(values[500]) + [99.0]))
    level, message, kv = diagnostics(node)
    assert kv['rejected bad_names'] == '1'
    np.testing.assert_array_equal(node.ident.estimates, before)
    stream.send(stamps[500:600], values[500:600])
    assert node.gate.processed == 600


def test_unknown_parameters_are_warned():
    rc, out = run_node('tcs_identifier.nodes.identifier_node',
                       ['-p', 'publsh_every:=2', '-p', 'qos.profil:=reliable',
                        '-p', 'gama.ahat_x:=1.0'], wait_for='identifying model')
    assert rc == 0, out
    for name in ('publsh_every', 'qos.profil', 'gama.ahat_x'):
        assert "ignoring unknown parameter '%s'" % name in out, out


@pytest.mark.parametrize('run', range(2))
def test_ctrl_c_under_full_speed_load_is_clean(tmp_path, run):
    """plant_node at 10,000 samples/s into identifier_node; SIGINT while it is busy."""
    env = ros_env()
    ident = NodeProcess('identifier_node', [], env, tmp_path / 'ident.log', 60.0)
    plant = NodeProcess('plant_node', ['-p', 'rate:=1000.0', '-p', 'time_scale:=10.0',
                                       '-p', 'wait_for_subscribers:=1'], env,
                        tmp_path / 'plant.log', 60.0)
    try:
        deadline = time.monotonic() + 30.0
        while 'identifying model' not in ident.output() and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(2.0 + 0.3 * run)
        ident.interrupt()
        rc = ident.wait(20.0)
    finally:
        plant.stop()
        ident.stop()
    out = ident.output()
    assert rc == 0, out
    assert 'Traceback' not in out and 'FATAL' not in out and 'Exception' not in out, out


def test_misspelt_node_section_is_warned(tmp_path, config_dir):
    text = (config_dir / 'tracking.yaml').read_text()
    text = text.replace('identifier_node:', 'identifer_node:')
    path = tmp_path / 'typo.yaml'
    path.write_text(text)
    rc, out = run_node('tcs_identifier.nodes.identifier_node', ['--params-file', str(path)],
                       wait_for='identifying model')
    assert rc == 0, out
    assert ('parameter file %s has no section for node /identifier_node (sections: '
            '/**/plant_node, /**/identifer_node): its parameters do not apply to this node; '
            'key a section /**/identifier_node:' % path) in out, out


def test_alias_bomb_model_stops_the_node_with_one_line(tmp_path):
    rows = ['- &a0 [x, x, x, x, x, x, x, x, x, x]'] + [
        '- &a%d [%s]' % (i, ', '.join(['*a%d' % (i - 1)] * 10)) for i in range(1, 9)]
    model = tmp_path / 'bomb.yaml'
    model.write_text('name: bomb\ndescription:\n' + ''.join('  %s\n' % r for r in rows))
    start = time.monotonic()
    rc, out = run_node('tcs_identifier.nodes.identifier_node', ['-p', 'model:=%s' % model])
    assert time.monotonic() - start < 20.0
    assert rc == 2 and 'Traceback' not in out, out
    assert 'aliases are expanded' in out


@pytest.mark.parametrize('values,status', [
    ({'lost samples': '0', 'diverged': 'no', 'reason k': 'warming up: 3 of 70 s'}, 0),
    ({'lost samples': '0', 'diverged': 'no', 'trusted k': 'true'}, 0),
    ({'lost samples': '3', 'diverged': 'no', 'trusted k': 'true'}, 3),   # any loss: 3
    ({'lost samples': '900', 'diverged': 'no', 'reason k': 'lost 900 of 5000 samples'}, 3),
    ({'lost samples': '0', 'gaps': '1', 'diverged': 'no',
      'reason a_x': 'gap at t=30 s: filters restarted, not enough data since (3 of 70 s)'}, 3),
    ({'lost samples': '0', 'diverged': 'at t=5 s: runaway'}, 3),
    ({}, 3),
])
def test_demo_exit_status_when_unreliable(values, status, capsys):
    from tcs_identifier.cli.live import unreliable
    assert unreliable(values) == status
    err = capsys.readouterr().err
    assert ('not reliable' in err) == (status == 3)


def test_values_beyond_the_range_are_dropped_live(nodes, feeder, executor, spin, long_run):
    stamps, values = long_run
    node, stream = started(nodes, feeder, executor, spin)
    stream.send(stamps[:300], values[:300])
    before = node.ident.estimates.copy()
    row = values[300].copy()
    row[2] = 1e308
    stream.send_msg(feeder.message(stamps[300], NAMES, row))
    np.testing.assert_array_equal(node.ident.estimates, before)
    level, message, kv = diagnostics(node)
    assert kv['rejected non_finite'] == '1'
    stream.send(stamps[301:400], values[301:400])
    assert all(np.isfinite(node.ident.estimates))
