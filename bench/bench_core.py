# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Benchmark of the identification core (not a test): this checkout against a git reference.

Run from the repository after ``. scripts/env.sh``::

    python bench/bench_core.py                  # this checkout against main
    python bench/bench_core.py --ref HEAD~3 --repeat 3 --model corrector

The reference's ``tcs_identifier`` package is taken with ``git archive REF`` into a
temporary folder.  Each version runs in a subprocess of its own (two versions of one
package cannot share a process), alternately, ``--repeat`` times; the best figure of
each is kept, so both are measured in this one run on the same data.  Measured, on a
noise-free run of the model's system (rich input, 100 Hz), after the kernels compiled:

- ``batch``: ``Identifier.run`` over ``--batch`` samples with the history recorded, as
  ``tcs-identify`` calls it: samples/s;
- ``step``: ``Identifier.step(t, values)`` once per sample with ``values`` a list of
  floats, as identifier_node calls it per message, over ``--steps`` samples: us/sample;
- ``padasip``: when padasip is installed, its ``FilterRLS`` on a regression of 4
  parameters, ``predict`` + ``adapt`` per sample: us/sample (the library a Python user
  would reach for).

Times are CPU times of the measuring process (``time.process_time``): on a machine
shared with other work they are far steadier than wall-clock times.

Printed: one line per figure with both versions and the ratio (new / reference for
samples/s, reference / new for us/sample: above 1 means this checkout is faster).
"""

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time

ROOT = Path(__file__).resolve().parents[1]


def worker(model: str, data: str, batch: int, steps: int) -> dict:
    """Measure one version (the ``tcs_identifier`` first on sys.path): the figures."""
    import numpy as np
    from tcs_identifier.core.identifier import Identifier
    arrays = np.load(data)
    t, v = arrays['t'], arrays['v']
    ident = Identifier(model)
    v = v[:, [list(arrays['names']).index(s) for s in ident.signal_names]]
    ident.run(t[:100], v[:100])                      # compile / load the kernels
    ident.reset()
    ident.step(t[0], v[0].tolist())
    ident.step(t[1], v[1].tolist())
    best = None
    for _ in range(3):
        ident.reset()
        start = time.process_time()
        ident.run(t[:batch], v[:batch])
        took = time.process_time() - start
        best = took if best is None else min(best, took)
    rows = v[:steps].tolist()
    times = t[:steps].tolist()
    best_step = None
    for _ in range(3):
        ident.reset()
        step = ident.step
        start = time.process_time()
        for ti, row in zip(times, rows):
            step(ti, row)
        took = time.process_time() - start
        best_step = took if best_step is None else min(best_step, took)
    return {'batch': batch / best, 'step': 1e6 * best_step / steps,
            'estimates': ident.estimates.tolist()}


def padasip_cost(samples: int = 20000, n: int = 4):
    """Return padasip FilterRLS(n) predict+adapt cost [us/sample], or None if absent."""
    try:
        import padasip
    except ImportError:
        return None
    import numpy as np
    rng = np.random.default_rng(1)
    x = rng.standard_normal((samples, n))
    d = x @ rng.standard_normal(n)
    f = padasip.filters.FilterRLS(n=n, mu=0.99, w='zeros')
    start = time.process_time()
    for k in range(samples):
        f.predict(x[k])
        f.adapt(d[k], x[k])
    return 1e6 * (time.process_time() - start) / samples


def _run_worker(src: Path, args, data: str) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src) + os.pathsep + os.environ.get('PYTHONPATH', ''))
    out = subprocess.run([sys.executable, str(Path(__file__).resolve()), '--worker',
                          '--model', args.model, '--data', data, '--batch', str(args.batch),
                          '--steps', str(args.steps)], env=env, capture_output=True,
                         text=True, cwd=tempfile.gettempdir(), check=False)
    if out.returncode:
        raise SystemExit('bench_core: the worker for %s failed:\n%s' % (src, out.stderr))
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None) -> int:
    """Entry point: parse, simulate the data, run both versions, print the figures."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--ref', default='main', help='git reference to compare with (main)')
    p.add_argument('--model', default='tracking', help='model / system (tracking)')
    p.add_argument('--batch', type=int, default=200000, help='samples of the batch run')
    p.add_argument('--steps', type=int, default=20000, help='samples of the step loop')
    p.add_argument('--repeat', type=int, default=2, help='alternations of the versions')
    p.add_argument('--worker', action='store_true', help=argparse.SUPPRESS)
    p.add_argument('--data', help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.model, args.data, args.batch, args.steps)))
        return 0
    sys.path.insert(0, str(ROOT))
    import numpy as np
    from tcs_identifier.core.plants import make_plant, simulate
    from tcs_identifier.core.presets import inputs
    with tempfile.TemporaryDirectory(prefix='bench_core_') as tmp:
        plant = make_plant(args.model, None, inputs(args.model, 'rich'))
        n = max(args.batch, args.steps)
        t, v = simulate(plant, (n - 1) / 100.0, 100.0)
        data = os.path.join(tmp, 'data.npz')
        np.savez(data, t=t, v=v, names=np.array(plant.signal_names))
        ref = Path(tmp) / 'ref'
        ref.mkdir()
        archive = subprocess.run(['git', '-C', str(ROOT), 'archive', args.ref, 'tcs_identifier',
                                  'config'], capture_output=True, check=True).stdout
        subprocess.run(['tar', '-x', '-C', str(ref)], input=archive, check=True)
        figures = {'ref': [], 'new': []}
        for _ in range(args.repeat):
            figures['ref'].append(_run_worker(ref, args, data))
            figures['new'].append(_run_worker(ROOT, args, data))
        pad = padasip_cost()
    old = {'batch': max(f['batch'] for f in figures['ref']),
           'step': min(f['step'] for f in figures['ref'])}
    new = {'batch': max(f['batch'] for f in figures['new']),
           'step': min(f['step'] for f in figures['new'])}
    diff = float(np.max(np.abs(np.subtract(figures['ref'][0]['estimates'],
                                           figures['new'][0]['estimates']))))
    print('bench_core: model %s, %d batch samples, %d step samples, best of %d alternations'
          % (args.model, args.batch, args.steps, args.repeat))
    print('core batch  [samples/s]  %s: %10.0f   this checkout: %10.0f   ratio %.2f'
          % (args.ref, old['batch'], new['batch'], new['batch'] / old['batch']))
    print('live step   [us/sample]  %s: %10.2f   this checkout: %10.2f   ratio %.2f'
          % (args.ref, old['step'], new['step'], old['step'] / new['step']))
    if pad is not None:
        print('padasip FilterRLS(n=4) predict+adapt [us/sample]: %.2f' % pad)
    else:
        print('padasip: not installed (pip install padasip) - figure omitted')
    print('largest estimate difference %s vs this checkout after the step loop: %.3g'
          % (args.ref, diff))
    return 0


if __name__ == '__main__':
    sys.exit(main())
