# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Launch test: launch/identify_robot.launch.py identifies a "robot" publishing two topics.

Run by test/test_launch.py with ``launch_test``.  The robot is plant_node (tracking, Example
1) under /robot2, started by this test, publishing its commands on ``cmd`` and its joint
states on ``joint_states`` (parameter ``topics``), as a real robot would; the shipped
identify_robot.launch.py starts identifier_node alone under /robot2 with the shipped
config/tracking.yaml and, as ``extra_params_file``, the file TCS_LAUNCH_EXTRA (written by
test_launch.py: the plant's speed-up and the identifier's signal mapping onto the two
topics, master ``joint_states``, law ``rls``).  Every physical parameter must be within 1 %
of the truth once 30 simulated seconds have been identified.
"""

import os
import sys
import unittest

from ament_index_python.packages import get_package_share_directory
import launch
from launch_ros.actions import Node
import launch_testing.actions
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from listen import converged, shipped_launch, shutdown_test  # noqa: E402, I100 - this folder

NS = '/robot2'
SIM_SECONDS = 30.0


@pytest.mark.launch_test
def generate_test_description():
    """Start the robot (plant_node on two topics) and the shipped identify_robot launch file."""
    share = get_package_share_directory('tcs_identifier')
    extra = os.environ['TCS_LAUNCH_EXTRA']
    robot = Node(package='tcs_identifier', executable='plant_node', name='plant_node',
                 namespace=NS, output='screen',
                 parameters=[os.path.join(share, 'config', 'tracking.yaml'), extra])
    include = shipped_launch('identify_robot.launch.py', NS)
    return launch.LaunchDescription([robot, include, launch_testing.actions.ReadyToTest()]), {}


class TestIdentification(unittest.TestCase):
    """The estimates on /robot2/parameters reach the robot's true values."""

    def test_identifies_within_one_percent(self, proc_output):
        """Every physical parameter within 1 % after 30 simulated seconds (rls)."""
        converged(self, NS, SIM_SECONDS, ('a_x', 'b_x', 'a_y', 'b_y', 'k'), 0.01)


TestShutdown = shutdown_test('The robot and identifier_node')
