# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
tcs-demo end to end, live (plant_node and identifier_node as processes), through its main.

A rate x time_scale above ``--max-throughput`` is refused before any node starts; samples
lost during a run (forced: plant_node leaves out every 50th sample, ``drop_every``, so the
loss does not depend on how busy the machine is) are reported and end with exit status 3
and every estimate ``n/a``; a feasible run ends with status 0 and trusted estimates (the
main job's table, sample counts, progress lines and node logs).
"""

import re
import subprocess
import sys
import time

from conftest import CONFIG, ros_env
import pytest

NAMES = ('a_x', 'b_x', 'a_y', 'b_y', 'k')


def demo(tmp_path, *args, timeout=90):
    """Run ``tcs-demo ARGS`` (its main, live mode) under ``timeout -k``; return the run."""
    cmd = ['timeout', '-k', '5', str(timeout), sys.executable, '-m', 'tcs_identifier.cli.demo',
           '--log-dir', str(tmp_path / 'logs')] + list(args)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout + 20,
                          env=ros_env())


def rows(out):
    """Return the result table's rows by parameter name (the cells split on 2+ spaces)."""
    table = {}
    for line in out.splitlines():
        cells = re.split(r'\s{2,}', line.strip())
        if cells and cells[0] in NAMES and len(cells) == 6:
            table[cells[0]] = cells
    return table


def test_infeasible_rate_is_refused_up_front(tmp_path):
    """The README's old example asks for 50000 samples/s: one line, exit 2, no node ran."""
    start = time.monotonic()
    run = demo(tmp_path, '--duration', '600', '--time-scale', '50', '--rate', '1000',
               '--progress-every', '100')
    assert run.returncode == 2, run.stdout + run.stderr
    last = run.stderr.strip().splitlines()[-1]
    assert last.startswith('tcs-demo: error: --rate 1000 x --time-scale 50 asks for 50000 '
                           'samples/s, more than the 3000/s (--max-throughput)'), last
    assert 'use --time-scale 3 or less at 1000 Hz' in last
    assert 'Traceback' not in run.stderr
    assert not (tmp_path / 'logs' / 'plant_node.log').exists()
    assert time.monotonic() - start < 30


def test_lost_samples_are_reported_and_exit_3(tmp_path):
    """Every 50th sample never arrives (2 %): the demo says so, prints n/a, exits 3."""
    text = (CONFIG / 'tracking.yaml').read_text()
    seed = re.search(r'^( +)seed: .*$', text, re.M)
    params = tmp_path / 'lossy.yaml'
    params.write_text(text[:seed.end()] + '\n%sdrop_every: 50' % seed.group(1)
                      + text[seed.end():])
    run = demo(tmp_path, '--params-file', str(params), '--duration', '30', '--time-scale',
               '20', '--progress-every', '100')
    out = run.stdout + run.stderr
    assert run.returncode == 3, out
    assert 'Traceback' not in out
    sent = 3001
    got = re.search(r'samples: sent (\d+), received (\d+), rejected \d+, lost (\d+), gaps '
                    r'(\d+)', run.stdout)
    assert got, out
    received, lost, gaps = (int(g) for g in got.groups()[1:])
    assert int(got.group(1)) == sent
    # 60 left out; a busy machine may lose more, never fewer.
    assert received <= sent - 60 and lost + gaps >= 60, got.group(0)
    err = run.stderr.strip().splitlines()[-1]
    assert err.startswith('tcs-demo: error: the result is not reliable: samples were lost: '
                          'the identifier received %d of %d samples; %d lost samples counted'
                          % (received, sent, lost)), err
    assert 'try a smaller --time-scale' in err
    table = rows(run.stdout)
    assert set(table) == set(NAMES), run.stdout
    for name, cells in table.items():
        assert cells[2] == 'n/a' and cells[5] == 'n/a (samples lost in this run)', cells


def test_feasible_run_exits_0_with_trusted_estimates(tmp_path):
    """110 s at 100 Hz x 25 (rls: settled well before the two windows the rule needs)."""
    start = time.monotonic()
    run = demo(tmp_path, '--duration', '110', '--time-scale', '25', '--law', 'rls',
               '--progress-every', '1')
    out = run.stdout + run.stderr
    assert run.returncode == 0, out
    assert 'samples: sent 11001, received 11001, rejected 0, lost 0, gaps 0' in run.stdout
    assert 'parameter' in out and 'true value' in out and 'estimate' in out
    table = rows(run.stdout)
    assert set(table) == set(NAMES), run.stdout
    for name, cells in table.items():
        assert cells[5] == 'yes', cells
        error = float(cells[3].rstrip(' %'))
        assert error < 1.0, cells
    assert 'not identifiable (model parameters): none' in run.stdout
    assert 'simulated t =' in run.stdout                  # progress lines
    assert 'not reliable' not in run.stderr
    assert (tmp_path / 'logs' / 'plant_node.log').exists()
    assert time.monotonic() - start < 60


@pytest.mark.parametrize('rate, scale, ok', [(100, 30, True), (1000, 3, True),
                                             (1000, 3.01, False), (100, 31, False)])
def test_feasible_rule(rate, scale, ok):
    from tcs_identifier.cli.common import CliError
    from tcs_identifier.cli.live import feasible, MAX_THROUGHPUT
    if ok:
        assert feasible(rate, scale, MAX_THROUGHPUT) is None
    else:
        with pytest.raises(CliError, match='--max-throughput'):
            feasible(rate, scale, MAX_THROUGHPUT)


@pytest.mark.parametrize('values, sent, expected', [
    ({'samples received': '3001', 'lost samples': '0', 'gaps': '0'}, 3001, None),
    ({'samples received': '2990', 'lost samples': '0', 'gaps': '0'}, 3001,
     'the identifier received 2990 of 3001 samples'),
    ({'samples received': '3001', 'lost samples': '12', 'gaps': '1',
      'lost messages (middleware)': '12'}, 3001,
     '12 lost samples counted (12 reported by the middleware); 1 gaps'),
])
def test_lost_reason(values, sent, expected):
    from tcs_identifier.cli.live import lost_reason, unreliable
    assert lost_reason(values, sent) == expected
    values = dict(values, diverged='no')
    assert unreliable(values, sent) == (0 if expected is None else 3)
