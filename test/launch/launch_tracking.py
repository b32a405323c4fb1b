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
import time
import unittest

from ament_index_python.packages import get_package_share_directory
import launch
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
import launch_testing
import launch_testing.actions
import launch_testing.asserts
import pytest
import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState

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
        rclpy.init()
        node = rclpy.create_node('launch_test_listener')
        got = {'est': None, 'truth': None}
        latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL)
        node.create_subscription(JointState, NS + '/parameters',
                                 lambda m: got.__setitem__('est', m), 1000)
        node.create_subscription(JointState, NS + '/true_parameters',
                                 lambda m: got.__setitem__('truth', m), latched)
        try:
            end = time.monotonic() + 90.0
            while time.monotonic() < end:
                rclpy.spin_once(node, timeout_sec=0.1)
                est = got['est']
                if est is not None and est.header.stamp.sec >= SIM_SECONDS:
                    break
            est, truth = got['est'], got['truth']
            self.assertIsNotNone(truth, 'no message on %s/true_parameters' % NS)
            self.assertIsNotNone(est, 'no message on %s/parameters' % NS)
            self.assertGreaterEqual(est.header.stamp.sec, SIM_SECONDS)
            final = dict(zip(est.name, est.position))
            true = dict(zip(truth.name, truth.position))
            self.assertEqual(set(final), {'a_x', 'b_x', 'a_y', 'b_y', 'k'})
            errors = {k: abs(final[k] - true[k]) / abs(true[k]) for k in true}
            self.assertLess(max(errors.values()), 0.01, errors)
            print('launch test: t=%d s, relative errors %s' % (est.header.stamp.sec, errors))
        finally:
            node.destroy_node()
            rclpy.shutdown()


@launch_testing.post_shutdown_test()
class TestShutdown(unittest.TestCase):
    """Both nodes end cleanly when the launch ends."""

    def test_exit_codes(self, proc_info):
        """Exit status 0 (SIGINT from launch) or -2 for both processes."""
        launch_testing.asserts.assertExitCodes(proc_info, allowable_exit_codes=[0, -2])
