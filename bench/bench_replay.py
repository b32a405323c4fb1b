# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Benchmark of offline replay from a bag (not a test): tcs-identify against plain rosbags.

Run from the repository after ``. scripts/env.sh``::

    python bench/bench_replay.py                 # a simulated 100k-sample tracking bag
    python bench/bench_replay.py --bag BAG --model corrector --repeat 5

Both measurements run in this one process on the same bag, alternately, ``--repeat``
times each; the best time of each is kept.  Measured:

- ``tcs-identify``: its whole code path as the command runs it
  (``tcs_identifier.cli.identify.run``: read the bag, load the model, identify every
  sample, summarize, format the table; the table goes to a discarded buffer), with the
  default output (no --out-csv, no --out-bag).
- ``rosbags``: opening the bag with ``rosbags.highlevel.AnyReader`` and deserializing
  every message of the sample topic with ``deserialize_cdr``, nothing else.
- ``rosbags raw``: opening the bag the same way and iterating over the raw messages of
  the sample topic, without deserializing them: the least any reader of the bag does.

Printed: samples, seconds and samples/s of each, and the ratios tcs-identify / rosbags
(target: at least 0.8) and tcs-identify / rosbags raw (target: at least 1).  The bag
is a noise-free run of the tracking system (rich input, 100 Hz, 1000 s: 100001
samples), written uncompressed by ``write_bag`` to a temporary folder, unless ``--bag``
names one.
"""

import argparse
import contextlib
import io
from pathlib import Path
import re
import sys
import tempfile
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.typesys import get_typestore, Stores  # noqa: E402

from tcs_identifier.cli import identify  # noqa: E402
from tcs_identifier.core.plants import make_plant, simulate  # noqa: E402
from tcs_identifier.core.presets import inputs  # noqa: E402
from tcs_identifier.data import SampleStream, write_bag  # noqa: E402


def make_bag(path):
    """Write the default benchmark bag: tracking, rich input, 100 Hz, 1000 s."""
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, values = simulate(plant, 1000.0, 100.0)
    write_bag(path, SampleStream(t, plant.signal_names, values,
                                 {'system': 'tracking', 'parameters': plant.parameters}))


def time_identify(bag, model, topic):
    """Run tcs-identify's code path once; return (samples, seconds)."""
    args = identify.build_parser().parse_args([str(bag), '--model', model, '--topic', topic,
                                               '--quiet'])
    out = io.StringIO()
    start = time.perf_counter()
    with contextlib.redirect_stdout(out):
        status = identify.run(args)
    took = time.perf_counter() - start
    if status != 0:
        raise SystemExit('tcs-identify failed with status %d' % status)
    samples = int(re.search(r'data: (\d+) samples', out.getvalue()).group(1))
    return samples, took


def time_rosbags(bag, topic, deserialize=True):
    """
    Read every message of ``topic`` with rosbags; return (count, seconds).

    ``deserialize`` False only iterates over the raw messages.
    """
    store = get_typestore(Stores.ROS2_JAZZY)
    name = topic if topic.startswith('/') else '/' + topic
    start = time.perf_counter()
    count = 0
    with AnyReader([Path(bag)], default_typestore=store) as reader:
        conns = [c for c in reader.connections if c.topic == name]
        for conn, _, raw in reader.messages(connections=conns):
            if deserialize:
                reader.deserialize(raw, conn.msgtype)
            count += 1
    return count, time.perf_counter() - start


def main(argv=None):
    """Run the benchmark and print its figures; return the exit status."""
    parser = argparse.ArgumentParser(description='Offline replay throughput of tcs-identify '
                                     'against rosbags read + deserialize.')
    parser.add_argument('--bag', help='bag to replay (default: a simulated 100k-sample bag)')
    parser.add_argument('--model', default='tracking', help='model (default tracking)')
    parser.add_argument('--topic', default='signals', help='sample topic (default signals)')
    parser.add_argument('--repeat', type=int, default=3, help='runs of each (default 3)')
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        bag = args.bag
        if bag is None:
            bag = Path(tmp) / 'bench'
            make_bag(bag)
        time_identify(bag, args.model, args.topic)        # warm caches, compile the kernel
        best = {'tcs-identify': None, 'rosbags': None, 'rosbags raw': None}
        for _ in range(max(1, args.repeat)):
            for name, run in (('rosbags', lambda: time_rosbags(bag, args.topic)),
                              ('rosbags raw', lambda: time_rosbags(bag, args.topic, False)),
                              ('tcs-identify', lambda: time_identify(bag, args.model,
                                                                     args.topic))):
                count, took = run()
                if best[name] is None or took < best[name][1]:
                    best[name] = (count, took)
    print('bag: %s' % (args.bag or 'simulated tracking, rich input, 100 Hz, 1000 s'))
    rates = {}
    for name, (count, took) in best.items():
        rates[name] = count / took
        print('%-13s %7d samples in %6.3f s: %9.0f samples/s'
              % (name, count, took, rates[name]))
    ratio = rates['tcs-identify'] / rates['rosbags']
    print('ratio tcs-identify / rosbags read+deserialize: %.2f (target >= 0.8)' % ratio)
    ratio = rates['tcs-identify'] / rates['rosbags raw']
    print('ratio tcs-identify / rosbags raw iteration:    %.2f (target >= 1)' % ratio)
    return 0


if __name__ == '__main__':
    sys.exit(main())
