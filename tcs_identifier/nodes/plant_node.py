# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
plant_node: a simulated plant of the core, published sample by sample.

Publishes one ``sensor_msgs/JointState`` per sample on ``signals`` (``name``: the plant's
signals, ``position``: their values, ``header.stamp``: ``start_time + k / rate`` from the
step counter k), the true plant parameters on ``true_parameters`` (TRANSIENT_LOCAL) and,
with ``publish_clock``, ``/clock``.  A pacing thread of its own publishes each sample when
it falls due (wall time x ``time_scale``), sleeping in between; when it falls behind it
catches up in batches, so scheduling jitter never changes the number of samples or their
stamps.  The executor only serves the service and the parameters.  Service ``~/reset``
(std_srvs/Trigger) restarts the plant from rest (``services.reset: false``: not offered);
``lock_parameters`` fixes every parameter at start (:mod:`.lockdown`).  Parameters and
topics: ``docs/nodes.md``; security: docs/security.md.
"""

import copy
from fractions import Fraction
import math
import sys
import threading
import time

import rclpy
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.task import Future
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from tcs_identifier.core.plants import make_plant, PlantConfigError, signal_noise_std, simulate
from tcs_identifier.core.signals import make_signal, SignalSpecError
from tcs_identifier.core.systems import get, NAMES, SYSTEMS
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.lockdown import LOCK, lock, offered, service_specs
from tcs_identifier.nodes.messages import JointStateWriter, stamp_from_ns
from tcs_identifier.nodes.params import add_validator, ConfigError, declare_all, ParamSpec
from tcs_identifier.nodes.params import parse_yaml, require_mapping, unknown_overrides
from tcs_identifier.nodes.params import values_of
from tcs_identifier.nodes.runtime import run_node, set_up_or_destroy
from tcs_identifier.nodes.sampler import Pacer, PlantSampler, StampSchedule
from tcs_identifier.nodes.split import parse_topics, SplitPublisher
from tcs_identifier.nodes.usage import usage

NODE_NAME = 'plant_node'

#: The node's own services, each switched on or off by ``services.<name>`` at start.
SERVICES = {'reset': 'std_srvs/Trigger: restart the plant from rest'}

COMMON = (
    ParamSpec('system', 'tracking',
              'Simulated system: %s.' % '; '.join('%s (%s)' % (s.name, s.description)
                                                  for s in SYSTEMS.values()),
              read_only=True, constraints='one of: %s, or a system description file'
              % ', '.join(NAMES)),
    ParamSpec('rate', 100.0, 'Sample rate [Hz]: one JointState on signals per sample.',
              (0.1, 1000.0), read_only=True),
    ParamSpec('time_scale', 1.0,
              'Simulated seconds per wall-clock second: 1 = real time, 20 = 20 times faster.',
              (0.001, 1000.0)),
    ParamSpec('start_time', 0.0,
              'Stamp of sample 0 [s]; negative: the system clock when the simulation starts '
              '(at time_scale 1 the stamps then follow the wall clock).', (-1.0, 1e10),
              read_only=True),
    ParamSpec('duration', 0.0,
              'Simulated time [s] after which the node stops and exits (the last sample is '
              'stamped start_time + duration); 0 = run until stopped.', (0.0, 1e9)),
    ParamSpec('noise_std', 0.0,
              'Standard deviation of the Gaussian noise added to every published value.',
              (0.0, 1e6)),
    ParamSpec('noise_relative', 0.0,
              "Noise as a fraction of each signal's RMS (e.g. 0.05), the RMS of a noise-free "
              'preview of the run (duration, at most 1000 s; 300 s when unbounded); '
              'combines with noise_std as sqrt(noise_std^2 + (fraction RMS)^2).', (0.0, 1e6)),
    ParamSpec('seed', 0, 'Seed of the measurement noise; -1 = a different stream every run.',
              (-1, 2 ** 31 - 1)),
    ParamSpec('max_step', 1e-3, 'Largest RK4 substep of the simulation [s].', (1e-6, 1.0)),
    ParamSpec('publish_clock', False,
              'Also publish /clock (rosgraph_msgs/Clock) with the newest sample stamp, so '
              'nodes with use_sim_time follow the simulation.', read_only=True),
    ParamSpec('topics', '',
              'Publish the signals on separate topics instead of one JointState on signals: '
              'a YAML mapping topic -> {signals: [...], type: JointState | PointStamped, '
              "every, phase} (docs/nodes.md); '' = one JointState on signals.",
              read_only=True),
    ParamSpec('drop_every', 0,
              'Fault injection: leave out every Nth sample (N >= 2; the stamps of the others '
              'are unchanged), as a lossy link or an overflowing queue would, to see the '
              "identifier's loss rules at work (docs/trust.md); 0 = publish every sample.",
              (0, 1000000000), read_only=True),
    ParamSpec('wait_for_subscribers', 0,
              'Start the simulation once this many subscriptions are matched on signals '
              '(0 = start at once).', (0, 1000), read_only=True),
    LOCK,
    *service_specs(SERVICES),
)

INPUT_HELP = ("Signal spec of input %s as a YAML/JSON mapping, e.g. '{type: sine, amplitude: "
              "1.5, omega: 0.314159}' (types: constant, sine, multisine, square, chirp, prbs, "
              "sum; docs/signals_and_plants.md); empty = the paper's input")

_MAX_BATCH_WALL = 0.05
_MAX_BATCH = 500
_LAG_WARN = 0.5
_SUBSCRIBER_POLL = 0.01
_BEHIND_PAUSE = 5e-4


def default_parameters(system):
    """Return the registry's default plant parameters by name (none for a structured one)."""
    return dict(SYSTEMS[system].parameters)


def system_specs(system):
    """Return the ParamSpecs that depend on ``system`` (plant parameters and inputs)."""
    entry = SYSTEMS[system]
    texts = entry.parameter_help
    specs = [ParamSpec(name, float(default), 'True plant parameter: %s.' % texts.get(name, name))
             for name, default in default_parameters(system).items()]
    if entry.structured:
        specs.append(ParamSpec(system, '', entry.structure_help + '.'))
    for name in entry.inputs:
        specs.append(ParamSpec('inputs.' + name, '', INPUT_HELP % name + '.'))
    return tuple(specs)


def noise_std_of(plant, values):
    """
    Return the noise std of the published values (one, or one per signal).

    ``noise_std``, and with ``noise_relative`` per signal from the RMS of a noise-free
    preview run, as tcs-simulate takes it.
    """
    if not values['noise_relative']:
        return values['noise_std']
    duration = values['duration'] or RMS_PREVIEW
    _, clean = simulate(copy.deepcopy(plant), min(duration, MAX_PREVIEW), values['rate'])
    return signal_noise_std(clean, values['noise_std'], values['noise_relative'])


RMS_PREVIEW = 300.0   # s of preview for noise_relative when the run is unbounded
MAX_PREVIEW = 1000.0  # s of preview at most


def build_plant(system, values):
    """Build the core plant from parameter values; raises ConfigError naming the parameter."""
    inputs = {}
    for name in SYSTEMS[system].inputs:
        key = 'inputs.' + name
        spec = parse_yaml(values[key], key)
        if spec is None:
            continue
        try:
            inputs[name] = make_signal(spec)
        except SignalSpecError as exc:
            raise ConfigError('parameter %r: %s' % (key, exc)) from None
    if SYSTEMS[system].structured:
        structure = parse_yaml(values[system], system)
        if structure is not None:
            require_mapping(structure, system)
        where = 'parameter %r: ' % system
    else:
        structure = {name: values[name] for name in default_parameters(system)}
        where = ''
    try:
        return make_plant(system, structure, inputs, values['max_step'])
    except PlantConfigError as exc:
        raise ConfigError(where + str(exc)) from None


def _seed(value):
    return None if value < 0 else int(value)


def _ns(seconds):
    return int(round(Fraction(seconds) * 1_000_000_000))


class PlantNode(Node):
    """Publish the samples of a simulated plant (see the module docstring)."""

    def __init__(self, node_name: str = NODE_NAME, *, namespace: str = '', **kwargs):
        super().__init__(node_name, namespace=namespace, **kwargs)
        set_up_or_destroy(self, self._setup)

    def _setup(self):
        self.finished = Future()
        system = declare_all(self, COMMON[:1])['system']
        try:
            get(system)                 # also registers a system description file
        except PlantConfigError as exc:
            if 'unknown system' not in str(exc):
                raise ConfigError("parameter 'system': %s" % exc) from None
            raise ConfigError("parameter 'system' must be one of %s or a system description "
                              'file (docs/systems.md), got %r' % (', '.join(NAMES), system)
                              ) from None
        specs = COMMON[1:] + system_specs(system)
        values = declare_all(self, specs)
        self.system = system
        self._names = [s.name for s in specs]
        self._plant_keys = {s.name for s in system_specs(system)} | {'max_step'}
        plant = build_plant(system, values)
        self.rate = values['rate']
        self._sampler = PlantSampler(plant, self.rate, noise_std_of(plant, values),
                                     _seed(values['seed']),
                                     PlantSampler.last_index(values['duration'], self.rate))
        self._start_time = values['start_time']
        self._drop_every = values['drop_every']
        if self._drop_every == 1:
            raise ConfigError("parameter 'drop_every' must be 0 (publish every sample) or "
                              '>= 2, got 1 (nothing would be published)')
        self.dropped = 0
        self._wait_for = values['wait_for_subscribers']
        self._writer = JointStateWriter(plant.signal_names)
        self._schedule = None
        self._pacer = None
        self._lag_warned = False
        self._waiting_logged = False
        self.published = 0
        self._split = SplitPublisher(self, parse_topics(values['topics'], plant.signal_names))
        self._pub = (self._split.publishers[0] if self._split.specs else
                     self.create_publisher(JointState, 'signals', qos.sample_qos()))
        self._truth_pub = self.create_publisher(JointState, 'true_parameters',
                                                qos.latched_qos())
        self._clock_pub = (self.create_publisher(Clock, '/clock', qos.output_qos(10))
                           if values['publish_clock'] else None)
        if offered(values, 'reset'):
            self.create_service(Trigger, '~/reset', self._on_reset)
        self._time_scale = values['time_scale']
        # The pacing thread publishes; the executor thread serves the service and the
        # parameters.  Both change the sampler and the pacer only while holding _lock.
        self._lock = threading.Lock()
        self._wake = threading.Event()
        self._stopping = False
        self.failure = None
        self._done_guard = self.create_guard_condition(self._finish)
        add_validator(self, self._apply)
        if values[LOCK.name]:
            lock(self)
        for name in unknown_overrides(self):
            self.get_logger().warning('ignoring unknown parameter %r (not a parameter of '
                                      'plant_node with system %s)' % (name, system))
        self.get_logger().info(
            'simulating %s at %g Hz, time_scale %g, %s: publishing %s on %s'
            % (system, self.rate, self._time_scale,
               'for %g s' % values['duration'] if values['duration'] > 0 else 'until stopped',
               ' '.join(plant.signal_names), self._pub.topic_name))
        # The thread starts when the node is first spun (a zero-period timer), not here:
        # run_node freezes the heap between the two, which holds the GIL for tens of ms.
        self._thread = threading.Thread(target=self._pace, name='plant_node pacing',
                                        daemon=True)
        self._starter = self.create_timer(0.0, self._start_pacing)

    def _start_pacing(self):
        self.destroy_timer(self._starter)
        if not self._thread.is_alive() and not self._stopping:
            self._thread.start()

    def destroy_node(self):
        """Stop the pacing thread, then destroy the node."""
        thread = getattr(self, '_thread', None)
        if thread is not None and thread.is_alive():
            self._stopping = True
            self._wake.set()
            thread.join(timeout=5.0)
        return super().destroy_node()

    # -- publishing --------------------------------------------------------------------------

    def _pace(self):
        """Publish each sample when due, sleeping in between (the pacing thread)."""
        try:
            while not self._stopping:
                with self._lock:
                    wait = self._publish_due()
                if wait is None:
                    break
                if wait > 0 and self._wake.wait(wait):
                    self._wake.clear()
            else:
                return
        except Exception as exc:  # noqa: B902 - say why the stream stopped, never hide it
            if self._stopping or not self.context.ok():
                return      # shutting down (Ctrl-C): publishing may fail, nothing is wrong
            self.failure = '%s: %s' % (type(exc).__name__, exc)
            self.get_logger().error('stopped publishing: ' + self.failure)
        self._done_guard.trigger()

    def _max_batch(self):
        return max(1, min(_MAX_BATCH, int(math.ceil(_MAX_BATCH_WALL * self.rate
                                                    * self._time_scale))))

    def _start(self):
        pubs = self._split.publishers or [self._pub]
        if self._wait_for and min(p.get_subscription_count() for p in pubs) < self._wait_for:
            if not self._waiting_logged:
                self._waiting_logged = True
                self.get_logger().info('waiting for %d subscriber(s) on %s'
                                       % (self._wait_for, self._pub.topic_name))
            return False
        truth = self._truth_writer()        # a few ms: before the clock starts
        start_ns = time.time_ns() if self._start_time < 0 else _ns(self._start_time)
        self._schedule = StampSchedule(self.rate, start_ns)
        self._pacer = Pacer(self.rate, self._time_scale, time.monotonic())
        self._publish_truth(truth)
        return True

    def _publish_due(self):
        """
        Publish the samples due now; return the seconds until the next one is due.

        None: the last sample is out.  A full batch while behind returns a short pause, so
        the executor thread still gets its turn.
        """
        if self._pacer is None and not self._start():
            return _SUBSCRIBER_POLL
        wall = time.monotonic()
        sampler = self._sampler
        if sampler.done:
            return None
        k_end = min(self._pacer.due(wall), sampler.next_k + self._max_batch() - 1)
        k0, values = sampler.take(k_end)
        stamp_ns = self._schedule.stamp_ns
        drop = self._drop_every
        sent = 0
        for i in range(values.shape[0]):
            k = k0 + i
            if drop and k % drop == drop - 1:
                continue
            if self._split.specs:
                self._split.publish(k, stamp_ns(k), values[i])
            else:
                self._pub.publish(self._writer.fill_ns(stamp_ns(k), values[i]))
            sent += 1
        self.published += sent
        self.dropped += values.shape[0] - sent
        if self._clock_pub is not None and values.shape[0]:
            self._clock_pub.publish(Clock(clock=stamp_from_ns(stamp_ns(k0 + values.shape[0]
                                                                       - 1))))
        if not self._lag_warned and self._pacer.lag(wall, sampler.next_k) > (
                _LAG_WARN * self._time_scale):
            self._lag_warned = True
            self.get_logger().warning(
                'falling behind: cannot publish %g samples/s (rate %g Hz x time_scale %g); '
                'stamps stay exact, the stream is just slower than asked'
                % (self.rate * self._time_scale, self.rate, self._time_scale))
        if sampler.done:
            return None
        sampler.prepare()
        wait = self._pacer.wall_of(sampler.next_k) - time.monotonic()
        return max(wait, _BEHIND_PAUSE if values.shape[0] >= self._max_batch() else 0.0)

    def _finish(self):
        if self.finished.done():
            return
        if self.failure is not None:
            self.finished.set_result(None)
            return
        self.get_logger().info('done: published %d samples, last stamp %.9g s%s'
                               % (self.published, self.stamp(self._sampler.next_k - 1),
                                  ' (%d left out: drop_every %d)'
                                  % (self.dropped, self._drop_every) if self.dropped else ''))
        self.finished.set_result(self.published)

    def flush(self, timeout=2.0):
        """Wait until subscribers acknowledged every published sample (or ``timeout`` s)."""
        return self._pub.wait_for_all_acked(Duration(seconds=timeout))

    def stamp(self, k):
        """Return the stamp of sample k in seconds (None before the simulation started)."""
        if self._schedule is None:
            return None
        return self._schedule.stamp_ns(k) * 1e-9

    def _truth_writer(self):
        return JointStateWriter(list(self._sampler.plant.parameters))

    def _publish_truth(self, writer=None):
        plant = self._sampler.plant
        writer = writer or self._truth_writer()
        stamp = self._schedule.stamp_ns(self._sampler.next_k)
        self._truth_pub.publish(writer.fill_ns(stamp, list(plant.parameters.values())))

    @property
    def plant(self):
        """Return the core plant being simulated."""
        return self._sampler.plant

    # -- service and parameters -------------------------------------------------------------

    def _on_reset(self, request, response):
        with self._lock:
            self._sampler.restart()
        self._wake.set()
        response.success = True
        if self._schedule is None:
            response.message = 'simulation not started yet; it will start from rest'
        else:
            response.message = ('plant restarted from rest at sample %d (stamp %.9g s); '
                                'stamps keep increasing' % (self._sampler.next_k,
                                                            self.stamp(self._sampler.next_k)))
        self.get_logger().info(response.message)
        return response

    def _apply(self, changes):
        with self._lock:
            self._apply_locked(changes)
        self._wake.set()

    def _apply_locked(self, changes):
        values = values_of(self, self._names)
        values.update(changes)
        plant = None
        if self._plant_keys & set(changes):
            plant = build_plant(self.system, values)
        if plant is not None:
            self._sampler.replace_plant(plant)
            if self._schedule is not None:
                self._publish_truth()
            self.get_logger().info('plant rebuilt (%s): restarting from rest at sample %d'
                                   % (', '.join(sorted(self._plant_keys & set(changes))),
                                      self._sampler.next_k))
        if {'noise_std', 'noise_relative', 'seed'} & set(changes) or (
                plant is not None and values['noise_relative']):
            self._sampler.set_noise(noise_std_of(self._sampler.plant, values),
                                    _seed(values['seed']))
        if 'duration' in changes:
            self._sampler.last_k = PlantSampler.last_index(values['duration'], self.rate)
        if 'time_scale' in changes:
            self._time_scale = values['time_scale']
            if self._pacer is not None:
                self._pacer.rescale(self._time_scale, time.monotonic())


def _spin(node):
    rclpy.spin_until_future_complete(node, node.finished)
    if node.failure is not None:
        return 1
    if node.finished.done():
        node.flush()


def main(args=None):
    """Run plant_node until ``duration`` is reached, Ctrl-C or shutdown; return the status."""
    return run_node(args, NODE_NAME, PlantNode, _spin, lambda: usage(
        NODE_NAME, __doc__,
        [('', COMMON)] + [('system %s' % name, system_specs(name)) for name in NAMES]))


if __name__ == '__main__':
    sys.exit(main())
