# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Noncanonical identification representations (13), (17) of a declared system.

For an element y = W(s) u with W(s) = b(s)/a(s), a(s) = s^q + a_1 s^(q-1) + ... + a_q,
b(s) = b_1 s^(q-1) + ... + b_q, and the filter F = 1/(s + mu) of (35), substituting
s = 1/F - mu and multiplying by F^q gives A~(F) y = B~(F) u with

    A~(F) = sum_i a_i F^i (1 - mu F)^(q-i),    B~(F) = sum_i b_i F^i (1 - mu F)^(q-i),

hence (zero initial conditions: filters p(0) = 0, plant at rest)

    y' = sum_{j=0}^{q-1} theta_yj F^j y + sum_j theta_uj F^j u,                   (17)
    theta_y0 = -mu - a~_1,  theta_yj = -a~_{j+1},  theta_uj = b~_{j+1}.

F^j is j nested ``filt(., mu)``.  The input u is the sum of the default input (1)-(2)
and the cross-links; a link ``gain * s`` contributes gain * b~_{j+1} on F^j s, a
differentiating link ``kd * s'`` kd b~_{j+1} on F^j s' = filt^(j-1)(dfilt(s)) when b(s) is
a constant and q >= 2 (as p_upsilon of (36.2)); otherwise, since F^j s' = F^(j-1) s -
mu F^j s, kd (b~_{j+2} - mu b~_{j+1}) on F^j s, j >= r - 2 (r the relative degree; F^-1 s
needs the filtered output z = F y, e = 1, as the corrector's filtered (40)); a function link
``gain * h`` gain * b~_{j+1} on F^j h.
Regressors whose coefficients are proportional polynomials in the physical parameters are
merged (a known gain); equal coefficients in several equations are one shared parameter
(identical channels, Note 4), distinct ones give per-channel models (Note 5).  The map back
to the physical parameters is found by solving the coefficient polynomials one unknown at a
time; a parameter that enters only through products or powers of unknowns is named as not
recoverable by this representation.  Checked numerically (test/test_structure.py):
z' - theta^T phi is about 1e-12 on simulated runs.
"""

from dataclasses import dataclass, field
from math import comb
from typing import Dict, List, Optional, Tuple

import numpy as np

from .description import DescriptionError, Element, System
from .poly import Poly, PolyError
from ..derive import AUTO
from ..models import EXCITATION_DEFAULTS     # written out in full into the generated file

MU = 'mu'
DEFAULTS = {'mu': AUTO, 'chi': AUTO}
"""mu and chi are derived from the data unless the description gives them (core/derive.py)."""
NOMINAL_MU = 1.0
"""The mu at which an ``auto`` model's comments give the true values (any mu > 0 would do)."""


@dataclass
class _Term:
    """One input term of an element: coefficient polynomials on F^j w, j from j0."""

    family: str
    text: Optional[str]
    linear: Optional[Poly]        # w as a linear polynomial in the signals, if linear
    coefficients: Dict[int, Poly]
    source: str
    derivative: bool = False      # the regressors are F^j s' (filt^(j-1) of dfilt(s))


@dataclass
class ModelEquation:
    """One generated equation z' = theta^T phi for the output of one element."""

    element: str
    output: str
    chi: float
    regressors: Dict[str, str]
    order: int
    relative_degree: int
    filtered: bool
    description: str


@dataclass
class Representation:
    """The generated identification model of a system, and what it can recover."""

    system: System
    mu: object                      # a number, or 'auto' (derived from the data)
    equations: List[ModelEquation]
    theta: Dict[str, Poly]
    truth: Dict[str, float]
    physical: Dict[str, str]
    not_recovered: Dict[str, str]
    combinations: Dict[str, str] = field(default_factory=dict)
    law: Dict[str, object] = field(default_factory=dict)
    excitation: Dict[str, object] = field(default_factory=dict)
    initial: Dict[str, float] = field(default_factory=dict)


def _filters(j: int, text: str) -> str:
    return 'filt(' * j + text + ', %s)' % MU * j


def _tilde(coeffs: List[Poly], q: int) -> List[Poly]:
    """Coefficients of F^q p(1/F - mu) for p(s) = sum_i coeffs[i] s^(q-i)."""
    mu = Poly.var(MU)
    out = [Poly() for _ in range(q + 1)]
    for i, c in enumerate(coeffs):
        if c.is_zero():
            continue
        for j in range(i, q + 1):
            out[j] = out[j] + c * comb(q - i, j - i) * _power(-1.0 * mu, j - i)
    return out


def _power(p: Poly, k: int) -> Poly:
    out = Poly.const(1.0)
    for _ in range(k):
        out = out * p
    return out


def _linear_poly(combo: Dict[str, float]) -> Poly:
    return sum((Poly.var(s) * c for s, c in combo.items()), Poly())


def _element_terms(system: System, el: Element) -> Tuple[List[_Term], int, int, bool]:
    q = el.order
    first = next(j for j, n in enumerate(el.num) if not n.is_zero())
    r = first + 1
    mu = Poly.var(MU)
    at = _tilde(el.den, q)
    bt = _tilde([Poly()] + list(el.num), q)
    bt.append(Poly())                          # b~_{q+1} = 0
    links = system.links_into(el.name)
    needs_filter = any(lk.kind == 'derivative' and not lk.kd.is_zero() for lk in links) and r == 1
    e = 1 if needs_filter else 0
    terms = []
    ycoef = {0: -1.0 * mu - at[1]}
    for j in range(1, q):
        ycoef[j] = -1.0 * at[j + 1]
    terms.append(_Term('y', el.name, Poly.var(el.name), ycoef, 'output'))

    def plain(kappa):
        return {j: kappa * bt[j + 1] for j in range(q)}

    if el.base:
        terms.append(_Term('u', None, _linear_poly(el.base), plain(Poly.const(1.0)), 'input'))
    for lk in links:
        fam = 'l%d_' % lk.index
        if lk.kind == 'function':
            terms.append(_Term(fam, lk.function_text, None, plain(lk.gain), lk.where))
            continue
        coef = plain(lk.gain)
        source = _linear_poly(lk.source)
        if lk.kind == 'derivative' and q >= 2 and r == q:
            # b(s) constant: kd s' on its own regressors F^j s' = filt^(j-1)(dfilt(s)),
            # independent of the F^j s (as p_upsilon in (36.2)), so a known gain merges
            terms.append(_Term(fam + 'd', None, source, plain(lk.kd), lk.where, True))
        elif lk.kind == 'derivative':
            # otherwise F^j s' = F^(j-1) s - mu F^j s would make the two families collinear:
            # one family, coefficients on F^j s from j = r - 2
            coef[-1] = Poly()
            for j in range(-1, q):
                coef[j] = coef.get(j, Poly()) + lk.kd * (bt[j + 2] - mu * bt[j + 1])
        terms.append(_Term(fam, None, source, coef, lk.where))
    return terms, r, e, needs_filter


def _combine(items: List[Tuple[float, _Term, int]], e: int) -> str:
    """Text of sum_i c_i F^(j_i + e) w_i (or F^(j_i + e) w_i'), grouping equal depths."""
    by_depth: Dict[Tuple[bool, int], List[Tuple[float, _Term]]] = {}
    for c, term, j in items:
        by_depth.setdefault((term.derivative, j + e), []).append((c, term))
    parts = []
    for derivative, depth in sorted(by_depth):
        group = by_depth[derivative, depth]
        if all(t.linear is not None for _, t in group):
            inner = sum((t.linear * c for c, t in group), Poly()).text()
        else:
            inner = _sum_texts([(c, t.linear.text() if t.linear is not None else t.text)
                                for c, t in group])
        if derivative:
            parts.append((1.0, _filters(depth - 1, 'dfilt(%s, %s)' % (inner, MU))))
        else:
            parts.append((1.0, _filters(depth, inner)))
    return _sum_texts(parts)


def _sum_texts(items: List[Tuple[float, str]]) -> str:
    out = ''
    for c, text in items:
        wrapped = text if _atomic(text) else '(%s)' % text
        body = wrapped if abs(c) == 1.0 else '%s * %s' % (_num(abs(c)), wrapped)
        if not out:
            out = ('-' if c < 0 else '') + (body if (c < 0 or len(items) > 1) else text)
        else:
            out += ' %s %s' % ('-' if c < 0 else '+', body)
    return out


def _atomic(text: str) -> bool:
    depth = 0
    for ch in text:
        depth += ch == '('
        depth -= ch == ')'
        if depth == 0 and ch in '+- ':
            return False
    return True


def _num(x: float) -> str:
    return '%d' % x if x == int(x) else repr(x)


def _settings(system: System) -> Tuple[float, float, dict, dict, dict]:
    ident = system.identification
    where = '%s: identification' % system.source
    form = ident.get('model', 'series-parallel')
    if form != 'series-parallel':
        raise DescriptionError(
            '%s.model: %r is not supported: the parallel model (30) integrates X-hat from its '
            'own estimates and needs a state observer, which the paper does not give; use '
            "'series-parallel' (15), (19) (docs/systems.md)" % (where, form))
    mu = ident.get('mu', DEFAULTS['mu'])
    chi = ident.get('chi', DEFAULTS['chi'])
    for key, v in (('mu', mu), ('chi', chi)):
        if v != AUTO and (isinstance(v, bool) or not isinstance(v, (int, float)) or not v > 0):
            raise DescriptionError("%s.%s: must be a positive number or 'auto', got %r"
                                   % (where, key, v))
    # the law's own defaults (the model format's: rls unless the description names one)
    law = dict(ident.get('law') or {})
    exc = dict(EXCITATION_DEFAULTS, **(ident.get('excitation') or {}))
    initial = dict(ident.get('initial') or {})
    return (mu if mu == AUTO else float(mu)), (chi if chi == AUTO else float(chi)), law, exc, \
        initial


def _selected(system: System) -> List[Element]:
    where = '%s: identification.elements' % system.source
    names = system.identification.get('elements')
    if names is None:
        return list(system.elements)
    if not isinstance(names, list) or not names:
        raise DescriptionError('%s: must be a non-empty list of element outputs' % where)
    out = []
    for n in names:
        try:
            out.append(system.element(n))
        except KeyError:
            raise DescriptionError('%s: unknown element %r (elements: %s)'
                                   % (where, n, ', '.join(e.name for e in system.elements))
                                   ) from None
    return out


def _check_measured(system: System, el: Element, terms: List[_Term]) -> None:
    needed = [(el.name, 'its output')]
    for t in terms[1:]:
        names = (t.linear.variables() if t.linear is not None
                 else set(_names_in(system, t.text)))
        needed += [(s, t.source) for s in sorted(names)]
    for s, why in needed:
        if s not in system.measured:
            raise DescriptionError(
                "%s: measured: signal '%s' is not measured, but the equation (17) of element "
                "'%s' needs it (%s); an unmeasured signal needs a state observer, which the "
                "paper does not give: measure it, or leave '%s' out of identification.elements "
                '(docs/systems.md)' % (system.source, s, el.name, why, el.name))


def _names_in(system: System, text: str):
    from .. import expressions as ex
    node = ex.parse(text, 'function', system.signal_names, system.constants,
                    allow_filters=False)
    return node.names()


def build(system: System) -> Representation:
    """Generate the model of every selected element (see module docstring)."""
    mu, chi, law, exc, initial = _settings(system)
    groups_all = []
    for el in _selected(system):
        terms, r, e, filtered = _element_terms(system, el)
        _check_measured(system, el, terms)
        groups: Dict[str, list] = {}
        for term in terms:
            for j in sorted(term.coefficients):
                p = term.coefficients[j]
                if p.is_zero(1e-14):
                    continue
                key, lead = p.normalised()
                groups.setdefault(key, [p, []])[1].append((lead, term, j))
        groups_all.append((el, r, e, filtered, list(groups.items())))
    names = _name_parameters(system, groups_all)
    theta: Dict[str, Poly] = {}
    leads: Dict[str, float] = {}
    equations = []
    for el, r, e, filtered, groups in groups_all:
        regs = {}
        for key, (p, items) in groups:
            name = names[el.name, key]
            if name not in theta:
                theta[name] = p
                leads[name] = p.normalised()[1]
            regs[name] = _combine([(lead / leads[name], t, j) for lead, t, j in items], e)
        output = _filters(e, el.name)
        desc = ("%s' = theta^T phi: (17) for channel %d, layer %d (q = %d, relative degree %d%s)"
                % (output, el.channel, el.layer, el.order, r,
                   '; output filtered for a differentiating link' if e else ''))
        equations.append(ModelEquation(el.name, output, chi, regs, el.order, r, filtered, desc))
    mu_value = NOMINAL_MU if mu == AUTO else mu
    values = dict(system.parameters, **{MU: mu_value})
    truth = {k: p.evaluate(values) for k, p in theta.items()}
    physical, not_recovered, combos = solve(system, theta, mu_value)
    return Representation(system, mu, equations, theta, truth, physical, not_recovered,
                          combos, law, exc, initial)


def _name_parameters(system: System, groups_all) -> Dict[Tuple[str, str], str]:
    users: Dict[str, set] = {}
    first: Dict[str, Tuple[Element, str, int]] = {}
    for el, _, e, _, groups in groups_all:
        for key, (p, items) in groups:
            shared = bool(p.variables() - {MU})
            k = key if shared else '%s@%s' % (key, el.name)
            users.setdefault(k, set()).add(el.channel)
            _, term, j = items[0]
            first.setdefault(k, (el, term.family, j + e))
    out = {}
    taken: Dict[str, str] = {}
    identified = {el.channel for el, _, _, _, _ in groups_all}
    for el, _, e, _, groups in groups_all:
        for key, (p, _) in groups:
            k = key if p.variables() - {MU} else '%s@%s' % (key, el.name)
            if k not in taken:
                el0, fam, j = first[k]
                chans = users[k]
                suffix = '' if chans == identified else '_c' + ''.join(
                    str(c) for c in sorted(chans))
                name = 'th%d_%s%d%s' % (el0.layer, fam, j, suffix)
                base, n = name, 2
                while name in taken.values():
                    name = '%s_%d' % (base, n)
                    n += 1
                taken[k] = name
            out[el.name, key] = taken[k]
    return out


def solve(system: System, theta: Dict[str, Poly], mu: float):
    """
    Express each physical parameter through the model parameters, one unknown at a time.

    Returns (physical: name -> expression text, not_recovered: name -> reason,
    combinations: polynomial text -> model parameter) -- the last lists the products of
    unrecoverable parameters that a model parameter does determine.
    """
    unknown = set()
    for p in theta.values():
        unknown |= p.variables() - {MU}
    solved: Dict[str, str] = {}
    keys = {name: p.normalised() for name, p in theta.items()}

    def proportional(p: Poly) -> Optional[str]:
        key, lead = p.normalised()
        for name, (k2, lead2) in keys.items():
            if k2 == key:
                return _scaled(lead / lead2, name)
        return None

    def as_text(p: Poly) -> Optional[str]:
        hit = proportional(p)
        if hit is not None:
            return hit
        if (p.variables() - {MU}) - set(solved):
            return None
        parts = []
        for mono, c in p.terms.items():
            params = tuple((v, k) for v, k in mono if v != MU)
            mus = Poly({tuple((v, k) for v, k in mono if v == MU): c})
            hit = proportional(Poly({params: 1.0})) if params else None
            if hit is None:
                parts.append(Poly({mono: c}).text(solved))
            else:
                parts.append('%s * %s' % (_paren(mus.text()), _paren(hit)))
        return ' + '.join(parts).replace('+ -', '- ')

    progress = True
    while progress:
        progress = False
        best = None
        for name in sorted(theta, key=lambda n: (len(theta[n].terms), n)):
            p = theta[name]
            for v in sorted(p.variables() - {MU} - set(solved)):
                try:
                    alpha, beta = p.split(v)
                except PolyError:
                    continue
                if alpha.is_zero() or v in alpha.variables() or v in beta.variables():
                    continue
                ta, tb = as_text(alpha), as_text(beta)
                if ta is None or tb is None:
                    continue
                cost = (len((alpha.variables() | beta.variables()) - {MU}),
                        len(alpha.terms) + len(beta.terms), name)
                if best is None or cost < best[0]:
                    best = (cost, v, _inverse(name, ta, tb, alpha, beta))
        if best is not None:
            solved[best[1]] = best[2]
            progress = True
    physical = {k: solved[k] for k in system.parameters if k in solved}
    not_recovered = {}
    jac_null = _null_parameters(system, theta, mu)
    for k in system.parameters:
        if k in solved:
            continue
        if k not in unknown:
            not_recovered[k] = 'does not enter the identified equations'
        elif k in jac_null:
            partners = ', '.join(sorted(jac_null[k] - {k}))
            not_recovered[k] = ('not identifiable: the model determines it only in a product '
                                'or combination' + (' with ' + partners if partners else ''))
        else:
            not_recovered[k] = ('locally identifiable, but enters only nonlinearly (no '
                                'inverse written)')
    combos = {}
    for name, p in theta.items():
        vars_ = p.variables() - {MU}
        if vars_ and vars_ <= set(not_recovered) and len(p.terms) == 1:
            combos.setdefault(p.text(), name)
    return physical, not_recovered, combos


def _scaled(c: float, name: str) -> str:
    if c == 1.0:
        return name
    if c == -1.0:
        return '-%s' % name
    return '%s * %s' % (_num(c) if c == int(c) else repr(c), name)


def _paren(text: str) -> str:
    return text if _atomic(text) else '(%s)' % text


def _inverse(name: str, ta: str, tb: str, alpha: Poly, beta: Poly) -> str:
    """Text of (name - beta) / alpha."""
    if len(alpha.terms) == 1 and not alpha.variables():
        c = alpha.evaluate({})
        if c == 1.0:
            return name if beta.is_zero() else '%s - %s' % (name, _paren(tb))
        if c == -1.0:
            return '-%s' % name if beta.is_zero() else '%s - %s' % (tb, name)
    num = name if beta.is_zero() else '%s - %s' % (name, _paren(tb))
    return '%s / %s' % (_paren(num), _paren(ta))


def _null_parameters(system: System, theta: Dict[str, Poly], mu: float) -> Dict[str, set]:
    """Parameters in the null space of d theta / d p at the true values (with partners)."""
    names = sorted({v for p in theta.values() for v in p.variables()} - {MU})
    if not names:
        return {}
    values = dict(system.parameters, **{MU: mu})
    jac = np.zeros((len(theta), len(names)))
    for r, p in enumerate(theta.values()):
        for c, v in enumerate(names):
            h = 1e-6 * max(1.0, abs(values[v]))
            hi = dict(values, **{v: values[v] + h})
            lo = dict(values, **{v: values[v] - h})
            jac[r, c] = (p.evaluate(hi) - p.evaluate(lo)) / (2 * h)
    _, s, vt = np.linalg.svd(jac)
    tol = 1e-8 * max(1.0, s[0] if s.size else 1.0)
    rank = int(np.sum(s > tol))
    null = vt[rank:]
    out: Dict[str, set] = {}
    for vec in null:
        members = {names[c] for c in range(len(names)) if abs(vec[c]) > 1e-6}
        for m in members:
            out.setdefault(m, set()).update(members)
    return out
