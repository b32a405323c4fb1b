# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Excitation of the regressors and what it lets the law identify.

The law (21) converges to the true parameters only in the directions the regressor
excites (the EC condition (8) on P; otherwise Theorem 4's "biased estimates").  This
module keeps a sliding-window Gram matrix

    G = (1/T) int_{t-T}^{t} sum_o phi_o phi_o^T dt

over the last ``window`` seconds (ring of blocks, trapezoidal sums over the same
segments the law integrates) and judges each parameter from it.  A sliding window,
unlike the whole record, forgets the start-up transient, which on noise-free data
slightly excites directions a single sinusoid leaves unexcited (method notes).

Besides the yes/no of the trust rule, each parameter gets a graded excitation level
(:data:`LEVELS`, docs/models.md "The excitation scale"), information for the user that
changes no trust verdict:

* ``excited``: the parameter is identifiable (every direction it has weight in has a
  relative eigenvalue rho >= ``threshold``);
* ``weakly excited``: not excited, but every direction it has weight in holds, over the
  data seen since the filters last started (``seen`` s), at least the information the
  threshold asks of one window: rho * seen >= threshold * window, i.e.
  rho >= threshold * window / seen (the windowed Gram matrix is an average, so a direction
  at rho collects in ``seen`` s what an excited one collects in rho * seen s), and rho is
  above the rounding floor of a Gram sum of N samples, n * N * eps;
* ``not excited``: the rest (no input or run length of these data excites it).
"""

from dataclasses import dataclass, field
from typing import Dict, Optional, Sequence

import numba
import numpy as np

BLOCKS = 10
LEVELS = ('not excited', 'weakly excited', 'excited')
"""The excitation scale, lowest first (index: 0, 1, 2)."""
EPS = float(np.finfo(float).eps)


@dataclass
class GramWindow:
    """Ring of ``BLOCKS`` partial Gram sums, each over about window / BLOCKS seconds."""

    blocks: np.ndarray      # (BLOCKS, n, n)
    durations: np.ndarray   # (BLOCKS,)
    cursor: np.ndarray      # (1,): index of the block being filled (a float array may hold it)
    block_length: float

    @classmethod
    def new(cls, n: int, window: float) -> 'GramWindow':
        """Return an empty window of ``window`` seconds for n parameters."""
        return cls(np.zeros((BLOCKS, n, n)), np.zeros(BLOCKS), np.zeros(1, dtype=np.int64),
                   float(window) / BLOCKS)

    @property
    def span(self) -> float:
        """Seconds of data in the window."""
        return float(self.durations.sum())

    def gram(self) -> np.ndarray:
        """Return the Gram matrix (1/T) int sum_o phi_o phi_o^T over the window."""
        t = self.durations.sum()
        g = self.blocks.sum(axis=0)
        return g / t if t > 0 else g


@numba.njit(cache=True)
def gram_piece(h: float, pa: np.ndarray, pb: np.ndarray, blocks: np.ndarray,
               durations: np.ndarray, cursor: np.ndarray, block_length: float) -> None:
    """Add one piece (regressors (m, n) at both ends) to the ring of Gram blocks."""
    nb = blocks.shape[0]
    n = blocks.shape[1]
    m = pa.shape[0]
    c = int(cursor[0])
    hh = 0.5 * h
    for i in range(n):
        for k in range(i, n):
            acc = 0.0
            for o in range(m):
                acc += pa[o, i] * pa[o, k] + pb[o, i] * pb[o, k]
            blocks[c, i, k] += hh * acc
            if k != i:
                blocks[c, k, i] += hh * acc
    durations[c] += h
    if durations[c] >= block_length:
        c = (c + 1) % nb
        durations[c] = 0.0
        for i in range(n):
            for k in range(n):
                blocks[c, i, k] = 0.0
    cursor[0] = c


@dataclass
class Identifiability:
    """Excitation of the windowed regressor Gram matrix and what it lets us identify."""

    identifiable: Dict[str, bool]
    min_eigenvalue: float             # smallest eigenvalue of the windowed Gram matrix
    relative_eigenvalues: np.ndarray  # eigenvalues of the unit-diagonal Gram, / largest
    window: float                     # seconds of data the Gram matrix covers
    levels: Dict[str, str] = field(default_factory=dict)   # per parameter, one of LEVELS
    weak_threshold: Optional[float] = None  # relative eigenvalue of 'weakly excited'
    seen: Optional[float] = None      # seconds of data since the filters last started


def weak_threshold(threshold: float, window: float, seen: Optional[float],
                   samples: Optional[float], n: int) -> Optional[float]:
    """
    Return the relative eigenvalue from which a direction is ``weakly excited``.

    max(threshold * window / seen, n * samples * eps): over the ``seen`` s of data since
    the filters last started, a direction at that level has collected what ``threshold``
    asks of one window; below the rounding floor of a Gram sum of ``samples`` samples no
    level counts.  None when nothing has been seen yet.
    """
    if not seen or seen <= 0 or not window:
        return None
    floor = n * max(float(samples or 1), 1.0) * EPS
    return max(threshold * min(window, seen) / seen, floor)


def assess(gram: np.ndarray, names: Sequence[str], threshold: float, tolerance: float,
           window: float, seen: Optional[float] = None,
           samples: Optional[float] = None) -> Identifiability:
    """
    Judge each parameter from a Gram matrix.

    The Gram matrix is scaled to unit diagonal (so regressors of any size compare);
    eigenvalues below ``threshold`` times the largest span the unexcited subspace, and a
    parameter whose unit vector has more than ``tolerance`` of its squared length in
    that subspace is not identifiable.  A regressor that is identically zero in the
    window is not identifiable either.  ``seen`` (s of data since the filters last
    started) and ``samples`` (samples in the window) grade the rest (module docstring):
    a parameter with at most ``tolerance`` in the subspace below :func:`weak_threshold`
    is ``weakly excited``.
    """
    n = gram.shape[0]
    weak = weak_threshold(threshold, window, seen, samples, n)
    if not np.all(np.isfinite(gram)):
        # an overflow (signals beyond core.limits.SIGNAL_MAX): nothing can be judged
        return Identifiability(dict.fromkeys(names, False), float('nan'), np.zeros(0), window,
                               dict.fromkeys(names, LEVELS[0]), weak, seen)
    d = np.diag(gram).copy()
    scale = d.max() if n else 0.0
    ident = np.zeros(n, dtype=bool)
    some = np.zeros(n, dtype=bool)
    rel = np.zeros(0)
    min_eig = float(np.linalg.eigvalsh(gram)[0]) if n else 0.0
    excited = d > 1e-12 * scale if scale > 0 else np.zeros(n, dtype=bool)
    if excited.any():
        sub = np.nonzero(excited)[0]
        dn = np.sqrt(d[sub])
        c = gram[np.ix_(sub, sub)] / np.outer(dn, dn)
        lam, vec = np.linalg.eigh(c)
        rel = lam / lam[-1]
        null = vec[:, rel < threshold]
        ident[sub] = np.sum(null ** 2, axis=1) < tolerance
        if weak is not None:
            some[sub] = np.sum(vec[:, rel < weak] ** 2, axis=1) < tolerance
    levels = [LEVELS[2] if ok else LEVELS[1] if w else LEVELS[0]
              for ok, w in zip(ident.tolist(), some.tolist())]
    return Identifiability(dict(zip(names, ident.tolist())), min_eig, rel, window,
                           dict(zip(names, levels)), weak, seen)


def lowest_level(levels: Sequence[str]) -> str:
    """Return the lowest of excitation ``levels`` (:data:`LEVELS`; none: ``not excited``)."""
    return LEVELS[min((LEVELS.index(v) for v in levels), default=0)]
