# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
bag_player: publish a bag's JointState samples with their recorded stamps.

Reads the sample topic ``topic`` of the bag ``bag`` (checked as ``tcs-identify`` checks
it: a damaged bag plays its good part, with a warning, and the node exits with status
1) and publishes each recorded message unchanged on ``signals``.  ``rate`` is a speed
factor: message k is sent (stamp_k - stamp_0) / rate wall-clock seconds after the start;
``rate`` 0 sends as fast as the subscriber takes them without losing any: at most
``max_in_flight`` samples ahead of the stamps echoed on ``ack_topic`` (identifier_node
publishes ``estimates`` stamped like each sample it processed).  The bag's metadata goes
out once on ``/tcs/meta`` (latched); with ``publish_clock`` the newest stamp goes on
``/clock``.  With ``loop`` the bag plays again and again, stamps as recorded, so each pass
jumps back in time (identifier_node then resets); otherwise the node exits at the end.
Parameters and topics: docs/bags.md.
"""

from bisect import bisect_right
import json
import sys
import time

import rclpy
from rclpy.clock import Clock as RosClock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from tcs_identifier.data import DataError, PartialDataError, read_bag
from tcs_identifier.data.bagwriter import LIVE_META_TOPIC, topic_name
from tcs_identifier.data.jointstate import read_stamp, stamp_ns
from tcs_identifier.nodes.messages import stamp_from_ns
from tcs_identifier.nodes.params import ConfigError, declare_all, ParamSpec
from tcs_identifier.nodes.params import unknown_overrides
from tcs_identifier.nodes.runtime import run_node, set_up_or_destroy
from tcs_identifier.nodes.usage import usage

NODE_NAME = 'bag_player'

PARAMS = (
    ParamSpec('bag', '', 'The bag to play: a bag directory, or one .mcap or .db3 file.',
              read_only=True),
    ParamSpec('topic', 'signals', 'The sensor_msgs/JointState topic of the bag to play; it '
              'is published on signals (remap signals to publish elsewhere).', read_only=True),
    ParamSpec('rate', 1.0, 'Speed factor: 1 = as recorded, 10 = ten times faster, 0 = as fast '
              'as the subscriber on ack_topic takes the samples, losing none.', (0.0, 10000.0),
              read_only=True),
    ParamSpec('loop', False, 'Play the bag again and again, with the recorded stamps (each '
              'pass jumps back in time).', read_only=True),
    ParamSpec('publish_clock', False, 'Publish the stamp of the newest sample on /clock '
              '(rosgraph_msgs/Clock), for nodes with use_sim_time.', read_only=True),
    ParamSpec('publish_meta', True, "Publish the bag's metadata on /tcs/meta (latched "
              'std_msgs/String of JSON).', read_only=True),
    ParamSpec('wait_for_subscribers', 0, 'Start once this many subscriptions are matched on '
              'signals (0 = start at once).', (0, 1000), read_only=True),
    ParamSpec('ack_topic', 'estimates', 'With rate 0: JointState topic whose stamps say which '
              'samples the subscriber has processed (identifier_node: estimates). Playing '
              'starts once it has a publisher.', read_only=True),
    ParamSpec('max_in_flight', 100, 'With rate 0: most samples published ahead of the last '
              'acknowledged one (keep it below the subscriber queue depth).', (1, 100000),
              read_only=True),
    ParamSpec('ack_timeout', 1.0, 'With rate 0: after this long [s] without an '
              'acknowledgement the samples in flight are taken as processed.', (0.01, 3600.0),
              read_only=True),
    ParamSpec('qos.depth', 1000, 'Queue depth of the signals publisher (RELIABLE, KEEP_LAST).',
              (1, 100000), read_only=True),
)

#: Most messages published per timer callback (the executor must also serve others).
MAX_BATCH = 500
#: How long the end of a pass waits for acknowledgements [s].
FLUSH_TIMEOUT = 5.0


def load(path, topic):
    """
    Read the samples to play: (topic, raw messages, stamps in ns, metadata, warning).

    The messages are the recorded ones (from a damaged bag, those before the damage);
    ``warning`` is the PartialDataError text for a damaged bag, else ''.  Raises
    ConfigError for a bag that cannot be played at all.
    """
    if not path:
        raise ConfigError("parameter 'bag' must name a bag (a directory, .mcap or .db3 file)")
    warning = ''
    try:
        try:
            stream = read_bag(path, topic, raw=True)
        except PartialDataError as exc:
            stream, warning = exc.stream, str(exc)
    except DataError as exc:
        raise ConfigError('parameter %r: %s' % ('bag', exc)) from None
    return topic_name(topic), stream.raws, stream.ns, stream.meta, warning


class Pass:
    """
    Which messages of one pass are due: by wall time at a rate, or by acknowledgements.

    ``stamps`` are the pass's stamps (ns, increasing).  At ``rate`` > 0 message k is due
    once (stamps[k] - stamps[0]) / rate ns have passed since ``wall0``; at rate 0 once
    fewer than ``window`` published messages are unacknowledged.
    """

    def __init__(self, stamps, rate, wall0, window):
        self.stamps = stamps
        self.offsets = [s - stamps[0] for s in stamps]
        self.rate = rate
        self.wall0 = wall0
        self.window = window
        self.next = 0
        self.acked = 0

    def due(self, wall):
        """Return the end (exclusive) of the messages due at wall time ``wall`` (s)."""
        if self.rate > 0:
            elapsed = (wall - self.wall0) * 1e9 * self.rate
            return bisect_right(self.offsets, elapsed)
        return min(len(self.stamps), self.acked + self.window)

    def ack(self, stamp_ns):
        """Take every message stamped up to ``stamp_ns`` as processed."""
        self.acked = max(self.acked, min(self.next, bisect_right(self.stamps, stamp_ns)))

    @property
    def done(self):
        """Return True once every message was published."""
        return self.next >= len(self.stamps)


class BagPlayer(Node):
    """Publish the samples of a bag (see the module docstring)."""

    def __init__(self, node_name: str = NODE_NAME, *, namespace: str = '', **kwargs):
        super().__init__(node_name, namespace=namespace, **kwargs)
        self.finished = Future()
        set_up_or_destroy(self, self._setup)

    def _setup(self):
        values = declare_all(self, PARAMS)
        self.topic, self.raws, stamps, meta, self.warning = load(values['bag'], values['topic'])
        self.stamps = stamps.tolist()
        self.rate = values['rate']
        self.loop = values['loop']
        self._values = values
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=values['qos.depth'],
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
        self._pub = self.create_publisher(JointState, 'signals', qos)
        self._clock_pub = (self.create_publisher(Clock, '/clock', 10)
                           if values['publish_clock'] else None)
        self._meta_pub = None
        if values['publish_meta'] and meta:
            latched = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                                 reliability=ReliabilityPolicy.RELIABLE,
                                 durability=DurabilityPolicy.TRANSIENT_LOCAL)
            self._meta_pub = self.create_publisher(String, LIVE_META_TOPIC, latched)
            self._meta = String(data=json.dumps({self._pub.topic_name: meta}))
        self._ack_sub = None
        if self.rate == 0:
            if not values['ack_topic']:
                raise ConfigError("parameter 'rate' 0 (full speed, lossless) needs 'ack_topic': "
                                  'the topic on which the subscriber confirms the samples it '
                                  'processed; without one give a speed factor > 0')
            self._ack_sub = self.create_subscription(JointState, values['ack_topic'],
                                                     self._on_ack, 1000, raw=True)
        self._waiting_logged = False
        self.passes = 0
        self.published = 0
        self._pass = None
        self._last_progress = 0.0
        self._ack_warned = False
        self._finishing = None
        self._start_wall = None
        steady = RosClock(clock_type=ClockType.STEADY_TIME)
        self._timer = self.create_timer(self._period(), self._tick, clock=steady)
        for name in unknown_overrides(self):
            self.get_logger().warning('ignoring unknown parameter %r' % name)
        if self.warning:
            self.get_logger().warning('%s: playing the good part only' % self.warning)
        self.get_logger().info(
            'playing %d samples of %s (%s, %.6g s) on %s at %s%s'
            % (len(self.raws), values['bag'], self.topic,
               (self.stamps[-1] - self.stamps[0]) * 1e-9, self._pub.topic_name,
               'rate %g' % self.rate if self.rate else 'full speed (rate 0)',
               ', looping' if self.loop else ''))

    def _period(self):
        if self.rate == 0 or len(self.stamps) < 2:
            return 0.0005
        dt = (self.stamps[-1] - self.stamps[0]) * 1e-9 / (len(self.stamps) - 1)
        return min(0.02, max(0.001, 0.5 * dt / self.rate))

    # -- playing -----------------------------------------------------------------------------

    def _start(self, wall):
        wanted = self._values['wait_for_subscribers']
        if wanted and self._pub.get_subscription_count() < wanted:
            return False
        if self._ack_sub is not None and not self._ack_sub.get_publisher_count():
            if not self._waiting_logged:
                self._waiting_logged = True
                self.get_logger().info('rate 0: waiting for a publisher on %s to pace by'
                                       % self._ack_sub.topic_name)
            return False
        if self._meta_pub is not None and self._pass is None:
            self._meta_pub.publish(self._meta)
        self._start_wall = self._start_wall or wall
        self._pass = Pass(self.stamps, self.rate, wall, self._values['max_in_flight'])
        self._last_progress = wall
        self.passes += 1
        return True

    def _tick(self):
        wall = time.monotonic()
        if self._finishing is not None:
            self._finish_pass(wall)
            return
        if (self._pass is None or self._pass.done) and not self._start(wall):
            return
        run = self._pass
        if self.rate == 0 and run.next - run.acked >= run.window and (
                wall - self._last_progress > self._values['ack_timeout']):
            self._warn_ack()
            run.acked = run.next
        end = min(run.due(wall), run.next + MAX_BATCH)
        if end <= run.next:
            return
        publish = self._pub.publish
        for raw in self.raws[run.next:end]:
            publish(raw)
        self.published += end - run.next
        run.next = end
        self._last_progress = wall
        if self._clock_pub is not None:
            self._clock_pub.publish(Clock(clock=stamp_from_ns(self.stamps[end - 1])))
        if run.done:
            self._finishing = wall

    def _on_ack(self, raw):
        if self._pass is not None:
            self._pass.ack(stamp_ns(*read_stamp(raw)))
            self._last_progress = time.monotonic()

    def _warn_ack(self):
        if not self._ack_warned:
            self._ack_warned = True
            self.get_logger().warning(
                'no acknowledgement on %s for %g s: taking the samples in flight as processed'
                % (self._ack_sub.topic_name, self._values['ack_timeout']))

    def _finish_pass(self, wall):
        """At the end of a pass wait (up to FLUSH_TIMEOUT) until everything was taken."""
        run = self._pass
        if self.rate == 0:
            settled = run.acked >= len(self.stamps)
        else:
            settled = self._pub.wait_for_all_acked(Duration(seconds=0))
        if not settled and wall - self._finishing < FLUSH_TIMEOUT:
            return
        self._finishing = None
        if self.loop:
            self._start(wall)
            return
        self.destroy_timer(self._timer)
        took = wall - self._start_wall
        self.get_logger().info('done: published %d samples in %.3g s (%.0f samples/s)'
                               % (self.published, took, self.published / max(took, 1e-9)))
        if not self.finished.done():
            self.finished.set_result(self.published)


def _spin(node):
    rclpy.spin_until_future_complete(node, node.finished)
    if node.warning:
        node.get_logger().error('%s: only the good part was played' % node.warning)
        return 1
    return 0


def main(args=None):
    """Play the bag until its end (or Ctrl-C with ``loop``); return the exit status."""
    return run_node(args, NODE_NAME, BagPlayer, _spin,
                    lambda: usage(NODE_NAME, __doc__, [('', PARAMS)]))


if __name__ == '__main__':
    sys.exit(main())
