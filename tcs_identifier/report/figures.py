# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Plotting functions for the paper's figures: plain numpy arrays in, a matplotlib Figure out.

Every function takes arrays (no identifier, no file) and returns a
:class:`matplotlib.figure.Figure` built without pyplot, so it draws headless (Agg) in a
script and shows inline in a notebook (``display(fig)``); :func:`save` writes it.  Long
series are thinned with :func:`decimate` (a min/max envelope per bucket, so oscillations
and spikes keep their extent), dense scatters are rasterized, so a 100k-sample run draws
in about a second per figure.  Figure sizes are fixed (:data:`WIDTH` inches at
:data:`DPI`): a figure's pixel size is :func:`pixel_size`.

The figures follow the paper's (section 3): parameter adaptation (Figs 2, 3, 6, 9-11),
prediction errors (Fig. 4), structures with their secants (18) (Figs 1, 5), phase
portraits (Fig. 7), the density diagram (Fig. 8), the adjustment loop (Fig. 12), the
Lyapunov functions against the comparison-system bound of Theorems 4/5 (24), (27), and
the excitation of the regressors (the windowed Gram test standing in for condition (8)).
"""

from __future__ import annotations

import math
from typing import Mapping, Optional, Sequence, Tuple

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Patch
import numpy as np

WIDTH = 10.0          # inches
DPI = 100             # pixels per inch: figures are WIDTH * DPI = 1000 px wide
ROW = 2.0             # inches per row of panels
POINTS = 2000         # buckets of the min/max envelope of long series
SCATTER = 20000       # at most this many points in a scatter
LOOP_POINTS = 4000    # points per adjustment-loop trajectory

UNIDENTIFIABLE = '#d62728'
#: Shading of the excitation scale (core/identifiability.LEVELS): not excited, weakly
#: excited (the same red, paler), excited (no shading).
EXCITATION_SHADES = ((UNIDENTIFIABLE, 0.18, 'not excited (not identifiable)'),
                     (UNIDENTIFIABLE, 0.06, 'weakly excited (not identifiable yet)'))
UNSETTLED = '#ff7f0e'
WARMUP = '#7f7f7f'
TRUTH = 'k'

Array = np.ndarray


def decimate(t: Array, y: Array, points: int = POINTS) -> Tuple[Array, Array]:
    """
    Thin a long series to about ``2 * points`` samples, keeping each bucket's min and max.

    ``y`` is (K,) or (K, n); for 2-D ``y`` the kept indices are the union over columns.
    NaN values are kept where a whole bucket is NaN (a gap stays a gap).
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    k = t.shape[0]
    if k <= 2 * points:
        return t, y
    size = int(math.ceil(k / points))
    m = (k // size) * size
    cols = y.reshape(k, -1)
    base = np.arange(0, m, size)
    keep = [base, np.arange(m, k), [k - 1]]
    for c in range(cols.shape[1]):
        block = cols[:m, c].reshape(-1, size)
        nan = np.isnan(block)
        keep.append(base + np.argmin(np.where(nan, np.inf, block), axis=1))
        keep.append(base + np.argmax(np.where(nan, -np.inf, block), axis=1))
    idx = np.unique(np.concatenate(keep).astype(np.int64))
    return t[idx], y[idx]


def envelope(t: Array, y: Array, points: int = POINTS) -> Tuple[Array, Array]:
    """Return the maximum of ``y`` per bucket of about len(t) / points samples (at its end)."""
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    k = t.shape[0]
    if k <= points:
        return t, y
    size = int(math.ceil(k / points))
    m = (k // size) * size
    top = np.max(np.where(np.isnan(y[:m]), -np.inf, y[:m]).reshape(-1, size), axis=1)
    tt = t[size - 1:m:size]
    if m < k:
        top = np.append(top, np.nanmax(y[m:]))
        tt = np.append(tt, t[-1])
    return tt, top


def _every(n: int, most: int) -> slice:
    return slice(None, None, max(1, int(math.ceil(n / most))))


def intervals(t: Array, mask: Array) -> list:
    """
    Return [(start, end), ...] of the runs where ``mask`` is True.

    ``mask[j]`` is a judgement made at ``t[j]`` about the data up to it, so it covers
    (t[j-1], t[j]]; the first covers [t[0], t[0]].
    """
    t = np.asarray(t, dtype=float)
    mask = np.asarray(mask, dtype=bool)
    out = []
    j = 0
    n = t.shape[0]
    while j < n:
        if not mask[j]:
            j += 1
            continue
        start = t[j - 1] if j > 0 else t[0]
        while j < n and mask[j]:
            j += 1
        out.append((float(start), float(t[j - 1])))
    return out


def _limits(values: Array, extra: Sequence[float] = ()) -> Optional[Tuple[float, float]]:
    """Robust y-limits: the 0.5-99.5 % range of finite values, widened to ``extra``."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    pts = [x for x in extra if x is not None and math.isfinite(x)]
    if not v.size and not pts:
        return None
    lo, hi = (np.percentile(v, [0.5, 99.5]) if v.size else (pts[0], pts[0]))
    lo, hi = min([lo] + pts), max([hi] + pts)
    pad = 0.08 * (hi - lo) if hi > lo else max(abs(hi) * 0.1, 1e-6)
    return float(lo - pad), float(hi + pad)


def _focus(t: Array, values: Array, extra: Sequence[float] = (),
           skip: Optional[float] = None) -> Optional[Tuple[float, float]]:
    """
    Return y-limits for an estimate: its robust range after the first ``skip`` seconds.

    The start-up transient (the first excitation window, or the first 10 % of the run)
    may be orders of magnitude larger than everything after it; it is left out of the
    range, so the approach to the end value stays readable.  ``extra`` (the truth, the
    end value) is always inside.
    """
    v = np.asarray(values, dtype=float)
    skip = 0.1 * (t[-1] - t[0]) if skip is None else min(skip, 0.5 * (t[-1] - t[0]))
    late = v[t >= t[0] + skip]
    return _limits(late if np.isfinite(late).any() else v, list(extra) + [v[-1]])


def _final_text(value: float, true: Optional[float]) -> str:
    text = 'end: %.6g' % value
    if true is not None and math.isfinite(true):
        rel = (value - true) / true if true != 0 else value - true
        text += ', true %.6g (%s%+.3g %%)' % (true, '' if true != 0 else 'abs. ',
                                              100 * rel if true != 0 else rel)
    return text


def _label(name: str, unit: Optional[str]) -> str:
    return '%s [%s]' % (name, unit) if unit else name


def _figure(rows: int, cols: int = 1, height: Optional[float] = None,
            sharex: bool = True) -> Tuple[Figure, np.ndarray]:
    fig = Figure(figsize=(WIDTH, height or (1.0 + ROW * rows)), dpi=DPI,
                 layout='constrained')
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False)
    return fig, axes


def pixel_size(fig: Figure) -> Tuple[int, int]:
    """
    Return the (width, height) in pixels that :func:`save` writes for ``fig``.

    The Agg canvas's own figure (matplotlib 3.7 truncates 509.99999 px to 509, newer
    releases round it to 510).
    """
    return FigureCanvasAgg(fig).get_width_height()


def save(fig: Figure, path: str, fmt: str = 'png') -> Tuple[int, int]:
    """Write ``fig`` to ``path`` as 'png' or 'svg' at its own size; return its pixel size."""
    fig.savefig(path, format=fmt, dpi=fig.dpi)
    return pixel_size(fig)


def parameter_adaptation(t: Array, estimates: Array, names: Sequence[str], *,
                         truth: Optional[Sequence[Optional[float]]] = None,
                         std: Optional[Array] = None, std_t: Optional[Array] = None,
                         units: Optional[Sequence[Optional[str]]] = None,
                         checks: Optional[Array] = None,
                         unidentifiable: Optional[Array] = None,
                         levels: Optional[Array] = None,
                         unsettled: Optional[Sequence[bool]] = None,
                         settle_window: Optional[float] = None,
                         warmup: Optional[float] = None, unjudged: bool = False,
                         xlabel: str = 't [s]', title: str = '') -> Figure:
    """
    Estimates over time, one panel per parameter (Figs 2, 3, 6, 9-11).

    ``estimates`` is (K, n).  Optional: ``truth`` (n values or None: dashed line),
    ``std`` (K, n, or (J, n) at the instants ``std_t``: a +/- 2 std band around the
    estimate), ``units`` (n), ``checks`` (J,) instants with
    ``unidentifiable`` (J, n) True where the windowed Gram test found the parameter not
    excited (shaded red) or ``levels`` (J, n) the excitation scale (0 not excited: red,
    1 weakly excited: pale red, 2 excited: none; it replaces ``unidentifiable``),
    ``unsettled`` (n) True where the estimate moved more than 1 %
    over the last ``settle_window`` s (that window hatched orange), ``warmup`` s (the
    first excitation window, shaded grey: not judged yet); ``unjudged``: nothing says
    whether the data excited the parameters (a recorded history), hatched grey throughout.
    """
    est = np.asarray(estimates, dtype=float).reshape(len(t), -1)
    n = est.shape[1]
    fig, axes = _figure(n)
    td, ed = decimate(t, est)
    handles = {}
    for i, name in enumerate(names):
        ax = axes[i, 0]
        true = truth[i] if truth is not None else None
        if warmup:
            handles['warm'] = ax.axvspan(t[0], min(t[0] + warmup, t[-1]), color=WARMUP,
                                         alpha=0.15, lw=0,
                                         label='first excitation window (not judged yet)')
        if unjudged:
            handles['unj'] = ax.axvspan(t[0], t[-1], facecolor='none', edgecolor=WARMUP,
                                        hatch='\\\\', lw=0, alpha=0.5,
                                        label='identifiability not judged (no regressors)')
        if checks is not None and levels is not None:
            lev = np.asarray(levels)[:, i]
            for k, (color, alpha, label) in enumerate(EXCITATION_SHADES):
                for a, b in intervals(checks, lev == k):
                    handles['lev%d' % k] = ax.axvspan(a, b, color=color, alpha=alpha, lw=0,
                                                      label=label)
        elif checks is not None and unidentifiable is not None:
            for a, b in intervals(checks, np.asarray(unidentifiable)[:, i]):
                handles['unid'] = ax.axvspan(a, b, color=UNIDENTIFIABLE, alpha=0.15, lw=0,
                                             label='not identifiable (regressor not excited)')
        if unsettled is not None and unsettled[i] and settle_window:
            handles['unset'] = ax.axvspan(max(t[0], t[-1] - settle_window), t[-1],
                                          facecolor='none', edgecolor=UNSETTLED, hatch='//',
                                          lw=0, label='not settled (moved > 1 % in last window)')
        if std is not None:
            ts = t if std_t is None else np.asarray(std_t, dtype=float)
            s = np.asarray(std, dtype=float).reshape(len(ts), -1)[:, i]
            mid = est[:, i] if std_t is None else np.interp(ts, t, est[:, i])
            ts, band = decimate(ts, np.column_stack([mid - 2 * s, mid + 2 * s]))
            handles['std'] = ax.fill_between(ts, band[:, 0], band[:, 1], color='C0',
                                             alpha=0.2, lw=0, label='estimate +/- 2 std')
        handles['est'], = ax.plot(td, ed[:, i], color='C0', lw=1.2, label='estimate')
        if true is not None and math.isfinite(true):
            handles['true'] = ax.axhline(true, color=TRUTH, ls='--', lw=1.0,
                                         label='true value')
        lim = _focus(td, ed[:, i], [true] if true is not None else (), warmup)
        if lim:
            ax.set_ylim(*lim)
        ax.set_ylabel(_label(name, units[i] if units else None))
        ax.ticklabel_format(axis='y', useOffset=False)     # values, not offsets from them
        ax.text(0.99, 0.04, _final_text(est[-1, i], true), transform=ax.transAxes,
                ha='right', va='bottom', fontsize='small',
                bbox={'facecolor': 'white', 'alpha': 0.8, 'lw': 0})
        ax.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel(xlabel)
    axes[-1, 0].set_xlim(t[0], t[-1])
    order = [handles[k] for k in ('est', 'true', 'std', 'warm', 'unid', 'lev0', 'lev1',
                                  'unset', 'unj') if k in handles]
    fig.legend(handles=order, loc='outside lower center', ncol=min(4, len(order)),
               fontsize='small', frameon=False)
    if title:
        fig.suptitle(title)
    return fig


def prediction_errors(t: Array, errors: Array, names: Sequence[str], *,
                      log: bool = True, units: Optional[Sequence[Optional[str]]] = None,
                      tail: Optional[float] = None, xlabel: str = 't [s]',
                      title: str = '') -> Figure:
    """
    Prediction errors e_o = zhat_o - z_o over time, one row per equation (Fig. 4).

    With ``log`` a second column shows |e_o| on a log scale (where a converging error
    is readable over decades).  ``tail`` (s) marks the final stretch the RMS is taken over.
    """
    err = np.asarray(errors, dtype=float).reshape(len(t), -1)
    m = err.shape[1]
    fig, axes = _figure(m, 2 if log else 1)
    td, ed = decimate(t, err)
    for o, name in enumerate(names):
        ax = axes[o, 0]
        ax.plot(td, ed[:, o], color='C1', lw=0.8, label='e = zhat - z')
        ax.axhline(0.0, color='k', lw=0.5)
        ax.set_ylabel(_label('e (%s)' % name, units[o] if units else None))
        lim = _limits(ed[len(ed) // 10:, o])
        if lim:
            ax.set_ylim(*lim)
        ax.grid(True, alpha=0.3)
        if log:
            axl = axes[o, 1]
            tl, ml = envelope(t, np.abs(err[:, o]))
            axl.semilogy(tl, np.where(ml > 0, ml, np.nan), color='C1', lw=0.8,
                         label='|e| (upper envelope)')
            axl.set_ylabel('|e (%s)|' % name)
            axl.grid(True, which='both', alpha=0.3)
        if tail:
            for a in axes[o]:
                a.axvspan(t[-1] - tail, t[-1], color='C2', alpha=0.1, lw=0,
                          label='RMS window (table)')
    for a in axes[-1]:
        a.set_xlabel(xlabel)
        a.set_xlim(t[0], t[-1])
    axes[0, 0].legend(loc='upper right', fontsize='small')
    if log:
        axes[0, 1].legend(loc='upper right', fontsize='small')
    if title:
        fig.suptitle(title)
    return fig


def secants(pairs: Sequence[Mapping], *, verdict: Optional[str] = None,
            delta: Optional[float] = None, title: str = '') -> Figure:
    """
    Draw the structures S_(u,y) of the channels and their least-squares secant lines, eq 18.

    The paper's Figs 1 and 5.

    ``pairs``: one mapping per channel with ``u``, ``y`` (arrays), ``u_label``,
    ``y_label``, ``intercept`` a_xi0 and ``slope`` a_xi1.  The title carries the verdict
    of the slope test |a_xi1,1 - a_xi1,2| > delta (antisymmetric) of section 1.2.
    """
    fig, axes = _figure(1, len(pairs), height=4.5, sharex=False)
    for ax, pair in zip(axes[0], pairs):
        u = np.asarray(pair['u'], dtype=float)
        y = np.asarray(pair['y'], dtype=float)
        s = _every(u.shape[0], SCATTER)
        ax.scatter(u[s], y[s], s=1.5, color='C0', alpha=0.4, rasterized=True,
                   label='structure S (samples)')
        grid = np.linspace(np.nanmin(u), np.nanmax(u), 50)
        a0, a1 = float(pair['intercept']), float(pair['slope'])
        ax.plot(grid, a0 + a1 * grid, color='C3', lw=1.5,
                label='secant xi = %.3g + %.3g u' % (a0, a1))
        ax.set_xlabel(pair.get('u_label', 'u'))
        ax.set_ylabel(pair.get('y_label', 'y'))
        ax.legend(loc='best', fontsize='small')
        ax.grid(True, alpha=0.3)
    head = title or 'Structures and secants (18)'
    if verdict is not None:
        slopes = [float(p['slope']) for p in pairs]
        diff = abs(slopes[0] - slopes[1]) if len(slopes) == 2 else float('nan')
        head += ': |a_xi1 difference| = %.3g %s delta = %s -> %s' % (
            diff, '>' if delta is not None and diff > delta else '<=',
            '%g' % delta if delta is not None else '?', verdict)
    fig.suptitle(head)
    return fig


def phase_portraits(x: Sequence[Array], y: Array, x_labels: Sequence[str], y_label: str, *,
                    symbols: Optional[Sequence[str]] = None, title: str = '') -> Figure:
    """
    Phase portraits y(x_j), one panel per x_j (Fig. 7: x6(x2), x6(x1)).

    ``symbols`` (the y symbol, then one per x) name the panels, e.g. ['x6', 'x2', 'x1'].
    """
    fig, axes = _figure(1, len(x), height=4.5, sharex=False)
    y = np.asarray(y, dtype=float)
    s = _every(y.shape[0], 4 * SCATTER)
    for j, (ax, xj) in enumerate(zip(axes[0], x)):
        xj = np.asarray(xj, dtype=float)
        ax.plot(xj[s], y[s], color='C%d' % j, lw=0.4, rasterized=True)
        ax.set_xlabel(x_labels[j])
        ax.set_ylabel(y_label)
        if symbols:
            ax.set_title('(%d) %s(%s)' % (j + 1, symbols[0], symbols[j + 1]), fontsize='medium')
        ax.grid(True, alpha=0.3)
    if title:
        fig.suptitle(title)
    return fig


def density(a: Array, b: Array, c: Array, labels: Sequence[str], *, bins: int = 60,
            symbols: Optional[Sequence[str]] = None, title: str = '') -> Figure:
    """
    Joint influence of two signals a, b on a third c (Fig. 8).

    Left: the joint density of (a, b) (2-D histogram, share of samples per cell, log
    colour) with their correlation coefficient; right: the mean of c in each (a, b) cell,
    which shows over which ranges of a and b the output c moves.  ``labels`` are the axis
    labels of a, b, c; ``symbols`` their short names for the titles.
    """
    sym = list(symbols) if symbols else list(labels)
    a, b, c = (np.asarray(v, dtype=float) for v in (a, b, c))
    fig, axes = _figure(1, 2, height=4.8, sharex=False)
    ok = np.isfinite(a) & np.isfinite(b) & np.isfinite(c)
    a, b, c = a[ok], b[ok], c[ok]
    count, xe, ye = np.histogram2d(a, b, bins=bins)
    total, _, _ = np.histogram2d(a, b, bins=[xe, ye], weights=c)
    with np.errstate(all='ignore'):
        share = np.where(count > 0, count / max(count.sum(), 1), np.nan)
        mean = np.where(count > 0, total / count, np.nan)
        r = float(np.corrcoef(a, b)[0, 1]) if a.size > 1 else float('nan')
    from matplotlib.colors import LogNorm
    finite = share[np.isfinite(share)]
    norm = LogNorm(vmin=finite.min(), vmax=finite.max()) if finite.size else None
    im = axes[0, 0].pcolormesh(xe, ye, share.T, cmap='viridis', norm=norm, rasterized=True)
    fig.colorbar(im, ax=axes[0, 0], label='share of samples per cell')
    axes[0, 0].set_title('density of (%s, %s), correlation r = %.2f' % (sym[0], sym[1], r),
                         fontsize='medium')
    im2 = axes[0, 1].pcolormesh(xe, ye, mean.T, cmap='coolwarm', rasterized=True)
    fig.colorbar(im2, ax=axes[0, 1], label='mean of %s in cell' % labels[2])
    axes[0, 1].set_title('mean %s over (%s, %s): their joint influence'
                         % (sym[2], sym[0], sym[1]), fontsize='medium')
    for ax in axes[0]:
        ax.set_xlabel(labels[0])
        ax.set_ylabel(labels[1])
    if title:
        fig.suptitle(title)
    return fig


def settling_index(values: Array, fraction: float = 0.02) -> int:
    """Return the index from which ``values`` stays near its end value (``fraction`` of range)."""
    v = np.asarray(values, dtype=float)
    ok = np.isfinite(v)
    if not ok.any():
        return len(v) - 1
    span = np.nanmax(v) - np.nanmin(v)
    far = np.flatnonzero(~(np.abs(v - v[-1]) <= fraction * span)) if span > 0 else []
    return int(far[-1]) + 1 if len(far) else 0


def adjustment_loop(t: Array, errors: Array, estimates: Array, names: Sequence[str], *,
                    error_labels: Optional[Sequence[str]] = None,
                    flags: Optional[Sequence[Optional[str]]] = None,
                    title: str = '') -> Figure:
    """
    Draw the adjustment loops (Fig. 12): each estimate against its prediction error.

    The loop e' = -chi e + (thetahat - theta)^T phi, thetahat' = -Gamma e phi (eqs 20, 21)
    is drawn in its (e, thetahat_i) plane, coloured by time (within each panel's span), up
    to when the estimate has settled (within 2 % of its range from its end value, plus half
    that time again), so
    the approach to the equilibrium (e = 0, thetahat_i = its end value) is visible.
    ``errors`` and ``estimates`` are (K, n): column i is parameter i and the error of
    its equation.  ``flags[i]``, if given, marks panel i (e.g. 'not identifiable'): its
    background is tinted and the flag is in its title.
    """
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize
    t = np.asarray(t, dtype=float)
    est = np.asarray(estimates, dtype=float).reshape(len(t), -1)
    err = np.asarray(errors, dtype=float).reshape(len(t), -1)
    n = est.shape[1]
    cols = min(n, 3)
    rows = int(math.ceil(n / cols))
    fig, axes = _figure(rows, cols, height=1.0 + 3.0 * rows, sharex=False)
    ends = [min(len(t) - 1, int(1.5 * settling_index(est[:, i])) + 1) for i in range(n)]
    norm = Normalize(0.0, 1.0)
    for i, name in enumerate(names):
        ax = axes[i // cols, i % cols]
        k = ends[i] + 1
        s = _every(k, LOOP_POINTS)
        x, y, c = err[:k][s, i], est[:k][s, i], t[:k][s]
        c = (c - t[0]) / max(t[k - 1] - t[0], 1e-300)
        pts = np.column_stack([x, y])
        lc = LineCollection(np.stack([pts[:-1], pts[1:]], axis=1), cmap='viridis', norm=norm,
                            lw=0.8, rasterized=True)
        lc.set_array(c[:-1])
        ax.add_collection(lc)
        ax.plot(err[-1, i], est[-1, i], 'r*', ms=10, label='end of run')
        ax.set_xlabel(error_labels[i] if error_labels else 'e')
        ax.set_ylabel(name)
        flag = flags[i] if flags else None
        ax.set_title('t from %.4g to %.4g s%s' % (t[0], t[k - 1], ', ' + flag if flag else ''),
                     fontsize='small', color=UNIDENTIFIABLE if flag else 'k')
        if flag:
            ax.set_facecolor('#fbe9e9')
        for setter, v in ((ax.set_ylim, y), (ax.set_xlim, x)):
            lim = _limits(v)
            if lim:
                setter(*lim)
        ax.grid(True, alpha=0.3)
    axes[0, 0].legend(loc='best', fontsize='small')
    for j in range(n, rows * cols):
        axes[j // cols, j % cols].set_visible(False)
    from matplotlib.cm import ScalarMappable
    fig.colorbar(ScalarMappable(norm=norm, cmap='viridis'), ax=axes, shrink=0.8,
                 label='time within the span of each panel (0 = start, 1 = end)')
    if title:
        fig.suptitle(title)
    return fig


def _positive(values) -> Array:
    """Return ``values`` as floats with what a log axis cannot show (<= 0, inf) as NaN."""
    v = np.asarray(values, dtype=float)
    return np.where(np.isfinite(v) & (v > 0), v, np.nan)


def lyapunov(t: Array, actual: Mapping[str, Array], bound: Mapping[str, Array], *,
             bound_t: Optional[Array] = None, other: Optional[Mapping[str, Array]] = None,
             other_label: str = 'other reading',
             bound_label: str = 'bound (comparison system)', xlabel: str = 't [s]',
             title: str = '') -> Figure:
    """
    Lyapunov functions against the comparison-system bound (Theorems 4, 5; (24), (27)).

    ``actual`` maps a name (``V_e``, ``V_Delta``) to its values over ``t``; ``bound`` the
    same names to the bound s(t) over ``bound_t`` (default ``t``; dashed, ``bound_label``);
    ``other``, the same, is a second reading's bound (dotted, ``other_label``).  Log scale.
    """
    names = list(actual) or list(bound)
    fig, axes = _figure(len(names))
    bt = t if bound_t is None else bound_t
    for ax, name in zip(axes[:, 0], names):
        va = _positive(actual[name]) if name in actual else np.full(len(t), np.nan)
        vb = _positive(bound[name]) if name in bound else np.full(len(bt), np.nan)
        both = np.concatenate([va[np.isfinite(va)], vb[np.isfinite(vb)]])
        top = np.nanmax(va) * 1e4 if np.isfinite(va).any() else None
        if name in actual:
            ta, da = decimate(t, va)
            ax.semilogy(ta, da, color='C0', lw=0.9, label='%s(t) (actual)' % name)
        if both.size:
            hi = min(both.max(), top) * 3 if top is not None else both.max() * 3
            ax.set_ylim(max(both.min() / 3, hi * 1e-16), hi)
            if top is not None and np.nanmax(vb) > top:
                ax.text(0.01, 0.04, 'bound leaves the axis: grows to %.3g' % np.nanmax(vb),
                        transform=ax.transAxes, ha='left', va='bottom', color='C3',
                        fontsize='small')
        if name in bound:
            if np.isfinite(vb).any():
                tb, db = decimate(bt, vb)
                ax.semilogy(tb, db, color='C3', ls='--', lw=1.2, label=bound_label)
            else:
                ax.text(0.5, 0.5, 'bound infinite or undefined over the whole span (the '
                        'comparison system grows: no bound)', transform=ax.transAxes,
                        ha='center', va='center', color='C3')
        if other is not None and name in other:
            vo = _positive(other[name])
            if np.isfinite(vo).any():
                to, do = decimate(bt, vo)
                ax.semilogy(to, do, color='0.4', ls=':', lw=1.2, label=other_label)
        ax.set_ylabel(name)
        ax.grid(True, which='both', alpha=0.3)
        ax.legend(loc='upper right', fontsize='small')
    axes[-1, 0].set_xlabel(xlabel)
    if title:
        fig.suptitle(title)
    return fig


def excitation(t: Array, relative: Array, threshold: float, *, window: Optional[float] = None,
               unidentifiable: Optional[Array] = None, names: Sequence[str] = (),
               levels: Optional[Array] = None, weak_threshold: Optional[Array] = None,
               xlabel: str = 't [s]', title: str = '') -> Figure:
    """
    Excitation of the regressors over time: eigenvalues of the windowed Gram matrix.

    ``relative`` (J, r): eigenvalues of the unit-diagonal Gram matrix over the last
    ``window`` s, divided by the largest, at the instants ``t``; the smallest is drawn
    bold against ``threshold`` (below it a direction is not excited).  With
    ``unidentifiable`` (J, n) a second panel shows which parameters were judged not
    identifiable when; with ``levels`` (J, n, the excitation scale) it shows not excited
    and weakly excited in two shades, and ``weak_threshold`` (J,) is drawn as the lower
    line of the scale.
    """
    rel = np.asarray(relative, dtype=float).reshape(len(t), -1)
    two = unidentifiable is not None and len(names) > 0
    if two:
        fig = Figure(figsize=(WIDTH, 4.5 + 0.3 * len(names)), dpi=DPI, layout='constrained')
        axes = fig.subplots(2, 1, sharex=True, squeeze=False,
                            gridspec_kw={'height_ratios': [3.5, 0.5 + 0.3 * len(names)]})
    else:
        fig, axes = _figure(1, height=4.5)
    ax = axes[0, 0]
    pos = rel[rel > 0]
    floor = max(1e-18, min(threshold * 1e-3, pos.min() / 10 if pos.size else 1.0))
    r = np.where(rel > floor, rel, floor)
    for k in range(1, r.shape[1]):
        ax.semilogy(t, r[:, k], color='C0', lw=0.6, alpha=0.45,
                    label='other relative eigenvalues' if k == 1 else None)
    ax.semilogy(t, r[:, 0], color='C0', lw=1.8, label='smallest relative eigenvalue')
    ax.axhline(threshold, color='C3', ls='--', lw=1.2, label='threshold %g' % threshold)
    ax.axhspan(floor, threshold, color='C3', alpha=0.07, lw=0)
    if weak_threshold is not None and np.isfinite(weak_threshold).any():
        ax.semilogy(t, np.where(np.isfinite(weak_threshold), weak_threshold, np.nan),
                    color='C3', ls=':', lw=1.2,
                    label='weakly excited above (threshold x window / data seen)')
    ax.set_ylim(floor / 2, 2.0)
    ax.set_ylabel('eigenvalue / largest')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(loc='center right', fontsize='small')
    if window:
        ax.set_title('windowed Gram matrix over the last %g s (unit diagonal)' % window,
                     fontsize='medium')
    if two:
        ax2 = axes[1, 0]
        mask = np.asarray(unidentifiable, dtype=bool)
        lev = (np.asarray(levels) if levels is not None
               else np.where(mask, 0, 2))
        for i in range(len(names)):
            for k, (color, alpha, _) in enumerate(EXCITATION_SHADES):
                for a, b in intervals(t, lev[:, i] == k):
                    ax2.broken_barh([(a, max(b - a, 1e-9))], (i - 0.4, 0.8),
                                    color=color, alpha=min(1.0, 3.3 * alpha))
        if not mask.any():
            ax2.text(0.5, 0.5, 'every parameter identifiable at every check',
                     transform=ax2.transAxes, ha='center', va='center', color='C2')
        ax2.set_yticks(range(len(names)), names)
        ax2.set_ylim(-0.6, len(names) - 0.4)
        ax2.invert_yaxis()
        ax2.grid(True, axis='x', alpha=0.3)
        ax2.legend(handles=[Patch(color=c, alpha=min(1.0, 3.3 * a), label=lab)
                            for c, a, lab in EXCITATION_SHADES][:2 if levels is not None else 1],
                   loc='upper right', fontsize='small')
    axes[-1, 0].set_xlabel(xlabel)
    axes[-1, 0].set_xlim(t[0], t[-1])
    if title:
        fig.suptitle(title)
    return fig
