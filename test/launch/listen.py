# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The check the launch tests share: listen to ``<ns>/parameters`` until a stamp, compare.

Imported by the launch test files of this folder (run by ``launch_test`` from
test/test_launch.py, each in a process of its own).
"""

import time

import rclpy
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState


def converged(case, ns, sim_seconds, names, tolerance, wall_timeout=90.0):
    """
    Wait for an estimate stamped at or after ``sim_seconds``; assert it is within tolerance.

    ``case`` is the unittest.TestCase; ``ns`` the namespace of the nodes; ``names`` the
    physical parameters expected on ``<ns>/parameters``; every one must lie within
    ``tolerance`` (relative) of ``<ns>/true_parameters``.  Prints and returns the errors.
    """
    rclpy.init()
    node = rclpy.create_node('launch_test_listener')
    got = {'est': None, 'truth': None}
    latched = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
    node.create_subscription(JointState, ns + '/parameters',
                             lambda m: got.__setitem__('est', m), 1000)
    node.create_subscription(JointState, ns + '/true_parameters',
                             lambda m: got.__setitem__('truth', m), latched)
    try:
        end = time.monotonic() + wall_timeout
        while time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.1)
            est = got['est']
            if est is not None and got['truth'] is not None and (
                    est.header.stamp.sec >= sim_seconds):
                break
        est, truth = got['est'], got['truth']
        case.assertIsNotNone(truth, 'no message on %s/true_parameters' % ns)
        case.assertIsNotNone(est, 'no message on %s/parameters' % ns)
        case.assertGreaterEqual(est.header.stamp.sec, sim_seconds)
        final = dict(zip(est.name, est.position))
        true = dict(zip(truth.name, truth.position))
        case.assertEqual(set(final), set(names))
        errors = {k: abs(final[k] - true[k]) / abs(true[k]) for k in final}
        case.assertLess(max(errors.values()), tolerance, errors)
        print('launch test: t=%d s, relative errors %s' % (est.header.stamp.sec, errors))
        return errors
    finally:
        node.destroy_node()
        rclpy.shutdown()


def shutdown_test(what='Both nodes'):
    """Return the post-shutdown test class: every process ends with status 0 or -2."""
    import unittest

    import launch_testing
    import launch_testing.asserts

    @launch_testing.post_shutdown_test()
    class TestShutdown(unittest.TestCase):
        __doc__ = '%s end cleanly when the launch ends.' % what

        def test_exit_codes(self, proc_info):
            """Exit status 0 (SIGINT from launch) or -2 for every process."""
            launch_testing.asserts.assertExitCodes(proc_info, allowable_exit_codes=[0, -2])

    return TestShutdown


def shipped_launch(name, ns):
    """Return the shipped ``launch/<name>`` under ``ns``, extra_params_file TCS_LAUNCH_EXTRA."""
    import os

    from ament_index_python.packages import get_package_share_directory
    from launch.actions import IncludeLaunchDescription
    from launch.launch_description_sources import PythonLaunchDescriptionSource

    share = get_package_share_directory('tcs_identifier')
    source = PythonLaunchDescriptionSource(os.path.join(share, 'launch', name))
    return IncludeLaunchDescription(source, launch_arguments={
        'namespace': ns, 'extra_params_file': os.environ['TCS_LAUNCH_EXTRA']}.items())
