# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Measurement (not a test): the pan_tilt family against MuJoCo, with default options.

Run from the repository after ``. scripts/env.sh`` (mujoco from requirements-test.txt)::

    python bench/bench_pan_tilt.py

The MuJoCo pan-tilt unit of test/mujoco_pan_tilt.py (two position-servo joints with
damping, armature, springs and a spring between them; 120 s at 200 Hz) for both parameter
sets (inertias 10x apart), identified by ``tcs-identify --model pan_tilt`` with no option
(rls, chi and the window derived) and with ``--law gradient``; then the light set with
time scaled by 0.05 and 20 and amplitudes by 1e-3 and 1e3.  Printed per run: the relative
error [%] of every physical parameter against the values the MJCF implies, whether all
are trusted, and what was derived (docs/robot.md).
"""

import json
from pathlib import Path
import sys
import tempfile

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))
import mujoco_pan_tilt as mp  # noqa: E402, I100 - the test folder's helper, through sys.path
from tcs_identifier.cli import identify  # noqa: E402, I100


def run(folder, t, signals, truth, ts=1.0, amplitude=1.0, law=None):
    """Identify one scaled run; return (errors [%], all trusted, derived)."""
    data = {k: amplitude * v / (ts if k in ('y1_1', 'y2_1') else 1.0)
            for k, v in signals.items()}
    path = Path(folder) / 'run.csv'
    mp.write_csv(path, t * ts, data)
    args = [str(path), '--model', 'pan_tilt', '--json', '--quiet']
    out = Path(folder) / 'out.json'
    with open(out, 'w') as stream:
        saved, sys.stdout = sys.stdout, stream
        try:
            identify.main(args + (['--law', law] if law else []))
        finally:
            sys.stdout = saved
    res = json.loads(out.read_text())
    power = {'a': 1, 'b': 2}
    errors = {k: 100.0 * (res['parameters'][k] - v / ts ** power.get(k[0], 0))
              / (v / ts ** power.get(k[0], 0)) for k, v in truth.items()}
    return errors, all(res['trusted'][k] for k in truth), res['derived']


def main() -> int:
    """Print the tables."""
    names = None
    with tempfile.TemporaryDirectory() as folder:
        for name in sorted(mp.SETS):
            t, signals, truth = mp.simulate(mp.SETS[name])
            if names is None:
                names = list(truth)
                print('%-6s %-9s %6s %6s ' % ('set', 'law', 'time', 'ampl')
                      + ' '.join('%9s' % k for k in names) + '  trusted  chi  window')
            for law in (None, 'gradient'):
                cases = [(1.0, 1.0)]
                if name == 'light' and law is None:
                    cases += [(0.05, 1e-3), (0.05, 1e3), (20.0, 1e-3), (20.0, 1e3)]
                for ts, amp in cases:
                    err, ok, der = run(folder, t, signals, truth, ts, amp, law)
                    chi = der['chi']['y1_1'] if der else float('nan')
                    print('%-6s %-9s %6g %6g ' % (name, law or 'default', ts, amp)
                          + ' '.join('%9.4f' % err[k] for k in names)
                          + '  %-7s %5.3g %7.3g' % (ok, chi, der['window'] if der else 0))
    return 0


if __name__ == '__main__':
    sys.exit(main())
