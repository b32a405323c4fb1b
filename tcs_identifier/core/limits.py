# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Admissible ranges: values the identifier accepts, checked up front, in one place.

Some inputs cannot give a result however long the run: they overflow a later
computation (a signal of 1e308 squares to inf in the Gram matrix (8)), or they make the
discrete realisation of the law (21) unstable however the data look.  They are refused
before any sample is processed, with one line naming the field and the range:

=======================  ===========================================  =====================
what                     admissible                                   why
=======================  ===========================================  =====================
signal values            finite, ``|v| <= SIGNAL_MAX`` (1e12)         products and squares
                                                                      of regressors stay
                                                                      far from overflow
constants, initial       finite, ``|v| <= SIGNAL_MAX``                the same
estimates
sample period h          ``h * r <= MAX_STEP_RATE`` (0.5), r the      the Heun steps of the
                         model's fastest rate (max chi_o, filter      observer (15) and the
                         poles mu)                                    filters (35) resolve
                                                                      them; ms or ns stamps
                                                                      fail here
adaptation gain          ``h * sqrt(10 gamma_i chi_i) <= MAX_STEP``   the law's fast mode
(gain_scaling: power)    (0.6)                                        (frequency
                                                                      sqrt(Gamma phi^2),
                                                                      capped at
                                                                      10 gamma chi) is
                                                                      resolved
power_window             ``power_window >= max(10 h, 1 / r)``         a power that follows
                                                                      phi^2 faster than the
                                                                      observer makes the
                                                                      gain gamma chi / phi^2
                                                                      at zero crossings
                                                                      (0.1 s diverged on the
                                                                      shipped data)
windows, warmup          ``<= WINDOW_MAX`` (1e9 s)                    stated range
expression text          ``<= EXPRESSION_CHARS`` (2000) characters,   parsing stays cheap
                         nesting ``<= EXPRESSION_DEPTH`` (200)
model size               ``<= MODEL_TERMS_MAX`` (400) regressor       the kernel compiles
                         terms (regressors summed over equations)     in under a minute
                                                                      (time grows with the
                                                                      square; 2000 terms:
                                                                      minutes, 1 GB)
=======================  ===========================================  =====================

The rate checks need the sample period and so run once it is known (the first samples
of a stream, or the data of a file).  A check returns None or the one-line problem; the
caller raises its own error type (see :func:`parse_expression_tree` for the exception).
"""

from __future__ import annotations

import ast
from collections.abc import Iterable, Mapping
import math
from typing import Optional
import warnings

import numpy as np

__all__ = ['check_gains', 'check_period', 'check_signals', 'check_value', 'EXPRESSION_CHARS',
           'EXPRESSION_DEPTH', 'ExpressionLimitError', 'parse_expression_tree',
           'MODEL_TERMS_MAX', 'SAMPLES_MAX', 'SIGNAL_MAX', 'time_unit_hint', 'TIME_UNITS',
           'WINDOW_MAX']

SIGNAL_MAX = 1e12
WINDOW_MAX = 1e9
SAMPLES_MAX = 100_000_000
"""Samples of one simulated run (``tcs-simulate``, ``tcs-demo --offline``): about 6 GB."""
MAX_STEP_RATE = 0.5
MAX_STEP = 0.6
EXPRESSION_CHARS = 2000
EXPRESSION_DEPTH = 200
MODEL_TERMS_MAX = 400
"""Regressor terms of one model (summed over its equations): the numba kernel's compile
time grows with their square (bench/bench_model_size.py on a shared 2-core machine: 200
terms 10-45 s, 400 terms 47-64 s, 800 terms 206 s; docs/models.md)."""

TIME_UNITS = {'s': 1.0, 'ms': 1e-3, 'us': 1e-6, 'ns': 1e-9}
"""Units a time column may be given in (``--time-unit``), as factors to seconds."""


class ExpressionLimitError(ValueError):
    """An expression is too long or too deeply nested (one short line)."""


def check_value(value: float, where: str, limit: float = SIGNAL_MAX) -> Optional[str]:
    """Return None if ``value`` is finite and within ``limit``, else the problem."""
    v = float(value)
    if not math.isfinite(v):
        return '%s: must be finite, got %r' % (where, value)
    if abs(v) > limit:
        return '%s: %r is outside the admissible range |v| <= %g' % (where, value, limit)
    return None


def fastest_rate(chi: Iterable[float], poles: Iterable[float]) -> float:
    """Return the fastest rate (1/s) of a model: its largest chi_o or filter pole mu."""
    return max([float(c) for c in chi] + [float(m) for m in poles] + [0.0])


def check_period(period: float, rate: float, hint: bool = True) -> Optional[str]:
    """
    Return None if the sample period resolves the model's fastest rate, else the problem.

    A period that does not (``period * rate > MAX_STEP_RATE``) is most often a time column
    in milliseconds or nanoseconds, and the message says which unit would fit (``hint``
    False: not for a rate the user chose, ``tcs-demo --rate``).
    """
    if not (period > 0 and math.isfinite(period)):
        return 'sample period %r s is not a positive number' % period
    if rate <= 0 or period * rate <= MAX_STEP_RATE:
        return None
    return ('sample period %.3g s is too long for this model (its fastest rate is %.3g/s: '
            'at most %.3g s)%s' % (period, rate, MAX_STEP_RATE / rate,
                                   time_unit_hint(period, rate) if hint else ''))


def time_unit_hint(period: float, rate: float) -> str:
    """Return a hint naming the time unit that would make ``period`` plausible, or ''."""
    for unit in ('ms', 'us', 'ns'):
        h = period * TIME_UNITS[unit]
        if h * rate <= MAX_STEP_RATE and h >= 1e-7:
            return ('; are the stamps in %s? then give --time-unit %s (a %.3g Hz recording)'
                    % (unit, unit, 1.0 / h))
    return '; record faster or use a model with slower dynamics'


def check_gains(period: float, gamma: Mapping[str, float], chi: Mapping[str, float],
                scaling: str, power_window: float, rate: float = 0.0) -> Optional[str]:
    """
    Return None if the law's gains and window suit the sample period, else the problem.

    ``gamma`` maps each parameter to gamma_i and ``chi`` to the chi_i of its equations
    (the average when it is shared, as the law uses it); ``rate`` is the model's fastest
    rate (:func:`fastest_rate`).  Measured on Example 1 at 100 Hz: gamma 220 converged,
    300 diverged (the bound admits 180); power_window 0.3 s converged, 0.1 s diverged.
    Only the power-normalised law has an up-front bound; with ``gain_scaling: none`` the
    bound depends on the signals, and :mod:`.divergence` is the only guard.
    """
    if not (period > 0 and math.isfinite(period)):
        return None
    if scaling == 'power':
        least = max(10 * period, 1.0 / rate if rate > 0 else 0.0)
        if power_window < least:
            return ("law.power_window %g s is below %.3g s (10 sample periods and the model's "
                    'fastest time constant): the law can only diverge'
                    % (power_window, least))
        worst = max(gamma, key=lambda p: gamma[p] * chi.get(p, 1.0), default=None)
        if worst is not None:
            fast = math.sqrt(10.0 * gamma[worst] * chi.get(worst, 1.0))
            if period * fast > MAX_STEP:
                limit = (MAX_STEP / period) ** 2 / (10.0 * chi.get(worst, 1.0))
                return ('gamma of %s = %g is too large for a sample period of %.3g s: the law '
                        'can only diverge; at most %.3g at this rate'
                        % (worst, gamma[worst], period, limit))
    return None


def parse_expression_tree(text: str) -> ast.Expression:
    """
    Parse an expression text with Python's parser, within the stated size and depth.

    Raises :class:`ExpressionLimitError` (one short line) for a text longer than
    :data:`EXPRESSION_CHARS` or nested deeper than :data:`EXPRESSION_DEPTH`, and
    ``SyntaxError`` as ``ast.parse`` does.
    """
    if len(text) > EXPRESSION_CHARS:
        raise ExpressionLimitError('expression too long (%d characters, at most %d)'
                                   % (len(text), EXPRESSION_CHARS))
    try:
        with warnings.catch_warnings():     # '1x': a SyntaxWarning, then the SyntaxError
            warnings.simplefilter('ignore', SyntaxWarning)
            tree = ast.parse(text, mode='eval')
    except (RecursionError, MemoryError):
        raise ExpressionLimitError('expression nested too deeply (at most %d levels)'
                                   % EXPRESSION_DEPTH) from None
    stack = [(tree.body, 1)]
    while stack:
        node, depth = stack.pop()
        if depth > EXPRESSION_DEPTH:
            raise ExpressionLimitError('expression nested too deeply (at most %d levels)'
                                       % EXPRESSION_DEPTH)
        stack.extend((c, depth + 1) for c in ast.iter_child_nodes(node))
    return tree


def check_signals(t, values, names, limit: float = SIGNAL_MAX,
                  finite_only: bool = False) -> Optional[str]:
    """
    Return None if every sample is within ``limit``, else where it first is not.

    ``t`` (N,) stamps, ``values`` (N, len(names)).  A NaN or Inf counts as beyond the
    limit unless ``finite_only`` (data files: the sample path drops or stops at those
    with its own message).  Used on a simulated run (an unstable plant grows without
    bound, then overflows to inf and nan) and on data read from a file.
    """
    v = np.asarray(values, dtype=float)
    with np.errstate(invalid='ignore'):
        bad = np.abs(v) > limit if finite_only else ~(np.abs(v) <= limit)
        if finite_only:
            bad &= np.isfinite(v)
    rows = np.flatnonzero(bad.any(axis=1)) if v.ndim == 2 else np.zeros(0, int)
    if not rows.size:
        return None
    k = int(rows[0])
    col = int(np.argmax(bad[k]))
    return '%s = %r at t=%.6g s is beyond the admissible range |v| <= %g' % (
        names[col], float(v[k, col]), float(t[k]), limit)
