# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
identifier_node with the laws of docs/laws.md.

``law`` switched at run time keeps the estimates, and the result equals the offline
identifier switched at the same samples; the diagnostics carry the law and the standard
deviations.
"""

from conftest import params
import numpy as np
from rclpy.parameter import Parameter
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.messages import status_values


def test_law_switched_at_run_time_keeps_estimates(nodes, feeder, executor, spin):
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, v = simulate(plant, 60.0, 100.0)
    stamps = np.round(t * 1e9).astype(np.int64)
    node = nodes(IdentifierNode)
    assert node.get_parameter('law').value == 'gradient'
    assert spin.until(executor, lambda: feeder.pub.get_subscription_count() > 0, 5.0)

    def send(rows):
        for i in rows:
            feeder.publish(feeder.message(int(stamps[i]), plant.signal_names, v[i]))
            if (i + 1) % 200 == 0 or i + 1 == rows.stop:
                assert spin.until(executor, lambda: node.gate.received >= i + 1, 20.0)

    offline = Identifier('tracking')
    cols = v[:, [plant.signal_names.index(s) for s in offline.signal_names]]
    switches = ((1500, 'rls'), (2500, 'normalized-gradient'), (3200, 'rls'))
    done = 0
    for at, law in switches:
        send(range(done, at))
        offline.run(t[done:at], cols[done:at], record=False)
        before = node.ident.estimates
        np.testing.assert_allclose(before, offline.estimates, rtol=0, atol=1e-9)
        assert node.set_parameters([Parameter('law', value=law)])[0].successful
        offline.set_gains(law_options={'type': law})
        assert node.ident.law_name == law
        np.testing.assert_array_equal(node.ident.estimates, before)
        done = at
    send(range(done, t.size))
    offline.run(t[done:], cols[done:], record=False)
    np.testing.assert_allclose(node.ident.estimates, offline.estimates, rtol=0, atol=1e-9)
    truth = np.array([plant.parameters[k] for k in node.ident.physical_names])
    assert np.max(np.abs(node.ident.physical() / truth - 1)) < 0.01
    kv = status_values(node.diagnostic_status())
    assert kv['law'] == 'rls'
    assert kv['bias compensation'] == node.ident.bias_status() == offline.bias_status()
    assert kv['bias compensation'] in ('applied', 'nothing to compensate')
    for name in node.ident.physical_names:
        assert 0 < float(kv['std ' + name]) < 0.01 * abs(float(kv['estimate ' + name]))


def test_diagnostics_say_no_std_for_the_gradient_law(nodes):
    node = nodes(IdentifierNode, cli_args=None)
    kv = status_values(node.diagnostic_status())
    assert kv['law'] == 'gradient' and kv['std a_x'] == 'n/a' and kv['std ahat_x'] == 'n/a'
    assert kv['bias compensation'] == 'n/a'


def test_rls_options_are_node_parameters(nodes):
    node = nodes(IdentifierNode, law='rls', law__forgetting=0.01)
    assert node.ident.law_name == 'rls'
    assert node.ident.law_options['forgetting'] == 0.01
    assert not node.set_parameters([Parameter('law.forgetting', value=-1.0)])[0].successful
    assert node.set_parameters(params(law__initial_covariance=100.0))[0].successful
    assert node.ident.law_options['initial_covariance'] == 100.0
