# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Declarative description of a layered multi-channel system (docs/systems.md).

The paper's n-layer two-channel system (1)-(2), generalised to m channels (the
interconnected system (28) with m subsystems of n layers each): per channel i and layer
k one SISO element y_ik = W_ik(s) u_ik given by its state matrices (A, B, C) or its
transfer function, with

    u_i1 = g_i - y_in + (links into y_i1)                      (1)
    u_ik = y_i,k-1 + (links into y_ik),   k >= 2                 (2)

and cross-links d between channels: a link adds ``gain * s``, ``gain * s + kd * s'`` or
``gain * h(...)`` (h a function in the expression grammar) of a source signal s to the
input of one element.  Entries, coefficients and gains are polynomials in named physical
parameters (their values are the true ones the simulation uses).  The nested term
d_k-2 v_j,k-1 of (2) is not part of this format (write a link from the signal instead).
"""

from collections.abc import Mapping
from dataclasses import dataclass, field
import math
from pathlib import Path
import re
from typing import Dict, List, Optional, Tuple


from .poly import parse_poly, Poly, PolyError
from .. import expressions as ex
from ..lookup import find_named, read_yaml
from ...errors import TcsError

SYSTEM_KEYS = ('name', 'description', 'channels', 'layers', 'links', 'parameters',
               'constants', 'inputs', 'measured', 'identification', 'simulation')
ELEMENT_KEYS = ('A', 'B', 'C', 'tf', 'input')
LINK_KEYS = ('to', 'from', 'type', 'gain', 'kd', 'function')
LINK_TYPES = ('constant', 'derivative', 'function')
IDENT_KEYS = ('mu', 'chi', 'law', 'excitation', 'elements', 'model', 'initial')
SIM_KEYS = ('duration', 'rate', 'max_step')
MODEL_FORMS = ('series-parallel', 'parallel')
RESERVED = ('mu',)            # the filter pole of the generated model (35)


class DescriptionError(TcsError, ValueError):
    """A malformed system description; the one-line message names the file and field."""


@dataclass
class Element:
    """One SISO element y = C^T X, X' = A X + B u of channel ``channel``, layer ``layer``."""

    name: str
    channel: int
    layer: int
    den: List[Poly]            # monic: s^q + den[1] s^(q-1) + ... + den[q]
    num: List[Poly]            # num[0] s^(q-1) + ... + num[q-1]
    matrices: Optional[Tuple[list, list, list]]   # (A, B, C) as polynomials, if given
    base: Dict[str, float]     # default input (1)-(2): signal -> coefficient
    where: str

    @property
    def order(self) -> int:
        """Return q, the number of states."""
        return len(self.den) - 1


@dataclass
class Link:
    """A cross-link d into the input of element ``to`` (number ``index`` from 1)."""

    index: int
    to: str
    kind: str
    source: Dict[str, float]   # constant / derivative: linear combination of signals
    gain: Poly
    kd: Poly
    function: Optional[ex.Node]
    function_text: str
    where: str


@dataclass
class System:
    """A parsed system description (see module docstring)."""

    name: str
    source: str
    description: str
    channels: int
    layers: int
    parameters: Dict[str, float]
    constants: Dict[str, float]
    elements: List[Element]
    links: List[Link]
    inputs: Dict[str, object]
    measured: Tuple[str, ...]
    identification: Dict[str, object] = field(default_factory=dict)
    simulation: Dict[str, float] = field(default_factory=dict)
    raw: Dict[str, object] = field(default_factory=dict)

    @property
    def input_names(self) -> Tuple[str, ...]:
        """Return the external inputs g_1 .. g_m."""
        return tuple('g%d' % i for i in range(1, self.channels + 1))

    @property
    def signal_names(self) -> Tuple[str, ...]:
        """Return every signal: inputs, then element outputs layer by layer."""
        return self.input_names + tuple(e.name for e in self.elements)

    def element(self, name: str) -> Element:
        """Return the element whose output is ``name``."""
        for e in self.elements:
            if e.name == name:
                return e
        raise KeyError(name)

    def links_into(self, name: str) -> List[Link]:
        """Return the links that enter element ``name``."""
        return [lk for lk in self.links if lk.to == name]


def load_system(name_or_path) -> System:
    """Read and validate a system description (a shipped name or a file path)."""
    path = find_system(str(name_or_path))
    shipped = path.name != str(name_or_path) and str(path) != str(name_or_path)
    source = 'config/systems/%s' % path.name if shipped else str(name_or_path)
    return parse_system(read_yaml(path, source, DescriptionError), source)


def _fail(where, message):
    raise DescriptionError('%s: %s' % (where, message))


def _keys(d, allowed, where):
    if not isinstance(d, Mapping):
        _fail(where, 'must be a mapping, got %r' % (d,))
    for k in d:
        if k not in allowed:
            _fail(where, "unknown key '%s' (allowed: %s)" % (k, ', '.join(allowed)))


def _number(x, where) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        _fail(where, 'must be a finite number, got %r' % (x,))
    return float(x)


def _positive_int(x, where) -> int:
    if isinstance(x, bool) or not isinstance(x, int) or x < 1:
        _fail(where, 'must be a positive integer, got %r' % (x,))
    return x


class _Ctx:
    """Names and helpers shared while parsing one description."""

    def __init__(self, source, params, constants, signals):
        self.source = source
        self.params = params
        self.constants = constants
        self.signals = signals

    def poly(self, value, where) -> Poly:
        if isinstance(value, bool) or not isinstance(value, (str, int, float)):
            _fail(where, 'must be a number or an expression of the parameters, got %r'
                  % (value,))
        try:
            return parse_poly(value, where, self.params, self.constants)
        except PolyError as exc:
            raise DescriptionError(str(exc)) from None

    def linear(self, value, where) -> Dict[str, float]:
        """Parse a linear combination of signals with numeric coefficients."""
        if not isinstance(value, str):
            _fail(where, 'must name a signal or a linear combination of signals, got %r'
                  % (value,))
        try:
            p = parse_poly(value, where, self.signals, self.constants)
        except PolyError as exc:
            raise DescriptionError(str(exc)) from None
        out: Dict[str, float] = {}
        for mono, c in p.terms.items():
            if len(mono) != 1 or mono[0][1] != 1:
                _fail(where, 'must be a linear combination of signals (known: %s), got %r'
                      % (', '.join(self.signals), value))
            out[mono[0][0]] = c
        return out


def _vector(ctx, value, where, n=None) -> List[Poly]:
    if not isinstance(value, (list, tuple)):
        value = [value]
    if n is not None and len(value) != n:
        _fail(where, 'must have %d entries to match A, got %d' % (n, len(value)))
    if not value:
        _fail(where, 'must not be empty')
    return [ctx.poly(v, '%s[%d]' % (where, j)) for j, v in enumerate(value)]


def _square(ctx, value, where) -> List[List[Poly]]:
    if not isinstance(value, (list, tuple)):
        value = [[value]]
    rows = [r if isinstance(r, (list, tuple)) else [r] for r in value]
    n = len(rows)
    if n == 0 or any(len(r) != n for r in rows):
        _fail(where, 'must be a square matrix (a list of %d rows of %d entries)' % (n, n))
    return [[ctx.poly(v, '%s[%d][%d]' % (where, r, c)) for c, v in enumerate(row)]
            for r, row in enumerate(rows)]


def transfer_function(a, b, c) -> Tuple[List[Poly], List[Poly]]:
    """
    Return (den, num) of C^T (sI - A)^-1 B by the Faddeev-LeVerrier recursion.

    den is monic of degree q; num has q coefficients (s^(q-1) .. s^0).  Exact in the
    polynomial entries: only divisions by the integers k occur.
    """
    q = len(a)
    ident = [[Poly.const(1.0 if r == col else 0.0) for col in range(q)] for r in range(q)]
    m = ident
    den = [Poly.const(1.0)]
    num = []
    for k in range(1, q + 1):
        if k > 1:
            am = _matmul(a, m)
            m = [[am[r][col] + (den[-1] if r == col else Poly()) for col in range(q)]
                 for r in range(q)]
        num.append(sum((c[r] * sum((m[r][col] * b[col] for col in range(q)), Poly())
                        for r in range(q)), Poly()))
        am = _matmul(a, m)
        trace = sum((am[r][r] for r in range(q)), Poly())
        den.append(trace * (-1.0 / k))
    return den, num


def _matmul(x, y):
    n = len(x)
    return [[sum((x[r][j] * y[j][col] for j in range(n)), Poly()) for col in range(n)]
            for r in range(n)]


def _element(ctx, spec, name, channel, layer, n_layers, where) -> Element:
    _keys(spec, ELEMENT_KEYS, where)
    if 'tf' in spec:
        if any(k in spec for k in ('A', 'B', 'C')):
            _fail(where, "give either 'tf' or 'A', 'B', 'C', not both")
        tf = spec['tf']
        _keys(tf, ('num', 'den'), where + '.tf')
        for key in ('num', 'den'):
            if key not in tf:
                _fail(where + '.tf.' + key, 'missing')
        den = _vector(ctx, tf['den'], where + '.tf.den')
        num = _vector(ctx, tf['num'], where + '.tf.num')
        lead = den[0]
        if lead.variables() or lead.is_zero():
            _fail(where + '.tf.den[0]', 'the leading coefficient must be a nonzero number '
                  '(write K/(T s + 1) as b/(s + a) with parameters a = 1/T, b = K/T)')
        scale = 1.0 / lead.evaluate({})
        den = [d * scale for d in den]
        num = [n * scale for n in num]
        q = len(den) - 1
        if q < 1:
            _fail(where + '.tf.den', 'must have degree >= 1')
        if len(num) > q:
            _fail(where + '.tf.num', 'the element must be strictly proper (degree of num < '
                  'degree of den = %d): direct feedthrough is not supported' % q)
        num = [Poly()] * (q - len(num)) + num
        matrices = None
    else:
        for key in ('A', 'B', 'C'):
            if key not in spec:
                _fail(where + '.' + key, "missing (give 'A', 'B', 'C' or 'tf')")
        a = _square(ctx, spec['A'], where + '.A')
        b = _vector(ctx, spec['B'], where + '.B', len(a))
        c = _vector(ctx, spec['C'], where + '.C', len(a))
        den, num = transfer_function(a, b, c)
        matrices = (a, b, c)
    if all(n.is_zero() for n in num):
        _fail(where, 'the transfer function is zero (C^T adj(sI - A) B = 0)')
    if 'input' in spec:
        base = ctx.linear(spec['input'], where + '.input')
    elif layer == 1:
        base = {'g%d' % channel: 1.0}
        last = 'y%d_%d' % (channel, n_layers)
        base[last] = base.get(last, 0.0) - 1.0
    else:
        base = {'y%d_%d' % (channel, layer - 1): 1.0}
    return Element(name, channel, layer, den, num, matrices, base, where)


def _link(ctx, spec, index, elements, where) -> Link:
    _keys(spec, LINK_KEYS, where)
    for key in ('to', 'type'):
        if key not in spec:
            _fail(where + '.' + key, 'missing')
    to = spec['to']
    if to not in elements:
        _fail(where + '.to', 'must name an element output (one of: %s), got %r'
              % (', '.join(elements), to))
    kind = spec['type']
    if kind not in LINK_TYPES:
        _fail(where + '.type', 'must be one of %s, got %r' % (', '.join(LINK_TYPES), kind))
    gain = ctx.poly(spec.get('gain', 1.0), where + '.gain')
    kd = Poly()
    source: Dict[str, float] = {}
    node = None
    text = ''
    if kind == 'function':
        for key in ('from', 'kd'):
            if key in spec:
                _fail(where + '.' + key, 'not used by a function link (its function names '
                      'its signals)')
        if 'function' not in spec:
            _fail(where + '.function', 'missing (an expression of signals, e.g. tanh(y2_1))')
        text = str(spec['function'])
        try:
            node = ex.parse(spec['function'], where + '.function', ctx.signals,
                            ctx.constants, allow_filters=False)
        except ex.ExpressionError as exc:
            if set(ctx.params) & set(re.findall(r'[A-Za-z_]\w*', text)):
                raise DescriptionError(
                    "%s.function: unknown parameters must enter as the link's gain (linear in "
                    'parameters), not inside the function (in %r)' % (where, text)) from None
            raise DescriptionError(str(exc)) from None
        if not node.names():
            _fail(where + '.function', 'must depend on a signal, got %r' % text)
    else:
        if 'function' in spec:
            _fail(where + '.function', 'only allowed with type function')
        if 'from' not in spec:
            _fail(where + '.from', 'missing (the source signal)')
        source = ctx.linear(spec['from'], where + '.from')
        if kind == 'derivative':
            if 'kd' not in spec:
                _fail(where + '.kd', 'missing (type derivative: gain * s + kd * ds/dt)')
            kd = ctx.poly(spec['kd'], where + '.kd')
            if 'gain' not in spec:
                gain = Poly()
        elif 'kd' in spec:
            _fail(where + '.kd', 'only allowed with type derivative')
    return Link(index, to, kind, source, gain, kd, node, text, where)


def parse_system(data, source: str) -> System:
    """Validate a parsed description (see :func:`load_system`)."""
    where0 = source
    _keys(data, SYSTEM_KEYS, where0)
    name = str(data.get('name') or Path(source).stem)
    where0 = '%s: system %r' % (source, name)
    m = _positive_int(data.get('channels', 2), where0 + ': channels')
    params: Dict[str, float] = {}
    raw_params = data.get('parameters') or {}
    _keys(raw_params, tuple(raw_params), where0 + ': parameters')
    for k, v in raw_params.items():
        if not str(k).isidentifier() or k in ex.FUNCTIONS or k in RESERVED:
            _fail(where0 + ': parameters', "'%s' is not a valid name (reserved: %s and the "
                  'functions)' % (k, ', '.join(RESERVED)))
        params[str(k)] = _number(v, '%s: parameters.%s' % (where0, k))
    constants: Dict[str, float] = {}
    raw_consts = data.get('constants') or {}
    _keys(raw_consts, tuple(raw_consts), where0 + ': constants')
    for k, v in raw_consts.items():
        if k in params or not str(k).isidentifier() or k in RESERVED or k in ex.FUNCTIONS:
            _fail(where0 + ': constants', "'%s' is not a valid name or clashes with a "
                  'parameter' % k)
        constants[str(k)] = _number(v, '%s: constants.%s' % (where0, k))
    layers_raw = data.get('layers')
    if not isinstance(layers_raw, list) or not layers_raw:
        _fail(where0 + ': layers', 'must be a non-empty list (one entry per layer)')
    n = len(layers_raw)
    names = ['y%d_%d' % (i, k) for k in range(1, n + 1) for i in range(1, m + 1)]
    signals = tuple('g%d' % i for i in range(1, m + 1)) + tuple(names)
    clash = sorted(set(params) & set(signals))
    if clash:
        _fail(where0 + ': parameters', "'%s' clashes with a signal name" % clash[0])
    ctx = _Ctx(source, tuple(params), constants, signals)
    elements = []
    for k, entry in enumerate(layers_raw, start=1):
        where = '%s: layers[%d]' % (where0, k)
        per = entry.get('channels') if isinstance(entry, Mapping) else None
        if per is not None:
            _keys(entry, ('channels',), where)
            _keys(per, tuple(per), where + '.channels')
            keys = {str(c) for c in per}
            want = {str(i) for i in range(1, m + 1)}
            if keys != want:
                _fail(where + '.channels', 'must give every channel 1..%d, got %s'
                      % (m, ', '.join(sorted(keys))))
        for i in range(1, m + 1):
            spec = entry if per is None else (per.get(i) if i in per else per.get(str(i)))
            w = where if per is None else '%s.channels.%d' % (where, i)
            elements.append(_element(ctx, spec, 'y%d_%d' % (i, k), i, k, n, w))
    links = []
    raw_links = data.get('links') or []
    if not isinstance(raw_links, list):
        _fail(where0 + ': links', 'must be a list')
    for j, spec in enumerate(raw_links, start=1):
        links.append(_link(ctx, spec, j, names, '%s: links[%d]' % (where0, j)))
    inputs = data.get('inputs') or {}
    _keys(inputs, ctx.signals[:m], where0 + ': inputs')
    measured_raw = data.get('measured', 'all')
    if measured_raw == 'all':
        measured = signals
    else:
        if not isinstance(measured_raw, list) or not all(isinstance(s, str)
                                                         for s in measured_raw):
            _fail(where0 + ': measured', "must be 'all' or a list of signal names")
        for s in measured_raw:
            if s not in signals:
                _fail(where0 + ': measured', 'unknown signal %r (signals: %s)'
                      % (s, ', '.join(signals)))
        measured = tuple(s for s in signals if s in measured_raw)
    ident = data.get('identification') or {}
    _keys(ident, IDENT_KEYS, where0 + ': identification')
    sim = data.get('simulation') or {}
    _keys(sim, SIM_KEYS, where0 + ': simulation')
    sim = {k: _number(v, '%s: simulation.%s' % (where0, k)) for k, v in sim.items()}
    return System(name=name, source=source, description=str(data.get('description', '')),
                  channels=m, layers=n, parameters=params, constants=constants,
                  elements=elements, links=links, inputs=dict(inputs), measured=measured,
                  identification=dict(ident), simulation=sim, raw=dict(data))


def system_search_path() -> List[Path]:
    """Folders searched for a description given by name: ``config/systems`` beside models."""
    import os
    from ..models import model_search_path
    out = [Path(p) for p in os.environ.get('TCS_SYSTEM_PATH', '').split(os.pathsep) if p]
    for p in model_search_path():
        cand = p.parent / 'systems'
        if cand not in out:
            out.append(cand)
    return out


def find_system(name_or_path: str) -> Path:
    """Resolve a shipped system name (``two_layer``, ``three_channel``) or a file path."""
    return find_named(name_or_path, system_search_path(), 'system', DescriptionError)
