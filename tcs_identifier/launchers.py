# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The launch descriptions behind ``launch/*.launch.py`` (one builder, three files).

Every launch file takes the same arguments:

- ``namespace`` (default ``''``): the namespace of both nodes; their topics, services and
  ``tcs/meta`` move with it (``/robot1/signals``, ``/robot1/parameters``, ...);
- ``params_file``: the parameter file of both nodes (default: the shipped one of the
  system, ``share/tcs_identifier/config/<system>.yaml``; keyed ``/**/plant_node:`` and
  ``/**/identifier_node:``, so it applies under any namespace);
- ``extra_params_file`` (default ``''``: none): a further parameter file applied after
  ``params_file``: the signal mapping of a robot (``signal_map.*`` and the other mapping
  parameters of identifier_node, docs/nodes.md) or any override;
- ``signals_topic`` (default ``signals``): the topic identifier_node reads (a remapping);
- ``use_sim_time`` (default ``false``): both nodes take their clock from ``/clock``;
- ``log_level`` (default ``info``);
- ``managed`` (default ``false``): run managed_identifier_node (the lifecycle node) instead,
  configured and activated by the launch file once it is up.

``tracking.launch.py`` and ``corrector.launch.py`` start plant_node and identifier_node
(a simulation of Example 1 or 2); ``identify_robot.launch.py`` starts identifier_node alone,
for a real plant whose signals are already published.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, OpaqueFunction
from launch.actions import RegisterEventHandler
from launch.events import matches_action
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import LifecycleNode, Node
from launch_ros.event_handlers import OnStateTransition
from launch_ros.events.lifecycle import ChangeState
from lifecycle_msgs.msg import Transition

PACKAGE = 'tcs_identifier'


def _share(*parts: str) -> str:
    return os.path.join(get_package_share_directory(PACKAGE), *parts)


def _arguments(system: str):
    return [
        DeclareLaunchArgument('namespace', default_value='',
                              description='namespace of the nodes (e.g. /robot1)'),
        DeclareLaunchArgument('params_file',
                              default_value=_share('config', '%s.yaml' % system),
                              description='parameter file of both nodes'),
        DeclareLaunchArgument('extra_params_file', default_value='',
                              description='a further parameter file (signal mapping, '
                              'overrides), applied after params_file'),
        DeclareLaunchArgument('signals_topic', default_value='signals',
                              description='topic of the samples identifier_node reads'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='take the clock from /clock'),
        DeclareLaunchArgument('log_level', default_value='info',
                              description='log level of the nodes'),
        DeclareLaunchArgument('managed', default_value='false',
                              description='run managed_identifier_node (lifecycle), '
                              'configured and activated by the launch file'),
    ]


def _true(text: str) -> bool:
    return text.strip().lower() in ('true', '1', 'yes')


def _managed(**kwargs):
    """Return managed_identifier_node and the events that configure then activate it."""
    node = LifecycleNode(package=PACKAGE, executable='managed_identifier_node', **kwargs)

    def change(transition):
        return EmitEvent(event=ChangeState(lifecycle_node_matcher=matches_action(node),
                                           transition_id=transition))

    activate = RegisterEventHandler(OnStateTransition(
        target_lifecycle_node=node, goal_state='inactive',
        entities=[change(Transition.TRANSITION_ACTIVATE)]))
    return [activate, node, change(Transition.TRANSITION_CONFIGURE)]


def _nodes(context, with_plant: bool):
    """Return the Node actions for the resolved launch arguments."""
    arg = {name: context.perform_substitution(LaunchConfiguration(name)) for name in (
        'namespace', 'params_file', 'extra_params_file', 'signals_topic', 'use_sim_time',
        'log_level', 'managed')}
    for key in ('params_file', 'extra_params_file'):
        if arg[key] and not os.path.isfile(arg[key]):
            raise RuntimeError('launch argument %s: no such file: %s' % (key, arg[key]))
    files = [f for f in (arg['params_file'], arg['extra_params_file']) if f]
    sim = {'use_sim_time': _true(arg['use_sim_time'])}
    common = {'namespace': arg['namespace'], 'output': 'screen', 'emulate_tty': False,
              'arguments': ['--ros-args', '--log-level', arg['log_level']]}
    ident = {'name': 'identifier_node', 'parameters': files + [sim],
             'remappings': [('signals', arg['signals_topic'])], **common}
    if _true(arg['managed']):
        nodes = _managed(**ident)
    else:
        nodes = [Node(package=PACKAGE, executable='identifier_node', **ident)]
    if with_plant:
        nodes.insert(0, Node(package=PACKAGE, executable='plant_node', name='plant_node',
                             parameters=files + [sim],
                             remappings=[('signals', arg['signals_topic'])], **common))
    return nodes


def simulation(system: str) -> LaunchDescription:
    """Return plant_node and identifier_node for a shipped system (tracking, corrector)."""
    return LaunchDescription(_arguments(system) + [
        OpaqueFunction(function=lambda context: _nodes(context, True))])


def identify_robot(system: str = 'tracking') -> LaunchDescription:
    """Return identifier_node alone, for signals a robot publishes."""
    return LaunchDescription(_arguments(system) + [
        OpaqueFunction(function=lambda context: _nodes(context, False))])
