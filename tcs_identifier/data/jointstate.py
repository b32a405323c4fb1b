# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Fast CDR coding of sensor_msgs/msg/JointState sample messages.

A bag of samples repeats one message layout: the same frame_id, the same
names and the same number of positions, so everything but the stamp and
the position block is identical from message to message.  The decoder
parses the first message with the rosbags typestore, finds the offsets of
the stamp and of the positions, and reads every message whose significant
layout bytes (padding excluded: rclpy leaves it uninitialized) equal the
first message's with numpy, many messages at a time.  Any other message is
deserialized with the typestore.  The encoder fills copies of one template
message serialized by the typestore.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
import struct
from typing import Any, TYPE_CHECKING

import numpy as np

from .rosbagsapi import get_typestore, SerdeError, Stores

if TYPE_CHECKING:
    from collections.abc import Sequence

    from rosbags.typesys.store import Typestore

JOINT_STATE = 'sensor_msgs/msg/JointState'
STRING = 'std_msgs/msg/String'
#: Offsets of header.stamp.sec and .nanosec (after the 4-byte CDR header).
SEC, NSEC = 4, 8


@lru_cache(maxsize=1)
def typestore() -> Typestore:
    """Get the ROS 2 Jazzy typestore, created on first use."""
    return get_typestore(Stores.ROS2_JAZZY)


_STAMP_LE = struct.Struct('<iI')
_STAMP_BE = struct.Struct('>iI')


def read_stamp(raw: bytes) -> tuple[int, int]:
    """
    Return header.stamp (sec, nanosec) of a serialized message that starts with a Header.

    The one raw stamp read (little- or big-endian CDR, by the encapsulation header).
    """
    return (_STAMP_LE if raw[1] & 1 else _STAMP_BE).unpack_from(raw, SEC)


def deserialize(raw: bytes, msgtype: str) -> tuple[Any, int]:
    """
    Deserialize CDR bytes with the typestore; return the message and its length in bytes.

    rclpy's serialize_message leaves up to 8 bytes after the message, which rclpy reads
    back but the typestore refuses (more than 3): they are accepted here, and the
    length says where the message ends.  Other errors propagate (SerdeError and others).
    """
    store = typestore()
    try:
        return store.deserialize_cdr(raw, msgtype), len(raw)
    except SerdeError as err:
        if 'size mismatch' not in str(err):
            raise
    msgdef = store.get_msgdef(msgtype)
    func = msgdef.deserialize_cdr_le if raw[1] else msgdef.deserialize_cdr_be
    msg, end = func(raw[4:], 0, msgdef.cls, store)
    return msg, 4 + end


class BadMessage(Exception):
    """A message that cannot be used; the text says why."""


@dataclass(frozen=True)
class Layout:
    """Where stamp and positions sit in messages shaped like a first message."""

    length: int
    position: int
    count: int
    significant: np.ndarray
    template: np.ndarray


def _align(offset: int, size: int) -> int:
    """Align a buffer offset to ``size`` bytes, counted after the CDR header."""
    return 4 + -(-(offset - 4) // size) * size


def find_layout(raw: bytes) -> tuple[Layout, tuple[str, ...]] | None:
    """Return the layout of a little-endian JointState message and its names."""
    if raw[:2] != b'\x00\x01':
        return None
    u32 = struct.Struct('<I').unpack_from
    keep = [0, 1]
    try:
        pos = 12
        size, = u32(raw, pos)
        keep.extend(range(pos, pos + 4 + size))
        pos += 4 + size
        pos = _align(pos, 4)
        count, = u32(raw, pos)
        keep.extend(range(pos, pos + 4))
        pos += 4
        names = []
        for _ in range(count):
            pos = _align(pos, 4)
            size, = u32(raw, pos)
            keep.extend(range(pos, pos + 4 + size))
            names.append(raw[pos + 4:pos + 3 + size].decode())
            pos += 4 + size
        pos = _align(pos, 4)
        count, = u32(raw, pos)
        keep.extend(range(pos, pos + 4))
        pos += 4
        if count:
            pos = _align(pos, 8)
    except (struct.error, UnicodeDecodeError):
        return None
    if pos + 8 * count > len(raw):
        return None
    template = np.frombuffer(raw, np.uint8)
    layout = Layout(len(raw), pos, count, np.array(keep, dtype=np.intp), template)
    return layout, tuple(names)


class Decoder:
    """
    Decode JointState messages of one topic into stamps and positions.

    All messages must carry the names of the first one.  ``decode`` may be
    called on consecutive batches; it stops at the first unusable message.
    """

    def __init__(self, fast: bool = True) -> None:
        """Create a decoder; ``fast=False`` deserializes every message with the typestore."""
        self.fast = fast
        self.names: tuple[str, ...] | None = None
        self.layout: Layout | None = None
        self.store = typestore()

    def _full(self, raw: bytes) -> tuple[int, int, tuple[str, ...], np.ndarray]:
        """Deserialize one message with the typestore."""
        try:
            msg = self._deserialize(raw)
            names = tuple(msg.name)
            position = np.asarray(msg.position, dtype=np.float64)
            stamp = msg.header.stamp
            sec, nsec = int(stamp.sec), int(stamp.nanosec)
        except Exception as err:  # noqa: B902 - any failure means the bytes are bad
            text = ' '.join(str(err).split())
            raise BadMessage(f'cannot be deserialized as {JOINT_STATE} '
                             f'({type(err).__name__}: {text})') from None
        if not names:
            raise BadMessage('has no joint names')
        if len(set(names)) != len(names):
            raise BadMessage(f'has duplicate names {list(names)}')
        if self.names is not None and names != self.names:
            raise BadMessage(describe_names(names, self.names))
        if len(position) != len(names):
            raise BadMessage(f'has {len(names)} names but {len(position)} positions')
        return sec, nsec, names, position

    def _deserialize(self, raw: bytes) -> Any:
        """Deserialize with the typestore, accepting trailing bytes (:func:`deserialize`)."""
        return deserialize(raw, JOINT_STATE)[0]

    def _start(self, raw: bytes) -> None:
        _, _, names, position = self._full(raw)
        self.names = names
        if not self.fast:
            return
        found = find_layout(raw)
        if found and found[1] == names:
            layout = found[0]
            block = raw[layout.position:layout.position + 8 * layout.count]
            if block == position.astype('<f8').tobytes():
                self.layout = layout

    def decode(self, raws: Sequence[bytes]
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[int, str] | None]:
        """
        Decode a batch of raw messages.

        Returns stamps (sec and nanosec, int64), positions (k x names) for the
        first k good messages, and ``(k, reason)`` if message k of the batch
        is unusable, else None.
        """
        none = np.zeros(0, np.int64)
        if not raws:
            return none, none, np.zeros((0, len(self.names or ()))), None
        if self.names is None:
            try:
                self._start(raws[0])
            except BadMessage as err:
                return none, none, np.zeros((0, 0)), (0, str(err))
        assert self.names is not None
        size = len(raws)
        sec = np.zeros(size, np.int64)
        nsec = np.zeros(size, np.int64)
        values = np.zeros((size, len(self.names)))
        done = np.zeros(size, bool)
        if self.layout:
            self._vectorized(raws, sec, nsec, values, done)
        failure = None
        for i in np.flatnonzero(~done):
            try:
                sec[i], nsec[i], _, values[i] = self._one(raws[i])
            except BadMessage as err:
                failure = (int(i), str(err))
                break
        end = size if failure is None else failure[0]
        return sec[:end], nsec[:end], values[:end], failure

    def decode_rows(self, rows: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, tuple[int, str] | None]:
        """
        Decode equal-sized raw messages given as the rows of a uint8 array.

        The same result as :meth:`decode` on ``[bytes(r) for r in rows]``, without making
        a bytes object per message when the rows have the first message's layout.
        """
        if self.names is None or self.layout is None or rows.shape[1] != self.layout.length:
            if self.names is None and len(rows):
                first = self.decode([rows[0].tobytes()])
                if first[3] is not None:
                    return first
                rest = self.decode_rows(rows[1:])
                return (np.concatenate([first[0], rest[0]]), np.concatenate([first[1], rest[1]]),
                        np.concatenate([first[2], rest[2]]),
                        None if rest[3] is None else (rest[3][0] + 1, rest[3][1]))
            return self.decode([r.tobytes() for r in rows])
        layout = self.layout
        cols = layout.significant
        match = (rows[:, cols] == layout.template[cols]).all(axis=1)
        if not match.all():
            return self.decode([r.tobytes() for r in rows])
        sec = rows[:, SEC:SEC + 4].copy().view('<i4').ravel().astype(np.int64)
        nsec = rows[:, NSEC:NSEC + 4].copy().view('<u4').ravel().astype(np.int64)
        block = rows[:, layout.position:layout.position + 8 * layout.count]
        values = block.copy().view('<f8').reshape(len(rows), layout.count)
        return sec, nsec, values.astype(np.float64), None

    def _vectorized(self, raws: Sequence[bytes], sec: np.ndarray, nsec: np.ndarray,
                    values: np.ndarray, done: np.ndarray) -> None:
        """Decode the messages of exactly the first message's layout with numpy."""
        layout = self.layout
        assert layout is not None
        lengths = np.fromiter(map(len, raws), np.int64, len(raws))
        same = np.flatnonzero(lengths == layout.length)
        if not same.size:
            return
        chunk = raws if same.size == len(raws) else [raws[i] for i in same]
        buf = b''.join(chunk)
        rows = np.frombuffer(buf, np.uint8).reshape(len(chunk), layout.length)
        cols = layout.significant
        match = (rows[:, cols] == layout.template[cols]).all(axis=1)
        good = same[match]
        step = layout.length
        view = np.ndarray((len(chunk),), '<i4', buf, SEC, (step,))
        sec[good] = view[match]
        view = np.ndarray((len(chunk),), '<u4', buf, NSEC, (step,))
        nsec[good] = view[match]
        block = np.ndarray((len(chunk), layout.count), '<f8', buf, layout.position, (step, 8))
        values[good] = block[match]
        done[good] = True

    def _one(self, raw: bytes) -> tuple[int, int, tuple[str, ...], np.ndarray]:
        """Decode one message, by its layout bytes if they match, else fully."""
        layout = self.layout
        if layout and len(raw) >= layout.position + 8 * layout.count:
            head = np.frombuffer(raw, np.uint8, layout.position)
            cols = layout.significant
            if (head[cols] == layout.template[cols]).all():
                sec, nsec = read_stamp(raw)
                position = np.frombuffer(raw, '<f8', layout.count, layout.position)
                return sec, nsec, self.names or (), position
        return self._full(raw)


def describe_names(names: Sequence[str], expected: Sequence[str]) -> str:
    """Say how a message's names differ from the expected names."""
    missing = [x for x in expected if x not in names]
    extra = [x for x in names if x not in expected]
    parts = []
    if missing:
        parts.append(f'missing {", ".join(map(repr, missing))}')
    if extra:
        parts.append(f'extra {", ".join(map(repr, extra))}')
    how = '; '.join(parts) or 'same names in another order'
    return f'has names {list(names)} instead of {list(expected)} ({how})'


#: Nanoseconds per second.
NS_PER_S = 1_000_000_000


def stamp_ns(sec: Any, nanosec: Any) -> Any:
    """
    Return header.stamp (sec, nanosec) as integer nanoseconds: the one conversion.

    Works on Python ints (a live sample) and on int64 arrays (a batch from a bag).
    """
    return sec * NS_PER_S + nanosec


def split_ns(stamps: Any) -> tuple[Any, Any]:
    """Return integer nanoseconds as (sec, nanosec), the inverse of :func:`stamp_ns`."""
    return divmod(stamps, NS_PER_S)


def seconds_to_ns(t: np.ndarray) -> np.ndarray:
    """Return stamps in seconds as integer nanoseconds (rounded; as :func:`split_stamps`)."""
    sec, nsec = split_stamps(np.asarray(t, dtype=np.float64))
    return stamp_ns(sec, nsec)


def split_stamps(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split stamps in seconds into whole seconds and nanoseconds (rounded)."""
    sec = np.floor(t)
    nsec = np.rint((t - sec) * 1e9).astype(np.int64)
    sec = sec.astype(np.int64)
    carry = nsec >= 1_000_000_000
    sec[carry] += 1
    nsec[carry] -= 1_000_000_000
    return sec, nsec


def encode(names: Sequence[str], sec: np.ndarray, nsec: np.ndarray,
           values: np.ndarray, velocity: np.ndarray | None = None,
           effort: np.ndarray | None = None) -> list[bytes]:
    """
    Serialize samples as JointState messages (frame_id '').

    Without ``velocity`` and ``effort`` those are empty; with them (each shaped like
    ``values``) they are filled row by row (the identifier's outputs: std and trust flag).
    """
    if velocity is not None or effort is not None:
        return _encode_marked(names, sec, nsec, values, velocity, effort)
    store = typestore()
    types = store.types
    template = types[JOINT_STATE](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=0, nanosec=0), frame_id=''),
        name=list(names),
        position=np.zeros(len(names)),
        velocity=np.zeros(0),
        effort=np.zeros(0),
    )
    raw = bytes(store.serialize_cdr(template, JOINT_STATE))
    found = find_layout(raw)
    assert found and found[1] == tuple(names), 'typestore JointState layout not understood'
    layout = found[0]
    size, step = len(sec), layout.length
    rows = np.tile(layout.template, (size, 1))
    buf = rows.data
    np.ndarray((size,), '<i4', buf, SEC, (step,))[:] = sec
    np.ndarray((size,), '<u4', buf, NSEC, (step,))[:] = nsec
    np.ndarray((size, layout.count), '<f8', buf, layout.position, (step, 8))[:] = values
    data = rows.tobytes()
    return [data[i:i + step] for i in range(0, size * step, step)]


_MARKS = (1.234567890123e300, 2.345678901234e300, 3.456789012345e300)


def _encode_marked(names: Sequence[str], sec: np.ndarray, nsec: np.ndarray,
                   values: np.ndarray, velocity: np.ndarray | None,
                   effort: np.ndarray | None) -> list[bytes]:
    """:func:`encode` with velocity and effort of the same length as position."""
    store = typestore()
    types = store.types
    n, size = len(names), len(sec)
    arrays = [np.asarray(a, dtype=np.float64).reshape(size, n) if a is not None else
              np.full((size, n), np.nan) for a in (values, velocity, effort)]
    marks = [base + np.arange(n, dtype=np.float64) for base in _MARKS]
    template = types[JOINT_STATE](
        header=types['std_msgs/msg/Header'](
            stamp=types['builtin_interfaces/msg/Time'](sec=0, nanosec=0), frame_id=''),
        name=list(names), position=marks[0], velocity=marks[1], effort=marks[2])
    raw = bytes(store.serialize_cdr(template, JOINT_STATE))
    step = len(raw)
    rows = np.tile(np.frombuffer(raw, np.uint8), (size, 1))
    buf = rows.data
    np.ndarray((size,), '<i4', buf, SEC, (step,))[:] = sec
    np.ndarray((size,), '<u4', buf, NSEC, (step,))[:] = nsec
    if n:
        for mark, column in zip(marks, arrays):
            at = raw.find(mark.astype('<f8').tobytes())
            assert at > 0 and raw.find(mark.astype('<f8').tobytes(), at + 1) < 0
            np.ndarray((size, n), '<f8', buf, at, (step, 8))[:] = column
    data = rows.tobytes()
    return [data[i:i + step] for i in range(0, size * step, step)]
