# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Whitelist grammar for regressor expressions in model files.

A model file (see :mod:`tcs_identifier.core.models`) writes each regressor of the
identification law zhat' = -chi e + thetahat^T phi (eqs 15, 19, 36, 39-41) as an
expression of measured signals, for example ``filt(x - g1 + y1, mu1)`` for the
filtered signal p_theta of eq (35).

The grammar is parsed with :mod:`ast` and then checked node by node against a
whitelist; nothing in a model file is ever evaluated by Python, so a config file
can never execute code.  Allowed:

* numbers, signal names, named constants (and, in a parameter map, parameter names);
* ``+ - * /`` and unary ``-`` / ``+``;
* ``abs(e)``, ``sign(e)`` (piecewise; the identifier splits its integration step
  where their argument crosses zero), ``sin cos exp tanh sqrt`` of an expression;
* ``filt(e, mu)``: the first-order filter p' = -mu p + e, p(t0) = 0 (eq 35);
* ``dfilt(e, mu)``: the filtered derivative q' = -mu q + e', q(t0) = 0, realised
  without differentiation as q = e - mu * p with p' = -mu p + e, p(t0) = e(t0)/mu.

``mu`` must be a constant expression (numbers and named constants) with mu > 0.
"""

import ast
from dataclasses import dataclass, field
import math
from typing import Callable, Iterator, List, Mapping, NoReturn, Optional, Sequence, Tuple

import numpy as np

from .limits import ExpressionLimitError, parse_expression_tree
from ..errors import TcsError


class ExpressionError(TcsError, ValueError):
    """A model expression is malformed or names something unknown."""


_SMOOTH_FUNCTIONS = {
    'sin': np.sin,
    'cos': np.cos,
    'exp': np.exp,
    'tanh': np.tanh,
    'sqrt': np.sqrt,
}
FUNCTIONS = ('abs', 'sign', 'filt', 'dfilt') + tuple(_SMOOTH_FUNCTIONS)


class Node:
    """
    Base class of the expression tree.

    ``key`` is a canonical text used to share identical sub-expressions
    (two ``filt(y, 1.5)`` in one model are one filter).
    """

    key: str = ''

    def children(self) -> Tuple['Node', ...]:
        return ()

    def uses_filters(self) -> bool:
        return any(c.uses_filters() for c in self.children())

    def names(self) -> set:
        out = set()
        for c in self.children():
            out |= c.names()
        return out


@dataclass(eq=False)
class Const(Node):
    """A number."""

    value: float

    def __post_init__(self) -> None:
        self.key = repr(float(self.value))


@dataclass(eq=False)
class Var(Node):
    """A measured signal (``kind='signal'``) or a model parameter (``kind='param'``)."""

    name: str
    kind: str

    def __post_init__(self) -> None:
        self.key = self.name

    def names(self) -> set:
        return {self.name}


@dataclass(eq=False)
class Unary(Node):
    """``-e``, ``abs(e)``, ``sign(e)`` or a smooth function of ``e``."""

    op: str
    arg: Node

    def __post_init__(self) -> None:
        self.key = '%s(%s)' % (self.op, self.arg.key)

    def children(self) -> Tuple[Node, ...]:
        return (self.arg,)


@dataclass(eq=False)
class Binary(Node):
    """``a + b``, ``a - b``, ``a * b`` or ``a / b``."""

    op: str
    left: Node
    right: Node

    def __post_init__(self) -> None:
        self.key = '(%s %s %s)' % (self.left.key, self.op, self.right.key)

    def children(self) -> Tuple[Node, ...]:
        return (self.left, self.right)


@dataclass(eq=False)
class Filter(Node):
    """
    First-order filter p' = -mu p + arg (eq 35).

    ``init_input`` selects p(t0) = arg(t0)/mu (used by ``dfilt``) instead of p(t0) = 0.
    ``index`` is the filter's slot in the identifier's filter state.
    """

    arg: Node
    mu: float
    init_input: bool = False
    index: int = field(default=-1)

    def __post_init__(self) -> None:
        self.key = 'filt%s(%s, %r)' % ('0' if self.init_input else '', self.arg.key, self.mu)

    def children(self) -> Tuple[Node, ...]:
        return (self.arg,)

    def uses_filters(self) -> bool:
        return True


# -- parsing -----------------------------------------------------------------------------------

_BINOPS = {ast.Add: '+', ast.Sub: '-', ast.Mult: '*', ast.Div: '/'}


class _Parser:
    """Turn one expression text into a checked :class:`Node` tree."""

    def __init__(self, text: object, where: str, signals: Sequence[str],
                 constants: Mapping[str, float], params: Sequence[str],
                 allow_filters: bool) -> None:
        self.text = text
        self.where = where
        self.signals = signals
        self.constants = constants
        self.params = params
        self.allow_filters = allow_filters

    def fail(self, message: str, node: Optional[ast.AST] = None,
             token: Optional[str] = None) -> NoReturn:
        if token is None and node is not None:
            token = ast.get_source_segment(self.text, node) or type(node).__name__
        tok = " at '%s'" % token if token is not None else ''
        raise ExpressionError('%s: %s%s (in %r)' % (self.where, message, tok, self.text))

    def parse(self) -> Node:
        if not isinstance(self.text, (str, int, float)) or isinstance(self.text, bool):
            raise ExpressionError('%s: expected an expression (text or number), got %r'
                                  % (self.where, self.text))
        self.text = str(self.text)
        try:
            tree = parse_expression_tree(self.text.strip())
        except ExpressionLimitError as exc:
            raise ExpressionError('%s: %s' % (self.where, exc)) from None
        except SyntaxError as exc:
            text = self.text.strip()
            off = (exc.offset or 0) - 1
            if off < 0 or off >= len(text):
                token = 'end of expression'
            else:
                token = text[off:off + 10]
            detail = '' if exc.msg == 'invalid syntax' else ' (%s)' % exc.msg
            raise ExpressionError("%s: syntax error at '%s'%s (in %r)"
                                  % (self.where, token, detail, self.text)) from None
        self.text = self.text.strip()
        return self.node(tree.body)

    def const_value(self, node: ast.AST) -> float:
        """Evaluate a constant sub-expression (numbers and named constants only)."""
        tree = self.node(node)
        if tree.names() - set(self.constants):
            self.fail('filter pole must be a constant', node)
        return evaluate_scalar(tree, self.constants)

    def node(self, n: ast.AST) -> Node:
        if isinstance(n, ast.Constant):
            if isinstance(n.value, bool) or not isinstance(n.value, (int, float)):
                self.fail('only numbers are allowed as literals', n)
            return Const(float(n.value))
        if isinstance(n, ast.Name):
            name = n.id
            if name in self.constants:
                return Const(float(self.constants[name]))
            if name in self.signals:
                return Var(name, 'signal')
            if name in self.params:
                return Var(name, 'param')
            if name in FUNCTIONS:
                self.fail('function used without arguments', n, name)
            known = sorted(set(self.signals) | set(self.params) | set(self.constants))
            self.fail('unknown name (known: %s)' % ', '.join(known), n, name)
        if isinstance(n, ast.UnaryOp):
            if isinstance(n.op, ast.USub):
                return Unary('neg', self.node(n.operand))
            if isinstance(n.op, ast.UAdd):
                return self.node(n.operand)
            self.fail('operator not allowed', n)
        if isinstance(n, ast.BinOp):
            op = _BINOPS.get(type(n.op))
            if op is None:
                self.fail('operator not allowed (use + - * /)', n)
            return Binary(op, self.node(n.left), self.node(n.right))
        if isinstance(n, ast.Call):
            return self.call(n)
        self.fail('not allowed in an expression', n)

    def call(self, n: ast.Call) -> Node:
        if not isinstance(n.func, ast.Name) or n.func.id not in FUNCTIONS:
            self.fail('unknown function (allowed: %s)' % ', '.join(FUNCTIONS), n.func)
        fname = n.func.id
        if n.keywords:
            self.fail('keyword arguments are not allowed', n.keywords[0].value)
        if fname in ('filt', 'dfilt'):
            if not self.allow_filters:
                self.fail('%s() is not allowed here' % fname, n.func, fname)
            if len(n.args) != 2:
                self.fail('%s() takes 2 arguments (signal, pole)' % fname, n, fname)
            arg = self.node(n.args[0])
            mu = self.const_value(n.args[1])
            if not (mu > 0.0 and math.isfinite(mu)):
                self.fail('filter pole must be a positive number, got %r' % mu, n.args[1])
            if fname == 'filt':
                return Filter(arg, mu)
            # dfilt(e, mu) = e - mu * p,  p' = -mu p + e,  p(t0) = e(t0)/mu  (exact, no derivative)
            return Binary('-', arg, Binary('*', Const(mu), Filter(arg, mu, init_input=True)))
        if len(n.args) != 1:
            self.fail('%s() takes 1 argument' % fname, n, fname)
        return Unary(fname, self.node(n.args[0]))


def parse(text: object, where: str, signals: Sequence[str] = (),
          constants: Optional[Mapping[str, float]] = None,
          params: Sequence[str] = (), allow_filters: bool = True) -> Node:
    """
    Parse one expression against the names it may use.

    ``where`` prefixes every error message (for example ``"tracking.yaml: equation '36.2':
    regressor 'ahat_py'"``), so a user learns the file, the model and the offending token.
    """
    return _Parser(text, where, tuple(signals), dict(constants or {}), tuple(params),
                   allow_filters).parse()


# -- evaluation -------------------------------------------------------------------------------

def _smooth(op: str) -> Callable[[object], object]:
    return _SMOOTH_FUNCTIONS[op]


def evaluate_scalar(node: Node, values: Mapping[str, float]) -> float:
    """Evaluate a filter-free expression at one point (constants, parameter maps)."""
    return float(evaluate_point(node, values))


def evaluate_point(node: Node, values: Mapping[str, object]) -> object:
    """Evaluate a filter-free expression with numpy semantics; ``values`` maps names to arrays."""
    if isinstance(node, Const):
        return node.value
    if isinstance(node, Var):
        return values[node.name]
    if isinstance(node, Unary):
        a = evaluate_point(node.arg, values)
        if node.op == 'neg':
            return -a
        if node.op == 'abs':
            return np.abs(a)
        if node.op == 'sign':
            return np.sign(a)
        return _smooth(node.op)(a)
    if isinstance(node, Binary):
        a = evaluate_point(node.left, values)
        b = evaluate_point(node.right, values)
        return _apply_binary(node.op, a, b)
    raise ExpressionError('filters cannot be evaluated at a single point')


def _apply_binary(op: str, a: object, b: object) -> object:
    if op == '+':
        return a + b
    if op == '-':
        return a - b
    if op == '*':
        return a * b
    with np.errstate(divide='ignore', invalid='ignore'):
        return np.divide(a, b)


def walk(node: Node) -> Iterator[Node]:
    """Yield every node of a tree, children before parents."""
    for c in node.children():
        yield from walk(c)
    yield node


def switching_arguments(node: Node) -> List[Node]:
    """
    Arguments of ``abs``/``sign`` that depend on measured signals only.

    The identifier locates their zero crossings between samples (signals interpolated
    linearly) and splits the step there; see method notes, "two more discrete-time traps".
    """
    out = []
    for n in walk(node):
        if isinstance(n, Unary) and n.op in ('abs', 'sign') and not n.arg.uses_filters():
            if n.arg.names() and not isinstance(n.arg, Const):
                out.append(n.arg)
    return out


def filters_in(node: Node) -> List['Filter']:
    """Every :class:`Filter` of a tree, inner filters first."""
    return [n for n in walk(node) if isinstance(n, Filter)]
