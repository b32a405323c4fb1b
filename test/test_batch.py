# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
``tcs-identify DATA...``: a batch as JSON Lines, in input order, with documented statuses.

Each line is the ``--json`` object of the single run of its input with ``source`` first;
a failing input is its own line with ``error`` and the batch goes on; exit status 0
when every estimate is trusted, 3 when some is not, 2 when an input failed; a local
process pool (``--jobs``) gives the same lines; a worker compiles each kernel once.
"""

import json
from pathlib import Path

import pytest

from tcs_identifier.cli import identify
from tcs_identifier.core import kernel
from tcs_identifier.fleet import pool
from tcs_identifier.fleet.task import identify_source

ROOT = Path(__file__).resolve().parents[1]
PAPER = str(ROOT / 'bags' / 'tracking_paper')      # a_y, b_y, k not excited: untrusted
RICH = str(ROOT / 'bags' / 'tracking_rich')        # every estimate trusted


def command(capsys, *argv):
    status = identify.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert 'Traceback' not in err
    return status, out, err.strip().splitlines()


@pytest.fixture(scope='module')
def singles():
    """Return the --json object of the single run of each shipped tracking bag."""
    out = {}
    for bag in (PAPER, RICH):
        done = identify_source(identify.build_parser().parse_args([bag, '--json']), bag)
        assert 'error' not in done.record, done.record
        out[bag] = done.record
    return out


def test_json_lines_in_input_order_with_an_error_in_the_middle(capsys, singles, tmp_path):
    missing = tmp_path / 'no_such_bag'
    status, out, err = command(capsys, RICH, missing, PAPER, RICH, '--json', '--quiet')
    assert status == 2
    lines = out.splitlines()
    assert len(lines) == 4
    records = [json.loads(line) for line in lines]
    assert [r['source'] for r in records] == [RICH, str(missing), PAPER, RICH]
    assert list(records[0])[0] == 'source'
    assert records[1] == {'source': str(missing), 'error': records[1]['error']}
    assert str(missing) in records[1]['error']
    assert records[0] == records[3] == singles[RICH]
    assert records[2] == singles[PAPER]
    assert err == ['tcs-identify: error: %s' % records[1]['error']]


def test_the_single_run_object_is_the_record_without_source(capsys, singles):
    status, out, _ = command(capsys, PAPER, '--json', '--quiet')
    assert status == 0            # one DATA: as before, 0 even with untrusted estimates
    single = json.loads(out)
    assert 'source' not in single
    assert dict(single, source=PAPER) == singles[PAPER]
    assert list(json.loads(out)) == list(singles[PAPER])[1:]


def test_exit_statuses(capsys, singles):
    assert all(singles[RICH]['trusted'].values())
    assert not all(singles[PAPER]['trusted'].values())
    status, out, err = command(capsys, RICH, RICH, '--json')
    assert status == 0 and len(out.splitlines()) == 2
    assert err[-1].startswith('tcs-identify: 2 inputs in ')
    assert err[-1].endswith(': 2 with every estimate trusted, 0 with untrusted estimates, '
                            '0 failed')
    status, out, _ = command(capsys, RICH, PAPER, '--json', '--quiet')
    assert status == 3 and len(out.splitlines()) == 2
    status, out, _ = command(capsys, PAPER, '--jobs', '1', '--json', '--quiet')
    assert status == 3 and [json.loads(x) for x in out.splitlines()] == [singles[PAPER]]


def test_tables_one_header_per_source(capsys, tmp_path):
    missing = tmp_path / 'gone.csv'
    status, out, err = command(capsys, PAPER, missing, '--quiet')
    assert status == 2
    assert out.startswith('== %s ==\ntracking model on tracking data: 6001 samples' % PAPER)
    assert '\n== %s ==\nerror: %s' % (missing, missing) in out
    assert out.index(PAPER) < out.index(str(missing))
    assert len(err) == 1 and err[0].startswith('tcs-identify: error: %s' % missing)


def test_a_process_pool_gives_the_same_lines(capsys):
    status, serial, _ = command(capsys, PAPER, RICH, PAPER, '--json', '--quiet')
    status2, pooled, _ = command(capsys, PAPER, RICH, PAPER, '--json', '--quiet', '--jobs', '2')
    assert status == status2 == 3
    assert pooled == serial and len(serial.splitlines()) == 3


@pytest.mark.parametrize('argv, words', [
    (['--jobs', '0'], ['--jobs must be >= 1']),
    (['--jobs', '2', '--scheduler', 'tcp://127.0.0.1:1'], ['--jobs and --scheduler']),
    (['--out-csv', 'x.csv'], ['--out-csv', 'give one DATA']),
    (['--save', 'x.yaml'], ['--save', 'give one DATA']),
])
def test_bad_batch_options_are_one_line(capsys, tmp_path, monkeypatch, argv, words):
    monkeypatch.chdir(tmp_path)
    status, out, err = command(capsys, PAPER, RICH, *argv)
    assert status == 2 and out == ''
    assert len(err) == 1 and err[0].startswith('tcs-identify: error: '), err
    for w in words:
        assert w in err[0]
    assert list(tmp_path.iterdir()) == []


def test_the_pools_take_the_biggest_input_first(tmp_path):
    sizes = {'a.csv': 10, 'bag1': 0, 'b.csv': 3000, 'missing': None, 'c.csv': 10}
    paths = []
    for name, size in sizes.items():
        path = tmp_path / name
        if name.startswith('bag'):
            path.mkdir()
            (path / 'x.mcap').write_bytes(b'0' * 500)
            (path / 'metadata.yaml').write_bytes(b'0' * 600)
        elif size is not None:
            path.write_bytes(b'0' * size)
        paths.append(str(path))
    assert pool.largest_first(paths) == [2, 1, 0, 4, 3]
    order = []
    futures = pool._submit(lambda item: order.append(item) or item.upper(), ['p', 'q', 'r'],
                           [2, 0, 1])
    assert order == ['r', 'p', 'q'] and futures == ['P', 'Q', 'R']


def test_a_worker_compiles_each_kernel_once():
    args = identify.build_parser().parse_args([PAPER, '--json'])
    first = identify_source(args, PAPER)
    loaded = kernel.loaded()
    assert first.kernels == loaded >= 1
    again = identify_source(args, RICH)     # same model and law: no new kernel
    assert again.kernels == loaded == kernel.loaded()
    assert again.seconds > 0
