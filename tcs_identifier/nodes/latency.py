# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Latency from a sample's stamp to the publication of the outputs computed from it.

identifier_node adds, for every sample whose outputs it publishes, the system clock just
after the last output was published minus the sample's stamp.  The figure means something
only when the stamps come from this machine's system clock (plant_node with ``start_time
-1``, or a live plant stamping with its ROS clock); with simulated stamps it does not, and
:class:`LatencyMeter` reports ``None`` instead of a number.  Latencies are counted in a
histogram of 10 µs bins up to 100 ms (the exact maximum is kept apart), for the samples
since the node started and for those since the last report.  Pure Python (no rclpy).
"""

from bisect import bisect_left
from itertools import accumulate
from typing import Dict, List, Optional

BIN_NS = 10_000
BINS = 10_000                        # 10 µs x 10,000 = 100 ms; later ones in one more bin
_OFF_CLOCK_NS = 3_600_000_000_000    # a stamp an hour away is not on this clock


class _Histogram:
    __slots__ = ('counts', 'n', 'max_ns', 'off_clock')

    def __init__(self):
        self.counts: List[int] = [0] * (BINS + 1)
        self.n = 0
        self.max_ns = 0
        self.off_clock = 0

    def summary(self) -> Optional[Dict[str, float]]:
        """Return median, p99 and max in ms (None if most stamps are off this clock)."""
        if self.n == 0 or self.off_clock >= self.n:
            return None
        cumulative = list(accumulate(self.counts))
        return {'median': self._quantile(cumulative, 0.5),
                'p99': self._quantile(cumulative, 0.99),
                'max': self.max_ns * 1e-6, 'samples': self.n}

    def _quantile(self, cumulative: List[int], q: float) -> float:
        """Nearest-rank quantile: the upper edge of its bin in ms (the max past 100 ms)."""
        rank = max(1, -(-self.n * round(q * 1000) // 1000))
        i = bisect_left(cumulative, rank)
        return self.max_ns * 1e-6 if i >= BINS else min((i + 1) * BIN_NS, self.max_ns) * 1e-6


class LatencyMeter:
    """Histograms of stamp-to-publication latencies: since start and since the last take."""

    def __init__(self):
        self.total = _Histogram()
        self.window = _Histogram()

    def add(self, latency_ns: int) -> None:
        """Count one latency in ns (negative or over an hour: the stamp is off this clock)."""
        total, window = self.total, self.window
        if latency_ns < 0 or latency_ns > _OFF_CLOCK_NS:
            total.off_clock += 1
            window.off_clock += 1
            return
        i = latency_ns // BIN_NS
        if i > BINS:
            i = BINS
        total.counts[i] += 1
        window.counts[i] += 1
        total.n += 1
        window.n += 1
        if latency_ns > total.max_ns:
            total.max_ns = latency_ns
        if latency_ns > window.max_ns:
            window.max_ns = latency_ns

    def take_window(self) -> Optional[Dict[str, float]]:
        """Return the summary since the last take (see ``_Histogram.summary``) and restart."""
        summary = self.window.summary()
        self.window = _Histogram()
        return summary

    def since_start(self) -> Optional[Dict[str, float]]:
        """Return the summary of every sample since the node started."""
        return self.total.summary()
