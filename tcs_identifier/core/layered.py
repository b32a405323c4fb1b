# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The layered two-channel system's structure, eqs (1)-(2): parsed, checked, made matrices.

:func:`layered_config` checks the structured parameters ``{layers, cross, channels}`` of
``layered`` (docs/signals_and_plants.md) and normalises them; :func:`layered_matrices`
builds the linear system X' = M X + N G + P G', measured Cx X + Dx G, that
:class:`~tcs_identifier.core.plants.LayeredPlant` integrates; :func:`layered_parameters`
names its true parameters flat.  The small validators shared with the plants live here
too.  A bad field raises :class:`PlantConfigError` naming it.
"""

from collections.abc import Mapping
import math
import numbers

import numpy as np

from tcs_identifier.errors import TcsError

__all__ = ['LAYERED_DEFAULT', 'PlantConfigError', 'check_keys', 'finite', 'is_number',
           'layered_config', 'layered_config_json', 'layered_matrices', 'layered_parameters']


class PlantConfigError(TcsError, ValueError):
    """An invalid plant configuration; the one-line message names the offending field."""


LAYERED_DEFAULT = {
    'layers': [
        {'A': [[-1.0]], 'B': [1.0], 'C': [1.0]},
        {'A': [[0.0, 1.0], [-2.0, -3.0]], 'B': [0.0, 1.0], 'C': [2.0, 0.0]},
    ],
    'cross': [{'type': 'constant', 'gain': 0.5}],
}


def layered_matrices(cfg):
    layers, cross = cfg['layers'], cfg['cross']
    n_layers = len(layers[1])
    offset = {}
    nx = 0
    for k in range(n_layers):
        for i in (1, 2):
            offset[i, k] = nx
            nx += layers[i][k][0].shape[0]
    width = nx + 4  # functional coefficients over (X, g1, g2, g1', g2')
    xdot = np.zeros((nx, width))
    known = np.zeros(nx, dtype=bool)

    def output(i, k):
        f = np.zeros(width)
        c = layers[i][k][2]
        f[offset[i, k]:offset[i, k] + c.size] = c
        return f

    def deriv(f, where):
        if np.any(f[nx + 2:] != 0):
            raise PlantConfigError('%s: differentiating link needs the second derivative of an '
                                   'input g (a derivative of a derivative), which cannot be '
                                   'computed exactly' % where)
        if np.any((f[:nx] != 0) & ~known):
            raise PlantConfigError('%s: differentiating link needs the state derivative of a '
                                   'later layer whose input depends on this signal (an '
                                   'algebraic loop, from a derivative of a derivative through '
                                   'C^T B != 0)' % where)
        out = f[:nx] @ xdot
        out[nx + 2:] += f[nx:nx + 2]
        return out

    def apply(d, f, where):
        gain, kd = d
        return gain * f + (kd * deriv(f, where) if kd != 0 else 0.0)

    received = {}
    for k in range(n_layers):
        for i in (1, 2):
            j = 3 - i
            if k == 0:
                u = -output(i, n_layers - 1)
                u[nx + i - 1] += 1.0
            else:
                field = cfg['cross_field'][i]
                s = output(j, k - 1)
                if k >= 2:
                    where = 'parameter %r (d_%d nested in d_%d, channel %d)' % (
                        '%s[%d]' % (field, k - 1), k - 1, k, i)
                    s = s + apply(cross[i][k - 2], received[j, k - 1], where)
                where = 'parameter %r (d_%d, channel %d)' % ('%s[%d]' % (field, k), k, i)
                received[i, k] = apply(cross[i][k - 1], s, where)
                u = output(i, k - 1) + received[i, k]
            a, b, _ = layers[i][k]
            o = offset[i, k]
            rows = np.outer(b, u)
            rows[:, o:o + a.shape[0]] += a
            xdot[o:o + a.shape[0]] = rows
        for i in (1, 2):
            o = offset[i, k]
            known[o:o + layers[i][k][0].shape[0]] = True
    cx = np.zeros((2 + 2 * n_layers, nx))
    dx = np.zeros((2 + 2 * n_layers, 2))
    dx[0, 0] = dx[1, 1] = 1.0
    for k in range(n_layers):
        for i in (1, 2):
            cx[2 + 2 * k + i - 1] = output(i, k)[:nx]
    return xdot[:, :nx], xdot[:, nx:nx + 2], xdot[:, nx + 2:], cx, dx


def layered_parameters(cfg):
    out = {}
    layers, cross = cfg['layers'], cfg['cross']
    for k in range(len(layers[1])):
        same = all(np.array_equal(x, y) for x, y in zip(layers[1][k], layers[2][k]))
        for i in ((0,) if same else (1, 2)):
            a, b, c = layers[i or 1][k]
            sfx = '' if same else '_ch%d' % i
            for r in range(a.shape[0]):
                for col in range(a.shape[1]):
                    out['A%d_%d_%d%s' % (k + 1, r, col, sfx)] = float(a[r, col])
            for r in range(b.size):
                out['B%d_%d%s' % (k + 1, r, sfx)] = float(b[r])
            for r in range(c.size):
                out['C%d_%d%s' % (k + 1, r, sfx)] = float(c[r])
    for k in range(len(cross[1])):
        same = cross[1][k] == cross[2][k]
        for i in ((0,) if same else (1, 2)):
            gain, kd = cross[i or 1][k]
            sfx = '' if same else '_ch%d' % i
            out['d%d%s' % (k + 1, sfx)] = float(gain)
            if kd != 0:
                out['d%d_kd%s' % (k + 1, sfx)] = float(kd)
    return out


def layered_config_json(cfg):
    def layer(abc):
        return {'A': abc[0].tolist(), 'B': abc[1].tolist(), 'C': abc[2].tolist()}

    def op(d):
        if d[1] == 0:
            return {'type': 'constant', 'gain': d[0]}
        return {'type': 'derivative', 'gain': d[0], 'kd': d[1]}

    out = {'layers': [layer(x) for x in cfg['layers'][1]],
           'cross': [op(d) for d in cfg['cross'][1]]}
    out['channels'] = {2: {'layers': [layer(x) for x in cfg['layers'][2]],
                           'cross': [op(d) for d in cfg['cross'][2]]}}
    return out


def _matrix(x, where, shape):
    try:
        arr = np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise PlantConfigError('parameter %r must be numeric, got %r' % (where, x)) from None
    if any(isinstance(v, (bool, str)) for v in np.array(x, dtype=object).reshape(-1)):
        raise PlantConfigError('parameter %r must be numeric, got %r' % (where, x))
    if shape == 'square':
        if arr.ndim == 0:
            arr = arr.reshape(1, 1)
        if arr.ndim != 2 or arr.shape[0] != arr.shape[1] or arr.shape[0] == 0:
            raise PlantConfigError('parameter %r must be a square matrix (list of rows), got '
                                   'shape %s' % (where, arr.shape))
    else:
        arr = arr.reshape(-1) if arr.ndim == 0 else arr
        if arr.ndim != 1 or arr.size != shape:
            raise PlantConfigError('parameter %r must be a vector of length %d to match A, got '
                                   'shape %s' % (where, shape, arr.shape))
    if not np.all(np.isfinite(arr)):
        raise PlantConfigError('parameter %r must be finite, got %r' % (where, x))
    return arr


def check_keys(d, allowed, where):
    if not isinstance(d, Mapping):
        if not where:
            raise PlantConfigError('parameters must be a mapping of name to value, got %r' % d)
        raise PlantConfigError('parameter %r must be a mapping, got %r' % (where, d))
    for key in d:
        if key not in allowed and str(key) not in allowed:
            raise PlantConfigError('unknown parameter %r (allowed: %s)'
                                   % ('%s.%s' % (where, key) if where else key,
                                      ', '.join(str(a) for a in allowed)))


def _layer(entry, where, base=None):
    check_keys(entry, ('A', 'B', 'C'), where)
    if base is None:
        for key in ('A', 'B', 'C'):
            if key not in entry:
                raise PlantConfigError('parameter %r is missing' % ('%s.%s' % (where, key)))
        base = (None, None, None)
    a = _matrix(entry['A'], where + '.A', 'square') if 'A' in entry else base[0]
    q = a.shape[0]
    b = _matrix(entry['B'], where + '.B', q) if 'B' in entry else base[1]
    c = _matrix(entry['C'], where + '.C', q) if 'C' in entry else base[2]
    if b.size != q or c.size != q:
        raise PlantConfigError('parameter %r: B and C must have length %d to match A'
                               % (where, q))
    eig = np.linalg.eigvals(a)
    if np.max(eig.real) >= 0:
        raise PlantConfigError('parameter %r is not Hurwitz (eigenvalue %s has real part >= 0)'
                               % (where + '.A', np.round(eig[np.argmax(eig.real)], 6)))
    return a, b, c


def _operator(d, where):
    if is_number(d):
        d = {'type': 'constant', 'gain': d}
    check_keys(d, ('type', 'gain', 'kd'), where)
    kind = d.get('type', 'constant')
    if kind not in ('constant', 'derivative'):
        raise PlantConfigError("parameter %r must be 'constant' or 'derivative', got %r"
                               % (where + '.type', kind))
    if kind == 'constant' and 'kd' in d:
        raise PlantConfigError('parameter %r is only allowed with type derivative'
                               % (where + '.kd'))
    if kind == 'derivative' and 'kd' not in d:
        raise PlantConfigError('parameter %r is missing (type derivative)' % (where + '.kd'))
    gain = finite(d.get('gain'), where + '.gain')
    kd = finite(d['kd'], where + '.kd') if kind == 'derivative' else 0.0
    return gain, kd


def _layer_list(value, where, base):
    """Parse a full list of layers, or (with base) a list/mapping of per-layer overrides."""
    n = None if base is None else len(base)
    if isinstance(value, Mapping) and base is not None:
        out = list(base)
        for key, entry in value.items():
            k = _index(key, n, where)
            out[k - 1] = _layer(entry, '%s[%d]' % (where, k), base[k - 1])
        return out
    if not isinstance(value, (list, tuple)) or not value:
        raise PlantConfigError('parameter %r must be a non-empty list of layers' % where)
    if n is not None and len(value) != n:
        raise PlantConfigError('parameter %r must list %d layers, got %d'
                               % (where, n, len(value)))
    return [_layer(e, '%s[%d]' % (where, k), None if base is None else base[k - 1])
            for k, e in enumerate(value, start=1)]


def _index(key, n, where):
    try:
        k = int(key)
    except (TypeError, ValueError):
        k = 0
    if isinstance(key, bool) or k < 1 or k > n or str(k) != str(key).strip():
        raise PlantConfigError('parameter %r: key %r must be a layer number 1..%d'
                               % (where, key, n))
    return k


def _cross_list(value, where, n_cross):
    if value is None:
        value = []
    if not isinstance(value, (list, tuple)) or len(value) != n_cross:
        raise PlantConfigError('parameter %r must list %d cross-connection operator(s) '
                               'd_1..d_%d (one per layer after the first), got %r'
                               % (where, n_cross, n_cross, value))
    return [_operator(d, '%s[%d]' % (where, k)) for k, d in enumerate(value, start=1)]


def layered_config(params):
    params = LAYERED_DEFAULT if params is None else params
    check_keys(params, ('layers', 'cross', 'channels'), '')
    if 'layers' not in params:
        raise PlantConfigError("parameter 'layers' is missing")
    shared = _layer_list(params['layers'], 'layers', None)
    n_cross = len(shared) - 1
    shared_cross = _cross_list(params.get('cross'), 'cross', n_cross)
    layers = {1: shared, 2: shared}
    cross = {1: shared_cross, 2: shared_cross}
    cross_field = {1: 'cross', 2: 'cross'}
    channels = params.get('channels') or {}
    check_keys(channels, ('1', '2'), 'channels')
    for key, over in channels.items():
        i = int(key)
        where = 'channels.%d' % i
        check_keys(over, ('layers', 'cross'), where)
        if 'layers' in over:
            layers[i] = _layer_list(over['layers'], where + '.layers', shared)
        if 'cross' in over:
            cross[i] = _cross_list(over['cross'], where + '.cross', n_cross)
            cross_field[i] = where + '.cross'
    return {'layers': layers, 'cross': cross, 'cross_field': cross_field}


def is_number(x):
    """Return True for a real number that is not a bool."""
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def finite(x, where):
    """Return ``x`` as a float; PlantConfigError unless it is a finite number."""
    if not is_number(x):
        raise PlantConfigError('parameter %r must be a number, got %r' % (where, x))
    if not math.isfinite(x):
        raise PlantConfigError('parameter %r must be finite, got %r' % (where, x))
    return float(x)
