# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Where a model's regression contains a relay ``sign(arg)``, and which free responses follow it.

Under measurement noise ``sign(arg)`` of a relay (eq 38's u = |x1| sign(x2) in model
(41)) is wrong wherever |arg| is inside the noise band, and the filters that carry u
(p_u of (35), and the law's own 1/(s + chi_o)) carry that error on.  A law that uses
only *clean windows* (runs of pieces with |arg| well outside the band, docs/laws.md)
needs, per equation,

- which switching arguments (:attr:`Model.switching <.models.Model.switching>`) appear
  inside a ``sign`` in its output or regressors (``abs`` is continuous: its error is of
  the order of the noise and needs no window);
- the free response of the filter cascade between the ``sign`` and the regression: for
  every filter pole mu on a path from a ``sign`` to the equation's roots, and the law's
  pole chi_o, a term e^{-mu tau} (a pole met k times gives tau^j e^{-mu tau}, j < k).
  Inside a window the error carried in from before is a combination of these terms
  (the nuisance regressors).
"""

from dataclasses import dataclass
from typing import Dict, List, Tuple

import numpy as np

from . import expressions as ex
from .models import Model


@dataclass(frozen=True)
class Relays:
    """
    Relay information of a model (module docstring).

    ``signs`` (m, NSW): equation o's regression contains ``sign`` of switching argument k.
    ``terms[o]``: the nuisance terms of equation o as (pole, power) pairs, tau^power
    e^{-pole tau}; empty for an equation without a ``sign``.
    """

    signs: np.ndarray
    terms: Tuple[Tuple[Tuple[float, int], ...], ...]

    @property
    def count(self) -> int:
        """Return the number of nuisance terms over all equations."""
        return sum(len(t) for t in self.terms)


def _sign_paths(node: ex.Node, poles: Tuple[float, ...],
                out: List[Tuple[str, Tuple[float, ...]]]) -> None:
    """Collect (argument key, filter poles on the path) for every ``sign`` under ``node``."""
    if isinstance(node, ex.Unary) and node.op == 'sign':
        out.append((node.arg.key, poles))
    inner = poles + (node.mu,) if isinstance(node, ex.Filter) else poles
    for c in node.children():
        _sign_paths(c, inner, out)


def relays(model: Model, chi: np.ndarray) -> Relays:
    """Return the :class:`Relays` of ``model`` with the law's poles ``chi`` (m,)."""
    index = {a.key: k for k, a in enumerate(model.switching)}
    signs = np.zeros((len(model.equations), max(len(model.switching), 1)), dtype=bool)
    terms = []
    for o, e in enumerate(model.equations):
        paths: List[Tuple[str, Tuple[float, ...]]] = []
        for root in [e.output] + list(e.regressors):
            _sign_paths(root, (), paths)
        mult: Dict[float, int] = {}
        for key, poles in paths:
            if key not in index:
                continue        # a sign of filtered values: not located between samples
            signs[o, index[key]] = True
            here: Dict[float, int] = {}
            for mu in poles + (float(chi[o]),):
                here[float(mu)] = here.get(float(mu), 0) + 1
            for mu, k in here.items():
                mult[mu] = max(mult.get(mu, 0), k)
        terms.append(tuple((mu, j) for mu in sorted(mult) for j in range(mult[mu])))
    return Relays(signs, tuple(terms))
