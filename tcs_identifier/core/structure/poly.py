# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Multivariate polynomials with float coefficients, for the structure-to-model generator.

The generator keeps every quantity of a declared system (matrix entries, transfer-function
coefficients, the model parameters theta of the noncanonical representations (13), (17))
as an exact polynomial in the physical parameters and the filter pole mu of (35), so it
can say which physical parameter a model parameter determines and write the inverse map
as an ordinary expression of the model file grammar.
"""

from typing import Dict, Iterable, Mapping, Optional, Tuple

from .. import expressions as ex
from ...errors import TcsError

Monomial = Tuple[Tuple[str, int], ...]


class PolyError(TcsError, ValueError):
    """An expression is not a polynomial (division by a parameter, a function)."""


def _mono_mul(a: Monomial, b: Monomial) -> Monomial:
    out: Dict[str, int] = dict(a)
    for v, k in b:
        out[v] = out.get(v, 0) + k
    return tuple(sorted(out.items()))


class Poly:
    """A polynomial: monomial (sorted (variable, power) pairs) -> coefficient."""

    __slots__ = ('terms',)

    def __init__(self, terms: Optional[Mapping[Monomial, float]] = None):
        self.terms = {m: float(c) for m, c in (terms or {}).items() if c != 0.0}

    @staticmethod
    def const(c: float) -> 'Poly':
        """Return the constant polynomial c."""
        return Poly({(): c})

    @staticmethod
    def var(name: str) -> 'Poly':
        """Return the polynomial of one variable."""
        return Poly({((name, 1),): 1.0})

    def __add__(self, other: 'Poly') -> 'Poly':
        out = dict(self.terms)
        for m, c in _as_poly(other).terms.items():
            out[m] = out.get(m, 0.0) + c
        return Poly(out)

    __radd__ = __add__

    def __neg__(self) -> 'Poly':
        return Poly({m: -c for m, c in self.terms.items()})

    def __sub__(self, other: 'Poly') -> 'Poly':
        return self + (-_as_poly(other))

    def __rsub__(self, other) -> 'Poly':
        return _as_poly(other) - self

    def __mul__(self, other: 'Poly') -> 'Poly':
        other = _as_poly(other)
        out: Dict[Monomial, float] = {}
        for ma, ca in self.terms.items():
            for mb, cb in other.terms.items():
                m = _mono_mul(ma, mb)
                out[m] = out.get(m, 0.0) + ca * cb
        return Poly(out)

    __rmul__ = __mul__

    def is_zero(self, tol: float = 0.0) -> bool:
        """Return True when every coefficient is at most tol in magnitude."""
        return all(abs(c) <= tol for c in self.terms.values())

    def variables(self) -> set:
        """Return the variables that occur."""
        return {v for m in self.terms for v, _ in m}

    def degree(self, name: str) -> int:
        """Return the largest power of one variable."""
        return max((dict(m).get(name, 0) for m in self.terms), default=0)

    def split(self, name: str) -> Tuple['Poly', 'Poly']:
        """Write a polynomial of degree <= 1 in ``name`` as alpha * name + beta."""
        alpha: Dict[Monomial, float] = {}
        beta: Dict[Monomial, float] = {}
        for m, c in self.terms.items():
            d = dict(m)
            k = d.pop(name, 0)
            if k > 1:
                raise PolyError('degree %d in %s' % (k, name))
            (alpha if k == 1 else beta)[tuple(sorted(d.items()))] = c
        return Poly(alpha), Poly(beta)

    def evaluate(self, values: Mapping[str, float]) -> float:
        """Return the value for numeric variables."""
        total = 0.0
        for m, c in self.terms.items():
            term = c
            for v, k in m:
                term *= float(values[v]) ** k
            total += term
        return total

    def normalised(self) -> Tuple[str, float]:
        """Return (canonical key of self / lead, lead): equal keys mean proportional polys."""
        if not self.terms:
            return '0', 0.0
        lead_mono = max(self.terms, key=lambda m: (len(m), m))
        lead = self.terms[lead_mono]
        scaled = sorted((m, round(c / lead, 12)) for m, c in self.terms.items())
        return repr(scaled), lead

    def text(self, names: Optional[Mapping[str, str]] = None) -> str:
        """Return the polynomial in the model grammar, variables renamed by ``names``."""
        names = names or {}
        if not self.terms:
            return '0'
        parts = []
        for m in sorted(self.terms, key=lambda m: (-sum(k for _, k in m), m)):
            c = self.terms[m]
            factors = []
            for v, k in m:
                factors.extend([_wrap(names.get(v, v))] * k)
            mag = abs(c)
            if factors and mag == 1.0:
                body = ' * '.join(factors)
            else:
                body = ' * '.join([_number(mag)] + factors)
            parts.append(('-' if c < 0 else '+', body))
        sign, body = parts[0]
        out = ('-' if sign == '-' else '') + body
        for sign, body in parts[1:]:
            out += ' %s %s' % (sign, body)
        return out

    def __repr__(self) -> str:
        return 'Poly(%s)' % self.text()


def _number(x: float) -> str:
    if x == int(x) and abs(x) < 1e15:
        return '%d' % int(x)
    return repr(float(x))


def _wrap(text: str) -> str:
    return text if text.isidentifier() else '(%s)' % text


def _as_poly(x) -> Poly:
    if isinstance(x, Poly):
        return x
    return Poly.const(float(x))


def from_node(node: ex.Node, where: str) -> Poly:
    """Convert a parsed expression (numbers, parameters, + - * and numeric division)."""
    if isinstance(node, ex.Const):
        return Poly.const(node.value)
    if isinstance(node, ex.Var):
        return Poly.var(node.name)
    if isinstance(node, ex.Unary) and node.op == 'neg':
        return -from_node(node.arg, where)
    if isinstance(node, ex.Binary):
        a = from_node(node.left, where)
        b = from_node(node.right, where)
        if node.op == '+':
            return a + b
        if node.op == '-':
            return a - b
        if node.op == '*':
            return a * b
        if b.variables() or b.is_zero():
            raise PolyError('%s: must be a polynomial in the parameters (division only by a '
                            'nonzero number), got %s' % (where, node.key))
        return a * (1.0 / b.evaluate({}))
    raise PolyError('%s: must be a polynomial in the parameters (numbers, parameter names, '
                    '+ - *), got %s' % (where, node.key))


def parse_poly(text, where: str, params: Iterable[str],
               constants: Optional[Mapping[str, float]] = None) -> Poly:
    """Parse an expression of parameters into a polynomial; errors name ``where``."""
    try:
        node = ex.parse(text, where, (), constants or {}, tuple(params), allow_filters=False)
    except ex.ExpressionError as exc:
        raise PolyError(str(exc)) from None
    return from_node(node, where)
