# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
recorder: record the samples (and optionally the identifier outputs) to a rosbag2 bag.

Subscribes to ``topic`` (default ``signals``, sensor_msgs/JointState) or, for a robot that
publishes its signals on several topics, to every topic of ``topics`` (a YAML mapping
topic -> type, QoS, depth) or of the identifier_node parameter file ``sources`` (its
``source.*`` topics and types, its ``qos.*``), each with its own message type and QoS, so
that ``tcs-identify --sources PARAMS.yaml BAG`` identifies the recording; with
``record_outputs`` also to ``estimates``, ``parameters``, ``prediction_errors``
(JointState) and ``/diagnostics`` (diagnostic_msgs/DiagnosticArray), and with
``record_meta`` to ``/tcs/meta`` (latched std_msgs/String), and writes every message as
it arrives, in its serialized form, to the bag ``output`` (MCAP by default, or SQLite 3;
optionally zstd-compressed chunks), recorded at its time of reception.  Each topic is
added with its type and the QoS its publishers offer, as ``ros2 bag record`` does, so
``ros2 bag play`` republishes it alike.  The bag is closed (index and metadata.yaml
written) on Ctrl-C, on shutdown and after ``max_samples`` samples; a recording that is
killed keeps every complete chunk, which :func:`tcs_identifier.data.read_bag` salvages.
Parameters and topics: docs/bags.md.
"""

import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.task import Future
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tcs_identifier.core.outputs import OUTPUTS
from tcs_identifier.data import DataError
from tcs_identifier.data.bagwriter import BagWriter, LIVE_META_TOPIC, META_TOPIC
from tcs_identifier.data.jointstate import deserialize, JOINT_STATE, typestore
from tcs_identifier.data.multisource import from_parameters, node_parameters
from tcs_identifier.data.rosbagsapi import Qos, QosDurability, QosHistory, QosLiveliness
from tcs_identifier.data.rosbagsapi import QosReliability, QosTime
from tcs_identifier.data.sources import SourceError
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.params import ConfigError, declare_all, ParamSpec, parse_yaml
from tcs_identifier.nodes.params import require_mapping, unknown_overrides
from tcs_identifier.nodes.runtime import run_node, set_up_or_destroy
from tcs_identifier.nodes.topics import message_class
from tcs_identifier.nodes.usage import usage

NODE_NAME = 'recorder'

PARAMS = (
    ParamSpec('output', '', 'Path of the new bag directory; empty = tcs_<date>_<time> in the '
              'working directory. An existing path is never overwritten.', read_only=True),
    ParamSpec('storage', 'mcap', "Storage: 'mcap' or 'sqlite3'.", read_only=True,
              constraints='mcap | sqlite3'),
    ParamSpec('compress', False, 'zstd-compress the MCAP chunks (mcap storage only).',
              read_only=True),
    ParamSpec('topic', 'signals', 'The samples topic (sensor_msgs/JointState) to record '
              '(when topics and sources are empty).', read_only=True),
    ParamSpec('topics', '', 'Several sample topics to record instead of topic: a YAML mapping '
              'topic -> {type: pkg/msg/Name (default sensor_msgs/msg/JointState), qos: '
              'reliable | sensor_data (default qos.profile), depth: N (default qos.depth)}; '
              "max_samples counts the first topic's messages.", read_only=True),
    ParamSpec('sources', '', 'Record the topics an identifier_node parameter file maps '
              "(its source.<signal>.topic and .type; 'signals' for a signal without a "
              'topic) with its qos.profile and qos.depth; max_samples counts the master '
              "topic's messages (align.master). '' = none.", read_only=True),
    ParamSpec('record_outputs', False, 'Also record the identifier outputs (%s) and '
              '/diagnostics.' % ', '.join(o.topic for o in OUTPUTS), read_only=True),
    ParamSpec('record_meta', True, 'Also record /tcs/meta (latched metadata), when a '
              'publisher offers it.', read_only=True),
    ParamSpec('qos.profile', 'reliable', "QoS of the samples subscription: 'reliable' or "
              "'sensor_data' (BEST_EFFORT); KEEP_LAST qos.depth.", read_only=True,
              constraints='reliable | sensor_data'),
    ParamSpec('qos.depth', qos.DEFAULT_SAMPLE_DEPTH, 'Queue depth of the subscriptions.',
              (1, 100000), read_only=True),
    ParamSpec('max_samples', 0, 'Stop after this many samples on topic (0 = until Ctrl-C or '
              'shutdown).', (0, 2 ** 62), read_only=True),
)

#: The identifier outputs (the output registry, tcs_identifier.core.outputs) and /diagnostics.
OUTPUT_TOPICS = tuple((o.topic, JointState) for o in OUTPUTS) + (
    ('/diagnostics', DiagnosticArray),)

_TIME_NS = 1_000_000_000


def _qos_time(duration) -> QosTime:
    sec, nsec = divmod(min(duration.nanoseconds, 2 ** 63 - 1), _TIME_NS)
    return QosTime(sec, nsec)


def offered_qos(profile) -> Qos:
    """Convert an rclpy QoSProfile (a publisher's, from graph discovery) to rosbags' Qos."""
    return Qos(QosHistory[profile.history.name], profile.depth,
               QosReliability[profile.reliability.name], QosDurability[profile.durability.name],
               _qos_time(profile.deadline), _qos_time(profile.lifespan),
               QosLiveliness[profile.liveliness.name],
               _qos_time(profile.liveliness_lease_duration),
               bool(profile.avoid_ros_namespace_conventions))


def _msgtype(text: str, where: str) -> str:
    """Return 'pkg/msg/Name' for 'pkg/msg/Name' or 'pkg/Name'; ConfigError otherwise."""
    parts = str(text).strip().split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or parts[1] != 'msg' or not all(parts):
        raise ConfigError('%s: message type must be pkg/msg/Name, got %r' % (where, text))
    return '/'.join(parts)


def _known(msgtype: str, where: str) -> str:
    """Check that the bag's type store can describe ``msgtype`` (the bag needs it)."""
    if msgtype not in typestore().types:
        raise ConfigError('%s: message type %s is unknown to the bag writer (rosbags type '
                          'store)' % (where, msgtype))
    return msgtype


def _profile(value, where: str) -> str:
    if value not in qos.SAMPLE_PROFILES:
        raise ConfigError('%s must be one of %s, got %r'
                          % (where, ', '.join(qos.SAMPLE_PROFILES), value))
    return value


def recording_plan(values) -> list:
    """
    Return the sample topics to record: [(topic, msgtype, qos profile, depth)], first counted.

    From ``sources`` (an identifier_node parameter file), else ``topics`` (a YAML mapping),
    else ``topic`` alone; ConfigError naming the parameter.
    """
    profile = _profile(values['qos.profile'], "parameter 'qos.profile'")
    depth = int(values['qos.depth'])
    if values['sources'] and values['topics']:
        raise ConfigError("parameters 'sources' and 'topics': give one of them, not both")
    if values['sources']:
        return _plan_of_sources(str(values['sources']), depth)
    spec = parse_yaml(values['topics'], 'topics')
    if spec is None:
        return [(values['topic'], JOINT_STATE, profile, depth)]
    require_mapping(spec, 'topics')
    plan = []
    for topic, entry in spec.items():
        where = "parameter 'topics', topic %s" % topic
        entry = {} if entry is None else entry
        if isinstance(entry, str):
            entry = {'type': entry}
        if not isinstance(entry, dict):
            raise ConfigError('%s: expected {type, qos, depth}, got %r' % (where, entry))
        unknown = sorted(set(entry) - {'type', 'qos', 'depth'})
        if unknown:
            raise ConfigError('%s: unknown key %s (keys: type, qos, depth)'
                              % (where, ', '.join(map(str, unknown))))
        n = entry.get('depth', depth)
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 100000:
            raise ConfigError('%s: depth must be an integer in [1, 100000], got %r' % (where, n))
        plan.append((str(topic), _known(_msgtype(entry.get('type', JOINT_STATE), where), where),
                     _profile(entry.get('qos', profile), where + ': qos'), n))
    if not plan:
        raise ConfigError("parameter 'topics' names no topic")
    return plan


def _plan_of_sources(path: str, depth: int) -> list:
    """Return the topics, types and QoS an identifier_node parameter file maps (sources)."""
    where = "parameter 'sources'"
    try:
        params = node_parameters(path)
    except DataError as exc:
        raise ConfigError('%s: %s' % (where, exc)) from None
    signals = list(dict.fromkeys(k.split('.')[1] for k in params
                                 if k.startswith('source.') and k.count('.') >= 2))
    try:
        multi = from_parameters(params, signals) if signals else None
    except SourceError as exc:
        raise ConfigError('%s: %s: %s' % (where, path, exc)) from None
    if multi is None:
        raise ConfigError('%s: %s maps no signal to a topic (no source.<signal>.topic in a '
                          '/**/identifier_node: section)' % (where, path))
    profile = _profile(params.get('qos.profile', 'reliable'), '%s: %s: qos.profile'
                       % (where, path))
    depth = int(params.get('qos.depth', depth))
    order = [multi.master] + [t for t in multi.readers if t != multi.master]
    return [(t, multi.readers[t].msgtype, profile, depth) for t in order]


def clean_cdr(raw: bytes, msgtype: str) -> bytes:
    """
    Return the serialized message without trailing bytes the rosbags deserializer rejects.

    Some serializers (rclpy's serialize_message) leave a few bytes after the message;
    rclpy reads both forms (:func:`tcs_identifier.data.jointstate.deserialize`).  Raises
    DataError for bytes that are not a ``msgtype``.
    """
    try:
        return raw[:deserialize(raw, msgtype)[1]]
    except Exception as err:  # noqa: B902 - the typestore raises several kinds
        raise DataError('not a %s message (%s)' % (msgtype, err)) from None


def default_output() -> str:
    """Return the default bag name, tcs_<date>_<time> (local time)."""
    return time.strftime('tcs_%Y%m%d_%H%M%S')


class Recorder(Node):
    """Record the samples topic and optionally the identifier outputs (module docstring)."""

    def __init__(self, node_name: str = NODE_NAME, *, namespace: str = '', **kwargs):
        super().__init__(node_name, namespace=namespace, **kwargs)
        self.finished = Future()
        self.writer = None
        self.output = self.sample_topic = ''
        self.samples = self.messages = 0
        self._failed = False
        set_up_or_destroy(self, self._setup)

    def _setup(self):
        values = declare_all(self, PARAMS)
        if values['storage'] not in ('mcap', 'sqlite3'):
            raise ConfigError("parameter 'storage' must be 'mcap' or 'sqlite3', got %r"
                              % values['storage'])
        if values['qos.profile'] not in qos.SAMPLE_PROFILES:
            raise ConfigError("parameter 'qos.profile' must be one of %s, got %r"
                              % (', '.join(qos.SAMPLE_PROFILES), values['qos.profile']))
        plan = [(name, message_class(msgtype), profile, n)
                for name, msgtype, profile, n in recording_plan(values)]
        self.output = values['output'] or default_output()
        try:
            self.writer = BagWriter(self.output, values['storage'], values['compress'])
        except DataError as exc:
            raise ConfigError("parameter 'output': %s" % exc) from None
        self.max_samples = values['max_samples']
        depth = values['qos.depth']
        for i, (name, kind, profile, topic_depth) in enumerate(plan):
            topic = self._subscribe(name, kind, qos.sample_qos(profile, topic_depth),
                                    counts=i == 0)
            self.sample_topic = self.sample_topic or topic
        if values['record_outputs']:
            for name, kind in OUTPUT_TOPICS:
                self._subscribe(name, kind, qos.output_qos(depth))
        if values['record_meta']:
            self._subscribe(LIVE_META_TOPIC, String, qos.latched_qos(), bag_topic=META_TOPIC)
        for name in unknown_overrides(self):
            self.get_logger().warning('ignoring unknown parameter %r' % name)
        self.get_logger().info('recording %s to %s (%s%s)' % (
            ', '.join(self._topics), self.output, values['storage'],
            ', zstd' if values['compress'] else ''))

    @property
    def _topics(self):
        return [sub.topic_name for sub in self.subscriptions]

    def _subscribe(self, name, kind, profile, counts=False, bag_topic=None):
        """Subscribe to ``name``; record it under its resolved name (or ``bag_topic``)."""
        msgtype = '%s/msg/%s' % (kind.__module__.split('.')[0], kind.__name__)
        holder = {}

        def callback(raw):
            self._record(bag_topic or holder['sub'].topic_name, msgtype, raw, counts, profile)

        holder['sub'] = self.create_subscription(kind, name, callback, profile, raw=True)
        return holder['sub'].topic_name

    def _record(self, topic, msgtype, raw, counts, profile):
        if self.writer is None or self.writer.closed:
            return
        stamp = self.get_clock().now().nanoseconds
        try:
            if topic not in self.writer.counts:
                offered = [offered_qos(info.qos_profile)
                           for info in self.get_publishers_info_by_topic(topic)]
                self.writer.add_topic(topic, msgtype, offered or [offered_qos(profile)])
            self.writer.write(topic, stamp, clean_cdr(bytes(raw), msgtype))
        except DataError as exc:
            self.get_logger().error('%s: %s; recording stopped' % (topic, exc))
            self._failed = True
            self.close()
            return
        self.messages += 1
        if counts:
            self.samples += 1
            if self.max_samples and self.samples >= self.max_samples:
                self.close()

    def close(self):
        """Close the bag (safe to call twice) and mark the recording finished."""
        if self.writer is not None and not self.writer.closed:
            try:
                self.writer.close()
            except DataError as exc:
                self._log('error', str(exc))
                self._failed = True
            self._log('info', 'wrote %d messages (%d samples on %s) to %s' % (
                self.messages, self.samples, self.sample_topic, self.output))
        if not self.finished.done():
            self.finished.set_result(not self._failed)

    def _log(self, level, text):
        """Log through rclpy while the context is valid, after shutdown to stderr."""
        if self.context.ok():
            getattr(self.get_logger(), level)(text)
        else:
            print('[%s] [%s]: %s' % (level.upper(), self.get_name(), text), file=sys.stderr)

    def destroy_node(self):
        """Close the bag, then destroy the node."""
        self.close()
        return super().destroy_node()


def _spin(node):
    """Record until ``max_samples`` (or Ctrl-C, shutdown); close the bag; return the status."""
    try:
        rclpy.spin_until_future_complete(node, node.finished)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass                  # Ctrl-C or shutdown: the recording ends here, closed below
    node.close()
    return 0 if node.finished.result() else 1


def main(args=None):
    """Record until Ctrl-C, shutdown or ``max_samples``; return the exit status."""
    return run_node(args, NODE_NAME, Recorder, _spin,
                    lambda: usage(NODE_NAME, __doc__, [('', PARAMS)]))


if __name__ == '__main__':
    sys.exit(main())
