# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
plant_node's signals on separate topics (parameter ``topics``), as a real robot publishes.

``topics`` is a YAML/JSON mapping from topic name to what it carries, for example::

    {cmd: {signals: [g1, g2]},
     joints: {signals: [y1, y2], type: PointStamped, every: 2},
     internal: {signals: [x1, x2], every: 3, phase: 1}}

- ``signals``: the plant signals of that topic (each signal on at most one topic);
- ``type``: ``JointState`` (default; names = the signals, values in ``position``) or
  ``PointStamped`` (up to three signals, in ``point.x``, ``point.y``, ``point.z``);
- ``every`` (default 1) and ``phase`` (default 0): publish sample k when
  ``k % every == phase``, so a topic runs at ``rate / every`` with stamps offset by
  ``phase / rate`` from sample 0.

Each message is stamped with its sample's exact stamp and holds the exact values at that
stamp.  Empty (the default): one JointState per sample on ``signals``.
"""

from dataclasses import dataclass
from typing import List, Sequence, Tuple

from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import JointState
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.messages import JointStateWriter, stamp_from_ns
from tcs_identifier.nodes.params import ConfigError, parse_yaml

__all__ = ['SplitPublisher', 'TopicSpec', 'parse_topics']

TYPES = ('JointState', 'PointStamped')
_AXES = ('x', 'y', 'z')


@dataclass(frozen=True)
class TopicSpec:
    """One topic of ``topics``: name, signals and their indices, message kind, every, phase."""

    topic: str
    signals: Tuple[str, ...]
    index: Tuple[int, ...]
    kind: str = 'JointState'
    every: int = 1
    phase: int = 0


def parse_topics(text: str, signal_names: Sequence[str]) -> List[TopicSpec]:
    """Return the topics of parameter ``topics``; ConfigError naming the bad entry."""
    if not text.strip():
        return []
    where = "parameter 'topics'"
    data = parse_yaml(text, 'topics')          # the safe loader (core/safeyaml.py)
    if not isinstance(data, dict) or not data:
        raise ConfigError('%s must be a mapping topic -> {signals: [...], type, every, phase}'
                          % where)
    seen = set()
    out = []
    for topic, entry in data.items():
        label = '%s, topic %s' % (where, topic)
        if not isinstance(entry, dict) or not isinstance(entry.get('signals'), list):
            raise ConfigError('%s: needs signals: [names]' % label)
        extra = sorted(set(entry) - {'signals', 'type', 'every', 'phase'})
        if extra:
            raise ConfigError('%s: unknown key %r (keys: signals, type, every, phase)'
                              % (label, extra[0]))
        signals = tuple(str(s) for s in entry['signals'])
        for s in signals:
            if s not in signal_names:
                raise ConfigError('%s: unknown signal %r (signals: %s)'
                                  % (label, s, ' '.join(signal_names)))
            if s in seen:
                raise ConfigError('%s: signal %r is on two topics' % (label, s))
            seen.add(s)
        kind = str(entry.get('type', 'JointState'))
        if kind not in TYPES:
            raise ConfigError('%s: type must be one of %s, got %r'
                              % (label, ', '.join(TYPES), kind))
        if kind == 'PointStamped' and not 1 <= len(signals) <= 3:
            raise ConfigError('%s: a PointStamped carries 1 to 3 signals, got %d'
                              % (label, len(signals)))
        every, phase = entry.get('every', 1), entry.get('phase', 0)
        if not (isinstance(every, int) and every >= 1 and isinstance(phase, int)
                and 0 <= phase < every):
            raise ConfigError('%s: every must be an integer >= 1 and phase in 0..every-1, '
                              'got every=%r phase=%r' % (label, every, phase))
        out.append(TopicSpec(str(topic), signals,
                             tuple(list(signal_names).index(s) for s in signals),
                             kind, every, phase))
    return out


class SplitPublisher:
    """Publish each sample's signals on the topics of :func:`parse_topics`."""

    def __init__(self, node, specs: Sequence[TopicSpec]) -> None:
        """Create one publisher per topic (the samples' QoS)."""
        self.specs = tuple(specs)
        self._pubs = []
        for spec in self.specs:
            kind = JointState if spec.kind == 'JointState' else PointStamped
            writer = JointStateWriter(spec.signals) if kind is JointState else None
            self._pubs.append((spec, node.create_publisher(kind, spec.topic,
                                                           qos.sample_qos()), writer))

    @property
    def publishers(self):
        """Return the rclpy publishers, one per topic."""
        return [pub for _, pub, _ in self._pubs]

    def publish(self, k: int, stamp_ns: int, values: Sequence[float]) -> None:
        """Publish sample ``k`` (stamp in ns, values in plant signal order) where due."""
        for spec, pub, writer in self._pubs:
            if k % spec.every != spec.phase:
                continue
            row = [float(values[i]) for i in spec.index]
            if writer is not None:
                pub.publish(writer.fill_ns(stamp_ns, row))
            else:
                msg = PointStamped()
                msg.header.stamp = stamp_from_ns(stamp_ns)
                for axis, v in zip(_AXES, row):
                    setattr(msg.point, axis, v)
                pub.publish(msg)
