# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Conversions between ROS messages and the plain values the core works with.

Time: stamps are kept as integer nanoseconds where they are made (the plant node) and
copied unchanged from a sample to the outputs computed from it (the identifier node).
Stamps become integer ns in one place (:func:`tcs_identifier.data.jointstate.stamp_ns`)
and seconds for the identifier in another (:mod:`tcs_identifier.core.session`: seconds
from a whole second, so wall-clock stamps keep nanosecond resolution in a double).
"""

import struct
from typing import Dict, Iterable, List, Optional, Sequence, Tuple, Union

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from tcs_identifier.data.jointstate import find_layout, NS_PER_S, read_stamp, split_ns

__all__ = ['diagnostic_status', 'ERROR', 'JointStateWriter', 'key_values', 'level_name',
           'NS_PER_S', 'OK', 'RawSampleReader', 'SignalMap', 'stamp_from_ns', 'status_values',
           'WARN']

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR
_LEVEL_NAMES = {OK: 'OK', WARN: 'WARN', ERROR: 'ERROR', DiagnosticStatus.STALE: 'STALE'}


def stamp_from_ns(ns: int) -> Time:
    """Return a builtin_interfaces/Time for integer nanoseconds (>= 0)."""
    sec, nanosec = split_ns(int(ns))
    return Time(sec=sec, nanosec=nanosec)


class SignalMap:
    """
    Read a JointState as values keyed by model signal names.

    ``mapping`` maps each model signal to the JointState name that carries it (a user's
    plant may call ``y`` ``pitch``); names not mapped are taken as they are.
    """

    def __init__(self, signals: Sequence[str], mapping: Dict[str, str]):
        self.signals = tuple(signals)
        self.mapping = {s: mapping.get(s, s) for s in self.signals}
        self.identity = all(k == v for k, v in self.mapping.items())

    def values(self, msg: JointState) -> Dict[str, float]:
        """Return the sample's values by model signal name (missing ones left out)."""
        by_name = dict(zip(msg.name, msg.position))
        if self.identity:
            return by_name
        return {s: by_name[n] for s, n in self.mapping.items() if n in by_name}

    def describe(self) -> str:
        """Return 'y <- pitch, ...' for the signals that are renamed (or 'identity')."""
        moved = ['%s <- %s' % (s, n) for s, n in self.mapping.items() if s != n]
        return ', '.join(moved) if moved else 'identity'


class RawSampleReader:
    """
    Read stamp and model signal values from a serialized JointState (a raw subscription).

    The first message of a layout (frame_id, names, number of positions) is deserialized
    with rclpy; its layout bytes are remembered (``tcs_identifier.data.jointstate``), and
    every later message with the same layout bytes is read straight from the CDR buffer:
    the stamp and the positions the :class:`SignalMap` needs, nothing else.  Any other
    message (new names, other order, big-endian) is deserialized again, so the values are
    always those of ``SignalMap.values(deserialize_message(raw))``.
    """

    def __init__(self, signal_map: SignalMap):
        self.signal_map = signal_map
        self._runs: Tuple[Tuple[int, int], ...] = ()
        self._template = b''
        self._end = -1
        self._pos_struct: Optional[struct.Struct] = None
        self._position = 0
        self._index: Tuple[int, ...] = ()
        #: header.frame_id of the last deserialized message (the fast path keeps its layout).
        self.frame_id = ''

    def read(self, raw: bytes) -> Tuple[int, int, Union[List[float], Dict[str, float]],
                                        Optional[JointState]]:
        """
        Return (sec, nanosec, values, message) of one serialized sample.

        ``values`` is a list in ``signal_map.signals`` order when every signal is there,
        else the mapping of the ones that are; ``message`` is the deserialized JointState
        when the bytes were deserialized (None on the fast path).
        """
        if 0 <= self._end <= len(raw) and self._same_layout(raw):
            sec, nanosec = read_stamp(raw)
            pos = self._pos_struct.unpack_from(raw, self._position)
            return sec, nanosec, [pos[i] for i in self._index], None
        msg = deserialize_message(raw, JointState)
        self.frame_id = msg.header.frame_id
        self._learn(raw, msg)
        stamp = msg.header.stamp
        return stamp.sec, stamp.nanosec, self.signal_map.values(msg), msg

    def _same_layout(self, raw: bytes) -> bool:
        """Return True if the layout bytes (padding excluded) equal the remembered ones."""
        template = self._template
        for a, b in self._runs:
            if raw[a:b] != template[a:b]:
                return False
        return True

    def _learn(self, raw: bytes, msg: JointState) -> None:
        """Remember this message's layout if its positions carry every signal."""
        self._end = -1
        found = find_layout(raw)
        names = tuple(msg.name)
        if found is None or found[1] != names or found[0].count != len(msg.position):
            return
        if len(set(names)) != len(names):
            return      # duplicate names: always deserialized, and refused by the node
        layout = found[0]
        column = {n: i for i, n in enumerate(names)}
        try:
            index = tuple(column[n] for n in self.signal_map.mapping.values())
        except KeyError:
            return
        keep = np.zeros(layout.position, bool)
        keep[layout.significant] = True
        edges = np.flatnonzero(np.diff(np.concatenate([[0], keep.view(np.int8), [0]])))
        self._runs = tuple((int(a), int(b)) for a, b in zip(edges[::2], edges[1::2]))
        self._template = bytes(raw[:layout.position])
        self._position = layout.position
        self._pos_struct = struct.Struct('<%dd' % layout.count)
        self._index = index
        self._end = layout.position + 8 * layout.count


class JointStateWriter:
    """
    JointStates with fixed names, built as serialized bytes for ``publish``.

    The message is serialized once with marker values; :meth:`fill_sec` and :meth:`fill_ns`
    then only overwrite the stamp and the arrays in a copy of those bytes, which rclpy
    publishes as they are (about three times cheaper than converting a message object).
    Subscribers receive an ordinary JointState.  With ``marked`` the message also carries
    ``velocity`` and ``effort`` of the same length as ``position`` (the identifier's
    outputs: standard deviation and trust flag per value, :func:`.core.outputs.marks`).
    """

    def __init__(self, names: Sequence[str], frame_id: str = '', marked: bool = False):
        self.names = tuple(names)
        self.frame_id = frame_id
        self.marked = bool(marked)
        n = len(self.names)
        probe = JointState()
        probe.name = list(self.names)
        probe.header.frame_id = frame_id
        probe.header.stamp.sec = _SEC_MARK
        probe.header.stamp.nanosec = _NSEC_MARK
        arrays = [[base + i for i in range(n)] for base in
                  ((_POS_MARK, _VEL_MARK, _EFF_MARK) if self.marked else (_POS_MARK,))]
        probe.position = arrays[0]
        if self.marked:
            probe.velocity, probe.effort = arrays[1], arrays[2]
        raw = serialize_message(probe)
        order = '<' if raw[1] & 1 else '>'
        self._stamp_fmt = order + 'iI'
        self._pos_dtype = np.dtype(order + 'f8')
        self._stamp_at = _unique(raw, struct.pack(self._stamp_fmt, _SEC_MARK, _NSEC_MARK))
        self._spans = tuple(
            (at, at + 8 * n) for at in
            ((_unique(raw, np.asarray(a, dtype=self._pos_dtype).tobytes()) if n else 0)
             for a in arrays))
        self._template = bytearray(raw)

    def set_marks(self, std, trusted) -> None:
        """
        Set ``velocity`` and ``effort`` of a ``marked`` writer for every later message.

        They change only when the trust verdict is evaluated again, so they are written
        into the template once, not per message.
        """
        buf = self._template
        for (a, b), arr in zip(self._spans[1:], (std, trusted)):
            buf[a:b] = np.asarray(arr, dtype=self._pos_dtype).tobytes()

    def fill_ns(self, ns: int, values) -> bytes:
        """Return the serialized message with a stamp in integer nanoseconds."""
        sec, nanosec = split_ns(ns)
        return self.fill_sec(sec, nanosec, values)

    def fill_sec(self, sec: int, nanosec: int, values) -> bytes:
        """Return the serialized message with the stamp ``sec``, ``nanosec``."""
        buf = self._template
        struct.pack_into(self._stamp_fmt, buf, self._stamp_at, sec, nanosec)
        a, b = self._spans[0]
        buf[a:b] = np.asarray(values, dtype=self._pos_dtype).tobytes()
        return bytes(buf)


_SEC_MARK = 0x5A3C6E11
_NSEC_MARK = 0x2B4D6F13
_POS_MARK = 1.234567890123e300
_VEL_MARK = 2.345678901234e300
_EFF_MARK = 3.456789012345e300


def _unique(raw: bytes, pattern: bytes) -> int:
    at = raw.find(pattern)
    if at < 0 or raw.find(pattern, at + 1) >= 0:
        raise RuntimeError('cannot locate a field in a serialized JointState')
    return at


def key_values(pairs: Iterable[Tuple[str, object]]) -> list:
    """Return diagnostic KeyValues; floats are written with 6 significant digits."""
    out = []
    for key, value in pairs:
        if isinstance(value, bool):
            text = 'true' if value else 'false'
        elif isinstance(value, float):
            text = '%.6g' % value
        else:
            text = str(value)
        out.append(KeyValue(key=str(key), value=text))
    return out


def diagnostic_status(name: str, level: bytes, message: str, hardware_id: str,
                      pairs: Iterable[Tuple[str, object]]) -> DiagnosticStatus:
    """Return a DiagnosticStatus (``level`` is one of OK, WARN, ERROR: bytes in rclpy)."""
    return DiagnosticStatus(level=level, name=name, message=message, hardware_id=hardware_id,
                            values=key_values(pairs))


def level_name(level: bytes) -> str:
    """Return 'OK', 'WARN', 'ERROR' or 'STALE' for a DiagnosticStatus level."""
    return _LEVEL_NAMES.get(level, repr(level))


def status_values(status: DiagnosticStatus) -> Dict[str, str]:
    """Return a DiagnosticStatus's key-values as a dict."""
    return {kv.key: kv.value for kv in status.values}
