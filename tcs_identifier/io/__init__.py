"""tcs_identifier.io."""
