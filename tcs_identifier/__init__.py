# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""tcs_identifier: adaptive identification of two-channel and interconnected control systems."""

__version__ = '0.1.0'
