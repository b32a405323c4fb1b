# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Write bags message by message: recordings, result bags, sample bags.

:class:`BagWriter` streams messages into a new rosbag2 bag (metadata version
9, MCAP or SQLite 3) with rosbags, so nothing is held in memory but the
current MCAP chunk; closing it (also after an error) leaves a bag that
``ros2 bag play``, PlotJuggler and :func:`tcs_identifier.data.read_bag` open.
It is the one bag writer: :func:`tcs_identifier.data.write_bag`, result bags
(:mod:`.outputs`) and the recorder node all write through it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, TYPE_CHECKING

import numpy as np

from .bagsource import one_line
from .errors import DataError
from .jointstate import encode, JOINT_STATE, split_ns, STRING, typestore
from .rosbagsapi import (
    CompressionFormat, CompressionMode, need_rosbags, Qos, QosDurability, QosHistory,
    QosLiveliness, QosReliability, QosTime, StoragePlugin, Writer)
from .streams import json_default

if TYPE_CHECKING:
    from collections.abc import Callable, Mapping, Sequence

#: Topic carrying the JSON metadata of the sample topics.
META_TOPIC = '/tcs/meta'
#: The same topic live: relative, so it moves with a node's namespace (``/robot1/tcs/meta``);
#: the recorder writes it to a bag as :data:`META_TOPIC` whatever the namespace.
LIVE_META_TOPIC = 'tcs/meta'
#: An infinite QoS duration (what rosbag2 records for rclpy defaults).
INFINITE = QosTime(9223372036, 854775807)
#: Offered QoS of a sample topic: an rclpy default (reliable) publisher.
SAMPLES_QOS = Qos(QosHistory.KEEP_LAST, 10, QosReliability.RELIABLE, QosDurability.VOLATILE,
                  INFINITE, INFINITE, QosLiveliness.AUTOMATIC, INFINITE, False)
#: Offered QoS of the metadata topic: latched, so late subscribers of a playback get it.
META_QOS = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
               INFINITE, INFINITE, QosLiveliness.AUTOMATIC, INFINITE, False)
STORAGES = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}


def topic_name(topic: str) -> str:
    """Return the absolute topic name: 'signals' -> '/signals'."""
    return topic if topic.startswith('/') else f'/{topic}'


class BagWriter:
    """
    Write messages to a new rosbag2 bag as they come.

    ``storage`` is 'mcap' (default) or 'sqlite3'; ``compress`` zstd-compresses
    the MCAP chunks (what ``ros2 bag record --storage-preset-profile
    zstd_fast`` does; every MCAP reader reads them).  An existing path is
    never overwritten.  Use it as a context manager, or call :meth:`close`.
    """

    def __init__(self, path: str | os.PathLike[str], storage: str = 'mcap',
                 compress: bool = False) -> None:
        """Create the bag directory and open its storage file; raise DataError if impossible."""
        need_rosbags()
        self.path = Path(path)
        if storage not in STORAGES:
            raise DataError(f'{self.path}: unknown storage {storage!r}; use '
                            f'{" or ".join(STORAGES)}')
        if compress and storage != 'mcap':
            raise DataError(f'{self.path}: compression needs the mcap storage')
        if self.path.exists() or self.path.is_symlink():
            raise DataError(f'{self.path}: already exists; not overwriting')
        self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[storage])
        if compress:
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        try:
            self._writer.open()
        except Exception as err:  # noqa: B902 - rosbags and the OS raise several kinds
            raise DataError(f'{self.path}: cannot create bag ({one_line(err)})') from None
        self._connections: dict[str, Any] = {}
        self.counts: dict[str, int] = {}
        self.closed = False

    def __enter__(self) -> BagWriter:
        """Return the writer."""
        return self

    def __exit__(self, *exc: object) -> None:
        """Close the bag, also after an error: what was written stays readable."""
        self.close()

    @property
    def topics(self) -> list[str]:
        """Return the topics added so far."""
        return list(self._connections)

    def add_topic(self, topic: str, msgtype: str, qos: Sequence[Qos] = (SAMPLES_QOS,)) -> None:
        """Add a topic with its message type and the offered QoS profiles to record."""
        name = topic_name(topic)
        if name in self._connections:
            raise DataError(f'{self.path}: topic {name!r} added twice')
        try:
            self._connections[name] = self._writer.add_connection(
                name, msgtype, typestore=typestore(), offered_qos_profiles=list(qos))
        except Exception as err:  # noqa: B902 - unknown type, closed bag
            raise DataError(f'{self.path}: cannot add topic {name!r} of type {msgtype} '
                            f'({one_line(err)})') from None
        self.counts[name] = 0

    def write(self, topic: str, stamp_ns: int, raw: bytes) -> None:
        """Write one serialized (CDR) message, recorded at ``stamp_ns``."""
        name = topic if topic in self._connections else topic_name(topic)
        try:
            self._writer.write(self._connections[name], stamp_ns, raw)
        except KeyError:
            raise DataError(f'{self.path}: topic {name!r} was not added') from None
        except Exception as err:  # noqa: B902 - disk full and the like
            raise DataError(f'{self.path}: cannot write to {name!r} ({one_line(err)})') from None
        self.counts[name] += 1

    def write_meta(self, metas: Mapping[str, Mapping[str, Any]], stamp_ns: int) -> None:
        """Write the metadata of the sample topics, ``{topic: {key: value}}``, to /tcs/meta."""
        if META_TOPIC not in self._connections:
            self.add_topic(META_TOPIC, STRING, (META_QOS,))
        store = typestore()
        text = json.dumps({topic_name(k): dict(v) for k, v in metas.items()},
                          default=json_default)
        raw = bytes(store.serialize_cdr(store.types[STRING](data=text), STRING))
        self.write(META_TOPIC, stamp_ns, raw)

    def write_samples(self, topics: Mapping[str, tuple[Sequence[str], np.ndarray]],
                      stamps_ns: np.ndarray, qos: Mapping[str, Qos] | None = None,
                      progress: Callable[[int, int], None] | None = None) -> None:
        """
        Write JointState samples sharing their stamps: sample k of every topic at stamps_ns[k].

        ``topics`` maps a topic to ``(names, values)`` with values of shape
        (len(stamps_ns), len(names)), or to ``(names, values, velocity, effort)`` with
        the other two arrays of the same shape; missing topics are added (offered QoS
        from ``qos``, else SAMPLES_QOS).  Messages are written sample by
        sample, topics in the given order; ``progress(done, total)`` is
        called now and then.
        """
        stamps = np.asarray(stamps_ns, dtype=np.int64)
        sec, nsec = split_ns(stamps)
        for topic in topics:
            if topic_name(topic) not in self._connections:
                self.add_topic(topic, JOINT_STATE, ((qos or {}).get(topic, SAMPLES_QOS),))
        step = 20000
        total = len(stamps)
        for start in range(0, total, step):
            end = min(total, start + step)
            raws = [encode(entry[0], sec[start:end], nsec[start:end],
                           *(np.asarray(a)[start:end] for a in entry[1:]))
                    for entry in topics.values()]
            keys = [topic_name(x) for x in topics]
            for i, stamp in enumerate(stamps[start:end].tolist()):
                for key, messages in zip(keys, raws):
                    self.write(key, stamp, messages[i])
            if progress is not None:
                progress(end, total)

    def close(self) -> None:
        """Finish the bag (index, metadata.yaml); safe to call twice."""
        if self.closed:
            return
        self.closed = True
        try:
            self._writer.close()
        except Exception as err:  # noqa: B902 - disk full and the like
            raise DataError(f'{self.path}: cannot finish bag ({one_line(err)})') from None
