# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Data files: CSV and rosbag2 readers and writers, signal-name mapping.

Every reader returns a SampleStream; every problem with a file raises a
DataError whose one-line message names the file and the place in it.
"""

from .bagfile import bag_topics, read_bag, write_bag
from .csvfile import read_csv, write_csv
from .dispatch import read_data
from .errors import DataError, PartialDataError
from .streams import SampleStream

__all__ = [
    'DataError',
    'PartialDataError',
    'SampleStream',
    'bag_topics',
    'read_bag',
    'read_csv',
    'read_data',
    'write_bag',
    'write_csv',
]
