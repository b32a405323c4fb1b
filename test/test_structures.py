# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""The tracking plant's symmetric variant (reference: test_plants.py) and model structures."""

import numpy as np
import pytest

from tcs_identifier.core.models import load_model, ModelError
from tcs_identifier.core.plants import make_plant, PlantConfigError, simulate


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
    ({'delta': 0}, 'structures: delta: must be a finite number > 0'),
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
