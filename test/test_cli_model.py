# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""tcs-model: generate and show, as a user runs them (exit status, files, one-line errors)."""

import json

from tcs_identifier.cli.model import main
from tcs_identifier.core.models import load_model
import yaml

USER = """
name: user_rig
channels: 2
parameters: {a: 2.0, km: 2.0, ks: 0.5, c: 0.8, e: 1.2, d: 0.3}
layers:
  - {A: [[-a]], B: [km], C: [ks]}
  - {tf: {num: [c], den: [1, e, 0]}}
links:
  - {to: y1_2, from: y2_1, type: constant, gain: d}
  - {to: y2_2, type: function, gain: d, function: tanh(y1_1)}
inputs:
  g1: {type: sine, omega: 1.0}
  g2: {type: sine, omega: 2.0}
"""


def test_generate_writes_a_loadable_model_and_names_what_it_cannot_recover(tmp_path, capsys):
    src = tmp_path / 'rig.yaml'
    src.write_text(USER)
    out = tmp_path / 'rig_model.yaml'
    assert main(['generate', str(src), '-o', str(out)]) == 0
    text = ' '.join(capsys.readouterr().out.split())
    assert 'wrote %s (4 equations, 6 model parameters)' % out in text
    assert 'km : not identifiable: the model determines it only in a product or combination ' \
           'with ks' in text
    assert 'km * ks = th1_u0' in text
    model = load_model(str(out))
    assert model.system == 'user_rig'
    assert set(model.physical) == {'a', 'c', 'e', 'd'}
    assert [e.name for e in model.equations] == ['y1_1', 'y2_1', 'y1_2', 'y2_2']
    assert '# not recoverable by this representation (2):' in out.read_text()
    # identical layer 2 in both channels: shared parameters (Note 4); the two links have the
    # same coefficient c * d, so they share one parameter too
    eqs = {e.name: e for e in model.equations}
    assert set(eqs['y1_2'].params) == set(eqs['y2_2'].params) == {
        'th2_y0', 'th2_y1', 'th2_u1', 'th2_l1_1'}
    # refuses to overwrite, one line
    assert main(['generate', str(src), '-o', str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'exists; not overwriting (use --force)' in err
    assert main(['generate', str(src), '-o', str(out), '--force']) == 0


def test_generate_to_stdout_and_show(capsys):
    assert main(['generate', 'two_layer']) == 0
    data = yaml.safe_load(capsys.readouterr().out)
    assert data['name'] == 'two_layer' and len(data['equations']) == 4
    assert main(['show', 'three_channel']) == 0
    text = capsys.readouterr().out
    assert 'recoverable physical parameters (10):' in text
    assert 'not recoverable by this representation (2):' in text


def test_bad_description_is_one_line(tmp_path, capsys):
    src = tmp_path / 'bad.yaml'
    src.write_text(USER.replace('measured', 'x') + 'measured: [g1, g2, y1_2, y2_2]\n')
    assert main(['generate', str(src)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1
    assert err.startswith("tcs-model: error: %s: measured: signal 'y1_1' is not measured" % src)
    assert main(['show', 'no_such_system']) == 2
    assert ("unknown system 'no_such_system' (shipped systems: pan_tilt, three_channel, "
            'two_layer') in \
        capsys.readouterr().err
    src.write_text('layers: [{A: [[-1]], B: [1], C: [1]}]\nparameters: {mu: 1.0}\n')
    assert main(['show', str(src)]) == 2
    assert "parameters: 'mu' is not a valid name (reserved: mu" in capsys.readouterr().err


RIG = """
name: user_rig2
channels: 2
parameters: {a: 2.0, km: 2.0, ks: 0.5, c: 0.8, e: 1.2, d: 0.3, f: -0.4}
layers:
  - {A: [[-a]], B: [km], C: [ks]}
  - channels:
      1: {tf: {num: [c], den: [1, e]}}
      2: {A: [[0, 1], [-e, -2]], B: [0, c], C: [1, 0]}
links:
  - {to: y1_2, from: y2_1, type: constant, gain: d}
  - {to: y2_2, type: function, gain: f, function: tanh(y1_1)}
inputs:
  g1: {type: multisine, components: [{omega: 0.3}, {omega: 1.1, amplitude: 0.7},
                                     {omega: 2.9, amplitude: 0.4}]}
  g2: {type: multisine, components: [{omega: 0.5}, {omega: 1.7, amplitude: 0.6},
                                     {omega: 4.3, amplitude: 0.3}]}
"""


def test_a_users_system_simulated_generated_and_identified(tmp_path, capsys):
    """What a user does: describe, simulate (or record), generate, identify."""
    from tcs_identifier.cli import identify, simulate
    src = tmp_path / 'rig.yaml'
    src.write_text(RIG)
    csv = tmp_path / 'rig.csv'
    model = tmp_path / 'rig_model.yaml'
    assert simulate.run([str(src), '--duration', '200', '-o', str(csv), '--quiet']) == 0
    assert main(['generate', str(src), '-o', str(model)]) == 0
    capsys.readouterr()
    assert identify.main([str(csv), '--model', str(model), '--json', '--quiet']) == 0
    res = json.loads(capsys.readouterr().out)
    assert set(res['parameters']) == {'a', 'c', 'e', 'd', 'f'}      # not km, ks
    assert res['not_in_model'] == ['km', 'ks']
    for name, err in res['relative_errors'].items():
        assert abs(err) < 0.01, (name, err)
        assert res['parameters_identifiable'][name]


def test_identification_law_other_than_gradient(tmp_path, capsys):
    src = tmp_path / 'rig.yaml'
    src.write_text(RIG + 'identification: {law: {type: rls}}\n')
    out = tmp_path / 'm.yaml'
    assert main(['generate', str(src), '-o', str(out)]) == 0
    assert load_model(str(out)).raw['law'] == {'type': 'rls'}     # no gradient defaults
    src.write_text(RIG + 'identification: {law: {type: rls, gamma: 3.0}}\n')
    capsys.readouterr()
    assert main(['generate', str(src)]) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'the generated model does not load (check ' \
        "identification.law and identification.excitation): <dict>: model 'user_rig2': law: " \
        "unknown key 'gamma'" in err
