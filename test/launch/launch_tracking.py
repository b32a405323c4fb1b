# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Launch test: launch/tracking.launch.py under the namespace /robot1 converges.

Run by test/test_launch.py with ``launch_test`` (its own process, so the launch_testing
pytest plugin stays out of the main suite).  The shipped launch file starts plant_node and
identifier_node with the shipped config/tracking.yaml; ``extra_params_file`` (written by
test_launch.py, path in TCS_LAUNCH_EXTRA) speeds the plant up 8x.  The test listens on
/robot1/parameters and /robot1/true_parameters and requires every physical parameter within
1 % of the truth once 80 simulated seconds have been identified.
"""

import os
import sys
import unittest

import launch
import launch_testing.actions
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from listen import converged, shipped_launch, shutdown_test  # noqa: E402, I100 - this folder

NS = '/robot1'
SIM_SECONDS = 80.0


@pytest.mark.launch_test
def generate_test_description():
    """Include the shipped launch file with a namespace and the speed-up file."""
    include = shipped_launch('tracking.launch.py', NS)
    return launch.LaunchDescription([include, launch_testing.actions.ReadyToTest()]), {}


class TestConvergence(unittest.TestCase):
    """The estimates on /robot1/parameters reach the true values."""

    def test_converges_within_one_percent(self, proc_output):
        """Every physical parameter within 1 % after 80 simulated seconds."""
        converged(self, NS, SIM_SECONDS, ('a_x', 'b_x', 'a_y', 'b_y', 'k'), 0.01)


TestShutdown = shutdown_test('Both nodes')
