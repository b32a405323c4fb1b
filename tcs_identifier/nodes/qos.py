# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Quality-of-service profiles of the nodes' topics, in one place.

Samples on ``signals`` are RELIABLE with a deep queue by default, so that 1 kHz loses
nothing while the subscriber is briefly busy; ``sensor_data`` selects rclpy's
``qos_profile_sensor_data`` (BEST_EFFORT) with the same depth.  Outputs are RELIABLE.
``true_parameters`` is TRANSIENT_LOCAL, so a late subscriber still gets the last value.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.qos import qos_profile_sensor_data

SAMPLE_PROFILES = ('reliable', 'sensor_data')
DEFAULT_SAMPLE_DEPTH = 1000
OUTPUT_DEPTH = 100


def sample_qos(profile: str = 'reliable', depth: int = DEFAULT_SAMPLE_DEPTH) -> QoSProfile:
    """Return the QoS of the sample topic: 'reliable' or 'sensor_data', keeping ``depth``."""
    if profile == 'sensor_data':
        return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                          reliability=qos_profile_sensor_data.reliability,
                          durability=qos_profile_sensor_data.durability)
    if profile != 'reliable':
        raise ValueError("QoS profile must be one of %s, got '%s'"
                         % (', '.join(SAMPLE_PROFILES), profile))
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def output_qos(depth: int = OUTPUT_DEPTH) -> QoSProfile:
    """Return the QoS of estimates, parameters, prediction errors and diagnostics."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def latched_qos() -> QoSProfile:
    """Return a RELIABLE, TRANSIENT_LOCAL depth-1 profile (the last value for late joiners)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)
