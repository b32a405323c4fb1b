# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
tcs-demo: the main job, simulate a system and identify it while it runs.

``tcs-demo`` (default) starts ``plant_node`` and ``identifier_node`` as two ROS 2
processes with ``config/SYSTEM.yaml``, faster than real time, shows progress and ends
with the table of true value, estimate and error per parameter
(:mod:`tcs_identifier.cli.live`).  ``tcs-demo --offline`` runs the same plant and the
same identifier in one process through the core, and also prints how the estimates
converge over time; it can use the paper's own input (``--input paper``) and noise.
"""

import argparse
import sys

import numpy as np

from .common import CliError, Progress, run_main
from .live import add_live_options, LIVE_OPTIONS
from .report import check_out, write_report
from .table import format_result
from ..core.derive import resolve
from ..core.identifier import Identifier
from ..core.laws import LAWS
from ..core.models import load_model
from ..core.plants import check_run, make_plant, PlantConfigError, simulate
from ..core.presets import inputs as preset_inputs
from ..core.session import Session
from ..core.summary import summarize
from ..core.systems import SYSTEMS
from ..data.jointstate import seconds_to_ns
from ..report.collect import check_length, ExcitationTrace, from_session

PROG = 'tcs-demo'


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=PROG, description='Simulate a two-channel system and '
                                'identify it with the adaptive laws, printing a convergence '
                                'table and the final estimates.')
    p.add_argument('--system', choices=sorted(n for n, s in SYSTEMS.items() if s.model),
                   default='tracking')
    p.add_argument('--duration', type=float, help='simulated seconds (default: 300 tracking, '
                   '1000 corrector)')
    p.add_argument('--rate', type=float, help='sample rate, Hz (default 100)')
    p.add_argument('--time-scale', type=float, help='live: simulated seconds per wall-clock '
                   'second (default 20)')
    p.add_argument('--offline', action='store_true', help='run plant and identifier in this '
                   'process through the core instead of as two ROS 2 nodes')
    p.add_argument('--input', choices=('rich', 'paper'), help="offline: 'rich', several sines "
                   "per channel (default), or 'paper', the paper's single sinusoid (shows what "
                   'is not identifiable)')
    p.add_argument('--noise', type=float, help='offline: measurement noise std (default 0)')
    p.add_argument('--noise-relative', type=float, metavar='FRACTION',
                   help="offline: noise std as a fraction of each signal's RMS (default 0)")
    p.add_argument('--law', choices=sorted(LAWS),
                   help="adaptation law (default: the model file's; docs/laws.md)")
    p.add_argument('--report', metavar='DIR', help="also write the run's figures and "
                   'index.html to DIR (tcs-report, docs/report.md)')
    add_live_options(p, suppress=True)
    return p


def convergence_table(ident, hist, truth, checkpoints) -> str:
    """Relative error (%) of each physical parameter at a few instants."""
    names = ident.physical_names
    phys = ident.physical(hist.theta)
    lines = ['Convergence (relative error of the physical estimates, %)',
             '  %8s ' % 't [s]' + ''.join('%12s' % n for n in names)]
    for tc in checkpoints:
        k = min(int(np.searchsorted(hist.t, tc)), hist.t.shape[0] - 1)
        row = []
        for i, n in enumerate(names):
            v = phys[k, i]
            row.append('%12s' % ('%+.3f' % (100 * (v - truth[n]) / truth[n])
                                 if np.isfinite(v) else 'n/a'))
        lines.append('  %8.0f ' % hist.t[k] + ''.join(row))
    return '\n'.join(lines)


def run_offline(args) -> int:
    """Simulate, identify and print the convergence table, all in this process."""
    inputs = preset_inputs(args.system, args.input or 'rich')
    duration = SYSTEMS[args.system].duration if args.duration is None else args.duration
    args.rate = 100.0 if args.rate is None else args.rate
    args.noise = args.noise or 0.0
    if not duration > 0:
        raise CliError('--duration must be > 0, got %r' % duration)
    if not args.rate > 0:
        raise CliError('--rate must be > 0, got %r' % args.rate)
    check_run(duration, args.rate, args.noise, args.noise_relative or 0.0)
    out = check_out(args.report) if args.report else None
    plant = make_plant(args.system, None, inputs)
    model = load_model(args.system)
    run = None
    if model.auto:      # its auto values come from the data: this run's (docs/models.md)
        run = simulate(plant, duration, args.rate, noise_std=args.noise, seed=1,
                       noise_relative=args.noise_relative or 0.0)
        cols = dict(zip(plant.signal_names, run[1].T))
        model = resolve(model, run[0], np.column_stack([cols[s] for s in model.signals]))[0]
    session = Session(Identifier(model, {'type': args.law} if args.law else None))
    ident = session.identifier
    problem = session.guard.check_period(1.0 / args.rate, hint=False)   # the preflight
    if problem:
        raise CliError('--rate %g: %s' % (args.rate, problem))
    if out is not None:             # before simulating: a report needs one window at least
        check_length(np.array([0.0, duration]), ident, 'tcs-demo --offline --report')
    print('%s: simulating %s for %g s at %g Hz (%s input), then identifying with the %s '
          'model' % (PROG, args.system, duration, args.rate, args.input or 'rich', args.system),
          file=sys.stderr)
    t, v = run or simulate(plant, duration, args.rate, noise_std=args.noise, seed=1,
                           noise_relative=args.noise_relative or 0.0)
    cols = dict(zip(plant.signal_names, v.T))
    values = np.column_stack([cols[s] for s in ident.signal_names])
    trace = None
    if out is not None:             # the report reads the excitation during the one run
        trace = ExcitationTrace.attach(session, t.shape[0])
    batch = session.feed_batch(seconds_to_ns(t), values, progress=Progress(PROG, 'identified'))
    hist = batch.history
    checkpoints = np.linspace(0, duration, 11)[1:]
    print(convergence_table(ident, hist, plant.parameters, checkpoints))
    print()
    res = summarize(ident, hist, plant.parameters, guard=session.guard)
    print(format_result(res))
    if out is not None:
        # The report shows this run: the same summary, trust labels and estimates.
        data = from_session(session, batch, values, res, trace, plant.parameters,
                            'tcs-demo --offline (%s, %s input)'
                            % (args.system, args.input or 'rich'))
        print('%s: report: %s' % (PROG, write_report(data, out)), file=sys.stderr)
    if res['disturbances']['diverged']:
        raise CliError('the result is not reliable: the law diverged at t=%g s'
                       % res['disturbances']['diverged']['t'])
    return 0


def run(args) -> int:
    """Run the job the options ask for."""
    if args.offline:
        given = [n for n in LIVE_OPTIONS if hasattr(args, n)]
        if given:
            raise CliError('--%s is an option of the live job (without --offline)'
                           % given[0].replace('_', '-'))
        return run_offline(args)
    for name in ('input', 'noise', 'noise_relative'):
        if getattr(args, name) is not None:
            raise CliError('--%s needs --offline (the live job takes its plant from '
                           'config/%s.yaml)' % (name.replace('_', '-'), args.system))
    from .live import main as live_main
    argv = ['--system', args.system]
    for name in ('duration', 'rate', 'time_scale', 'law', 'report') + LIVE_OPTIONS:
        if getattr(args, name, None) is not None:
            value = getattr(args, name)
            argv += ['--' + name.replace('_', '-'),
                     value if isinstance(value, str) else str(value)]
    return live_main(argv)


def main(argv=None) -> int:
    """Entry point of ``tcs-demo``."""
    return run_main(PROG, run, build_parser().parse_args(argv), (PlantConfigError,))


if __name__ == '__main__':
    sys.exit(main())
