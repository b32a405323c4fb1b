"""tcs_identifier: adaptive identification of two-channel and interconnected control systems."""

__version__ = '0.1.0'
