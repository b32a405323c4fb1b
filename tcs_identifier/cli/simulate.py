# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
tcs-simulate: simulate a plant and write its sampled signals to CSV.

Systems: ``tracking`` (eqs 31-34), ``corrector`` (eq 38), ``layered`` (eqs 1-2). The CSV has
leading ``#`` comment lines (system, true parameters and inputs as JSON, run settings), then
the header ``t,<signal names>`` and one row per sample with full float precision.
"""

import argparse
import json
import math
import os
import sys

from tcs_identifier import __version__
from tcs_identifier.cli.common import CliError, Progress, run_main
from tcs_identifier.core.limits import check_signals, SIGNAL_MAX
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.safeyaml import load_yaml, YamlError
from tcs_identifier.core.systems import NAMES as SYSTEMS, SYSTEMS as REGISTRY
from tcs_identifier.data import DataError, SampleStream, write_bag, write_csv
from tcs_identifier.data.atomic import check_outputs, check_target

PROG = 'tcs-simulate'
CONFIG_KEYS = ('system', 'parameters', 'inputs', 'rate', 'duration', 'noise_std', 'seed',
               'max_step', 'noise_relative')
DEFAULTS = {'duration': 300.0, 'rate': 100.0, 'noise_std': 0.0, 'seed': None,
            'max_step': None, 'noise_relative': 0.0}

EPILOG = """\
systems and their signals (CSV columns after t):
  tracking   g g1 x x1 y y1          parameters a_x b_x a_y b_y k, cross (antisymmetric |
                                     symmetric); inputs g g1
  corrector  g x1 x2 x6              parameters alpha1 beta1 alpha2 mu2 beta2 alpha01
                                     alpha02 beta0; input g
  layered    g1 g2 y1_1 y2_1 ...     structured parameters (layers, cross, channels) from
                                     --config or --param layers=YAML; inputs g1 g2
  two_layer, three_channel, FILE.yaml  a described system (docs/systems.md): its measured
                                     signals; --param NAME=VALUE overrides its parameters

input specs (YAML or JSON; omega in rad/s, phase in rad, every type takes offset):
  2.5                                                  constant
  {type: sine, amplitude: 1.5, omega: 0.314159, phase: 0}
  {type: multisine, components: [{amplitude: 1, omega: 0.2}, {omega: 0.9}]}
  {type: square, amplitude: 1, omega: 0.5}
  {type: chirp, amplitude: 1, omega0: 0.1, omega1: 5, duration: 200, method: linear}
  {type: prbs, amplitude: 1, bit_period: 0.5, seed: 0, order: 10}
  {type: sum, terms: [{type: sine, omega: 1}, 0.5]}

--config FILE.yaml may hold: system, parameters, inputs, rate, duration, noise_std,
noise_relative, seed, max_step; command-line options override it (inputs and parameters
name by name).
Errors are reported on one line and exit with status 2.
See docs/signals_and_plants.md for the full reference.
"""


class _Parser(argparse.ArgumentParser):

    def error(self, message):
        raise CliError(message)


def build_parser():
    """Return the argparse parser of tcs-simulate."""
    p = _Parser(prog=PROG, description='Simulate a two-channel plant of the paper and write '
                'its sampled signals to CSV.', epilog=EPILOG,
                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('system', nargs='?', metavar='SYSTEM',
                   help='tracking | corrector | layered | a described system (a name from '
                   'config/systems or a description .yaml, docs/systems.md); may come from '
                   '--config instead')
    p.add_argument('--duration', type=float, metavar='SECONDS',
                   help='simulated time span [s] (default 300)')
    p.add_argument('--rate', type=float, metavar='HZ',
                   help='sampling rate [Hz]; samples at t_k = k / rate (default 100)')
    p.add_argument('--param', action='append', default=[], metavar='NAME=VALUE',
                   help='set a true parameter (repeatable); VALUE is parsed as YAML')
    p.add_argument('--input', action='append', default=[], metavar='NAME=SPEC',
                   help='set an input signal (repeatable); SPEC is YAML or JSON')
    p.add_argument('--config', metavar='FILE.yaml', help='read settings from a YAML file')
    p.add_argument('--noise', type=float, metavar='STD', dest='noise_std',
                   help='standard deviation of Gaussian noise added to every measured signal '
                   '(default 0)')
    p.add_argument('--noise-relative', type=float, metavar='FRACTION', dest='noise_relative',
                   help='Gaussian noise with a standard deviation of FRACTION times the RMS of '
                   'each measured signal over the run, e.g. 0.05 (default 0; combines with '
                   '--noise as sqrt(noise^2 + (FRACTION RMS)^2))')
    p.add_argument('--seed', type=int, metavar='N', help='seed of the measurement noise')
    p.add_argument('--max-step', type=float, metavar='S', dest='max_step',
                   help='largest RK4 substep [s] (default 1e-3)')
    p.add_argument('-o', '--output', required=True, metavar='OUT',
                   help="output CSV file ('-' for standard output), or with --bag the bag "
                   'directory to create')
    p.add_argument('--bag', action='store_true',
                   help='write a rosbag2 bag (sensor_msgs/JointState on --topic, true '
                   'parameters and inputs on /tcs/meta) instead of CSV')
    p.add_argument('--topic', default='signals', help='bag topic of the samples (default '
                   'signals)')
    p.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap',
                   help='bag storage (default mcap)')
    p.add_argument('--allow-unstable', action='store_true',
                   help='write a diverging run (values beyond 1e12, e.g. to test analysis '
                   'of unstable data) as long as it stays finite; default: refuse it')
    p.add_argument('--quiet', action='store_true', help='no progress messages on stderr')
    p.add_argument('--version', action='version', version='%(prog)s ' + __version__)
    return p


def _yaml(text, what):
    try:
        return load_yaml(text, what)
    except YamlError as exc:
        raise CliError('%s: cannot parse YAML/JSON: %s' % (what, exc.problem)) from None


def _pairs(items, option):
    out = {}
    for item in items:
        name, sep, value = item.partition('=')
        if not sep or not name.strip():
            raise CliError('%s %r: expected NAME=VALUE' % (option, item))
        out[name.strip()] = _yaml(value, '%s %s' % (option, name.strip()))
    return out


def _read_config(path):
    try:
        with open(path, encoding='utf-8') as f:
            data = _yaml(f.read(), 'config %s' % path)
    except OSError as exc:
        raise CliError('cannot read config %s: %s' % (path, exc.strerror or exc)) from None
    if data is None:
        return {}
    if not isinstance(data, dict):
        raise CliError('config %s: expected a mapping of settings' % path)
    for key in data:
        if key not in CONFIG_KEYS:
            raise CliError('config %s: unknown key %r (allowed: %s)'
                           % (path, key, ', '.join(CONFIG_KEYS)))
    for key in ('parameters', 'inputs'):
        if data.get(key) is not None and not isinstance(data[key], dict):
            raise CliError('config %s: %r must be a mapping' % (path, key))
    return data


def resolve_settings(args):
    """Merge defaults, the --config file and command-line options (later wins)."""
    cfg = _read_config(args.config) if args.config else {}
    s = dict(DEFAULTS)
    s.update({k: v for k, v in cfg.items() if k not in ('parameters', 'inputs')})
    for key in DEFAULTS:
        if getattr(args, key) is not None:
            s[key] = getattr(args, key)
    s['system'] = args.system or cfg.get('system')
    if s['system'] is None:
        raise CliError('no SYSTEM given (one of: %s)' % ', '.join(SYSTEMS))
    params = dict(cfg.get('parameters') or {})
    params.update(_pairs(args.param, '--param'))
    inputs = dict(cfg.get('inputs') or {})
    inputs.update(_pairs(args.input, '--input'))
    s['parameters'] = params or None
    s['inputs'] = inputs or None
    for key in ('duration', 'rate', 'noise_std', 'max_step', 'noise_relative'):
        value = s[key]
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, float))
                                  or not math.isfinite(value)):
            raise CliError('%s must be a finite number, got %r' % (key, value))
    if s['duration'] < 0:
        raise CliError('duration must be >= 0, got %r' % s['duration'])
    if s['rate'] <= 0:
        raise CliError('rate must be > 0, got %r' % s['rate'])
    if s['noise_std'] < 0:
        raise CliError('noise std must be >= 0, got %r' % s['noise_std'])
    if s['noise_relative'] < 0:
        raise CliError('relative noise must be >= 0, got %r' % s['noise_relative'])
    if s['seed'] is not None and (isinstance(s['seed'], bool) or not isinstance(s['seed'], int)
                                  or s['seed'] < 0):
        raise CliError('seed must be a non-negative integer, got %r' % (s['seed'],))
    return s


def run_meta(plant, settings):
    """Return the metadata of a run: system, true parameters, structure, inputs, settings."""
    run = {k: settings[k] for k in ('duration', 'rate', 'noise_std', 'noise_relative',
                                    'seed')}
    run['max_step'] = plant.max_step
    meta = {'system': plant.system, 'parameters': plant.parameters}
    if REGISTRY[plant.system].structured:
        meta['structure'] = plant.config
    if getattr(plant, 'cross', 'antisymmetric') != 'antisymmetric':
        meta['cross'] = plant.cross      # the variant of (34) (docs/signals_and_plants.md)
    meta['inputs'] = {name: sig.spec for name, sig in plant.inputs.items()}
    meta['run'] = run
    return meta


def comment_lines(plant):
    """Return the free-text comments of a CSV run: the version and each input described."""
    return ['tcs-simulate %s' % __version__] + [
        'input %s = %s' % (name, sig.describe()) for name, sig in plant.inputs.items()]


def write_output(args, plant, settings, t, values, out=None):
    """Write the run as CSV (to ``out`` or args.output) or, with --bag, as a rosbag2 bag."""
    stream = SampleStream(t, plant.signal_names, values, meta=run_meta(plant, settings))
    try:
        if args.bag:
            write_bag(args.output, stream, topic=args.topic, storage=args.storage)
        else:
            write_csv(out if out is not None else args.output, stream, comment_lines(plant))
    except DataError as exc:
        raise CliError(str(exc)) from None


def _check_output(path):
    """
    Fail early, before a long simulation, if the CSV file cannot be written there.

    The one guard of file outputs (:func:`~tcs_identifier.data.atomic.check_target`): no
    symbolic link, device, FIFO or folder; the folder exists and can be written.
    """
    check_target(path, probe=True)


def _simulate(args, settings):
    plant = make_plant(settings['system'], settings['parameters'], settings['inputs'],
                       settings['max_step'])
    duration = settings['duration']
    report = Progress(PROG, 'simulated', not args.quiet, unit='s')
    t, values = simulate(plant, duration, settings['rate'], settings['noise_std'],
                         settings['seed'], progress=lambda f: report(f * duration, duration),
                         noise_relative=settings['noise_relative'])
    blown = check_signals(t, values, plant.signal_names,
                          math.inf if args.allow_unstable else SIGNAL_MAX)
    if blown:
        hint = '' if args.allow_unstable else ('; --allow-unstable writes a diverging '
                                               'record while it stays finite')
        raise CliError('the simulated plant is unstable: %s; nothing written (check the '
                       'parameters: %s%s)' % (blown, json.dumps(plant.parameters), hint))
    return plant, t, values


def _run(argv):
    args = build_parser().parse_args(argv)
    if args.output != '-':
        inputs = [x for x in (args.config, args.system) if x and os.path.exists(x)]
        check_outputs({'--output': args.output}, inputs)
    settings = resolve_settings(args)
    if args.bag and (args.output == '-' or os.path.exists(args.output)):
        raise CliError('--bag: %s: give a new directory for the bag' % args.output)
    if not args.bag and args.output != '-':
        _check_output(args.output)
    plant, t, values = _simulate(args, settings)
    write_output(args, plant, settings, t, values,
                 sys.stdout if args.output == '-' and not args.bag else None)


def run(argv=None):
    """Run tcs-simulate with argv (default sys.argv[1:]); return the exit status."""
    return run_main(PROG, lambda a: _run(a) or 0, argv, (ValueError,))


def main(argv=None):
    """Console-script entry point (``tcs-simulate``)."""
    sys.exit(run(argv))
