# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
A second law added by one class in this one file, run through tcs-identify and identifier_node.

The toy law ``drift`` moves every estimate at a constant ``rate`` while adaptation is on
(thetahat(t) = theta0 + rate (t - t0)) and lets zhat follow z: its result is known in
closed form, so the test sees whether the registered class, its option and its step
function reached the kernel through each path.
"""

import json

import numba
import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from tcs_identifier.cli import identify
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.laws import Law, LAWS, number, Option, register
from tcs_identifier.core.models import find_model, load_model, ModelError
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.data import SampleStream, write_csv
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.identifier_node import IdentifierNode
import yaml

RATE = 0.25


@numba.njit(cache=True)
def drift_piece(h, pa, pb, za, zb, state, params, adapt):
    """thetahat_i' = rate; zhat = z at the piece's end."""
    m = pa.shape[0]
    n = pa.shape[1]
    if adapt:
        for i in range(n):
            state[i] += params[0] * h
    for o in range(m):
        state[n + o] = zb[o]


@register
class DriftLaw(Law):
    """Every estimate drifts at ``rate`` (a toy; not an identification law)."""

    name = 'drift'
    step = drift_piece
    options = (Option('rate', 1.0, number(0.0), 'Drift of every estimate [1/s] (>= 0).',
                      float, (0.0, 1e6)),)

    def params(self):
        """Return [rate]."""
        return np.array([self.opts['rate']])


@pytest.fixture(scope='module')
def data(tmp_path_factory):
    """Return (model file with law drift, CSV of 20 s of the tracking plant, t, values)."""
    d = tmp_path_factory.mktemp('drift')
    raw = yaml.safe_load(find_model('tracking').read_text())
    raw['law'] = {'type': 'drift', 'rate': RATE}
    model = d / 'tracking_drift.yaml'
    model.write_text(yaml.safe_dump(raw))
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, v = simulate(plant, 20.0, 100.0)
    csv = d / 'run.csv'
    write_csv(csv, SampleStream(t, plant.signal_names, v, meta={'system': 'tracking'}))
    return model, csv, t, v, plant.signal_names


def expected(ident, t0, t1):
    return np.array([ident.model.initial[p] for p in ident.parameter_names]) + RATE * (t1 - t0)


def test_model_file_checks_the_new_laws_options(data):
    model = load_model(data[0])
    assert model.law == {'type': 'drift', 'rate': RATE}
    raw = yaml.safe_load(data[0].read_text())
    raw['law'] = {'type': 'drift', 'rate': -1.0}
    with pytest.raises(ModelError, match=r'law: rate must be >= 0, got -1\.0'):
        load_model(raw)
    raw['law'] = {'type': 'drift', 'power_window': 3.0}
    with pytest.raises(ModelError, match=r"law: unknown key 'power_window' \(allowed: rate"):
        load_model(raw)


def test_identifier_runs_the_new_law_and_switches_keeping_estimates(data):
    model, _, t, v, names = data
    ident = Identifier(str(model))
    vals = v[:, [names.index(s) for s in ident.signal_names]]
    ident.run(t[:1000], vals[:1000])
    np.testing.assert_allclose(ident.estimates, expected(ident, t[0], t[999]), atol=1e-12)
    theta = ident.estimates
    ident.set_law('gradient', {'warmup': 0.0})
    assert ident.law_name == 'gradient' and ident.law_options['power_window'] == 20.0
    np.testing.assert_array_equal(ident.estimates, theta)
    ident.run(t[1000:], vals[1000:])
    assert np.all(np.abs(ident.estimates - theta) > 0)
    with pytest.raises(ValueError, match='rate must be >= 0'):
        ident.set_law('drift', {'rate': -2.0})
    assert ident.law_name == 'gradient'


def test_tcs_identify_runs_the_new_law(data, capsys):
    model, csv, t, _, _ = data
    assert identify.main([str(csv), '--model', str(model), '--json', '--quiet']) == 0
    res = json.loads(capsys.readouterr().out)
    ident = Identifier(str(model))
    np.testing.assert_allclose([res['estimates'][p] for p in ident.parameter_names],
                               expected(ident, t[0], t[-1]), atol=1e-9)


def test_identifier_node_runs_switches_and_declares_the_new_law(data, nodes, make_collector,
                                                                feeder, executor, spin):
    model, _, t, v, names = data
    node = nodes(IdentifierNode, model=str(model), law__warmup=0.0)
    assert node.get_parameter('law').value == 'drift'
    assert node.get_parameter('law.rate').value == RATE
    col = make_collector({'estimates': (JointState, qos.output_qos(10000))})
    assert spin.until(executor, lambda: feeder.pub.get_subscription_count() > 0, 5.0)
    stamps = (np.round(t * 1e9)).astype(np.int64)

    def send(rows):
        for i in rows:
            feeder.publish(feeder.message(int(stamps[i]), names, v[i]))
        assert spin.until(executor, lambda: node.gate.received >= rows.stop, 20.0)

    send(range(0, 500))
    ident = node.ident
    want = expected(ident, t[0], t[499])
    np.testing.assert_allclose(ident.estimates, want, atol=1e-9)
    bad = node.set_parameters([Parameter('law.rate', value=-1.0)])[0]
    assert not bad.successful
    assert node.set_parameters([Parameter('law', value='gradient')])[0].successful
    assert node.ident.law_name == 'gradient'
    np.testing.assert_array_equal(node.ident.estimates, want)
    assert spin.until(executor, lambda: len(col.messages['estimates']) == 500, 10.0)
    np.testing.assert_allclose(col.messages['estimates'][-1].position, want, atol=1e-9)
    assert 'drift' in LAWS


def test_laws_of_other_packages_load_through_the_entry_point_group(monkeypatch, tmp_path):
    from tcs_identifier.core import laws

    (tmp_path / 'other_pkg_law.py').write_text(
        'from tcs_identifier.core.laws import GradientLaw, register\n\n\n'
        '@register\nclass OtherLaw(GradientLaw):\n    name = "other"\n')
    monkeypatch.syspath_prepend(str(tmp_path))

    class EntryPoint:
        name, value = 'other', 'other_pkg_law'

        def load(self):
            return __import__(self.value)

    monkeypatch.setattr(laws, 'entry_points', lambda group: [EntryPoint()]
                        if group == 'tcs_identifier.laws' else [])
    monkeypatch.setattr(laws, '_PLUGINS_LOADED', [])
    try:
        assert laws.load_plugins() == ['other']
        assert LAWS['other'].__module__ == 'other_pkg_law'
    finally:
        LAWS.pop('other', None)


def test_a_law_without_a_module_level_numba_step_is_refused():
    def local_piece(h, pa, pb, za, zb, state, params, adapt):
        pass

    for step in (local_piece, numba.njit(local_piece)):
        with pytest.raises(TypeError, match='law'):
            register(type('Bad', (Law,), {'name': 'bad', 'step': step}))
    assert 'bad' not in LAWS
