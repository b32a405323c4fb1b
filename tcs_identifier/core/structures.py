# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The optional ``structures`` block of a model file: what the analysis needs of the system.

The identification equations say nothing about the system's channels, so the paper's
analysis (``tcs-analyze``, :mod:`tcs_identifier.core.analysis`) reads it from this block:

``inputs``
    the master inputs g_i of the channels (EC condition (8), Theorems 1 and 4);
``pairs``
    the structures S_{u,y} of section 1.2, one per channel: ``u`` and ``y`` are
    filter-free expressions of measured signals (Example 1: y against eps1 = g1 - y1 and
    y1 against eps = g - y), ``input`` optionally the channel's master input g_i; the secant
    test (18) compares the slopes of their least-squares secants;
``delta``
    the slope threshold delta_xi of the test (default 0.2, as in Example 1);
``layers``
    the layer k of each equation: k = 1 is Theorem 4's (14)-(16), (23), k >= 2 is
    Theorem 5's (17), (19), (25) (default 1 for every equation);
``true_values``
    the model parameters as expressions of the physical parameters (and constants), so
    that a known truth (simulated data, ``--truth``) gives the true thetas of V_Delta.

Errors are :class:`ValueError` subclasses raised by the caller's error type, each naming
the field (``structures: pairs[1]: u: ...``).  See ``docs/models.md``.
"""

from dataclasses import dataclass, field
import math
from typing import Callable, Dict, Mapping, Optional, Sequence, Tuple

from . import expressions as ex


def delta_problem(delta: object) -> Optional[str]:
    """
    Return why ``delta`` is no slope threshold of the secant test (18), or None.

    The admissible range is 0 < delta < inf: the test compares |slope difference| with
    delta, so 0 calls every pair of secants different and inf none (the model file's
    ``structures.delta`` and ``tcs-analyze --delta``: one check).
    """
    if isinstance(delta, bool) or not isinstance(delta, (int, float)) or \
            not math.isfinite(delta) or delta <= 0:
        return 'must be a finite number > 0, got %r' % (delta,)
    return None


STRUCTURE_KEYS = {'inputs', 'pairs', 'delta', 'layers', 'true_values'}
PAIR_KEYS = {'name', 'u', 'y', 'input'}
DEFAULT_DELTA = 0.2


@dataclass
class Pair:
    """One structure S_{u,y}: the secant (18) of ``y`` against ``u`` for one channel."""

    name: str
    u_text: str
    y_text: str
    u: ex.Node
    y: ex.Node
    channel_input: Optional[str] = None   # the channel's master input g_i


@dataclass
class Structures:
    """The compiled ``structures`` block (see module docstring)."""

    inputs: Tuple[str, ...] = ()
    pairs: Tuple[Pair, ...] = ()
    delta: float = DEFAULT_DELTA
    layers: Dict[str, int] = field(default_factory=dict)
    true_values: Dict[str, ex.Node] = field(default_factory=dict)
    true_texts: Dict[str, str] = field(default_factory=dict)


def compile_structures(raw, where: str, signals: Sequence[str], constants: Mapping[str, float],
                       equations: Sequence[str], params: Sequence[str],
                       physical: Sequence[str], error: Callable[[str], Exception]
                       ) -> Optional[Structures]:
    """Validate and compile a ``structures`` block; None when the model has none."""
    if raw is None:
        return None
    w = where + ': structures'
    _check_keys(raw, STRUCTURE_KEYS, w, 'a mapping', error)
    out = Structures()
    inputs = raw.get('inputs') or []
    if not isinstance(inputs, list) or not all(isinstance(s, str) for s in inputs):
        raise error('%s: inputs: must be a list of signal names, got %r' % (w, inputs))
    for s in inputs:
        if s not in signals:
            raise error("%s: inputs: '%s' is not a signal of the model (signals: %s)"
                        % (w, s, ', '.join(signals)))
    out.inputs = tuple(inputs)
    delta = raw.get('delta', DEFAULT_DELTA)
    problem = delta_problem(delta)
    if problem:
        raise error('%s: delta: %s' % (w, problem))
    out.delta = float(delta)
    out.pairs = _pairs(raw.get('pairs'), w, signals, constants, error)
    out.layers = dict.fromkeys(equations, 1)
    layers = raw.get('layers') or {}
    if not isinstance(layers, Mapping):
        raise error('%s: layers: must be a mapping equation: layer, got %r' % (w, layers))
    for k, v in layers.items():
        if str(k) not in out.layers:
            raise error("%s: layers: '%s' is not an equation of the model (equations: %s)"
                        % (w, k, ', '.join(equations)))
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise error('%s: layers: %s: must be an integer >= 1, got %r' % (w, k, v))
        out.layers[str(k)] = int(v)
    tv = raw.get('true_values') or {}
    if not isinstance(tv, Mapping):
        raise error('%s: true_values: must be a mapping parameter: expression, got %r'
                    % (w, tv))
    for k, text in tv.items():
        if str(k) not in params:
            raise error("%s: true_values: '%s' is not a model parameter (parameters: %s)"
                        % (w, k, ', '.join(params)))
        try:
            node = ex.parse(text, "%s: true_values: '%s'" % (w, k), (), constants,
                            tuple(physical), allow_filters=False)
        except ex.ExpressionError as exc:
            raise error(str(exc)) from None
        out.true_values[str(k)] = node
        out.true_texts[str(k)] = str(text)
    return out


def _check_keys(raw, allowed, where: str, what: str, error: Callable[[str], Exception]) -> None:
    """Raise ``error`` unless ``raw`` is a mapping (``what``) whose keys are all ``allowed``."""
    if not isinstance(raw, Mapping):
        raise error('%s: must be %s, got %r' % (where, what, raw))
    extra = sorted(set(raw) - allowed)
    if extra:
        raise error("%s: unknown key '%s' (allowed: %s)"
                    % (where, extra[0], ', '.join(sorted(allowed))))


def _pairs(raw, w, signals, constants, error) -> Tuple[Pair, ...]:
    if raw is None:
        return ()
    if not isinstance(raw, list) or len(raw) != 2:
        raise error('%s: pairs: must be a list of two structures (one per channel), got %r'
                    % (w, raw))
    out = []
    for i, p in enumerate(raw):
        wp = '%s: pairs[%d]' % (w, i)
        _check_keys(p, PAIR_KEYS, wp, 'a mapping with u and y', error)
        nodes = []
        for key in ('u', 'y'):
            if key not in p:
                raise error('%s: %s: missing' % (wp, key))
            try:
                nodes.append(ex.parse(p[key], '%s: %s' % (wp, key), tuple(signals), constants,
                                      allow_filters=False))
            except ex.ExpressionError as exc:
                raise error(str(exc)) from None
        inp = p.get('input')
        if inp is not None and inp not in signals:
            raise error("%s: input: '%s' is not a signal of the model (signals: %s)"
                        % (wp, inp, ', '.join(signals)))
        name = str(p.get('name') or '%s ~ %s' % (p['y'], p['u']))
        out.append(Pair(name, str(p['u']), str(p['y']), nodes[0], nodes[1], inp))
    return tuple(out)
