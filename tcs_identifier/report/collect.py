# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
What a report shows, gathered from a run: :class:`RunData`.

Two sources, one result shape:

- **samples** (a CSV or a bag of measured signals): read and identified exactly as
  ``tcs-identify`` does (:func:`tcs_identifier.cli.identify.prepare` and ``identify``:
  the same session, with its gate, guard and time origin), in one run; an
  :class:`ExcitationTrace` observing the session's guard reads the identifier's own
  sliding-window Gram matrix (:mod:`tcs_identifier.core.identifiability`) as it goes:
  the excitation over time.  The summary is
  :func:`tcs_identifier.core.summary.summarize` with the session's guard, the object
  ``tcs-identify --json`` prints (``trusted``, ``reasons`` and ``disturbances``
  included).  ``tcs-demo --offline --report`` hands over its own run
  (:func:`from_session`): the samples are identified once.
- **a result history** (a ``tcs-identify --out-bag`` result bag, or an ``--out-csv``
  file): the recorded estimates and prediction errors are shown as they are, nothing
  is recomputed; the summary is :func:`~tcs_identifier.core.summary.summarize_history`
  (no Gram matrix is recorded, so identifiability is not judged and says so).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional

import numpy as np

from ..cli.common import CliError, key_values
from ..cli.identify import identify, prepare, result
from ..core.identifiability import LEVELS
from ..core.identifier import History, Identifier
from ..core.models import load_model
from ..core.outputs import by_topic
from ..core.segments import LOST_FACTOR
from ..core.session import NS_PER_S, origin_of, seconds
from ..core.summary import summarize_history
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
    levels: Optional[np.ndarray] = None  # (J, n) excitation scale, index of LEVELS (0, 1, 2)
    weak_threshold: Optional[np.ndarray] = None  # (J,) relative eigenvalue of 'weakly excited'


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
        """
        Problems of the data a reader of the figures must know: gaps and lost samples.

        Of samples identified here, what the session's guard found (the summary's
        ``disturbances``, as ``tcs-identify --json`` has them); of a recorded history, the
        steps of its stamps (:func:`stamp_gaps`).
        """
        if self.kind == 'samples':
            dist = self.summary.get('disturbances') or {}
            if not (dist.get('gaps') or dist.get('lost_samples')):
                return []
            return ['%d gap(s) in the sample stamps (the filters restarted after each, the '
                    'estimates kept) and %d lost sample(s): estimates are results only where '
                    '"trusted" says so (docs/trust.md)'
                    % (dist.get('gaps', 0), dist.get('lost_samples', 0))]
        gaps = stamp_gaps(self.history.t)
        return [gaps] if gaps else []


def stamp_gaps(t: np.ndarray) -> Optional[str]:
    """
    Describe the gaps in the sample stamps of a recorded history, or None.

    A gap is a step longer than :data:`~tcs_identifier.core.segments.LOST_FACTOR` times
    the median step (the segment rule's lost samples and boundaries).
    """
    if t.shape[0] < 3:
        return None
    dt = np.diff(t)
    typical = float(np.median(dt))
    big = np.flatnonzero(dt > LOST_FACTOR * typical)
    if not big.size:
        return None
    worst = int(big[np.argmax(dt[big])])
    return ('%d gaps in the sample stamps (steps longer than %g times the usual %.4g s; the '
            'longest %.4g s after t=%.6g s): samples were lost or the recording paused, so '
            'estimates after a gap are not trustworthy until the run had warm-up plus one '
            'window of data again (docs/trust.md)'
            % (big.size, LOST_FACTOR, typical, dt[worst], t[worst]))


class ExcitationTrace:
    """
    The identifier's windowed Gram test, read as the session's guard runs: the one run.

    :meth:`attach` makes it the :attr:`~tcs_identifier.core.guarded.Guard.observer` of a
    :class:`~tcs_identifier.core.session.Session`, which calls it after each chunk (about
    a second of data) of every batch; it reads the Gram test about every ``total /
    checks`` samples, so a run of ``total`` samples gets about ``checks`` readings and
    the estimates, gaps, divergence and trust stay exactly those of the session's run
    (``tcs-identify --json``).  :meth:`result` adds a last reading at the final sample.
    """

    def __init__(self, ident: Identifier, total: int, checks: int = CHECKS):
        self.ident = ident
        self.every = max(1, -(-int(total) // max(int(checks), 1)))
        self._base = int(ident.samples)
        self._next = self.every
        self.t: List[float] = []
        self.rel: List[np.ndarray] = []
        self.unid: List[np.ndarray] = []
        self.span: List[float] = []
        self.std: List[np.ndarray] = []
        self.levels: List[np.ndarray] = []
        self.weak: List[float] = []

    @classmethod
    def attach(cls, session, total: int, checks: int = CHECKS) -> 'ExcitationTrace':
        """Return a trace observing ``session``'s guard, for a run of about ``total`` samples."""
        trace = cls(session.identifier, total, checks)
        session.guard.observer = trace
        return trace

    def __call__(self, ident: Identifier) -> None:
        """Read the Gram test if ``every`` samples passed since the last reading."""
        if ident.t is not None and int(ident.samples) - self._base >= self._next:
            self._check()
            self._next = int(ident.samples) - self._base + self.every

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
        self.levels.append(np.array([LEVELS.index(idf.levels.get(p, LEVELS[0]))
                                     for p in self.ident.parameter_names]))
        self.weak.append(np.nan if idf.weak_threshold is None else idf.weak_threshold)
        std = getattr(self.ident, 'standard_deviations', None)   # laws with a covariance
        phys = std()[1] if std is not None else None
        self.std.append(np.full(len(self.ident.physical_names), np.nan) if phys is None
                        else np.asarray(phys, dtype=float))

    def result(self) -> Optional[Excitation]:
        """Return the readings, the last at the final sample (None before any sample)."""
        if self.ident.t is not None and (not self.t or self.t[-1] != float(self.ident.t)):
            self._check()
        if not self.t:
            return None
        exc = self.ident.model.excitation
        std = np.array(self.std)
        return Excitation(np.array(self.t), np.array(self.rel), np.array(self.unid),
                          np.array(self.span), float(exc['threshold']), float(exc['window']),
                          std if np.isfinite(std).any() else None, np.array(self.levels),
                          np.array(self.weak))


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
    trace = ExcitationTrace.attach(prep.session, len(prep.stream))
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
                                prep.truth, hist)
    return RunData(ident, hist, res, signals, trace.result(), prep.truth, str(args.data),
                   'samples', done.stopped, analysis, why,
                   origin=prep.session.origin_ns / NS_PER_S)


NO_ANALYSIS = 'not available: needs tcs-analyze (issue 11)'


def analysis_of(ident: Identifier, t: np.ndarray, column, truth: Optional[dict],
                history: Optional[History] = None):
    """
    Run tcs-analyze's analysis (secants (18), Theorems 4/5) on the record; (analysis, reason).

    ``column(name)`` returns the samples of a signal (KeyError or DataError if missing);
    ``history``: the run's estimates and errors, one row per sample, so the analysis
    only traces the regressors and does not identify the samples again.  Where the
    analysis is not installed or cannot run, the reason says why.
    """
    try:
        from ..core.analysis import analyze, AnalysisError, needed_signals
    except ImportError:
        return None, NO_ANALYSIS
    try:
        names = needed_signals(ident.model)
        signals = {n: column(n) for n in names}
        return analyze(ident.model, t, signals, truth, history=history), None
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


def from_session(session, batch, values: np.ndarray, summary: dict, trace: ExcitationTrace,
                 truth: Optional[dict], source: str) -> RunData:
    """
    Take a run already made in memory (``tcs-demo --offline``): nothing is identified again.

    ``session`` ran ``batch`` (:meth:`~tcs_identifier.core.session.Session.feed_batch`)
    on ``values`` (all the samples, the identifier's signal order) with ``trace``
    attached before the run; ``summary`` is its ``summarize(..., guard=session.guard)``.
    """
    ident = session.identifier
    hist = batch.history
    used = np.asarray(values)[batch.index]
    signals = {s: used[:, i] for i, s in enumerate(ident.signal_names)}
    analysis, why = analysis_of(ident, hist.t, lambda n: signals[n], truth, hist)
    return RunData(ident, hist, summary, signals, trace.result(), truth, source, 'samples',
                   None, analysis, why, origin=(session.origin_ns or 0) / NS_PER_S)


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
