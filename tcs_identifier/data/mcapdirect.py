# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Direct read of intact MCAP sample bags: one pass over the file, messages as arrays.

rosbags iterates over an MCAP file message by message (a few microseconds each).  A sample
bag repeats one message size, so inside a chunk its message records follow each other at a
fixed stride: this module finds the chunks (walking the few top-level records, following
the MCAP specification), checks that a chunk's records are exactly such a run, and takes
the messages of a run as rows of one numpy array.  Any chunk that is not a uniform run is
walked record by record.  It is used only for bags rosbags opened without complaint (the
index is intact) and only when every message it finds is in recording order; otherwise the
caller reads through rosbags.  A damaged file raises :class:`~.mcapscan.Damage`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import struct
from typing import TYPE_CHECKING

import numpy as np

from .mcapscan import CHANNEL, CHUNK, Damage, decompress, MAGIC, MESSAGE

if TYPE_CHECKING:
    from collections.abc import Collection

__all__ = ['Run', 'read_direct']

_U64 = struct.Struct('<Q')
_U32 = struct.Struct('<I')
_MSG_HEAD = struct.Struct('<HIQQ')
#: Bytes of a message record before its data: opcode, length, channel, sequence, two times.
_HEAD = 1 + 8 + 22


@dataclass
class Run:
    """Messages of one topic in recording order: times (ns), and rows or a list of bytes."""

    topic: str
    times: np.ndarray
    rows: np.ndarray | None = None
    raws: list[bytes] = field(default_factory=list)

    def __len__(self) -> int:
        """Return the number of messages."""
        return len(self.times)


def _string(buf: memoryview, pos: int) -> tuple[str, int]:
    size, = _U32.unpack_from(buf, pos)
    return bytes(buf[pos + 4:pos + 4 + size]).decode(), pos + 4 + size


class _Reader:
    """Collect the runs of the wanted topics from a sequence of MCAP record buffers."""

    def __init__(self, topics: Collection[str]) -> None:
        self.topics = set(topics)
        self.channels: dict[int, str] = {}
        self.runs: list[Run] = []

    def records(self, buf: memoryview, pos: int, end: int, top: bool) -> None:
        """Walk records from ``pos`` to ``end`` (chunks are entered at the top level)."""
        while pos < end:
            if pos + 9 > end:
                raise Damage(f'truncated record header at byte {pos}')
            op = buf[pos]
            size, = _U64.unpack_from(buf, pos + 1)
            body = pos + 9
            if body + size > end:
                raise Damage(f'record at byte {pos} is cut off')
            if op == CHANNEL:
                key, _ = struct.unpack_from('<HH', buf, body)
                self.channels[key] = _string(buf, body + 4)[0]
            elif op == MESSAGE:
                if not top and self._uniform(buf, pos, end):
                    return
                self._one(buf, body, body + size)
            elif op == CHUNK and top:
                self._chunk(buf, body)
            pos = body + size

    def _one(self, buf: memoryview, body: int, end: int) -> None:
        channel, _, log_time, _ = _MSG_HEAD.unpack_from(buf, body)
        topic = self.channels.get(channel)
        if topic is None:
            raise Damage(f'message on unknown channel {channel}')
        if topic in self.topics:
            self.runs.append(Run(topic, np.array([log_time], np.int64),
                                 raws=[bytes(buf[body + 22:end])]))

    def _uniform(self, buf: memoryview, pos: int, end: int) -> bool:
        """Take the records from ``pos`` to ``end`` as one run if they are equal-sized messages."""
        size, = _U64.unpack_from(buf, pos + 1)
        stride = 9 + size
        count, rest = divmod(end - pos, stride)
        if rest or size < 22:
            return False
        data = np.frombuffer(buf, np.uint8, count * stride, pos).reshape(count, stride)
        if not (data[:, 0] == MESSAGE).all():
            return False
        lengths = data[:, 1:9].copy().view('<u8').ravel()
        channels = data[:, 9:11].copy().view('<u2').ravel()
        if not ((lengths == size).all() and (channels == channels[0]).all()):
            return False
        topic = self.channels.get(int(channels[0]))
        if topic is None:
            raise Damage(f'message on unknown channel {int(channels[0])}')
        if topic in self.topics:
            times = data[:, 15:23].copy().view('<u8').ravel().astype(np.int64)
            self.runs.append(Run(topic, times, rows=np.ascontiguousarray(data[:, _HEAD:])))
        return True

    def _chunk(self, buf: memoryview, body: int) -> None:
        size, = _U64.unpack_from(buf, body + 16)
        compression, pos = _string(buf, body + 28)
        length, = _U64.unpack_from(buf, pos)
        pos += 8
        if compression:
            inner = memoryview(decompress(bytes(buf[pos:pos + length]), compression, size))
            self.records(inner, 0, len(inner), top=False)
        else:
            self.records(buf, pos, pos + length, top=False)


def read_direct(paths: list[Path], topics: Collection[str]) -> list[Run] | None:
    """
    Return the messages of ``topics`` in the MCAP files ``paths``, in recording order.

    Returns None when the messages are not in recording order within a topic (the caller
    then reads through rosbags, which merges them).  Raises Damage for a damaged file.
    """
    reader = _Reader(topics)
    for path in paths:
        data = memoryview(path.read_bytes())
        if bytes(data[:8]) != MAGIC or bytes(data[-8:]) != MAGIC:
            raise Damage(f'{path}: not an intact MCAP file')
        reader.records(data, 8, len(data) - 8, top=True)
    last: dict[str, int] = {}
    for run in reader.runs:
        if not len(run):
            continue
        if run.topic in last and run.times[0] < last[run.topic]:
            return None
        if len(run) > 1 and (np.diff(run.times) < 0).any():
            return None
        last[run.topic] = int(run.times[-1])
    return reader.runs
