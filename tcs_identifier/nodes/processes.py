# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Start the nodes as separate processes, the way ``ros2 run`` would, with DDS kept local.

There is no ``launch`` here (not on PyPI), so the main job and the benchmark start the
node modules with the current interpreter, under ``timeout -k`` (rclpy's signal handler
can make a hung process ignore SIGTERM), with ``FASTRTPS_DEFAULT_PROFILES_FILE`` pointing
at the shipped loopback profile.
"""

import fcntl
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import tempfile
from typing import Dict, IO, List, Optional, Sequence, Tuple

PACKAGE = 'tcs_identifier'
#: The domains tcs-demo picks from when no --domain-id is given (the tests use 120-229).
DEMO_DOMAINS = range(100, 120)
NODE_MODULES = {'plant_node': 'tcs_identifier.nodes.plant_node',
                'identifier_node': 'tcs_identifier.nodes.identifier_node',
                'managed_identifier_node': 'tcs_identifier.nodes.managed_identifier_node',
                'recorder': 'tcs_identifier.nodes.recorder'}


def share_file(relative: str) -> Path:
    """Return a file of the package's share folder (installed) or of the source tree."""
    try:
        from ament_index_python.packages import get_package_share_directory
        cand = Path(get_package_share_directory(PACKAGE)) / relative
        if cand.is_file():
            return cand
    except Exception:  # noqa: B902 - not installed through ament: use the source tree
        pass
    return Path(__file__).resolve().parents[2] / relative


def loopback_profile() -> Path:
    """Return the shipped Fast DDS profile that keeps DDS on 127.0.0.1."""
    return share_file('config/dds/loopback.xml')


def claim_domain(domains: Sequence[int]) -> Tuple[Optional[int], Optional[IO]]:
    """
    Return a ROS_DOMAIN_ID of ``domains`` that no other process on this machine holds.

    Each domain has a lock file in the temporary folder; the domain stays ours while the
    returned handle is open (until the process ends).  (None, None) when all are taken.
    """
    for domain in domains:
        path = Path(tempfile.gettempdir()) / ('tcs_identifier_ros_domain_%d.lock' % domain)
        handle = open(path, 'a')
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        return domain, handle
    return None, None


def ros_env(domain_id: Optional[int] = None, log_dir: Optional[str] = None,
            base: Optional[Dict[str, str]] = None) -> Dict[str, str]:
    """
    Return an environment for rclpy processes: loopback profile, Fast DDS, no discovery range.

    ``domain_id`` and ``log_dir`` set ROS_DOMAIN_ID and ROS_LOG_DIR when given.
    """
    env = dict(os.environ if base is None else base)
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(loopback_profile())
    env['RMW_IMPLEMENTATION'] = 'rmw_fastrtps_cpp'
    for name in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_STATIC_PEERS', 'ROS_LOCALHOST_ONLY'):
        env.pop(name, None)
    if domain_id is not None:
        env['ROS_DOMAIN_ID'] = str(int(domain_id))
    if log_dir is not None:
        env['ROS_LOG_DIR'] = str(log_dir)
    env.setdefault('PYTHONUNBUFFERED', '1')
    return env


def node_command(node: str, ros_args: Sequence[str] = (), limit: Optional[float] = None,
                 kill_after: float = 5.0) -> List[str]:
    """Return the command line of a node (``plant_node`` / ``identifier_node``)."""
    cmd = [sys.executable, '-m', NODE_MODULES[node], '--ros-args'] + list(ros_args)
    if limit is not None and shutil.which('timeout'):
        cmd = ['timeout', '-k', '%g' % kill_after, '%g' % limit] + cmd
    return cmd


class NodeProcess:
    """A node running as a subprocess; output goes to ``log_path``."""

    def __init__(self, node: str, ros_args: Sequence[str], env: Dict[str, str],
                 log_path: Path, limit: Optional[float] = None):
        self.name = node
        self.log_path = Path(log_path)
        self._log = open(self.log_path, 'wb')
        self.proc = subprocess.Popen(node_command(node, ros_args, limit), env=env,
                                     stdout=self._log, stderr=subprocess.STDOUT,
                                     stdin=subprocess.DEVNULL)

    @property
    def pid(self) -> int:
        """Return the pid of the started process (``timeout``, when wrapped)."""
        return self.proc.pid

    def node_pid(self) -> int:
        """Return the pid of the Python process running the node (the child of timeout)."""
        children = Path('/proc/%d/task/%d/children' % (self.proc.pid, self.proc.pid))
        try:
            kids = children.read_text().split()
        except OSError:
            kids = []
        return int(kids[0]) if kids else self.proc.pid

    def poll(self) -> Optional[int]:
        """Return the exit status, or None while running."""
        return self.proc.poll()

    def interrupt(self) -> None:
        """Send SIGINT (Ctrl-C); ``timeout`` passes it on to the node."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)

    def stop(self, wait: float = 10.0) -> int:
        """Interrupt, wait up to ``wait`` s, then kill; return the exit status."""
        self.interrupt()
        try:
            return self.proc.wait(wait)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return self.proc.wait()
        finally:
            self._log.close()

    def wait(self, timeout: Optional[float] = None) -> int:
        """Wait for the process to end; return its exit status."""
        rc = self.proc.wait(timeout)
        self._log.close()
        return rc

    def output(self) -> str:
        """Return what the process printed so far."""
        if not self._log.closed:
            self._log.flush()
        try:
            return self.log_path.read_text(errors='replace')
        except OSError:
            return ''

    def tail(self, lines: int = 10) -> str:
        """Return the last lines of the output."""
        return '\n'.join(self.output().splitlines()[-lines:])
