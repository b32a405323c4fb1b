"""tcs_identifier.cli."""
