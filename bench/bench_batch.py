# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Benchmark of batches (not a test): one process per bag, a batch, --jobs 2, Dask 1 and 2 workers.

Run from the repository after ``. scripts/env.sh``::

    python bench/bench_batch.py                  # shipped bags + 8 generated, 2 rounds each
    python bench/bench_batch.py --generated 16 --duration 300 --rounds 3

The inputs are the four shipped bags (bags/) and ``--generated`` bags of a simulated
fleet of tracking systems (rich input, 100 Hz, ``--duration`` s, a_x drawn within
+-0.5 % of 1.2 from seed 1, the last robot's a_x 10 % higher), written like
scripts/make_bags.py writes the shipped ones.  Each configuration runs the real command
(``tcs-identify INPUTS... --json --quiet``) as a subprocess; timed:

- ``processes``: one ``tcs-identify BAG --json`` process per bag, one after the other
  (what a user had before: ``xargs``), and from it the start-up per bag:
  (processes - serial) / bags;
- ``serial``: one ``tcs-identify`` process for the whole batch;
- ``--jobs 2``: the batch on a local pool of 2 worker processes;
- ``dask 1`` / ``dask 2``: the batch on a loopback Dask cluster
  (:class:`tcs_identifier.fleet.loopback.LoopbackCluster`) of 1 and 2 worker processes,
  started before the clock starts (in the first round each worker still imports the
  package and loads its kernels at its first task; later rounds find them warm).

The four batch configurations run interleaved, ``--rounds`` times (so each round sees about
the same load of a shared machine); per configuration the best is kept, the per-round
ratios are printed, and the target is judged on the median of the paired rounds' ratios (a
load that changes between rounds moves both runs of a round alike); each batch's JSON Lines
must be byte-identical to the serial run's. One more batch on the 2-worker cluster through
the library (:func:`tcs_identifier.fleet.pool.cluster`) gives each worker's tasks and their
CPU time: total CPU / the busiest worker's is what 2 workers can gain over 1 on an idle
machine. Printed: the times, each worker's kernels loaded and the ratios serial / --jobs 2
and dask 1 / dask 2 (target: 2 workers at least 1.7x one), the load average before and
after, and the outliers ``tcs-report --fleet`` finds.
"""

import argparse
import functools
import json
import os
from pathlib import Path
import random
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from tcs_identifier.cli import identify as identify_cli  # noqa: E402
from tcs_identifier.core import kernel  # noqa: E402
from tcs_identifier.core.plants import make_plant, simulate  # noqa: E402
from tcs_identifier.core.presets import inputs  # noqa: E402
from tcs_identifier.data.bagwriter import BagWriter  # noqa: E402
from tcs_identifier.fleet import pool  # noqa: E402
from tcs_identifier.fleet.loopback import LoopbackCluster  # noqa: E402
from tcs_identifier.fleet.pool import connect  # noqa: E402
from tcs_identifier.fleet.task import failed, run_item  # noqa: E402

TOPIC = '/signals'
SHIPPED = ['bags/tracking_rich', 'bags/tracking_paper', 'bags/corrector_rich',
           'bags/corrector_paper']


def make_fleet(folder: Path, count: int, duration: float) -> list:
    """Write ``count`` tracking bags of a fleet (the last robot off); return their paths."""
    rng = random.Random(1)
    paths = []
    for k in range(count):
        a_x = 1.2 * (1.10 if k == count - 1 else 1.0 + rng.uniform(-0.005, 0.005))
        plant = make_plant('tracking', {'a_x': a_x}, inputs('tracking', 'rich'))
        t, values = simulate(plant, duration, 100.0)
        stamps = [round(j * 1e9 / 100.0) for j in range(len(t))]
        path = folder / ('robot%02d' % k)
        with BagWriter(path, compress=True) as writer:
            writer.write_meta({TOPIC: {'system': 'tracking',
                                       'parameters': dict(plant.parameters),
                                       'made_by': 'bench/bench_batch.py'}}, stamps[0])
            writer.write_samples({TOPIC: (plant.signal_names, values)}, stamps)
        paths.append(str(path))
    return paths


def run(argv) -> tuple:
    """Run a command; return (seconds, stdout, exit status)."""
    start = time.monotonic()
    done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
    return time.monotonic() - start, done.stdout, done.returncode


def identify(bags, *extra):
    """Run ``tcs-identify BAGS... --json --quiet EXTRA``; return (seconds, stdout, status)."""
    return run([sys.executable, '-m', 'tcs_identifier.cli.identify'] + list(bags)
               + ['--json', '--quiet'] + list(extra))


def worker_split(bags, address) -> dict:
    """Run the batch on the cluster through the library; return (tasks, CPU, wall) per worker."""
    options = identify_cli.build_parser().parse_args(list(bags) + ['--json'])
    options.data = None
    fn = functools.partial(run_item, options)
    per: dict = {}
    items = [(b, str(ROOT)) for b in bags]
    for outcome in pool.cluster(fn, items, address, failed, pool.largest_first(bags)):
        n, c, w = per.get(outcome.worker, (0, 0.0, 0.0))
        per[outcome.worker] = (n + 1, c + outcome.cpu, w + outcome.seconds)
    return per


def main(argv=None) -> int:
    """Run the benchmark; print the figures."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--generated', type=int, default=8, help='generated bags (default 8)')
    p.add_argument('--duration', type=float, default=300.0,
                   help='seconds per generated bag (default 300)')
    p.add_argument('--rounds', type=int, default=2, help='runs per configuration (best kept)')
    args = p.parse_args(argv)
    print('load average before: %.2f %.2f %.2f (%d cores)' % (os.getloadavg() + (os.cpu_count(),)))
    with tempfile.TemporaryDirectory(prefix='bench_batch_') as tmp:
        bags = SHIPPED + make_fleet(Path(tmp), args.generated, args.duration)
        print('%d bags: %d shipped, %d generated (tracking, %g s at 100 Hz)'
              % (len(bags), len(SHIPPED), args.generated, args.duration))
        kernel_cache = os.environ.get('TCS_KERNEL_CACHE') or str(kernel.cache_dir())
        print('kernel cache (numba on-disk cache beside it): %s' % kernel_cache)
        identify(bags[:1])                                  # warm numba's on-disk cache

        def separately():
            start = time.monotonic()
            for bag in bags:
                identify([bag])
            return time.monotonic() - start, None, None
        processes = separately()
        with LoopbackCluster(workers=1) as one, LoopbackCluster(workers=2) as two:
            configs = {'serial': (), '--jobs 2': ('--jobs', '2'),
                       'dask 1': ('--scheduler', one.address),
                       'dask 2': ('--scheduler', two.address)}
            rounds = {name: [] for name in configs}
            for _ in range(args.rounds):        # interleaved: each round sees the same load
                for name, extra in configs.items():
                    rounds[name].append(identify(bags, *extra))
            split = worker_split(bags, two.address)
            loaded = {}
            for workers, cluster in ((1, one), (2, two)):
                client = connect(cluster.address)
                loaded[workers] = sorted(client.run(kernel.loaded).values())
                client.close()
        results = {'processes': processes}
        results.update({name: min(runs, key=lambda r: r[0]) for name, runs in rounds.items()})
        ratios = sorted(a[0] / b[0] for a, b in zip(rounds['dask 1'], rounds['dask 2']))
        print("dask 1 / dask 2 per round: %s (the first round includes the workers' "
              'start-up: imports, kernels)' % ', '.join(
                  '%.2f' % (a[0] / b[0]) for a, b in zip(rounds['dask 1'], rounds['dask 2'])))
        print('serial / --jobs 2 per round: %s' % ', '.join(
            '%.2f' % (a[0] / b[0]) for a, b in zip(rounds['serial'], rounds['--jobs 2'])))
        serial = results['serial'][1]
        for name, (seconds, out, status) in results.items():
            same = '' if out is None else ('  identical to serial' if out == serial
                                           else '  DIFFERENT FROM SERIAL')
            print('%-10s %7.2f s  %5.2f s/bag%s' % (name, seconds, seconds / len(bags), same))
        startup = (results['processes'][0] - results['serial'][0]) / len(bags)
        print('start-up per bag (one process each - serial batch) / bags: %.2f s' % startup)
        print('kernels loaded per worker: dask 1 %s, dask 2 %s' % (loaded[1], loaded[2]))
        cpu = sorted(split.values(), reverse=True)
        print('dask 2, one more batch through the library: (tasks, CPU s, wall s) per worker %s;'
              ' CPU-bound bound on the speed-up: total CPU / busiest worker = %.2f'
              % (', '.join('(%d, %.2f, %.2f)' % x for x in cpu),
                 sum(x[1] for x in cpu) / max(x[1] for x in cpu)))
        print('serial / --jobs 2: %.2f' % (results['serial'][0] / results['--jobs 2'][0]))
        ratio = results['dask 1'][0] / results['dask 2'][0]
        median = ratios[len(ratios) // 2]
        print('dask 1 / dask 2: median of the paired rounds %.2f (target >= 1.7: %s), best of '
              'each %.2f' % (median, 'met' if median >= 1.7 else 'NOT MET', ratio))
        runs = Path(tmp) / 'runs.jsonl'
        runs.write_text(serial)
        run([sys.executable, '-m', 'tcs_identifier.cli.report', '--fleet', str(runs), '--out',
             str(Path(tmp) / 'fleet'), '--quiet'])
        flagged = []
        with open(Path(tmp) / 'fleet' / 'fleet.csv') as f:
            header = f.readline().strip().split(',')
            for line in f:
                row = dict(zip(header, line.strip().split(',')))
                if row.get('outlier') == 'true':
                    flagged.append('%s %s' % (Path(row['source']).name, row['parameter']))
        status = json.dumps(sorted({r[2] for r in results.values() if r[2] is not None}))
        print('exit statuses: %s; fleet outliers: %s' % (status, ', '.join(flagged) or 'none'))
    print('load average after: %.2f %.2f %.2f' % os.getloadavg())
    return 0


if __name__ == '__main__':
    sys.exit(main())
