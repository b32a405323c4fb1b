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

import launch
import launch_testing.actions
import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from listen import converged, shipped_launch, shutdown_test  # noqa: E402, I100 - this folder

NS = '/robot3'
SIM_SECONDS = 60.0
NAMES = ('alpha1', 'beta1', 'alpha2', 'mu2', 'beta2', 'alpha01', 'alpha02', 'beta0')


@pytest.mark.launch_test
def generate_test_description():
    """Include the shipped corrector launch file with a namespace and the speed-up file."""
    include = shipped_launch('corrector.launch.py', NS)
    return launch.LaunchDescription([include, launch_testing.actions.ReadyToTest()]), {}


class TestIdentification(unittest.TestCase):
    """The estimates on /robot3/parameters reach the corrector's true values."""

    def test_identifies_within_one_percent(self, proc_output):
        """Every physical parameter within 1 % after 60 simulated seconds (rls)."""
        converged(self, NS, SIM_SECONDS, NAMES, 0.01)


TestShutdown = shutdown_test('Both nodes')
