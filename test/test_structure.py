# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Structure-to-model generator and plants from descriptions (docs/systems.md).

* the generated representation (17) holds on simulated runs: z' - theta^T phi about 1e-12
  against a continuous-time reference with the filters (35) integrated alongside;
* the generated model equals a hand-derived one for the two-layer system;
* the plants match independent scipy references written from the equations;
* the shipped examples are identified within 1 % (shared and per-channel models), and the
  not identifiable parameters are named;
* unsupported cases (unmeasured signals, the parallel model (30), ...) fail with one line.
"""

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from structure_reference import _value, residuals
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.models import load_model
from tcs_identifier.core.plants import simulate
from tcs_identifier.core.structure.description import DescriptionError, load_system
from tcs_identifier.core.structure.description import parse_system
from tcs_identifier.core.structure.registry import make_system_plant
from tcs_identifier.core.structure.representation import build
from tcs_identifier.core.structure.writer import model_dict, model_text
from tcs_identifier.core.summary import summarize
import yaml

ROOT = Path(__file__).resolve().parents[1]

# A system no shipped file has: third-order element with a zero, a differentiating link
# into it, a function link into a relative-degree-1 element, a gain pair seen only as a
# product, a differentiating link into a relative-degree-1 element (filtered output).
OTHER = {
    'name': 'other', 'channels': 2,
    'parameters': {'a1': 2.0, 'b1': 1.5, 'p1': 3.0, 'p2': 4.0, 'p3': 2.0, 'n1': 0.5,
                   'n2': 3.0, 'kd': 0.4, 'c': 0.7, 'km': 2.0, 'ks': 0.5, 'f': 0.3, 'e': 0.25},
    'layers': [
        {'channels': {1: {'tf': {'num': ['b1'], 'den': [1, 'a1']}},
                      2: {'A': [['-a1']], 'B': ['km'], 'C': ['ks']}}},
        {'tf': {'num': ['n1', 'n2'], 'den': [1, 'p1', 'p2', 'p3']}},
    ],
    'links': [
        {'to': 'y1_2', 'from': 'y2_1', 'type': 'derivative', 'gain': 'c', 'kd': 'kd'},
        {'to': 'y2_1', 'type': 'function', 'gain': 'f', 'function': 'tanh(y1_1)'},
        {'to': 'y2_2', 'from': 'y1_1', 'type': 'constant', 'gain': '-c'},
        {'to': 'y1_1', 'from': 'y2_2', 'type': 'derivative', 'gain': 0.0, 'kd': 'e'},
    ],
    'inputs': {'g1': {'type': 'multisine', 'components': [{'omega': 0.3}, {'omega': 1.3}]},
               'g2': {'type': 'multisine', 'components': [{'omega': 0.5}, {'omega': 2.1}]}},
}


def _reference_functions(plant):
    """Right-hand side and exact signals of a plant, from its assembled matrices."""
    asm = plant._assembly
    m, n, terms = asm.matrices()
    names = plant.description.signal_names
    rows = {s: asm.output(s) for s in names}
    rows.update({s: asm.output(s) for _, node in terms for s in node.names()})
    last = {}

    def g_of(t):
        # rhs and signals ask for the same t in turn: the inputs once per time
        if last.get('t') != t:
            last['t'] = t
            last['g'] = np.array([plant.inputs[k].value(t) for k in plant.input_names])
        return last['g']

    def rhs(t, x):
        g = g_of(t)
        dx = m @ x + n @ g
        xs = np.concatenate([x, g])
        for col, node in terms:
            dx = dx + col * _value(node, {s: rows[s] @ xs for s in node.names()}, None)
        return dx

    def signals(t, x, dx):
        g = g_of(t)
        dg = np.array([plant.inputs[k].derivative(t) for k in plant.input_names])
        xs, dxs = np.concatenate([x, g]), np.concatenate([dx, dg])
        return ({s: rows[s] @ xs for s in names}, {s: rows[s] @ dxs for s in names})

    return rhs, signals, asm.nx


@pytest.mark.parametrize('which', ['two_layer', 'three_channel', 'other'])
def test_representation_residual_is_rounding_error(which):
    system = parse_system(OTHER, '<other>') if which == 'other' else load_system(which)
    rep = build(system)
    model = load_model(model_dict(rep))
    plant = make_system_plant(system)
    rhs, signals, nx = _reference_functions(plant)
    # the check could fail: a wrong coefficient leaves a visible residual
    wrong = dict(rep.truth)
    key = sorted(wrong)[-1]
    wrong[key] += 0.01
    res, res_wrong = residuals(model, [rep.truth, wrong], rhs, signals, nx,
                               np.linspace(0.0, 40.0, 201))
    assert set(res) == {e.name for e in system.elements}
    assert max(res.values()) < 1e-11, res
    assert max(res_wrong.values()) > 1e-4


def test_other_system_structure():
    rep = build(parse_system(OTHER, '<other>'))
    eqs = {e.element: e for e in rep.equations}
    # kd e on y2_2' into a relative-degree-1 element: output filtered, as the filtered (40)
    assert eqs['y1_1'].output == 'filt(y1_1, mu)' and eqs['y1_1'].filtered
    assert eqs['y1_2'].output == 'y1_2'
    assert (eqs['y1_2'].order, eqs['y1_2'].relative_degree) == (3, 2)
    assert set(rep.physical) == set(OTHER['parameters']) - {'km', 'ks'}
    assert 'ks' in rep.not_recovered['km'] and 'km' in rep.not_recovered['ks']
    assert rep.combinations == {'km * ks': 'th1_u0_c2'}
    values = dict(rep.truth, mu=rep.mu)
    model = load_model(model_dict(rep))
    for name, node in model.physical.items():
        assert math.isclose(_value(node, values, None), OTHER['parameters'][name],
                            rel_tol=1e-12), name


# The two-layer system by hand (docs/systems.md): layer 1 y' = -a1 y + b1 (g - y_2);
# layer 2 y'' + a21 y' + a22 y = b2 u, u = y_1 + d y_j1 + kd y_j1', divided by (s + mu):
# y' = (mu - a21) y + (a21 mu - mu^2 - a22) F y + b2 F y_1 + b2 d F y_j1 + b2 kd F y_j1'
# with F y_j1' = s/(s + mu) y_j1 = dfilt(y_j1, mu).
HAND = {
    'name': 'two_layer_hand', 'system': 'two_layer',
    'signals': ['g1', 'g2', 'y1_1', 'y2_1', 'y1_2', 'y2_2'],
    'interpolation': {'g1': 'auto', 'g2': 'auto'},
    'constants': {'mu': 1.5},
    'equations': [
        {'name': 'y1_1', 'output': 'y1_1', 'chi': 2.0,
         'regressors': {'th1_y0': 'y1_1', 'th1_u0': 'g1 - y1_2'}},
        {'name': 'y2_1', 'output': 'y2_1', 'chi': 2.0,
         'regressors': {'th1_y0': 'y2_1', 'th1_u0': 'g2 - y2_2'}},
        {'name': 'y1_2', 'output': 'y1_2', 'chi': 2.0,
         'regressors': {'th2_y0': 'y1_2', 'th2_y1': 'filt(y1_2, mu)',
                        'th2_u1': 'filt(y1_1, mu)', 'th2_l1_d1': 'dfilt(y2_1, mu)',
                        'th2_l1_1': 'filt(y2_1, mu)'}},
        {'name': 'y2_2', 'output': 'y2_2', 'chi': 2.0,
         'regressors': {'th2_y0': 'y2_2', 'th2_y1': 'filt(y2_2, mu)',
                        'th2_u1': 'filt(y2_1, mu)', 'th2_l1_d1': '-dfilt(y1_1, mu)',
                        'th2_l1_1': '-filt(y1_1, mu)'}},
    ],
    'parameters': {'a1': '-th1_y0', 'b1': 'th1_u0', 'a21': 'mu - th2_y0',
                   'a22': 'mu * (mu - th2_y0) - mu * mu - th2_y1', 'b2': 'th2_u1',
                   'kd': 'th2_l1_d1 / th2_u1', 'd': 'th2_l1_1 / th2_u1'},
}


def test_generated_equals_hand_derived_two_layer():
    system = load_system('two_layer')
    p = system.parameters
    mu = 1.5
    hand_theta = {'th1_y0': -p['a1'], 'th1_u0': p['b1'], 'th2_y0': mu - p['a21'],
                  'th2_y1': p['a21'] * mu - mu * mu - p['a22'], 'th2_u1': p['b2'],
                  'th2_l1_d1': p['b2'] * p['kd'], 'th2_l1_1': p['b2'] * p['d']}
    rep = build(system)
    assert rep.truth == pytest.approx(hand_theta, rel=1e-14)
    gen = model_dict(rep)
    hand = dict(HAND, law=gen['law'], excitation=gen['excitation'])
    assert [e['name'] for e in gen['equations']] == [e['name'] for e in hand['equations']]
    for ge, he in zip(gen['equations'], hand['equations']):
        assert set(ge['regressors']) == set(he['regressors'])
    # identical estimates on the same data (the regressors agree up to where a sign sits)
    plant = make_system_plant(system)
    t, v = simulate(plant, 60.0, 100.0)
    out = []
    for data in (gen, hand):
        ident = Identifier(load_model(data))
        cols = [plant.signal_names.index(s) for s in ident.signal_names]
        hist = ident.run(t, v[:, cols])
        out.append(dict(zip(ident.physical_names, ident.physical(hist.theta[-1]))))
    assert set(out[0]) == set(out[1]) == set(p)
    for k in p:
        assert out[0][k] == pytest.approx(out[1][k], rel=1e-9, abs=1e-12), k


# Example 1 of the paper, (31)-(34), as a description: channel 1 (g, x, y) and channel 2
# (g1, x1, y1) of docs/signals_and_plants.md are g1, y1_1, y1_2 and g2, y2_1, y2_2 here.
TRACKING = {
    'name': 'tracking_described', 'channels': 2,
    'parameters': {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0},
    'layers': [{'A': [['-a_x']], 'B': ['b_x'], 'C': [1]},
               {'tf': {'num': ['b_y'], 'den': [1, 'a_y', 0]}}],
    'links': [{'to': 'y1_2', 'from': 'g2 - y2_2', 'type': 'derivative', 'gain': -1, 'kd': '-k'},
              {'to': 'y2_2', 'from': 'g1 - y1_2', 'type': 'derivative', 'gain': 1, 'kd': 'k'}],
    'identification': {'elements': ['y1_1', 'y1_2'], 'mu': 1.5},   # one channel (Note 4),
}                                                                  # the paper's mu1


def test_generated_model_of_example_1_is_the_papers_36():
    """From the structure of (31)-(34), the generator writes (36.1), (36.2) and their map."""
    rep = build(parse_system(TRACKING, 'tracking.yaml'))
    gen = model_dict(rep)
    assert [e['regressors'] for e in gen['equations']] == [
        {'th1_y0': 'y1_1', 'th1_u0': 'g1 - y1_2'},
        {'th2_y0': 'y1_2', 'th2_y1': 'filt(y1_2, mu)', 'th2_u1': 'filt(-g2 + y1_1 + y2_2, mu)',
         'th2_l1_d1': 'dfilt(g2 - y2_2, mu)'}]
    assert gen['parameters'] == {'a_x': '-th1_y0', 'b_x': 'th1_u0', 'a_y': 'mu - th2_y0',
                                 'b_y': 'th2_u1', 'k': 'th2_l1_d1 / (-th2_u1)'}
    # ... and identifies like the shipped, hand-written tracking model on the same data
    shipped = load_model('tracking')
    for eq, chi in zip(gen['equations'], [e.chi for e in shipped.equations]):
        eq['chi'] = chi
    gen['law'] = dict(shipped.raw['law'])
    gen['excitation'] = dict(shipped.raw['excitation'])
    from tcs_identifier.core.systems import make_plant, SYSTEMS
    plant = make_plant('tracking', None, SYSTEMS['tracking'].preset('rich'))
    t, v = simulate(plant, 60.0, 100.0)
    rename = {'g1': 'g', 'g2': 'g1', 'y1_1': 'x', 'y2_1': 'x1', 'y1_2': 'y', 'y2_2': 'y1'}
    out = []
    for model, names in ((load_model(gen), rename), (shipped, None)):
        ident = Identifier(model)
        cols = [plant.signal_names.index(names[s] if names else s) for s in ident.signal_names]
        hist = ident.run(t, v[:, cols])
        out.append(dict(zip(ident.physical_names, ident.physical(hist.theta[-1]))))
    assert set(out[0]) == set(out[1]) == set(TRACKING['parameters'])
    for k in out[1]:
        assert out[0][k] == pytest.approx(out[1][k], rel=1e-9), k


def _two_layer_reference(p, g1, g2):
    def f(t, x):
        y11, y21, q1, v1, q2, v2 = x
        d11 = -p['a1'] * y11 + p['b1'] * (g1(t) - q1)
        d21 = -p['a1'] * y21 + p['b1'] * (g2(t) - q2)
        u12 = y11 + p['d'] * y21 + p['kd'] * d21
        u22 = y21 - p['d'] * y11 - p['kd'] * d11
        return [d11, d21, v1, -p['a22'] * q1 - p['a21'] * v1 + p['b2'] * u12,
                v2, -p['a22'] * q2 - p['a21'] * v2 + p['b2'] * u22]
    return f, lambda x: np.array([x[0], x[1], x[2], x[4]])


def _three_channel_reference(p, g1, g2, g3):
    def f(t, x):
        x1, x2, x3, z1, z2, z3 = x
        return [-p['a11'] * x1 + p['b11'] * (g1(t) - z1),
                -p['a12'] * x2 + p['b12'] * (g2(t) - z2),
                -p['a13'] * x3 + p['km'] * (g3(t) - z3),
                -p['a2'] * z1 + p['b2'] * (x1 + p['d31'] * p['ks'] * x3),
                -p['a2'] * z2 + p['b2'] * (x2 + p['d12'] * math.tanh(x1)),
                -p['a2'] * z3 + p['b2'] * (p['ks'] * x3 + p['d23'] * x2 * abs(x2))]
    return f, lambda x: np.array([x[0], x[1], p['ks'] * x[2], x[3], x[4], x[5]])


@pytest.mark.parametrize('which', ['two_layer', 'three_channel'])
def test_plant_matches_independent_reference(which):
    system = load_system(which)
    plant = make_system_plant(system)
    g = [plant.inputs[n].value for n in system.input_names]
    build_ref = _two_layer_reference if which == 'two_layer' else _three_channel_reference
    f, outputs = build_ref(system.parameters, *g)
    t = np.linspace(0.0, 30.0, 301)
    sol = solve_ivp(f, (0, 30), np.zeros(6), method='DOP853', rtol=1e-11, atol=1e-12,
                    t_eval=t)
    _, values = simulate(plant, 30.0, 10.0)
    m = system.channels
    assert plant.signal_names[:m] == system.input_names
    ref = np.array([outputs(sol.y[:, k]) for k in range(t.size)])
    assert np.max(np.abs(values[:, m:] - ref)) < 1e-9
    assert np.max(np.abs(ref)) > 0.3              # the run is not trivially at rest


@pytest.mark.parametrize('which, shared', [('two_layer', True), ('three_channel', False)])
def test_shipped_examples_identified_within_one_percent(which, shared):
    system = load_system(which)
    plant = make_system_plant(system)
    t, v = simulate(plant, 300.0, 100.0)
    model = load_model(which)
    ident = Identifier(model)
    cols = [plant.signal_names.index(s) for s in ident.signal_names]
    res = summarize(ident, ident.run(t, v[:, cols]), system.parameters)
    rep = build(system)
    assert set(res['parameters']) == set(rep.physical)
    for k in rep.physical:
        assert res['parameters_identifiable'][k], k
        assert abs(res['relative_errors'][k]) < 0.01, (k, res['relative_errors'][k])
    names = [set(e.params) for e in model.equations]
    if shared:          # Note 4: every channel's equation of a layer uses the same parameters
        assert names[0] == names[1] and names[2] == names[3]
    else:               # Note 5: the first layers have their own parameters per channel
        assert not names[0] & names[1] and not names[1] & names[2]
        assert set(rep.not_recovered) == {'km', 'ks'}


@pytest.mark.parametrize('which', ['two_layer', 'three_channel', 'pan_tilt'])
def test_shipped_model_files_are_the_generated_ones(which):
    text = (ROOT / 'config' / 'models' / ('%s.yaml' % which)).read_text()
    generated = model_text(build(load_system(which)))
    assert text == generated
    assert 'config/systems/%s.yaml' % which in text


def _random_system(seed):
    """Return a random layered system: random orders, zeros, channels, links of every type."""
    rng = np.random.default_rng(seed)
    m, n = int(rng.integers(1, 4)), int(rng.integers(1, 4))
    params = {}

    def element(tag):
        q = int(rng.integers(1, 4))
        den = np.poly(-rng.uniform(0.5, 3.0, q))
        num = rng.uniform(0.3, 1.5, int(rng.integers(1, q + 1)))
        if rng.random() < 0.5:
            params.update({'a%s_%d' % (tag, j): float(den[j]) for j in range(1, q + 1)})
            params.update({'b%s_%d' % (tag, j): float(c) for j, c in enumerate(num)})
            return {'tf': {'num': ['b%s_%d' % (tag, j) for j in range(num.size)],
                           'den': [1] + ['a%s_%d' % (tag, j) for j in range(1, q + 1)]}}
        a = [[1.0 if c == r + 1 else 0.0 for c in range(q)] for r in range(q)]
        a[q - 1] = ['p%s_%d' % (tag, j) for j in range(q)]
        params.update({'p%s_%d' % (tag, j): float(-den[q - j]) for j in range(q)})
        params['k' + tag] = float(num[0])
        return {'A': a, 'B': [0.0] * (q - 1) + ['k' + tag], 'C': [1.0] + [0.0] * (q - 1)}

    layers = [element('%d' % k) if rng.random() < 0.5 else
              {'channels': {i: element('%d%d' % (k, i)) for i in range(1, m + 1)}}
              for k in range(1, n + 1)]
    names = ['y%d_%d' % (i, k) for k in range(1, n + 1) for i in range(1, m + 1)]
    links = []
    for j in range(int(rng.integers(0, 4))):
        to, src = str(rng.choice(names)), str(rng.choice(names))
        kind = str(rng.choice(['constant', 'derivative', 'function']))
        params['d%d' % j] = float(rng.uniform(-0.3, 0.3))
        link = {'to': to, 'type': kind, 'gain': 'd%d' % j}
        if kind == 'function':
            link['function'] = 'tanh(%s)' % src
        else:
            link['from'] = src
        if kind == 'derivative':
            params['kd%d' % j] = float(rng.uniform(-0.2, 0.2))
            link['kd'] = 'kd%d' % j
        links.append(link)
    inputs = {'g%d' % i: {'type': 'multisine', 'components': [
        {'omega': float(w)} for w in rng.uniform(0.2, 4.0, 3)]} for i in range(1, m + 1)}
    return {'name': 'r%d' % seed, 'channels': m, 'parameters': params, 'layers': layers,
            'links': links, 'inputs': inputs}


def test_random_structures_residual_is_rounding_error():
    """Check systems nobody wrote by hand: every accepted one satisfies its model."""
    accepted = 0
    for seed in range(14):
        system = parse_system(_random_system(seed), 'r%d' % seed)
        try:
            plant = make_system_plant(system)
        except DescriptionError as exc:     # unstable, or a genuine algebraic loop
            assert 'not stable' in str(exc) or 'algebraic loop' in str(exc), str(exc)
            continue
        rep = build(system)
        rhs, signals, nx = _reference_functions(plant)
        res = residuals(load_model(model_dict(rep)), rep.truth, rhs, signals, nx,
                        np.linspace(0.0, 20.0, 41))
        assert max(res.values()) < 1e-11, (seed, res)
        assert set(rep.physical) | set(rep.not_recovered) == set(system.parameters)
        accepted += 1
    assert accepted >= 8


def test_partial_measurement_with_selected_elements():
    """An element whose signals are unmeasured is left out; the rest is still modelled."""
    data = yaml.safe_load(yaml.safe_dump(OTHER))
    data['measured'] = ['g1', 'g2', 'y1_1', 'y1_2', 'y2_2']           # y2_1 not measured
    with pytest.raises(DescriptionError, match="signal 'y2_1' is not measured"):
        build(parse_system(data, 'partial.yaml'))
    data['identification'] = {'elements': ['y1_1']}
    rep = build(parse_system(data, 'partial.yaml'))
    assert [e.element for e in rep.equations] == ['y1_1']
    assert set(rep.physical) == {'a1', 'b1', 'e'}
    assert rep.not_recovered['p1'] == 'does not enter the identified equations'
    plant = make_system_plant(parse_system(data, 'partial.yaml'))
    assert plant.signal_names == ('g1', 'g2', 'y1_1', 'y1_2', 'y2_2')


def _bad(change, drop=()):
    data = yaml.safe_load(yaml.safe_dump(OTHER))
    for k in drop:
        data.pop(k)
    data.update(change)
    return data


@pytest.mark.parametrize('change, message', [
    ({'measured': ['g1', 'g2', 'y1_1', 'y1_2', 'y2_2']},
     "measured: signal 'y2_1' is not measured, but the equation (17) of element"),
    ({'identification': {'model': 'parallel'}},
     "identification.model: 'parallel' is not supported: the parallel model (30)"),
    ({'identification': {'elements': ['y9_1']}}, 'identification.elements: unknown element'),
    ({'layers': [{'tf': {'num': [1, 2], 'den': [1, 'a1']}}, {'A': [[-1]], 'B': [1], 'C': [1]}]},
     'layers[1].tf.num: the element must be strictly proper'),
    ({'layers': [{'tf': {'num': [1], 'den': ['a1', 1]}}, {'A': [[-1]], 'B': [1], 'C': [1]}]},
     'layers[1].tf.den[0]: the leading coefficient must be a nonzero number'),
    ({'links': [{'to': 'y1_2', 'type': 'function', 'function': 'tanh(c * y1_1)'}]},
     'links[1].function: unknown parameters must enter as the link'),
    ({'links': [{'to': 'y1_2', 'from': 'g1', 'type': 'derivative', 'kd': 1}]},
     "links[1].from: a differentiating link of an input g needs g'"),
    ({'links': [{'to': 'y1_5', 'from': 'y1_1', 'type': 'constant'}]}, 'links[1].to: must name'),
    ({'layers': [{'A': [['1 / a1']], 'B': [1], 'C': [1]}, {'A': [[-1]], 'B': [1], 'C': [1]}]},
     'layers[1].A[0][0]: must be a polynomial in the parameters'),
    ({'wiring': 1}, "unknown key 'wiring'"),
    ({'layers': [{'A': [[1.0]], 'B': [1], 'C': [1]}, {'A': [[1.0]], 'B': [1], 'C': [1]}],
      'links': []}, 'the interconnected linear part is not stable'),
])
def test_unsupported_cases_fail_with_one_line(change, message):
    with pytest.raises(DescriptionError) as info:
        system = parse_system(_bad(change), 'mine.yaml')
        build(system)
        make_system_plant(system)
    text = str(info.value)
    assert message in text, text
    assert '\n' not in text and text.startswith('mine.yaml')


def test_registry_resolves_description_files_and_refuses_taken_names(tmp_path):
    from tcs_identifier.core.layered import PlantConfigError
    from tcs_identifier.core.systems import get, SYSTEMS
    assert get('two_layer').model == 'two_layer' and 'three_channel' in SYSTEMS
    assert get(str(ROOT / 'config' / 'systems' / 'two_layer.yaml')).name == 'two_layer'
    mine = tmp_path / 'mine.yaml'
    mine.write_text('name: my_rig\nlayers: [{A: [[-a]], B: [1], C: [1]}]\nparameters: {a: 2.0}\n'
                    'inputs: {g1: 1.0, g2: {type: sine, omega: 1.0}}\n')
    entry = get(str(mine))
    assert entry.name == 'my_rig' and SYSTEMS['my_rig'] is entry and entry.model is None
    assert entry.parameters == {'a': 2.0} and entry.inputs == ('g1', 'g2')
    for taken in ('tracking', 'two_layer'):
        other = tmp_path / ('%s.yaml' % taken)
        other.write_text(mine.read_text().replace('my_rig', taken))
        with pytest.raises(PlantConfigError, match="the name '%s' is taken" % taken):
            get(str(other))
