# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Model signals from several topics: read each message, align them, live or from a bag.

:class:`MultiSource` holds one :class:`~.sources.TopicReader` per topic and one
:class:`~tcs_identifier.core.align.Aligner`; :meth:`MultiSource.take` is called with
every message in arrival order (identifier_node) or recording order
(:func:`read_sources`, used by ``tcs-identify --source``), so both align the same way
with the same code.  An unstamped type (std_msgs/Float64) is stamped with the arrival
time the caller gives (the node's clock, a bag's recording time).  No rclpy.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, TYPE_CHECKING

import numpy as np

from .bagsource import open_bag
from .bagwriter import topic_name
from .errors import DataError
from .jointstate import JOINT_STATE, typestore
from .sources import readers, Source, SourceError
from ..core.align import (Aligned, Aligner, DEFAULT_MAX_AGE_S, DEFAULT_MAX_WAIT_S,
                          SECONDS_RANGE)
from ..core.safeyaml import load_yaml_file, YamlError

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping, Sequence

__all__ = ['from_parameters', 'MultiSource', 'node_parameters', 'read_sources',
           'seconds']


class MultiSource:
    """
    Read and align the messages of the topics of ``sources`` on ``master``'s stamps.

    ``master`` defaults to the topic of the first signal (in ``signals`` order).
    ``missing`` counts messages lacking a mapped joint (the first reason kept in
    ``first_missing``).  ``frame_id`` is the ``header.frame_id`` of the newest master
    message ('' before one, or for a type without a header): the aligned samples are on
    the master's stamps, so their outputs carry the master's frame.
    """

    def __init__(self, sources: Sequence[Source], signals: Sequence[str],
                 master: str = '', max_age_s: float = DEFAULT_MAX_AGE_S,
                 max_wait_s: float = DEFAULT_MAX_WAIT_S) -> None:
        """Check the sources (SourceError: one line naming the bad one)."""
        self.readers, columns = readers(sources, signals)
        by_signal = {s.signal: s for s in sources}
        master = master.strip() or by_signal[signals[0]].topic
        if master not in self.readers:
            raise SourceError('align.master %r is not a topic of the signal sources (%s)'
                              % (master, ', '.join(sorted(self.readers))))
        max_age_s = seconds('align.max_age', max_age_s)
        max_wait_s = seconds('align.max_wait', max_wait_s)
        self.aligner = Aligner(columns, master, len(signals), int(round(max_age_s * 1e9)),
                               int(round(max_wait_s * 1e9)))
        self.missing = 0
        self.first_missing = ''
        self.frame_id = ''

    @property
    def master(self) -> str:
        """Return the master topic."""
        return self.aligner.master

    def unstamped(self) -> list[str]:
        """Return the topics stamped by arrival time (their type has no header)."""
        return [t for t, r in self.readers.items() if not r.stamped]

    def take(self, topic: str, msg: Any, arrival_ns: int) -> Aligned:
        """Take one message of ``topic``; return the samples it completed."""
        stamp, values = self.readers[topic].read(msg)
        if topic == self.aligner.master:
            self.frame_id = str(getattr(getattr(msg, 'header', None), 'frame_id', '') or '')
        if isinstance(values, str):
            self.missing += 1
            self.first_missing = self.first_missing or '%s: %s' % (topic, values)
            return Aligned([], [])
        return self.aligner.add(topic, arrival_ns if stamp is None else stamp, values)

    def describe(self) -> str:
        """Return 'signal <- topic type field; ...; master topic' for logs."""
        parts = ['%s <- %s' % (s.signal, s.describe())
                 for r in self.readers.values() for s in r.sources]
        return '%s; master %s' % ('; '.join(parts), self.master)


def from_parameters(values: Mapping[str, Any], signals: Sequence[str]) -> MultiSource | None:
    """
    Return the MultiSource of identifier_node's parameters, or None (all on ``signals``).

    ``values`` holds (flat, as ROS parameters) ``source.<s>.topic``, ``.type``, ``.field``,
    ``signal_map.<s>``, ``align.master``, ``align.max_age``, ``align.max_wait``; absent
    ones take the node's defaults.  A signal without a topic comes from the JointState on
    ``signals`` under the name ``signal_map.<s>``.  SourceError naming the parameter.
    """
    def get(key: str, default: Any) -> Any:
        value = values.get(key, default)
        return default if value is None else value

    if not any(get('source.%s.topic' % s, '') for s in signals):
        return None
    sources = []
    for s in signals:
        topic = str(get('source.%s.topic' % s, ''))
        if topic:
            sources.append(Source.make(s, topic, str(get('source.%s.type' % s, JOINT_STATE)),
                                       str(get('source.%s.field' % s, '')),
                                       "parameters 'source.%s.*'" % s))
        else:
            sources.append(Source.make(s, 'signals', JOINT_STATE,
                                       str(get('signal_map.' + s, s)),
                                       "parameter 'signal_map.%s'" % s))
    return MultiSource(sources, signals, str(get('align.master', '')),
                       get('align.max_age', DEFAULT_MAX_AGE_S),
                       get('align.max_wait', DEFAULT_MAX_WAIT_S))


def seconds(name: str, value: Any) -> float:
    """
    Return ``value`` of ``align.max_age`` or ``align.max_wait`` [s] as a float.

    SourceError (one line naming ``name`` and the value) unless it is a number in
    :data:`~tcs_identifier.core.align.SECONDS_RANGE`, the range of the node's parameters.
    """
    low, high = SECONDS_RANGE
    try:
        v = float(value) if not isinstance(value, (bool, str)) else float('nan')
    except (TypeError, ValueError):
        v = float('nan')
    if not low <= v <= high:
        raise SourceError('%s must be a number of seconds in %g ... %g, got %r'
                          % (name, low, high, value))
    return v


def node_parameters(path: str | os.PathLike[str], node: str = 'identifier_node'
                    ) -> dict[str, Any]:
    """
    Return the flat ROS parameters of ``node`` in a ``--params-file`` YAML file.

    Sections ``/**``, ``<node>``, ``/**/<node>`` and ``/<ns>/<node>`` apply (later ones
    win, as in ROS); nested keys are joined with dots.  DataError if the file is unreadable.
    """
    try:
        data = load_yaml_file(path)
    except YamlError as exc:
        raise DataError(str(exc)) from None
    if not isinstance(data, dict):
        raise DataError(f'{path}: not a ROS parameter file (no node sections)')
    out: dict[str, Any] = {}
    for key, section in data.items():
        name = str(key)
        if name == '/**' or name == node or name.endswith('/' + node):
            params = (section or {}).get('ros__parameters') if isinstance(section, dict) \
                else None
            if isinstance(params, dict):
                out.update(_flatten(params))
    return out


def _flatten(tree: Mapping[str, Any], prefix: str = '') -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in tree.items():
        if isinstance(v, dict):
            out.update(_flatten(v, f'{prefix}{k}.'))
        else:
            out[f'{prefix}{k}'] = v
    return out


def read_sources(path: str | os.PathLike[str], multi: MultiSource,
                 progress: Callable[[int, int], None] | None = None
                 ) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """
    Read the mapped topics of a bag in recording order and align them.

    Returns the stamps (ns), the values (N, signals) and the rejection messages.
    DataError if a topic is not in the bag or has another type (one line, listing the
    bag's topics).
    """
    path = Path(path)
    if not path.exists():
        raise DataError(f'{path}: no such file or directory')
    stamps: list[int] = []
    rows: list[np.ndarray] = []
    rejected: list[str] = []
    store = typestore()
    with open_bag(path) as bag:
        keys: dict[str, list[str]] = {}
        listed = ', '.join(f'{t} ({", ".join(sorted(v))})' for t, v in sorted(bag.topics.items()))
        for topic, reader in multi.readers.items():
            key = next((k for k in (topic, topic_name(topic)) if k in bag.topics), None)
            if key is None:
                raise SourceError(f'{path}: no topic {topic!r} (mapped for '
                                  f'{", ".join(s.signal for s in reader.sources)}); '
                                  f'the bag has: {listed}')
            if bag.topics[key] != {reader.msgtype}:
                raise SourceError(f'{path}: topic {key!r} has type '
                                  f'{", ".join(sorted(bag.topics[key]))}, the mapping of '
                                  f'{", ".join(s.signal for s in reader.sources)} says '
                                  f'{reader.msgtype}')
            keys.setdefault(key, []).append(topic)
        if bag.damage:
            raise DataError(f'{path}: damaged bag ({bag.damage})')
        done = 0
        for channel, log_ns, raw in bag.messages(list(keys)):
            topics = keys[channel.topic]
            msg = store.deserialize_cdr(raw, multi.readers[topics[0]].msgtype)
            for topic in topics:        # 'signals' and '/signals' name one bag topic
                _collect(multi.take(topic, msg, log_ns), stamps, rows, rejected)
            done += 1
            if progress is not None and not done % 65536:
                progress(done, 0)
    _collect(multi.aligner.finish(), stamps, rows, rejected)
    n = multi.aligner.n
    values = np.array(rows, dtype=np.float64).reshape(-1, n)
    return np.array(stamps, dtype=np.int64), values, rejected


def _collect(got: Aligned, stamps: list[int], rows: list[np.ndarray],
             rejected: list[str]) -> None:
    for stamp, row in got.samples:
        stamps.append(stamp)
        rows.append(row)
    rejected += got.rejected
