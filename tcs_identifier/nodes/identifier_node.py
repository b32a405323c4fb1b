# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
identifier_node: online identification of a plant from its JointState samples.

Subscribes to ``signals`` (sensor_msgs/JointState), maps the names the model needs
(``signal_map.<signal>``), and feeds every sample to a :class:`~.core.session.Session`
(the sample gate, the time origin and the core :class:`Identifier`: the same path as
``tcs-identify``), with dt taken from the stamps.  After each processed sample it
publishes, stamped with that sample's stamp: ``estimates`` (model parameters),
``parameters`` (physical parameters) and ``prediction_errors`` (e per model equation);
about once a second ``/diagnostics``.  Services: ``~/reset`` (std_srvs/Trigger) and
``~/enable_adaptation`` (std_srvs/SetBool) and ``~/save`` (std_srvs/Trigger), each
switched off by ``services.<name>: false``.  Gains and filter constants are parameters
that can be changed while it runs, unless the node was started with ``lock_parameters``
(:mod:`.lockdown`).  Parameters and topics: ``docs/nodes.md``; security: docs/security.md.
"""

import os
import sys
import time

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import JointState
from std_srvs.srv import SetBool, Trigger

from tcs_identifier.core.analysis.live import LiveAnalysis
from tcs_identifier.core.derive import DeriveError, resolve
from tcs_identifier.core.guarded import admissible, health
from tcs_identifier.core.identifier import Identifier, SampleError
from tcs_identifier.core.laws import LAWS, parameter_options
from tcs_identifier.core.models import compile_model, load_model, unresolved
from tcs_identifier.core.outputs import marks, OUTPUTS
from tcs_identifier.core.samples import DROP, REJECTED, SampleGate, Verdict
from tcs_identifier.core.segments import DEFAULT_GAP_FACTOR
from tcs_identifier.core.session import Session
from tcs_identifier.core.summary import excitation_levels, physical_identifiable
from tcs_identifier.data.errors import DataError
from tcs_identifier.data.jointstate import split_ns, stamp_ns
from tcs_identifier.data.multisource import SourceError
from tcs_identifier.data.recording import read_for_model
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.latency import LatencyMeter
from tcs_identifier.nodes.lockdown import LOCK, lock, offered, service_specs
from tcs_identifier.nodes.messages import diagnostic_status, ERROR, JointStateWriter, NS_PER_S
from tcs_identifier.nodes.messages import OK, RawSampleReader, SignalMap, WARN
from tcs_identifier.nodes.params import add_validator, ConfigError, declare_all, ParamSpec
from tcs_identifier.nodes.params import unknown_overrides, values_of
from tcs_identifier.nodes.persistence import PERSISTENCE, resume_from, save_target, Saver
from tcs_identifier.nodes.runtime import run_node, set_up_or_destroy, spin_with
from tcs_identifier.nodes.topics import graph_problems, make_latency, make_multisource
from tcs_identifier.nodes.topics import message_class
from tcs_identifier.nodes.topics import QosWatch, source_specs
from tcs_identifier.nodes.usage import usage as usage_text

NODE_NAME = 'identifier_node'

MARK_PERIOD = 1.0
"""Least seconds of sample stamps between two evaluations of the trust marks on the outputs
(and at once after a disturbance, a reset or a change of the law or gains); offline the
marks are judged after each second of data too."""
MARK_SAMPLES = 100
"""Least processed samples between two such evaluations (one costs 0.2-0.5 ms: at most a
few us per sample even when a 100 Hz stream is replayed at full speed)."""

#: The node's own services, each switched on or off by ``services.<name>`` at start.
SERVICES = {
    'reset': 'std_srvs/Trigger: estimates back to their initial values',
    'enable_adaptation': 'std_srvs/SetBool: freeze or resume the law',
    'save': 'std_srvs/Trigger: write the estimates and state to save_path',
}

STATIC = (
    LOCK,
    *service_specs(SERVICES),
    ParamSpec('model', 'tracking',
              'Identification model: a shipped name (tracking, corrector) or the path of a '
              'model file (docs/models.md).', read_only=True),
    ParamSpec('derive_from', '',
              "A recording (CSV or bag) from which the model's auto values (mu, chi, the "
              'excitation window; docs/models.md, "Derived values") are derived, as '
              "tcs-identify derives them from its data; '' and such a model: refused.",
              read_only=True),
    ParamSpec('qos.profile', 'reliable',
              "QoS of the signals subscription: 'reliable' (RELIABLE) or 'sensor_data' "
              '(BEST_EFFORT, as qos_profile_sensor_data); both KEEP_LAST qos.depth.',
              read_only=True, constraints='reliable | sensor_data'),
    ParamSpec('qos.depth', qos.DEFAULT_SAMPLE_DEPTH,
              'Queue depth of the signals subscription (1000 holds 1 s at 1 kHz).',
              (1, 100000), read_only=True),
    ParamSpec('executor', 'events',
              "rclpy executor of identifier_node's process: 'events' "
              '(rclpy.experimental.EventsExecutor, run as a spin_once loop: about twice '
              "the sample throughput) or 'single' (SingleThreadedExecutor).",
              read_only=True, constraints='events | single'),
    ParamSpec('diagnostics_period', 1.0, 'Period of /diagnostics [s of wall-clock time].',
              (0.05, 3600.0), read_only=True),
    ParamSpec('publish_every', 1,
              'Publish estimates, parameters and prediction_errors after every Nth processed '
              'sample (1 = every sample).', (1, 100000)),
    ParamSpec('loop_threshold', 1.0,
              'A stamp more than this many seconds before the last one means the stream '
              'restarted (a bag replayed in a loop): the identifier resets. Smaller steps '
              'back are dropped.', (1e-6, 1e9)),
    *(ParamSpec('publish.' + o.topic, o.publish,
                'Publish %s (sensor_msgs/JointState) after each processed sample.'
                % o.description, read_only=True) for o in OUTPUTS),
    *PERSISTENCE,
    ParamSpec('untrusted_as_nan', False,
              'Publish NaN as the value (position) of every output value the trust rule '
              'does not trust (effort 0), for consumers that must not read such numbers.'),
    ParamSpec('gap_factor', DEFAULT_GAP_FACTOR,
              'A step longer than this many nominal sample periods is a gap: the filters '
              'restart from the new sample, the estimates are kept (docs/trust.md).',
              (1.6, 1e9)),
)

_POSITIVE = (0.0, 1e12)
EXECUTORS = ('events', 'single')


def model_specs(model):
    """Return the ParamSpecs that depend on the model (signal map, gains, constants)."""
    specs = [ParamSpec('signal_map.' + s, s,
                       'JointState name that carries the model signal %s.' % s)
             for s in model.signals]
    specs += [ParamSpec('chi.' + e.name, float(e.chi),
                        'Observer gain chi of equation %s (> 0).' % e.name, _POSITIVE)
              for e in model.equations]
    specs += [ParamSpec('gamma.' + p, float(model.gamma[p]),
                        'Adaptation gain gamma of %s (> 0).' % p, _POSITIVE)
              for p in model.params]
    specs += law_specs(model)
    specs += [ParamSpec('constants.' + c, float(v),
                        'Model constant %s (e.g. a filter pole). Changing it rebuilds the '
                        'identifier: the estimates restart from their initial values.' % c)
              for c, v in model.constants.items()]
    return tuple(specs)


def _group(values, prefix):
    n = len(prefix)
    return {k[n:]: v for k, v in values.items() if k.startswith(prefix)}


def law_specs(model):
    """
    Return the ParamSpecs ``law`` and ``law.<option>`` (the options of every registered law).

    Each option's declaration (:mod:`tcs_identifier.core.laws`) gives its default, help,
    type and range; the default is the model file's value where its law has the option.
    """
    name = model.law['type']
    specs = [ParamSpec('law', name,
                       'Adaptation law (%s); changing it at run time keeps the estimates.'
                       % ', '.join(sorted(LAWS)), constraints=' | '.join(sorted(LAWS)))]
    laws = [LAWS[name]] + [LAWS[k] for k in sorted(LAWS) if k != name]
    for option in parameter_options(laws).values():
        owner = next(law for law in laws if option.name in {o.name for o in law.options})
        value = model.law[option.name] if option.name in model.law else \
            owner.check_options({})[option.name]
        users = [law.name for law in laws if option.name in {o.name for o in law.options}]
        specs.append(ParamSpec('law.' + option.name, option.kind(value),
                               '%s [law %s]' % (option.description, ', '.join(sorted(users))),
                               option.limits, constraints=' | '.join(option.choices)))
    return specs


def _law_options(values, changes=None):
    """
    Return ``type`` and the options of the chosen law from parameter values.

    With ``changes``, only the options changed there (and ``type`` if it changed).
    """
    name = values['law']
    keys = changes if changes is not None else values
    out = {o.name: values['law.' + o.name] for o in LAWS[name].options
           if o.parameter and 'law.' + o.name in keys}
    if changes is None or 'law' in changes:
        out['type'] = name
    return out


def check_gains(scratch, values, changes=None):
    """
    Check gain and law parameters on a scratch Identifier; ConfigError names the first bad.

    ``values`` are all parameter values; ``changes`` (default: all of them) those to check.
    """
    changes = values if changes is None else changes
    for key, value in changes.items():
        try:
            if key.startswith('chi.'):
                scratch.set_gains(chi={key[4:]: value})
            elif key.startswith('gamma.'):
                scratch.set_gains(gamma={key[6:]: value})
        except ValueError as exc:
            raise ConfigError('parameter %r: %s' % (key, exc)) from None
    if 'law' in changes and values['law'] not in LAWS:
        raise ConfigError("parameter 'law' must be one of %s, got %r"
                          % (', '.join(sorted(LAWS)), values['law']))
    saved = scratch.law_options
    try:
        options = _law_options(values)
        options.pop('type')
        for option, value in options.items():
            key = 'law.' + option
            if key in changes or 'law' in changes:
                try:
                    scratch.set_gains(law_options={'type': values['law'], option: value})
                except ValueError as exc:
                    raise ConfigError('parameter %r: %s' % (key, exc)) from None
    finally:
        scratch.set_gains(law_options=saved)


def build_model(name, constants=None, resolved=None):
    """
    Load the model, with ``constants`` replacing the file's; ConfigError on failure.

    ``resolved``: the model with its auto values derived (:func:`derive_model`), whose
    file content the constants then change.
    """
    try:
        model = resolved or load_model(name)
    except ValueError as exc:       # ModelError or ExpressionError, as tcs-identify says
        raise ConfigError('parameter %r: %s' % ('model', exc)) from None
    changed = sorted(c for c, v in (constants or {}).items() if model.constants.get(c) != v)
    if changed:
        try:
            if resolved is not None:
                model = compile_model(dict(resolved.raw, constants=dict(constants)),
                                      resolved.source)
            else:
                model = load_model(name, overrides={'constants': dict(constants)})
        except ValueError as exc:   # ModelError or ExpressionError
            raise ConfigError('parameter %s: %s' % (', '.join(
                "'constants.%s'" % c for c in changed), exc)) from None
    return model


def derive_model(model, values):
    """
    Return ``model`` with its auto values derived from the recording ``derive_from``.

    The same rules as ``tcs-identify`` on the same data (:mod:`..core.derive`); ConfigError
    naming the parameter when there is no recording or it cannot give them.
    """
    path = values.get('derive_from') or ''
    if not path:
        raise ConfigError("parameter 'model': model '%s' has auto values (%s): give "
                          'derive_from (a recording of the plant, CSV or bag) or set them in '
                          'the model file (docs/models.md, "Derived values")'
                          % (model.name, unresolved(model)))
    try:
        t, v = read_for_model(os.path.expanduser(path), model.signals, values)
        return resolve(model, t, v)[0]
    except (DataError, DeriveError, SourceError) as exc:
        raise ConfigError("parameter 'derive_from': %s" % exc) from None


def warm_up(model):
    """
    Return a scratch Identifier that has run a few samples.

    The core's compiled kernels load on the first step (a few hundred ms): better while
    the node starts than on the first sample of a 1 kHz stream.
    """
    scratch = Identifier(model)
    n = len(scratch.signal_names)
    for k in range(3):
        try:
            scratch.step(0.01 * k, [0.5 + 0.1 * k + 0.01 * i for i in range(n)])
        except SampleError:
            break
    scratch.physical()
    scratch.identifiability()
    scratch.reset()
    return scratch


def build_identifier(model, values):
    """Return an Identifier for ``model`` with the gains of ``values`` (checked first)."""
    ident = Identifier(model)
    check_gains(Identifier(model), values)
    ident.set_gains(chi=_group(values, 'chi.'), gamma=_group(values, 'gamma.'),
                    law_options=_law_options(values))
    return ident


class IdentifierNode(Node):
    """Identify the model's parameters from the samples on ``signals`` (module docstring)."""

    def __init__(self, node_name: str = NODE_NAME, *, namespace: str = '', **kwargs):
        super().__init__(node_name, namespace=namespace, **kwargs)
        set_up_or_destroy(self, self._setup)

    def _setup(self):
        self._open(self._configure())
        self._announce()

    def _declare(self, specs):
        """Declare the specs not declared yet (a managed node configured again); get all."""
        values = declare_all(self, [s for s in specs if not self.has_parameter(s.name)])
        values.update(values_of(self, [s.name for s in specs if s.name not in values]))
        return values

    def _configure(self):
        """Read the parameters, load the model, build the session, compile the kernels."""
        values = self._declare(STATIC)
        self._model_name = values['model']
        model = build_model(self._model_name)
        self._resolved = None
        if model.auto:
            # The signal map and sources do not depend on the auto values: read the
            # recording with them, then declare the rest from the resolved model.
            first = [s for s in model_specs(model) if s.name.startswith('signal_map.')]
            values.update(self._declare(first + list(source_specs(model))))
            model = self._resolved = derive_model(model, values)
        specs = model_specs(model) + source_specs(model)
        values.update(self._declare(specs))
        self._names = [s.name for s in STATIC + specs]
        constants = _group(values, 'constants.')
        if constants != model.constants:
            model = build_model(self._model_name, constants, self._resolved)
        self._signal_map = self._make_map(model, values)
        self._reader = RawSampleReader(self._signal_map)
        self._multi = make_multisource(values, model)
        self._latency = LatencyMeter()
        self._scratch = warm_up(model)
        gate = SampleGate(model.signals, values['loop_threshold'], values['gap_factor'])
        self.session = Session(build_identifier(model, values), gate, policy='drop',
                               latency=make_latency(values, model))
        resume_from(self, self.session, values)
        self._save_path = save_target(self, values)
        self.analysis = LiveAnalysis(model)     # the paper's analysis, in /diagnostics
        self._publish_every = values['publish_every']
        self._as_nan = values['untrusted_as_nan']
        self._marks = self._marks_key = None
        if values['executor'] not in EXECUTORS:
            raise ConfigError("parameter 'executor' must be one of %s, got %r"
                              % (', '.join(EXECUTORS), values['executor']))
        self.executor_kind = values['executor']
        if values['qos.profile'] not in qos.SAMPLE_PROFILES:
            raise ConfigError("parameter 'qos.profile' must be one of %s, got %r"
                              % (', '.join(qos.SAMPLE_PROFILES), values['qos.profile']))
        self._since_publish = 0
        self.last_stamp = None
        self._lost_logged = set()
        return values

    def _open(self, values):
        """Create the publishers, the signals subscription, the services and the timer."""
        # Outputs without rclpy's default QoS-event handlers: each adds waitables that the
        # executor checks on every sample (a subscriber with an incompatible QoS is still
        # reported on its own side).
        out = qos.output_qos()
        quiet = PublisherEventCallbacks(use_default_callbacks=False)
        # One publisher per output of the registry that is switched on (publish.<topic>).
        self.output_publishers = {
            o.topic: self.create_publisher(JointState, o.topic, out, event_callbacks=quiet)
            for o in OUTPUTS if values['publish.' + o.topic]}
        self._make_writers('')
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', out,
                                               event_callbacks=quiet)
        sample_qos = qos.sample_qos(values['qos.profile'], values['qos.depth'])
        self._qos_watch = QosWatch(self)
        if self._multi is None:
            # raw=True: the callback gets the CDR bytes, which RawSampleReader reads without
            # building a message object for every sample.
            self._sub = self.create_subscription(
                JointState, 'signals', self._on_sample, sample_qos, raw=True,
                event_callbacks=self._qos_watch.callbacks(lambda: self._sub.topic_name,
                                                          sample_qos, self.on_message_lost))
            self._input_subs = (self._sub,)
        else:
            self._subscribe_sources(sample_qos)
            self._input_subs = tuple(self._source_subs.values())
        handlers = {'reset': (Trigger, self._on_reset),
                    'enable_adaptation': (SetBool, self._on_enable),
                    'save': (Trigger, Saver(self, lambda: self.session, self._save_path))}
        self._own_services = tuple(self.create_service(kind, '~/' + name, handler)
                                   for name, (kind, handler) in handlers.items()
                                   if offered(values, name))
        self._last_diag = (time.monotonic(), 0, 0, 0, 0)
        self._diag_timer = self.create_timer(values['diagnostics_period'],
                                             self._publish_diagnostics,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _announce(self):
        """Route parameter changes through ``_apply``; warn about unknown ones; log the set-up."""
        model = self.ident.model
        add_validator(self, self._apply)
        if self.get_parameter(LOCK.name).value:
            lock(self)
            self.get_logger().info('lock_parameters: every parameter keeps its start value; '
                                   'set_parameters is refused')
        for name in unknown_overrides(self):
            if name.startswith(('signal_map.', 'chi.', 'gamma.', 'constants.', 'law.',
                                'source.', 'align.')):
                self.get_logger().warning(
                    'ignoring unknown parameter %r (model %s has signals %s, equations %s, '
                    'parameters %s)' % (name, model.name, ' '.join(model.signals),
                                        ' '.join(model.output_names), ' '.join(model.params)))
            else:
                self.get_logger().warning(
                    'ignoring unknown parameter %r (not a parameter of %s; see docs/nodes.md)'
                    % (name, NODE_NAME))
        self._warned_rate = False
        self.get_logger().info(
            'identifying model %s (%s) from %s: signals %s (signal_map: %s)'
            % (model.name, ', '.join(self.ident.parameter_names),
               self.resolve_topic_name('signals' if self._multi is None else self._multi.master),
               ' '.join(model.signals), self._signal_map.describe() if self._multi is None
               else self._multi.describe()))

    @property
    def ident(self):
        """Return the session's Identifier."""
        return self.session.identifier

    @property
    def gate(self):
        """Return the session's SampleGate."""
        return self.session.gate

    # -- samples -----------------------------------------------------------------------------

    def _on_sample(self, raw):
        sec, nanosec, values, msg = self._reader.read(raw)
        if msg is not None and len(set(msg.name)) != len(msg.name):
            # As the bag readers do: a message naming a signal twice is refused.
            verdict = self.gate.record(Verdict(
                'bad_names', DROP, None, 'sample at t=%d.%09d s has duplicate JointState '
                'names %s; dropped' % (sec, nanosec, ' '.join(msg.name))))
            self._report(verdict, raw, msg)
            return
        verdict = self.session.feed(stamp_ns(sec, nanosec), values)
        if verdict.reason != 'ok':
            self._report(verdict, raw, msg)
        if verdict.processed:
            self._processed(verdict, sec, nanosec)

    def _processed(self, verdict, sec, nanosec):
        """After a processed sample: the analysis, the last stamp, the outputs when due."""
        self.analysis.add(self.ident.t, verdict.values, self.ident)
        self.last_stamp = (sec, nanosec)
        self._since_publish += 1
        if self._since_publish >= self._publish_every:
            self._since_publish = 0
            self._publish_outputs(sec, nanosec)

    def _subscribe_sources(self, sample_qos):
        """Subscribe to every topic of the signal sources (docs/nodes.md, several topics)."""
        self._expected = {self.resolve_topic_name(t): r.msgtype
                          for t, r in self._multi.readers.items()}
        for problem in graph_problems(self, self._expected):
            if problem.startswith('type mismatch'):
                raise ConfigError('signal sources: %s' % problem)
        self._source_subs = {}
        for topic, reader in self._multi.readers.items():
            sub = self.create_subscription(
                message_class(reader.msgtype), topic,
                lambda msg, t=topic: self._on_source(t, msg), sample_qos,
                event_callbacks=self._qos_watch.callbacks(
                    lambda t=topic: self._source_subs[t].topic_name, sample_qos,
                    self.on_message_lost))
            self._source_subs[topic] = sub
        self._sub = self._source_subs[self._multi.master]
        self._stale_logged = False

    def _on_source(self, topic, msg):
        got = self._multi.take(topic, msg, self.get_clock().now().nanoseconds)
        if got.rejected and not self._stale_logged:
            self._stale_logged = True
            self.get_logger().warning('%s [alignment: logged once; counted in /diagnostics]'
                                      % got.rejected[0])
        for stamp, row in got.samples:
            verdict = self.session.feed(stamp, row)
            if verdict.reason != 'ok':
                self._report(verdict, None, None)
            if verdict.processed:
                self._processed(verdict, *split_ns(stamp))

    def on_message_lost(self, topic, info):
        """
        Take a message-lost event of ``topic`` (rclpy's; the middleware lost messages).

        Counted with the lost samples, and the next sample restarts the segment, as after a
        gap (:meth:`.session.Session.report_lost`, docs/trust.md); logged once per topic.
        """
        count = int(info.total_count_change)
        if count <= 0:
            return
        self.session.report_lost(count, '%d message(s) on %s reported lost by the middleware'
                                 % (count, topic))
        if topic not in self._lost_logged:
            self._lost_logged.add(topic)
            self.get_logger().warning(
                'the middleware reports %d message(s) on %s lost (total %d): the next sample '
                'restarts the filters [logged once; counted in /diagnostics]'
                % (count, topic, int(info.total_count)))

    def _make_writers(self, frame_id):
        """Build the output messages (the inputs' ``frame_id`` goes on every output)."""
        self._frame_id = frame_id
        self._outputs = tuple((o.topic, o.now, self.output_publishers[o.topic],
                               JointStateWriter(o.names(self.ident), frame_id, marked=True))
                              for o in OUTPUTS if o.topic in self.output_publishers)
        self._marks = None          # new writers: their marks are set at the next publish

    def trust_marks(self):
        """
        Return per output topic (std, trusted) of the trust rule's verdict (docs/nodes.md).

        The verdict is :meth:`.core.guarded.Guard.verdict`, the diagnostics' own; it is
        evaluated again once :data:`MARK_PERIOD` s of stamps and :data:`MARK_SAMPLES`
        processed samples have passed, and at once when a
        disturbance (gap, loss, reset, divergence), a step back of the stamps, a new
        identifier or a parameter change makes the kept one stale.
        """
        guard = self.session.guard
        led = guard.ledger
        since = led.events[-1] if led.events else None
        t = self.ident.t
        count = self.gate.processed
        old = self._marks_key
        if (self._marks is None or t is None or old[0] is not guard or old[1] is not since
                or old[2] is not led.diverged or t < old[3]
                or (count >= old[4] and t >= old[5])):
            self._marks = marks(self.ident, guard.verdict())
            self._marks_key = (guard, since, led.diverged, -np.inf if t is None else t,
                               count + MARK_SAMPLES,
                               np.inf if t is None else t + MARK_PERIOD * (1.0 - 1e-9))
            # Per topic: 1.0 where trusted, NaN where not (untrusted_as_nan: value * mask).
            self._nan_masks = {k: np.where(ok > 0.0, 1.0, np.nan)
                               for k, (_, ok) in self._marks.items()}
            for topic, _, _, writer in self._outputs:
                writer.set_marks(*self._marks[topic])
        return self._marks

    def _publish_outputs(self, sec, nanosec):
        # One JointState: its frame_id; several topics: the master's (docs/nodes.md).
        frame = self._reader.frame_id if self._multi is None else self._multi.frame_id
        if frame != self._frame_id:
            self._make_writers(frame)
        ident = self.ident
        self.trust_marks()          # the writers carry the marks (velocity, effort)
        masks = self._nan_masks if self._as_nan else None
        for topic, now, pub, writer in self._outputs:
            values = now(ident)
            if masks is not None:
                values = values * masks[topic]
            pub.publish(writer.fill_sec(sec, nanosec, values))
        self._latency.add(time.time_ns() - (sec * NS_PER_S + nanosec))

    def _report(self, verdict, raw, msg):
        """Log a verdict other than ok (``msg``: the sample if it was deserialized)."""
        log = self.get_logger()
        count = self.gate.counts[verdict.reason]
        if verdict.reason == 'loop':
            log.warning('%s (loop reset #%d)' % (verdict.message, count))
        elif verdict.first:
            extra = ''
            if verdict.reason == 'missing' and raw is not None:
                if msg is None:
                    msg = deserialize_message(raw, JointState)
                extra = ('; JointState names received: %s; signal_map: %s'
                         % (' '.join(msg.name) or 'none', self._signal_map.describe()))
            log.warning('%s%s [%s: logged once; counted in /diagnostics]'
                        % (verdict.message, extra, verdict.reason))

    # -- services ----------------------------------------------------------------------------

    def _on_reset(self, request, response):
        self.session.reset('~/reset')
        self._marks = None
        response.success = True
        response.message = ('estimates reset to their initial values; the next sample starts '
                            'the identification afresh')
        self.get_logger().info(response.message)
        return response

    def _on_enable(self, request, response):
        self.ident.adaptation = bool(request.data)
        response.success = True
        response.message = ('adaptation enabled' if request.data else
                            'adaptation frozen: estimates held, observer still running')
        self.get_logger().info(response.message)
        return response

    # -- parameters --------------------------------------------------------------------------

    def _make_map(self, model, values):
        mapping = _group(values, 'signal_map.')
        for s, name in mapping.items():
            if not name.strip():
                raise ConfigError("parameter 'signal_map.%s' must name a JointState entry, "
                                  "got ''" % s)
        return SignalMap(model.signals, mapping)

    def _apply(self, changes):
        values = values_of(self, self._names)
        values.update(changes)
        model = self.ident.model
        signal_map = self._make_map(model, values)
        rebuild = any(k.startswith('constants.') for k in changes)
        if rebuild:
            model = build_model(self._model_name, _group(values, 'constants.'), self._resolved)
            new = build_identifier(model, values)
            new.adaptation = self.ident.adaptation
        else:
            check_gains(self._scratch, values, changes)
            new = None
        gate_args = (values['loop_threshold'], values['gap_factor'])
        SampleGate(model.signals, *gate_args)
        problem = admissible(new if new is not None else self._scratch, self.gate.nominal_period)
        if problem:
            raise ConfigError(problem)
        # Everything is checked: apply.
        if new is not None:
            self.session.identifier = new
            self.analysis = LiveAnalysis(model)
            self._scratch = warm_up(model)
            self.get_logger().info('model constants changed (%s): identifier rebuilt, '
                                   'estimates reset' % ', '.join(sorted(
                                       k for k in changes if k.startswith('constants.'))))
        elif any(k == 'law' or k.startswith(('chi.', 'gamma.', 'law.')) for k in changes):
            before = self.ident.law_name
            self.ident.set_gains(chi=_group(values, 'chi.'), gamma=_group(values, 'gamma.'),
                                 law_options=_law_options(values, changes))
            if self.ident.law_name != before:
                self.get_logger().info('law switched from %s to %s; estimates kept'
                                       % (before, self.ident.law_name))
        if signal_map.mapping != self._signal_map.mapping:
            self._reader = RawSampleReader(signal_map)
        self._signal_map = signal_map
        self.gate.loop_threshold, self.gate.gap_factor = gate_args
        self._publish_every = values['publish_every']
        self._as_nan = values['untrusted_as_nan']
        self._marks = None          # gains, law or mapping changed: judge afresh

    # -- diagnostics -------------------------------------------------------------------------

    def diagnostic_status(self):
        """Return the DiagnosticStatus of the model now (see docs/nodes.md)."""
        ident, gate = self.ident, self.gate
        now = time.monotonic()
        wall0, received0, processed0, rejected0, loops0 = self._last_diag
        received = gate.received
        d_received = received - received0
        d_processed = gate.processed - processed0
        d_rejected = gate.rejected - rejected0
        d_loops = gate.counts['loop'] - loops0
        rate = d_received / (now - wall0) if now > wall0 else 0.0
        self._last_diag = (now, received, gate.processed, gate.rejected, gate.counts['loop'])
        check = ident.identifiability()
        model = ident.model
        phys_ok = physical_identifiable(ident, check.identifiable)
        weak = [p for p, ok in check.identifiable.items() if not ok]
        finite = bool(np.all(np.isfinite(ident.estimates)))
        if not finite:
            level, message = ERROR, 'estimates are not finite'
        elif d_received and not d_processed:
            reasons = [r for r in REJECTED if gate.counts[r]]
            level, message = ERROR, ('all %d samples since the last report were rejected (%s)'
                                     % (d_received, ', '.join(reasons)))
        elif not received:
            level, message = WARN, 'no samples received on %s yet' % self._sub.topic_name
        elif not d_received:
            level, message = WARN, 'no new samples on %s' % self._sub.topic_name
        elif weak:
            level, message = WARN, ('not identifiable with this excitation: %s'
                                    % ', '.join(weak))
        elif d_rejected or d_loops:
            level, message = WARN, ('%d samples rejected, %d loop resets since the last report'
                                    % (d_rejected, d_loops))
        else:
            level, message = OK, 'identifying: all parameters identifiable and trusted'
        # The trust rule (docs/trust.md): divergence, loss, warm-up, gaps, settling.
        named = {'OK': OK, 'WARN': WARN, 'ERROR': ERROR}
        t_level, t_message, t_pairs = health(self.session.guard, check.identifiable)
        problem = admissible(ident, gate.nominal_period)
        if problem:
            level, message = ERROR, problem
        elif finite and named[t_level] > level:
            level, message = named[t_level], t_message
        level, message = self._input_status(level, message)
        if not ident.adaptation:
            message += ' (adaptation frozen)'
        nominal = gate.nominal_period
        pairs = [
            ('model', model.name),
            ('signals topic', self._sub.topic_name),
            ('samples received', received),
            ('samples processed', gate.processed),
            ('samples since reset', ident.samples),
            ('sample rate [Hz]', rate),
            ('nominal sample rate [Hz]', 1.0 / nominal if nominal else 'unknown'),
            ('rejected samples', gate.rejected),
        ]
        pairs += [('rejected ' + r, gate.counts[r]) for r in REJECTED]
        pairs += [
            ('gaps', gate.counts['gap']),
            ('loop resets', gate.counts['loop']),
            ('last stamp [s]', '%d.%09d' % self.last_stamp
             if self.last_stamp is not None else 'none'),
            ('adaptation', 'enabled' if ident.adaptation else 'frozen'),
            ('regressor excitation (min eigenvalue)', float(check.min_eigenvalue)),
            ('excitation window [s]', float(check.window)),
        ]
        pairs += self._input_pairs()
        pairs += _latency_pairs('', self._latency.take_window())
        pairs += _latency_pairs(' since start', self._latency.since_start())
        pairs += [('identifiable ' + p, ok) for p, ok in check.identifiable.items()]
        pairs += [('identifiable ' + p, ok) for p, ok in phys_ok.items()]
        pairs += [('excitation ' + p, level)
                  for p, level in excitation_levels(ident, check).items()]
        pairs.append(('excitation weak threshold (relative eigenvalue)',
                      'n/a' if check.weak_threshold is None else '%.3g' % check.weak_threshold))
        pairs += [('estimate ' + p, '%.12g' % v) for p, v in ident.physical_dict().items()]
        pairs += std_pairs(ident)
        pairs += self.analysis.key_values(ident)
        pairs += t_pairs
        return diagnostic_status('%s: %s' % (self.get_fully_qualified_name(), model.name),
                                 level, message, model.system, pairs)

    def _input_status(self, level, message):
        """Raise the status for incompatible QoS or a mapped topic with another type."""
        problems = list(self._qos_watch.problems.values())
        if self._multi is not None:
            problems += [p for p in graph_problems(self, self._expected)
                         if p.startswith('type mismatch')]
        if not problems:
            return level, message
        return (ERROR if level == ERROR else WARN), '; '.join(problems + [message])

    def _input_pairs(self):
        """Key-values of the signal sources (several topics) and QoS reports."""
        pairs = [('qos ' + t, p) for t, p in self._qos_watch.problems.items()]
        multi = self._multi
        if multi is None:
            return pairs
        counts = multi.aligner.counts
        pairs += [('signal sources', multi.describe()),
                  ('aligned samples', counts['aligned']),
                  ('rejected stale (alignment, align.max_age)', counts['stale']),
                  ('messages without a mapped joint', multi.missing),
                  ('master stamps went back', counts['restarts'])]
        pairs += [('messages ' + t, n) for t, n in multi.aligner.messages.items()]
        pairs += [('stamp of ' + t, 'arrival time (the type has no header)')
                  for t in multi.unstamped()]
        pairs += [('topic problem %d' % i, p)
                  for i, p in enumerate(graph_problems(self, self._expected))]
        return pairs

    def _publish_diagnostics(self):
        msg = DiagnosticArray()
        msg.header.stamp = self.get_clock().now().to_msg()
        msg.status = [self.diagnostic_status()]
        self._diag_pub.publish(msg)


def std_pairs(ident):
    """
    Key-values 'law', 'bias compensation' and 'std <name>' per parameter ('n/a': none).

    'bias compensation' is what rls's noise-bias compensation did at the last sample
    (docs/laws.md, "Bias compensation"); 'n/a' for the gradient laws.
    """
    std_est, std_phys = ident.standard_deviations()
    status = ident.bias_status()
    pairs = [('law', ident.law_name), ('bias compensation', status or 'n/a')]
    for names, std in ((ident.parameter_names, std_est), (ident.physical_names, std_phys)):
        pairs += [('std ' + p, 'n/a' if std is None else '%.6g' % v)
                  for p, v in zip(names, std if std is not None else names)]
    return pairs


def _latency_pairs(suffix, summary):
    """Key-values of a latency summary ('n/a' when the stamps are not on this clock)."""
    return [('latency %s%s [ms]' % (q, suffix), summary[q] if summary else 'n/a')
            for q in ('median', 'p99', 'max')]


def usage(executable=NODE_NAME):
    """Return the ``--help`` text: the parameters, those of the model for the default one."""
    model = load_model(next(s.default for s in STATIC if s.name == 'model'))
    return usage_text(executable, __doc__, (
        ('', STATIC),
        ('per model (shown for the default model %s; others declare their own signals, '
         'equations, parameters and constants)' % model.name,
         model_specs(model) + source_specs(model))))


def main(args=None):
    """Run identifier_node until Ctrl-C or shutdown; return the exit status."""
    return run_node(args, NODE_NAME, IdentifierNode,
                    lambda node: spin_with(node, node.executor_kind), usage)


if __name__ == '__main__':
    sys.exit(main())
