"""Errors raised by the data readers and writers."""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from .streams import SampleStream


class DataError(Exception):
    """
    Data file cannot be read or written.

    The message is one line and names the file and the place in it
    (``file:line:column`` for CSV, topic and message index for bags).
    """

    def __init__(self, message: str) -> None:
        """Store the message, folded onto one line."""
        super().__init__(' '.join(str(message).splitlines()))


class PartialDataError(DataError):
    """
    Data stopped early; the samples read before the problem are kept.

    ``stream`` holds every good sample up to the first bad message (it may
    hold a single sample); the message says where reading stopped and why.
    """

    def __init__(self, message: str, stream: SampleStream) -> None:
        """Store the message and the good prefix of the data."""
        super().__init__(message)
        self.stream = stream
