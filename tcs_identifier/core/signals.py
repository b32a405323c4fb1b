# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Excitation signals g(t) with their exact time derivatives.

A signal is built from a spec: a number (a constant) or a mapping as read from YAML, for
example ``{type: sine, amplitude: 1.5, omega: 0.314159}``. All angular frequencies are in rad/s
and are named ``omega``; phases are in rad; every type accepts ``offset`` (default 0). The spec
language is documented in ``docs/signals_and_plants.md``.

Signals are vectorised: ``value(t)`` and ``derivative(t)`` take a float or a numpy array and
return the same shape (a float for a float). The derivative of a piecewise-constant signal
(square wave, PRBS) is 0 wherever it exists; the jumps carry Dirac impulses that are not
represented. Consumers that need a derivative across a jump must avoid it (the plants do, by
a state transformation).
"""

from collections.abc import Mapping
import math
import numbers

import numba
import numpy as np

from tcs_identifier.errors import TcsError

__all__ = [
    'PAPER_EXAMPLE1_G', 'PAPER_EXAMPLE1_G1', 'PAPER_EXAMPLE2_G', 'Signal', 'SignalSpecError',
    'describe', 'make_signal',
]


class SignalSpecError(TcsError, ValueError):
    """An invalid signal spec; the one-line message names the offending field."""


class Signal:
    """
    Base class of all excitation signals.

    Subclasses implement ``_value`` and ``_derivative`` on float arrays; ``value`` and
    ``derivative`` accept floats or arrays. ``spec`` is the normalised spec (all defaults
    filled in) that rebuilds the same signal with ``make_signal`` (None for signals defined
    in code by subclassing).
    """

    spec = None  # subclasses built by make_signal set the normalised spec

    def value(self, t):
        """Return g(t); float in, float out; array in, array of the same shape out."""
        return _call(self._value, t)

    def derivative(self, t):
        """
        Return the exact derivative g'(t).

        Piecewise-constant signals (square, PRBS) return 0: their derivative is 0 almost
        everywhere, and the impulses at the jumps are not represented.
        """
        return _call(self._derivative, t)

    def describe(self):
        """Return a short human-readable description."""
        if self.spec is None:
            return type(self).__name__
        return describe(self.spec)

    def __repr__(self):
        return 'Signal(%s)' % self.describe()

    def _value(self, t):
        raise NotImplementedError

    def _derivative(self, t):
        raise NotImplementedError


def _call(fn, t):
    arr = np.asarray(t, dtype=float)
    out = fn(arr)
    if arr.ndim == 0:
        return float(out)
    return np.broadcast_to(out, arr.shape).astype(float, copy=False)


class _Constant(Signal):

    def __init__(self, spec):
        self.spec = spec
        self._c = spec['value'] + spec['offset']

    def _value(self, t):
        return np.full(t.shape, self._c)

    def _derivative(self, t):
        return np.zeros(t.shape)


class _Multisine(Signal):
    """Sum of A_i sin(omega_i t + phi_i) plus an offset (a sine is one component)."""

    def __init__(self, spec, components):
        self.spec = spec
        self._comps = [(c['amplitude'], c['omega'], c['phase']) for c in components]
        self._offset = spec['offset']

    def _value(self, t):
        out = np.full(t.shape, self._offset)
        for a, w, p in self._comps:
            out = out + a * np.sin(w * t + p)
        return out

    def _derivative(self, t):
        out = np.zeros(t.shape)
        for a, w, p in self._comps:
            out = out + a * w * np.cos(w * t + p)
        return out


class _Square(Signal):
    """
    Square wave amplitude * sign(sin(omega t + phase)) + offset, never 0.

    The value is +amplitude on [0, pi) of the phase (mod 2 pi) and -amplitude on [pi, 2 pi):
    right-continuous at the jumps.
    """

    def __init__(self, spec):
        self.spec = spec

    def _value(self, t):
        s = self.spec
        theta = np.mod(s['omega'] * t + s['phase'], 2.0 * math.pi)
        return np.where(theta < math.pi, s['amplitude'], -s['amplitude']) + s['offset']

    def _derivative(self, t):
        return np.zeros(t.shape)


class _Chirp(Signal):
    """
    Swept sine amplitude * sin(theta(t) + phase) + offset with theta' = omega(t).

    omega(t) sweeps from omega0 at t = 0 to omega1 at t = duration (linearly, or geometrically
    for ``method: logarithmic``) and then holds omega1; for t < 0 it holds omega0. theta is
    continuous, so the signal and its derivative are continuous.
    """

    def __init__(self, spec):
        self.spec = spec
        w0, w1, dur = spec['omega0'], spec['omega1'], spec['duration']
        self._log = spec['method'] == 'logarithmic' and w0 != w1
        self._rate = math.log(w1 / w0) / dur if self._log else (w1 - w0) / dur
        self._theta_end = float(self._theta(np.asarray(dur)))

    def _theta(self, tc):
        w0 = self.spec['omega0']
        if self._log:
            return w0 * np.expm1(self._rate * tc) / self._rate
        return w0 * tc + 0.5 * self._rate * tc * tc

    def _phase_and_omega(self, t):
        s = self.spec
        dur = s['duration']
        tc = np.clip(t, 0.0, dur)
        if self._log:
            omega = s['omega0'] * np.exp(self._rate * tc)
        else:
            omega = s['omega0'] + self._rate * tc
        theta = np.where(t < 0.0, s['omega0'] * t, self._theta(tc))
        theta = np.where(t > dur, self._theta_end + s['omega1'] * (t - dur), theta)
        omega = np.where(t < 0.0, s['omega0'], omega)
        return theta + s['phase'], omega

    def _value(self, t):
        theta, _ = self._phase_and_omega(t)
        return self.spec['amplitude'] * np.sin(theta) + self.spec['offset']

    def _derivative(self, t):
        theta, omega = self._phase_and_omega(t)
        return self.spec['amplitude'] * omega * np.cos(theta)


# Fibonacci LFSR feedback taps (1-based stage numbers) of primitive polynomials: the sequence
# has the maximal period 2**order - 1 (checked by test_signals.py for every order).
_LFSR_TAPS = {
    2: (2, 1), 3: (3, 2), 4: (4, 3), 5: (5, 3), 6: (6, 5), 7: (7, 6), 8: (8, 6, 5, 4),
    9: (9, 5), 10: (10, 7), 11: (11, 9), 12: (12, 6, 4, 1), 13: (13, 4, 3, 1),
    14: (14, 5, 3, 1), 15: (15, 14), 16: (16, 15, 13, 4), 17: (17, 14), 18: (18, 11),
    19: (19, 6, 2, 1), 20: (20, 17), 21: (21, 19), 22: (22, 21), 23: (23, 18),
    24: (24, 23, 22, 17),
}
_RANDOM_BLOCK = 4096


@numba.njit(cache=True)
def _lfsr_period(order, tap_mask, state):
    """Return one full period of the LFSR output bits, starting from the nonzero state."""
    n = (1 << order) - 1
    out = np.empty(n, dtype=np.int8)
    for i in range(n):
        out[i] = state & 1
        fb = 0
        taps = state & tap_mask
        while taps:
            fb ^= taps & 1
            taps >>= 1
        state = (state >> 1) | (fb << (order - 1))
    return out


class _Prbs(Signal):
    """
    Pseudo-random binary sequence: +-amplitude (+ offset), one bit per ``bit_period``.

    Bit n holds on [n bit_period, (n + 1) bit_period). With ``order`` the bits are a
    maximum-length LFSR sequence (period 2**order - 1 bits) whose starting register is set by
    ``seed``; without it, independent fair random bits drawn from numpy's generator seeded by
    (seed, block), so any bit can be evaluated without generating the ones before it.
    """

    def __init__(self, spec):
        self.spec = spec
        self._period_bits = None
        order = spec['order']
        if order is not None:
            mask = 0
            for tap in _LFSR_TAPS[order]:
                mask |= 1 << (order - tap)
            start = spec['seed'] % ((1 << order) - 1) + 1
            self._period_bits = _lfsr_period(order, mask, start)

    def bits(self, n):
        """Look up the bit values, 0 or 1 as int8, at the integer indices ``n``."""
        n = np.asarray(n, dtype=np.int64)
        if self._period_bits is not None:
            return self._period_bits[np.mod(n, self._period_bits.size)]
        blocks, inverse = np.unique(n // _RANDOM_BLOCK, return_inverse=True)
        out = np.empty(n.shape, dtype=np.int8)
        flat = out.reshape(-1)
        inv = inverse.reshape(-1)
        pos = np.mod(n, _RANDOM_BLOCK).reshape(-1)
        for j, b in enumerate(blocks):
            key = [self.spec['seed'], 0 if b >= 0 else 1, abs(int(b))]
            block = np.random.default_rng(key).integers(0, 2, _RANDOM_BLOCK, dtype=np.int8)
            sel = inv == j
            flat[sel] = block[pos[sel]]
        return out

    def _value(self, t):
        s = self.spec
        n = np.floor(t / s['bit_period']).astype(np.int64)
        return np.where(self.bits(n) == 1, s['amplitude'], -s['amplitude']) + s['offset']

    def _derivative(self, t):
        return np.zeros(t.shape)


class _Sum(Signal):

    def __init__(self, spec, terms):
        self.spec = spec
        self._terms = terms

    def _value(self, t):
        out = np.full(t.shape, self.spec['offset'])
        for term in self._terms:
            out = out + term._value(t)
        return out

    def _derivative(self, t):
        out = np.zeros(t.shape)
        for term in self._terms:
            out = out + term._derivative(t)
        return out


# ---------------------------------------------------------------------------------------------
# Spec parsing and validation.

_FIELDS = {
    'constant': {'value': 0.0, 'offset': 0.0},
    'sine': {'amplitude': 1.0, 'omega': None, 'phase': 0.0, 'offset': 0.0},
    'square': {'amplitude': 1.0, 'omega': None, 'phase': 0.0, 'offset': 0.0},
    'multisine': {'components': None, 'offset': 0.0},
    'chirp': {'amplitude': 1.0, 'omega0': None, 'omega1': None, 'duration': None,
              'method': 'linear', 'phase': 0.0, 'offset': 0.0},
    'prbs': {'amplitude': 1.0, 'bit_period': None, 'seed': 0, 'order': None, 'offset': 0.0},
    'sum': {'terms': None, 'offset': 0.0},
}
_COMPONENT_FIELDS = {'amplitude': 1.0, 'omega': None, 'phase': 0.0}
_POSITIVE = {'omega', 'omega1', 'duration', 'bit_period'}


def _is_number(x):
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def _fields(spec, allowed, where):
    """Check keys against ``allowed`` (name -> default, None = required); fill defaults."""
    unknown = [k for k in spec if k not in allowed and k != 'type']
    if unknown:
        raise SignalSpecError('%sunknown field %r (allowed: %s)'
                              % (where, unknown[0], ', '.join(sorted(allowed))))
    out = {}
    for key, default in allowed.items():
        if key not in spec or spec[key] is None:
            if default is None and key != 'order':
                raise SignalSpecError('%smissing required field %r' % (where, key))
            out[key] = default
        else:
            out[key] = spec[key]
    return out


def _number(fields, key, where, positive=False, nonnegative=False):
    x = fields[key]
    if not _is_number(x) or not math.isfinite(x):
        kind = 'a positive number' if positive else 'a finite number'
        raise SignalSpecError('%s%r must be %s, got %r' % (where, key, kind, x))
    if positive and not x > 0:
        raise SignalSpecError('%s%r must be a positive number, got %r' % (where, key, x))
    if nonnegative and x < 0:
        raise SignalSpecError('%s%r must be a non-negative number, got %r' % (where, key, x))
    fields[key] = float(x)


def _check_numbers(fields, where, skip=()):
    for key in fields:
        if key not in skip:
            _number(fields, key, where, positive=key in _POSITIVE)


def _build(spec, where):
    if isinstance(spec, Signal):
        return spec
    if _is_number(spec):
        spec = {'type': 'constant', 'value': spec}
    if not isinstance(spec, Mapping):
        raise SignalSpecError("%sa signal spec must be a number or a mapping with a 'type', "
                              'got %r' % (where, spec))
    kind = spec.get('type')
    if kind not in _FIELDS:
        if kind is None:
            raise SignalSpecError("%smissing required field 'type' (one of: %s)"
                                  % (where, ', '.join(sorted(_FIELDS))))
        raise SignalSpecError('%sunknown signal type %r (one of: %s)'
                              % (where, kind, ', '.join(sorted(_FIELDS))))
    fields = _fields(spec, _FIELDS[kind], where)
    return _BUILDERS[kind](fields, where)


def _build_constant(f, where):
    _check_numbers(f, where)
    return _Constant(dict(type='constant', **f))


def _build_sine(f, where):
    _check_numbers(f, where)
    comp = {k: f[k] for k in _COMPONENT_FIELDS}
    return _Multisine(dict(type='sine', **f), [comp])


def _build_square(f, where):
    _check_numbers(f, where)
    return _Square(dict(type='square', **f))


def _items(f, key, what, where):
    """Return ``f[key]`` as a non-empty list, else raise naming the field (``what``: items)."""
    items = f[key]
    if not isinstance(items, (list, tuple)) or not items:
        raise SignalSpecError("%s'%s' must be a non-empty list%s, got %r"
                              % (where, key, what, items))
    return list(items)


def _build_multisine(f, where):
    _number(f, 'offset', where)
    comps = _items(f, 'components', '', where)
    normal = []
    for i, comp in enumerate(comps, start=1):
        cwhere = '%smultisine component %d: ' % (where, i)
        if not isinstance(comp, Mapping):
            raise SignalSpecError('%smust be a mapping with amplitude, omega, phase, got %r'
                                  % (cwhere, comp))
        if 'type' in comp:
            raise SignalSpecError("%sunknown field 'type' (allowed: amplitude, omega, phase)"
                                  % cwhere)
        cf = _fields(comp, _COMPONENT_FIELDS, cwhere)
        _check_numbers(cf, cwhere)
        normal.append(cf)
    return _Multisine({'type': 'multisine', 'components': normal, 'offset': f['offset']},
                      normal)


def _build_chirp(f, where):
    _check_numbers(f, where, skip=('method',))
    _number(f, 'omega0', where, nonnegative=True)
    if f['method'] not in ('linear', 'logarithmic'):
        raise SignalSpecError("%s'method' must be 'linear' or 'logarithmic', got %r"
                              % (where, f['method']))
    if f['method'] == 'logarithmic' and not f['omega0'] > 0:
        raise SignalSpecError("%s'omega0' must be a positive number for a logarithmic "
                              'chirp, got %r' % (where, f['omega0']))
    return _Chirp(dict(type='chirp', **f))


def _build_prbs(f, where):
    _check_numbers(f, where, skip=('seed', 'order'))
    seed = f['seed']
    if not isinstance(seed, numbers.Integral) or isinstance(seed, bool) or seed < 0:
        raise SignalSpecError("%s'seed' must be a non-negative integer, got %r"
                              % (where, seed))
    order = f['order']
    if order is not None and (isinstance(order, bool) or order not in _LFSR_TAPS):
        raise SignalSpecError("%s'order' must be an integer from %d to %d (or omitted for "
                              'random bits), got %r'
                              % (where, min(_LFSR_TAPS), max(_LFSR_TAPS), order))
    f['seed'] = int(seed)
    f['order'] = None if order is None else int(order)
    return _Prbs(dict(type='prbs', **f))


def _build_sum(f, where):
    _number(f, 'offset', where)
    terms = _items(f, 'terms', ' of signal specs', where)
    built = [_build(term, '%ssum term %d: ' % (where, i))
             for i, term in enumerate(terms, start=1)]
    spec = {'type': 'sum', 'terms': [b.spec for b in built], 'offset': f['offset']}
    return _Sum(spec, built)


_BUILDERS = {
    'constant': _build_constant, 'sine': _build_sine, 'square': _build_square,
    'multisine': _build_multisine, 'chirp': _build_chirp, 'prbs': _build_prbs,
    'sum': _build_sum,
}


def make_signal(spec, name=None):
    """
    Build a Signal from a spec: a number (constant), a mapping, or a Signal (returned as is).

    ``name`` (e.g. ``'g'``) prefixes error messages: ``signal 'g': ...``. Raises
    SignalSpecError with a one-line message naming the offending field.
    """
    where = '' if name is None else 'signal %r: ' % (name,)
    return _build(spec, where)


# ---------------------------------------------------------------------------------------------
# Descriptions.

def _g(x):
    return '%.6g' % x


def _phase_text(p):
    return '' if p == 0 else ' %s %s' % ('+' if p > 0 else '-', _g(abs(p)))


def _sin_text(a, w, p):
    return '%s sin(%s t%s)' % (_g(a), _g(w), _phase_text(p))


def _offset_text(s):
    off = s.get('offset', 0.0)
    return '' if off == 0 else ' %s %s' % ('+' if off > 0 else '-', _g(abs(off)))


def _describe_normal(s):
    kind = s['type']
    if kind == 'constant':
        return _g(s['value'] + s['offset'])
    if kind == 'sine':
        text = _sin_text(s['amplitude'], s['omega'], s['phase'])
    elif kind == 'multisine':
        text = ' + '.join(_sin_text(c['amplitude'], c['omega'], c['phase'])
                          for c in s['components'])
    elif kind == 'square':
        text = '%s sign(sin(%s t%s))' % (_g(s['amplitude']), _g(s['omega']),
                                         _phase_text(s['phase']))
    elif kind == 'chirp':
        text = '%s chirp %s %s->%s rad/s over %s s' % (
            _g(s['amplitude']), s['method'], _g(s['omega0']), _g(s['omega1']),
            _g(s['duration']))
    elif kind == 'prbs':
        gen = ('random bits' if s['order'] is None else 'LFSR order %d' % s['order'])
        text = 'PRBS +-%s, bit %s s, %s, seed %d' % (
            _g(s['amplitude']), _g(s['bit_period']), gen, s['seed'])
    else:
        text = ' + '.join('(%s)' % _describe_normal(term) for term in s['terms'])
    return text + _offset_text(s)


def describe(spec):
    """Return a short human-readable description of a signal spec or Signal."""
    return _describe_normal(make_signal(spec).spec)


# ---------------------------------------------------------------------------------------------
# The paper's inputs (section 3).

#: Example 1 (eqs 31-34): g(t) = 1.5 sin(0.1 pi t).
PAPER_EXAMPLE1_G = {'type': 'sine', 'amplitude': 1.5, 'omega': 0.1 * math.pi}
#: Example 1 (eqs 31-34): g1(t) = 1.5 sin(0.1 pi t).
PAPER_EXAMPLE1_G1 = {'type': 'sine', 'amplitude': 1.5, 'omega': 0.1 * math.pi}
#: Example 2 (eq 38): g(t) = sin(0.05 pi t).
PAPER_EXAMPLE2_G = {'type': 'sine', 'amplitude': 1.0, 'omega': 0.05 * math.pi}
