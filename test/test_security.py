# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Security (docs/security.md): what another participant on the domain cannot do.

It cannot make a node write a file, change a locked node's parameters or call a
switched-off service; saves never replace a symbolic link, a device, a FIFO, a folder or a
file that is not a save.
"""

from pathlib import Path
import xml.etree.ElementTree as ET

from bad_targets import KINDS, make_target, read_only_folder, snapshot, USER_TEXT
from conftest import rich_tracking
import numpy as np
import pytest
from rcl_interfaces.srv import ListParameters, SetParameters, SetParametersAtomically
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.node import Node, NodeNameNonExistentError
from rclpy.parameter import Parameter
from std_srvs.srv import SetBool, Trigger
from tcs_identifier.cli import identify, simulate as simulate_cli
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.persist import HEADER
from tcs_identifier.data import SampleStream, write_csv
from tcs_identifier.data.atomic import atomic_files, atomic_path, OutputPathError
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.managed_identifier_node import ManagedIdentifierNode
from tcs_identifier.nodes.params import ConfigError
from tcs_identifier.nodes.plant_node import PlantNode

#: What the refusal of a save onto each kind of target says.
WORDS = {'symlink': 'is a symbolic link', 'fifo': 'is a FIFO', 'device': 'is a character device',
         'folder': 'is a folder', 'user file': 'is not a saved-estimates file'}
HALF, TOTAL = 1500, 3000


@pytest.fixture(scope='module')
def rich():
    return rich_tracking(30.0, 1_790_000_000_000_000_000)


@pytest.fixture
def intruder(context, executor):
    """Another participant on the domain: a plain rclpy node of its own."""
    node = Node('intruder', context=context)
    executor.add_node(node)
    yield node
    node.destroy_node()


def call(executor, spin, node, kind, name, request):
    """Call service ``name`` from ``node``; return the response."""
    client = node.create_client(kind, name)
    assert client.wait_for_service(timeout_sec=5.0), name
    future = client.call_async(request)
    assert spin.until(executor, future.done, 10.0), name
    return future.result()


def set_remote(executor, spin, node, target, values):
    """``set_parameters`` of ``values`` (by name) on ``target`` from ``node``; the results."""
    request = SetParameters.Request(parameters=[Parameter(k, value=v).to_parameter_msg()
                                                for k, v in values.items()])
    return call(executor, spin, node, SetParameters, target + '/set_parameters',
                request).results


def feed(executor, spin, feeder, targets, stamps, values):
    """Publish samples on ``signals``; wait until every node in ``targets`` took them."""
    names = Identifier('tracking').signal_names
    assert spin.until(executor, lambda: feeder.pub.get_subscription_count() >= len(targets),
                      10.0)
    start = [n.gate.received for n in targets]
    for k in range(len(stamps)):
        feeder.publish(feeder.message(int(stamps[k]), names, values[k]))
        if k % 200 == 199 or k == len(stamps) - 1:
            assert spin.until(executor, lambda: all(
                n.gate.received == s + k + 1 for n, s in zip(targets, start)), 20.0)


# -- ~/save cannot be aimed -----------------------------------------------------------------

def test_another_participant_cannot_aim_save_at_a_user_file(nodes, intruder, executor, spin,
                                                            tmp_path):
    own, user = tmp_path / 'own.yaml', tmp_path / 'bashrc'
    user.write_bytes(USER_TEXT)
    nodes(IdentifierNode, save_path=str(own))
    result, = set_remote(executor, spin, intruder, '/identifier_node',
                         {'save_path': str(user)})
    assert not result.successful and 'read-only' in result.reason, result.reason
    reply = call(executor, spin, intruder, Trigger, '/identifier_node/save', Trigger.Request())
    assert reply.success and str(own) in reply.message, reply.message
    assert user.read_bytes() == USER_TEXT
    assert own.read_text().startswith(HEADER + '\n')
    # A later save replaces the earlier save (a file that starts with the header).
    assert call(executor, spin, intruder, Trigger, '/identifier_node/save',
                Trigger.Request()).success


@pytest.mark.parametrize('kind', KINDS)
def test_node_refuses_a_bad_save_path_at_start(context, tmp_path, kind):
    path = tmp_path / 'est.yaml'
    make_target(path, kind)
    before = snapshot(path)
    with pytest.raises(ConfigError, match="parameter 'save_path': .*%s" % WORDS[kind]):
        IdentifierNode(context=context, parameter_overrides=[Parameter('save_path',
                                                                       value=str(path))])
    assert snapshot(path) == before


@pytest.mark.parametrize('kind', KINDS + ('read-only folder',))
def test_save_refuses_a_target_that_changed_after_start(nodes, intruder, executor, spin,
                                                        tmp_path, kind):
    folder = tmp_path / 'saves'
    folder.mkdir()
    path = folder / 'est.yaml'
    nodes(IdentifierNode, save_path=str(path))
    if kind == 'read-only folder':
        with read_only_folder(folder):
            reply = call(executor, spin, intruder, Trigger, '/identifier_node/save',
                         Trigger.Request())
        assert not reply.success and 'cannot write in folder' in reply.message, reply.message
        assert list(folder.iterdir()) == []
        return
    make_target(path, kind)
    before = snapshot(path)
    reply = call(executor, spin, intruder, Trigger, '/identifier_node/save', Trigger.Request())
    assert not reply.success and WORDS[kind] in reply.message, reply.message
    assert '\n' not in reply.message
    assert snapshot(path) == before
    # No temporary file left beside it.
    assert {p.name for p in folder.iterdir()} <= {'est.yaml', 'victim_of_est.yaml'}


# -- tcs-identify --save: the same guard ----------------------------------------------------

@pytest.fixture(scope='module')
def csv_run(tmp_path_factory, rich):
    stamps, values = rich
    path = tmp_path_factory.mktemp('run') / 'run.csv'
    write_csv(path, SampleStream((stamps - stamps[0]) / 1e9, Identifier('tracking').signal_names,
                                 values, meta={'system': 'tracking'}))
    return path


def identify_save(capsys, data, target):
    status = identify.main([str(data), '--save', str(target), '--json', '--quiet',
                            '--no-noise-check'])
    out, err = capsys.readouterr()
    return status, out, err.strip().splitlines()


@pytest.mark.parametrize('kind', KINDS + ('read-only folder', 'missing folder'))
def test_identify_save_refuses_bad_targets(capsys, tmp_path, csv_run, kind):
    folder = tmp_path / 'saves'
    folder.mkdir()
    path = folder / 'est.yaml'
    if kind == 'read-only folder':
        with read_only_folder(folder):
            status, out, err = identify_save(capsys, csv_run, path)
        words = 'cannot write in folder'
    elif kind == 'missing folder':
        path = folder / 'nowhere' / 'est.yaml'
        status, out, err = identify_save(capsys, csv_run, path)
        words = 'does not exist'
    else:
        make_target(path, kind)
        before = snapshot(path)
        status, out, err = identify_save(capsys, csv_run, path)
        assert snapshot(path) == before
        words = WORDS[kind]
    assert status == 2 and out == '', out
    assert len(err) == 1 and err[0].startswith('tcs-identify: error: --save: '), err
    assert words in err[0] and 'nothing was written' in err[0], err
    assert 'internal error' not in err[0]
    if kind in ('read-only folder', 'missing folder'):
        assert list(folder.iterdir()) == []


def test_identify_save_replaces_an_earlier_save(capsys, tmp_path, csv_run):
    path = tmp_path / 'est.yaml'
    assert identify_save(capsys, csv_run, path)[0] == 0
    first = path.read_bytes()
    assert first.startswith(HEADER.encode() + b'\n')
    path.write_bytes(first.replace(b'samples: ', b'samples:  '))     # still a save
    assert identify_save(capsys, csv_run, path)[0] == 0
    assert path.read_bytes() == first


@pytest.mark.parametrize('kind', [k for k in KINDS if k != 'user file'])
def test_every_file_output_refuses_links_devices_fifos_folders(capsys, tmp_path, csv_run, kind):
    """The one guard (data/atomic.check_target) of every file a command writes."""
    path = tmp_path / 'out.csv'
    make_target(path, kind)
    before = snapshot(path)
    with pytest.raises(OutputPathError, match=WORDS[kind]):
        with atomic_path(path) as tmp:
            tmp.write_text('x')
    assert identify.main([str(csv_run), '--out-csv', str(path), '--quiet',
                          '--no-noise-check']) == 2
    with pytest.raises(SystemExit) as done:
        simulate_cli.main(['tracking', '-o', str(path), '--duration', '1'])
    assert done.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and all(WORDS[kind] in line for line in err), err
    assert 'tcs-identify: error: --out-csv: ' in err[0] and 'tcs-simulate: error: ' in err[1]
    report = tmp_path / 'report'
    report.mkdir()
    make_target(report / 'index.html', kind)
    page = snapshot(report / 'index.html')
    with pytest.raises(OutputPathError, match=WORDS[kind]):
        with atomic_files(report) as box:
            (box / 'index.html').write_text('<html/>')
    assert snapshot(path) == before and snapshot(report / 'index.html') == page


# -- the locked mode --------------------------------------------------------------------------

def changed(value, descriptor):
    """Return a value of the same type that differs from ``value`` and is within range."""
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        ranges = descriptor.integer_range
        hi = ranges[0].to_value if ranges else value + 2
        return value + 1 if value < hi else value - 1
    if isinstance(value, float):
        ranges = descriptor.floating_point_range
        if ranges:
            lo, hi = ranges[0].from_value, ranges[0].to_value
            return value + (hi - value) / 2 if value < hi else value - (value - lo) / 2
        return value * 1.5 if value else 0.5
    return value + '_changed'


def test_locked_node_refuses_every_change_and_identifies_the_same(nodes, intruder, feeder,
                                                                  executor, spin, rich):
    stamps, values = rich
    locked = nodes(IdentifierNode, lock_parameters=True)
    free = nodes(IdentifierNode, cli_args=['--ros-args', '-r', '__node:=identifier_free'])
    feed(executor, spin, feeder, (locked, free), stamps[:HALF], values[:HALF])
    names = call(executor, spin, intruder, ListParameters, '/identifier_node/list_parameters',
                 ListParameters.Request()).result.names
    assert set(names) == set(locked._parameters) and len(names) > 40
    before = {n: locked.get_parameter(n).value for n in names}
    wanted = {n: changed(before[n], locked.describe_parameter(n)) for n in names}
    writable = [n for n in names if not locked.describe_parameter(n).read_only]
    assert {'gamma.ahat_x', 'chi.36.1', 'law', 'constants.mu1', 'use_sim_time',
            'publish_every'} <= set(writable)
    results = set_remote(executor, spin, intruder, '/identifier_node', wanted)
    for name, result in zip(wanted, results):
        assert not result.successful, name
        if name in writable:
            assert 'locked' in result.reason and repr(name) in result.reason, result.reason
        else:
            assert 'read-only' in result.reason, result.reason
    atomic = call(executor, spin, intruder, SetParametersAtomically,
                  '/identifier_node/set_parameters_atomically',
                  SetParametersAtomically.Request(parameters=[
                      Parameter(n, value=wanted[n]).to_parameter_msg() for n in writable]))
    assert not atomic.result.successful and 'locked' in atomic.result.reason
    assert {n: locked.get_parameter(n).value for n in names} == before
    # The same change is taken by the node that is not locked (the test can fail).
    assert set_remote(executor, spin, intruder, '/identifier_free',
                      {'publish_every': 2})[0].successful
    feed(executor, spin, feeder, (locked, free), stamps[HALF:TOTAL], values[HALF:TOTAL])
    assert locked.ident.samples == free.ident.samples == TOTAL
    assert np.max(np.abs(locked.ident.estimates - free.ident.estimates)) <= 1e-12
    assert np.max(np.abs(locked.ident.estimates)) > 0.1


def test_locked_managed_node_and_plant(context, nodes, executor):
    managed = ManagedIdentifierNode(context=context, parameter_overrides=[
        Parameter('lock_parameters', value=True)])
    try:
        assert managed.trigger_configure() == TransitionCallbackReturn.SUCCESS
        result, = managed.set_parameters([Parameter('gamma.ahat_x', value=10.0)])
        assert not result.successful and 'locked' in result.reason
        assert managed.trigger_activate() == TransitionCallbackReturn.SUCCESS
        result, = managed.set_parameters([Parameter('use_sim_time', value=True)])
        assert not result.successful and 'locked' in result.reason
    finally:
        managed.destroy_node()
    plant = nodes(PlantNode, lock_parameters=True, wait_for_subscribers=1000)
    result, = plant.set_parameters([Parameter('noise_std', value=0.1)])
    assert not result.successful and "'noise_std'" in result.reason and 'locked' in result.reason
    open_plant = nodes(PlantNode, cli_args=['--ros-args', '-r', '__node:=plant_free'],
                       wait_for_subscribers=1000)
    assert open_plant.set_parameters([Parameter('noise_std', value=0.1)])[0].successful


# -- services switched off --------------------------------------------------------------------

def test_switched_off_services_are_not_offered(nodes, intruder, executor, spin):
    # Names no earlier test used: a node of another context may linger in the graph a while.
    nodes(IdentifierNode, cli_args=['--ros-args', '-r', '__node:=identifier_off'],
          services__reset=False, services__enable_adaptation=False, services__save=False)
    nodes(IdentifierNode, cli_args=['--ros-args', '-r', '__node:=identifier_on'])
    nodes(PlantNode, cli_args=['--ros-args', '-r', '__node:=plant_off'], services__reset=False,
          wait_for_subscribers=1000)

    def offered(node):
        try:
            return {n for n, _ in intruder.get_service_names_and_types_by_node(node, '/')}
        except NodeNameNonExistentError:     # not discovered yet
            return set()

    assert spin.until(executor, lambda: '/identifier_on/save' in offered('identifier_on')
                      and '/identifier_off/set_parameters' in offered('identifier_off')
                      and '/plant_off/set_parameters' in offered('plant_off'), 10.0)
    assert {'/identifier_on/reset', '/identifier_on/enable_adaptation'} <= offered(
        'identifier_on')
    for name in ('reset', 'enable_adaptation', 'save'):
        assert '/identifier_off/' + name not in offered('identifier_off')
    assert '/plant_off/reset' not in offered('plant_off')
    kinds = {'reset': Trigger, 'enable_adaptation': SetBool, 'save': Trigger}
    for name, kind in kinds.items():
        assert not intruder.create_client(kind, '/identifier_off/' + name).wait_for_service(
            timeout_sec=0.5)
        assert intruder.create_client(kind, '/identifier_on/' + name).wait_for_service(
            timeout_sec=5.0)


def test_loopback_profile_keeps_dds_on_this_machine():
    ns = {'d': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
    root = ET.parse(Path(__file__).resolve().parents[1] / 'config' / 'dds' / 'loopback.xml')
    udp = [t for t in root.iterfind('.//d:transport_descriptor', ns)
           if t.findtext('d:type', namespaces=ns) == 'UDPv4']
    assert udp and all([a.text for a in t.iterfind('.//d:address', ns)] == ['127.0.0.1']
                       for t in udp)
    participant, = root.iterfind('.//d:participant', ns)
    assert participant.get('is_default_profile') == 'true'
    assert participant.findtext('.//d:useBuiltinTransports', namespaces=ns) == 'false'
