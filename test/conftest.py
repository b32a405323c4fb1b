# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Test set-up for everything that starts rclpy: DDS on loopback, a private domain, rclpy fixtures.

At import, before any test can call ``rclpy.init``: ``FASTRTPS_DEFAULT_PROFILES_FILE`` is
the shipped loopback profile, ``ROS_DOMAIN_ID`` a domain no other test session on this
machine holds (a lock file per domain), ``ROS_LOG_DIR`` a temporary folder.  Subprocesses
get the same environment (``ros_env``) and run under ``timeout -k``.

Fixtures follow rclpy's own tests (``test_time_source.py``): every test gets its own
:class:`rclpy.context.Context` and executor.
"""

import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

import pytest

ROOT = Path(__file__).resolve().parents[1]
LOOPBACK = ROOT / 'config' / 'dds' / 'loopback.xml'
CONFIG = ROOT / 'config'
_DOMAINS = range(120, 230)


def _claim_domain():
    from tcs_identifier.nodes.processes import claim_domain     # imports no rclpy
    domain, lock = claim_domain(_DOMAINS)
    return (120 + os.getpid() % 100, None) if domain is None else (domain, lock)


DOMAIN_ID, _DOMAIN_LOCK = _claim_domain()
os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(LOOPBACK)
os.environ['RMW_IMPLEMENTATION'] = 'rmw_fastrtps_cpp'
for _name in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_STATIC_PEERS', 'ROS_LOCALHOST_ONLY'):
    os.environ.pop(_name, None)
os.environ['ROS_DOMAIN_ID'] = str(DOMAIN_ID)
os.environ['ROS_LOG_DIR'] = tempfile.mkdtemp(prefix='tcs_test_roslog_')

import rclpy  # noqa: E402 - after the environment is set
from rclpy.context import Context  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402


@pytest.fixture
def context():
    """Return a fresh, initialised rclpy Context; shut down after the test."""
    ctx = Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


@pytest.fixture
def executor(context):
    """
    Return a SingleThreadedExecutor of the test's context.

    ``TCS_TEST_EXECUTOR=events`` runs the in-process tests with rclpy's EventsExecutor.
    """
    if os.environ.get('TCS_TEST_EXECUTOR') == 'events':
        from rclpy.experimental import EventsExecutor
        ex = EventsExecutor(context=context)
    else:
        ex = SingleThreadedExecutor(context=context)
    try:
        yield ex
    finally:
        ex.shutdown()


def spin_until(executor, predicate, timeout=10.0):
    """Spin until ``predicate()`` is true or ``timeout`` s pass; return the predicate."""
    end = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > end:
            return predicate()
        executor.spin_once(timeout_sec=0.01)
    return True


def spin_for(executor, seconds):
    """Spin for ``seconds``."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.01)


@pytest.fixture
def spin():
    """Return the spin helpers as an object: ``spin.until(ex, pred, t)``, ``spin.for_(ex, s)``."""
    class Spin:
        until = staticmethod(spin_until)
        for_ = staticmethod(spin_for)
    return Spin


def rich_tracking(duration, start_ns=0):
    """Return (stamps in ns from ``start_ns``, values in the model's order): tracking, rich."""
    import numpy as np
    from tcs_identifier.core.identifier import Identifier
    from tcs_identifier.core.plants import make_plant, simulate
    from tcs_identifier.core.presets import inputs

    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, values = simulate(plant, duration, 100.0)
    order = [plant.signal_names.index(s) for s in Identifier('tracking').signal_names]
    return np.round(t * 1e9).astype(np.int64) + start_ns, values[:, order]


def ros_env():
    """Return the environment for node subprocesses (the same DDS settings as this one)."""
    env = dict(os.environ)
    env['PYTHONUNBUFFERED'] = '1'
    return env


def run_node(module, args, timeout=30.0, interrupt_after=None, wait_for=None):
    """
    Run ``python -m module --ros-args args`` under ``timeout -k``; return (rc, output).

    With ``interrupt_after`` (s), or once ``wait_for`` appears in the output, send SIGINT.
    """
    cmd = ['timeout', '-k', '5', '%g' % timeout, sys.executable, '-m', module, '--ros-args']
    cmd += list(args)
    with tempfile.TemporaryFile() as log:
        proc = subprocess.Popen(cmd, env=ros_env(), stdout=log, stderr=subprocess.STDOUT)
        if interrupt_after is not None or wait_for is not None:
            start = time.monotonic()
            while proc.poll() is None:
                log.seek(0)
                text = log.read().decode(errors='replace')
                if (wait_for is not None and wait_for in text) or (
                        interrupt_after is not None
                        and time.monotonic() - start > interrupt_after):
                    time.sleep(0.3)
                    proc.send_signal(2)
                    break
                time.sleep(0.05)
        proc.wait(timeout + 10)
        log.seek(0)
        return proc.returncode, log.read().decode(errors='replace')


@pytest.fixture
def node_runner():
    """Return :func:`run_node`."""
    return run_node


class Collector:
    """A test node keeping every message of some topics: ``collector.messages[topic]``."""

    def __init__(self, context, topics, name='test_collector', namespace=None):
        from rclpy.node import Node

        self.node = Node(name, context=context, namespace=namespace)
        self.messages = {}
        for topic, (msg_type, qos) in topics.items():
            self.messages[topic] = []
            self.node.create_subscription(msg_type, topic, self.messages[topic].append, qos)


class Feeder:
    """A test node publishing JointState samples on ``signals`` (or ``topic``)."""

    def __init__(self, context, topic='signals', name='test_feeder'):
        from rclpy.node import Node
        from sensor_msgs.msg import JointState

        from tcs_identifier.nodes import qos

        self.node = Node(name, context=context)
        self.pub = self.node.create_publisher(JointState, topic, qos.sample_qos())
        self._type = JointState

    def message(self, stamp_ns, names, values):
        """Return a JointState with this stamp (integer ns), names and positions."""
        msg = self._type()
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(int(stamp_ns), 1_000_000_000)
        msg.name = list(names)
        msg.position = [float(v) for v in values]
        return msg

    def publish(self, msg):
        """Publish one message."""
        self.pub.publish(msg)


def params(**kwargs):
    """Return parameter overrides; '__' in a name stands for '.' (law__warmup: law.warmup)."""
    return [Parameter(k.replace('__', '.'), value=v) for k, v in kwargs.items()]


@pytest.fixture
def nodes(context, executor):
    """
    Return ``make(cls, cli_args=None, namespace=None, **overrides)``.

    Each node is built in the test's context with ``params(**overrides)``, added to the
    test's executor and destroyed after the test.
    """
    made = []

    def make(cls, cli_args=None, namespace=None, **kwargs):
        node = cls(context=context, parameter_overrides=params(**kwargs), cli_args=cli_args,
                   namespace=namespace)
        executor.add_node(node)
        made.append(node)
        return node

    yield make
    for node in made:
        node.destroy_node()


def _helper_nodes(context, executor, cls):
    """Yield a factory of ``cls(context, ...)`` helpers (``.node`` added to the executor)."""
    made = []

    def make(*args, **kwargs):
        helper = cls(context, *args, **kwargs)
        executor.add_node(helper.node)
        made.append(helper)
        return helper

    yield make
    for helper in made:
        helper.node.destroy_node()


@pytest.fixture
def make_collector(context, executor):
    """Return a factory of Collectors (``topics``, ...) added to the test's executor."""
    yield from _helper_nodes(context, executor, Collector)


@pytest.fixture
def make_feeder(context, executor):
    """Return a factory of Feeders (``topic``, ``name``) added to the test's executor."""
    yield from _helper_nodes(context, executor, Feeder)


@pytest.fixture
def feeder(make_feeder):
    """Return a Feeder on ``signals`` added to the test's executor."""
    return make_feeder()


@pytest.fixture
def subprocess_env():
    """Return the environment for node subprocesses."""
    return ros_env()


@pytest.fixture
def config_dir():
    """Return the repository's config folder."""
    return CONFIG


def assert_identified(ident_node, final, truth, tolerance=0.01):
    """
    Assert a live run converged: every estimate in ``final`` within ``tolerance`` of ``truth``.

    Also the identifier's /diagnostics status is OK and calls each of them identifiable.
    """
    from diagnostic_msgs.msg import DiagnosticStatus
    from tcs_identifier.nodes.messages import status_values
    errors = {k: abs(final[k] - truth[k]) / abs(truth[k]) for k in final}
    assert max(errors.values()) < tolerance, errors
    status = ident_node.diagnostic_status()
    # OK, or WARN from the trust rule only (docs/trust.md: a run too short to be a result,
    # estimates still settling); loss and divergence would be ERROR.
    assert status.level == DiagnosticStatus.OK or (
        status.level == DiagnosticStatus.WARN
        and status.message.startswith('not trusted: ')), status.message
    kv = status_values(status)
    assert all(kv['identifiable ' + k] == 'true' for k in final), kv
