# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
identifier_node's inputs: signals from several topics (parameters) and QoS mismatch reports.

Parameters ``source.<signal>.topic``, ``source.<signal>.type``, ``source.<signal>.field``
map each model signal to a topic, message type and field (:mod:`tcs_identifier.data.sources`);
``align.master`` and ``align.max_age`` set the time base (:mod:`tcs_identifier.core.align`).
A signal whose ``topic`` is empty comes from the JointState ``signals`` under the name
``signal_map.<signal>``; when every topic is empty the node reads ``signals`` alone, as
before.  :class:`QosWatch` turns rclpy's incompatible-QoS events into one log line and a
diagnostics WARN naming the offered and requested policies and the parameter to change.
"""

import importlib
from typing import Callable, Dict, List, Optional

from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.qos import QoSPolicyKind

from tcs_identifier.core.align import SECONDS_RANGE
from tcs_identifier.core.delays import Latency, settings
from tcs_identifier.data.jointstate import JOINT_STATE
from tcs_identifier.data.multisource import from_parameters, MultiSource
from tcs_identifier.data.sources import SourceError
from tcs_identifier.nodes.params import ConfigError, ParamSpec

__all__ = ['QosWatch', 'graph_problems', 'make_latency', 'make_multisource', 'message_class',
           'source_specs']


def source_specs(model) -> tuple:
    """Return the ParamSpecs source.<signal>.{topic,type,field,delay} and align.*."""
    specs = []
    for s in model.signals:
        specs += [
            ParamSpec('source.%s.topic' % s, '',
                      "Topic carrying model signal %s; '' = the JointState on signals "
                      '(name signal_map.%s).' % (s, s), read_only=True),
            ParamSpec('source.%s.type' % s, JOINT_STATE,
                      'Message type of source.%s.topic: sensor_msgs/msg/JointState, a '
                      'geometry_msgs/msg/*Stamped, std_msgs/msg/Float64, ...' % s,
                      read_only=True),
            ParamSpec('source.%s.field' % s, '',
                      'Field of %s: a JointState joint name (optionally .position, '
                      ".velocity, .effort) or an attribute path such as point.x; '' = the "
                      "signal's name (JointState) or data." % s, read_only=True),
            ParamSpec('source.%s.delay' % s, 'auto',
                      "Sensor latency of %s: 'auto' (estimated over the first excitation "
                      "window, then compensated when significant), '0' (none) or seconds "
                      "(e.g. '0.01'); docs/trust.md, Latency." % s, read_only=True),
        ]
    specs += [
        ParamSpec('align.master', '',
                  'Topic whose stamps are the time base when signals come from several '
                  "topics (others interpolated linearly); '' = the topic of the first "
                  'signal.', read_only=True),
        ParamSpec('align.max_age', 0.1,
                  'Largest distance [s] between a master stamp and the messages of another '
                  'topic interpolated at it; farther: the sample is rejected and counted.',
                  SECONDS_RANGE, read_only=True),
        ParamSpec('align.max_wait', 1.0,
                  'Longest wait [s of master stamps] for another topic to catch up; the '
                  'master samples are held meanwhile, then rejected and counted.',
                  SECONDS_RANGE, read_only=True),
    ]
    return tuple(specs)


def make_latency(values: Dict[str, object], model) -> Latency:
    """Return the live latency stage of the source.<s>.delay parameters; ConfigError if bad."""
    given = {s: values.get('source.%s.delay' % s, 'auto') for s in model.signals}
    try:
        setting = settings(model, {s: str(v) for s, v in given.items()})
    except ValueError as exc:
        raise ConfigError("parameter 'source.<signal>.delay': %s" % exc) from None
    return Latency(model, setting, float(model.excitation['window']))


def make_multisource(values: Dict[str, object], model) -> Optional[MultiSource]:
    """Return the MultiSource of the source.* parameters, or None (all on ``signals``)."""
    try:
        return from_parameters(values, model.signals)
    except SourceError as exc:
        raise ConfigError(str(exc)) from None


def message_class(msgtype: str):
    """Return the rclpy message class of 'pkg/msg/Name'; ConfigError if not importable."""
    pkg, _, name = msgtype.split('/')
    try:
        return getattr(importlib.import_module('%s.msg' % pkg), name)
    except (ImportError, AttributeError):
        raise ConfigError('message type %s is not installed (python package %s.msg)'
                          % (msgtype, pkg)) from None


def graph_problems(node, topics: Dict[str, str]) -> List[str]:
    """
    Return what is wrong with the mapped topics in the ROS graph now, one line each.

    ``topics`` maps resolved topic names to the expected type; a topic published with
    another type is an error, one nobody publishes a warning (said by the caller).
    """
    out = []
    for topic, msgtype in topics.items():
        types = sorted({p.topic_type for p in node.get_publishers_info_by_topic(topic)})
        if not types:
            out.append('no publisher on %s (expected %s)' % (topic, msgtype))
        elif msgtype not in types:
            out.append('type mismatch: %s is published as %s, the mapping says %s'
                       % (topic, ', '.join(types), msgtype))
    return out


_POLICY_NAMES = {QoSPolicyKind.RELIABILITY: 'reliability', QoSPolicyKind.DURABILITY:
                 'durability', QoSPolicyKind.DEADLINE: 'deadline', QoSPolicyKind.LIVELINESS:
                 'liveliness'}


class QosWatch:
    """
    Collect incompatible-QoS events of the node's subscriptions (log once per topic).

    :meth:`callbacks` gives the ``event_callbacks`` of one subscription; :attr:`problems`
    maps topic to the one-line report shown in diagnostics (WARN).
    """

    def __init__(self, node, parameter: str = 'qos.profile') -> None:
        """Watch for ``node``; ``parameter`` is what the report says to change."""
        self._node = node
        self.parameter = parameter
        self.problems: Dict[str, str] = {}

    def callbacks(self, topic: Callable[[], str], requested,
                  message_lost: Optional[Callable[[str, object], None]] = None
                  ) -> SubscriptionEventCallbacks:
        """
        Return event callbacks for a subscription (``topic()``: its resolved name).

        ``message_lost(topic, info)``: called with rclpy's message-lost event
        (``info.total_count_change`` messages lost since the last one; docs/trust.md).
        """
        return SubscriptionEventCallbacks(
            incompatible_qos=lambda info: self._incompatible(topic(), requested, info),
            message_lost=None if message_lost is None else (
                lambda info: message_lost(topic(), info)))

    def _incompatible(self, topic: str, requested, info) -> None:
        kind = _POLICY_NAMES.get(info.last_policy_kind, str(info.last_policy_kind))
        offered = sorted({_policy_value(p.qos_profile, kind) for p in
                          self._node.get_publishers_info_by_topic(topic)} - {None})
        text = ('incompatible QoS on %s: a publisher offers %s %s, this subscription '
                'requests %s (%d incompatible publisher(s) so far); set parameter %s '
                "(e.g. 'sensor_data' for a BEST_EFFORT sensor stream)"
                % (topic, kind, ' or '.join(offered) or 'unknown',
                   _policy_value(requested, kind), info.total_count, self.parameter))
        if topic not in self.problems:
            self._node.get_logger().warning(text + ' [logged once; in /diagnostics]')
        self.problems[topic] = text


def _policy_value(profile, kind: str) -> Optional[str]:
    value = getattr(profile, kind, None)
    return getattr(value, 'name', None if value is None else str(value))
