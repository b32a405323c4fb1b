# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Errors raised by the data readers and writers."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import TcsError

if TYPE_CHECKING:
    from .streams import SampleStream


class DataError(TcsError):
    """
    Data file cannot be read or written.

    The message is one line and names the file and the place in it
    (``file:line:column`` for CSV, topic and message index for bags).
    """


class PartialDataError(DataError):
    """
    Data stopped early; the samples read before the problem are kept.

    ``stream`` holds every good sample up to the first bad message (it may
    hold a single sample); the message says where reading stopped and why.
    """

    fields = ('stream',)
    stream: SampleStream

    def __init__(self, message: str, stream: SampleStream) -> None:
        """Store the message and the good prefix of the data."""
        super().__init__(message, stream=stream)
