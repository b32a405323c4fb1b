# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Node defects a robot user hit, each through the node as the user runs it (a subprocess).

A renamed node keeps its parameter file; a file with no section for the node says which
key it needs; ``managed_identifier_node`` refuses impossible transitions and keeps
running; a non-UTF-8 ``initial_estimates`` and a model ``tcs-identify`` refuses are one
line each; ``--help`` prints the parameters and starts nothing.
"""

import os
from pathlib import Path
import subprocess
import sys
import time

from conftest import ROOT, ros_env, run_node
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState, GetState
import pytest
from tcs_identifier.nodes.sections import fallback_parameters, matches, missing_sections
import yaml

PAN_TILT = ROOT / 'config' / 'examples' / 'pan_tilt.yaml'
IDENT = 'tcs_identifier.nodes.identifier_node'


def _section(path, key='/**/identifier_node'):
    return yaml.safe_load(Path(path).read_text())[key]['ros__parameters']


def test_renamed_node_keeps_the_parameter_file(tmp_path):
    # The shipped robot example keys its section /**/identifier_node; renamed, the node
    # still takes it: its signal sources (several topics) and master topic, not 'signals'.
    # Its model's auto values come from a recording (derive_from): 40 s of the pan_tilt plant.
    from tcs_identifier.core.plants import make_plant, simulate
    from tcs_identifier.data import SampleStream, write_csv
    plant = make_plant('pan_tilt')
    t, v = simulate(plant, 40.0, 200.0)
    write_csv(tmp_path / 'first.csv', SampleStream(t, plant.signal_names, v))
    raw = yaml.safe_load(PAN_TILT.read_text())
    raw['/**/identifier_node']['ros__parameters']['derive_from'] = str(tmp_path / 'first.csv')
    example = tmp_path / 'pan_tilt.yaml'
    example.write_text(yaml.safe_dump(raw))
    master = _section(example)['align']['master']
    rc, out = run_node(IDENT, ['-r', '__node:=pan_identifier', '--params-file', str(example)],
                       wait_for='identifying model')
    assert rc == 0, out
    assert '[pan_identifier]: identifying model' in out, out
    assert 'from %s: signals' % master in out and 'master %s' % master in out, out
    assert 'has no section' not in out and 'Traceback' not in out, out


def test_renamed_node_section_and_p_win_over_the_default_name(tmp_path, context):
    from tcs_identifier.nodes.identifier_node import IdentifierNode
    from tcs_identifier.nodes.params import set_fallback

    path = tmp_path / 'p.yaml'
    path.write_text(yaml.safe_dump({
        '/**/identifier_node': {'ros__parameters': {'publish_every': 10, 'gap_factor': 20.0,
                                                    'chi': {'36.1': 2.5}}},
        '/**/pan_identifier': {'ros__parameters': {'publish_every': 7}},
        '/**': {'ros__parameters': {'loop_threshold': 3.0}}}))
    ros = ['--ros-args', '-r', '__node:=pan_identifier', '--params-file', str(path),
           '-p', 'gap_factor:=30.0']
    # The default name's sections, except those rcl applies to the renamed node (/**).
    assert fallback_parameters(['identifier_node'] + ros, 'identifier_node') == {
        'publish_every': 10, 'gap_factor': 20.0, 'chi.36.1': 2.5}
    assert fallback_parameters(['identifier_node'] + ros[:1] + ros[3:],
                               'identifier_node') == {}                 # not renamed
    # What run_node does: they fill only what the renamed node's section, /** and -p leave.
    set_fallback(fallback_parameters(['identifier_node'] + ros, 'identifier_node'))
    try:
        node = IdentifierNode(context=context, cli_args=ros)
    finally:
        set_fallback({})
    try:
        got = {n: node.get_parameter(n).value for n in
               ('publish_every', 'gap_factor', 'chi.36.1', 'loop_threshold')}
    finally:
        node.destroy_node()
    assert got == {'publish_every': 7, 'gap_factor': 30.0, 'chi.36.1': 2.5,
                   'loop_threshold': 3.0}


@pytest.mark.parametrize('key, fqn, expected', [
    ('/**/identifier_node', '/robot1/identifier_node', True),
    ('identifier_node', '/identifier_node', True),
    ('identifier_node', '/robot1/identifier_node', False),
    ('/**', '/a/b/c', True),
    ('/robot1/*', '/robot1/x', True),
    ('/robot1/*', '/robot2/x', False),
    ('/**/plant_node', '/identifier_node', False),
])
def test_section_keys_match_as_rcl_does(key, fqn, expected):
    assert matches(key, fqn) is expected


def test_file_without_a_section_names_the_key_it_needs(tmp_path):
    path = tmp_path / 'other.yaml'
    path.write_text(yaml.safe_dump({'/**/plant_node': {'ros__parameters': {'rate': 50.0}}}))
    argv = ['x', '--ros-args', '-r', '__node:=pan_identifier', '-r', '__ns:=/robot1',
            '--params-file', str(path)]
    assert missing_sections(argv, 'identifier_node') == [
        'parameter file %s has no section for node /robot1/pan_identifier (sections: '
        '/**/plant_node): its parameters do not apply to this node; key a section '
        '/**/pan_identifier: or /**/identifier_node:' % path]
    rc, out = run_node(IDENT, ['-r', '__node:=pan_identifier', '--params-file', str(path)],
                       wait_for='identifying model')
    assert rc == 0, out
    assert 'key a section /**/pan_identifier: or /**/identifier_node:' in out, out


def test_non_utf8_initial_estimates_is_one_line(tmp_path):
    path = tmp_path / 'saved.yaml'
    path.write_bytes(b'model: tracking\nestimates: {ahat_x: \xff\xfe}\n')
    rc, out = run_node(IDENT, ['-p', 'initial_estimates:=%s' % path])
    assert rc == 2 and 'Traceback' not in out, out
    errors = [line for line in out.splitlines() if '[ERROR]' in line]
    assert len(errors) == 1 and "parameter 'initial_estimates'" in errors[0], out
    assert str(path) in errors[0]


def test_model_tcs_identify_refuses_is_the_same_one_line_in_the_node(tmp_path):
    text = (ROOT / 'config' / 'models' / 'tracking.yaml').read_text()
    deep = '(' * 400 + 'g - y' + ')' * 400
    assert '      bhat_x: g - y\n' in text
    model = tmp_path / 'deep.yaml'
    model.write_text(text.replace('      bhat_x: g - y\n', '      bhat_x: %s\n' % deep))
    cli = subprocess.run([sys.executable, '-m', 'tcs_identifier.cli.identify',
                          str(ROOT / 'bags' / 'tracking_rich'), '--model', str(model)],
                         capture_output=True, text=True, timeout=120, env=ros_env())
    assert cli.returncode == 2 and 'Traceback' not in cli.stderr
    line = cli.stderr.strip().splitlines()[-1]
    assert line.startswith('tcs-identify: error: ') and 'too many nested parentheses' in line
    rc, out = run_node(IDENT, ['-p', 'model:=%s' % model])
    assert rc == 2 and 'Traceback' not in out, out
    errors = [ln for ln in out.splitlines() if '[ERROR]' in ln]
    assert len(errors) == 1, out
    assert errors[0].endswith("parameter 'model': " + line[len('tcs-identify: error: '):])


def _call(node, executor, spin, client, request):
    assert client.wait_for_service(timeout_sec=10.0)
    future = client.call_async(request)
    assert spin.until(executor, future.done, 10.0)
    return future.result()


def test_managed_node_refuses_impossible_transitions_and_keeps_running(
        tmp_path, context, executor, spin):
    from rclpy.node import Node

    from tcs_identifier.nodes.processes import NodeProcess

    bad = tmp_path / 'bad.yaml'
    bad.write_text(yaml.safe_dump({'/**/identifier_node': {'ros__parameters': {
        'model': str(tmp_path / 'missing.yaml')}}}))
    procs = [NodeProcess('managed_identifier_node', [], ros_env(), tmp_path / 'good.log', 90.0),
             NodeProcess('managed_identifier_node', ['-r', '__node:=broken', '--params-file',
                                                     str(bad)], ros_env(),
                         tmp_path / 'bad.log', 90.0)]
    node = Node('lifecycle_driver', context=context)
    executor.add_node(node)
    try:
        change = node.create_client(ChangeState, '/identifier_node/change_state')
        state = node.create_client(GetState, '/identifier_node/get_state')

        def go(transition_id, client=change):
            req = ChangeState.Request()
            req.transition.id = transition_id
            return _call(node, executor, spin, client, req).success

        def now():
            return _call(node, executor, spin, state, GetState.Request()).current_state.label

        assert go(Transition.TRANSITION_ACTIVATE) is False            # before configure
        assert now() == 'unconfigured'
        assert go(77) is False                                        # unknown id
        assert go(Transition.TRANSITION_CONFIGURE) is True
        assert go(Transition.TRANSITION_CONFIGURE) is False           # configure twice
        assert now() == 'inactive'
        assert go(Transition.TRANSITION_ACTIVATE) is True             # still works
        assert now() == 'active'
        broken = node.create_client(ChangeState, '/broken/change_state')
        assert go(Transition.TRANSITION_CONFIGURE, broken) is False   # bad model: fails
        assert go(Transition.TRANSITION_ACTIVATE, broken) is False    # after a failed one
        time.sleep(0.5)
        assert all(p.proc.poll() is None for p in procs)              # both still running
        for p in procs:
            p.interrupt()
        codes = [p.wait(20.0) for p in procs]
    finally:
        node.destroy_node()
        for p in procs:
            p.stop()
    good, broken_out = (p.output() for p in procs)
    assert codes == [0, 0], (good, broken_out)
    for out in (good, broken_out):
        assert 'Traceback' not in out and 'RCLError' not in out, out
    assert ("transition 'activate' refused: not available in state unconfigured "
            '(available: configure, shutdown)') in good, good
    assert 'transition id 77 (unknown) refused' in good
    assert "transition 'configure' refused: not available in state inactive" in good
    assert 'configure failed: parameter' in broken_out
    assert "transition 'activate' refused: not available in state unconfigured" in broken_out


@pytest.mark.parametrize('executable, expected', [
    ('identifier_node', ('untrusted_as_nan', 'model', 'signal_map.y', 'law.sigma_bound')),
    ('managed_identifier_node', ('untrusted_as_nan', 'model')),
    ('plant_node', ('rate', 'system tracking:', 'a_x', 'inputs.g')),
    ('bag_player', ('bag', 'rate', 'loop')),
    ('recorder', ('output', 'topics', 'sources', 'record_outputs')),
])
@pytest.mark.parametrize('flag', ['--help', '-h'])
def test_help_prints_the_parameters_and_starts_nothing(tmp_path, executable, expected, flag):
    logs = tmp_path / 'roslog'
    logs.mkdir()
    env = dict(ros_env(), ROS_LOG_DIR=str(logs))
    env['PATH'] = os.pathsep.join([str(Path(sys.executable).parents[1] / 'lib' /
                                       'tcs_identifier'), env.get('PATH', '')])
    cwd = tmp_path / 'cwd'
    cwd.mkdir()
    res = subprocess.run(['timeout', '-k', '5', '60', executable, flag], cwd=cwd, env=env,
                         capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith('usage: %s [-h] [--ros-args' % executable), res.stdout
    for name in expected:
        assert '\n  %s (' % name in res.stdout or '\n%s\n' % name in res.stdout, name
    assert 'read-only' in res.stdout and res.stderr == ''
    assert list(cwd.iterdir()) == [] and list(logs.iterdir()) == []    # no bag, no rclpy
