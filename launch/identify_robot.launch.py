# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""identifier_node alone, pointed at the signals a robot publishes (docs/nodes.md)."""

from tcs_identifier.launchers import identify_robot


def generate_launch_description():
    """Return the launch description (arguments: tcs_identifier.launchers)."""
    return identify_robot()
