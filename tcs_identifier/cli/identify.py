# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
tcs-identify: identify a model from recorded data (CSV or rosbag2), offline.

Feeds every sample, as fast as the machine allows, through the same
:class:`~tcs_identifier.core.session.Session` as the ROS node (one sample path: the same
checks, time origin and identifier), and prints a table or, with ``--json``,
one JSON object (see :func:`tcs_identifier.core.summary.summarize`).  ``--out-csv`` and
``--out-bag`` write the per-sample results (docs/bags.md).  When the data stop early (a
truncated or damaged bag, a message with other names, a bad sample) the good part is
identified, every output is written up to its last sample, the results are printed, and
one error line says where it stopped (exit status 2).  ``--on-bad-sample drop`` skips a
rejected sample (NaN or Inf, a repeated or older stamp) and goes on, as the node does.
"""

import argparse
from dataclasses import dataclass
import json
from pathlib import Path
import sys
import time
from typing import Optional

import numpy as np

from .batch import add_batch_arguments, is_batch, run_batch
from .common import add_data_arguments, CliError, fail, key_values, Progress, run_main
from .preflight import (add_options, check_bag_options, check_gain_option, check_gap_factor,
                        check_map, check_stream, merge_truth)
from .table import alignment_lines, format_result
from ..core.align import rejection_summary
from ..core.delays import Compensation, estimate, settings, shift
from ..core.derive import DeriveError, resolve
from ..core.expressions import ExpressionError
from ..core.identifier import History, Identifier
from ..core.laws import LAWS
from ..core.models import load_model, ModelError, unresolved
from ..core.noisecheck import noise_bias, noise_levels, sampling_bias, step_timing
from ..core.outputs import history_columns, marked_rows, OUTPUTS
from ..core.persist import check_save_target, load as load_estimates, resume
from ..core.persist import save as save_estimates
from ..core.residuals import figures as residual_figures
from ..core.samples import REJECTED, SampleGate
from ..core.session import POLICIES, Session
from ..core.summary import summarize
from ..data import DataError, PartialDataError, read_data, SampleStream, write_csv
from ..data.atomic import check_outputs, check_target
from ..data.bagwriter import topic_name
from ..data.multisource import from_parameters, node_parameters, read_sources
from ..data.outputs import write_results
from ..data.sources import SourceError
from ..errors import TcsError

PROG = 'tcs-identify'


def add_source_arguments(p: argparse.ArgumentParser, data_nargs=None) -> None:
    """Add the options that say what to identify and how (shared with ``tcs-report``)."""
    add_data_arguments(p, 'for the error column', data_nargs)
    p.add_argument('--sources', metavar='PARAMS.yaml',
                   help='take the signal sources (source.*, signal_map.*, align.*) from '
                   "identifier_node's section of a ROS parameter file, as the node does; "
                   'or give one signal from another topic of a bag with --map '
                   'MODEL=TOPIC:TYPE:FIELD, e.g. y=/meas:geometry_msgs/PointStamped:point.x '
                   '(the topics are aligned on --master as identifier_node does)')
    p.add_argument('--master', help='master topic of several topics (align.master; default: '
                   'the topic of the first model signal)')
    p.add_argument('--max-age', type=float, help='align.max_age [s] (default 0.1)')
    p.add_argument('--initial', metavar='FILE', help='start from saved estimates (a file of '
                   "identifier_node's ~/save or of --save), with their state")
    p.add_argument('--law', choices=sorted(LAWS),
                   help="adaptation law (default: the model file's law.type; docs/laws.md)")
    p.add_argument('--no-noise-check', action='store_true',
                   help='skip the checks of noise-induced bias (two extra runs on the data '
                   'with added noise) and of sampling bias (runs on every second and fourth '
                   'sample; docs/laws.md)')
    p.add_argument('--delay', action='append', metavar='[SIGNAL=]auto|SECONDS', default=[],
                   help='sensor latency of a signal: auto (default: estimated from the data '
                   'and compensated when significant), 0 (none), or seconds (e.g. y=0.01); '
                   'without SIGNAL= for every signal; repeatable; over source.<s>.delay of '
                   '--sources (docs/trust.md, "Latency")')
    p.add_argument('--gamma', type=float, help="override the model's adaptation gain law.gamma")
    p.add_argument('--constant', action='append', metavar='NAME=VALUE', default=[],
                   help='override a model constant, e.g. mu1=2.0 (repeatable)')
    p.add_argument('--on-bad-sample', choices=POLICIES, default='stop',
                   help='a rejected sample (NaN or Inf, a stamp not after the last): stop '
                   'there (default) or drop it and go on, as identifier_node does')
    p.add_argument('--quiet', '-q', action='store_true', help='no progress messages')
    add_options(p)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG, description='Identify an interconnected system from recorded samples '
        '(CSV with header t,<signals>, or a rosbag2 bag with a sensor_msgs/JointState topic).')
    add_source_arguments(p, '+')
    add_batch_arguments(p)
    p.add_argument('--save', metavar='FILE', help='write the final estimates and state to FILE '
                   '(usable as --initial and as initial_estimates)')
    p.add_argument('--out-csv', metavar='FILE', help='write t and every output (estimates, '
                   'physical parameters, prediction errors, model outputs) per sample to a '
                   'CSV file')
    p.add_argument('--out-bag', metavar='DIR', help='write a rosbag2 bag with the input '
                   'samples and, stamped like them, every output: estimates, parameters, '
                   'prediction_errors, model_outputs (sensor_msgs/JointState; docs/bags.md)')
    p.add_argument('--out-storage', choices=('mcap', 'sqlite3'), default='mcap',
                   help='storage of --out-bag (default mcap)')
    p.add_argument('--out-compress', action='store_true',
                   help='zstd-compress the MCAP chunks of --out-bag')
    return p


def _load(args, stream: SampleStream):
    name = args.model or stream.meta.get('system')
    if not name:
        raise CliError('no --model given and the data records no system')
    model = load_model(str(name))
    overrides = {}
    consts = key_values(args.constant, '--constant')
    if consts:
        unknown = sorted(set(consts) - set(model.constants))
        if unknown:
            raise CliError("--constant: model '%s' has no constant '%s' (constants: %s)"
                           % (model.name, unknown[0], ', '.join(model.constants) or 'none'))
        overrides['constants'] = dict(model.raw.get('constants') or {}, **consts)
    check_gain_option(args.gamma, LAWS[args.law or model.law['type']])
    if args.gamma is not None:
        overrides['law'] = dict(model.raw.get('law') or {}, gamma=args.gamma)
    if overrides:
        model = load_model(model.source, overrides)
    return model


def write_history(path, ident, hist, used: SampleStream, verdicts=None) -> None:
    """
    Write the per-sample results as CSV: ``t, est_<param>..., par_<physical>..., err_<eq>...``.

    With ``verdicts`` (the guard's, :func:`.core.outputs.marked_rows`) also the std and
    trust flag of every value: ``sd_est_<param>``, ``trusted_est_<param>``, ...

    ``t`` is the stamp of each identified input sample (``used``), as in the input.  A
    physical parameter that is undefined at a sample (say k = -th4/th3 while th3 = 0)
    is written as ``nan``.
    """
    names, values = history_columns(ident, hist, verdicts)
    meta = {'model': ident.model.name, 'system': ident.model.system}
    write_csv(path, SampleStream(used.t, names, values, meta, str(path)), samples=False)


def noise_check(ident, t, values) -> dict:
    """
    Return the noise levels, the SIMEX bias and the sampling check of the physical estimates.

    ``sampling`` is the Richardson sampling error, ``steps`` the step-timing change
    (:func:`.noisecheck.step_timing`; None without steps of a held signal).

    The re-runs and their base run are one Identifier each over ``t``, ``values`` (the
    samples the session identified), with the law and options of ``ident``.
    """
    options = ident.law_options

    def run(tt, v):
        other = Identifier(ident.model, options)
        other.run(tt, v, record=False)
        return other.physical()
    levels = noise_levels(values, t)
    base = run(t, values)
    bias = noise_bias(lambda v: run(t, v), values, base, levels) if levels.any() else None
    fixed = np.array([ident.model.interpolation.get(s, 'linear') == 'hold'
                      for s in ident.signal_names])
    return {'levels': levels, 'bias': bias, 'sampling': sampling_bias(run, t, values, base),
            'steps': step_timing(run, t, values, base, fixed)}


def _read(args):
    """
    Read the samples; of a bag that stops early, the good part and where it stopped.

    Returns (stream, stopped, seconds the read took).
    """
    start = time.monotonic()
    stopped = None
    try:
        stream = read_data(args.data, args.topic)
    except PartialDataError as exc:
        stream, stopped = exc.stream, str(exc)
    return stream, stopped, time.monotonic() - start


def write_bag(args, ident, hist, used: SampleStream, stopped, verdicts=None) -> None:
    """
    Write the --out-bag result bag: the input samples, estimates, parameters, prediction errors.

    ``used`` are the identified input samples.  Every output message is stamped with the
    stamp of its input sample; from a bag those are the exact recorded stamps.
    /tcs/meta carries the input's metadata and, per output topic, the model, the source
    and, if the run stopped early, why.
    """
    topic = topic_name(args.topic)
    info = {'model': ident.model.name, 'system': ident.model.system,
            'source': str(args.data), 'source_topic': topic}
    if stopped:
        info['stopped'] = stopped
    meta = {topic: used.meta}
    meta.update({topic_name(o.topic): info for o in OUTPUTS})
    marked = marked_rows(ident, verdicts or [], hist.t.shape[0])
    outputs = {o.topic: (tuple(o.names(ident)), o.rows(ident, hist), *marked[o.topic])
               for o in OUTPUTS}
    progress = Progress(PROG, 'writing %s:' % args.out_bag, enabled=not args.quiet)
    write_results(args.out_bag, used, topic, outputs, meta, stamps_ns=used.ns,
                  storage=args.out_storage, compress=args.out_compress, progress=progress)


def _check_outputs(args) -> None:
    from .report import inputs_of
    check_outputs({'--out-csv': args.out_csv, '--out-bag': args.out_bag, '--save': args.save},
                  inputs_of(args))
    # Before any work: a target that is a symbolic link, a device, a FIFO, a folder, in a
    # folder that cannot be written (or, for --save, a file that is not a save) is refused.
    if args.out_csv:
        _option('--out-csv', check_target, args.out_csv)
    if args.save:
        _option('--save', check_save_target, args.save)
    if args.out_bag and (Path(args.out_bag).exists() or Path(args.out_bag).is_symlink()):
        raise CliError('--out-bag: %s already exists; not overwriting' % args.out_bag)
    results = [topic_name(o.topic) for o in OUTPUTS]
    if args.out_bag and topic_name(args.topic) in results:
        raise CliError('--out-bag: the input topic %s is also a topic of the result bag (%s)'
                       % (topic_name(args.topic), ', '.join(results)))
    if args.out_compress and args.out_storage != 'mcap':
        raise CliError('--out-compress needs --out-storage mcap')


def _option(name: str, check, path: str) -> None:
    """Run ``check(path, probe=True)``; CliError naming the option ``name`` if it refuses."""
    try:
        check(path, probe=True)
    except TcsError as exc:
        raise CliError('%s: %s (nothing was written)' % (name, exc)) from None


def _where(hist, used: SampleStream) -> str:
    if not hist.t.shape[0]:
        return 'no sample was identified'
    last = hist.t.shape[0] - 1
    return 'results and outputs are up to sample %d, t=%r s' % (last, float(used.t[last]))


@dataclass
class Prepared:
    """Samples read and the session built as the options ask, ready to run."""

    stream: SampleStream
    stopped: Optional[str]          # why reading stopped early, if it did
    session: Session
    values: np.ndarray              # (N, len(signal_names)), the model's signals
    truth: Optional[dict]
    alignment: Optional[dict] = None    # several topics: what the alignment rejected
    derived: Optional[dict] = None      # the model's auto values as derived (core/derive.py)


@dataclass
class Identified:
    """What a run gave: the history, the input samples it used, where it stopped."""

    history: History
    used: SampleStream              # the identified input samples, one per history row
    index: np.ndarray               # their indices in the input
    error: Optional[str]
    stopped: Optional[str]


def prepare(args, prog: str = PROG) -> Prepared:
    """Read the data and build the session (the path ``tcs-report`` shares)."""
    mapped = list(args.map)         # every --map, also MODEL=TOPIC:TYPE:FIELD
    stream, stopped, took = _read_any(args)
    model = _load(args, stream)
    check_map(mapped, model)
    truth = merge_truth(args.truth, stream.meta.get('parameters'), str(args.data),
                        tuple(model.physical), model.name)
    saved = load_estimates(args.initial) if args.initial else None
    if not args.quiet and took > 1.0:       # after the model: no progress before an error
        print('%s: read %d samples from %s in %.1f s' % (prog, len(stream), args.data, took),
              file=sys.stderr, flush=True)
    check_gap_factor(args.gap_factor)
    alignment = None
    if isinstance(stream, _Pending):
        pending = stream
        stream = pending.align(model.signals, args, prog)
        values, alignment = stream.values, pending.alignment
    else:
        values = stream.columns(model.signals, key_values(args.map, '--map', numeric=False))
    model, derived = derive_model(model, stream, values)
    ident = Identifier(model, {'type': args.law} if args.law else None)
    session = Session(ident, SampleGate(ident.signal_names, gap_factor=args.gap_factor),
                      policy=args.on_bad_sample)
    if saved is not None:
        for line in resume(session, saved, where=args.initial):
            print('%s: warning: %s' % (prog, line), file=sys.stderr)
    check_stream(args, stream, session.guard, values, ident.signal_names)
    stream, values = compensate(args, stream, values, session)
    return Prepared(stream, stopped, session, values, truth, alignment, derived)


def derive_model(model, stream: SampleStream, values: np.ndarray):
    """Return (model, derived): the model's ``auto`` values set from the samples (core/derive)."""
    if not model.auto:
        return model, None
    good = np.all(np.isfinite(values), axis=1)
    try:
        return resolve(model, np.asarray(stream.t)[good], values[good])
    except DeriveError as exc:
        raise CliError('%s: %s (model %s: %s)'
                       % (stream.source, exc, model.name, unresolved(model))) from None


def delay_settings(args, model) -> dict:
    """Return the delay setting per signal: ``source.<s>.delay`` of --sources, then --delay."""
    given: dict = {}
    if getattr(args, 'sources', None):
        params = node_parameters(args.sources)
        given.update({s: params['source.%s.delay' % s] for s in model.signals
                      if params.get('source.%s.delay' % s) is not None})
    for item in getattr(args, 'delay', None) or ():
        name, sep, value = item.partition('=')
        if not sep:
            given.update(dict.fromkeys(model.signals, name))
        else:
            given[name.strip()] = value
    try:
        return settings(model, given)
    except ValueError as exc:
        raise CliError('--delay: %s' % exc) from None


def compensate(args, stream: SampleStream, values: np.ndarray, session: Session):
    """
    Find each signal's delay and shift the samples by it (docs/trust.md, "Latency").

    Returns the stream and values to identify: the signals shifted by the applied delays,
    the last samples (past the data once shifted) dropped.  The session's guard keeps
    the :class:`~..core.delays.Compensation` (``signal_delays``; ``late`` in the rule).
    """
    model = session.identifier.model
    setting = delay_settings(args, model)
    comp = Compensation.decide(estimate(model, stream.t, values), setting)
    session.guard.compensation = comp
    if not np.any(comp.applied):
        return stream, values
    hold = [model.interpolation.get(s, 'linear') == 'hold' for s in model.signals]
    t, shifted = shift(stream.t, values, comp.applied, hold)
    keep = np.arange(t.shape[0])
    return stream.rows(keep), shifted


def identify(args, prep: Prepared, prog: str = PROG) -> Identified:
    """Feed every sample through the session; say what was dropped (``--on-bad-sample``)."""
    stream, session = prep.stream, prep.session
    progress = Progress(prog, 'identified', enabled=not args.quiet)
    batch = session.feed_batch(stream.ns, prep.values, progress=progress)
    error, stopped = None, prep.stopped
    if batch.stop is not None:
        error = '%s: %s' % (stream.where(batch.stop.index), batch.stop.message)
        stopped = 'stopped at %s' % error
    if batch.index.shape[0] < len(stream) and batch.stop is None and not args.quiet:
        dropped = {r: n for r, n in session.gate.counts.items() if n and r in REJECTED}
        print('%s: dropped %d samples (%s)' % (prog, len(stream) - batch.index.shape[0],
                                               ', '.join('%s %d' % x for x in dropped.items())),
              file=sys.stderr)
    return Identified(batch.history, stream.rows(batch.index), batch.index, error, stopped)


def result(args, prep: Prepared, done: Identified, prog: str = PROG) -> dict:
    """Return the result object (``--json``): the noise and sampling checks, the summary."""
    ident = prep.session.identifier
    noise = None
    if not args.no_noise_check and done.index.shape[0] > 8:
        if not args.quiet and done.index.shape[0] > 1_000_000:
            print('%s: checking noise and sampling bias (up to five more runs; '
                  '--no-noise-check skips them)' % prog, file=sys.stderr, flush=True)
        noise = noise_check(ident, done.used.t, prep.values[done.index])
    prep.session.guard.residual = residual_figures(
        ident.model, done.used.t, prep.values[done.index], done.history.errors,
        float(ident.model.excitation['window']))
    res = summarize(ident, done.history, prep.truth, noise, prep.session.guard)
    res['derived'] = prep.derived
    if prep.alignment is not None:
        res['alignment'] = prep.alignment
    if done.stopped:
        res['error'] = done.error or done.stopped
    return res


def run(args) -> int:
    if is_batch(args):
        return run_batch(args, PROG)
    args.data = args.data[0]
    _check_outputs(args)
    prep = prepare(args)
    ident = prep.session.identifier
    if args.out_csv or args.out_bag:      # per-row trust of the outputs (docs/bags.md)
        prep.session.guard.verdicts = []
    done = identify(args, prep)
    hist, used, stopped = done.history, done.used, done.stopped
    verdicts = prep.session.guard.verdicts
    if args.out_csv:
        write_history(args.out_csv, ident, hist, used, verdicts)
    if args.out_bag:
        write_bag(args, ident, hist, used, stopped, verdicts)
    res = result(args, prep, done)
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(format_result(res))
    if args.save:
        save_estimates(args.save, prep.session)
    if stopped:
        return fail(PROG, '%s; %s' % (stopped, _where(hist, used)))
    return 0


class _Pending:
    """A bag whose signals come from several topics: aligned once the model is known."""

    def __init__(self, path: str, params: dict) -> None:
        self.path = path
        self.params = params
        self.meta: dict = {}
        self.alignment: Optional[dict] = None   # rejection_summary, once aligned

    def __len__(self) -> int:
        return 0

    def align(self, signals, args, prog: str = PROG) -> SampleStream:
        """Read and align the mapped topics (data/multisource.py); print what was dropped."""
        try:
            multi = from_parameters(self.params, signals)
        except SourceError as exc:           # name the file the parameter came from
            raise CliError('--sources %s: %s' % (args.sources, exc) if args.sources
                           else str(exc)) from None
        if multi is None:
            raise CliError('--sources: %s maps no model signal to a topic' % args.sources)
        progress = Progress(prog, 'read', enabled=not args.quiet)
        stamps, values, rejected = read_sources(self.path, multi, progress)
        self.alignment = rejection_summary(multi.aligner, rejected)
        if not stamps.shape[0]:
            raise CliError('%s: no sample could be aligned on %s (%s)%s' % (
                self.path, multi.master, multi.describe(),
                '; %s' % multi.first_missing if multi.first_missing else
                '; first rejection: %s' % rejected[0] if rejected else
                '; no message on %s' % multi.master))
        if not args.quiet:
            print('%s: aligned %d samples on %s (%s)' % (
                prog, stamps.shape[0], multi.master, multi.describe()), file=sys.stderr)
            for line in alignment_lines(self.alignment):
                print('%s: %s' % (prog, line), file=sys.stderr)
            if multi.missing:
                print('%s: %d messages lacked a mapped joint: %s'
                      % (prog, multi.missing, multi.first_missing), file=sys.stderr)
        return SampleStream(stamps / 1e9, tuple(signals), values, self.meta, self.path,
                            stamps_ns=stamps)


def _source_params(args) -> dict:
    """Return the source.*/align.* parameters of --sources, --map T:T:F, --master, --max-age."""
    check_bag_options(args, None)               # before --sources is read
    params = node_parameters(args.sources) if args.sources else {}
    plain = []
    for item in args.map:
        name, sep, value = item.partition('=')
        if sep and value.count(':') == 2 and name:
            topic, kind, field = value.split(':')
            params.update({'source.%s.topic' % name: topic, 'source.%s.type' % name: kind,
                           'source.%s.field' % name: field})
        else:
            plain.append(item)
    if args.master:
        params['align.master'] = args.master
    if args.max_age is not None:
        params['align.max_age'] = args.max_age
    args.map = plain
    several = any(k.startswith('source.') and k.endswith('.topic') and v
                  for k, v in params.items())
    check_bag_options(args, several)
    return params if several else {}


def _read_any(args):
    """Read one stream, or prepare several topics of a bag for alignment."""
    params = _source_params(args)
    if not params:
        return _read(args)
    if args.out_bag:
        raise CliError('--out-bag needs the samples of one topic (not several --map topics)')
    return _Pending(args.data, params), None, 0.0


#: The exceptions that mean bad input to the commands reading data (one line, status 2).
INPUT_ERRORS = (DataError, ModelError, ExpressionError)


def main(argv=None) -> int:
    """Entry point of ``tcs-identify``."""
    return run_main(PROG, run, build_parser().parse_args(argv), INPUT_ERRORS)


if __name__ == '__main__':
    sys.exit(main())
