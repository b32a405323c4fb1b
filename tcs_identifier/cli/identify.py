"""
tcs-identify: identify a model from recorded data (CSV or rosbag2), offline.

Runs the same :class:`~tcs_identifier.core.identifier.Identifier` as the ROS node over
every sample, as fast as the machine allows, and prints a table or, with ``--json``,
one JSON object (see :func:`tcs_identifier.core.summary.summarize`).  ``--out-csv`` and
``--out-bag`` write the per-sample results (docs/bags.md).  When the data stop early (a
truncated or damaged bag, a message with other names, a bad sample) the good part is
identified, every output is written up to its last sample, the results are printed, and
one error line says where it stopped (exit status 2).
"""

import argparse
import json
from pathlib import Path
import sys
import time

import numpy as np

from .common import CliError, fail, key_values, Progress, run_main
from .preflight import add_options, check_data, check_truth, to_seconds
from .table import format_result
from ..core.expressions import ExpressionError
from ..core.guarded import Guard
from ..core.identifier import Identifier, SampleError
from ..core.models import load_model, ModelError
from ..core.summary import summarize
from ..data import DataError, PartialDataError, read_data, SampleStream
from ..data.atomic import atomic_path, check_outputs
from ..data.bagfile import topic_name
from ..data.outputs import raw_samples, RESULT_TOPICS, write_results

PROG = 'tcs-identify'


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog=PROG, description='Identify an interconnected system from recorded samples '
        '(CSV with header t,<signals>, or a rosbag2 bag with a sensor_msgs/JointState topic).')
    p.add_argument('data', help='CSV file, bag directory, or .mcap/.db3 file')
    p.add_argument('--model', '-m', help="model: 'tracking', 'corrector' (shipped) or a path "
                   "to a model file; default: the data's recorded system")
    p.add_argument('--json', action='store_true', help='print one JSON object instead of tables')
    p.add_argument('--topic', default='signals', help='JointState topic of a bag (default: '
                   'signals)')
    p.add_argument('--map', action='append', metavar='MODEL=DATA', default=[],
                   help='take model signal MODEL from data column/name DATA (repeatable)')
    p.add_argument('--truth', action='append', metavar='NAME=VALUE', default=[],
                   help='true physical parameter for the error column (repeatable; default: '
                   'the true parameters recorded in the data, if any)')
    p.add_argument('--gamma', type=float, help="override the model's adaptation gain law.gamma")
    p.add_argument('--constant', action='append', metavar='NAME=VALUE', default=[],
                   help='override a model constant, e.g. mu1=2.0 (repeatable)')
    p.add_argument('--out-csv', metavar='FILE', help='write t, estimates, physical parameters '
                   'and prediction errors per sample to a CSV file')
    p.add_argument('--out-bag', metavar='DIR', help='write a rosbag2 bag with the input '
                   'samples and, stamped like them, estimates, parameters and '
                   'prediction_errors (sensor_msgs/JointState; docs/bags.md)')
    p.add_argument('--out-storage', choices=('mcap', 'sqlite3'), default='mcap',
                   help='storage of --out-bag (default mcap)')
    p.add_argument('--out-compress', action='store_true',
                   help='zstd-compress the MCAP chunks of --out-bag')
    p.add_argument('--quiet', '-q', action='store_true', help='no progress messages')
    add_options(p)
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
    if args.gamma is not None:
        if not args.gamma > 0:
            raise CliError('--gamma must be > 0, got %r' % args.gamma)
        overrides['law'] = dict(model.raw.get('law') or {}, gamma=args.gamma)
    if overrides:
        model = load_model(model.source, overrides)
    return model


def write_history(path, ident, hist) -> None:
    """
    Write the per-sample results as CSV: ``t, est_<param>..., par_<physical>..., err_<eq>...``.

    A physical parameter that is undefined at a sample (say k = -th4/th3 while th3 = 0)
    is written as ``nan``.
    """
    names = (['t'] + ['est_' + p for p in ident.parameter_names]
             + ['par_' + p for p in ident.physical_names]
             + ['err_' + o for o in ident.output_names])
    values = np.hstack([hist.t[:, None], hist.theta, ident.physical(hist.theta), hist.errors])
    try:
        with atomic_path(path) as tmp, open(tmp, 'w', encoding='utf-8', newline='') as f:
            f.write('# model: %s\n' % json.dumps(ident.model.name))
            f.write('# system: %s\n' % json.dumps(ident.model.system))
            f.write(','.join(names) + '\n')
            for row in values.tolist():
                f.write(','.join(map(repr, row)) + '\n')
    except OSError as exc:
        raise CliError('%s: cannot write: %s' % (path, exc.strerror)) from None


def _read(args):
    """Read the samples; of a bag that stops early, the good part and where it stopped."""
    start = time.monotonic()
    stopped = None
    try:
        stream = read_data(args.data, args.topic)
    except PartialDataError as exc:
        stream, stopped = exc.stream, str(exc)
    took = time.monotonic() - start
    if not args.quiet and took > 1.0:
        print('%s: read %d samples from %s in %.1f s' % (PROG, len(stream), args.data, took),
              file=sys.stderr, flush=True)
    return stream, stopped


def write_bag(args, ident, hist, stream, stopped) -> None:
    """
    Write the --out-bag result bag: the input samples, estimates, parameters, prediction errors.

    Every output message is stamped with the stamp of its input sample; from a bag those
    are the exact recorded stamps.  /tcs/meta carries the input's metadata and, per output
    topic, the model, the source and, if the run stopped early, why.
    """
    found = None
    if Path(args.data).suffix.lower() != '.csv':
        found = raw_samples(args.data, args.topic, stream)
    topic = found[0] if found else topic_name(args.topic)
    info = {'model': ident.model.name, 'system': ident.model.system,
            'source': str(args.data), 'source_topic': topic}
    if stopped:
        info['stopped'] = stopped
    meta = {topic: stream.meta}
    meta.update({key: info for key in RESULT_TOPICS.values()})
    outputs = {'estimates': (ident.parameter_names, hist.theta),
               'parameters': (ident.physical_names, ident.physical(hist.theta)),
               'prediction_errors': (ident.output_names, hist.errors)}
    progress = Progress(PROG, 'writing %s:' % args.out_bag, enabled=not args.quiet)
    write_results(args.out_bag, stream, topic, outputs, meta,
                  stamps_ns=found[2] if found else None, storage=args.out_storage,
                  compress=args.out_compress, progress=progress)


def _check_outputs(args) -> None:
    inputs = [args.data] + ([args.model] if args.model and Path(args.model).exists() else [])
    check_outputs({'--out-csv': args.out_csv, '--out-bag': args.out_bag}, inputs)
    if args.out_bag and (Path(args.out_bag).exists() or Path(args.out_bag).is_symlink()):
        raise CliError('--out-bag: %s already exists; not overwriting' % args.out_bag)
    if args.out_bag and topic_name(args.topic) in RESULT_TOPICS.values():
        raise CliError('--out-bag: the input topic %s is also a topic of the result bag (%s)'
                       % (topic_name(args.topic), ', '.join(RESULT_TOPICS.values())))
    if args.out_compress and args.out_storage != 'mcap':
        raise CliError('--out-compress needs --out-storage mcap')


def _where(hist) -> str:
    if hist is None or not hist.t.shape[0]:
        return 'no sample was identified'
    last = hist.t.shape[0] - 1
    return 'results and outputs are up to sample %d, t=%r s' % (last, float(hist.t[last]))


def run(args) -> int:
    _check_outputs(args)
    stream, stopped = _read(args)
    model = _load(args, stream)
    ident = Identifier(model)
    values = stream.columns(ident.signal_names, key_values(args.map, '--map', numeric=False))
    truth = key_values(args.truth, '--truth') or check_truth(stream.meta.get('parameters'),
                                                             str(args.data))
    guard = Guard(ident, args.gap_factor)
    t = stream.t = to_seconds(stream.t, args.time_unit)
    check_data(guard, t, values, ident.signal_names, args.gap_factor)
    progress = Progress(PROG, 'identified', enabled=not args.quiet)
    error = None
    try:
        hist = guard.run(t, values, progress=progress)
    except SampleError as exc:
        hist = getattr(exc, 'history', None)
        error = str(exc)
        stopped = '%s: stopped: %s' % (args.data, error)
    if args.out_csv and hist is not None:
        write_history(args.out_csv, ident, hist)
    if args.out_bag and hist is not None:
        write_bag(args, ident, hist, stream, stopped)
    res = summarize(ident, hist, truth, guard)
    if stopped:
        res['error'] = error or stopped
    if args.json:
        print(json.dumps(res, indent=2))
    else:
        print(format_result(res))
    if stopped:
        return fail(PROG, '%s; %s' % (stopped, _where(hist)))
    return 0


def main(argv=None) -> int:
    """Entry point of ``tcs-identify``."""
    return run_main(PROG, run, build_parser().parse_args(argv),
                    (DataError, ModelError, ExpressionError))


if __name__ == '__main__':
    sys.exit(main())
