# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
rosbag2 sample bags: sensor_msgs/msg/JointState messages, read and written with rosbags.

One JointState message is one sample: header.stamp is t, name the signal
names and position the values.  Metadata (system, true parameters, inputs)
travels on the topic ``/tcs/meta`` as one std_msgs/msg/String holding a
JSON object ``{"<topic>": {<meta>}}``.  See docs/data_formats.md.
"""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
import gc
from itertools import islice
import json
import os
from pathlib import Path
import struct
from typing import Any, TYPE_CHECKING
import warnings

import numpy as np

from .atomic import atomic_path
from .bagsource import Bag, guarded, one_line, open_bag, ScanBag
from .bagwriter import BagWriter, META_TOPIC, STORAGES, topic_name
from .errors import DataError, PartialDataError
from .jointstate import Decoder, encode, JOINT_STATE, split_ns, stamp_ns, STRING, typestore
from .mcapdirect import read_direct
from .mcapscan import Damage
from .streams import check_writable, meta_json, SampleStream

if TYPE_CHECKING:
    from collections.abc import Iterator, Mapping

#: Messages decoded at a time.
BATCH = 65536
#: Largest MCAP bag (bytes, all files) read in one direct pass (:mod:`.mcapdirect`).
DIRECT_LIMIT = 1 << 30


@contextmanager
def _gc_paused() -> Iterator[None]:
    """
    Pause the cyclic garbage collector.

    Collecting 10^5 messages into lists otherwise triggers collections that
    scan them again and again (about a third of the read time).
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def bag_topics(path: str | os.PathLike[str]) -> dict[str, str]:
    """Return the topics of a bag and their message types."""
    path = Path(path)
    with open_bag(path) as bag:
        if bag.damage:
            raise DataError(f'{path}: damaged bag ({bag.damage})')
        return {topic: ', '.join(sorted(types)) for topic, types in sorted(bag.topics.items())}


def _find_topic(path: Path, bag: Bag, topic: str) -> str:
    name = topic_name(topic)
    key = name if name in bag.topics else topic
    if key not in bag.topics:
        listed = ', '.join(f'{t} ({", ".join(sorted(v))})' for t, v in sorted(bag.topics.items()))
        raise DataError(f'{path}: no topic {name!r}; '
                        + (f'the bag has: {listed}' if listed else 'the bag has no topics'))
    types = bag.topics[key]
    if types != {JOINT_STATE}:
        raise DataError(f'{path}: topic {key!r} has type {", ".join(sorted(types))}, '
                        f'expected {JOINT_STATE}')
    return key


def _read_meta(path: Path, raws: list[bytes], topic: str) -> dict[str, Any]:
    """Return the metadata of ``topic`` from /tcs/meta messages; warn about bad ones."""
    meta: dict[str, Any] = {}
    for i, raw in enumerate(raws):
        try:
            text = typestore().deserialize_cdr(raw, STRING).data
            found = json.loads(text)
            if not isinstance(found, dict):
                raise ValueError('not a JSON object')
        except Exception as err:  # noqa: B902 - bad metadata must not cost the data
            warnings.warn(f'{path}: {META_TOPIC} message {i} ignored ({one_line(err)})',
                          stacklevel=3)
            continue
        if isinstance(found.get(topic), dict):
            meta.update(found[topic])
    return meta


def read_bag(path: str | os.PathLike[str], topic: str = 'signals',
             start: float | None = None, stop: float | None = None, *,
             fast: bool = True, raw: bool = False) -> SampleStream:
    """
    Read the JointState samples of ``topic`` from a rosbag2 bag.

    ``path`` is a bag directory, or one .mcap or .db3 file.  t is
    header.stamp (integer ns in ``stamps_ns``, ns / 1e9 in t), the names come from msg.name (the
    same in every message) and the values from msg.position.  ``start`` and
    ``stop`` (seconds, on t) keep the samples with start <= t < stop.
    ``fast=False`` deserializes every message with the rosbags typestore
    instead of reading the shared layout with numpy; the results are equal.
    ``raw=True`` also keeps the recorded CDR bytes of each sample in
    ``stream.raws`` (bag_player publishes them unchanged): one pass, one decode.

    Raises DataError for a missing path, something that is not a bag, a
    missing topic (the message lists the bag's topics and types), a topic
    of another type, messages without names, and fewer than 2 samples.  If
    reading stops part way (damaged or truncated bag, a message that cannot
    be decoded, names that change) it raises PartialDataError, whose
    ``stream`` holds the good samples before the problem.  NaN, Inf and
    stamps out of order are read as recorded (``stream.stamps_ns``): the
    session that identifies the samples checks them.
    """
    path = Path(path)
    if start is not None and stop is not None and not start < stop:
        raise DataError(f'{path}: empty time window start={start!r} >= stop={stop!r}')
    with open_bag(path) as bag:
        key = _find_topic(path, bag, topic)
        read = _collect_direct(bag, key, fast, raw) or _collect(bag, key, fast, raw)
        damage = bag.damage
        expected = bag.count(key)
        if not read.failure and read.count < expected:
            # Without chunk CRCs (rosbags writes none) rosbags may skip damaged records
            # silently; a strict scan of the MCAP files finds where the damage starts.
            damage = (f'its index lists {expected} messages on {key!r} but only '
                      f'{read.count} can be read')
            files = bag.mcap_files()
            if files:
                rescan = ScanBag(files)
                if key in rescan.topics:
                    read = _collect(rescan, key, fast, raw)
                    damage = rescan.damage or (damage if read.count < expected else '')
    meta = _read_meta(path, read.meta, key)
    return _assemble(path, key, read, meta, damage, start, stop)


@dataclass
class _Read:
    """Decoded batches of one topic and why reading stopped early, if it did."""

    names: tuple[str, ...]
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]]
    meta: list[bytes]
    count: int
    failure: str
    raws: list[bytes] | None = None


def _collect(bag: Bag, key: str, fast: bool, raw: bool = False) -> _Read:
    """Read and decode the messages of ``key`` (and of /tcs/meta) in batches."""
    kept: list[bytes] | None = [] if raw else None
    decoder = Decoder(fast)
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    errors: list[Exception] = []
    meta_raws: list[bytes] = []
    topics = (key, META_TOPIC) if META_TOPIC in bag.topics else (key,)
    messages = guarded(bag.messages(topics), errors)
    count = 0
    failure = ''
    while not failure:
        with _gc_paused():
            items = list(islice(messages, BATCH))
            if not items:
                break
            if len(topics) > 1:
                meta_raws.extend(x[2] for x in items if x[0].topic != key)
                items = [x for x in items if x[0].topic == key]
        raws = [x[2] for x in items]
        sec, nsec, values, bad = decoder.decode(raws)
        parts.append((sec, nsec, values))
        if kept is not None:
            kept.extend(raws[:len(sec)])
        count += len(sec)
        if bad:
            index, reason = bad
            failure = f'message {count} (recorded at {items[index][1] / 1e9:.9f} s) {reason}'
    if errors and not failure:
        failure = f'reading stopped at message {count} ({one_line(errors[0])})'
    return _Read(decoder.names or (), parts, meta_raws, count, failure, kept)


def _collect_direct(bag: Bag, key: str, fast: bool, raw: bool) -> _Read | None:
    """
    Read the messages of ``key`` (and /tcs/meta) of an intact MCAP bag in one pass.

    The result equals :func:`_collect`'s; None when the bag is not one this path reads
    (not MCAP, too large, messages out of order, damage): then rosbags reads it.
    """
    files = bag.mcap_files() if fast and not bag.damage else []
    if not files or sum(f.stat().st_size for f in files) > DIRECT_LIMIT:
        return None
    try:
        runs = read_direct(files, (key, META_TOPIC))
    except (Damage, struct.error, ValueError, UnicodeDecodeError):
        return None
    if runs is None:
        return None
    decoder = Decoder(fast)
    parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []
    meta_raws: list[bytes] = []
    kept: list[bytes] | None = [] if raw else None
    count = 0
    for run in runs:
        if run.topic != key:
            meta_raws.extend(run.raws if run.rows is None else [r.tobytes() for r in run.rows])
            continue
        if run.rows is not None:
            sec, nsec, values, bad = decoder.decode_rows(run.rows)
        else:
            sec, nsec, values, bad = decoder.decode(run.raws)
        parts.append((sec, nsec, values))
        if kept is not None:
            kept.extend(run.raws[:len(sec)] if run.rows is None
                        else [r.tobytes() for r in run.rows[:len(sec)]])
        count += len(sec)
        if bad:
            index, reason = bad
            return _Read(decoder.names or (), parts, meta_raws, count,
                         f'message {count} (recorded at {run.times[index] / 1e9:.9f} s) '
                         f'{reason}', kept)
    return _Read(decoder.names or (), parts, meta_raws, count, '', kept)


def _assemble(path: Path, key: str, read: _Read, meta: dict[str, Any], damage: str,
              start: float | None, stop: float | None) -> SampleStream:
    """Build the stream from decoded batches and raise for whatever stopped it early."""
    names, parts, failure = read.names, read.parts, read.failure
    sec = np.concatenate([x[0] for x in parts]) if parts else np.zeros(0, np.int64)
    nsec = np.concatenate([x[1] for x in parts]) if parts else np.zeros(0, np.int64)
    values = (np.concatenate([x[2] for x in parts]) if parts and names
              else np.zeros((len(sec), len(names))))
    stamps = stamp_ns(sec, nsec)
    t = stamps / 1e9
    if not failure and damage:
        failure = f'damaged bag ({damage})'
    keep = np.ones(len(t), bool)
    if start is not None:
        keep &= t >= start
    if stop is not None:
        keep &= t < stop
        if failure and len(t) and t[-1] >= stop:
            failure = ''
    stream = SampleStream(t[keep], names, values[keep], meta, f'{path} topic {key}',
                          stamps[keep])
    if read.raws is not None:
        stream.raws = [x for x, k in zip(read.raws, keep.tolist()) if k]
    window = '' if start is None and stop is None else f' in [{start}, {stop})'
    if failure:
        text = f'{path}: topic {key!r} {failure}'
        if not len(stream):
            raise DataError(f'{text}; no samples before it{window}')
        raise PartialDataError(f'{text}; kept the {len(stream)} samples before it{window}, '
                               f'up to t={float(stream.t[-1])!r} s', stream)
    if len(stream) < 2:
        raise DataError(f'{path}: topic {key!r} has {len(stream)} samples{window}, '
                        'need at least 2')
    return stream


def write_bag(path: str | os.PathLike[str], streams: Mapping[str, SampleStream] | SampleStream,
              topic: str = 'signals', storage: str = 'mcap',
              meta: Mapping[str, Any] | None = None) -> None:
    """
    Write sample streams to a new rosbag2 bag (metadata version 9).

    ``streams`` maps topic names to streams; a single stream goes to
    ``topic``.  Each sample becomes one sensor_msgs/msg/JointState message
    (header.stamp from t rounded to the nanosecond, frame_id '', name,
    position; velocity and effort empty), recorded at its stamp.  ``storage``
    is 'mcap' or 'sqlite3'.  Each stream's meta, updated with ``meta``, is
    written to /tcs/meta.  An existing path is never overwritten; the bag is written
    aside and renamed onto ``path`` when complete (:func:`~.atomic.atomic_path`).
    """
    path = Path(path)
    if isinstance(streams, SampleStream):
        streams = {topic: streams}
    if storage not in STORAGES:
        raise DataError(f'{path}: unknown storage {storage!r}; use {" or ".join(STORAGES)}')
    if path.exists() or path.is_symlink():
        raise DataError(f'{path}: already exists; not overwriting')
    if not streams:
        raise DataError(f'{path}: no streams to write')
    prepared = {}
    metas: dict[str, dict[str, Any]] = {}
    for name, stream in streams.items():
        key = topic_name(name)
        where = f'{path}: topic {key!r}'
        if key in prepared or key == META_TOPIC:
            raise DataError(f'{where} is given twice or is reserved')
        check_writable(stream, where)
        stamps = stream.ns
        sec, nsec = split_ns(stamps)
        if sec.min() < 0 or sec.max() >= 2**31:
            raise DataError(f'{where}: stamps must lie in [0, 2**31) s, got '
                            f'{stream.t.min()!r} .. {stream.t.max()!r}')
        same = np.flatnonzero((np.diff(stamps) == 0) & (np.diff(stream.t) != 0))
        if same.size:
            i = int(same[0]) + 1
            raise DataError(f'{where}: samples {i - 1} and {i} (t={float(stream.t[i])!r}) '
                            'fall on the same nanosecond')
        prepared[key] = (stream.names, stamps, encode(stream.names, sec, nsec, stream.values))
        merged = {**stream.meta, **(meta or {})}
        meta_json(merged, where)
        if merged:
            metas[key] = merged
    try:
        with atomic_path(path, folder=True) as tmp:     # leave no half-written bag behind
            _write(tmp, storage, prepared, metas)
    except DataError:
        raise
    except Exception as err:  # noqa: B902 - rosbags and the OS raise several kinds
        raise DataError(f'{path}: cannot write bag ({one_line(err)})') from None


def _write(path: Path, storage: str,
           prepared: dict[str, tuple[tuple[str, ...], np.ndarray, list[bytes]]],
           metas: dict[str, dict[str, Any]]) -> None:
    """Write the encoded streams through the one streaming writer, merged by stamp."""
    keys = list(prepared)
    stamps = np.concatenate([prepared[k][1] for k in keys])
    which = np.concatenate([np.full(len(prepared[k][1]), i) for i, k in enumerate(keys)])
    index = np.concatenate([np.arange(len(prepared[k][1])) for k in keys])
    order = np.lexsort((index, which, stamps)) if len(keys) > 1 else index
    with BagWriter(path, storage) as writer:
        if metas:
            writer.write_meta(metas, int(stamps.min()))
        for key in keys:
            writer.add_topic(key, JOINT_STATE)
        raws = [prepared[k][2] for k in keys]
        for stamp, i, j in zip(stamps[order].tolist(), which[order].tolist(),
                               index[order].tolist()):
            writer.write(keys[i], stamp, raws[i][j])
