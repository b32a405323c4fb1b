# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The shipped SROS2 policy (config/sros2/policy.xml, docs/security.md).

It is valid against the sros2 policy schema (test/data/sros2/policy.xsd, from ros2/sros2),
and each enclave allows exactly what its node advertises on the ROS graph: the topics it
publishes and subscribes to and the services it serves, taken from the node itself in
every configuration that adds one (``publish.model_outputs``, ``use_sim_time``,
``publish_clock``, the lifecycle transitions), not from a list written in the test.
"""

import itertools
from pathlib import Path
import xml.etree.ElementTree as ET

import pytest
from rclpy.parameter import Parameter
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.managed_identifier_node import ManagedIdentifierNode
from tcs_identifier.nodes.plant_node import PlantNode
import xmlschema

ROOT = Path(__file__).resolve().parents[1]
POLICY = ROOT / 'config' / 'sros2' / 'policy.xml'
SCHEMA = Path(__file__).resolve().parent / 'data' / 'sros2' / 'policy.xsd'
#: Names no other node gets (the graph is queried by node name, and a node destroyed a
#: moment ago may still be listed): sros2_probe_0, sros2_probe_1, ...
PROBES = ('sros2_probe_%d' % i for i in itertools.count())

#: enclave: (node class, configurations that together create every topic and service).
ENCLAVES = {
    '/tcs_identifier/identifier_node': (IdentifierNode, [
        {}, {'publish.model_outputs': True, 'use_sim_time': True}]),
    '/tcs_identifier/managed_identifier_node': (ManagedIdentifierNode, [
        {'publish.model_outputs': True, 'use_sim_time': True}]),
    '/tcs_identifier/plant_node': (PlantNode, [
        {'wait_for_subscribers': 1000}, {'wait_for_subscribers': 1000, 'publish_clock': True}]),
}


def test_policy_is_valid_against_the_sros2_schema():
    schema = xmlschema.XMLSchema(str(SCHEMA))
    schema.validate(str(POLICY))
    broken = POLICY.read_text().replace('publish="ALLOW"', 'publish="MAYBE"', 1)
    assert not schema.is_valid(broken)


def expand(name, ns, node):
    """Return the fully qualified name of a policy expression (as sros2 expands it)."""
    if name.startswith('/'):
        return name
    base = ns.rstrip('/') + '/'
    if name.startswith('~/'):
        return base + node + name[1:]
    return base + name


def allowed(enclave):
    """Return {kind: set of names} of ``enclave``'s profile, kinds publish/subscribe/reply."""
    tree = ET.parse(POLICY).getroot()
    match = [e for e in tree.iter('enclave') if e.get('path') == enclave]
    assert len(match) == 1, enclave
    profile, = match[0].iter('profile')
    ns, node = profile.get('ns'), profile.get('node')
    out = {'publish': set(), 'subscribe': set(), 'reply': set(), 'request': set()}
    for group in profile:
        names = {expand(e.text.strip(), ns, node) for e in group}
        for kind in out:
            if group.get(kind) == 'ALLOW':
                out[kind] |= names
            assert group.get(kind) in (None, 'ALLOW'), (enclave, kind)
    return node, out


def advertised(cls, configurations, context, node):
    """Return {kind: names} the node advertises, under the policy's node name ``node``."""
    out = {'publish': set(), 'subscribe': set(), 'reply': set(), 'request': set()}
    for values in configurations:
        probe = next(PROBES)
        made = cls(context=context, cli_args=['--ros-args', '-r', '__node:=' + probe],
                   parameter_overrides=[Parameter(k, value=v) for k, v in values.items()])
        try:
            if cls is ManagedIdentifierNode:
                made.trigger_configure()
                made.trigger_activate()
            graph = {'publish': made.get_publisher_names_and_types_by_node,
                     'subscribe': made.get_subscriber_names_and_types_by_node,
                     'reply': made.get_service_names_and_types_by_node}
            for kind, query in graph.items():
                out[kind] |= {n.replace('/%s/' % probe, '/%s/' % node)
                              for n, _ in query(probe, '/')}
            out['request'] |= {c.srv_name for c in made.clients}
        finally:
            made.destroy_node()
    return out


@pytest.mark.parametrize('enclave', sorted(ENCLAVES))
def test_policy_allows_exactly_what_the_node_advertises(enclave, context):
    cls, configurations = ENCLAVES[enclave]
    node, policy = allowed(enclave)
    graph = advertised(cls, configurations, context, node)
    assert graph['publish'] and graph['reply']
    for kind in policy:
        assert policy[kind] == graph[kind], (enclave, kind, 'policy only:',
                                             sorted(policy[kind] - graph[kind]),
                                             'node only:', sorted(graph[kind] - policy[kind]))
