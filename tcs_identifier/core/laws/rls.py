# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Continuous-time recursive least squares on the model's filtered regression.

Every model equation z_o' = theta^T phi_o (eqs 13-17, 36, 39-41) passed through
1/(s + chi_o) gives a static regression without derivatives,

    y_o = z_o - chi_o p_z,o = theta^T psi_o,   p_z,o' = -chi_o p_z,o + z_o,
                                                 psi_o' = -chi_o psi_o + phi_o,

with p_z,o(t0) = z_o(t0) / chi_o and psi_o(t0) = 0, so y_o - theta^T psi_o is zero from
the first sample on (no start-up transient).  Both filters are stepped exactly for
inputs linear between the piece's ends, like the model's filters (35)
(:func:`..filters.foh_coefficients`).  The estimate minimises

    int e^{-lambda (t - s)} sum_o (y_o - theta^T psi_o)^2 ds  (+ the prior P0),

in information form: R' = -lambda (R - R0) + sum_o psi_o psi_o^T, R(t0) = R0,
and thetahat' = R^-1 sum_o psi_o (y_o - psi_o^T thetahat).  The prior is relative to the
data: R0 = diag(P_psi,i) / P0, with P_psi,i the power of psi_i over the start-up hold, set
at the segment's first live piece (until then, without a hold, and for a regressor
without power, 1 / P0): so P0 = 1e8 weighs as 1e-8 s of data whatever the signals' scale
(an absolute
1 / P0 held estimates of signals 1000 times smaller 95 % off).  Forgetting pulls R
towards R0 rather than towards 0, so the covariance P = R^-1 never exceeds R0^-1: when
excitation is lost P returns to P0 instead of winding up, thetahat stays put (its rate
is zero without excitation), and adaptation restarts with the initial gain when
excitation returns.

Over a piece of length h the step is exact in the decay and trapezoidal in the data
(E = exp(-lambda h)):

    R_b = E (R_a - R0) + R0 + h/2 sum_o (E psi_a psi_a^T + psi_b psi_b^T),
    theta_b = theta_a + R_b^-1 h/2 sum_o (E psi_a r_a + psi_b r_b),

r the residuals y - psi^T theta_a at the ends.  This is the exact least-squares update
of the trapezoidal cost, so on noise-free data the true parameter is a fixed point and
the only error left is the interpolation of the signals (second order in h).

The model output is zhat_o = chi_o p_z,o + thetahat^T psi_o (the series-parallel model
(15) with the current estimate), so the prediction error zhat_o - z_o is minus the
regression residual.

Relay windows (``relay_windows``, :mod:`.relaywindows`): for an equation whose regression
contains ``sign(arg)`` (:mod:`..relays`) only pieces inside clean windows (|arg| >=
``relay_band`` x the live noise level of arg at both ends) count; each open window adds
nuisance terms for the free response the filters carry into it (appended to R when it
opens, eliminated by a Schur complement when it closes; thetahat keeps its value), and a
window of fewer than ``relay_min_pieces`` pieces is dropped (the state at its opening
restored).  Without a relay, or with no measurable noise level, the step is the plain one
above, bit for bit.

Start-up transient (``transient_skip``): the model's filters start at p(t0) = 0, right
only for a plant at rest; least squares without forgetting would keep the free response
of a wrong start in R for good, so the data of the first ``transient_skip`` time
constants of the slowest filter (model filters and chi) after a start are left out and
the estimates held (:meth:`RLSLaw.hold`).

Bias compensation (``bias_compensation``, :mod:`.biascomp`): the recursion runs on
theta_LS; the law reports theta_BC = theta_LS + (R - N)^-1 (N theta_LS - c), with N and c
the information white measurement noise adds (from the live noise level of every signal
and the regression's impulse response).

Uncertainty: Cov(thetahat) = R^-1 M R^-1 with M the forgetting-weighted sum of g_k g_k^T,
g_k = int_block psi (y - psi^T thetahat) over consecutive blocks of ``std_block``
seconds (batch means: valid for residuals correlated over less than a block, and for
noise in the regressors too).  :meth:`RLSLaw.covariance` computes it from the state.
A model file that does not set ``std_block`` or ``power_window`` gets 0.1 and 0.4 of its
excitation window (:data:`..models.TIME_OPTIONS`); the leakage box is off by default.
"""

from typing import Optional, Tuple

import numba
import numpy as np

from .base import boolean, Law, number, Option, POSITIVE, register
from .biascomp import correction, noise_response, prepare, STATUS
from .linalg import cholesky_solve
from .noiselevel import NOISE_SIZE, noise_update
from .relaywindows import eliminate, gather, nuisance, scatter, threshold
from .robust import column_power, dead_zone, leakage, project, ROBUST_OPTIONS, robust_params
from ..filters import foh_coefficients

MIN_BLOCKS = 4.0
"""Fewer batch-mean blocks than this (effective count) give no covariance."""


@numba.njit(cache=True)
def rls_piece(h, pa, pb, za, zb, xa, xb, last, v, ls, lp, adapt):
    """
    Advance the RLS law over one piece (see module docstring).

    State ``ls``: :meth:`RLSLaw.state_layout`.  Parameters ``lp`` = [chi (m), lambda, 1/P0,
    power_window, warmup, std_block, sigma_mode, sigma, dead_zone, theta_ref (n),
    box_lo (n), box_hi (n), proj_lo (n), proj_hi (n)] (:func:`.robust.robust_params`),
    then the relay windows' part (:meth:`RLSLaw.params`).  ``xa``/``xb``: the switching
    arguments at the piece's ends; ``last``: the piece ends at the sample; ``v``: the
    sample's measured values (bias compensation, :mod:`.biascomp`).  The recursion runs on
    theta_LS (state ``theta_ls``); the first n entries get theta_LS + delta at the end.
    """
    m = pa.shape[0]
    n = pa.shape[1]
    zh = n
    pz = zh + m
    ps = pz + m
    rr = ps + m * n
    br = rr + n * n
    bv = br + n * n
    mm = bv + n
    bt = mm + n * n
    nb = bt + 1
    sp = nb + 1
    sz = sp + n
    wo = sz + m
    co = wo + 1
    q = m
    lam = lp[q]
    r0 = lp[q + 1]
    tau = lp[q + 2]
    warm = lp[q + 3]
    blk = lp[q + 4]
    smode = int(lp[q + 5])
    sigma = lp[q + 6]
    dz = lp[q + 7]
    ref = q + 8
    blo = ref + n
    bhi = blo + n
    plo = bhi + n
    phi_ = plo + n
    # Relay windows (module relaywindows): parameters and state offsets.
    wp = phi_ + n
    won = lp[wp] > 0.5
    nsw = int(lp[wp + 4])
    nk = int(lp[wp + 5])
    sgn = wp + 7
    koff = sgn + m * nsw
    kcnt = koff + m
    poles = lp[kcnt + m:kcnt + m + nk]
    powers = lp[kcnt + m + nk:kcnt + m + 2 * nk]
    nz = co + 1
    wopen = nz + nsw * NOISE_SIZE
    wtau = wopen + m
    wcount = wtau + m
    wlate = wcount + m
    cc = wlate + m
    rtc = cc + nk
    rcc = rtc + n * nk
    snon = rcc + nk * nk
    # Bias compensation (module biascomp): parameters and state offsets.
    bp = kcnt + m + 2 * nk
    nsig = int(lp[bp + 2])
    tl = snon + 2 + n + n * n + n * nk + nk * nk + nk
    dl = tl + n
    nzs = dl + n
    bcnt = nzs + nsig * NOISE_SIZE
    iv = bcnt + 1
    bst = iv + 1
    r0o = bst + 1
    for i in range(n):
        ls[i] = ls[tl + i]
    ls[iv] += h
    live = adapt and ls[co] >= warm
    # Filters of z and phi at chi_o, exact for inputs linear over the piece.
    psa = np.empty((m, n))
    psb = np.empty((m, n))
    ya = np.empty(m)
    yb = np.empty(m)
    for o in range(m):
        c = lp[o]
        e_, c0, c1 = foh_coefficients(c, h)
        pza = ls[pz + o]
        pzb = e_ * pza + c0 * za[o] + c1 * zb[o]
        ls[pz + o] = pzb
        ya[o] = za[o] - c * pza
        yb[o] = zb[o] - c * pzb
        for i in range(n):
            a = ls[ps + o * n + i]
            b = e_ * a + c0 * pa[o, i] + c1 * pb[o, i]
            psa[o, i] = a
            psb[o, i] = b
            ls[ps + o * n + i] = b
    # Running powers (trapezoidal EWMA over power_window): psi for leakage, z for dead zone.
    lw = np.exp(-h / tau)
    ls[wo] = lw * ls[wo] + 0.5 * h * (lw + 1.0)
    for i in range(n):
        qa = column_power(psa, i)
        qb = column_power(psb, i)
        ls[sp + i] = lw * ls[sp + i] + 0.5 * h * (lw * qa + qb)
    for o in range(m):
        ls[sz + o] = lw * ls[sz + o] + 0.5 * h * (lw * za[o] * za[o] + zb[o] * zb[o])
    ls[co] += h
    if live and ls[r0o] < 0.0:
        # The segment's first live piece (R0 still unset, < 0): the prior in units of the
        # regressors' power.
        for i in range(n):
            pw = ls[sp + i] / ls[wo] if ls[wo] > 0.0 and warm > 0.0 else 0.0
            ls[r0o + i] = r0 * pw if pw > 0.0 else r0
            for k in range(n):
                ls[rr + i * n + k] = ls[r0o + i] if i == k else 0.0
    # Window weights ww (1: the equation's piece counts) and the nuisance dimension (all
    # nuisance terms while a window is open; none otherwise: closed blocks are inert).
    ww = np.ones(m)
    dn = 0
    if won and nk > 0:
        windows(xa, xb, ls, lp, n, m, nsw, nk, sgn, koff, kcnt, wp, nz, wopen, wtau, wcount,
                wlate, cc, rr, rtc, rcc, snon, r0, live, ww)
        for o in range(m):
            if ls[wopen + o] > 0.5:
                dn = nk
        if last:
            noise_update(xb, ls, nz, nsw, ls[iv])
    elif nk > 0:
        for o in range(m):      # windows switched off at run time: close what is open
            if ls[wopen + o] > 0.5:
                close(o, ls, lp, n, m, nk, koff, kcnt, wopen, wcount, wlate, cc, rr, rtc,
                      rcc, snon, r0, 0.0)
    th = ls[:n]
    if live:
        d = n + dn
        ee = np.exp(-lam * h)
        if dn > 0:
            a = gather(ls, rr, rtc, rcc, n, nk)
            for i in range(d):
                for k in range(d):
                    a[i, k] = ee * a[i, k]
        else:
            a = np.empty((n, n))
            for i in range(n):
                for k in range(n):
                    a[i, k] = ee * ls[rr + i * n + k]
        for i in range(d):
            a[i, i] += (1.0 - ee) * (abs(ls[r0o + i]) if i < n else r0)
        g = np.zeros(d)
        va = np.zeros(d)
        vb = np.zeros(d)
        xs = np.empty(d)
        for i in range(n):
            xs[i] = th[i]
        for j in range(dn):
            xs[n + j] = ls[cc + j]
        for o in range(m):
            if ww[o] == 0.0:
                continue
            for i in range(n):
                va[i] = psa[o, i]
                vb[i] = psb[o, i]
            if dn > 0:
                for j in range(nk):
                    va[n + j] = 0.0
                    vb[n + j] = 0.0
                if ls[wopen + o] > 0.5:
                    t0 = ls[wtau + o]
                    j0 = int(lp[koff + o])
                    kn = int(lp[kcnt + o])
                    nuisance(t0, poles, powers, j0, kn, va, n + j0)
                    nuisance(t0 + h, poles, powers, j0, kn, vb, n + j0)
            d_ = dz * np.sqrt(ls[sz + o] / ls[wo]) if dz > 0.0 else 0.0
            ra = ya[o]
            rb = yb[o]
            for i in range(d):
                ra -= va[i] * xs[i]
                rb -= vb[i] * xs[i]
            wa = 1.0
            wb = 1.0
            if d_ > 0.0:
                da = dead_zone(ra, d_)
                db = dead_zone(rb, d_)
                wa = da / ra if ra != 0.0 else 0.0
                wb = db / rb if rb != 0.0 else 0.0
                ra = da
                rb = db
            fa = 0.5 * h * ee * wa
            fb = 0.5 * h * wb
            for i in range(d):
                if va[i] == 0.0 and vb[i] == 0.0:
                    continue            # a regressor the equation does not have: adds 0
                g[i] += 0.5 * h * (ee * va[i] * ra + vb[i] * rb)
                for k in range(d):
                    a[i, k] += fa * va[i] * va[k] + fb * vb[i] * vb[k]
        if smode > 0:
            for i in range(n):
                s = leakage(th[i], lp[blo + i], lp[bhi + i], smode, sigma)
                if s > 0.0:
                    w = s * ls[sp + i] / ls[wo] * h
                    a[i, i] += w
                    g[i] -= w * (th[i] - lp[ref + i])
        ls[bcnt] *= ee
        if last:
            ls[bcnt] += 1.0
        if dn > 0:
            scatter(a, ls, rr, rtc, rcc, n, nk)
        else:
            for i in range(n):
                for k in range(n):
                    ls[rr + i * n + k] = a[i, k]
        if cholesky_solve(a, g, d):
            for i in range(n):
                ls[i] = th[i] + g[i]
            for j in range(dn):
                ls[cc + j] += g[n + j]
        project(ls, n, lp[plo:plo + n], lp[phi_:phi_ + n])
        # Batch means for the covariance: block integrals of psi psi^T and psi y (y less
        # the nuisance response of an open window; pieces outside windows left out).
        e2 = ee * ee
        for i in range(n * n):
            ls[mm + i] *= e2
        ls[nb] *= e2
        for o in range(m):
            if ww[o] == 0.0:
                continue
            ca = 0.0
            cb = 0.0
            if dn > 0 and ls[wopen + o] > 0.5:
                t0 = ls[wtau + o]
                j0 = int(lp[koff + o])
                kn = int(lp[kcnt + o])
                nuisance(t0, poles, powers, j0, kn, va, n + j0)
                nuisance(t0 + h, poles, powers, j0, kn, vb, n + j0)
                for j in range(kn):
                    ca += va[n + j0 + j] * ls[cc + j0 + j]
                    cb += vb[n + j0 + j] * ls[cc + j0 + j]
            for i in range(n):
                ls[bv + i] += 0.5 * h * (psa[o, i] * (ya[o] - ca) + psb[o, i] * (yb[o] - cb))
                for k in range(n):
                    ls[br + i * n + k] += 0.5 * h * (psa[o, i] * psa[o, k]
                                                     + psb[o, i] * psb[o, k])
        ls[bt] += h
        if ls[bt] >= blk:
            gk = np.empty(n)
            for i in range(n):
                acc = ls[bv + i]
                for k in range(n):
                    acc -= ls[br + i * n + k] * ls[k]
                gk[i] = acc
            for i in range(n):
                for k in range(n):
                    ls[mm + i * n + k] += gk[i] * gk[k]
                    ls[br + i * n + k] = 0.0
                ls[bv + i] = 0.0
            ls[nb] += 1.0
            ls[bt] = 0.0
    if won and nk > 0:
        for o in range(m):
            if ls[wopen + o] > 0.5:
                ls[wtau + o] += h
                ls[wcount + o] += 1.0
    for i in range(n):
        ls[tl + i] = ls[i]
    if last:
        if lp[bp] > 0.5:
            noise_update(v, ls, nzs, nsig, ls[iv])
        ls[iv] = 0.0
        if live:
            correction(ls, lp, bp, n, rr, nzs, bcnt, dl, bst, dn > 0, dz > 0.0)
    for i in range(n):
        ls[i] = ls[tl + i] + ls[dl + i]
    project(ls, n, lp[plo:plo + n], lp[phi_:phi_ + n])
    for o in range(m):
        acc = lp[o] * ls[pz + o]
        for i in range(n):
            acc += ls[i] * psb[o, i]
        ls[zh + o] = acc


@numba.njit(cache=True)
def windows(xa, xb, ls, lp, n, m, nsw, nk, sgn, koff, kcnt, wp, nz, wopen, wtau, wcount,
            wlate, cc, rr, rtc, rcc, snon, r0, live, ww):
    """
    Open and close the clean windows of this piece; set ww[o] = 0 outside a window.

    A relay equation whose switching arguments are all noise-free (or whose noise level
    is not known yet) keeps weight 1 and no window.  Closing a window eliminates its
    nuisance terms (Schur complement); a window of fewer than ``relay_min_pieces`` pieces
    is dropped instead: the state at its opening is restored (snapshot).
    """
    band = lp[wp + 1]
    floor = lp[wp + 2]
    minp = lp[wp + 3]
    snap = snon + 2
    for o in range(m):
        kn = int(lp[kcnt + o])
        if kn == 0:
            continue
        active = False
        inside = True
        for k in range(nsw):
            if lp[sgn + o * nsw + k] < 0.5:
                continue
            thr = threshold(ls, nz, k, band, floor)
            if thr < 0.0:
                active = False
                inside = False
                break
            if thr > 0.0:
                active = True
                if not (abs(xa[k]) >= thr and abs(xb[k]) >= thr and xa[k] * xb[k] > 0.0):
                    inside = False
        inside = inside and active and live
        if ls[wopen + o] > 0.5 and not inside:
            close(o, ls, lp, n, m, nk, koff, kcnt, wopen, wcount, wlate, cc, rr, rtc, rcc,
                  snon, r0, minp)
        if inside and ls[wopen + o] < 0.5:
            ls[wopen + o] = 1.0
            ls[wtau + o] = 0.0
            ls[wcount + o] = 0.0
            if ls[snon] < 0.5:
                ls[snon] = 1.0
                ls[snon + 1] = float(o)
                size = n + n * n + n * nk + nk * nk + nk
                for i in range(n):
                    ls[snap + i] = ls[i]
                for i in range(n * n):
                    ls[snap + n + i] = ls[rr + i]
                for i in range(n * nk + nk * nk):
                    ls[snap + n + n * n + i] = ls[rtc + i]
                for i in range(nk):
                    ls[snap + size - nk + i] = ls[cc + i]
            else:
                ls[wlate + o] = 1.0
        if active and live and ls[wopen + o] < 0.5:
            ww[o] = 0.0


@numba.njit(cache=True)
def close(o, ls, lp, n, m, nk, koff, kcnt, wopen, wcount, wlate, cc, rr, rtc, rcc, snon, r0,
          minp):
    """Close the window of equation o: drop it if short (snapshot), else eliminate it."""
    snap = snon + 2
    own = ls[snon] > 0.5 and int(ls[snon + 1]) == o
    ls[wopen + o] = 0.0
    if own and ls[wcount + o] < minp:
        size = n + n * n + n * nk + nk * nk + nk
        for i in range(n):
            ls[i] = ls[snap + i]
        for i in range(n * n):
            ls[rr + i] = ls[snap + n + i]
        for i in range(n * nk + nk * nk):
            ls[rtc + i] = ls[snap + n + n * n + i]
        for i in range(nk):
            ls[cc + i] = ls[snap + size - nk + i]
        for o2 in range(m):
            if ls[wlate + o2] > 0.5:
                ls[wopen + o2] = 0.0    # opened after the snapshot: its block is reset too
            ls[wlate + o2] = 0.0
        ls[snon] = 0.0
        return
    if own:
        ls[snon] = 0.0
        for o2 in range(m):
            ls[wlate + o2] = 0.0
    j0 = int(lp[koff + o])
    kn = int(lp[kcnt + o])
    f = gather(ls, rr, rtc, rcc, n, nk)
    eliminate(f, n, j0, kn, r0)
    scatter(f, ls, rr, rtc, rcc, n, nk)
    for j in range(kn):
        ls[cc + j0 + j] = 0.0


@register
class RLSLaw(Law):
    """Recursive least squares with forgetting towards P0 on the filtered regression."""

    name = 'rls'
    step = rls_piece
    switching = True
    signals = True
    requires = ('scipy',)     # numba's np.linalg (the nuisance elimination) needs it
    options = (
        Option('forgetting', 0.0, number(0.0),
               'Forgetting rate lambda [1/s] (>= 0; memory about 1/lambda seconds; 0: '
               'none). A per-sample factor f at rate r is lambda = -r ln f.',
               float, (0.0, 1e12)),
        Option('initial_covariance', 1e8, number(0.0, strict=True),
               'Initial covariance P0 = initial_covariance I (> 0), also the bound the '
               'covariance returns to without excitation.', float, POSITIVE),
        Option('warmup', 0.0, number(0.0),
               'Estimates are held for this long after the first sample [s] (>= 0).',
               float, (0.0, 1e12)),
        Option('transient_skip', 8.0, number(0.0),
               'Hold the estimates (and leave the data out) for this many time constants of '
               "the slowest filter, the model's and chi, after a segment's first sample or "
               "a switch to rls: the filters' start-up transient (>= 0; the longer of this "
               'and warmup counts).', float, (0.0, 1e12)),
        Option('power_window', 20.0, number(0.0, strict=True),
               'Window of the running powers used by leakage and dead zone [s] (> 0).',
               float, POSITIVE),
        Option('std_block', 5.0, number(0.0, strict=True),
               'Block length of the batch means behind the standard deviations [s] (> 0; '
               'longer than the residual correlation time).', float, POSITIVE),
        Option('relay_windows', True, boolean,
               'Under measurement noise use only clean windows of a relay sign(arg), with '
               'nuisance terms per window (docs/laws.md); no effect on noise-free data.',
               bool),
        Option('relay_band', 3.0, number(0.0, strict=True),
               'A clean window needs |arg| >= relay_band x the noise level of arg (> 0).',
               float, POSITIVE),
        Option('relay_floor', 0.0, number(0.0),
               'A noise level at most relay_floor x the RMS of arg counts as noise-free: no '
               'windows (>= 0; 0: windows on any measured level).', float, (0.0, 1e12)),
        Option('relay_min_pieces', 4.0, number(1.0),
               'A clean window of fewer pieces than this is dropped (>= 1).', float,
               (1.0, 1e12)),
        Option('bias_compensation', True, boolean,
               'Remove the bias white measurement noise causes (bias-compensated least '
               'squares from the live noise level of each signal, docs/laws.md); '
               'negligible on noise-free data.', bool),
        Option('bias_limit', 0.5, number(0.0, strict=True, high=1.0),
               'Apply the compensation only while lambda_max(R^-1 N) is below this (> 0, '
               'at most 1): the noise information N must be small against R.', float,
               (0.0, 1.0)),
    ) + ROBUST_OPTIONS

    _relays = None
    _nsig = 0
    _poles: Tuple[float, ...] = ()
    _response = None

    def bind_filters(self, poles: Tuple[float, ...]) -> None:
        """Take the poles mu of the model's filters (the start-up transient they carry)."""
        self._poles = tuple(float(p) for p in poles)

    def _slowest(self) -> float:
        """Return the smallest pole of the regression: the model's filters and chi."""
        return min(self._poles + tuple(float(c) for c in self.chi))

    def hold(self) -> float:
        """Return how long estimates are held after a start [s]: warmup or the transient."""
        return max(float(self.opts['warmup']),
                   float(self.opts['transient_skip']) / self._slowest())

    def bind_signals(self, count: int) -> None:
        """Take the number of measured signals (the noise estimators of the compensation)."""
        self._nsig = int(count)

    def bind_interval(self, h: Optional[float], kernel: object) -> None:
        """Take the sample interval h (None: not known yet) and compute the noise response."""
        if h is None or not self.opts['bias_compensation']:
            self._response = None
            if self.opts['bias_compensation']:
                prepare(kernel)
        else:
            self._response = noise_response(kernel, tuple(float(c) for c in self.chi),
                                            float(h), self._slowest())

    def set_estimates(self, state: np.ndarray, theta: np.ndarray) -> None:
        """Replace thetahat: theta_LS too, and no correction until the next sample."""
        super().set_estimates(state, theta)
        tl = self._offset('theta_ls')
        state[tl:tl + self.n] = theta
        state[tl + self.n:tl + 2 * self.n] = 0.0

    def bind_relays(self, relays: object) -> None:
        """Take the model's relays (:func:`..relays.relays`): the equations with windows."""
        self._relays = relays

    def _relay_sizes(self) -> Tuple[int, int]:
        """Return (switching arguments with an estimator, nuisance terms); (0, 0): none."""
        r = self._relays
        if r is None or r.count == 0:
            return 0, 0
        return int(r.signs.shape[1]), int(r.count)

    def state_layout(self) -> Tuple[Tuple[str, int], ...]:
        """Return the parts of the state (module docstring of :func:`rls_piece`)."""
        n, m = self.n, self.m
        return (('theta', n), ('zhat', m), ('p_z', m), ('psi', m * n), ('R', n * n),
                ('R_blk', n * n), ('r_blk', n), ('M', n * n), ('t_blk', 1), ('blocks', 1),
                ('S_psi', n), ('S_z', m), ('W', 1), ('clock', 1)) + self._window_layout()

    def _window_layout(self) -> Tuple[Tuple[str, int], ...]:
        """Return the relay windows' parts of the state (:mod:`.relaywindows`)."""
        n, m = self.n, self.m
        s, k = self._relay_sizes()
        return (('noise', s * NOISE_SIZE), ('window_open', m), ('window_tau', m),
                ('window_pieces', m), ('window_late', m), ('c', k), ('R_tc', n * k),
                ('R_cc', k * k), ('snapshot_on', 1), ('snapshot_owner', 1),
                ('snapshot', n + n * n + n * k + k * k + k), ('theta_ls', n), ('delta', n),
                ('signal_noise', self._nsig * NOISE_SIZE), ('noise_count', 1),
                ('interval', 1), ('bias_status', 1), ('R0', n))

    def _offset(self, part: str) -> int:
        """Return the offset of a part of the state."""
        off = 0
        for name, size in self.state_layout():
            if name == part:
                return off
            off += size
        raise KeyError(part)

    def new_state(self, zhat0: np.ndarray, theta0: np.ndarray) -> np.ndarray:
        """Return a fresh state: p_z = zhat0 / chi (no transient), psi = 0, R = I / P0."""
        s = super().new_state(zhat0, theta0)
        n, m = self.n, self.m
        s[n + m:n + 2 * m] = np.asarray(zhat0, dtype=float) / self.chi
        rr = n + 2 * m + m * n
        s[rr:rr + n * n] = (np.eye(n) / self.opts['initial_covariance']).reshape(-1)
        _, k = self._relay_sizes()
        rcc = self._offset('R_cc')
        s[rcc:rcc + k * k] = (np.eye(k) / self.opts['initial_covariance']).reshape(-1)
        tl = self._offset('theta_ls')
        s[tl:tl + n] = theta0
        # Until its first live sample the compensation waits (hold, noise levels).
        s[self._offset('bias_status')] = 2.0 if self.opts['bias_compensation'] else 0.0
        r0 = self._offset('R0')
        s[r0:r0 + n] = -1.0 / self.opts['initial_covariance']     # < 0: not set yet
        return s

    def params(self) -> np.ndarray:
        """Return the parameter array :func:`rls_piece` reads."""
        o = self.opts
        head = [float(o['forgetting']), 1.0 / float(o['initial_covariance']),
                float(o['power_window']), self.hold(), float(o['std_block'])]
        return np.concatenate([self.chi, head,
                               robust_params(o, self.theta_ref, self.lower, self.upper),
                               self._window_params(), self._bias_params()])

    def _bias_params(self) -> np.ndarray:
        """Return [on, bias_limit, S, bound, A (S n n), a (S n)] (:func:`.biascomp.correction`)."""
        n, s = self.n, self._nsig
        r = self._response
        head = [float(self.opts['bias_compensation']), float(self.opts['bias_limit']),
                float(s), 0.0 if r is None else 1.0]
        if r is None:
            return np.concatenate([head, np.zeros(s * n * n + s * n)])
        return np.concatenate([head, r.a.reshape(-1), r.c.reshape(-1)])

    def bias_status(self, state: np.ndarray) -> str:
        """Return what the bias compensation did at the last sample (:data:`.biascomp.STATUS`)."""
        return STATUS[int(state[self._offset('bias_status')])]

    def _window_params(self) -> np.ndarray:
        """
        Return the relay windows' parameters.

        [on, band, floor, min pieces, switching arguments S, nuisance terms K, block,
        signs (m, S), term offset (m), term count (m), poles (K), powers (K)].
        """
        o = self.opts
        s, k = self._relay_sizes()
        head = [float(o['relay_windows']) if k else 0.0, float(o['relay_band']),
                float(o['relay_floor']), float(o['relay_min_pieces']), float(s), float(k),
                0.0]
        if not k:
            return np.array(head + [0.0] * (2 * self.m))
        r = self._relays
        counts = np.array([len(t) for t in r.terms], dtype=float)
        offsets = np.concatenate([[0.0], np.cumsum(counts)[:-1]])
        poles = [p for t in r.terms for p, _ in t]
        powers = [float(j) for t in r.terms for _, j in t]
        return np.concatenate([head, r.signs.astype(float).reshape(-1), offsets, counts,
                               poles, powers])

    def covariance(self, state: np.ndarray) -> Optional[np.ndarray]:
        """Return R^-1 M R^-1 (module docstring), None before MIN_BLOCKS blocks."""
        n, m = self.n, self.m
        rr = n + 2 * m + m * n
        mm = rr + 2 * n * n + n
        if state[mm + n * n + 1] < MIN_BLOCKS:
            return None
        r = state[rr:rr + n * n].reshape(n, n)
        _, k = self._relay_sizes()
        try:
            if k:
                # An open window: the information on theta is the Schur complement.
                rtc = self._offset('R_tc')
                rcc = self._offset('R_cc')
                tc = state[rtc:rtc + n * k].reshape(n, k)
                r = r - tc @ np.linalg.solve(state[rcc:rcc + k * k].reshape(k, k), tc.T)
            ri = np.linalg.inv(r)
        except np.linalg.LinAlgError:
            return None
        return ri @ state[mm:mm + n * n].reshape(n, n) @ ri
