"""
Conversions between ROS messages and the plain values the core works with.

Time: stamps are kept as integer nanoseconds where they are made (the plant node) and
copied unchanged from a sample to the outputs computed from it (the identifier node).
The identifier integrates with ``stamp_seconds(stamp, origin_sec)``: seconds counted from
a whole second ``origin_sec`` (the first sample's), so wall-clock stamps (about 1.7e9 s)
keep nanosecond resolution in a double.
"""

import array
from typing import Dict, Iterable, Sequence, Tuple

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
import numpy as np
from sensor_msgs.msg import JointState

NS_PER_S = 1_000_000_000

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR
_LEVEL_NAMES = {OK: 'OK', WARN: 'WARN', ERROR: 'ERROR', DiagnosticStatus.STALE: 'STALE'}


def stamp_from_ns(ns: int) -> Time:
    """Return a builtin_interfaces/Time for integer nanoseconds (>= 0)."""
    sec, nanosec = divmod(int(ns), NS_PER_S)
    return Time(sec=sec, nanosec=nanosec)


def stamp_to_ns(stamp: Time) -> int:
    """Return the integer nanoseconds of a stamp."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def stamp_seconds(stamp: Time, origin_sec: int = 0) -> float:
    """Return the stamp in seconds counted from the whole second ``origin_sec``."""
    return (stamp.sec - origin_sec) + stamp.nanosec * 1e-9


def sample_values(msg: JointState) -> Dict[str, float]:
    """Return a JointState's positions by name (a name without a position is left out)."""
    return dict(zip(msg.name, msg.position))


def _doubles(values) -> array.array:
    out = array.array('d')
    out.frombytes(np.ascontiguousarray(values, dtype=float).tobytes())
    return out


class JointStateWriter:
    """
    One reusable JointState with fixed names; :meth:`fill` sets stamp and positions.

    Publishing serialises the message at once, so refilling the same object for the next
    sample is safe and saves building a message per sample.
    """

    def __init__(self, names: Sequence[str]):
        self.names = tuple(names)
        self.msg = JointState()
        self.msg.name = list(self.names)

    def fill(self, stamp: Time, values) -> JointState:
        """Set the stamp (copied) and the positions (in :attr:`names` order)."""
        self.msg.header.stamp.sec = stamp.sec
        self.msg.header.stamp.nanosec = stamp.nanosec
        self.msg.position = _doubles(values)
        return self.msg

    def fill_ns(self, ns: int, values) -> JointState:
        """Set the stamp from integer nanoseconds and the positions."""
        sec, nanosec = divmod(ns, NS_PER_S)
        self.msg.header.stamp.sec = sec
        self.msg.header.stamp.nanosec = nanosec
        self.msg.position = _doubles(values)
        return self.msg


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
