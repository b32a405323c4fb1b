# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
What a report shows, gathered from a run: :class:`RunData`.

Two sources, one result shape:

- **samples** (a CSV or a bag of measured signals): read and identified exactly as
  ``tcs-identify`` does (:func:`tcs_identifier.cli.identify.prepare` and ``identify``:
  the same session, gate and time origin), with the identifier's batch run split into
  consecutive slices (:class:`SlicedRun`, the same estimates) so that after each slice
  its own sliding-window Gram matrix
  (:mod:`tcs_identifier.core.identifiability`) is read: the excitation over time.  The
  summary is :func:`tcs_identifier.core.summary.summarize`, the object
  ``tcs-identify --json`` prints.
- **a result history** (a ``tcs-identify --out-bag`` result bag, or an ``--out-csv``
  file): the recorded estimates and prediction errors are shown as they are, nothing
  is recomputed; the summary is :func:`~tcs_identifier.core.summary.summarize_history`
  (no Gram matrix is recorded, so identifiability is not judged and says so).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import re
from typing import Dict, List, Optional

import numpy as np

from ..cli.common import CliError, key_values
from ..cli.identify import identify, prepare, result
from ..core.identifier import History, Identifier, SampleError
from ..core.models import load_model
from ..core.outputs import by_topic
from ..core.session import NS_PER_S, origin_of, seconds
from ..core.summary import summarize, summarize_history
from ..data import bag_topics, DataError, read_bag
from ..data.bagwriter import topic_name
from ..data.csvfile import read_csv
from ..data.dispatch import BAG_SUFFIXES

ESTIMATES = 'estimates'           # output registry topics a result history must have
ERRORS = 'prediction_errors'

CHECKS = 400   # excitation checks per run (slices of the identifier run)
PROG = 'tcs-report'


@dataclass
class Excitation:
    """The identifier's windowed Gram test read after each slice of the run."""

    t: np.ndarray               # (J,) instants of the checks (stamp of the last sample)
    relative: np.ndarray        # (J, n) relative eigenvalues, ascending (0: regressor zero)
    unidentifiable: np.ndarray  # (J, n) True where the parameter was judged not excited
    span: np.ndarray            # (J,) seconds of data in the window
    threshold: float
    window: float               # the model's excitation.window (s)
    std: Optional[np.ndarray] = None   # (J, physical) std of the physical estimates, if given


@dataclass
class RunData:
    """Everything the figures and tables of one report show."""

    ident: Identifier
    history: History
    summary: dict                        # tcs-identify --json's object
    signals: Optional[Dict[str, np.ndarray]]   # measured signals by model name, on history.t
    excitation: Optional[Excitation]
    truth: Optional[dict]
    source: str
    kind: str                            # 'samples', 'result bag' or 'history CSV'
    stopped: Optional[str] = None        # why the run stopped early, if it did
    analysis: Optional[object] = None    # tcs-analyze's Analysis (issue 11), where available
    analysis_reason: Optional[str] = None   # why there is none
    origin: float = 0.0                  # stamp (s) that history.t counts from

    @property
    def warnings(self) -> List[str]:
        """Problems of the data a reader of the figures must know (sample gaps)."""
        gaps = stamp_gaps(self.history.t)
        return [gaps] if gaps else []


GAP = 3.0      # a step longer than GAP times the median step is a gap (samples lost)


def stamp_gaps(t: np.ndarray) -> Optional[str]:
    """Describe the gaps in the sample stamps (steps > GAP x the median step), or None."""
    if t.shape[0] < 3:
        return None
    dt = np.diff(t)
    typical = float(np.median(dt))
    big = np.flatnonzero(dt > GAP * typical)
    if not big.size:
        return None
    worst = int(big[np.argmax(dt[big])])
    return ('%d gaps in the sample stamps (steps longer than %g times the usual %.4g s; the '
            'longest %.4g s after t=%.6g s): samples were lost, and the identifier '
            'interpolates the signals across each gap, so estimates after a gap are not '
            'trustworthy' % (big.size, GAP, typical, dt[worst], t[worst]))


class SlicedRun:
    """
    ``Identifier.run`` over consecutive slices, reading the Gram test after each.

    Calling it is a drop-in for ``ident.run(t, values, progress=...)``: ``run`` is
    ``step`` applied to many samples, so slices give the same estimates as one call.
    :meth:`install` puts it in place of the identifier's own ``run`` (an attribute of
    that one object), so a :class:`~tcs_identifier.core.session.Session` feeding the
    identifier goes through it unchanged; slices are ``every`` samples long.
    """

    def __init__(self, ident: Identifier, checks: int = CHECKS, every: Optional[int] = None):
        self.ident = ident
        self.checks = checks
        self.every = every
        self._run = type(ident).run.__get__(ident)     # the class's own run, bound
        self.t: List[float] = []
        self.rel: List[np.ndarray] = []
        self.unid: List[np.ndarray] = []
        self.span: List[float] = []
        self.std: List[np.ndarray] = []

    def _check(self) -> None:
        idf = self.ident.identifiability()
        n = len(self.ident.parameter_names)
        rel = np.zeros(n)
        r = idf.relative_eigenvalues
        rel[n - r.size:] = r
        self.t.append(float(self.ident.t))
        self.rel.append(rel)
        self.unid.append(np.array([not idf.identifiable[p] for p in self.ident.parameter_names]))
        self.span.append(idf.window)
        std = getattr(self.ident, 'standard_deviations', None)   # laws with a covariance
        phys = std()[1] if std is not None else None
        self.std.append(np.full(len(self.ident.physical_names), np.nan) if phys is None
                        else np.asarray(phys, dtype=float))

    def install(self, total: int) -> 'SlicedRun':
        """Replace the identifier's ``run``, slicing about ``total`` samples ``checks`` ways."""
        self.every = max(1, -(-total // self.checks))
        self.ident.run = self
        return self

    def __call__(self, t: np.ndarray, values: np.ndarray, record: bool = True,
                 progress=None) -> History:
        """Run the identifier over all samples; raise SampleError as ``Identifier.run`` does."""
        total = t.shape[0]
        if self.every:
            edges = np.unique(np.append(np.arange(0, total, self.every), total))
        else:
            edges = np.unique(np.linspace(0, total, self.checks + 1).astype(np.int64))
        parts: List[History] = []
        for a, b in zip(edges[:-1].tolist(), edges[1:].tolist()):
            try:
                parts.append(self._run(t[a:b], values[a:b]))
            except SampleError as exc:
                part = getattr(exc, 'history', None)
                if part is not None:
                    parts.append(part)
                err = SampleError(exc.reason, _renumber(str(exc), a))
                err.history = _concat(parts, len(self.ident.parameter_names),
                                      len(self.ident.output_names))
                if self.ident.t is not None:
                    self._check()
                raise err from None
            self._check()
            if progress is not None:
                progress(b, total)
        return _concat(parts, len(self.ident.parameter_names), len(self.ident.output_names))

    def result(self) -> Optional[Excitation]:
        """Return the checks made so far (None before the first)."""
        if not self.t:
            return None
        exc = self.ident.model.excitation
        std = np.array(self.std)
        return Excitation(np.array(self.t), np.array(self.rel), np.array(self.unid),
                          np.array(self.span), float(exc['threshold']), float(exc['window']),
                          std if np.isfinite(std).any() else None)


def _renumber(message: str, offset: int) -> str:
    """Sample indices in Identifier.run's messages count from the slice: make them absolute."""
    return re.sub(r'^sample (\d+) ', lambda m: 'sample %d ' % (int(m.group(1)) + offset),
                  message, count=1)


def _concat(parts: List[History], n: int, m: int) -> History:
    if not parts:
        return History(np.zeros(0), np.zeros((0, n)), np.zeros((0, m)), np.zeros((0, m)))
    return History(np.concatenate([p.t for p in parts]),
                   np.concatenate([p.theta for p in parts]),
                   np.concatenate([p.errors for p in parts]),
                   np.concatenate([p.zhat for p in parts]))


def is_result_bag(path: str) -> bool:
    """Return whether ``path`` is a bag holding a result history (``--out-bag``)."""
    p = Path(path)
    if not (p.is_dir() or p.suffix.lower() in BAG_SUFFIXES):
        return False
    topics = bag_topics(p)
    return topic_name(ESTIMATES) in topics and topic_name(ERRORS) in topics


def from_samples(args) -> RunData:
    """Read and identify samples as ``tcs-identify`` does, recording the excitation."""
    prep = prepare(args, PROG)
    ident = prep.session.identifier
    check_length(prep.stream.t, ident, str(args.data))
    runner = SlicedRun(ident).install(len(prep.stream))
    done = identify(args, prep, PROG)
    hist, used = done.history, done.used
    if not hist.t.shape[0]:
        raise CliError('%s: no sample was identified%s'
                       % (args.data, ': ' + done.stopped if done.stopped else ''))
    mapping = key_values(args.map, '--map', numeric=False)
    cols = used.columns(ident.signal_names, mapping)
    signals = {s: cols[:, i] for i, s in enumerate(ident.signal_names)}
    res = result(args, prep, done, PROG)
    analysis, why = analysis_of(ident, used.t, lambda n: used.columns([n], mapping)[:, 0],
                                prep.truth)
    return RunData(ident, hist, res, signals, runner.result(), prep.truth, str(args.data),
                   'samples', done.stopped, analysis, why,
                   origin=prep.session.origin_ns / NS_PER_S)


NO_ANALYSIS = 'not available: needs tcs-analyze (issue 11)'


def analysis_of(ident: Identifier, t: np.ndarray, column, truth: Optional[dict]):
    """
    Run tcs-analyze's analysis (secants (18), Theorems 4/5) on the record; (analysis, reason).

    ``column(name)`` returns the samples of a signal (KeyError or DataError if missing).
    Where the analysis is not installed or cannot run, the reason says why.
    """
    try:
        from ..core.analysis import analyze, AnalysisError, needed_signals
    except ImportError:
        return None, NO_ANALYSIS
    try:
        names = needed_signals(ident.model)
        signals = {n: column(n) for n in names}
        return analyze(ident.model, t, signals, truth), None
    except (AnalysisError, DataError, KeyError) as exc:
        return None, 'tcs-analyze: %s' % ' '.join(str(exc).split())


def check_length(t: np.ndarray, ident: Identifier, where: str) -> None:
    """Refuse a run shorter than the model's excitation window: nothing could be judged."""
    window = float(ident.model.excitation['window'])
    span = float(t[-1] - t[0]) if t.shape[0] else 0.0
    if span < window:
        raise CliError('%s: the run covers %.4g s, shorter than the excitation window of model '
                       '%s (%g s): neither excitation nor settling can be judged; record at '
                       'least %g s' % (where, span, ident.model.name, window, 2 * window))


def from_arrays(ident: Identifier, t: np.ndarray, values: np.ndarray,
                truth: Optional[dict], source: str, progress=None) -> RunData:
    """Identify samples already in memory (``tcs-demo --offline``), recording the excitation."""
    check_length(t, ident, source)
    runner = SlicedRun(ident)
    hist = runner(t, values, progress=progress)
    signals = {s: values[:, i] for i, s in enumerate(ident.signal_names)}
    analysis, why = analysis_of(ident, t, lambda n: signals[n], truth)
    return RunData(ident, hist, summarize(ident, hist, truth), signals, runner.result(),
                   truth, source, 'samples', None, analysis, why)


def _model_for(args, meta: dict, where: str):
    name = args.model or meta.get('model') or meta.get('system')
    if not name:
        raise CliError('%s: no --model given and the history records no model' % where)
    return load_model(str(name))


def _truth(args, meta: dict) -> Optional[dict]:
    return key_values(args.truth, '--truth') or meta.get('parameters') or None


def _history_data(args, ident: Identifier, stamps_ns: np.ndarray, theta, errors, zhat,
                  signals, meta, kind, column=None) -> RunData:
    """Build the run data of a recorded history, on the session's time base (origin_of)."""
    origin = origin_of(int(stamps_ns[0]))
    t = seconds(stamps_ns, origin)
    check_length(t, ident, str(args.data))
    hist = History(t, theta, errors, zhat)
    truth = _truth(args, meta)
    res = summarize_history(ident, hist, truth)
    if column is None:
        analysis, why = None, 'the %s holds no measured signals' % kind
    else:
        analysis, why = analysis_of(ident, t, column, truth)
    return RunData(ident, hist, res, signals, None, truth, str(args.data), kind, None,
                   analysis, why, origin=origin / NS_PER_S)


def _output(ident: Identifier, name: str, get) -> np.ndarray:
    """Return the rows of output ``name`` (the output registry) via ``get(output)``."""
    out = by_topic()[name]
    return get(out, list(out.names(ident)))


def from_result_bag(args) -> RunData:
    """Take a ``tcs-identify --out-bag`` result bag: the recorded outputs as they are."""
    first = read_bag(args.data, ESTIMATES)
    ident = Identifier(_model_for(args, first.meta, str(args.data)))

    def get(out, names):
        stream = first if out.topic == ESTIMATES else read_bag(args.data, out.topic)
        if not np.array_equal(stream.ns, first.ns):
            raise CliError('%s: %s and %s have different stamps: not one result history'
                           % (args.data, ESTIMATES, out.topic))
        return stream.columns(names)
    theta = _output(ident, ESTIMATES, get)
    errors = _output(ident, ERRORS, get)
    try:
        zhat = _output(ident, 'model_outputs', get)
    except (DataError, KeyError):     # result bags written before the model outputs
        zhat = np.full_like(errors, np.nan)
    est = first
    signals, meta, column = None, dict(est.meta), None
    source = est.meta.get('source_topic', args.topic)
    mapping = key_values(args.map, '--map', numeric=False)
    try:
        samples = read_bag(args.data, source)
        meta = dict(samples.meta, **est.meta)
        if np.array_equal(samples.t, est.t):
            cols = samples.columns(ident.signal_names, mapping)
            signals = {s: cols[:, i] for i, s in enumerate(ident.signal_names)}
            column = lambda n: samples.columns([n], mapping)[:, 0]  # noqa: E731
    except Exception:  # noqa: B902 - the samples are optional in a result history
        signals = None
    return _history_data(args, ident, est.ns, theta, errors, zhat, signals, meta,
                         'result bag', column)


def from_history_csv(args, stream) -> RunData:
    """Take a ``tcs-identify --out-csv`` history: columns t and <prefix><name> per output."""
    ident = Identifier(_model_for(args, stream.meta, str(args.data)))

    def get(out, names):
        return stream.columns([out.prefix + n for n in names])
    theta = _output(ident, ESTIMATES, get)
    errors = _output(ident, ERRORS, get)
    try:
        zhat = _output(ident, 'model_outputs', get)
    except (DataError, KeyError):
        zhat = np.full_like(errors, np.nan)
    return _history_data(args, ident, stream.ns, theta, errors, zhat, None, stream.meta,
                         'history CSV')


def collect(args) -> RunData:
    """Gather the run the options name: a result history as recorded, or samples identified."""
    path = str(args.data)
    if is_result_bag(path):
        return from_result_bag(args)
    if Path(path).suffix.lower() == '.csv' and _is_history_csv(path):
        return from_history_csv(args, read_csv(path))
    return from_samples(args)


def _is_history_csv(path: str) -> bool:
    """Return whether the header of a CSV file is that of an ``--out-csv`` history."""
    try:
        with open(path, encoding='utf-8-sig', errors='replace') as f:
            for line in f:
                text = line.strip()
                if text and not text.startswith('#'):
                    return text.startswith('t,est_')
    except OSError:
        return False   # the reader says why
    return False
