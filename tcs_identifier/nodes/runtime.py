# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Start-up and shut-down of the node executables (the Jazzy ``main()`` pattern's edges).

``run_node`` is the whole pattern: ``rclpy.init(args=args)``, build the node, spin,
``except (KeyboardInterrupt, ExternalShutdownException)``, and finally destroy the node
and ``rclpy.try_shutdown()``.  ``init_rclpy`` turns bad command-line arguments into one
error line; ``shutdown`` destroys
the node and shuts rclpy down with further SIGINTs ignored: ``timeout`` (and a user
pressing Ctrl-C twice) delivers SIGINT again while the node is being destroyed, which
would otherwise raise KeyboardInterrupt in the middle of the clean-up.
"""

import gc
import os
import re
import signal
import sys
import threading

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor

from .params import ConfigError, set_fallback
from .sections import fallback_parameters, missing_sections
from ..dependencies import MissingDependency


def init_rclpy(args, node_name: str) -> bool:
    """
    ``rclpy.init(args=args)``; on bad arguments log one error line and return False.

    rcl rejects, for example, ``-p name:={a: 1}``: a YAML mapping given with ``-p`` must be
    quoted as a string, ``-p "name:='{a: 1}'"``.
    """
    try:
        rclpy.init(args=args)
    except Exception as exc:  # noqa: B902 - RCLError is not exported by rclpy
        text = re.sub(r', at \S+:\d+', '', str(exc))
        rclpy.logging.get_logger(node_name).error(
            'cannot start: %s (quote YAML mappings given with -p: -p "name:=\'{a: 1}\'")'
            % text)
        return False
    return True


def shutdown(node) -> None:
    """Destroy ``node`` (if any) and shut rclpy down, ignoring SIGINT meanwhile."""
    try:
        previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    except ValueError:      # not the main thread
        previous = None
    try:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def set_up_or_destroy(node, setup) -> None:
    """
    Run a node's ``setup()``; if it raises, destroy the node first, then re-raise.

    A half-built node left to the garbage collector can hang a later fork (flake8's
    workers, say) in rcl's clean-up.
    """
    try:
        setup()
    except BaseException:
        node.destroy_node()
        raise


def freeze_heap() -> None:
    """
    Move every object alive now out of reach of the cyclic garbage collector.

    A node has some 130,000 tracked objects once rclpy, numpy, numba and the model are
    loaded; a full collection over them takes tens of milliseconds and, at 1 kHz, stalls
    the stream for tens of samples.  Frozen after set-up (``gc.freeze``), they are never
    scanned again; the objects made per message are still collected as usual.
    """
    gc.collect()
    gc.freeze()


def spin_with(node, executor_kind: str) -> None:
    """
    Spin ``node`` until shutdown, Ctrl-C or SIGTERM with ``executor_kind`` 'events' or 'single'.

    'events' is ``rclpy.experimental.EventsExecutor``, 'single' the
    ``SingleThreadedExecutor``, both run as a ``spin_once`` loop (``EventsExecutor.spin()``
    ignores Ctrl-C in Jazzy).  SIGINT and SIGTERM only ask the loop to stop: the default
    handler raised KeyboardInterrupt inside whichever callback was running, and under a
    full-speed stream that was a sample callback (a FATAL "Exception in subscriptions
    callback" with a partial traceback); now the callback in flight finishes and the
    node shuts down cleanly.
    """
    executor = EventsExecutor() if executor_kind == 'events' else SingleThreadedExecutor()
    executor.add_node(node)
    stop = threading.Event()
    try:
        # Kept until the process ends: rclpy's own handler passes the signal on to the
        # previous handler later too, and must never find the raising default again.
        for sig in (signal.SIGINT, signal.SIGTERM):
            signal.signal(sig, lambda *_: stop.set())
    except ValueError:      # not the main thread: rclpy's handlers stay
        pass
    try:
        while rclpy.ok() and not stop.is_set():
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.remove_node(node)


def wants_help(argv) -> bool:
    """Return True if ``-h`` or ``--help`` comes before any ``--ros-args`` in ``argv``."""
    for a in list(argv or ())[1:]:
        if a == '--ros-args':
            return False
        if a in ('-h', '--help'):
            return True
    return False


def run_node(args, node_name: str, make_node, spin, usage=None) -> int:
    """
    Run one node with the Jazzy ``main()`` pattern and return the exit status.

    ``usage()``: the text ``--help`` prints (then nothing starts: no rclpy, no file).
    The node's default name's parameter-file sections apply to it when it is renamed
    (:mod:`.sections`).

    ``make_node()`` builds the node (a :class:`ConfigError` or a missing dependency becomes
    one error line and status 2); ``spin(node)`` runs it and returns its status (None means
    0).  Ctrl-C and an external shutdown end the run cleanly, without a traceback.
    """
    argv = sys.argv if args is None else args
    if usage is not None and wants_help(argv):
        try:
            print(usage(), flush=True)
        except BrokenPipeError:     # piped into head: what was read is enough
            sys.stdout = open(os.devnull, 'w')
        return 0
    if not init_rclpy(args, node_name):
        return 2
    for warning in missing_sections(argv, node_name):
        rclpy.logging.get_logger(node_name).warning(warning)
    set_fallback(fallback_parameters(argv, node_name))
    node = None
    status = 0
    try:
        node = make_node()
        freeze_heap()
        status = spin(node) or 0
    except (ConfigError, MissingDependency) as exc:
        rclpy.logging.get_logger(node_name).error(str(exc))
        status = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        shutdown(node)
    return status
