"""Simulate the corrector system and identify it: plant_node, identifier_node (docs/nodes.md)."""

from tcs_identifier.launchers import simulation


def generate_launch_description():
    """Return the launch description (arguments: tcs_identifier.launchers)."""
    return simulation('corrector')
