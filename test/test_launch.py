# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The launch files: launch tests run from the installed files, and their arguments.

Each launch file is started by ``launch_test`` (test/launch/launch_*.py) in a process of its
own, so the launch_testing pytest plugins stay out of the main suite, and must identify its
plant within 1 %.
Without launch, launch_ros and launch_testing (neither the vendored wheels that
``scripts/setup.sh --test`` installs nor a ROS 2 install) these tests skip with that reason.
"""

import importlib.util
import os
from pathlib import Path
import shutil
import subprocess
import sys

from conftest import ros_env
import pytest

HERE = Path(__file__).resolve().parent
MISSING = [m for m in ('launch', 'launch_ros', 'launch_testing')
           if importlib.util.find_spec(m) is None]

pytestmark = pytest.mark.skipif(
    bool(MISSING), reason='%s not installed: neither the vendored wheels '
    '(scripts/setup.sh --test with ../shared/vendor/ros2-launch-jazzy) nor a ROS 2 Jazzy '
    'install' % ', '.join(MISSING))


def _share():
    from ament_index_python.packages import get_package_share_directory, PackageNotFoundError
    try:
        return Path(get_package_share_directory('tcs_identifier'))
    except PackageNotFoundError:
        pytest.skip('tcs_identifier is not in the ament index of AMENT_PREFIX_PATH=%s '
                    '(scripts/setup.sh and . scripts/env.sh set it up)'
                    % os.environ.get('AMENT_PREFIX_PATH', ''))


def test_launch_files_are_installed():
    share = _share()
    for name in ('tracking', 'corrector', 'identify_robot'):
        assert (share / 'launch' / ('%s.launch.py' % name)).is_file()
    assert (share / 'config' / 'tracking.yaml').is_file()


@pytest.mark.parametrize('name, executables', [
    ('tracking', ['plant_node', 'identifier_node']),
    ('corrector', ['plant_node', 'identifier_node']),
    ('identify_robot', ['identifier_node'])])
def test_launch_file_arguments(name, executables, tmp_path):
    from launch import LaunchContext
    from launch.launch_description_sources import PythonLaunchDescriptionSource
    from launch_ros.actions import Node

    source = PythonLaunchDescriptionSource(str(_share() / 'launch' / ('%s.launch.py' % name)))
    description = source.get_launch_description(LaunchContext())
    declared = {a.name: a for a in description.get_launch_arguments()}
    assert set(declared) == {'namespace', 'params_file', 'extra_params_file', 'signals_topic',
                             'use_sim_time', 'log_level', 'managed'}
    system = 'tracking' if name == 'identify_robot' else name
    assert declared['params_file'].default_value[0].text.endswith('config/%s.yaml' % system)
    extra = tmp_path / 'map.yaml'
    extra.write_text('/**/identifier_node:\n  ros__parameters:\n    publish_every: 2\n')
    context = LaunchContext()
    context.launch_configurations.update({
        'namespace': '/robot1', 'params_file': declared['params_file'].default_value[0].text,
        'extra_params_file': str(extra), 'signals_topic': 'joints', 'use_sim_time': 'true',
        'log_level': 'info', 'managed': 'false'})
    opaque = description.entities[-1]
    nodes = opaque.execute(context)
    assert [n.node_executable for n in nodes] == executables
    assert all(isinstance(n, Node) for n in nodes)
    for node in nodes:
        node._perform_substitutions(context)
        assert node.expanded_node_namespace == '/robot1'
        params = node._Node__expanded_parameter_arguments
        files = [p for p, is_file in params if is_file]
        assert files[0].endswith('config/%s.yaml' % system) and files[1] == str(extra)
        assert ('signals', 'joints') in node._Node__expanded_remappings


def test_managed_argument_starts_the_lifecycle_node_and_drives_it():
    from launch import LaunchContext
    from launch.actions import EmitEvent, RegisterEventHandler
    from launch.launch_description_sources import PythonLaunchDescriptionSource
    from launch_ros.actions import LifecycleNode
    from lifecycle_msgs.msg import Transition

    path = str(_share() / 'launch' / 'identify_robot.launch.py')
    description = PythonLaunchDescriptionSource(path).get_launch_description(LaunchContext())
    context = LaunchContext()
    for a in description.get_launch_arguments():
        context.launch_configurations[a.name] = a.default_value[0].text if \
            a.default_value else ''
    context.launch_configurations['managed'] = 'true'
    handler, node, configure = description.entities[-1].execute(context)
    assert isinstance(node, LifecycleNode) and node.node_executable == 'managed_identifier_node'
    assert isinstance(configure, EmitEvent)
    assert configure.event.transition_id == Transition.TRANSITION_CONFIGURE
    assert isinstance(handler, RegisterEventHandler)      # inactive -> activate


def test_bad_extra_params_file_is_one_clear_error(tmp_path):
    from launch import LaunchContext
    from launch.launch_description_sources import PythonLaunchDescriptionSource

    source = PythonLaunchDescriptionSource(str(_share() / 'launch' / 'tracking.launch.py'))
    description = source.get_launch_description(LaunchContext())
    context = LaunchContext()
    for a in description.get_launch_arguments():
        context.launch_configurations[a.name] = a.default_value[0].text if \
            a.default_value else ''
    context.launch_configurations['extra_params_file'] = str(tmp_path / 'nope.yaml')
    with pytest.raises(RuntimeError, match='launch argument extra_params_file: no such file'):
        description.entities[-1].execute(context)


PLANT_FAST = ('/**/plant_node:\n  ros__parameters:\n    time_scale: %s\n'
              '    wait_for_subscribers: 1\n')
RLS = '/**/identifier_node:\n  ros__parameters:\n    law: rls\n'
#: The robot of launch_identify_robot.py: commands and joint states on two topics, and the
#: identifier's mapping onto them ('y' quoted: unquoted it is a bool in a parameter file).
_MAPPING = (('g', 'cmd'), ('g1', 'cmd'), ('x', 'joint_states'), ('y', 'joint_states'),
            ('y1', 'joint_states'))
ROBOT = """/**/plant_node:
  ros__parameters:
    time_scale: 10.0
    wait_for_subscribers: 1
    topics: "{cmd: {signals: [g, g1]}, joint_states: {signals: [x, 'y', y1]}}"
/**/identifier_node:
  ros__parameters:
    law: rls
    align:
      master: joint_states
    source:
""" + ''.join("      %s: {topic: %s, type: sensor_msgs/msg/JointState, field: '%s'}\n"
              % (s, t, s) for s, t in _MAPPING)


@pytest.mark.parametrize('test_file, extra, expected', [
    # The shipped gradient law; 80 s simulated at 8x.
    ('launch_tracking.py', PLANT_FAST % '8.0', 'launch test: t=80 s, relative errors'),
    # The corrector's gradient law needs hundreds of simulated seconds: rls, 60 s at 10x.
    ('launch_corrector.py', PLANT_FAST % '10.0' + RLS, 'launch test: t=60 s, relative errors'),
    # identifier_node alone on a robot's two topics: rls, 30 s at 10x.
    ('launch_identify_robot.py', ROBOT, 'launch test: t=30 s, relative errors'),
])
def test_launch_file_converges(test_file, extra, expected, tmp_path):
    """Each launch file, started by launch_test, identifies within 1 % (see each test file)."""
    _share()
    path = tmp_path / 'extra.yaml'
    path.write_text(extra)
    launch_test = shutil.which('launch_test') or str(Path(sys.executable).with_name(
        'launch_test'))
    env = ros_env()
    env['TCS_LAUNCH_EXTRA'] = str(path)
    proc = subprocess.run(['timeout', '-k', '10', '150', launch_test,
                           str(HERE / 'launch' / test_file)],
                          env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          timeout=170)
    out = proc.stdout.decode(errors='replace')
    assert proc.returncode == 0, out[-4000:]
    assert expected in out, out[-4000:]
    assert out.count('process has finished cleanly') == 2, out[-4000:]
