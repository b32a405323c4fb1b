# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Model files: the shipped Examples 1 and 2 load as documented; bad files are refused clearly."""

import pytest
from tcs_identifier.core.expressions import ExpressionError
from tcs_identifier.core.models import find_model, load_model, ModelError
import yaml


def test_tracking_model_matches_the_paper():
    m = load_model('tracking')
    assert m.system == 'tracking'
    assert m.output_names == ('36.1', '36.2')
    assert m.params == ('ahat_x', 'bhat_x', 'ahat_y', 'ahat_py', 'ahat_theta', 'ahat_upsilon')
    assert tuple(m.physical) == ('a_x', 'b_x', 'a_y', 'b_y', 'k')
    assert [e.chi for e in m.equations] == [1.5, 2.0]          # chi_x, chi_y of the paper
    assert m.constants == {'mu1': 1.5}
    assert set(m.signals) == {'g', 'g1', 'x', 'y', 'y1'}      # channel 1 only (Note 4)
    assert len(m.filters) == 3                                 # p_y, p_theta, filt0 of (g1 - y1)


def test_corrector_model_has_eight_physical_parameters():
    m = load_model('corrector')
    assert tuple(m.physical) == ('alpha1', 'beta1', 'alpha2', 'mu2', 'beta2', 'alpha01',
                                 'alpha02', 'beta0')
    assert set(m.signals) == {'g', 'x1', 'x2', 'x6'}
    # u = |x1| sign(x2): both arguments are switching points the identifier splits at.
    assert sorted(a.key for a in m.switching) == ['x1', 'x2']


def test_physical_map_of_tracking_inverts_the_reparameterisation():
    from tcs_identifier.core.identifier import Identifier
    ident = Identifier('tracking')
    ax, bx, ay, by, k, mu = 1.2, 2.0, 5.95, 1.0, 5.0, 1.5
    theta = [-ax, bx, mu - ay, mu * (ay - mu), by, -by * k]
    assert ident.physical(theta).tolist() == pytest.approx([ax, bx, ay, by, k], abs=1e-12)


def write(tmp_path, data, name='m.yaml'):
    p = tmp_path / name
    p.write_text(yaml.safe_dump(data) if not isinstance(data, str) else data)
    return str(p)


BASE = {
    'name': 'mine',
    'signals': ['u', 'z'],
    'constants': {'mu': 2.0},
    'equations': [{'name': 'e1', 'output': 'z', 'chi': 1.0,
                   'regressors': {'a': 'z', 'b': 'filt(u, mu)'}}],
    'parameters': {'pole': '-a'},
}


def test_a_users_own_model_is_just_a_file(tmp_path):
    m = load_model(write(tmp_path, BASE))
    assert m.name == 'mine' and m.params == ('a', 'b') and m.signals == ('u', 'z')


@pytest.mark.parametrize('change, message', [
    ({'equations': [{'name': 'e1', 'output': 'z', 'regressors': {'a': 'q + 1'}}]},
     "equation 'e1': regressor 'a': unknown name"),
    ({'equations': [{'name': 'e1', 'output': 'z', 'regressors': {'a': 'z +* 1'}}]},
     "equation 'e1': regressor 'a': syntax error"),
    ({'equations': [{'name': 'e1', 'output': 'z', 'chi': -1, 'regressors': {'a': 'z'}}]},
     "equation 'e1': chi: must be > 0"),
    ({'equations': []}, 'equations: must be a non-empty list'),
    ({'law': {'type': 'magic'}}, "law: type 'magic' is not known"),
    ({'law': {'type': ['gradient']}}, "law: type '['gradient']' is not known"),
    ({'law': {'power_window': 0}}, 'law: power_window must be > 0, got 0'),
    ({'law': {'type': 'gradient', 'gain_scaling': 'powr'}},
     "law: gain_scaling must be 'power' or 'none'"),
    ({'law': {'gama': 1}}, "law: unknown key 'gama'"),
    ({'initial': {'c': 1.0}}, "initial: 'c' is not a model parameter"),
    ({'gamma': {'a': 0}}, 'gamma: a: must be > 0'),
    ({'parameters': {'p': 'filt(a, 1)'}}, "parameters: 'p': filt() is not allowed here"),
    ({'interpolation': {'u': 'cubic'}}, 'interpolation: u: must be one of'),
    ({'colour': 'red'}, "unknown key 'colour'"),
])
def test_bad_model_files_name_file_model_and_field(tmp_path, change, message):
    data = dict(BASE, **change)
    path = write(tmp_path, data)
    with pytest.raises((ModelError, ExpressionError)) as info:
        load_model(path)
    text = str(info.value)
    assert text.startswith(path)
    assert "model 'mine'" in text
    assert message in text
    assert '\n' not in text


def test_not_yaml_and_missing_files(tmp_path):
    with pytest.raises(ModelError, match='not valid YAML'):
        load_model(write(tmp_path, 'equations: [\n  - {name: x', 'bad.yaml'))
    with pytest.raises(ModelError, match='model file not found'):
        load_model(str(tmp_path / 'nope.yaml'))
    with pytest.raises(ModelError, match="unknown model 'nope' .*corrector.*tracking"):
        find_model('nope')
