# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Values a model file leaves ``auto``: derived from the data, never the paper's numbers.

A model's filter poles mu (35), observer gains chi (15) and excitation window are time
constants.  The paper's values (mu = 1.5, chi = 2, a 50 s window) suit the paper's plants
and inputs; a servo a hundred times faster, or a thermal plant a hundred times slower,
needs others.  A model file may write ``auto`` for them (and leaves them ``auto`` when it
says nothing, docs/models.md); :func:`resolve` then sets them from the data before the
identifier is built, by these rules (docs/models.md, "Derived values"):

- the data's bandwidth omega_d is the power-weighted geometric mean frequency of the
  model's signals, each scaled to unit variance, Hann window, the constant removed:
  ln omega_d = sum_k P_k ln omega_k / sum_k P_k over the pooled periodogram.  A constant
  ``auto`` (a filter pole) and an ``auto`` chi are omega_d rounded to the nearest power
  of 2^(1/2) (the pole is compiled into the kernel: a coarse grid compiles few kernels);
- the slowest excited frequency omega_lo is where the pooled power reaches 5 % of its
  total; an ``auto`` window is two periods of it, 4 pi / omega_lo;
- time options of the laws that the file does not set follow the window (``power_window``
  0.4 of it, ``std_block`` 0.1 of it: the shipped models' 20 s and 5 s of a 50 s window).

Every rule scales: the same data with time stretched by s give poles 1/s and windows s as
large (up to the grid), with amplitudes scaled nothing changes.
"""

from dataclasses import dataclass
import math
from typing import Dict, Mapping, Optional, Sequence

import numpy as np

AUTO = 'auto'
"""The value a model file writes for a derived time constant."""

LOW_QUANTILE = 0.05
"""Share of the pooled power below the slowest excited frequency omega_lo."""
WINDOW_PERIODS = 2.0
"""The derived excitation window in periods of omega_lo."""
GRID = math.sqrt(2.0)
"""Derived poles are powers of GRID (rad/s)."""


@dataclass(frozen=True)
class Bandwidth:
    """The data's bandwidth omega_d and slowest excited frequency omega_lo [rad/s]."""

    omega_d: float
    omega_lo: float

    def pole(self) -> float:
        """Return omega_d on the grid of powers of :data:`GRID`."""
        return float(GRID ** round(math.log(self.omega_d, GRID)))

    def window(self) -> float:
        """Return the derived excitation window [s]: WINDOW_PERIODS periods of omega_lo."""
        return WINDOW_PERIODS * 2.0 * math.pi / self.omega_lo


class DeriveError(ValueError):
    """The data cannot give a derived value (too few samples, every signal constant)."""


def bandwidth(t: np.ndarray, values: np.ndarray, names: Sequence[str] = ()) -> Bandwidth:
    """
    Return the bandwidth of samples ``values`` (N, k) at stamps ``t`` (N,) [s].

    The periodogram assumes the median sample period (jitter moves frequencies by its
    ratio only).  DeriveError names what is missing.
    """
    t = np.asarray(t, dtype=float)
    v = np.asarray(values, dtype=float)
    if t.shape[0] < 16:
        raise DeriveError('at least 16 samples are needed to derive the auto values, got %d'
                          % t.shape[0])
    h = float(np.median(np.diff(t)))
    n = t.shape[0]
    omega = 2.0 * np.pi * np.fft.rfftfreq(n, h)[1:]
    win = np.hanning(n)
    pooled = np.zeros(omega.shape[0])
    used = 0
    for j in range(v.shape[1]):
        x = v[:, j]
        if not np.all(np.isfinite(x)):
            x = x[np.isfinite(x)]
            if x.shape[0] != n:
                continue
        x = x - x.mean()
        s = float(np.sqrt(np.mean(x * x)))
        if not s > 0.0 or s < 1e-12 * max(1.0, float(np.max(np.abs(v[:, j])))):
            continue
        p = np.abs(np.fft.rfft(x / s * win))[1:] ** 2
        total = p.sum()
        if total > 0.0:
            pooled += p / total
            used += 1
    if not used:
        raise DeriveError('every signal (%s) is constant: no bandwidth to derive the auto '
                          'values from' % ', '.join(names))
    pooled /= pooled.sum()
    omega_d = float(np.exp(np.sum(pooled * np.log(omega))))
    k = int(np.searchsorted(np.cumsum(pooled), LOW_QUANTILE))
    omega_lo = float(omega[min(k, omega.shape[0] - 1)])
    return Bandwidth(omega_d, omega_lo)


def pending(model) -> Dict[str, object]:
    """Return what of ``model`` is ``auto`` (empty when everything is a number)."""
    return dict(model.auto)


def derived_raw(raw: Mapping[str, object], auto: Mapping[str, object],
                bw: Bandwidth) -> Dict[str, object]:
    """Return the model file's mapping with every ``auto`` value replaced by its rule's."""
    data = dict(raw)
    pole = bw.pole()
    if auto.get('constants'):
        consts = dict(data.get('constants') or {})
        for name in auto['constants']:
            consts[name] = pole
        data['constants'] = consts
    if auto.get('chi'):
        eqs = []
        for e in data.get('equations') or []:
            e = dict(e)
            if e.get('chi', AUTO) == AUTO:
                e['chi'] = pole
            eqs.append(e)
        data['equations'] = eqs
    if auto.get('window'):
        exc = dict(data.get('excitation') or {})
        exc['window'] = bw.window()
        data['excitation'] = exc
    return data


def resolve(model, t: np.ndarray, values: np.ndarray) -> 'tuple':
    """
    Return (model, derived): ``model`` with its ``auto`` values set from the samples.

    ``values`` (N, k) in ``model.signals`` order.  ``derived`` (None when nothing was
    ``auto``) says what was set and from what: ``omega_d``, ``omega_lo`` [rad/s] and the
    values by field (``constants``, ``chi``, ``window``, ``law``).
    """
    from .models import compile_model
    if not model.auto:
        return model, None
    bw = bandwidth(t, values, model.signals)
    out = compile_model(derived_raw(model.raw, model.auto, bw), model.source)
    return out, describe(out, model.auto, bw)


def describe(model, auto: Mapping[str, object], bw: Optional[Bandwidth]) -> Dict[str, object]:
    """Return the ``derived`` record of a resolved model (``tcs-identify --json``)."""
    out: Dict[str, object] = {}
    if bw is not None:
        out['omega_d'] = bw.omega_d
        out['omega_lo'] = bw.omega_lo
    if auto.get('constants'):
        out['constants'] = {c: model.constants[c] for c in auto['constants']}
    if auto.get('chi'):
        out['chi'] = {e.name: e.chi for e in model.equations if e.name in auto['chi']}
    if auto.get('window'):
        out['window'] = model.excitation['window']
    if model.derived_law:
        out['law'] = dict(model.derived_law)
    return out
