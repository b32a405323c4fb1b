# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Soak run: one hour of simulated time at 1 kHz through identifier_node (not a test).

Starts plant_node (noise-free, ``config/tracking.yaml``, 1 kHz, faster than real time) and
identifier_node as two processes, samples identifier_node's resident memory every few
seconds and its ``/diagnostics`` estimates at every ``--checkpoint`` simulated seconds,
and prints:

* samples sent, received and lost (the node's own counts), gaps, trusted or not;
* resident memory after the warm-up and at the end, its maximum, and the slope of a
  least-squares line through the samples after the first tenth (MiB per simulated hour):
  bounded memory is a slope near zero;
* the estimates at each checkpoint and their largest relative change between the first
  checkpoint after convergence and the end (noise-free data: no drift).

Usage (after ``. scripts/env.sh``; ROS_DOMAIN_ID as for any manual run)::

    python bench/soak.py [--duration 3600] [--rate 1000] [--time-scale 6]

Exit status 0 if every sample arrived, memory grew by less than ``--max-growth`` MiB and
no estimate drifted by more than ``--max-drift`` (relative) after convergence; else 1.
"""

import argparse
import os
from pathlib import Path
import sys
import tempfile
import time

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(Path(__file__).resolve().parent))

from benchargs import parser  # noqa: E402, I100


def rss_mib(pid: int) -> float:
    """Return the resident set size of process ``pid`` in MiB (nan if it is gone)."""
    try:
        for line in Path('/proc/%d/status' % pid).read_text().splitlines():
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return float('nan')


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    return parser(__doc__, (
        ('--duration', 3600.0, 'simulated seconds'),
        ('--rate', 1000.0, 'sample rate [Hz]'),
        ('--time-scale', 6.0, 'simulated seconds per wall-clock second'),
        ('--checkpoint', 300.0, 'simulated seconds between estimate checkpoints'),
        ('--max-growth', 20.0, 'largest accepted memory growth after the warm-up [MiB]'),
        ('--max-drift', 1e-3, 'largest accepted relative change of an estimate after '
                              'convergence')))


def main(argv=None) -> int:
    """Run the soak; print the figures; return the exit status."""
    args = build_parser().parse_args(argv)
    sys.path.insert(0, str(ROOT))
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    from tcs_identifier.cli.live import Watcher
    from tcs_identifier.nodes.processes import NodeProcess, ros_env

    log_dir = Path(tempfile.mkdtemp(prefix='tcs-soak-'))
    env = ros_env(None, str(log_dir / 'ros'))
    params = ROOT / 'config' / 'tracking.yaml'
    expected = int(round(args.duration * args.rate)) + 1
    limit = args.duration / args.time_scale * 3.0 + 120.0
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    watcher = Watcher(context)
    executor.add_node(watcher.node)
    every = max(1, int(round(args.rate * args.time_scale / 200.0)))
    ident = NodeProcess('identifier_node', ['--params-file', str(params), '-p',
                                            'publish_every:=%d' % every], env,
                        log_dir / 'identifier_node.log', limit)
    plant = NodeProcess('plant_node', [
        '--params-file', str(params), '-p', 'rate:=%r' % args.rate,
        '-p', 'duration:=%r' % args.duration, '-p', 'time_scale:=%r' % args.time_scale,
        '-p', 'noise_std:=0.0', '-p', 'wait_for_subscribers:=1'], env,
        log_dir / 'plant_node.log', limit)
    print('soak: %g s simulated at %g Hz, time scale %g (about %.0f s); logs in %s'
          % (args.duration, args.rate, args.time_scale, args.duration / args.time_scale,
             log_dir), flush=True)
    memory = []          # (simulated t, MiB)
    checkpoints = []     # (simulated t, {name: estimate})
    next_cp = args.checkpoint
    wall0 = time.monotonic()
    next_mem = wall0
    try:
        while plant.poll() is None and ident.poll() is None:
            executor.spin_once(timeout_sec=0.05)
            now = time.monotonic()
            t = watcher.sim_time()
            if now >= next_mem and t is not None:
                next_mem = now + 2.0
                memory.append((t, rss_mib(ident.node_pid())))
            values = watcher.values()
            if t is not None and t >= next_cp and values:
                est = {k[len('estimate '):]: float(v) for k, v in values.items()
                       if k.startswith('estimate ')}
                checkpoints.append((t, est))
                print('[%6.0f s] t = %7.1f s  RSS %.1f MiB  %s' % (
                    now - wall0, t, memory[-1][1] if memory else float('nan'),
                    '  '.join('%s %.6g' % kv for kv in est.items())), flush=True)
                next_cp += args.checkpoint
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline and watcher.values().get(
                'samples received') != str(expected):
            executor.spin_once(timeout_sec=0.05)
        values = watcher.values()
    finally:
        for proc in (plant, ident):
            if proc.poll() is None:
                proc.stop()
        executor.shutdown()
        watcher.node.destroy_node()
        rclpy.try_shutdown(context=context)
    return report(args, expected, values, memory, checkpoints)


def report(args, expected, values, memory, checkpoints) -> int:
    """Print the figures; return the exit status."""
    ok = True
    received = values.get('samples received', '?')
    print()
    trusted = [k[len('trusted '):] for k, v in values.items()
               if k.startswith('trusted ') and v == 'true']
    print('samples: sent %d, received %s, lost %s, gaps %s; trusted: %s'
          % (expected, received, values.get('lost samples', '?'), values.get('gaps', '?'),
             ' '.join(trusted) or 'none'))
    if checkpoints:
        truth = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}
        final = checkpoints[-1][1]
        print('final relative errors: %s' % '  '.join(
            '%s %.2e' % (k, abs(final[k] - v) / v) for k, v in truth.items() if k in final))
    ok &= received == str(expected)
    mem = np.array([m for m in memory if np.isfinite(m[1])])
    if mem.shape[0] >= 4:
        tail = mem[mem[:, 0] >= mem[-1, 0] * 0.1]
        slope = np.polyfit(tail[:, 0], tail[:, 1], 1)[0] * 3600.0 if tail.shape[0] > 2 else 0
        growth = tail[-1, 1] - tail[0, 1]
        print('memory: %.1f MiB after the warm-up, %.1f MiB at the end, max %.1f MiB; '
              'slope %.2f MiB per simulated hour'
              % (tail[0, 1], tail[-1, 1], mem[:, 1].max(), slope))
        ok &= growth < args.max_growth
    if len(checkpoints) >= 2:
        names = list(checkpoints[-1][1])
        first = next((c for c in checkpoints if c[0] >= 600.0), checkpoints[0])
        drift = {n: abs(checkpoints[-1][1][n] - first[1][n]) / abs(first[1][n])
                 for n in names if first[1].get(n)}
        print('drift of the estimates from t = %.0f s to t = %.0f s: %s'
              % (first[0], checkpoints[-1][0],
                 '  '.join('%s %.2e' % kv for kv in drift.items())))
        ok &= max(drift.values(), default=0.0) < args.max_drift
    print('soak: %s' % ('PASS' if ok else 'FAIL'))
    return 0 if ok else 1


if __name__ == '__main__':
    os.environ.setdefault('PYTHONUNBUFFERED', '1')
    sys.exit(main())
