# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Launch test: launch/corrector.launch.py identifies Example 2 (the corrector).

Run by test/test_launch.py with ``launch_test``.  The shipped launch file starts plant_node
and identifier_node with the shipped config/corrector.yaml; ``extra_params_file`` (path in
TCS_LAUNCH_EXTRA, written by test_launch.py) runs the plant 10x faster and switches the
identifier to the ``rls`` law: the shipped gradient law needs hundreds of simulated seconds
on this system (docs/laws.md: 877 s to 1 %), rls about 1.4 s.  Every physical parameter
must be within 1 % of the truth once 60 simulated seconds have been identified.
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

NS = '/robot3'
SIM_SECONDS = 60.0
NAMES = ('alpha1', 'beta1', 'alpha2', 'mu2', 'beta2', 'alpha01', 'alpha02', 'beta0')


@pytest.mark.launch_test
def generate_test_description():
    """Include the shipped corrector launch file with a namespace and the speed-up file."""
    share = get_package_share_directory('tcs_identifier')
    source = PythonLaunchDescriptionSource(os.path.join(share, 'launch',
                                                        'corrector.launch.py'))
    include = IncludeLaunchDescription(source, launch_arguments={
        'namespace': NS, 'extra_params_file': os.environ['TCS_LAUNCH_EXTRA']}.items())
    return launch.LaunchDescription([include, launch_testing.actions.ReadyToTest()]), {}


class TestIdentification(unittest.TestCase):
    """The estimates on /robot3/parameters reach the corrector's true values."""

    def test_identifies_within_one_percent(self, proc_output):
        """Every physical parameter within 1 % after 60 simulated seconds (rls)."""
        converged(self, NS, SIM_SECONDS, NAMES, 0.01)


@launch_testing.post_shutdown_test()
class TestShutdown(unittest.TestCase):
    """Both nodes end cleanly when the launch ends."""

    def test_exit_codes(self, proc_info):
        """Exit status 0 (SIGINT from launch) or -2 for both processes."""
        launch_testing.asserts.assertExitCodes(proc_info, allowable_exit_codes=[0, -2])
