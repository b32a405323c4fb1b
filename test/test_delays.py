# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Sensor latency found and removed; stamp jitter is not loss (docs/trust.md, "Latency", "Loss").

The data are simulated here, independently of the package: the tracking plant (31)-(34)
integrated from its equations with ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10),
with parameters no shipped config uses, sampled at 100 Hz; a late signal is the same
column moved by whole samples (its value stamped t is the plant's at t - d).
"""

import json

from conftest import params
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from tcs_identifier.cli.identify import main as identify_main
from tcs_identifier.core.delays import estimate, Latency, shift
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.models import load_model
from tcs_identifier.core.session import Session
from tcs_identifier.data import SampleStream, write_bag
from tcs_identifier.nodes.bag_player import BagPlayer
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.messages import status_values

TRUE = {'a_x': 1.5, 'b_x': 2.2, 'a_y': 3.8, 'b_y': 0.9, 'k': 1.8}
G = ((1.0, 0.3, 0.0), (0.8, 1.1, 0.5), (0.6, 4.3, 1.0))
G1 = ((1.0, 6.1, 0.2), (0.7, 7.3, 0.9))
NAMES = ('g', 'g1', 'x', 'x1', 'y', 'y1')
RATE = 100.0
H = 1.0 / RATE


def _sines(c, t):
    return sum(a * np.sin(w * t + f) for a, w, f in c)


def _dsines(c, t):
    return sum(a * w * np.cos(w * t + f) for a, w, f in c)


def tracking(duration):
    """Return t and the columns of NAMES: (31)-(34) with states x, y, y', x1, y1, y1'."""
    p = TRUE

    def rhs(t, s):
        x, y, yd, x1, y1, y1d = s
        g, g1 = _sines(G, t), _sines(G1, t)
        return [-p['a_x'] * x + p['b_x'] * (g - y), yd,
                -p['a_y'] * yd + p['b_y'] * (x - (g1 - y1) - p['k'] * (_dsines(G1, t) - y1d)),
                -p['a_x'] * x1 + p['b_x'] * (g1 - y1), y1d,
                -p['a_y'] * y1d + p['b_y'] * (x1 + (g - y) + p['k'] * (_dsines(G, t) - yd))]
    t = np.arange(int(round(duration * RATE)) + 1) / RATE
    sol = solve_ivp(rhs, (0.0, t[-1]), np.zeros(6), method='DOP853', rtol=1e-10, atol=1e-12,
                    t_eval=t)
    x, y, _, x1, y1, _ = sol.y
    return t, np.column_stack([_sines(G, t), _sines(G1, t), x, x1, y, y1])


@pytest.fixture(scope='module')
def plant():
    return tracking(300.0)


def late(values, signal, samples):
    """Return the values with one signal some samples late; its first value repeated."""
    v = values.copy()
    j = NAMES.index(signal)
    if samples:
        v[samples:, j] = values[:-samples, j]
        v[:samples, j] = values[0, j]
    return v


def write(path, t, values):
    with open(path, 'w') as f:
        f.write('# system: "tracking"\n# parameters: %s\n' % json.dumps(TRUE))
        f.write('t,' + ','.join(NAMES) + '\n')
        for row_t, row in zip(t.tolist(), values.tolist()):
            f.write('%r,%s\n' % (row_t, ','.join(repr(v) for v in row)))
    return path


def identify(capsys, path, *extra):
    assert identify_main([str(path), '--law', 'rls', '--json', '-q', *extra]) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize('signal, samples', [('y', 1), ('x', 2), ('g', 2), ('y', 3),
                                             ('g', 1)])
def test_a_late_signal_is_found_and_compensated(plant, tmp_path, capsys, signal, samples):
    t, values = plant
    path = write(tmp_path / 'late.csv', t, late(values, signal, samples))
    res = identify(capsys, path)
    delays = res['signal_delays']
    assert set(delays) == {'g', 'g1', 'x', 'y', 'y1'}   # the model's signals (not x1)
    for s, d in delays.items():
        if d is None:
            continue
        want = samples * H if s == signal else 0.0
        assert abs(d['estimate'] - want) < 0.5 * H, (s, d)
        assert d['late'] is False
    assert delays[signal]['applied'] == pytest.approx(delays[signal]['estimate'])
    for name, err in res['relative_errors'].items():
        assert abs(err) < 0.01, (name, err)
        assert res['trusted'][name], (name, res['reasons'].get(name))


@pytest.mark.parametrize('signal, samples', [('y', 1), ('x', 2), ('g', 2)])
def test_uncompensated_latency_is_not_trusted(plant, tmp_path, capsys, signal, samples):
    t, values = plant
    path = write(tmp_path / 'late.csv', t, late(values, signal, samples))
    res = identify(capsys, path, '--delay', '0')
    assert res['signal_delays'][signal]['late'] is True
    assert res['signal_delays'][signal]['applied'] == 0.0
    off = [n for n, e in res['relative_errors'].items() if abs(e) > 0.02]
    assert off                                          # the latency does bias them
    for name, err in res['relative_errors'].items():
        if abs(err) > 0.02:
            assert not res['trusted'][name], (name, err)
            assert 'is late' in res['reasons'][name]
    text = (capsys.readouterr(), identify_main([str(path), '--law', 'rls', '-q', '--delay',
                                                '%s=0' % signal]))
    assert text[1] == 0
    out = capsys.readouterr().out
    assert 'signal delays: ' in out and '(LATE, not compensated)' in out


def test_a_given_delay_is_applied(plant, tmp_path, capsys):
    t, values = plant
    path = write(tmp_path / 'late.csv', t, late(values, 'y', 2))
    res = identify(capsys, path, '--delay', 'y=0.02', '--delay', 'g=0')
    assert res['signal_delays']['y']['applied'] == 0.02
    assert res['signal_delays']['y']['setting'] == 0.02
    assert all(abs(e) < 0.01 for e in res['relative_errors'].values())
    assert all(res['trusted'][n] for n in res['relative_errors'])


def test_bad_delay_option_is_one_line(plant, tmp_path, capsys):
    t, values = plant
    path = write(tmp_path / 'ok.csv', t[:500], values[:500])
    assert identify_main([str(path), '--delay', 'q=0.1']) == 2
    err = capsys.readouterr().err
    assert "has no signal 'q'" in err and 'Traceback' not in err
    assert identify_main([str(path), '--delay', 'y=soon']) == 2
    assert "delay of y must be 'auto' or a number" in capsys.readouterr().err


@pytest.mark.parametrize('noise', [0.0, 0.05])
def test_no_delay_is_found_in_clean_data(plant, noise):
    t, values = plant
    rng = np.random.default_rng(3)
    v = values + noise * np.sqrt(np.mean(values ** 2, axis=0)) * rng.standard_normal(
        values.shape)
    model = load_model('tracking')
    found = estimate(model, t, v[:, [NAMES.index(s) for s in model.signals]])
    assert not found.significant.any(), found.by_name()


def test_live_latency_stage_equals_the_offline_shift(plant):
    t, values = plant
    model = load_model('tracking')
    cols = [NAMES.index(s) for s in model.signals]
    v = late(values, 'y', 2)[:, cols]
    stage = Latency(model, dict.fromkeys(model.signals, 'auto'), 50.0)
    out = []
    for k in range(8000):
        out += stage.push(float(t[k]), v[k].tolist(), False)
    assert stage.compensation is not None and stage.active
    d = stage.compensation.applied
    assert d[model.signals.index('y')] == pytest.approx(0.02, abs=0.5 * H)
    first = next(i for i, row in enumerate(out) if row[2] == 'delay')
    assert out[first - 1][0] == pytest.approx(50.0, abs=H)
    tt = np.array([row[0] for row in out[first:]])
    got = np.array([row[1] for row in out[first:]])
    k0 = int(round(tt[0] / H))
    _, want = shift(t[k0:8000], v[k0:8000], d)
    assert got.shape == want.shape
    assert np.abs(got - want).max() < 1e-12


@pytest.mark.parametrize('drop', [0.0, 0.01])
def test_jitter_is_not_loss(drop):
    """+-30 % of the period on every stamp (order kept): no loss; 1 % dropped: 1 % counted."""
    rng = np.random.default_rng(1)
    n = 30000
    t = np.arange(n) * H + rng.uniform(-0.3, 0.3, n) * H
    t[0] = 0.0
    keep = np.ones(n, dtype=bool)
    keep[rng.choice(np.arange(10, n), int(drop * n), replace=False)] = False
    ns = np.round(t[keep] * 1e9).astype(np.int64) + 1_000_000_000
    ident = Identifier('tracking')
    values = np.column_stack([np.sin(0.7 * t[keep] + j) for j in range(len(ident.signal_names))])
    batch = Session(ident)
    batch.feed_batch(ns, values)
    live = Session(Identifier('tracking'))
    for k in range(ns.shape[0]):
        live.feed(int(ns[k]), values[k])
    assert batch.guard.ledger.lost == live.guard.ledger.lost == int(drop * n)


def test_live_node_reports_and_compensates_the_delay(plant, tmp_path, nodes, executor, spin):
    """
    identifier_node with law rls, fed a bag with y one sample late by bag_player.

    The delay is judged at the end of the first 50 s window, and its compensation restarts
    the segment; a verdict then needs two whole windows (docs/trust.md): 160 s of data.
    """
    t, values = plant
    k = int(160 * RATE) + 1
    v = late(values, 'y', 1)[:k]
    ns = np.round(t[:k] * 1e9).astype(np.int64)
    write_bag(tmp_path / 'late', SampleStream(t[:k], NAMES, v, {'system': 'tracking'},
                                              stamps_ns=ns))
    node = nodes(IdentifierNode, law='rls')
    player = nodes(BagPlayer, bag=str(tmp_path / 'late'), rate=0.0, wait_for_subscribers=1)
    assert spin.until(executor, lambda: player.finished.done(), 120.0)
    assert spin.until(executor, lambda: node.gate.processed >= k, 10.0)
    kv = status_values(node.diagnostic_status())
    assert 'y 1' in kv['signal delays'] and '(compensated' in kv['signal delays'], kv
    d = node.session.guard.compensation.found.by_name()
    assert abs(d['y'] - H) < 0.5 * H and abs(d['x']) < 0.5 * H
    phys = node.ident.physical_dict()
    for name, true in TRUE.items():
        err = abs(phys[name] / true - 1.0)
        if kv['trusted ' + name] == 'true':
            assert err < 0.02, (name, err)
    assert all(kv['trusted ' + n] == 'true' for n in TRUE), kv
    assert all(abs(phys[n] / TRUE[n] - 1.0) < 0.01 for n in TRUE), phys


def test_live_node_delay_parameter_is_checked(context):
    from tcs_identifier.nodes.params import ConfigError
    with pytest.raises(ConfigError, match='delay of y must be'):
        IdentifierNode(context=context, parameter_overrides=params(source__y__delay='later'))


def test_residual_test_refuses_a_structured_prediction_error(plant, tmp_path, capsys):
    """With x two samples late and not compensated, (36.1)'s error follows its regressors."""
    t, values = plant
    res = identify(capsys, write(tmp_path / 'late.csv', t, late(values, 'x', 2)),
                   '--delay', '0')
    fig = res['residual_test']['36.1']
    assert fig['rho'] > 0.2 and fig['structured'] > 5e-3, fig
    for name in ('ahat_x', 'bhat_x', 'a_x', 'b_x'):
        assert 'residual' in res['settled_reasons'][name] and not res['trusted'][name]
    assert 'prediction error is structured' in res['reasons']['a_x']
    clean = identify(capsys, write(tmp_path / 'ok.csv', t, values), '--delay', '0')
    assert all(f['structured'] < 5e-3 for f in clean['residual_test'].values())
    assert all(clean['trusted'][n] for n in TRUE)


def test_live_residual_test_is_the_offline_one(plant):
    """Guard keeps the last window live and runs the same test (Guard.why)."""
    t, values = plant
    ident = Identifier('tracking', {'type': 'rls'})
    cols = [NAMES.index(s) for s in ident.signal_names]
    v = late(values, 'x', 2)[:8001, cols]
    session = Session(ident)
    for k in range(v.shape[0]):
        session.feed(int(round(t[k] * 1e9)), v[k])
    why = session.guard.why()
    assert 'residual' in why['a_x'] and 'residual' in why['ahat_x']
    fig = session.guard.residual['36.1']
    assert fig['rho'] > 0.2 and fig['structured'] > 5e-3, fig


def _two_topic_bag(path, t, values):
    """Write /cmd (g, g1) with true stamps, /meas (x, x1, y, y1) stamped 10 ms late."""
    from tcs_identifier.data.bagwriter import BagWriter
    from tcs_identifier.data.jointstate import encode, JOINT_STATE, split_ns
    stamps = np.round(t * 1e9).astype(np.int64)
    cmd = encode(['g', 'g1'], *split_ns(stamps), values[:, :2])
    late_ns = stamps + 10_000_000
    meas = encode(['x', 'x1', 'y', 'y1'], *split_ns(late_ns), values[:, 2:])
    with BagWriter(path) as bag:
        bag.add_topic('/cmd', JOINT_STATE)
        bag.add_topic('/meas', JOINT_STATE)
        for k in range(stamps.shape[0]):
            bag.write('/cmd', int(stamps[k]) + 100_000, cmd[k])
            bag.write('/meas', int(late_ns[k]) + 200_000, meas[k])
    return path


@pytest.mark.parametrize('y_delay', ['auto', "'0'"])
def test_a_late_measurement_topic_of_several(plant, tmp_path, capsys, y_delay):
    """Several topics, the measurement topic stamped 10 ms late; delays from --sources."""
    t, values = plant
    bag = _two_topic_bag(tmp_path / 'two', t, values)
    lines = ['/**/identifier_node:', '  ros__parameters:', '    align: {master: /cmd}',
             '    source:']
    for s in NAMES:
        topic = '/cmd' if s in ('g', 'g1') else '/meas'
        delay = ', delay: %s' % y_delay if s == 'y' else ''
        lines.append('      %s: {topic: %s, type: sensor_msgs/JointState, field: %s%s}'
                     % (s, topic, s, delay))
    params = tmp_path / 'p.yaml'
    params.write_text('\n'.join(lines) + '\n')
    truth = [a for k, v in TRUE.items() for a in ('--truth', '%s=%r' % (k, v))]
    res = identify(capsys, bag, '--model', 'tracking', '--sources', str(params), *truth)
    d = res['signal_delays']
    for s in ('x', 'y', 'y1'):
        assert abs(d[s]['estimate'] - H) < 0.5 * H, (s, d[s])
    for s in ('g', 'g1'):
        assert abs(d[s]['estimate']) < 0.5 * H, (s, d[s])
    if y_delay == 'auto':
        assert all(abs(e) < 0.01 for e in res['relative_errors'].values())
        assert all(res['trusted'][n] for n in TRUE)
    else:
        assert d['y']['setting'] == 0.0 and d['y']['late'] is True
        for name, err in res['relative_errors'].items():
            assert abs(err) <= 0.02 or not res['trusted'][name], (name, err)
