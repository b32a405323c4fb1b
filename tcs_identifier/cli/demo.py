"""
tcs-demo: the main job, simulate a system and identify it, printing how the estimates converge.

``tcs-demo`` (default) runs the plant and the identifier offline through the core, in
one process; ``tcs-demo --live`` runs them as two ROS 2 nodes (see
:mod:`tcs_identifier.cli.live`).  Both end with the table of true value, estimate and
error per parameter, and name the parameters the data could not identify.
"""

import argparse
import sys

import numpy as np

from .common import CliError, Progress, run_main
from .table import format_result
from ..core.identifier import Identifier
from ..core.plants import make_plant, PlantConfigError, simulate
from ..core.presets import inputs as preset_inputs, PRESETS
from ..core.summary import summarize

PROG = 'tcs-demo'

DEFAULT_DURATION = {'tracking': 300.0, 'corrector': 1000.0}


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog=PROG, description='Simulate a two-channel system and '
                                'identify it with the adaptive laws, printing a convergence '
                                'table and the final estimates.')
    p.add_argument('--system', choices=sorted(PRESETS), default='tracking')
    p.add_argument('--input', choices=('rich', 'paper'), default='rich',
                   help="'rich': several sines per channel (default); 'paper': the paper's "
                   'single sinusoid (shows what is not identifiable)')
    p.add_argument('--duration', type=float, help='simulated seconds (default: 300 tracking, '
                   '1000 corrector)')
    p.add_argument('--rate', type=float, default=100.0, help='sample rate, Hz (default 100)')
    p.add_argument('--noise', type=float, default=0.0, help='measurement noise std')
    p.add_argument('--live', action='store_true', help='run plant_node and identifier_node as '
                   'two ROS 2 processes instead (tcs_identifier.cli.live)')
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
    inputs = preset_inputs(args.system, args.input)
    duration = args.duration or DEFAULT_DURATION[args.system]
    if not (duration > 0 and args.rate > 0):
        raise CliError('--duration and --rate must be > 0')
    plant = make_plant(args.system, None, inputs)
    print('%s: simulating %s for %g s at %g Hz (%s input), then identifying with the %s '
          'model' % (PROG, args.system, duration, args.rate, args.input, args.system),
          file=sys.stderr)
    t, v = simulate(plant, duration, args.rate, noise_std=args.noise, seed=1)
    ident = Identifier(args.system)
    cols = dict(zip(plant.signal_names, v.T))
    hist = ident.run(t, np.column_stack([cols[s] for s in ident.signal_names]),
                     progress=Progress(PROG, 'identified'))
    checkpoints = np.linspace(0, duration, 11)[1:]
    print(convergence_table(ident, hist, plant.parameters, checkpoints))
    print()
    print(format_result(summarize(ident, hist, plant.parameters)))
    return 0


def run(args) -> int:
    """Run the job the options ask for."""
    if args.live:
        from .live import main as live_main
        return live_main(['--system', args.system])
    return run_offline(args)


def main(argv=None) -> int:
    """Entry point of ``tcs-demo``."""
    return run_main(PROG, run, build_parser().parse_args(argv), (PlantConfigError,))


if __name__ == '__main__':
    sys.exit(main())
