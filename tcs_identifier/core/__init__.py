# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
ROS-free numeric core: signals, plants, filters, expressions, models, laws, identifier.

Nothing in this package imports rclpy or reads files in a ROS-specific format.
"""
