# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Where each model signal comes from: (topic, message type, field), checked and read.

A :class:`Source` names one model signal's topic, message type and field:

- ``sensor_msgs/msg/JointState``: the field is a joint name, optionally with
  ``.position`` (the default), ``.velocity`` or ``.effort`` (``pan``, ``pan.velocity``);
- any other type: a path of attributes to a float or integer, such as ``point.x`` of
  ``geometry_msgs/msg/PointStamped`` or ``vector.y`` of ``Vector3Stamped``
  (``data`` of ``std_msgs/msg/Float64``, the default field of a type with a ``data``).

A type with a ``header`` is stamped by ``header.stamp``; one without (``std_msgs/Float64``)
by the arrival time (live: the node's clock; a bag: the recording time), which
diagnostics say.  Types may be written ``pkg/Name`` or ``pkg/msg/Name``.  Fields are
checked against the type's definition (the rosbags Jazzy typestore), so a mistyped field
is one clear error before any message.  The readers work on rclpy and rosbags message
objects alike (the same attributes).  No rclpy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, TYPE_CHECKING

from .errors import DataError
from .jointstate import JOINT_STATE, stamp_ns, typestore

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence

__all__ = ['JOINT_FIELDS', 'Source', 'SourceError', 'TopicReader', 'group_by_topic',
           'normalise_type', 'readers']

#: JointState arrays a signal can be taken from.
JOINT_FIELDS = ('position', 'velocity', 'effort')
_NUMBERS = {'float64', 'float32', 'int8', 'uint8', 'int16', 'uint16', 'int32', 'uint32',
            'int64', 'uint64'}


class SourceError(DataError):
    """A signal source (topic, type, field) that cannot work; the message names it."""


def normalise_type(name: str) -> str:
    """Return ``pkg/msg/Name`` for ``pkg/Name`` or ``pkg/msg/Name``; SourceError if unknown."""
    parts = name.strip().split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    full = '/'.join(parts)
    if len(parts) != 3 or full not in typestore().fielddefs:
        raise SourceError('unknown message type %r (give pkg/msg/Name, e.g. '
                          'sensor_msgs/msg/JointState, geometry_msgs/msg/PointStamped, '
                          'std_msgs/msg/Float64)' % name)
    return full


def _fields(msgtype: str) -> dict[str, Any]:
    return dict(typestore().fielddefs[msgtype][1])


@dataclass(frozen=True)
class Source:
    """
    One model signal's (topic, type, field); ``where`` names it in errors (a parameter).

    Build with :meth:`make`, which normalises and checks.
    """

    signal: str
    topic: str
    msgtype: str
    field: str
    stamped: bool
    where: str = ''

    @classmethod
    def make(cls, signal: str, topic: str, msgtype: str, field: str = '',
             where: str = '') -> Source:
        """Return a checked Source; SourceError naming ``where`` and the bad part."""
        label = where or 'signal %s' % signal
        topic = topic.strip()
        if not topic:
            raise SourceError('%s: no topic given' % label)
        try:
            full = normalise_type(msgtype)
        except SourceError as exc:
            raise SourceError('%s: %s' % (label, exc)) from None
        fields = _fields(full)
        field = field.strip()
        if full == JOINT_STATE:
            field = field or signal
            name, part = field, 'position'
            for array in JOINT_FIELDS:
                if field.endswith('.' + array):
                    name, part = field[:-len(array) - 1], array
            if not name:
                raise SourceError('%s: JointState field must be a joint name, optionally '
                                  'with .position, .velocity or .effort; got %r'
                                  % (label, field))
            field = '%s.%s' % (name, part)
        else:
            if not field:
                if 'data' not in fields:
                    raise SourceError('%s: %s needs a field (one of: %s)'
                                      % (label, full, ', '.join(_leaves(full))))
                field = 'data'
            _check_path(label, full, field)
        return cls(signal, topic, full, field, 'header' in fields, where)

    def describe(self) -> str:
        """Return 'topic type field' for logs and diagnostics."""
        return '%s %s %s' % (self.topic, self.msgtype, self.field)


def _leaves(msgtype: str, prefix: str = '') -> list[str]:
    """Return the numeric attribute paths of ``msgtype`` (header excluded)."""
    out = []
    for name, (kind, detail) in _fields(msgtype).items():
        if name == 'header':
            continue
        if kind.name == 'BASE' and detail[0] in _NUMBERS:
            out.append(prefix + name)
        elif kind.name == 'NAME':
            out += _leaves(detail, prefix + name + '.')
    return out


def _check_path(label: str, msgtype: str, path: str) -> None:
    """Raise SourceError unless ``path`` leads from ``msgtype`` to a number."""
    current = msgtype
    parts = path.split('.')
    for i, part in enumerate(parts):
        fields = _fields(current)
        if part not in fields:
            raise SourceError('%s: %s has no field %r (numeric fields: %s)'
                              % (label, msgtype, path, ', '.join(_leaves(msgtype))))
        kind, detail = fields[part]
        last = i == len(parts) - 1
        if kind.name == 'NAME' and not last:
            current = detail
        elif kind.name == 'BASE' and last and detail[0] in _NUMBERS:
            return
        else:
            raise SourceError('%s: field %r of %s is not a number (numeric fields: %s)'
                              % (label, path, msgtype, ', '.join(_leaves(msgtype))))


def group_by_topic(sources: Sequence[Source]) -> dict[str, list[Source]]:
    """Return the sources by topic; SourceError if one topic is given two types."""
    out: dict[str, list[Source]] = {}
    for s in sources:
        out.setdefault(s.topic, []).append(s)
    for topic, group in out.items():
        types = sorted({s.msgtype for s in group})
        if len(types) > 1:
            raise SourceError('topic %s is given two message types: %s (%s)'
                              % (topic, ' and '.join(types),
                                 ', '.join(s.where or s.signal for s in group)))
    return out


class TopicReader:
    """
    Read a topic's signals from one message: (stamp ns or None, values or a missing name).

    ``values`` are in ``sources`` order.  A JointState without one of the joints gives
    a string naming it (the sample is counted ``missing``).
    """

    def __init__(self, topic: str, sources: Sequence[Source]) -> None:
        self.topic = topic
        self.sources = tuple(sources)
        self.msgtype = self.sources[0].msgtype
        self.stamped = self.sources[0].stamped
        self._read: Callable[[Any], Any]
        if self.msgtype == JOINT_STATE:
            wanted = [tuple(s.field.rsplit('.', 1)) for s in self.sources]
            self._read = lambda msg: _joint_values(msg, wanted)
        else:
            paths = [s.field.split('.') for s in self.sources]
            self._read = lambda msg: [float(_follow(msg, p)) for p in paths]

    def read(self, msg: Any) -> tuple[int | None, list[float] | str]:
        """Return (header stamp in ns, or None if the type has none; values)."""
        stamp = None
        if self.stamped:
            st = msg.header.stamp
            stamp = stamp_ns(st.sec, st.nanosec)
        return stamp, self._read(msg)


def _follow(msg: Any, path: Sequence[str]) -> Any:
    for part in path:
        msg = getattr(msg, part)
    return msg


def _joint_values(msg: Any, wanted: Sequence[tuple[str, str]]) -> list[float] | str:
    index = {n: i for i, n in enumerate(msg.name)}
    out = []
    for name, part in wanted:
        array = getattr(msg, part)
        i = index.get(name)
        if i is None or i >= len(array):
            return ('JointState has no %s of joint %r (names: %s)'
                    % (part, name, ' '.join(msg.name) or 'none'))
        out.append(float(array[i]))
    return out


def readers(sources: Sequence[Source], signals: Sequence[str]
            ) -> tuple[dict[str, TopicReader], dict[str, list[int]]]:
    """
    Return a reader per topic and the column indices (in ``signals`` order) it fills.

    SourceError if a signal has no source or two, or a topic is given two types.
    """
    by_signal: Mapping[str, Source] = {s.signal: s for s in sources}
    missing = [s for s in signals if s not in by_signal]
    if missing or len(by_signal) != len(sources):
        raise SourceError('every model signal needs exactly one source; missing: %s'
                          % (', '.join(missing) or 'none (one given twice)'))
    groups = group_by_topic([by_signal[s] for s in signals])
    position = {s: i for i, s in enumerate(signals)}
    return ({t: TopicReader(t, g) for t, g in groups.items()},
            {t: [position[s.signal] for s in g] for t, g in groups.items()})
