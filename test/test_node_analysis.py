# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""identifier_node's /diagnostics carry the paper's analysis (core/analysis/live.py)."""

import functools

import numpy as np
import pytest

from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.messages import status_values

NAMES = ('g', 'g1', 'x', 'x1', 'y', 'y1')


@pytest.fixture(scope='module')
def paper():
    """Return (stamps in ns, values): 120 s of the paper's Example 1 at 50 Hz."""
    t, v = simulate(make_plant('tracking'), 120.0, 50.0)
    return np.arange(t.size, dtype=np.int64) * 20_000_000, v


def send(feeder, node, executor, spin, stamps, values, chunk=200):
    """Publish one sample per row, waiting for the node after every chunk."""
    assert spin.until(executor, lambda: feeder.pub.get_subscription_count() > 0, 5.0)
    start = node.gate.received
    for i, (s, v) in enumerate(zip(stamps, values)):
        feeder.publish(feeder.message(int(s), NAMES, v))
        if (i + 1) % chunk == 0 or i + 1 == len(stamps):
            target = start + i + 1
            assert spin.until(executor, lambda: node.gate.received >= target, 20.0)


def test_diagnostics_carry_the_analysis(nodes, feeder, executor, spin, paper):
    stamps, values = paper
    node = functools.partial(nodes, IdentifierNode)(diagnostics_period=60.0)
    send(feeder, node, executor, spin, stamps[:3000], values[:3000])      # 60 s
    kv = status_values(node.diagnostic_status())
    assert kv['cross-connection (18)'].startswith('none: waiting for steady-state data')
    send(feeder, node, executor, spin, stamps[3000:], values[3000:])      # to 120 s
    kv = status_values(node.diagnostic_status())
    assert kv['(36.1) unexcited directions'] == '0'
    assert kv['(36.1) EC of P (8)'].startswith('holds')
    assert kv['(36.2) unexcited directions'] == '2'
    assert 'ahat_y' in kv['(36.2) unexcited'] and 'ahat_py' in kv['(36.2) unexcited']
    assert kv['(36.2) EC of P (8)'].startswith('fails')
    assert kv['(36.2) Theorem 5 condition'].startswith('fails')
    assert kv['(36.1) Theorem 4 condition'].split(':')[0] in ('holds', 'fails')
    # eta linear in lambda_min(Gamma) is the verdict, the printed square is shown beside it
    assert 'as printed (eta = pi_P lambda_min^2)' in kv['(36.1) Theorem 4 condition']
    assert 'as printed' not in kv['(36.2) Theorem 5 condition']
    # the excitation scale (docs/models.md): (36.2)'s unexcited directions are not excited
    assert kv['excitation ahat_x'] == 'excited' and kv['excitation a_x'] == 'excited'
    assert kv['excitation ahat_py'] == 'not excited' and kv['excitation k'] == 'not excited'
    assert float(kv['excitation weak threshold (relative eigenvalue)']) < 1e-4
    assert kv['cross-connection (18)'].startswith('antisymmetric')
    # the reset service starts the analysis afresh with the estimates
    node.ident.reset()
    send(feeder, node, executor, spin, stamps[-1:] + 20_000_000, values[:1])
    kv = status_values(node.diagnostic_status())
    assert kv['cross-connection (18)'].startswith('none: waiting')
