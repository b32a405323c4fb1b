# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The pan_tilt family against an independent physics engine (MuJoCo), with default options.

MuJoCo simulates two hinge joints with position servos, damping, rotor armature, joint
springs and a spring between the joints (test/mujoco_pan_tilt.py); the samples are written
as a CSV and a bag, identified offline by ``tcs-identify --model pan_tilt`` (no option:
rls, mu/chi/window derived from the data) and live through bag_player -> identifier_node.
The estimates are compared with the values the compiled MJCF implies (kp/I, d/I, ...), for
two parameter sets whose inertias differ by 10x.
"""

import json

from conftest import params
from diagnostic_msgs.msg import DiagnosticStatus
import mujoco_pan_tilt as mp
import numpy as np
import pytest
from tcs_identifier.cli import identify
from tcs_identifier.data import SampleStream, write_bag
from tcs_identifier.nodes.bag_player import BagPlayer
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.params import ConfigError

pytestmark = pytest.mark.slow


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    """Return per set: the CSV, a sample bag of the same samples and the implied values."""
    folder = tmp_path_factory.mktemp('mujoco')
    out = {}
    for name, p in mp.SETS.items():
        t, signals, truth = mp.simulate(p)
        csv = folder / ('%s.csv' % name)
        mp.write_csv(csv, t, signals)
        names = tuple(signals)
        write_bag(folder / name, SampleStream(t, names, np.column_stack(
            [signals[k] for k in names]), {'system': 'pan_tilt'}))
        out[name] = (csv, folder / name, truth)
    return out


def identify_json(capsys, *args):
    """Run tcs-identify in this process; return its JSON result."""
    assert identify.main([str(a) for a in args] + ['--json', '--quiet']) == 0
    out, err = capsys.readouterr()
    assert 'Traceback' not in err
    return json.loads(out)


def test_the_mjcf_implies_two_sets_with_inertias_ten_times_apart(runs):
    light, heavy = runs['light'][2], runs['heavy'][2]
    for joint in ('pan', 'tilt'):
        assert light['b_' + joint] == pytest.approx(10.0 * heavy['b_' + joint], rel=1e-12)
        assert light['a_' + joint] == pytest.approx(10.0 * heavy['a_' + joint], rel=1e-12)
        assert light['s_' + joint] == pytest.approx(heavy['s_' + joint], rel=1e-12)
    assert light['b_pan'] == pytest.approx(400.0) and light['a_pan'] == pytest.approx(28.0)


@pytest.mark.parametrize('name', sorted(mp.SETS))
def test_offline_default_options_trusted_within_one_percent(runs, capsys, name):
    csv, _, truth = runs[name]
    res = identify_json(capsys, csv, '--model', 'pan_tilt')
    assert res['law'] == 'rls'
    assert set(res['derived']) >= {'omega_d', 'chi', 'window'}
    for k, v in truth.items():
        err = (res['parameters'][k] - v) / v
        assert abs(err) < 0.01, (k, res['parameters'][k], v)
        assert res['trusted'][k] is True, (k, res['reasons'].get(k))


@pytest.mark.parametrize('name', sorted(mp.SETS))
def test_the_papers_gradient_law_one_option_away_claims_nothing_wrong(runs, capsys, name):
    # The paper's law on the same data: whatever it labels trusted is within 1 %.
    csv, _, truth = runs[name]
    res = identify_json(capsys, csv, '--model', 'pan_tilt', '--law', 'gradient')
    assert res['law'] == 'gradient'
    for k, v in truth.items():
        if res['trusted'][k]:
            assert abs((res['parameters'][k] - v) / v) < 0.01, k


def status_values(status):
    return {kv.key: kv.value for kv in status.values}


@pytest.mark.parametrize('name', sorted(mp.SETS))
def test_live_bag_player_to_identifier_node_trusted_within_one_percent(
        runs, nodes, executor, spin, name):
    csv, bag, truth = runs[name]
    ident = nodes(IdentifierNode, model='pan_tilt', derive_from=str(bag))
    player = nodes(BagPlayer, bag=str(bag), rate=0.0, wait_for_subscribers=1)
    # bag_player is lossless at full speed; on a loaded machine the node may trail it.
    assert spin.until(executor, lambda: player.finished.done(), 300.0)
    assert spin.until(executor, lambda: ident.gate.processed >= 24001, 120.0)
    assert ident.gate.rejected == 0
    status = ident.diagnostic_status()
    kv = status_values(status)
    assert status.level == DiagnosticStatus.OK, status.message
    estimates = ident.ident.physical_dict()
    for k, v in truth.items():
        assert abs((estimates[k] - v) / v) < 0.01, (k, estimates[k], v)
        assert kv['trusted ' + k] == 'true', (k, kv.get('reason ' + k))


def test_an_auto_model_without_a_recording_is_refused_naming_the_parameter(context):
    with pytest.raises(ConfigError) as info:
        IdentifierNode(context=context, parameter_overrides=params(model='pan_tilt'))
    assert "parameter 'model': model 'pan_tilt' has auto values" in str(info.value)
    assert 'derive_from' in str(info.value)
    with pytest.raises(ConfigError) as info:
        IdentifierNode(context=context,
                       parameter_overrides=params(model='pan_tilt', derive_from='/no/such'))
    assert str(info.value).startswith("parameter 'derive_from': ")
