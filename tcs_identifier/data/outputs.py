# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Result bags of an identification run: the input samples and every output, stamped alike.

:func:`write_results` writes what an identification computed, one JointState
per input sample and stamped with it, through the streaming
:class:`~tcs_identifier.data.bagwriter.BagWriter` (re-exported here for the
recorder).  See docs/bags.md.
"""

from __future__ import annotations

import os
from typing import Any, TYPE_CHECKING

import numpy as np

from .atomic import atomic_path
from .bagwriter import BagWriter, INFINITE, META_TOPIC, topic_name
from .errors import DataError
from .rosbagsapi import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping, Sequence

    from .streams import SampleStream

__all__ = ['BagWriter', 'OUTPUT_QOS', 'write_results']

#: Offered QoS of the identifier outputs, as identifier_node publishes them
#: (RELIABLE, VOLATILE, KEEP_LAST 100: tcs_identifier.nodes.qos.output_qos).
OUTPUT_QOS = Qos(QosHistory.KEEP_LAST, 100, QosReliability.RELIABLE, QosDurability.VOLATILE,
                 INFINITE, INFINITE, QosLiveliness.AUTOMATIC, INFINITE, False)


def write_results(path: str | os.PathLike[str], stream: SampleStream, topic: str,
                  outputs: Mapping[str, tuple[Sequence[str], np.ndarray]],
                  meta: Mapping[str, Mapping[str, Any]], *, stamps_ns: np.ndarray | None = None,
                  storage: str = 'mcap', compress: bool = False,
                  progress: Callable[[int, int], None] | None = None) -> int:
    """
    Write a result bag: the input samples, the outputs computed from them, and /tcs/meta.

    ``outputs`` maps a topic (the output registry's, tcs_identifier.core.outputs) to
    ``(names, values)`` or ``(names, values, std, trusted)`` (written as the JointState's
    position, velocity and effort, as identifier_node publishes them) with one row per
    identified sample (K rows, K <= len(stream)).  The first K input samples are copied
    to ``topic`` and sample k of every topic is stamped ``stamps_ns[k]`` (default: the
    stream's stamps, ``stream.ns``) and recorded at that time.
    ``meta`` maps topics to their metadata for /tcs/meta.  The bag is written aside and
    renamed onto ``path`` when complete (:func:`~.atomic.atomic_path`): a failing or
    interrupted write leaves no bag.  Returns K.
    """
    rows = {len(entry[1]) for entry in outputs.values()}
    if len(rows) > 1:
        raise DataError(f'{path}: outputs of different lengths {sorted(rows)}')
    count = rows.pop() if rows else len(stream)
    if count > len(stream):
        raise DataError(f'{path}: {count} output rows for {len(stream)} input samples')
    stamps = stream.ns if stamps_ns is None else np.asarray(stamps_ns, np.int64)
    topics = {topic_name(topic): (stream.names, stream.values[:count])}
    qos = {}
    for kind, (names, *arrays) in outputs.items():
        key = topic_name(kind)
        if key in topics or key == META_TOPIC:
            raise DataError(f'{path}: topic {key!r} would be written twice')
        topics[key] = (tuple(names), *(np.asarray(a, dtype=np.float64) for a in arrays))
        qos[key] = OUTPUT_QOS
    with atomic_path(path, folder=True) as tmp:      # a failed write leaves nothing
        with BagWriter(tmp, storage, compress) as writer:
            first = int(stamps[0]) if len(stamps) else 0
            writer.write_meta(meta, first)
            writer.write_samples(topics, stamps[:count], qos, progress)
    return count
