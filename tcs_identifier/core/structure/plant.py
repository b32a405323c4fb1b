# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Simulate a declared system (docs/systems.md) from its description.

Every element is realised by its (A, B, C) (or the controllable canonical form of its
transfer function) at the true parameter values, and the interconnection (1)-(2) with
its cross-links is assembled into one system X' = M X + N G + sum_l E_l h_l(X, G): the
paper's (28) with D F_1(X, t) the function links.  Every signal is kept as an exact linear
functional of (X, G); a differentiating link uses the exact derivative
y' = C^T (A X + B u) of its source, so no input derivative is ever needed.  Integrated
with the same fixed-step RK4 as the other plants (numba); the function links are compiled
from their checked expression tree (only whitelisted node types become code).
"""

from typing import Dict, Tuple

import numpy as np

from .description import DescriptionError, Element, System
from .. import expressions as ex
from ..kernel import load_generated
from ..plants import _rk4_linear, Plant


def _numeric(p, values) -> float:
    return p.evaluate(values)


def element_matrices(el: Element, values) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return numeric (A, B, C) of an element: its own, or the controllable canonical form."""
    if el.matrices is not None:
        a, b, c = el.matrices
        return (np.array([[_numeric(x, values) for x in row] for row in a]),
                np.array([_numeric(x, values) for x in b]),
                np.array([_numeric(x, values) for x in c]))
    q = el.order
    den = [_numeric(x, values) for x in el.den]
    num = [_numeric(x, values) for x in el.num]
    a = np.zeros((q, q))
    a[:-1, 1:] = np.eye(q - 1)
    a[-1, :] = [-den[q - j] for j in range(q)]
    b = np.zeros(q)
    b[-1] = 1.0
    c = np.array([num[q - 1 - j] for j in range(q)])
    return a, b, c


class _Assembly:
    """Build M, N and the nonlinear terms of a system (see module docstring)."""

    def __init__(self, system: System):
        self.system = system
        values = system.parameters
        self.m = system.channels
        self.mats = {el.name: element_matrices(el, values) for el in system.elements}
        self.offset = {}
        nx = 0
        for el in system.elements:
            self.offset[el.name] = nx
            nx += self.mats[el.name][0].shape[0]
        self.nx = nx
        self.rows: Dict[str, np.ndarray] = {}      # linear rows of X_e' over (X, G)
        self.nonlinear: Dict[str, list] = {}       # element -> [(gain, node)]
        self.build()

    def output(self, name: str) -> np.ndarray:
        f = np.zeros(self.nx + self.m)
        if name.startswith('g'):
            f[self.nx + int(name[1:]) - 1] = 1.0
            return f
        o = self.offset[name]
        c = self.mats[name][2]
        f[o:o + c.size] = c
        return f

    def combo(self, terms: Dict[str, float]) -> np.ndarray:
        return sum((c * self.output(s) for s, c in terms.items()), np.zeros(self.nx + self.m))

    def derivative(self, f: np.ndarray, where: str):
        if np.any(f[self.nx:] != 0):
            raise DescriptionError("%s.from: a differentiating link of an input g needs g', "
                                   'which is not available exactly' % where)
        out = np.zeros(self.nx + self.m)
        nl = []
        for el in self.system.elements:
            o = self.offset[el.name]
            a, b, _ = self.mats[el.name]
            q = a.shape[0]
            part = f[o:o + q]
            if not np.any(part != 0):
                continue
            cb = part @ b
            if cb == 0:       # C^T B = 0: y' = C^T A X needs no input (relative degree >= 2)
                out[o:o + q] += part @ a
                continue
            if el.name not in self.rows:
                return None
            # y' = C^T (A X + B u): the value (not the derivative) of a function link
            # into the source element enters through C^T B.
            nl += [(cb * gain, node) for gain, node in self.nonlinear[el.name]]
            out += part @ self.rows[el.name]
        return out, nl

    def build(self) -> None:
        values = self.system.parameters
        pending = list(self.system.elements)
        while pending:
            left = []
            for el in pending:
                u = self.combo(el.base)
                ok = True
                nl = []
                for lk in self.system.links_into(el.name):
                    gain = lk.gain.evaluate(values)
                    if lk.kind == 'function':
                        nl.append((gain, lk.function))
                        continue
                    src = self.combo(lk.source)
                    u = u + gain * src
                    if lk.kind == 'derivative':
                        d = self.derivative(src, lk.where)
                        if d is None:
                            ok = False
                            break
                        kd = lk.kd.evaluate(values)
                        u = u + kd * d[0]
                        nl += [(kd * c, node) for c, node in d[1]]
                if not ok:
                    left.append(el)
                    continue
                a, b, _ = self.mats[el.name]
                o = self.offset[el.name]
                rows = np.outer(b, u)
                rows[:, o:o + a.shape[0]] += a
                self.rows[el.name] = rows
                self.nonlinear[el.name] = nl
            if len(left) == len(pending):
                raise DescriptionError('%s: links: the differentiating links form an algebraic '
                                       'loop at %s (the derivative of a source with C^T B != 0 '
                                       'needs the input it feeds)'
                                       % (self.system.source, ', '.join(e.name for e in left)))
            pending = left

    def matrices(self):
        """Return (M, N, nonlinear terms [(E column, node)])."""
        full = np.vstack([self.rows[el.name] for el in self.system.elements])
        terms = []
        for el in self.system.elements:
            o = self.offset[el.name]
            b = self.mats[el.name][1]
            for gain, node in self.nonlinear[el.name]:
                col = np.zeros(self.nx)
                col[o:o + b.size] = gain * b
                terms.append((col, node))
        return full[:, :self.nx], full[:, self.nx:], terms


def linear_part(system: System) -> _Assembly:
    """
    Assemble the interconnected system X' = M X + N G (+ nonlinear terms); check it.

    DescriptionError (one line) if the differentiating links form an algebraic loop or
    the linear part M is not stable with the description's parameters: the checks of
    every simulation (:class:`SystemPlant`) and of ``tcs-model generate``
    (:func:`.registry.check`).
    """
    asm = _Assembly(system)
    m = asm.matrices()[0]
    eig = np.linalg.eigvals(m)
    if eig.size and np.max(eig.real) >= 0:
        raise DescriptionError('%s: the interconnected linear part is not stable (eigenvalue '
                               '%s); check layers and links'
                               % (system.source, np.round(eig[np.argmax(eig.real)], 6)))
    return asm


def _code(node: ex.Node) -> str:
    if isinstance(node, ex.Const):
        return '(%r)' % float(node.value)
    if isinstance(node, ex.Var):
        return 's_%s' % node.name
    if isinstance(node, ex.Unary):
        arg = _code(node.arg)
        if node.op == 'neg':
            return '(-%s)' % arg
        return 'np.%s(%s)' % ({'abs': 'abs', 'sign': 'sign'}.get(node.op, node.op), arg)
    if isinstance(node, ex.Binary):
        return '(%s %s %s)' % (_code(node.left), node.op, _code(node.right))
    raise TypeError(type(node).__name__)


def _nonlinear_source(assembly: _Assembly, terms) -> str:
    nx = assembly.nx
    lines = ['import numba', 'import numpy as np', '', '',
             "@numba.njit(cache=True, error_model='numpy')", 'def add_nonlinear(z, g, dz):']
    done = set()
    for col, node in terms:
        for s in sorted(node.names()):
            if s in done:
                continue
            done.add(s)
            f = assembly.output(s)
            parts = ['%r * z[%d]' % (f[c], c) for c in range(nx) if f[c] != 0]
            parts += ['%r * g[%d]' % (f[nx + c], c) for c in range(assembly.m) if f[nx + c] != 0]
            lines.append('    s_%s = %s' % (s, ' + '.join(parts) or '0.0'))
    for k, (col, node) in enumerate(terms):
        lines.append('    h%d = %s' % (k, _code(node)))
        for r in np.nonzero(col)[0]:
            lines.append('    dz[%d] += %r * h%d' % (r, col[r], k))
    lines.append('    return 0')
    lines += ['', '', "@numba.njit(cache=True, error_model='numpy')",
              'def rk4(z, m, nmat, u_stages, h, out):',
              '    n_int, nsub = u_stages.shape[0], u_stages.shape[1]',
              '    nz = z.size',
              '    ks = np.empty((4, nz))',
              '    tmp = np.empty(nz)',
              '    for k in range(n_int):',
              '        hk = h[k]',
              '        for s in range(nsub):',
              '            for st in range(4):',
              '                src = z',
              '                if st > 0:',
              '                    w = 0.5 if st < 3 else 1.0',
              '                    for r in range(nz):',
              '                        tmp[r] = z[r] + w * hk * ks[st - 1, r]',
              '                    src = tmp',
              '                g = u_stages[k, s, (0, 1, 1, 2)[st]]',
              '                for r in range(nz):',
              '                    acc = 0.0',
              '                    for c in range(nz):',
              '                        acc += m[r, c] * src[c]',
              '                    for c in range(g.size):',
              '                        acc += nmat[r, c] * g[c]',
              '                    ks[st, r] = acc',
              '                add_nonlinear(src, g, ks[st])',
              '            for r in range(nz):',
              '                z[r] += hk / 6.0 * (ks[0, r] + 2.0 * ks[1, r] + 2.0 * ks[2, r]'
              ' + ks[3, r])',
              '        out[k, :] = z']
    return '\n'.join(lines) + '\n'


def _compile(src: str):
    return load_generated(src, 'tcs_system').rk4


class SystemPlant(Plant):
    """
    A plant simulated from a system description; measured signals in ``signal_names``.

    ``parameters`` are the description's physical parameters (true values); ``state()``
    returns the full state X (every element's states, in element order).
    """

    def __init__(self, system: System, inputs, max_step):
        self.description = system
        self.system = system.name
        self.signal_names = tuple(system.measured)
        self.input_names = system.input_names
        asm = linear_part(system)
        self._assembly = asm
        self.state_matrix, self._n, terms = asm.matrices()
        self._rk4 = _compile(_nonlinear_source(asm, terms)) if terms else None
        self._out = np.vstack([asm.output(s) for s in self.signal_names])
        super().__init__(system.parameters, inputs, max_step, asm.nx)

    @property
    def config(self):
        """Return the description as read."""
        return dict(self.description.raw)

    def state(self) -> np.ndarray:
        """Return the full state X at t."""
        return self._z.copy()

    def _kernel(self, z, u_stages, h, out):
        if self._rk4 is None:
            _rk4_linear(z, self.state_matrix, self._n, u_stages, h, out)
        else:
            self._rk4(z, self.state_matrix, self._n, u_stages, h, out)

    def _outputs(self, states, u):
        nx = self._assembly.nx
        return states @ self._out[:, :nx].T + u @ self._out[:, nx:].T
