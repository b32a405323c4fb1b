# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Read a sample stream from a CSV file or a rosbag2 bag, chosen by the path."""

from __future__ import annotations

import os
from pathlib import Path

from .bagfile import read_bag
from .csvfile import read_csv
from .errors import DataError
from .streams import SampleStream

BAG_SUFFIXES = ('.mcap', '.db3')


def is_bag(path: str | os.PathLike[str]) -> bool:
    """Return True if ``path`` names a bag (a directory, a .mcap or .db3 file), not a CSV file."""
    path = Path(path)
    return path.is_dir() or path.suffix.lower() in BAG_SUFFIXES


def read_data(path: str | os.PathLike[str], topic: str = 'signals') -> SampleStream:
    """
    Read samples from a .csv file, a bag directory, or a .mcap or .db3 file.

    ``topic`` selects the JointState topic of a bag; CSV files ignore it.
    Anything else raises DataError.
    """
    path = Path(path)
    if not path.exists():
        raise DataError(f'{path}: no such file or directory')
    if is_bag(path):
        return read_bag(path, topic)
    if path.suffix.lower() == '.csv':
        return read_csv(path)
    raise DataError(f'{path}: unknown kind of data file (expected a .csv file, '
                    'a rosbag2 bag directory, or a .mcap or .db3 file)')
