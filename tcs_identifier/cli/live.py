# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The main job over ROS 2: plant_node and identifier_node as two processes.

Starts ``identifier_node`` and ``plant_node`` with the same parameter file
(``config/tracking.yaml`` by default), lets the plant run a fixed simulated time faster
than real time, prints a progress line every few seconds (simulated time, samples, the
largest parameter error so far) and ends with a table of true value, estimate and
relative error per physical parameter and the parameters the data did not identify.
It reads everything from the topics, as any ROS user could: ``parameters``,
``true_parameters`` and ``/diagnostics``.  Exit status: 0, 1 if a node failed, 2 for bad
usage or configuration (also a rate x time_scale above ``--max-throughput``, refused up
front), 3 when samples were lost or the law diverged, which makes the result unreliable
(docs/trust.md), 130 when interrupted.
"""

import argparse
import math
import os
from pathlib import Path
import sys
import tempfile
import time
from typing import Optional

from tcs_identifier.cli.common import CliError, fail, run_main
from tcs_identifier.core.models import load_model
from tcs_identifier.core.safeyaml import load_yaml_file, YamlError
from tcs_identifier.core.systems import SYSTEMS
from tcs_identifier.nodes.processes import claim_domain, DEMO_DOMAINS, NodeProcess, ros_env
from tcs_identifier.nodes.processes import share_file

PROG = 'tcs-demo'
#: Trust reasons that mean samples were lost (docs/trust.md, rules 3 and 7).
LOSS_REASONS = ('lost ', 'gap at t=', 'samples lost at t=')
QUIET_AFTER_PLANT = 3.0
OUTPUTS_PER_S = 200.0
MAX_THROUGHPUT = 3000.0
"""Samples/s (rate x time_scale) tcs-demo asks of the two nodes at most, unless
``--max-throughput`` says otherwise: about a third of the 9300/s identifier_node sustained
without loss on a quiet 2-core machine (docs/nodes.md, Benchmark), leaving room for
plant_node, this viewer and other work on the same cores (measured at a load average of
5-6: 2500/s lost nothing, 5000/s lost 1.8 % of the samples)."""


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    p = argparse.ArgumentParser(
        prog=PROG, description='Run plant_node and identifier_node as two ROS 2 processes '
        'and report how well the identifier recovers the plant parameters.')
    p.add_argument('--system', choices=sorted(n for n, s in SYSTEMS.items() if s.model),
                   default='tracking',
                   help='which shipped parameter file config/SYSTEM.yaml to use '
                   '(default tracking)')
    p.add_argument('--duration', type=float,
                   help='simulated seconds (default 300 tracking, 1000 corrector)')
    p.add_argument('--time-scale', type=float, default=20.0,
                   help='simulated seconds per wall-clock second (default 20)')
    p.add_argument('--rate', type=float, help="sample rate in Hz (default: the file's)")
    p.add_argument('--law', help="identifier_node's adaptation law (default: the file's)")
    p.add_argument('--report', metavar='DIR', help='also record the samples (recorder) and '
                   "write the run's figures and index.html to DIR (tcs-report)")
    add_live_options(p)
    return p


#: The options only the live job has (tcs-demo passes them on; ``add_live_options``).
LIVE_OPTIONS = ('params_file', 'progress_every', 'domain_id', 'max_throughput', 'log_dir')


def add_live_options(p: argparse.ArgumentParser, suppress: bool = False) -> None:
    """
    Add the options of :data:`LIVE_OPTIONS` to ``p``.

    ``suppress``: leave an option out of the parsed namespace unless it is given (tcs-demo
    forwards only those given, and refuses them with ``--offline``).
    """
    def default(value):
        return argparse.SUPPRESS if suppress else value

    p.add_argument('--params-file', type=Path, default=default(None),
                   help='live: a parameter file with plant_node and identifier_node sections '
                   '(instead of --system)')
    p.add_argument('--progress-every', type=float, default=default(3.0),
                   help='live: seconds between progress lines (default 3)')
    p.add_argument('--domain-id', '--ros-domain', type=int, dest='domain_id',
                   default=default(None),
                   help='live: ROS_DOMAIN_ID for the nodes and this command (default: a free '
                   'private one of %d-%d, so two demos on one machine do not hear each '
                   'other; the nodes and the topics of the run are on it only)'
                   % (DEMO_DOMAINS[0], DEMO_DOMAINS[-1]))
    p.add_argument('--max-throughput', type=float, default=default(MAX_THROUGHPUT),
                   metavar='SAMPLES_PER_S',
                   help='live: refuse a --rate x --time-scale above this many samples/s '
                   '(default %g: what identifier_node keeps up with on a 2-core machine; '
                   'raise it on a faster one: lost samples still end with exit status 3)'
                   % MAX_THROUGHPUT)
    p.add_argument('--log-dir', type=Path, default=default(None),
                   help="live: folder for the nodes' output (default: a temporary folder)")


def _section(data, node):
    for key in ('/**/' + node, node, '/' + node, '/**'):
        block = (data or {}).get(key)
        if isinstance(block, dict) and isinstance(block.get('ros__parameters'), dict):
            return block['ros__parameters']
    return {}


def read_params_file(path: Path):
    """Return (plant parameters, identifier parameters) of a ROS parameter file."""
    try:
        data = load_yaml_file(path)
    except YamlError as exc:
        raise CliError(str(exc)) from None
    if not isinstance(data, dict):
        raise CliError('%s: not a ROS parameter file' % path)
    return _section(data, 'plant_node'), _section(data, 'identifier_node')


class Watcher:
    """Subscriptions of the main job: estimates, true parameters, diagnostics."""

    def __init__(self, context):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.node import Node
        from sensor_msgs.msg import JointState

        from tcs_identifier.nodes import qos

        self.node = Node('tcs_live', context=context)
        self.estimate = None
        self.truth = None
        self.status = None
        self.estimates_received = 0
        # Depth 1: a viewer wants the newest estimate; when this process is busy, DDS
        # replaces older ones instead of queueing them (RELIABLE still delivers the last).
        self.node.create_subscription(JointState, 'parameters', self._on_estimate,
                                      qos.output_qos(1))
        self.node.create_subscription(JointState, 'true_parameters', self._on_truth,
                                      qos.latched_qos())
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag,
                                      qos.output_qos())

    def _on_estimate(self, msg):
        self.estimate = msg
        self.estimates_received += 1

    def _on_truth(self, msg):
        self.truth = dict(zip(msg.name, msg.position))

    def _on_diag(self, msg):
        for status in msg.status:
            if status.name.split(':')[0].endswith('identifier_node'):
                self.status = status

    def values(self):
        """Return the key-values of the latest diagnostics (empty before the first)."""
        if self.status is None:
            return {}
        return {kv.key: kv.value for kv in self.status.values}

    def sim_time(self):
        """Return the stamp of the newest estimate (topic or diagnostics) in s, or None."""
        times = []
        if self.estimate is not None:
            times.append(self.estimate.header.stamp.sec
                         + self.estimate.header.stamp.nanosec * 1e-9)
        try:
            times.append(float(self.values().get('last stamp [s]')))
        except (TypeError, ValueError):
            pass
        return max(times) if times else None

    def errors(self):
        """Return relative errors of the latest estimate against the truth, by name."""
        if self.estimate is None or not self.truth:
            return {}
        out = {}
        for name, value in zip(self.estimate.name, self.estimate.position):
            if name in self.truth:
                true = self.truth[name]
                out[name] = abs(value - true) / abs(true) if true else abs(value - true)
        return out


def _pct(x):
    if x is None or not math.isfinite(x):
        return 'n/a'
    return '%.3g %%' % (100.0 * x)


def progress_line(watcher, wall0):
    """Return one progress line."""
    t = watcher.sim_time()
    samples = watcher.values().get('samples processed', '0')
    errs = watcher.errors()
    if errs:
        name = max(errs, key=lambda k: errs[k] if math.isfinite(errs[k]) else math.inf)
        worst = 'max parameter error %s (%s)' % (_pct(errs[name]), name)
    else:
        worst = 'max parameter error n/a'
    return ('[%5.1f s] simulated t = %s   samples %s   %s'
            % (time.monotonic() - wall0, '%.1f s' % t if t is not None else '-', samples,
               worst))


def final_table(watcher, untrusted=None):
    """
    Return the result table as text.

    ``untrusted``: a reason that holds for every parameter (samples were lost in this run),
    printed as ``n/a (reason)`` whatever the node's last diagnostics say.
    """
    values = watcher.values()
    est = {k[len('estimate '):]: float(v) for k, v in values.items()
           if k.startswith('estimate ')}
    if not est and watcher.estimate is not None:
        est = dict(zip(watcher.estimate.name, watcher.estimate.position))
    truth = watcher.truth or {}
    names = list(est) or list(truth)
    rows = [('parameter', 'true value', 'estimate', 'rel. error', 'identifiable', 'trusted')]
    for name in names:
        ident = values.get('identifiable ' + name, '?')
        trusted = values.get('trusted ' + name) == 'true' and untrusted is None
        reason = untrusted or values.get('reason ' + name, '?')
        true = truth.get(name)
        value = est.get(name)
        err = None
        if true is not None and value is not None:
            err = abs(value - true) / abs(true) if true else abs(value - true)
        std = values.get('std ' + name, 'n/a')
        shown = 'n/a' if value is None or not trusted else '%.6g' % value + (
            '' if std == 'n/a' else ' \u00b1 %.2g' % float(std))
        rows.append((name, '%.6g' % true if true is not None else '-', shown,
                     _pct(err) if trusted else '-',
                     {'true': 'yes', 'false': 'NO'}.get(ident, ident),
                     'yes' if trusted else 'n/a (%s)' % reason))
    widths = [max(len(r[i]) for r in rows) for i in range(6)]
    lines = ['  '.join(c.ljust(w) if i == 0 else c.rjust(w)
                       for i, (c, w) in enumerate(zip(r, widths))) for r in rows]
    lines.insert(1, '  '.join('-' * w for w in widths))
    weak = [k[len('identifiable '):] for k, v in values.items()
            if k.startswith('identifiable ') and v == 'false'
            and k[len('identifiable '):] not in est]
    lines.append('')
    lines.append('not identifiable (model parameters): %s' % (', '.join(weak) or 'none'))
    absent = [k for k in truth if est and k not in est]
    if absent:
        lines.append('not in the model (true parameters it does not estimate; see '
                     '`tcs-model show SYSTEM`): %s' % ', '.join(absent))
    lines.append('diagnostics: %s' % (watcher.status.message if watcher.status else 'none'))
    lines.append('law: %s' % values.get('law', 'unknown'))
    return '\n'.join(lines)


def feasible(rate: float, time_scale: float, ceiling: float) -> None:
    """
    Refuse (CliError, exit 2) a stream of ``rate x time_scale`` samples/s above ``ceiling``.

    Asked for more than the nodes carry, DDS drops samples from the identifier's queue:
    the README's ``--rate 1000 --time-scale 50`` once received 206k of 600k samples and
    ended with a_y = -3.5e20.  Refusing before any node starts is better than a run whose
    result cannot be trusted; the message names the option that lowers the load.
    """
    load = rate * time_scale
    if load <= ceiling:
        return
    scale = math.floor(ceiling / rate * 100.0) / 100.0
    raise CliError(
        '--rate %g x --time-scale %g asks for %.6g samples/s, more than the %.6g/s '
        '(--max-throughput) identifier_node keeps up with on this kind of machine '
        '(docs/nodes.md): samples would be lost and no estimate could be trusted; use '
        '--time-scale %s or less at %g Hz (or a lower --rate; --max-throughput N on a '
        'faster machine)' % (rate, time_scale, load, ceiling,
                             '%g' % scale if scale > 0 else 'a smaller value', rate))


def _count(values, key) -> int:
    try:
        return int(values.get(key, 0))
    except (TypeError, ValueError):
        return 0


def lost_reason(values, sent: Optional[int] = None) -> Optional[str]:
    """
    Return how samples were lost in this run, in one line, or None if none were.

    From the identifier's last diagnostics: samples it never received (``sent`` minus
    ``samples received``), lost samples counted from the stamp steps and the messages the
    middleware reported lost (``lost samples``), gaps (a burst lost, ``gaps``).  A demo's
    plant sends every sample, so any of these means the nodes did not keep up.
    """
    received = _count(values, 'samples received') if 'samples received' in values else None
    missing = sent - received if sent is not None and received is not None else 0
    lost, gaps = _count(values, 'lost samples'), _count(values, 'gaps')
    reported = _count(values, 'lost messages (middleware)')
    parts = []
    if missing > 0:
        parts.append('the identifier received %d of %d samples' % (received, sent))
    if lost:
        parts.append('%d lost samples counted (%d reported by the middleware)'
                     % (lost, reported) if reported else '%d lost samples counted' % lost)
    if gaps:
        parts.append('%d gaps' % gaps)
    return '; '.join(parts) or None


def unreliable(values, sent: Optional[int] = None) -> int:
    """
    Return 3 (and say why) when loss or divergence make the result unreliable, else 0.

    Read from the identifier's last diagnostics, with the trust rule's own verdicts
    (docs/trust.md): the law diverged; any sample was lost (:func:`lost_reason`, with the
    ``sent`` count when known: the demo's plant sends every one), or a parameter is
    untrusted because samples were lost; or there are no diagnostics at all.  Estimates
    untrusted for other reasons (warming up, not excited) read ``n/a`` in the table and
    keep status 0.
    """
    lost = lost_reason(values, sent) if values else None
    if not values or 'lost samples' not in values:
        why = 'no diagnostics from identifier_node'
    elif values.get('diverged', 'no') != 'no':
        why = 'the law diverged %s' % values['diverged']
    else:
        lossy = [(k[len('reason '):], v) for k, v in values.items()
                 if k.startswith('reason ') and v.startswith(LOSS_REASONS)]
        if not lossy and lost is None:
            return 0
        why = 'samples were lost: %s' % (lost or lossy[0][1])
        if lossy:
            why += ' (%s: %s)' % (', '.join(k for k, _ in lossy), lossy[0][1])
        why += ('; the nodes did not keep up with --rate x --time-scale (a busy machine?): '
                'try a smaller --time-scale')
    print('%s: error: the result is not reliable: %s' % (PROG, why), file=sys.stderr)
    return 3


def _caught_up(watcher, expected):
    return watcher.values().get('samples received') == str(expected)


def _drain(executor, watcher, expected):
    """Spin until the identifier reported every sample, or nothing arrived for a while."""
    quiet = time.monotonic()
    last = None
    while time.monotonic() - quiet < QUIET_AFTER_PLANT and not _caught_up(watcher, expected):
        executor.spin_once(timeout_sec=0.05)
        now = (watcher.estimates_received, watcher.values().get('samples received'))
        if now != last:
            last, quiet = now, time.monotonic()


def _run(args, env, log_dir):
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor

    if args.report:
        from .report import check_out
        check_out(args.report)
    if args.params_file is None and load_model(SYSTEMS[args.system].model).auto:
        raise CliError('--system %s: its model derives values from a recording of the plant '
                       '(derive_from, docs/robot.md); run it with --offline, or give '
                       '--params-file' % args.system)
    params = args.params_file or share_file('config/%s.yaml' % args.system)
    plant_cfg, _ = read_params_file(params)
    system = plant_cfg.get('system', args.system)
    duration = args.duration or SYSTEMS[system].duration
    rate = args.rate or float(plant_cfg.get('rate', 100.0))
    if not (duration > 0 and rate > 0 and args.time_scale > 0):
        raise CliError('--duration, --rate and --time-scale must be > 0')
    if not args.max_throughput > 0:
        raise CliError('--max-throughput must be > 0, got %g' % args.max_throughput)
    feasible(rate, args.time_scale, args.max_throughput)
    expected = int(round(duration * rate)) + 1
    limit = duration / args.time_scale * 3.0 + 60.0
    plant_args = ['--params-file', str(params), '-p', 'duration:=%r' % float(duration),
                  '-p', 'time_scale:=%r' % float(args.time_scale),
                  '-p', 'wait_for_subscribers:=%d' % (2 if args.report else 1)]
    if args.rate:
        plant_args += ['-p', 'rate:=%r' % float(args.rate)]
    print('%s: %s for %g s simulated at %g Hz, time_scale %g (about %.0f s); parameter file '
          '%s; node output in %s; ROS_DOMAIN_ID %s' % (
              PROG, system, duration, rate, args.time_scale, duration / args.time_scale,
              params, log_dir, os.environ.get('ROS_DOMAIN_ID', '0')), flush=True)
    context = Context()
    rclpy.init(context=context)
    executor = SingleThreadedExecutor(context=context)
    watcher = Watcher(context)
    executor.add_node(watcher.node)
    # About 200 estimates per second are plenty to watch; the final figures come from
    # /diagnostics, which reports the estimates at the last sample.
    every = max(1, int(round(rate * args.time_scale / OUTPUTS_PER_S)))
    ident_args = ['--params-file', str(params), '-p', 'publish_every:=%d' % every]
    if args.law:
        ident_args += ['-p', 'law:=%s' % args.law]
    ident = NodeProcess('identifier_node', ident_args, env,
                        log_dir / 'identifier_node.log', limit)
    plant = recorder = None
    try:
        if args.report:
            recorder = start_recorder(log_dir, expected, env, limit)
        plant = NodeProcess('plant_node', plant_args, env, log_dir / 'plant_node.log', limit)
        wall0 = time.monotonic()
        next_line = wall0 + args.progress_every
        failed = None
        while plant.poll() is None:
            executor.spin_once(timeout_sec=0.05)
            if ident.poll() is not None:
                failed = ident
                break
            if time.monotonic() >= next_line:
                next_line += args.progress_every
                print(progress_line(watcher, wall0), flush=True)
        if failed is None and plant.poll() != 0:
            failed = plant
        if failed is None:
            _drain(executor, watcher, expected)
            print(progress_line(watcher, wall0), flush=True)
        rc_ident = ident.stop()
        if failed is None and rc_ident != 0:
            failed = ident
        if failed is not None:
            rc = failed.poll()
            print('%s: error: %s failed (exit status %s); its last output:\n%s'
                  % (PROG, failed.name, rc, failed.tail()), file=sys.stderr)
            return 2 if rc == 2 else 1
        print()
        values = watcher.values()
        lost = lost_reason(values, expected)
        print(final_table(watcher, 'samples lost in this run' if lost else None))
        print('samples: sent %d, received %s, rejected %s, lost %s, gaps %s, estimates '
              'received here %d' % (expected, values.get('samples received', '?'),
                                    values.get('rejected samples', '?'),
                                    values.get('lost samples', '?'), values.get('gaps', '?'),
                                    watcher.estimates_received))
        status = unreliable(values, expected)
        if recorder is not None:
            return live_report(args, recorder, params, system, watcher.truth, log_dir,
                               expected) or status
        return status
    finally:
        for proc in (plant, ident, recorder):
            if proc is not None and proc.poll() is None:
                proc.stop()
        executor.shutdown()
        watcher.node.destroy_node()
        rclpy.try_shutdown(context=context)


def start_recorder(log_dir: Path, samples: int, env, limit: float) -> NodeProcess:
    """Start a recorder of the samples topic into ``log_dir/run`` (for ``--report``)."""
    return NodeProcess('recorder', ['-p', 'output:=%s' % (log_dir / 'run'),
                                    '-p', 'max_samples:=%d' % samples], env,
                       log_dir / 'recorder.log', limit)


def live_report(args, recorder: NodeProcess, params: Path, system: str, truth, log_dir: Path,
                expected: int):
    """
    Close the recording and run ``tcs-report`` on it; return its exit status.

    A recording that lost samples (a recorder that could not keep up) gives no report:
    identifying across the gaps would show estimates the live identifier never had.
    """
    from .report import main as report_main
    from ..data import DataError, read_bag
    rc = recorder.stop()
    if rc not in (0, None):
        print(recorder.tail(), file=sys.stderr)
        return fail(PROG, 'recorder failed (exit status %s); its last output above' % rc, 1)
    try:
        recorded = len(read_bag(log_dir / 'run'))
    except DataError as exc:
        return fail(PROG, '--report: %s' % exc, 1)
    if recorded != expected:
        return fail(PROG, '--report: the recorder kept %d of %d samples (it could not keep up: '
                    'a busy machine?); no report from a recording with gaps; try a smaller '
                    '--time-scale, or tcs-demo --offline --report' % (recorded, expected), 1)
    _, ident_cfg = read_params_file(params)
    argv = [str(log_dir / 'run'), '--model', str(ident_cfg.get('model', system)),
            '--out', str(args.report), '--quiet'] + (['--law', args.law] if args.law else [])
    for name, value in sorted((truth or {}).items()):
        argv += ['--truth', '%s=%r' % (name, float(value))]
    print('%s: report of the recorded run (%s):' % (PROG, log_dir / 'run'), flush=True)
    return report_main(argv)


def main(argv=None) -> int:
    """Run the main job; return the exit status."""
    args = build_parser().parse_args(argv)
    if args.params_file is not None and not args.params_file.is_file():
        return fail(PROG, '%s: parameter file not found' % args.params_file)
    if args.domain_id is None:
        # Held until this process ends (the lock file of the domain stays locked).
        args.domain_id, args.domain_lock = claim_domain(DEMO_DOMAINS)
        if args.domain_id is None:
            print('%s: warning: every private domain %d-%d is taken; using ROS_DOMAIN_ID=%s'
                  % (PROG, DEMO_DOMAINS[0], DEMO_DOMAINS[-1],
                     os.environ.get('ROS_DOMAIN_ID', '0')), file=sys.stderr)
    elif not 0 <= args.domain_id <= 232:
        return fail(PROG, '--domain-id must be in 0..232 (Fast DDS), got %d' % args.domain_id)
    log_dir = args.log_dir or Path(tempfile.mkdtemp(prefix='tcs-demo-'))
    log_dir.mkdir(parents=True, exist_ok=True)
    env = ros_env(args.domain_id, os.environ.get('ROS_LOG_DIR') or str(log_dir / 'ros'))
    os.environ.update({k: env[k] for k in ('FASTRTPS_DEFAULT_PROFILES_FILE',
                                           'RMW_IMPLEMENTATION', 'ROS_LOG_DIR')})
    for name in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_STATIC_PEERS', 'ROS_LOCALHOST_ONLY'):
        os.environ.pop(name, None)
    if args.domain_id is not None:
        os.environ['ROS_DOMAIN_ID'] = str(args.domain_id)
    return run_main(PROG, lambda a: _run(a, env, log_dir), args)


if __name__ == '__main__':
    sys.exit(main())
