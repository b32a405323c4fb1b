# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
No option encodes a scale: the same plant with time and amplitudes scaled gives the same result.

The samples of the MuJoCo pan-tilt unit (test/mujoco_pan_tilt.py) are rewritten with time
scaled by s (stamps s t: a plant s times slower, sampled s times slower) and amplitudes by
A (every angle A times larger, velocities A / s times), and identified by ``tcs-identify``
with no option, for the shipped pan_tilt model (velocities measured, rls's chi and the
window derived) and for a positions-only description written here (second-order joints,
the filters (35) with mu derived).  A time scale maps the truth: a -> a / s, b and the
stiffness terms -> / s^2; the coupling ratios do not change.  The relative errors must
agree with the unscaled run's within 1e-4 (measured: within 1e-5) and every parameter be
trusted, as unscaled.
"""

import json

import mujoco_pan_tilt as mp
import pytest
from tcs_identifier.cli import identify
from tcs_identifier.cli.model import main as model_main
import yaml

pytestmark = pytest.mark.slow

TOLERANCE = 1e-4
SCALES = [(1.0, 1.0), (0.05, 1e-3), (0.05, 1e3), (20.0, 1e-3), (20.0, 1e3), (0.05, 1.0),
          (20.0, 1.0), (1.0, 1e-3), (1.0, 1e3)]

POSITIONS = {
    'name': 'pan_tilt_positions', 'channels': 2,
    'description': 'pan_tilt with the joint positions measured only: b/(s^2 + a s + k) of '
                   'g - q + c q_other',
    'parameters': {'b_pan': 400.0, 'a_pan': 28.0, 'k_pan': 100.0, 'c_pan': 0.125,
                   'b_tilt': 466.7, 'a_tilt': 28.0, 'k_tilt': 100.0, 'c_tilt': 0.143},
    'layers': [{'channels': {1: {'tf': {'num': ['b_pan'], 'den': [1, 'a_pan', 'k_pan']}},
                             2: {'tf': {'num': ['b_tilt'], 'den': [1, 'a_tilt', 'k_tilt']}}}}],
    'links': [{'to': 'y1_1', 'from': 'y2_1', 'type': 'constant', 'gain': 'c_pan'},
              {'to': 'y2_1', 'from': 'y1_1', 'type': 'constant', 'gain': 'c_tilt'}],
    'inputs': {'g1': {'type': 'sine', 'omega': 1.0}, 'g2': {'type': 'sine', 'omega': 2.0}},
}


@pytest.fixture(scope='module')
def cases(tmp_path_factory):
    """Return the MuJoCo run and, per model, its file, its signals and the unscaled truth."""
    folder = tmp_path_factory.mktemp('scale')
    t, s, truth = mp.simulate(mp.SETS['light'])
    desc = folder / 'pan_tilt_positions.yaml'
    desc.write_text(yaml.safe_dump(POSITIONS))
    model = folder / 'positions_model.yaml'
    assert model_main(['generate', str(desc), '-o', str(model)]) == 0
    positions = {'b_pan': truth['b_pan'], 'a_pan': truth['a_pan'],
                 'k_pan': truth['b_pan'] * truth['s_pan'], 'c_pan': truth['c_pan'],
                 'b_tilt': truth['b_tilt'], 'a_tilt': truth['a_tilt'],
                 'k_tilt': truth['b_tilt'] * truth['s_tilt'], 'c_tilt': truth['c_tilt']}
    return folder, t, {
        'velocities': ('pan_tilt', {k: (k, k in ('y1_1', 'y2_1')) for k in s}, truth),
        'positions': (str(model), {'g1': ('g1', False), 'g2': ('g2', False),
                                   'y1_1': ('y1_2', False), 'y2_1': ('y2_2', False)},
                      positions)}, s


def scaled_truth(truth, ts):
    """Map the truth to time scaled by ts: a / ts; b and the stiffness terms k / ts^2."""
    power = {'a': 1, 'b': 2, 'k': 2}
    return {k: v / ts ** power.get(k[0], 0) for k, v in truth.items()}


def run(capsys, folder, t, signals, case, ts, amplitude):
    """Write the scaled CSV, identify it with no option; return (errors, trusted)."""
    model, columns, truth = case
    data = {name: amplitude * signals[src] / (ts if rate else 1.0)
            for name, (src, rate) in columns.items()}
    path = folder / 'scaled.csv'
    mp.write_csv(path, t * ts, data)
    assert identify.main([str(path), '--model', model, '--json', '--quiet']) == 0
    res = json.loads(capsys.readouterr().out)
    exact = scaled_truth(truth, ts)
    errors = {k: (res['parameters'][k] - v) / v for k, v in exact.items()}
    return errors, {k: res['trusted'][k] for k in exact}


@pytest.mark.parametrize('name', ['velocities', 'positions'])
def test_time_and_amplitude_scales_give_the_same_errors_and_labels(cases, capsys, name):
    folder, t, models, signals = cases
    base_errors, base_trusted = run(capsys, folder, t, signals, models[name], 1.0, 1.0)
    assert all(base_trusted.values()), base_trusted
    assert max(abs(e) for e in base_errors.values()) < 0.01
    for ts, amplitude in SCALES[1:]:
        errors, trusted = run(capsys, folder, t, signals, models[name], ts, amplitude)
        assert trusted == base_trusted, (ts, amplitude, trusted)
        for k, e in errors.items():
            assert abs(e - base_errors[k]) <= TOLERANCE, (ts, amplitude, k, e, base_errors[k])
