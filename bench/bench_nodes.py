# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Benchmark of plant_node and identifier_node as separate processes (not a test).

Run from the repository after ``. scripts/env.sh``::

    python bench/bench_nodes.py                  # 100 Hz and 1 kHz, then the sustained rates
    python bench/bench_nodes.py --rates 1000 --duration 20 --skip-saturation

Real-time runs (per rate): the plant stamps samples with the system clock (``start_time
-1``, ``time_scale 1``): sample k is stamped with the instant it falls due.  Printed:
samples sent and received by the identifier, the identifier's CPU % (from /proc), and the
latency from sample stamp (median, p99, max) to

- the publication of the sample's outputs by identifier_node (its own count, read from
  ``/diagnostics``: system clock after the last output is published minus the stamp);
- the estimate arriving here on ``parameters`` (one more hop);
- in a second run without the identifier, the sample itself arriving here on ``signals``
  (plant_node's wake-up lateness plus one hop);
- one DDS hop alone (a publisher that sleeps until each send and stamps at send time);
- a bare Python loop that sleeps until each due instant (no ROS): the lateness of waking
  up on time, the floor under any paced stream on this machine.

Maximum sustained rate: a flood publisher (a process that publishes pre-computed
tracking samples, 1 ms apart in stamp, at a set rate) feeds the subscriber for
``--window`` s per trial at 1000/s, then 25 % more each trial until a sample is lost, then
``--bisections`` geometric bisections between the last lossless and the first lossy rate:
the highest rate received without loss.  This runs for two empty subscribers (processes
that only count: one spun by ``rclpy.spin``, one by the EventsExecutor) and for
identifier_node, in the same run; the ratios are the identifier's maximum sustained rate
relative to what rclpy delivers on this machine.
"""

import argparse
import json
import os
from pathlib import Path
import statistics
import struct
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(Path(__file__).resolve().parent))

from benchargs import parser  # noqa: E402, I100
from tcs_identifier.nodes.processes import NodeProcess, ros_env  # noqa: E402
from tcs_identifier.nodes.runtime import freeze_heap, spin_with  # noqa: E402

CLK_TCK = os.sysconf('SC_CLK_TCK')
STAMP = struct.Struct('<iI')    # header.stamp of a little-endian CDR JointState


def cpu_seconds(pid):
    """Return user + system CPU seconds of a process (0 if it is gone)."""
    try:
        fields = Path('/proc/%d/stat' % pid).read_text().rsplit(')', 1)[1].split()
    except OSError:
        return 0.0
    return (int(fields[11]) + int(fields[12])) / CLK_TCK


def percentile(values, q):
    """Return the nearest-rank q-th percentile, q in 0..100."""
    if not values:
        return float('nan')
    s = sorted(values)
    k = min(len(s) - 1, max(0, int(round(q / 100.0 * len(s) + 0.5)) - 1))
    return s[k]


class Probe:
    """The benchmark's own node: latency of estimates or samples, and the diagnostics."""

    def __init__(self, context, topic):
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.node import Node
        from sensor_msgs.msg import JointState

        from tcs_identifier.nodes import qos

        self.node = Node('bench_probe', context=context)
        self.latencies = []
        self.diag = {}
        self.rates = []
        if topic:   # raw: the stamp is read from the CDR bytes, no message object made
            self.node.create_subscription(JointState, topic, self._on_msg,
                                          qos.sample_qos('reliable', 1000), raw=True)
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag,
                                      qos.output_qos())

    def _on_msg(self, raw):
        now = time.time_ns()
        sec, nanosec = STAMP.unpack_from(raw, 4)
        self.latencies.append((now - sec * 1_000_000_000 - nanosec) * 1e-6)

    def _on_diag(self, msg):
        for status in msg.status:
            if 'identifier_node' in status.name:
                self.diag = {kv.key: kv.value for kv in status.values}
                self.rates.append(float(self.diag.get('sample rate [Hz]', 'nan')))


def identifier_args(args):
    """Return the identifier's ROS arguments."""
    return ['-p', 'diagnostics_period:=1.0', '-p', 'executor:=%s' % args.executor]


def spin_for(executor, seconds):
    """Spin the executor for ``seconds``."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        executor.spin_once(timeout_sec=0.02)


def realtime_run(args, env, log_dir, rate, topic, context):
    """Run plant and identifier in real time; return the figures of this run."""
    from rclpy.experimental import EventsExecutor

    probe = Probe(context, topic)
    executor = EventsExecutor(context=context)
    executor.add_node(probe.node)
    ident = NodeProcess('identifier_node', identifier_args(args), env,
                        log_dir / ('identifier_%g_%s.log' % (rate, topic)), 120 + args.duration)
    waiting = 2 if topic == 'signals' else 1
    spin_for(executor, 1.0)
    plant = NodeProcess('plant_node', ['-p', 'rate:=%r' % float(rate), '-p', 'start_time:=-1.0',
                                       '-p', 'duration:=%r' % float(args.duration),
                                       '-p', 'wait_for_subscribers:=%d' % waiting],
                        env, log_dir / ('plant_%g_%s.log' % (rate, topic)), 120 + args.duration)
    try:
        while plant.poll() is None and not probe.latencies:
            executor.spin_once(timeout_sec=0.01)
        pid = ident.node_pid()
        cpu0, wall0 = cpu_seconds(pid), time.monotonic()
        while plant.poll() is None:
            executor.spin_once(timeout_sec=0.02)
        cpu1, wall1 = cpu_seconds(pid), time.monotonic()
        expected = int(round(args.duration * rate)) + 1
        end = time.monotonic() + 3.0
        while time.monotonic() < end and probe.diag.get('samples received') != str(expected):
            executor.spin_once(timeout_sec=0.05)
        spin_for(executor, 1.2)
        received = probe.diag.get('samples received', '?')
        return {'rate': rate, 'topic': topic, 'sent': expected, 'received': received,
                'probe_received': len(probe.latencies),
                'cpu_percent': 100.0 * (cpu1 - cpu0) / (wall1 - wall0),
                'latency_median_ms': statistics.median(probe.latencies)
                if probe.latencies else float('nan'),
                'latency_p99_ms': percentile(probe.latencies, 99),
                'latency_max_ms': max(probe.latencies) if probe.latencies else float('nan'),
                'publication': {q: _float(probe.diag.get('latency %s since start [ms]' % q))
                                for q in ('median', 'p99', 'max')},
                'plant_rc': plant.poll()}
    finally:
        plant.stop()
        ident.stop()
        executor.shutdown()
        probe.node.destroy_node()


def _float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return float('nan')


def timer_alone(rate, seconds):
    """Print the lateness (ms) of a bare Python loop sleeping until each due instant."""
    import threading

    wake = threading.Event()
    late = []
    t0 = time.monotonic() + 0.01
    for k in range(int(rate * seconds)):
        due = t0 + k / rate
        wait = due - time.monotonic()
        if wait > 0:
            wake.wait(wait)
        late.append((time.monotonic() - due) * 1e3)
    print(json.dumps({'late_ms': late}), flush=True)
    return 0


def timer_baseline(args, env, rate):
    """Return the lateness figures of a bare sleep-until loop at ``rate`` (no ROS)."""
    seconds = min(args.duration, 10.0)
    out = subprocess.run(_self_command(60 + seconds, '--timer-alone', '%r' % rate,
                                       '%r' % seconds), env=env, capture_output=True,
                         text=True, check=True).stdout
    late = json.loads(out.splitlines()[-1])['late_ms']
    return {'sent': len(late), 'latency_median_ms': statistics.median(late),
            'latency_p99_ms': percentile(late, 99), 'latency_max_ms': max(late)}


def empty_subscriber(executor_kind='single'):
    """Run an empty subscriber on signals; print one JSON line of counts per second."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from sensor_msgs.msg import JointState

    from tcs_identifier.nodes import qos

    rclpy.init()
    node = rclpy.create_node('empty_subscriber')
    count = [0]

    def on_msg(msg):
        count[0] += 1

    def report():
        print(json.dumps({'wall': time.monotonic(), 'count': count[0]}), flush=True)

    node.create_subscription(JointState, 'signals', on_msg, qos.sample_qos('reliable', 1000))
    node.create_timer(1.0, report)
    freeze_heap()   # as run_node does for the nodes
    try:
        spin_with(node, executor_kind)      # exactly as identifier_node spins
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def flood(rate, seconds, wall_stamps=False):
    """
    Publish tracking samples (1 ms apart in stamp) at ``rate`` per wall second.

    Starts once a subscriber is matched on ``signals``; prints one JSON line at the end.
    With ``wall_stamps`` each sample is stamped with the wall clock when it is published
    and sent on time (sleeping in between): the baseline of one DDS hop.
    """
    import rclpy
    from rclpy.duration import Duration
    from sensor_msgs.msg import JointState

    from tcs_identifier.core.plants import make_plant, simulate
    from tcs_identifier.nodes import qos
    from tcs_identifier.nodes.messages import JointStateWriter

    n = int(rate * seconds)
    plant = make_plant('tracking')
    _, values = simulate(plant, (n - 1) / 1000.0, 1000.0)
    writer = JointStateWriter(plant.signal_names)
    rclpy.init()
    node = rclpy.create_node('flood_publisher')
    pub = node.create_publisher(JointState, 'signals', qos.sample_qos())
    freeze_heap()
    while pub.get_subscription_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(0.5)
    t0 = time.monotonic()
    k = 0
    while k < n and wall_stamps:
        wait = t0 + k / rate - time.monotonic()
        if wait > 0:
            time.sleep(wait)
        pub.publish(writer.fill_ns(time.time_ns(), values[k]))
        k += 1
    while k < n:
        due = min(n, int((time.monotonic() - t0) * rate) + 1)
        while k < due:
            pub.publish(writer.fill_ns(k * 1_000_000, values[k]))
            k += 1
        time.sleep(0.0002)
    elapsed = time.monotonic() - t0
    pub.wait_for_all_acked(Duration(seconds=2.0))
    print(json.dumps({'sent': n, 'seconds': elapsed}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


def _self_command(limit, *extra):
    return ['timeout', '-k', '5', '%g' % limit, sys.executable, str(Path(__file__).resolve())]\
        + list(extra)


def _median_rate(per_second):
    busy = [c for c in per_second if c > 0]
    if len(busy) > 2:
        busy = busy[1:-1]
    return statistics.median(busy) if busy else 0.0


def flood_trial(args, env, log_dir, context, kind, rate, seconds):
    """
    Flood one subscriber (``empty`` or ``identifier``) at ``rate`` for ``seconds``.

    Returns (sent, received, publisher's achieved rate, subscriber's median rate per s).
    """
    from rclpy.experimental import EventsExecutor

    limit = 60 + seconds
    probe = Probe(context, None)
    executor = EventsExecutor(context=context)
    executor.add_node(probe.node)
    empty = kind.startswith('empty')
    if empty:
        sub = subprocess.Popen(_self_command(limit, '--empty-subscriber',
                                             '--empty-executor', kind.split(':')[1]), env=env,
                               stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    else:
        sub = NodeProcess('identifier_node', identifier_args(args), env,
                          log_dir / ('identifier_flood_%.0f.log' % rate), limit)
    pub = subprocess.Popen(_self_command(limit, '--flood', '%r' % rate, '%r' % seconds),
                           env=env, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                           text=True)
    try:
        while pub.poll() is None:
            executor.spin_once(timeout_sec=0.05)
        spin_for(executor, 2.5)
        out, _ = pub.communicate(timeout=10)
        done = [json.loads(line) for line in out.splitlines() if line.startswith('{')]
        sent = done[-1]['sent'] if done else 0
        achieved = sent / done[-1]['seconds'] if done else float('nan')
        if empty:
            sub.send_signal(2)
            lines, _ = sub.communicate(timeout=10)
            counts = [json.loads(line)['count'] for line in lines.splitlines()
                      if line.startswith('{')]
            received = counts[-1] if counts else 0
            per_second = [b - a for a, b in zip(counts, counts[1:])]
        else:
            received = int(probe.diag.get('samples received', '0'))
            per_second = probe.rates
        return sent, received, achieved, _median_rate(per_second)
    finally:
        if empty:
            if sub.poll() is None:
                sub.kill()
        else:
            sub.stop()
        executor.shutdown()
        probe.node.destroy_node()


def hop_baseline(args, env, context, rate):
    """Return the latency of one DDS hop: wall-clock stamped samples sent on time."""
    from rclpy.experimental import EventsExecutor

    probe = Probe(context, 'signals')
    executor = EventsExecutor(context=context)
    executor.add_node(probe.node)
    seconds = min(args.duration, 5.0)
    pub = subprocess.Popen(_self_command(60 + seconds, '--flood', '%r' % rate, '%r' % seconds,
                                         '--wall-stamps'),
                           env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        while pub.poll() is None:
            executor.spin_once(timeout_sec=0.02)
        spin_for(executor, 0.5)
        lat = probe.latencies
        return {'sent': int(rate * seconds), 'received': len(lat),
                'latency_median_ms': statistics.median(lat) if lat else float('nan'),
                'latency_p99_ms': percentile(lat, 99),
                'latency_max_ms': max(lat) if lat else float('nan')}
    finally:
        if pub.poll() is None:
            pub.kill()
        executor.shutdown()
        probe.node.destroy_node()


def sustained_rate(args, env, log_dir, context, kind):
    """Return (highest lossless rate, lines describing the trials): 1k, x1.25, ... then bisect."""
    lines = []

    def lossless(rate):
        sent, received, achieved, intake = flood_trial(args, env, log_dir, context, kind, rate,
                                                       args.window)
        ok = received == sent and sent > 0 and achieved > 0.97 * rate
        if received == sent and not ok:
            verdict = '  <- publisher too slow: the limit is at least the last lossless rate'
        else:
            verdict = '' if ok else '  <- lost'
        lines.append('    %5.0f/s for %g s (published %.0f/s, intake %.0f/s): received %d of '
                     '%d%s' % (rate, args.window, achieved, intake, received, sent, verdict))
        return ok

    good, bad = 0.0, None
    rate = args.start_rate
    while rate <= args.max_rate:
        if not lossless(rate):
            bad = rate
            break
        good, rate = rate, round(rate * 1.25, -1)
    for _ in range(args.bisections if bad is not None and good > 0 else 0):
        mid = round((good * bad) ** 0.5, -1)
        if mid in (good, bad):
            break
        if lossless(mid):
            good = mid
        else:
            bad = mid
    return good, lines


def realtime(args, env, log_dir, context):
    """Print the real-time runs."""
    print('\nreal time, %g s per run; latency from the sample stamp (system clock) [ms]'
          % args.duration)
    print('%6s  %-34s  %6s  %8s  %6s  %7s  %7s  %7s'
          % ('rate', 'latency measured', 'sent', 'received', 'CPU %', 'median', 'p99',
             'max'))
    row = '%6g  %-34s  %6s  %8s  %6s  %7.3f  %7.3f  %7.3f'
    for rate in args.rates:
        r = realtime_run(args, env, log_dir, rate, 'parameters', context)
        pub = r['publication']
        print(row % (rate, 'at publication by identifier_node', r['sent'], r['received'],
                     '%.1f' % r['cpu_percent'], pub['median'], pub['p99'], pub['max']))
        print(row % (rate, 'parameters arriving here', '', r['probe_received'], '',
                     r['latency_median_ms'], r['latency_p99_ms'], r['latency_max_ms']),
              flush=True)
        r = realtime_run(args, env, log_dir, rate, 'signals', context)
        print(row % (rate, 'samples arriving here (no ident.)', r['sent'], r['probe_received'],
                     '', r['latency_median_ms'], r['latency_p99_ms'], r['latency_max_ms']),
              flush=True)
        r = hop_baseline(args, env, context, rate)
        print(row % (rate, 'one hop (stamped at send)', r['sent'], r['received'], '',
                     r['latency_median_ms'], r['latency_p99_ms'], r['latency_max_ms']),
              flush=True)
        r = timer_baseline(args, env, rate)
        print(row % (rate, 'bare sleep-until loop, no ROS', r['sent'], '', '',
                     r['latency_median_ms'], r['latency_p99_ms'], r['latency_max_ms']),
              flush=True)
    print('(at publication: identifier_node\'s own count, /diagnostics "latency ... since '
          'start":\n system clock after the outputs of a sample are published minus its '
          'stamp.  Arriving\n here: one more hop, to this process.  Samples arriving here: '
          'plant_node alone,\n its wake-up lateness plus one hop.  One hop: a publisher '
          'stamping at send.  Bare\n loop: the lateness of waking at each due instant, '
          'the floor of any paced stream.)')


def saturation(args, env, log_dir, context):
    """Print the maximum sustained rates of the empty subscribers and of identifier_node."""
    print('\nmaximum sustained sample rate (flood publisher, %g s per trial, no loss allowed)'
          % args.window)
    kinds = ['empty:' + e for e in args.empty_executor] + ['identifier']
    names = {'empty:single': 'empty subscriber, rclpy.spin (SingleThreadedExecutor)',
             'empty:events': 'empty subscriber, EventsExecutor',
             'identifier': 'identifier_node (executor %s)' % args.executor}
    best = {}
    for kind in kinds:
        best[kind], lines = sustained_rate(args, env, log_dir, context, kind)
        print('  %s:' % names[kind])
        print('\n'.join(lines), flush=True)
    for kind in kinds[:-1]:
        ratio = best['identifier'] / best[kind] if best[kind] else float('nan')
        print('  sustained: identifier_node %.0f/s, %s %.0f/s: ratio %.2f'
              % (best['identifier'], names[kind], best[kind], ratio))


def main(argv=None):
    """Run the benchmark and print the figures."""
    p = parser(__doc__, (
        ('--duration', 10.0, 'simulated s per real-time run'),
        ('--start-rate', 1000.0, 'first rate of the sustained-rate search (samples/s)'),
        ('--max-rate', 40000.0, 'highest rate of the sustained-rate search (samples/s)'),
        ('--window', 5.0, 'wall-clock seconds of each flood trial'),
        ('--bisections', 2, 'geometric bisection steps between the last lossless and the '
                            'first lossy rate'),
        ('--domain-id', int(os.environ.get('ROS_DOMAIN_ID', 91)), 'ROS_DOMAIN_ID of the run')))
    p.add_argument('--rates', type=float, nargs='+', default=[100.0, 1000.0])
    p.add_argument('--skip-saturation', action='store_true')
    p.add_argument('--skip-realtime', action='store_true')
    p.add_argument('--executor', choices=('events', 'single'), default='events',
                   help="identifier_node's executor parameter (default events)")
    p.add_argument('--empty-executor', choices=('single', 'events'), nargs='+',
                   default=['single', 'events'],
                   help="the empty subscribers' executors (default both: rclpy.spin's "
                        'SingleThreadedExecutor and the EventsExecutor)')
    p.add_argument('--empty-subscriber', action='store_true', help=argparse.SUPPRESS)
    p.add_argument('--flood', type=float, nargs=2, help=argparse.SUPPRESS)
    p.add_argument('--wall-stamps', action='store_true', help=argparse.SUPPRESS)
    p.add_argument('--timer-alone', type=float, nargs=2, help=argparse.SUPPRESS)
    args = p.parse_args(argv)
    if args.timer_alone:
        return timer_alone(*args.timer_alone)
    if args.empty_subscriber:
        return empty_subscriber(args.empty_executor[0])
    if args.flood:
        return flood(*args.flood, wall_stamps=args.wall_stamps)
    log_dir = Path(tempfile.mkdtemp(prefix='tcs-bench-'))
    env = ros_env(args.domain_id, str(log_dir / 'ros'))
    os.environ.update(env)
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context)
    freeze_heap()
    print('bench_nodes: logs in %s, ROS_DOMAIN_ID %d, %d CPUs, load average %s, '
          'identifier executor %s, empty subscriber executors %s'
          % (log_dir, args.domain_id, os.cpu_count(),
             ' '.join('%.2f' % x for x in os.getloadavg()), args.executor,
             ', '.join(args.empty_executor)), flush=True)
    try:
        if not args.skip_realtime:
            realtime(args, env, log_dir, context)
        if not args.skip_saturation:
            saturation(args, env, log_dir, context)
    finally:
        rclpy.try_shutdown(context=context)
    return 0


if __name__ == '__main__':
    sys.exit(main())
