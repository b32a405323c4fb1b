# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The shipped bags in bags/: offline replay converges to the true parameters they record.

Rich inputs: every physical parameter within 1 %.  The paper's inputs: the parameters the
data identify within 1 %, and the others flagged not identifiable.  The corrector's (40)
parameters (alpha2, mu2, beta2) are the documented exception under the paper's input: the
flag passes them (weak excitation) but the gradient law is still far from them after
1000 s; the test checks they are flagged identifiable and still approaching (bags/README.md).
"""

from pathlib import Path

import numpy as np
import pytest

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.summary import summarize
from tcs_identifier.data import bag_topics, read_bag

BAGS = Path(__file__).resolve().parents[1] / 'bags'

#: bag: (system, rate [Hz], duration [s], within 1 %, flagged not identifiable, still moving)
EXPECTED = {
    'tracking_rich': ('tracking', 100.0, 300.0, ('a_x', 'b_x', 'a_y', 'b_y', 'k'), (), ()),
    'tracking_paper': ('tracking', 20.0, 300.0, ('a_x', 'b_x'), ('a_y', 'b_y', 'k'), ()),
    'corrector_rich': ('corrector', 100.0, 1000.0,
                       ('alpha1', 'beta1', 'alpha2', 'mu2', 'beta2', 'alpha01', 'alpha02',
                        'beta0'), (), ()),
    'corrector_paper': ('corrector', 20.0, 1000.0, ('alpha1', 'beta1'),
                        ('alpha01', 'alpha02', 'beta0'), ('alpha2', 'mu2', 'beta2')),
}


@pytest.fixture(scope='module', params=sorted(EXPECTED))
def replay(request):
    """Read one shipped bag and identify it offline, as tcs-identify does."""
    name = request.param
    stream = read_bag(BAGS / name)
    ident = Identifier(stream.meta['system'])
    hist = ident.run(stream.t, stream.columns(ident.signal_names))
    return name, stream, ident, hist


def test_bag_layout_and_metadata(replay):
    name, stream, ident, hist = replay
    system, rate, duration = EXPECTED[name][:3]
    assert bag_topics(BAGS / name) == {'/signals': 'sensor_msgs/msg/JointState',
                                       '/tcs/meta': 'std_msgs/msg/String'}
    assert stream.meta['system'] == system
    assert stream.meta['run']['rate'] == rate and stream.meta['run']['duration'] == duration
    assert set(stream.meta['parameters']) == set(ident.physical_names)
    assert set(stream.meta['inputs']) <= set(stream.names)
    assert len(stream) == round(rate * duration) + 1
    assert np.allclose(np.diff(stream.t), 1.0 / rate, rtol=0, atol=1e-9)


def test_offline_replay_converges_to_the_recorded_truth(replay):
    name, stream, ident, hist = replay
    _, _, _, converged, unexcited, moving = EXPECTED[name]
    res = summarize(ident, hist, stream.meta['parameters'])
    flags = res['parameters_identifiable']
    for p in converged:
        assert flags[p], (name, p)
        assert abs(res['relative_errors'][p]) < 0.01, (name, p, res['relative_errors'][p])
    for p in unexcited:
        assert not flags[p], (name, p)
    assert set(converged) | set(unexcited) | set(moving) == set(ident.physical_names)
    truth = np.array([stream.meta['parameters'][p] for p in ident.physical_names])
    error = np.abs(ident.physical(hist.theta) / truth - 1)
    half = len(hist.t) // 2
    for p in moving:
        i = ident.physical_names.index(p)
        assert flags[p], (name, p)
        assert error[-1, i] < 0.8 * error[half, i], (name, p, error[half, i], error[-1, i])
