# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
A Dask cluster of real processes on this machine, on 127.0.0.1 only (tests and benchmarks).

:class:`LoopbackCluster` starts ``dask scheduler`` and ``workers`` x ``dask worker``
(``--nthreads 1 --nworkers 1``, each a nanny and its worker process) of this
interpreter's environment, each in a session of its own (as services on machines of
their own would be: a terminal's Ctrl-C does not reach them, and Linux's autogroup
scheduler does not make them share the CPU share of the session that started them),
every listening socket (scheduler, workers, nannies, dashboards) bound to 127.0.0.1,
and waits until every worker has registered.  Leaving
the ``with`` block stops the workers, then the scheduler (SIGTERM, then SIGKILL after
``timeout`` seconds), and closes their logs; a cluster left behind by a killed test
exits by itself after :data:`IDLE` seconds without work.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time
from typing import List, Optional

from .pool import connect

LOOPBACK = '127.0.0.1'
#: Seconds without a client or a task after which the scheduler exits by itself, and its
#: workers after it (``--death-timeout``): nothing outlives a test killed before teardown.
IDLE = 600


class LoopbackCluster:
    """Scheduler and worker processes on 127.0.0.1; ``address`` is the scheduler's."""

    def __init__(self, workers: int = 2, cwd: Optional[str] = None, timeout: float = 60.0,
                 log_dir: Optional[str] = None) -> None:
        """Prepare ``workers`` worker processes started in ``cwd`` (default: a temp folder)."""
        self.workers = workers
        self.timeout = timeout
        self.dir = Path(log_dir or tempfile.mkdtemp(prefix='tcs_dask_'))
        self.cwd = cwd or str(self.dir)
        self.address: Optional[str] = None
        self._procs: List[subprocess.Popen] = []
        self._logs: list = []

    def _start(self, name: str, argv: List[str]) -> subprocess.Popen:
        log = open(self.dir / ('%s.log' % name), 'wb')
        self._logs.append(log)
        proc = subprocess.Popen([sys.executable, '-m', 'dask'] + argv, cwd=self.cwd,
                                stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                env=dict(os.environ, PYTHONUNBUFFERED='1'),
                                start_new_session=True)
        self._procs.append(proc)
        return proc

    def _died(self, proc: subprocess.Popen, name: str) -> None:
        if proc.poll() is not None:
            text = (self.dir / ('%s.log' % name)).read_text(errors='replace')
            raise RuntimeError('dask %s exited with status %s: %s'
                               % (name, proc.returncode, text[-2000:]))

    def __enter__(self) -> 'LoopbackCluster':
        """Start the scheduler and the workers; return once every worker has registered."""
        info = self.dir / 'scheduler.json'
        try:
            sched = self._start('scheduler', [
                'scheduler', '--host', LOOPBACK, '--port', '0',
                '--dashboard-address', '%s:0' % LOOPBACK, '--scheduler-file', str(info),
                '--idle-timeout', '%ds' % IDLE])
            deadline = time.monotonic() + self.timeout
            while not info.is_file() or not info.stat().st_size:
                self._died(sched, 'scheduler')
                if time.monotonic() > deadline:
                    raise RuntimeError('dask scheduler did not start in %g s' % self.timeout)
                time.sleep(0.1)
            time.sleep(0.2)         # the file is written whole, but give it a moment
            self.address = json.loads(info.read_text())['address']
            for k in range(self.workers):
                self._start('worker%d' % k, [
                    'worker', self.address, '--nthreads', '1', '--nworkers', '1',
                    '--host', LOOPBACK, '--dashboard-address', '%s:0' % LOOPBACK,
                    '--name', 'w%d' % k, '--local-directory', str(self.dir / ('w%d' % k)),
                    '--death-timeout', str(self.timeout)])
            client = connect(self.address)
            try:
                client.wait_for_workers(self.workers, timeout=self.timeout)
            finally:
                client.close()
        except BaseException:
            self.close()
            raise
        return self

    def close(self) -> None:
        """Stop the workers, then the scheduler; SIGKILL what has not exited in time."""
        for proc in reversed(self._procs):
            if proc.poll() is None:
                proc.terminate()
            try:
                proc.wait(self.timeout / 4)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait(10)
        self._procs = []
        for log in self._logs:
            log.close()
        self._logs = []

    def __exit__(self, *exc) -> None:
        """Tear the cluster down."""
        self.close()
