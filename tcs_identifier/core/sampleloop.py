# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The identifier's sample loop: hand-written numba code, the same for every model and law.

For each new sample (t_j, v_j) after the last one (t_i, v_i) the loop

1. refuses the sample (returns, nothing changed) if t_j or a value is not finite
   (reason 1), if t_j <= t_i (reason 2), or if a regressor or output of the interval
   is not finite (reason 3: a division by zero in the model);
2. splits [t_i, t_j] where the argument of an ``abs``/``sign`` crosses zero, the
   signals taken as linear in time (eq (38)'s relay is integrated piecewise);
3. per piece interpolates the signals (``linear``, ``hold`` or ``auto``, docs/models.md),
   steps the filters (35) exactly for that input (:mod:`.filters`) and evaluates the
   regressors phi and outputs z at both ends (the model's generated ``pieces``);
4. takes the law's step over each piece (:mod:`.laws`; a law that declares
   ``switching`` also gets the switching arguments at the piece's ends) and adds the
   piece to the sliding Gram window (:mod:`.identifiability`).

Only the model's expressions are generated code (:mod:`.kernel`).  numba caches a
compiled function per source file, and a function that receives the model's functions
as arguments would be compiled anew in every process; so :mod:`.kernel` writes this
module's :func:`advance` verbatim into each model's generated module, below that
model's functions and constants.  The placeholders here name what the generated
module defines; :func:`advance` is never run from this module.

The whole per-sample state apart from the law's lives in one float array (offsets:
:func:`layout`), so that one call with few arguments serves one sample (identifier_node)
as cheaply as possible and a million (a bag) at full speed.
"""

from typing import Dict, Tuple

import numpy as np

from .identifiability import BLOCKS, gram_piece

# -- bound by each generated module (kernel.py); placeholders for the reader and linters ----

NSIG = NF = N = M = NSW = NPIECES = 0
O_T = O_HAS_PREV = O_ADAPT = O_REASON = O_CURSOR = O_BLOCK_LENGTH = 0
O_LAST = O_PREV = O_P = O_GRAM = O_DURATIONS = O_ERRORS = O_Z = O_PHI = 0
INTERP = np.zeros(0, dtype=np.int64)
LINEAR, HOLD, AUTO = 0, 1, 2


def switch_values(s: np.ndarray, x: np.ndarray) -> None:
    """Write the values of the model's switching arguments at signals ``s`` into ``x``."""
    raise NotImplementedError('defined by the generated kernel module')


def pieces(sa: np.ndarray, sb: np.ndarray, h: float, pn: np.ndarray, pa: np.ndarray,
           pb: np.ndarray, za: np.ndarray, zb: np.ndarray) -> None:
    """Step filters ``pn`` over a piece; write regressors and outputs at both of its ends."""
    raise NotImplementedError('defined by the generated kernel module')


def law_call(h: float, pa: np.ndarray, pb: np.ndarray, za: np.ndarray, zb: np.ndarray,
             xa: np.ndarray, xb: np.ndarray, last: bool, v: np.ndarray, state: np.ndarray,
             params: np.ndarray, adapt: bool) -> None:
    """
    Advance the law over a piece (the contract: :mod:`.laws.base`).

    ``xa``/``xb`` are the switching arguments at the piece's ends and ``last`` says that
    the piece ends at the sample; the generated adapter passes them on only to a law
    that declares ``switching = True``.  ``v`` are the measured values of the sample the
    piece belongs to, passed on only to a law that declares ``signals = True``.
    """
    raise NotImplementedError('the generated kernel module defines the law call')


# -- the state array ---------------------------------------------------------------------------

REASONS = {1: 'non_finite', 2: 'not_newer', 3: 'non_finite_regressor'}
"""Why :func:`advance` stopped before the end (``state[O_REASON]``)."""

SCALARS = ('t', 'has_prev', 'adapt', 'reason', 'cursor', 'block_length')


def layout(n_signals: int, n_filters: int, n_params: int,
           n_outputs: int) -> Dict[str, Tuple[int, int]]:
    """
    Return the parts of the state array: name -> (offset, size).

    ``t`` last stamp, ``has_prev`` a sample before the last exists, ``adapt`` adaptation
    on, ``reason`` why the last call stopped (:data:`REASONS`), ``cursor`` and
    ``block_length`` of the Gram ring; ``last``/``prev`` the last two samples, ``p`` the
    filter states, ``gram``/``durations`` the Gram ring, ``errors`` e = zhat - z,
    ``z`` and ``phi`` the outputs and regressors at the last sample.
    """
    sizes = [(k, 1) for k in SCALARS] + [
        ('last', n_signals), ('prev', n_signals), ('p', max(n_filters, 1)),
        ('gram', BLOCKS * n_params * n_params), ('durations', BLOCKS),
        ('errors', n_outputs), ('z', n_outputs), ('phi', n_outputs * n_params)]
    out, offset = {}, 0
    for name, size in sizes:
        out[name] = (offset, size)
        offset += size
    return out


# -- the loop (copied into each generated module) ----------------------------------------------

def advance(t: np.ndarray, v: np.ndarray, state: np.ndarray, ls: np.ndarray, lp: np.ndarray,
            out: np.ndarray) -> int:
    """
    Process samples ``t`` (K,), ``v`` (K, NSIG) after the last one; return how many.

    ``state`` is the array of :func:`layout`, ``ls``/``lp`` the law's state and
    parameters.  ``out`` (K, N + 2 M) receives per sample thetahat, zhat and e (or has
    no rows: nothing recorded).  Fewer than K processed: ``state[O_REASON]`` says why;
    the refused sample changed nothing.
    """
    k_all = t.shape[0]
    record = out.shape[0] > 0
    fr = np.empty(NPIECES + 1)
    hs = np.empty(NPIECES)
    pa = np.zeros((NPIECES, M, N))
    pb = np.zeros((NPIECES, M, N))
    za = np.zeros((NPIECES, M))
    zb = np.zeros((NPIECES, M))
    pn = np.empty(max(NF, 1))
    sa = np.empty(NSIG)
    sb = np.empty(NSIG)
    xa = np.empty(max(NSW, 1))
    xb = np.empty(max(NSW, 1))
    xpa = np.zeros((NPIECES, max(NSW, 1)))
    xpb = np.zeros((NPIECES, max(NSW, 1)))
    hold = np.zeros(NSIG, dtype=np.bool_)
    last = state[O_LAST:O_LAST + NSIG]
    prev = state[O_PREV:O_PREV + NSIG]
    p = state[O_P:O_P + max(NF, 1)]
    blocks = state[O_GRAM:O_GRAM + BLOCKS * N * N].reshape((BLOCKS, N, N))
    durations = state[O_DURATIONS:O_DURATIONS + BLOCKS]
    cursor = state[O_CURSOR:O_CURSOR + 1]
    block_length = state[O_BLOCK_LENGTH]
    adapt = state[O_ADAPT] > 0.5
    state[O_REASON] = 0.0
    for i in range(k_all):
        ti = state[O_T]
        tj = t[i]
        vj = v[i]
        bad = not np.isfinite(tj)
        for c in range(NSIG):
            bad = bad or not np.isfinite(vj[c])
        if bad:
            state[O_REASON] = 1.0
            return i
        if not tj > ti:
            state[O_REASON] = 2.0
            return i
        hi = tj - ti
        for c in range(NSIG):
            mode = INTERP[c]
            if mode == HOLD:
                hold[c] = True
            elif mode == AUTO:
                hold[c] = vj[c] != last[c] and state[O_HAS_PREV] > 0.5 and prev[c] == last[c]
            else:
                hold[c] = False
        # Zero crossings of the switching arguments, sorted, near-duplicates dropped.
        fr[0] = 0.0
        cnt = 1
        if NSW > 0:
            switch_values(last, xa)
            switch_values(vj, xb)
            for k in range(NSW):
                x0 = xa[k]
                x1 = xb[k]
                if x0 * x1 < 0.0:
                    f = x0 / (x0 - x1)
                    if f > 1e-12 and f < 1.0 - 1e-12:
                        fr[cnt] = f
                        cnt += 1
            for a in range(2, cnt):
                x = fr[a]
                b = a - 1
                while b >= 1 and fr[b] > x:
                    fr[b + 1] = fr[b]
                    b -= 1
                fr[b + 1] = x
            u = 1
            for a in range(1, cnt):
                if fr[a] - fr[u - 1] >= 1e-12:
                    fr[u] = fr[a]
                    u += 1
            cnt = u
        fr[cnt] = 1.0
        for k in range(NF):
            pn[k] = p[k]
        for q in range(cnt):
            fa = fr[q]
            fb = fr[q + 1]
            ta = ti if fa == 0.0 else ti + fa * hi
            tb = tj if fb == 1.0 else ti + fb * hi
            h = tb - ta
            hs[q] = h
            for c in range(NSIG):
                if hold[c] or fa == 0.0:
                    sa[c] = last[c]
                else:
                    sa[c] = last[c] + fa * (vj[c] - last[c])
                if hold[c]:
                    sb[c] = last[c]
                elif fb == 1.0:
                    sb[c] = vj[c]
                else:
                    sb[c] = last[c] + fb * (vj[c] - last[c])
            pieces(sa, sb, h, pn, pa[q], pb[q], za[q], zb[q])
            if NSW > 0:
                switch_values(sa, xpa[q])
                switch_values(sb, xpb[q])
        bad = False
        for q in range(cnt):
            for o in range(M):
                bad = bad or not (np.isfinite(za[q, o]) and np.isfinite(zb[q, o]))
                for k in range(N):
                    bad = bad or not (np.isfinite(pa[q, o, k]) and np.isfinite(pb[q, o, k]))
        if bad:
            state[O_REASON] = 3.0
            return i
        for q in range(cnt):
            law_call(hs[q], pa[q], pb[q], za[q], zb[q], xpa[q], xpb[q], q == cnt - 1, vj, ls,
                     lp, adapt)
            gram_piece(hs[q], pa[q], pb[q], blocks, durations, cursor, block_length)
        # Commit the sample.
        for k in range(NF):
            p[k] = pn[k]
        for c in range(NSIG):
            prev[c] = last[c]
            last[c] = vj[c]
        state[O_HAS_PREV] = 1.0
        state[O_T] = tj
        e = cnt - 1
        for o in range(M):
            state[O_ERRORS + o] = ls[N + o] - zb[e, o]
            state[O_Z + o] = zb[e, o]
            for k in range(N):
                state[O_PHI + o * N + k] = pb[e, o, k]
        if record:
            for k in range(N):
                out[i, k] = ls[k]
            for o in range(M):
                out[i, N + o] = ls[N + o]
                out[i, N + M + o] = state[O_ERRORS + o]
    return k_all
