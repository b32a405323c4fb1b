# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The plant node's sample stream, without ROS: step counter, stamps, pacing.

Sample k (k = 0, 1, ...) has the stamp ``start + k / rate``, computed in integer
nanoseconds from the step counter, never from a clock.  :class:`Pacer` says which k are
due after some wall time at a ``time_scale``; :class:`PlantSampler` produces the values
of samples k..k_end from the core plant with measurement noise.  A stream from a fresh
``PlantSampler`` equals ``core.plants.simulate(plant, duration, rate, noise_std, seed)``
sample for sample.  numpy only (rclpy stays in the node).
"""

from fractions import Fraction
import math
from typing import Optional, Tuple

import numpy as np

from tcs_identifier.core.plants import MeasurementNoise

NS_PER_S = 1_000_000_000


class StampSchedule:
    """Stamps ``start_ns + round(k * 1e9 / rate)`` ns, exact in integers for any rate."""

    def __init__(self, rate: float, start_ns: int):
        self.rate = float(rate)
        self._r = Fraction(self.rate)
        self.start_ns = int(start_ns)

    def stamp_ns(self, k: int) -> int:
        """Return the stamp of sample k in integer nanoseconds."""
        num = k * NS_PER_S * self._r.denominator
        den = self._r.numerator
        return self.start_ns + (2 * num + den) // (2 * den)


class Pacer:
    """
    Which sample indices are due: k_anchor + floor(elapsed wall s x time_scale x rate).

    :meth:`rescale` changes ``time_scale`` from now on without skipping or repeating k.
    """

    def __init__(self, rate: float, time_scale: float, wall0: float, k0: int = 0):
        self.rate = float(rate)
        self.time_scale = float(time_scale)
        self._wall0 = float(wall0)
        self._k0 = int(k0)

    def due(self, wall: float) -> int:
        """Return the last sample index due at wall time ``wall`` (s, monotonic)."""
        steps = (wall - self._wall0) * self.time_scale * self.rate
        return self._k0 + int(math.floor(steps + 1e-9))

    def wall_of(self, k: int) -> float:
        """Return the wall time (s, monotonic) at which sample k falls due."""
        return self._wall0 + (k - self._k0) / (self.time_scale * self.rate)

    def lag(self, wall: float, next_k: int) -> float:
        """Return how far behind (simulated s) the next sample to publish is at ``wall``."""
        return max(0.0, (self.due(wall) - next_k + 1) / self.rate)

    def rescale(self, time_scale: float, wall: float) -> None:
        """Continue at ``time_scale`` from wall time ``wall``."""
        k = self.due(wall)
        self._wall0 = float(wall)
        self._k0 = k
        self.time_scale = float(time_scale)


def warm_up(plant, rate: float) -> None:
    """
    Integrate one sample period once and reset, so the first real step is not slow.

    The plants' compiled kernels are loaded (or compiled) on their first call, which can
    take a few hundred ms: better before the clock starts than in the middle of a stream.
    """
    plant.reset()
    plant.run(np.array([0.0, 1.0 / rate]))
    plant.reset()


class PlantSampler:
    """
    Values of samples k = 0, 1, ... of a core plant, with Gaussian measurement noise.

    Sample k is the plant at plant time (k - k_restart) / rate: :meth:`restart` (the node's
    ``~/reset``) and :meth:`replace_plant` put the plant back at rest at the next k, while
    the counter, hence the stamps, keep increasing.  ``last_k`` (None: unbounded) is the
    final sample: ``round(duration * rate)``.
    """

    def __init__(self, plant, rate: float, noise_std=0.0, seed: Optional[int] = None,
                 last_k: Optional[int] = None):
        self.plant = plant
        self.rate = float(rate)
        self.last_k = last_k
        self.next_k = 0
        self._noise_args = (noise_std, seed)
        self.noise = MeasurementNoise(*self._noise_args)
        self._k_restart = 0
        self._ahead = None
        warm_up(plant, rate)

    @staticmethod
    def last_index(duration: float, rate: float) -> Optional[int]:
        """Return the final k for ``duration`` s (0 = forever: None), as ``simulate`` does."""
        return None if duration <= 0 else int(round(duration * rate))

    @property
    def done(self) -> bool:
        """Return True once the final sample was produced."""
        return self.last_k is not None and self.next_k > self.last_k

    def prepare(self) -> None:
        """
        Integrate the next sample ahead of time; :meth:`take` then only adds the noise.

        The plant node calls this after publishing, while it waits for the next sample to
        fall due, so the integration is not on the path from due time to publication.
        """
        k = self.next_k
        if self._ahead is not None or (self.last_k is not None and k > self.last_k):
            return
        self._ahead = self._integrate(k, k)

    def take(self, k_end: int) -> Tuple[int, np.ndarray]:
        """
        Produce samples next_k .. k_end (clipped to last_k); return (first k, values).

        ``values`` has shape (n, len(plant.signal_names)); n may be 0.
        """
        if self.last_k is not None:
            k_end = min(k_end, self.last_k)
        k0 = self.next_k
        if k_end < k0:
            return k0, np.empty((0, len(self.plant.signal_names)))
        ahead, self._ahead = self._ahead, None
        if ahead is None:
            values = self._integrate(k0, k_end)
        elif k_end > k0:
            values = np.concatenate([ahead, self._integrate(k0 + 1, k_end)])
        else:
            values = ahead
        self.next_k = k_end + 1
        return k0, self.noise.apply(values)

    def _integrate(self, k0: int, k_end: int) -> np.ndarray:
        """Return the noise-free values of samples k0..k_end (the plant ends at k_end)."""
        times = np.arange(k0 - self._k_restart, k_end - self._k_restart + 1) / self.rate
        if times[0] == self.plant.t:
            return self.plant.run(times)
        return self.plant.run(np.concatenate([[self.plant.t], times]))[1:]

    def restart(self) -> None:
        """Put the plant at rest at the next sample and restart the noise stream."""
        self.plant.reset()
        self._ahead = None
        self._k_restart = self.next_k
        self.noise = MeasurementNoise(*self._noise_args)

    def replace_plant(self, plant) -> None:
        """Continue with another plant, at rest from the next sample."""
        warm_up(plant, self.rate)
        self.plant = plant
        self.restart()

    def set_noise(self, noise_std, seed: Optional[int]) -> None:
        """Use a fresh noise stream of ``noise_std`` (one or per signal) seeded by ``seed``."""
        self._noise_args = (noise_std, seed)
        self.noise = MeasurementNoise(*self._noise_args)
