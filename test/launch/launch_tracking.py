# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Launch test: launch/tracking.launch.py under the namespace /robot1 converges.

Run by test/test_launch.py with ``launch_test`` (its own process, so the launch_testing
pytest plugin stays out of the main suite).  The shipped launch file starts plant_node and
identifier_node with the shipped config/tracking.yaml; ``extra_params_file`` (written by
test_launch.py, path in TCS_LAUNCH_EXTRA) speeds the plant up 4x.  The test listens on
/robot1/parameters and /robot1/true_parameters and requires every physical parameter within
1 % of the truth once 80 simulated seconds have been identified.
"""

import os
import sys
import unittest

from ament_index_python.packages import get_package_share_directory
import launch
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
import launch_testing
import launch_testing.actions
import launch_testing.asserts
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from listen import converged  # noqa: E402, I100 - this folder, not a package

NS = '/robot1'
SIM_SECONDS = 80.0


@pytest.mark.launch_test
def generate_test_description():
    """Include the shipped launch file with a namespace and the speed-up file."""
    share = get_package_share_directory('tcs_identifier')
    source = PythonLaunchDescriptionSource(os.path.join(share, 'launch', 'tracking.launch.py'))
    include = IncludeLaunchDescription(source, launch_arguments={
        'namespace': NS, 'extra_params_file': os.environ['TCS_LAUNCH_EXTRA']}.items())
    return launch.LaunchDescription([include, launch_testing.actions.ReadyToTest()]), {}


class TestConvergence(unittest.TestCase):
    """The estimates on /robot1/parameters reach the true values."""

    def test_converges_within_one_percent(self, proc_output):
        """Every physical parameter within 1 % after 80 simulated seconds."""
        converged(self, NS, SIM_SECONDS, ('a_x', 'b_x', 'a_y', 'b_y', 'k'), 0.01)


@launch_testing.post_shutdown_test()
class TestShutdown(unittest.TestCase):
    """Both nodes end cleanly when the launch ends."""

    def test_exit_codes(self, proc_info):
        """Exit status 0 (SIGINT from launch) or -2 for both processes."""
        launch_testing.asserts.assertExitCodes(proc_info, allowable_exit_codes=[0, -2])
