# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The trust rule: when an estimate may be read as a result.  The one place it is decided.

Theorem 4 of the paper gives convergence of the law (21) only in the directions the
regressors excite (condition (8)), and only after the transients of the filters (35) and
of the model outputs have died out.  A number the identifier holds is therefore shown as
a result only if all of these hold for it:

1. at least one sample was processed, and the value is a finite number;
2. the model has not diverged (:mod:`.divergence`: adaptation stopped, the last good
   estimates restored; they are not a result either, only the best known state);
3. since the last disturbance (the start of the run, a gap or stamp jump that restarted
   the filters, lost samples, a reset) the identifier ran at least the warm-up
   (``law.warmup``) plus one assessment window (``excitation.window``), so the
   excitation and the settling below were judged on data the disturbance did not touch;
4. its direction was excited over that window (:mod:`.identifiability`);
5. it settled (:func:`.summary.settled_reasons`): it moved by less than 1 % over the last
   window, and so did its equation's other estimates; not loose, noise-dominated, biased by
   the noise or changed by the sampling rate, and (offline, where the history is known)
   the prediction errors of its equations are not a smooth misfit over 5 % of their
   outputs: an estimate stuck far off by a tiny gain stands still, but does not fit (the
   reason names which);
6. for a physical parameter: every model parameter it is computed from is excited and
   finite (its own settling is judged on the physical value, the scale a user reads).

Otherwise the value is not trustworthy and :func:`judge` gives one line saying why, for
example ``gap at t=30 s: filters restarted, not enough data since (12 of 70 s)``.  The
first failing rule, in the order above, is the reason.  The JSON result carries the maps
``trusted`` and ``reasons``; tables print ``n/a (reason)``; the node's diagnostics WARN
while something is untrusted and ERROR on divergence or loss.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
import math
from typing import Optional

__all__ = ['Disturbance', 'judge', 'Ledger', 'RESTARTS', 'Trust']

RESTARTS = ('start', 'gap', 'jump', 'loss', 'reset', 'delay')
"""Disturbances after which the identifier needs warm-up plus one window of new data."""


@dataclass(frozen=True)
class Disturbance:
    """One event that invalidates what came before: ``kind`` at stamp ``t`` (s)."""

    kind: str       # one of RESTARTS, or 'divergence'
    t: float
    detail: str = ''

    def describe(self) -> str:
        """Return the event in a few words, e.g. ``gap at t=30 s``."""
        what = {'start': 'start', 'gap': 'gap', 'jump': 'stamp jump', 'loss': 'samples lost',
                'reset': 'reset', 'divergence': 'diverged',
                'delay': 'delays compensated'}.get(self.kind, self.kind)
        return '%s at t=%s s' % (what, _fmt(self.t))


@dataclass
class Ledger:
    """
    The disturbances of a run, in stamp order, and the divergence state per model.

    The sample session records every segment boundary and divergence here; the trust
    rule reads it.  ``counts`` counts events by kind (the first ``start`` included).
    """

    events: list[Disturbance] = field(default_factory=list)
    diverged: Optional[Disturbance] = None
    counts: dict[str, int] = field(default_factory=dict)
    lost: int = 0

    def record(self, kind: str, t: float, detail: str = '', lost: int = 0) -> Disturbance:
        """Record a disturbance (``lost``: samples it lost, for ``loss`` and ``gap``)."""
        ev = Disturbance(kind, float(t), detail)
        if kind == 'divergence':
            if self.diverged is None:
                self.diverged = ev
        else:
            self.events.append(ev)
            del self.events[:-8]          # only the newest matter for the rule
        self.counts[kind] = self.counts.get(kind, 0) + 1
        self.lost += int(lost)
        return ev

    def clear(self) -> None:
        """Forget everything (a reset of the whole identifier)."""
        self.events.clear()
        self.diverged = None
        self.counts.clear()
        self.lost = 0

    @property
    def since(self) -> Optional[Disturbance]:
        """Return the last restart (start of the segment now running), or None."""
        return self.events[-1] if self.events else None


@dataclass
class Trust:
    """Per model and physical parameter: may it be read as a result, and if not, why."""

    trusted: dict[str, bool]
    reasons: dict[str, str]

    def label(self, name: str) -> str:
        """Return ``''`` for a trusted value, else ``n/a (reason)`` as the tables print it."""
        return '' if self.trusted.get(name) else 'n/a (%s)' % self.reasons.get(name, 'unknown')

    @property
    def all_trusted(self) -> bool:
        """Return True if every parameter is trusted."""
        return all(self.trusted.values())


def needed(warmup: float, window: float) -> float:
    """Return the seconds of undisturbed data a result needs (rule 3)."""
    return float(warmup) + float(window)


UNSETTLED = {
    'moving': 'still moving (more than 1 % over the last {window} s)',
    'uncertain': 'uncertain (standard deviation over 0.5 %)',
    'noise': 'prediction error dominated by noise: the data cannot confirm it',
    'noise_bias': 'biased by the noise (over 0.5 %)',
    'sampling': 'changes with the sampling rate (over 0.5 %)',
    'steps': 'depends on when steps fell between the samples (over 0.5 %)',
    'misfit': 'does not fit the data: the prediction error of its equations is a smooth misfit '
              'over 5 % of their outputs in the last {window} s (the law has not converged, '
              'or the model does not describe the data)',
    'residual': 'its prediction error is structured: correlated with a regressor of its '
                'equation at some lag (residual_test; the model does not describe the data)',
    'late': 'a signal of its equations is late (signal_delays) and not compensated: the '
            'latency biases the estimates (delay: auto compensates it)',
}
"""Rule 5's reason per reason of :func:`.summary.settled_reasons`."""


def judge(values: Mapping[str, Optional[float]], physical: Mapping[str, Sequence[str]],
          identifiable: Mapping[str, bool], settled: Mapping[str, Optional[bool]],
          t_end: Optional[float], ledger: Ledger, warmup: float, window: float,
          why: Optional[Mapping[str, Optional[Sequence[str]]]] = None) -> Trust:
    """
    Apply the trust rule (module docstring) to every model and physical parameter.

    ``values`` maps every model and physical parameter to its value (None: not finite);
    ``physical`` maps each physical parameter to the model parameters it is computed
    from; ``identifiable`` is per model parameter (rule 4), ``settled`` per model and
    physical parameter (rule 5, None when the run was too short to tell); ``t_end`` is
    the stamp of the last processed sample (None: none was); ``why`` gives, per
    parameter, the reasons it has not settled (:func:`.summary.settled_reasons`; without
    it an unsettled value is ``still moving``).
    """
    why = why or {}
    trusted: dict[str, bool] = {}
    reasons: dict[str, str] = {}
    common = _common_reason(t_end, ledger, warmup, window)
    model_names = [k for k in values if k not in physical]
    for name in model_names:
        reason = common or _own_reason(values.get(name), identifiable.get(name, False),
                                       settled.get(name), window, why.get(name))
        _put(trusted, reasons, name, reason)
    for name, deps in physical.items():
        reason = common or _physical_reason(name, deps, values, identifiable, settled,
                                            window, why.get(name))
        _put(trusted, reasons, name, reason)
    return Trust(trusted, reasons)


def _put(trusted: dict[str, bool], reasons: dict[str, str], name: str,
         reason: Optional[str]) -> None:
    trusted[name] = reason is None
    if reason is not None:
        reasons[name] = reason


def _common_reason(t_end: Optional[float], ledger: Ledger, warmup: float,
                   window: float) -> Optional[str]:
    """Rules 1 (no sample), 2 and 3: the reasons shared by every parameter of a model."""
    if t_end is None or ledger.since is None:
        return 'no sample processed'
    if ledger.diverged is not None:
        d = ledger.diverged
        return 'diverged at t=%s s: adaptation stopped, last good estimates restored' % (
            _fmt(d.t))
    since = ledger.since
    have = float(t_end) - since.t
    need = needed(warmup, window)
    if have < need:
        if since.kind == 'start':
            return 'warming up: %s of %s s, warm-up %s s + window %s s' % (
                _fmt(max(have, 0.0)), _fmt(need), _fmt(warmup), _fmt(window))
        return '%s: filters restarted, not enough data since (%s of %s s)' % (
            since.describe(), _fmt(max(have, 0.0)), _fmt(need))
    return None


NOT_JUDGED = 'excitation not judged (a recorded history holds no regressors)'
"""Rule 4 where identifiability is None: a result bag or an ``--out-csv`` history."""


def _own_reason(value: Optional[float], identifiable: Optional[bool],
                settled: Optional[bool], window: float,
                why: Optional[Sequence[str]] = None) -> Optional[str]:
    """Rules 1 (finite), 4 and 5 for one value."""
    if value is None or not math.isfinite(value):
        return 'not a finite number'
    if identifiable is None:
        return NOT_JUDGED
    if not identifiable:
        return 'not excited'
    if settled is None:
        return 'run too short to tell whether it settled (needs 2 x %s s)' % _fmt(window)
    if not settled:
        known = [r for r in (why or ()) if r in UNSETTLED] or ['moving']
        return '; '.join(UNSETTLED[r].format(window=_fmt(window)) for r in known)
    return None


def _physical_reason(name: str, deps: Sequence[str], values: Mapping[str, Optional[float]],
                     identifiable: Mapping[str, bool],
                     settled: Mapping[str, Optional[bool]], window: float,
                     why: Optional[Sequence[str]] = None) -> Optional[str]:
    """Rules 1, 4, 5 and 6 for a physical parameter."""
    val = values.get(name)
    if val is None or not math.isfinite(val):
        return 'not a finite number'
    if deps and all(identifiable.get(d, False) is None for d in deps):
        return NOT_JUDGED
    bad = [d for d in deps if not identifiable.get(d, False)]
    if bad:
        return 'not excited (%s)' % ', '.join(bad)
    bad = [d for d in deps if values.get(d) is None or not math.isfinite(values[d])]
    if bad:
        return 'uses %s, not a finite number' % ', '.join(bad)
    return _own_reason(val, True, settled.get(name), window, why)


def _fmt(x: float) -> str:
    x = float(x)
    if x == 0 or 0.01 <= abs(x) < 1e6:
        return ('%.2f' % x).rstrip('0').rstrip('.')
    return '%.3g' % x
