"""tcs_identifier.nodes."""
