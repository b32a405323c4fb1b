# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Regenerate the shipped sample bags in bags/ from the simulated plants.

Each bag is one noise-free simulation of a paper system (tracking, eqs
31-34; corrector, eq 38) with the paper's default parameters, sampled at
t_k = k / rate and written as one sensor_msgs/JointState per sample on
/signals, with system, true parameters and input specs on /tcs/meta, in
zstd-compressed MCAP.  Usage (from the repository root, after
``. scripts/env.sh``)::

    python scripts/make_bags.py                    # every bag, into bags/
    python scripts/make_bags.py --only tracking_rich --out /tmp/bags

An existing bag is not overwritten: delete it first.  bags/README.md
describes the bags.
"""

import argparse
from pathlib import Path
import sys

from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.data import DataError
from tcs_identifier.data.outputs import BagWriter

#: name: (system, input preset, duration [s], rate [Hz])
BAGS = {
    'tracking_rich': ('tracking', 'rich', 300.0, 100.0),
    'tracking_paper': ('tracking', 'paper', 300.0, 20.0),
    'corrector_rich': ('corrector', 'rich', 1000.0, 100.0),
    'corrector_paper': ('corrector', 'paper', 1000.0, 20.0),
}
TOPIC = '/signals'


def make_bag(path: Path, system: str, preset: str, duration: float, rate: float) -> int:
    """Simulate one run and write it as a bag; return the number of samples."""
    plant = make_plant(system, None, inputs(system, preset))
    t, values = simulate(plant, duration, rate)
    stamps = [round(k * 1e9 / rate) for k in range(len(t))]
    meta = {    # the layout of tcs-simulate --bag, plus where the bag came from
        'system': system,
        'parameters': dict(plant.parameters),
        'inputs': {name: signal.spec for name, signal in plant.inputs.items()},
        'run': {'duration': duration, 'rate': rate, 'noise_std': 0.0, 'seed': None,
                'max_step': plant.max_step},
        'input_preset': preset,
        'made_by': 'scripts/make_bags.py',
    }
    with BagWriter(path, compress=True) as writer:
        writer.write_meta({TOPIC: meta}, stamps[0])
        writer.write_samples({TOPIC: (plant.signal_names, values)}, stamps)
    return len(t)


def main(argv=None) -> int:
    """Write the bags asked for; return the exit status."""
    parser = argparse.ArgumentParser(description='Regenerate the shipped sample bags.')
    parser.add_argument('--out', default=str(Path(__file__).resolve().parent.parent / 'bags'),
                        help='folder for the bags (default: the repository bags/)')
    parser.add_argument('--only', nargs='+', choices=sorted(BAGS), default=sorted(BAGS),
                        help='bags to write (default: all)')
    args = parser.parse_args(argv)
    for name in args.only:
        path = Path(args.out) / name
        try:
            count = make_bag(path, *BAGS[name])
        except DataError as exc:
            print('make_bags: error: %s' % exc, file=sys.stderr)
            return 2
        size = sum(f.stat().st_size for f in path.iterdir())
        print('%s: %d samples, %.2f MB' % (path, count, size / 1e6))
    return 0


if __name__ == '__main__':
    sys.exit(main())
