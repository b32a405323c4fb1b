# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Trust on the topics: every output value says whether it is trusted and its std (live).

identifier_node in-process, fed the tracking plant (rich input, 100 Hz) by a test
publisher in chunks; a subscriber reads ``estimates``, ``parameters`` and
``prediction_errors``: ``effort`` 0.0 while the trust rule does not trust a value (and
``position`` NaN with ``untrusted_as_nan``), 1.0 once it does, ``velocity`` the law's
standard deviation; the verdict is the diagnostics' own.
"""

from conftest import rich_tracking
import numpy as np
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_srvs.srv import Trigger

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.nodes import qos
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.messages import status_values

OUT = qos.output_qos(20000)
TOPICS = ('estimates', 'parameters', 'prediction_errors')


def _send(feeder, node, executor, spin, stamps, values, names, chunk=500):
    sent = node.gate.received
    for i, (s, v) in enumerate(zip(stamps, values)):
        feeder.publish(feeder.message(s, names, v))
        if (i + 1) % chunk == 0 or i + 1 == len(stamps):
            target = sent + i + 1
            assert spin.until(executor, lambda: node.gate.received >= target, 30.0)


def _arrays(msgs):
    return (np.array([m.position for m in msgs]), np.array([m.velocity for m in msgs]),
            np.array([m.effort for m in msgs]))


def test_subscriber_sees_untrusted_marked_then_trusted(nodes, make_collector, feeder,
                                                       executor, spin):
    stamps, values = rich_tracking(150.0)
    names = Identifier('tracking').signal_names
    node = nodes(IdentifierNode, law='rls')
    col = make_collector({t: (JointState, OUT) for t in TOPICS})
    assert spin.until(executor, lambda: feeder.pub.get_subscription_count() > 0, 5.0)
    got = col.messages

    def upto(n):
        assert spin.until(executor, lambda: all(len(got[t]) >= n for t in TOPICS), 20.0)

    # 0-30 s: warming up (warm-up 20 s + window 50 s): every value marked untrusted, numbers.
    _send(feeder, node, executor, spin, stamps[:3000], values[:3000], names)
    upto(3000)
    pos, std, eff = _arrays(got['estimates'][:3000])
    assert eff.shape == (3000, 6) and np.all(eff == 0.0)
    assert np.all(np.isfinite(pos))
    assert np.all(np.isnan(std[:100]))              # rls keeps no std before its batches
    for topic in TOPICS:
        m = got[topic][-1]
        assert len(m.velocity) == len(m.effort) == len(m.position) == len(m.name)
        assert set(m.effort) == {0.0}
    assert np.all(np.isnan([m.velocity for m in got['prediction_errors']]))
    kv = status_values(node.diagnostic_status())
    assert kv['trusted a_x'] == 'false' and kv['reason a_x'].startswith('warming up')

    # 30-60 s with untrusted_as_nan: still untrusted, so the values read NaN.
    node.set_parameters([Parameter('untrusted_as_nan', value=True)])
    _send(feeder, node, executor, spin, stamps[3000:6000], values[3000:6000], names)
    upto(6000)
    for topic in TOPICS:
        pos, _, eff = _arrays(got[topic][3000:6000])
        assert np.all(eff == 0.0) and np.all(np.isnan(pos)), topic

    # 60-150 s: rls has converged and settled; the rule trusts every value: marked 1.
    _send(feeder, node, executor, spin, stamps[6000:], values[6000:], names)
    upto(len(stamps))
    kv = status_values(node.diagnostic_status())
    last = {t: got[t][-1] for t in TOPICS}
    ident = node.ident
    assert all(kv['trusted %s' % n] == 'true' for n in ident.parameter_names)
    assert all(kv['trusted %s' % n] == 'true' for n in ident.physical_names)
    for topic in TOPICS:
        assert set(last[topic].effort) == {1.0}, topic
        assert np.all(np.isfinite(last[topic].position)), topic
    est_std, phys_std = ident.standard_deviations()
    np.testing.assert_allclose(last['estimates'].position, ident.estimates, rtol=0, atol=1e-12)
    np.testing.assert_allclose(last['estimates'].velocity, est_std, rtol=1e-6)
    np.testing.assert_allclose(last['parameters'].velocity, phys_std, rtol=1e-6)
    truth = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}
    for n, v, s in zip(last['parameters'].name, last['parameters'].position,
                       last['parameters'].velocity):
        assert abs(v - truth[n]) <= 0.01 * truth[n], n
        assert 0.0 < s < 0.005 * abs(v), n
    # Once trusted, a value stays marked 1 on every later sample (no flicker).
    eff = _arrays(got['parameters'])[2]
    first = int(np.argmax(eff.min(axis=1) == 1.0))
    assert first == 10000 and np.all(eff[first:] == 1.0)     # 2 windows: 100 s

    # ~/reset: the very next output is untrusted again (NaN with the option), not stale.
    client = node.create_client(Trigger, '~/reset')
    assert client.wait_for_service(timeout_sec=5.0)
    future = client.call_async(Trigger.Request())
    assert spin.until(executor, future.done, 5.0) and future.result().success
    n = len(got['parameters'])
    _send(feeder, node, executor, spin, stamps[-1:] + 10_000_000, values[-1:], names)
    upto(n + 1)
    after = got['parameters'][n]
    assert set(after.effort) == {0.0} and np.all(np.isnan(after.position))


def test_result_bag_and_csv_carry_the_same_marks(tmp_path, capsys):
    # tcs-identify --out-bag / --out-csv: the topics' layout (velocity = std, effort =
    # trusted) per row, from the same Guard.verdict, evaluated after each second of data
    # (at a chunk's last row; live at the first sample of each second, so the first
    # trusted row of the live test, 10000, is reached here within the next second).
    from tcs_identifier.cli.identify import main as identify_main
    from tcs_identifier.data import read_bag, read_csv, SampleStream, write_bag

    stamps, values = rich_tracking(150.0)
    names = Identifier('tracking').signal_names
    write_bag(tmp_path / 'in', SampleStream(stamps / 1e9, names, values, {'system': 'tracking'},
                                            stamps_ns=stamps))
    assert identify_main([str(tmp_path / 'in'), '--law', 'rls', '--quiet', '--no-noise-check',
                          '--out-bag', str(tmp_path / 'out'), '--out-csv',
                          str(tmp_path / 'h.csv')]) == 0
    capsys.readouterr()
    hist = read_csv(tmp_path / 'h.csv')
    ident = Identifier('tracking')
    for topic, prefix, labels in (('estimates', 'est_', ident.parameter_names),
                                  ('parameters', 'par_', ident.physical_names),
                                  ('prediction_errors', 'err_', ('36.1', '36.2'))):
        cols = [prefix + n for n in labels]
        ok = hist.columns(['trusted_' + c for c in cols])
        sd = hist.columns(['sd_' + c for c in cols])
        first = int(np.argmax(ok.min(axis=1) == 1.0))
        assert 10000 <= first < 10100, topic
        assert np.all(ok[:first] == 0.0) and np.all(ok[first:] == 1.0), topic
        if topic != 'prediction_errors':
            assert np.all(np.isfinite(sd[first:])) and np.all(np.isnan(sd[:100])), topic
        else:
            assert np.all(np.isnan(sd)), topic
        # the result bag: the same rows in position, velocity, effort
        msgs = read_bag(tmp_path / 'out', topic)
        np.testing.assert_array_equal(msgs.values, hist.columns(cols))
        raw = _bag_messages(tmp_path / 'out', '/' + topic, [0, first - 1, first, len(ok) - 1])
        for i, m in raw.items():
            np.testing.assert_array_equal(m.effort, ok[i])
            np.testing.assert_array_equal(m.velocity, sd[i])


def _bag_messages(bag, topic, rows):
    from rosbags.highlevel import AnyReader

    out = {}
    with AnyReader([bag]) as reader:
        cons = [c for c in reader.connections if c.topic == topic]
        for i, (con, _, raw) in enumerate(reader.messages(connections=cons)):
            if i in rows:
                out[i] = reader.deserialize(raw, con.msgtype)
    return out


def test_plotjuggler_layout_names_the_outputs_and_their_marks():
    # Every curve of the shipped layout is /<output topic>/<name>/<field> of the tracking
    # model's outputs, and every estimate and parameter is shown with its trust flag.
    import xml.etree.ElementTree as ET

    from conftest import ROOT

    from tcs_identifier.core.outputs import OUTPUTS

    root = ET.parse(ROOT / 'config' / 'plotjuggler' / 'identifier.xml').getroot()
    curves = {c.get('name') for c in root.iter('curve')}
    ident = Identifier('tracking')
    known = {'/%s/%s/%s' % (o.topic, n, f) for o in OUTPUTS for n in o.names(ident)
             for f in ('position', 'velocity', 'effort')}
    assert curves and curves <= known, sorted(curves - known)
    for topic, names in (('estimates', ident.parameter_names),
                         ('parameters', ident.physical_names),
                         ('prediction_errors', ident.output_names)):
        for n in names:
            assert {'/%s/%s/position' % (topic, n), '/%s/%s/effort' % (topic, n)} <= curves
    topics = {t.get('name') for t in root.iter('topic')}
    assert topics == {'/estimates', '/parameters', '/prediction_errors'}
