# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Simulate the corrector system and identify it: plant_node, identifier_node (docs/nodes.md)."""

from tcs_identifier.launchers import simulation


def generate_launch_description():
    """Return the launch description (arguments: tcs_identifier.launchers)."""
    return simulation('corrector')
