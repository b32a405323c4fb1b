# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""The tracking plant's symmetric cross-connection variant and the model files' structures."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tcs_identifier.core.models import load_model, ModelError
from tcs_identifier.core.plants import make_plant, PlantConfigError, simulate
from tcs_identifier.core.signals import make_signal


def _symmetric_rhs(p, g, g1):
    """Eqs (31)-(33) and (34) with channel 2 receiving -(g - y) - k (g - y)'."""
    ax, bx, ay, by, k = p['a_x'], p['b_x'], p['a_y'], p['b_y'], p['k']

    def rhs(t, s):
        x, y, dy, x1, y1, dy1 = s
        e, e1 = g.value(t) - y, g1.value(t) - y1
        de, de1 = g.derivative(t) - dy, g1.derivative(t) - dy1
        return [-ax * x + bx * e, dy, -ay * dy + by * (x - e1 - k * de1),
                -ax * x1 + bx * e1, dy1, -ay * dy1 + by * (x1 - e - k * de)]
    return rhs


def test_symmetric_variant_matches_reference():
    p = {'a_x': 0.8, 'b_x': 1.5, 'a_y': 4.0, 'b_y': 0.5, 'k': 0.8}
    specs = {'g': {'type': 'multisine', 'components': [{'omega': 0.2}, {'omega': 0.9}]},
             'g1': {'type': 'sine', 'amplitude': 1.2, 'omega': 1.7, 'phase': 0.4}}
    plant = make_plant('tracking', dict(p, cross='symmetric'), specs)
    assert plant.cross == 'symmetric' and plant.parameters == p
    t, values = simulate(plant, 40.0, 100.0)
    g, g1 = make_signal(specs['g'], 'g'), make_signal(specs['g1'], 'g1')
    kick = p['b_y'] * p['k']     # at rest, inputs switched on at 0: y' and y1' jump
    x0 = [0, 0, -kick * g1.value(0.0), 0, 0, -kick * g.value(0.0)]
    r = solve_ivp(_symmetric_rhs(p, g, g1), (0.0, 40.0), x0, method='DOP853', rtol=1e-10,
                  atol=1e-12, t_eval=t)
    ref = r.y.T
    want = np.column_stack([g.value(t), g1.value(t), ref[:, 0], ref[:, 3], ref[:, 1],
                            ref[:, 4]])
    np.testing.assert_allclose(values, want, rtol=0, atol=1e-6)
    anti = make_plant('tracking', p, specs)
    assert anti.cross == 'antisymmetric'
    _, other = simulate(anti, 40.0, 100.0)
    assert np.max(np.abs(other[:, 5] - values[:, 5])) > 0.1   # the variants differ in y1


def test_symmetric_variant_with_identical_inputs_gives_identical_channels():
    spec = {'type': 'sine', 'omega': 0.5}
    plant = make_plant('tracking', {'b_y': 0.5, 'k': 0.8, 'cross': 'symmetric'},
                       {'g': spec, 'g1': spec})
    _, v = simulate(plant, 50.0, 50.0)
    np.testing.assert_allclose(v[:, 4], v[:, 5], rtol=0, atol=1e-12)   # y = y1
    np.testing.assert_allclose(v[:, 2], v[:, 3], rtol=0, atol=1e-12)   # x = x1


def test_bad_cross_value_is_rejected():
    with pytest.raises(PlantConfigError, match="'cross' must be one of antisymmetric, "
                                               'symmetric'):
        make_plant('tracking', {'cross': 'both'})


BASE = {'signals': ['u', 'y', 'w'], 'constants': {'mu': 1.0},
        'equations': [{'name': 'e1', 'output': 'y', 'regressors': {'a': 'y', 'b': 'u'}}],
        'parameters': {'p_a': '-a', 'p_b': 'b'}}


def _model(structures):
    return load_model(dict(BASE, structures=structures))


def test_structures_block_compiles():
    m = _model({'inputs': ['u'], 'delta': 0.3, 'layers': {'e1': 1},
                'pairs': [{'name': 'c1', 'u': 'u - y', 'y': 'y', 'input': 'u'},
                          {'u': 'w', 'y': 'y * 2'}],
                'true_values': {'a': '-p_a', 'b': 'p_b + mu'}})
    st = m.structures
    assert st.inputs == ('u',) and st.delta == 0.3 and st.layers == {'e1': 1}
    assert [p.name for p in st.pairs] == ['c1', 'y * 2 ~ w']
    assert st.pairs[0].channel_input == 'u'
    assert set(st.true_values) == {'a', 'b'}
    assert load_model(BASE).structures is None
    shipped = load_model('tracking').structures
    assert [p.u_text for p in shipped.pairs] == ['g1 - y1', 'g - y']
    assert shipped.layers == {'36.1': 1, '36.2': 2}


@pytest.mark.parametrize('structures, message', [
    ([1], 'structures: must be a mapping'),
    ({'pair': []}, "structures: unknown key 'pair'"),
    ({'inputs': ['g']}, "structures: inputs: 'g' is not a signal"),
    ({'delta': 0}, 'structures: delta: must be a number > 0'),
    ({'pairs': [{'u': 'u', 'y': 'y'}]}, 'structures: pairs: must be a list of two'),
    ({'pairs': [{'u': 'u'}, {'u': 'u', 'y': 'y'}]}, 'structures: pairs[0]: y: missing'),
    ({'pairs': [{'u': 'q', 'y': 'y'}, {'u': 'u', 'y': 'y'}]},
     'structures: pairs[0]: u: unknown name'),
    ({'pairs': [{'u': 'u', 'y': 'y'}, {'u': 'filt(u, 1)', 'y': 'y'}]}, 'structures: pairs[1]: u'),
    ({'pairs': [{'u': 'u', 'y': 'y', 'input': 'z'}, {'u': 'u', 'y': 'y'}]},
     "structures: pairs[0]: input: 'z' is not a signal"),
    ({'pairs': [{'u': 'u', 'y': 'y', 'x': 1}, {'u': 'u', 'y': 'y'}]},
     "structures: pairs[0]: unknown key 'x'"),
    ({'layers': {'e2': 1}}, "structures: layers: 'e2' is not an equation"),
    ({'layers': {'e1': 0}}, 'structures: layers: e1: must be an integer >= 1'),
    ({'true_values': {'c': '1'}}, "structures: true_values: 'c' is not a model parameter"),
    ({'true_values': {'a': 'p_q'}}, "structures: true_values: 'a'"),
])
def test_structures_errors_name_the_field(structures, message):
    with pytest.raises(ModelError) as exc:
        _model(structures)
    assert message in str(exc.value)
    assert '\n' not in str(exc.value)
