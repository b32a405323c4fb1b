# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Checks a command makes before it identifies anything: units, ranges, rates, outputs.

Each check stops the command with one line (:class:`~.common.CliError`, exit status 2)
before a sample is processed or a file is touched, so a user never gets a confident
wrong number from data the identifier cannot handle:

* ``--time-unit`` converts a time column in ms, us or ns to seconds; without it, a
  sample period the model cannot resolve is refused with a hint (:mod:`..core.limits`);
* signal values beyond the admissible range (|v| <= 1e12) are refused, naming the
  signal and the stamp;
* gains and windows that can only diverge at the data's sample period are refused;
* true parameters recorded in the data (``# parameters:``) must map names to numbers;
  ``--truth`` adds to or overrides them and must name a physical parameter;
* every option must be used: ``--map`` names a model signal, ``--gamma`` a law that has
  the gain gamma, ``--topic``, ``--master``, ``--max-age`` and ``--sources`` a bag (the
  last three signals from several topics of it);
* an output path that is also an input is refused (:mod:`..data.atomic`).
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping
import math
from typing import Optional

import numpy as np

from .common import CliError, key_values, topic_given
from ..core.limits import check_signals, SIGNAL_MAX, TIME_UNITS
from ..core.segments import DEFAULT_GAP_FACTOR, LOST_FACTOR, observed_period
from ..data.dispatch import is_bag
from ..data.multisource import seconds
from ..data.sources import SourceError

__all__ = ['add_options', 'check_bag_options', 'check_data', 'check_gain_option',
           'check_gap_factor', 'check_map', 'check_stream', 'check_truth', 'merge_truth',
           'to_seconds']


def add_options(parser: argparse.ArgumentParser) -> None:
    """Add ``--time-unit`` and ``--gap-factor`` to a command that reads samples."""
    parser.add_argument('--time-unit', choices=tuple(TIME_UNITS), default='s',
                        help='unit of the time column or stamps: s (default), ms, us, ns')
    parser.add_argument('--gap-factor', type=float, default=DEFAULT_GAP_FACTOR,
                        metavar='F', help='a stamp step over F nominal sample periods is a '
                        'gap: filters restart, estimates are kept (default %g)'
                        % DEFAULT_GAP_FACTOR)


def to_seconds(stream, unit: str) -> None:
    """
    Convert a stream's stamps given in ``unit`` to seconds, in place (``s``: nothing).

    Through integer nanoseconds, whole units and fraction apart (wall-clock stamps in ms
    keep their precision): a column in ms gives the same stamps, to the nanosecond, and
    the same seconds as the column written in seconds.
    """
    factor = TIME_UNITS[unit]
    if factor == 1.0:
        return
    per_unit = int(round(factor * 1e9))           # ns per unit: 10**6 for ms
    v = np.asarray(stream.t, dtype=float)
    whole = np.floor(v)
    ns = whole.astype(np.int64) * per_unit + np.round((v - whole) * per_unit).astype(np.int64)
    stream.stamps_ns = ns
    stream.t = ns / 1e9


def check_stream(args, stream, guard, values: Optional[np.ndarray] = None, names=(),
                 limit: Optional[float] = SIGNAL_MAX) -> None:
    """
    Convert the stamps to seconds (``--time-unit``) and run :func:`check_data` on them.

    The preflight of every command that identifies samples (``tcs-identify``,
    ``tcs-report``, ``tcs-analyze``): ``args`` carries the options of
    :func:`add_options`.
    """
    to_seconds(stream, args.time_unit)
    check_data(guard, stream.t, values, names, args.gap_factor, limit)


def check_data(guard, t: np.ndarray, values: Optional[np.ndarray], names, gap_factor: float,
               limit: Optional[float] = SIGNAL_MAX) -> None:
    """
    Refuse data this identifier cannot give a result from (module docstring).

    ``guard`` is the run's :class:`~..core.guarded.Guard`; ``t`` in seconds; ``values``
    (N, len(names)) in the identifier's signal order, checked against ``limit`` (None:
    not checked; ``tcs-analyze`` reads a diverging record up to where it diverges).
    """
    check_gap_factor(gap_factor)
    problem = (check_signals(t, values, tuple(names), limit, finite_only=True)
               if values is not None and limit is not None else None)
    if problem:
        raise CliError('%s; rescale the data (signals beyond this overflow the regressor '
                       'products)' % problem)
    problem = guard.check_period(observed_period(t))
    if problem:
        raise CliError(problem)


def check_gap_factor(gap_factor: float) -> None:
    """Refuse a ``--gap-factor`` that is not a number above the lost-sample factor (1.5)."""
    if not (math.isfinite(gap_factor) and gap_factor > LOST_FACTOR):
        raise CliError('--gap-factor must be a number > %g, got %r' % (LOST_FACTOR, gap_factor))


def check_truth(value: object, where: str) -> Optional[dict]:
    """Return recorded true parameters as a name -> float map; one line if misshapen."""
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise CliError('%s: the recorded parameters must map names to numbers, got %s'
                       % (where, type(value).__name__))
    out = {}
    for k, v in value.items():
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise CliError('%s: recorded parameter %s must be a finite number, got %r'
                           % (where, k, v))
        out[str(k)] = float(v)
    return out


def merge_truth(items, recorded: object, where: str, known, model: str) -> Optional[dict]:
    """
    Return the true parameters: those recorded in the data, added to or overridden by ``--truth``.

    ``items`` are the ``--truth NAME=VALUE`` options, ``recorded`` the data's
    ``parameters`` (checked with :func:`check_truth`), ``known`` the model's physical
    parameters.  A ``--truth`` name that is neither one of them nor recorded, or a value
    that is not finite, is refused in one line.  None when nothing is known.
    """
    given = key_values(items, '--truth')
    truth = dict(check_truth(recorded, where) or {})
    names = list(dict.fromkeys(list(known) + list(truth)))
    for k, v in given.items():
        if k not in names:
            raise CliError("--truth %s=%g: '%s' is not a physical parameter of model %s "
                           '(parameters: %s)' % (k, v, k, model, ', '.join(names) or 'none'))
        if not math.isfinite(v):
            raise CliError('--truth %s: must be a finite number, got %r' % (k, v))
    truth.update(given)
    return truth or None


def check_map(items, model) -> None:
    """
    Refuse a ``--map MODEL=...`` whose MODEL is not a signal of the model (one line).

    The model's signals: those its equations and its ``structures`` block read
    (:func:`..core.analysis.needed_signals`) and those its ``signals:`` list declares.
    """
    from ..core.analysis import needed_signals
    signals = tuple(dict.fromkeys(list(needed_signals(model))
                                  + [str(s) for s in model.raw.get('signals') or ()]))
    for item in items or ():
        name, _, value = item.partition('=')
        if name not in signals:
            raise CliError("--map %s=%s: '%s' is not a signal of model %s (signals: %s)"
                           % (name, value, name, model.name, ', '.join(signals)))


def check_gain_option(gamma: Optional[float], law) -> None:
    """
    Refuse ``--gamma`` for a law without the gain gamma (``rls``), or a gamma not > 0.

    ``law`` is the law class that will run (:data:`..core.laws.LAWS`); its declared
    options say whether it has a gamma.
    """
    if gamma is None:
        return
    if 'gamma' not in {o.name for o in law.options}:
        raise CliError('--gamma %g: law %s has no adaptation gain gamma (its gain is the '
                       'covariance: law.initial_covariance and law.forgetting, docs/laws.md); '
                       'leave --gamma out, or choose --law gradient or normalized-gradient'
                       % (gamma, law.name))
    if not (math.isfinite(gamma) and gamma > 0):
        raise CliError('--gamma must be a finite number > 0, got %r' % gamma)


def check_bag_options(args, several: Optional[bool]) -> None:
    """
    Refuse the bag options where they would be ignored (one line naming the option).

    ``--topic`` (given, without ``--out-bag``, which names its topic), ``--sources``,
    ``--master`` and ``--max-age`` on a CSV file; ``--master`` and ``--max-age`` on a bag
    whose signals are not on several topics (``several``: ``--map MODEL=TOPIC:TYPE:FIELD``
    or ``--sources`` map some; None: not known yet, not checked); ``--max-age`` outside
    the node's range of align.max_age.
    """
    used = [('--sources', getattr(args, 'sources', None)),
            ('--master', getattr(args, 'master', None)),
            ('--max-age', getattr(args, 'max_age', None))]
    if not is_bag(args.data):
        if topic_given(args) and not getattr(args, 'out_bag', None):
            used.insert(0, ('--topic', args.topic))
        for option, value in used:
            if value is not None:
                raise CliError('%s %s: an option of a bag; %s is not a bag (a CSV file has '
                               'no topics)' % (option, value, args.data))
        return
    if getattr(args, 'max_age', None) is not None:
        try:
            seconds('--max-age', args.max_age)
        except SourceError as exc:
            raise CliError(str(exc)) from None
    if several is False:
        for option, value in used[1:]:
            if value is not None:
                raise CliError('%s %s: applies to signals from several topics (--map '
                               'MODEL=TOPIC:TYPE:FIELD or --sources, docs/nodes.md); the model '
                               'signals here all come from --topic %s'
                               % (option, value, args.topic))
