# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""LatencyMeter: quantiles of stamp-to-publication latencies, windows, stamps off the clock."""

import numpy as np
import pytest

from tcs_identifier.nodes.latency import BIN_NS, LatencyMeter


def nearest_rank(values, q):
    s = np.sort(values)
    return s[max(1, int(np.ceil(q * len(s)))) - 1]


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_quantiles_within_one_bin_above_the_exact_ones(seed):
    rng = np.random.default_rng(seed)
    latencies = (rng.lognormal(np.log(600e3), 0.6, 5000)).astype(np.int64)   # ~0.6 ms
    meter = LatencyMeter()
    for ns in latencies:
        meter.add(int(ns))
    got = meter.since_start()
    assert got['samples'] == 5000
    for q, key in ((0.5, 'median'), (0.99, 'p99')):
        exact = nearest_rank(latencies, q) * 1e-6
        assert exact <= got[key] <= exact + BIN_NS * 1e-6, (key, exact, got[key])
    assert got['max'] == latencies.max() * 1e-6


def test_window_restarts_and_total_keeps_counting():
    meter = LatencyMeter()
    for ns in (1_000_000, 2_000_000, 3_000_000):
        meter.add(ns)
    first = meter.take_window()
    assert first['samples'] == 3 and first['max'] == 3.0
    assert meter.take_window() is None          # nothing since the last take
    meter.add(500_000)
    assert meter.take_window()['max'] == 0.5
    total = meter.since_start()
    assert total['samples'] == 4 and total['max'] == 3.0
    assert total['median'] == pytest.approx(1.01)   # 2nd of 0.5, 1, 2, 3: its bin's top


def test_latencies_past_the_last_bin_use_the_exact_maximum():
    meter = LatencyMeter()
    for _ in range(97):
        meter.add(1_000_000)
    for ns in (150_000_000, 250_000_000, 400_000_000):
        meter.add(ns)
    got = meter.since_start()
    assert got['median'] == pytest.approx(1.01)
    assert got['p99'] == got['max'] == 400.0


def test_stamps_not_on_this_clock_give_none():
    meter = LatencyMeter()
    simulated = 1_790_000_000 * 10 ** 9      # a stamp near 0 s, published today
    for _ in range(10):
        meter.add(simulated)
        meter.add(-5_000_000)                  # a stamp in the future
    assert meter.since_start() is None and meter.take_window() is None
    meter.add(2_000_000)                       # a minority of stamps off the clock: counted
    for _ in range(30):
        meter.add(1_000_000)
    assert meter.since_start()['samples'] == 31
