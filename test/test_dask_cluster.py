# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
``tcs-identify DATA... --scheduler ADDRESS`` on a real Dask cluster, on loopback only.

A scheduler and two worker processes (``dask scheduler``/``dask worker`` subprocesses of
this environment, every socket on 127.0.0.1, started in another folder than the test's)
run one task per input: the JSON Lines are byte for byte those of the serial run, an
input that fails is its own line, each worker loads each kernel once; a scheduler that
is not there is one error line.
"""

import json
from pathlib import Path
import sys

import pytest

from tcs_identifier.cli import identify
from tcs_identifier.core import kernel
from tcs_identifier.fleet import pool
from tcs_identifier.fleet.loopback import LoopbackCluster

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope='module')
def cluster(tmp_path_factory):
    """Yield a running two-worker loopback cluster; torn down (with timeouts) at the end."""
    folder = tmp_path_factory.mktemp('dask')
    with LoopbackCluster(workers=2, cwd=str(folder), timeout=60.0, log_dir=str(folder)) as c:
        yield c


def command(capsys, *argv):
    status = identify.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert 'Traceback' not in err
    return status, out, err.strip().splitlines()


def test_the_cluster_listens_on_loopback_only(cluster):
    assert cluster.address.startswith('tcp://127.0.0.1:')
    client = pool.connect(cluster.address)
    try:
        info = client.scheduler_info()
        hosts = {w['host'] for w in info['workers'].values()}
        assert len(info['workers']) == 2 and hosts == {'127.0.0.1'}
    finally:
        client.close()


def test_the_cluster_gives_the_serial_lines(capsys, cluster, monkeypatch):
    monkeypatch.chdir(ROOT)             # relative sources, as a user types them
    bags = ['bags/tracking_paper', 'bags/tracking_rich', 'bags/missing', 'bags/tracking_paper',
            'bags/tracking_rich']
    status, serial, _ = command(capsys, *bags, '--json', '--quiet')
    status2, remote, err = command(capsys, *bags, '--json', '--quiet', '--scheduler',
                                   cluster.address)
    assert status == status2 == 2
    assert remote == serial
    records = [json.loads(x) for x in remote.splitlines()]
    assert [r['source'] for r in records] == bags
    assert set(records[2]) == {'source', 'error'} and 'bags/missing' in records[2]['error']
    assert err == ['tcs-identify: error: %s' % records[2]['error']]
    assert all('estimates' in r for k, r in enumerate(records) if k != 2)
    client = pool.connect(cluster.address)
    try:
        loaded = client.run(kernel.loaded)
    finally:
        client.close()
    # one tracking kernel per worker however many inputs it ran (4 tasks on 2 workers)
    assert len(loaded) == 2 and set(loaded.values()) <= {0, 1} and 1 in loaded.values(), loaded


def test_no_scheduler_is_one_line(capsys, monkeypatch):
    monkeypatch.setattr(pool, 'CONNECT_TIMEOUT', 1.0)
    status, out, err = command(capsys, ROOT / 'bags' / 'tracking_paper', '--json',
                               '--scheduler', 'tcp://127.0.0.1:9')
    assert status == 2 and out == ''
    assert len(err) == 1, err
    assert err[0].startswith('tcs-identify: error: --scheduler: cannot connect to '
                             'tcp://127.0.0.1:9: ')


def test_without_distributed_is_one_line(capsys, monkeypatch):
    monkeypatch.setitem(sys.modules, 'distributed', None)      # import distributed fails
    status, out, err = command(capsys, ROOT / 'bags' / 'tracking_paper', '--json',
                               '--scheduler', 'tcp://127.0.0.1:9')
    assert status == 2 and out == ''
    assert err == ['tcs-identify: error: --scheduler needs the Python package distributed '
                   '(pip install -c constraints.txt distributed)']
