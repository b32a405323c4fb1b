# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Plants against independent scipy references of the paper's eqs (1)-(2), (31)-(34), (38)."""

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from tcs_identifier.core.plants import make_plant, MeasurementNoise, PlantConfigError, simulate
from tcs_identifier.core.signals import make_signal

RTOL = 1e-10
ATOL = 1e-12


def _solve(rhs, x0, t_eval, t0=None):
    t0 = t_eval[0] if t0 is None else t0
    r = solve_ivp(rhs, (t0, t_eval[-1]), x0, method='DOP853', rtol=RTOL, atol=ATOL,
                  t_eval=t_eval)
    assert r.status == 0
    return r.y.T


# ---------------------------------------------------------------------------------------------
# Example 1, eqs (31)-(34), written in the original states with g' taken from the signal.

def _tracking_rhs(p, g, g1, c=1.0):
    # c = 1: (34) as printed; c = -1: the symmetric variant, channel 2 receiving
    # -(g - y) - k (g - y)' as channel 1 receives -(g1 - y1) - k (g1 - y1)'.
    ax, bx, ay, by, k = p['a_x'], p['b_x'], p['a_y'], p['b_y'], p['k']

    def rhs(t, s):
        x, y, dy, x1, y1, dy1 = s
        e, e1 = g.value(t) - y, g1.value(t) - y1
        de, de1 = g.derivative(t) - dy, g1.derivative(t) - dy1
        return [-ax * x + bx * e,
                dy,
                -ay * dy + by * (x - e1 - k * de1),
                -ax * x1 + bx * e1,
                dy1,
                -ay * dy1 + by * (x1 + c * (e + k * de))]
    return rhs


def _tracking_x0(p, g, g1, c=1.0):
    # At rest, inputs switched on at t = 0: the k (g1 - y1)' term kicks y' by -b_y k g1(0).
    kick = p['b_y'] * p['k']
    return [0, 0, -kick * g1.value(0.0), 0, 0, c * kick * g.value(0.0)]


PAPER_TRACKING = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}


@pytest.mark.parametrize('params, inputs', [
    (PAPER_TRACKING, None),
    ({'a_x': 0.8, 'b_x': 1.5, 'a_y': 4.0, 'b_y': 2.0, 'k': 1.5},
     {'g': {'type': 'multisine', 'components': [{'omega': 0.2}, {'omega': 0.9},
                                                {'omega': 5.0}]},
      'g1': {'type': 'multisine', 'components': [{'omega': 7.0, 'phase': 1.0},
                                                 {'omega': 7.7}], 'offset': 0.3}}),
])
def test_tracking_matches_reference(params, inputs):
    plant = make_plant('tracking', params, inputs)
    assert plant.signal_names == ('g', 'g1', 'x', 'x1', 'y', 'y1')
    assert plant.parameters == params
    t, values = simulate(plant, 40.0, 100.0)
    g, g1 = plant.inputs['g'], plant.inputs['g1']
    ref = _solve(_tracking_rhs(params, g, g1), _tracking_x0(params, g, g1), t)
    want = np.column_stack([g.value(t), g1.value(t), ref[:, 0], ref[:, 3], ref[:, 1],
                            ref[:, 4]])
    np.testing.assert_allclose(values, want, rtol=0, atol=1e-6)
    assert np.max(np.abs(values[:, 2:])) > 0.1  # not a trivially zero response
    np.testing.assert_allclose(plant.state(), ref[-1], atol=1e-6)


def test_tracking_symmetric_variant_matches_reference():
    p = {'a_x': 0.8, 'b_x': 1.5, 'a_y': 4.0, 'b_y': 0.5, 'k': 0.8}
    inputs = {'g': {'type': 'multisine', 'components': [{'omega': 0.2}, {'omega': 0.9}]},
              'g1': {'type': 'sine', 'amplitude': 1.2, 'omega': 1.7, 'phase': 0.4}}
    plant = make_plant('tracking', dict(p, cross='symmetric'), inputs)
    assert plant.cross == 'symmetric' and plant.parameters == p
    t, values = simulate(plant, 40.0, 100.0)
    g, g1 = plant.inputs['g'], plant.inputs['g1']
    ref = _solve(_tracking_rhs(p, g, g1, -1.0), _tracking_x0(p, g, g1, -1.0), t)
    want = np.column_stack([g.value(t), g1.value(t), ref[:, 0], ref[:, 3], ref[:, 1],
                            ref[:, 4]])
    np.testing.assert_allclose(values, want, rtol=0, atol=1e-6)
    _, other = simulate(make_plant('tracking', p, inputs), 40.0, 100.0)
    assert np.max(np.abs(other[:, 5] - values[:, 5])) > 0.1   # the variants differ in y1


def test_tracking_square_input_handled_without_g_derivative():
    # PRBS inputs jump every 0.5 s (on the 100 Hz grid): each jump of g1 kicks y' by
    # -b_y k (jump), of g kicks y1' by +b_y k (jump); between jumps the inputs are constant.
    inputs = {'g': {'type': 'prbs', 'bit_period': 0.5, 'order': 7, 'seed': 1},
              'g1': {'type': 'prbs', 'bit_period': 0.5, 'order': 7, 'seed': 9,
                     'amplitude': 0.5}}
    plant = make_plant('tracking', None, inputs)
    t, values = simulate(plant, 20.0, 100.0)
    g, g1 = plant.inputs['g'], plant.inputs['g1']
    p = PAPER_TRACKING
    rhs = _tracking_rhs(p, g, g1)  # g' = 0 between jumps
    state = np.array(_tracking_x0(p, g, g1), dtype=float)
    rows = []
    for k in range(40):
        seg = t[(t >= 0.5 * k) & (t <= 0.5 * (k + 1))]
        if k > 0:
            kick = p['b_y'] * p['k']
            state[2] -= kick * (g1.value(0.5 * k) - g1.value(0.5 * k - 0.25))
            state[5] += kick * (g.value(0.5 * k) - g.value(0.5 * k - 0.25))
        ref = _solve(rhs, state, seg)
        rows.append(ref[:-1])
        state = ref[-1].copy()
    rows.append(state[None, :])
    ref = np.concatenate(rows)
    np.testing.assert_allclose(values[:, [2, 3, 4, 5]], ref[:, [0, 3, 1, 4]], atol=1e-6)


def test_tracking_eigenvalues_with_paper_parameters():
    plant = make_plant('tracking')
    eig = np.linalg.eigvals(plant.state_matrix)
    assert np.all(eig.real < 0)
    slowest = eig[np.argmax(eig.real)]
    assert slowest.real == pytest.approx(-0.271, abs=0.005)
    assert abs(slowest.imag) == pytest.approx(0.114, abs=0.005)
    # Same spectrum as the Jacobian of the independent reference right-hand side.
    rhs = _tracking_rhs(PAPER_TRACKING, make_signal(0.0), make_signal(0.0))
    jac = np.column_stack([rhs(0.0, e) for e in np.eye(6)])
    np.testing.assert_allclose(np.sort_complex(eig), np.sort_complex(np.linalg.eigvals(jac)),
                               atol=1e-9)


# ---------------------------------------------------------------------------------------------
# Example 2, eq (38), in the original states with g' from the signal.

PAPER_CORRECTOR = {'alpha1': 1.05, 'beta1': 3.5, 'alpha2': 2.2, 'mu2': 2.7, 'beta2': 2.2,
                   'alpha01': 3.0, 'alpha02': 5.03, 'beta0': 5.2}


def _corrector_rhs(p, g):
    def rhs(t, s):
        x1, x2, x6, x7 = s
        e = g.value(t) - x6
        return [-p['alpha1'] * x1 + p['beta1'] * e,
                -p['alpha2'] * x2 + p['mu2'] * (g.derivative(t) - x7) + p['beta2'] * e,
                x7,
                -p['alpha01'] * x7 - p['alpha02'] * x6 + p['beta0'] * x1 * np.sign(x1)
                * np.sign(x2)]
    return rhs


def _corrector_reference(plant, t):
    g = plant.inputs['g']
    x0 = [0.0, plant.parameters['mu2'] * g.value(0.0), 0.0, 0.0]
    ref = _solve(_corrector_rhs(plant.parameters, g), x0, t)
    return np.column_stack([g.value(t), ref[:, 0], ref[:, 1], ref[:, 2]])


def test_corrector_matches_reference_before_the_relay_bursts():
    plant = make_plant('corrector')
    assert plant.signal_names == ('g', 'x1', 'x2', 'x6')
    assert plant.parameters == PAPER_CORRECTOR
    t, values = simulate(plant, 17.0, 100.0)  # x2 first changes sign at about 18.1 s
    np.testing.assert_allclose(values, _corrector_reference(plant, t), rtol=0, atol=1e-6)


def test_corrector_through_relay_bursts_and_step_size():
    # In the bursts of sign(x2) switchings the solution is sensitive to the switching times:
    # references and step sizes agree to about 1e-4, not better (see the docs).
    plant = make_plant('corrector')
    t, v3 = simulate(plant, 30.0, 100.0)                # the first burst: 18-20 s
    assert np.max(np.abs(v3 - _corrector_reference(plant, t))) < 2e-3
    fine = make_plant('corrector', max_step=1e-4)
    t, v3 = simulate(plant, 200.0, 100.0)
    t, v4 = simulate(fine, 200.0, 100.0)
    assert np.max(np.abs(v3 - v4)) < 1e-3


def test_corrector_paper_correlation_and_degenerate_mu2():
    t, v = simulate(make_plant('corrector'), 600.0, 50.0)
    late = t > 100.0
    assert np.corrcoef(v[late, 1], v[late, 2])[0, 1] == pytest.approx(0.94, abs=0.01)
    # mu2 = 1 with alpha2 = beta2: (mu2 s + beta2)/(s + alpha2) = 1, so x2 = g - x6 exactly.
    t, v = simulate(make_plant('corrector', {'mu2': 1.0}), 100.0, 20.0)
    np.testing.assert_allclose(v[:, 2], v[:, 0] - v[:, 3], atol=1e-9)


def test_corrector_jump_of_x2_at_switch_on():
    plant = make_plant('corrector', inputs={'g': {'type': 'constant', 'value': 0.8}})
    assert plant.sample()[2] == pytest.approx(2.7 * 0.8)


# ---------------------------------------------------------------------------------------------
# Layered system, eqs (1)-(2).

def _layer(a, b, c):
    return {'A': a, 'B': b, 'C': c}


L1 = _layer([[-1.0, 0.5], [0.0, -2.0]], [0.3, 1.0], [1.0, 0.5])       # C^T B != 0
L2 = _layer([[0.0, 1.0], [-2.0, -3.0]], [0.0, 1.0], [2.0, 0.0])
L3 = _layer([[0.0, 1.0], [-1.0, -1.5]], [0.0, 1.0], [1.0, 0.0])       # C^T B == 0
INPUTS = {'g1': {'type': 'multisine', 'components': [{'omega': 0.3}, {'omega': 2.1}]},
          'g2': {'type': 'sine', 'amplitude': 0.7, 'omega': 1.1, 'phase': 0.4}}


def _mats(layer):
    return (np.array(layer['A'], dtype=float), np.array(layer['B'], dtype=float),
            np.array(layer['C'], dtype=float))


def _layered_reference(plant, t, channel_layers, cross):
    """Two 2-state layers per channel; cross[i] = (gain, kd) is d_1 received by channel i."""
    g = [plant.inputs['g1'], plant.inputs['g2']]
    mats = [[_mats(x) for x in channel_layers[i]] for i in (0, 1)]

    def rhs(t, s):
        x = [[s[0:2], s[4:6]], [s[2:4], s[6:8]]]  # x[i][k], layer-major state order
        dx = [[None, None], [None, None]]
        dy1 = [0.0, 0.0]
        for i in (0, 1):
            a, b, c = mats[i][0]
            u = g[i].value(t) - mats[i][1][2] @ x[i][1]
            dx[i][0] = a @ x[i][0] + b * u
            dy1[i] = c @ dx[i][0]
        for i in (0, 1):
            j = 1 - i
            a, b, c = mats[i][1]
            y_prev = mats[i][0][2] @ x[i][0]
            v = cross[i][0] * (mats[j][0][2] @ x[j][0]) + cross[i][1] * dy1[j]
            dx[i][1] = a @ x[i][1] + b * (y_prev + v)
        return np.concatenate([dx[0][0], dx[1][0], dx[0][1], dx[1][1]])

    ref = _solve(rhs, np.zeros(8), t)
    cols = [g[0].value(t), g[1].value(t)]
    for k, sl in ((0, slice(0, 4)), (1, slice(4, 8))):
        for i in (0, 1):
            c = mats[i][k][2]
            cols.append(ref[:, sl][:, 2 * i:2 * i + 2] @ c)
    return np.column_stack(cols)


def test_layered_one_layer_is_unity_feedback():
    plant = make_plant('layered', {'layers': [L1]}, INPUTS)
    assert plant.signal_names == ('g1', 'g2', 'y1_1', 'y2_1')
    t, values = simulate(plant, 30.0, 100.0)
    a, b, c = _mats(L1)
    for i, name in ((0, 'g1'), (1, 'g2')):
        g = plant.inputs[name]
        ref = _solve(lambda t, x: a @ x + b * (g.value(t) - c @ x), np.zeros(2), t)
        np.testing.assert_allclose(values[:, 2 + i], ref @ c, atol=1e-6)


@pytest.mark.parametrize('cross', [
    {'type': 'constant', 'gain': 0.6},
    {'type': 'derivative', 'gain': 0.4, 'kd': 0.25},
])
def test_layered_two_layers_identical_channels(cross):
    params = {'layers': [L1, L2], 'cross': [cross]}
    plant = make_plant('layered', params, INPUTS)
    assert plant.signal_names == ('g1', 'g2', 'y1_1', 'y2_1', 'y1_2', 'y2_2')
    t, values = simulate(plant, 30.0, 100.0)
    d = (cross['gain'], cross.get('kd', 0.0))
    want = _layered_reference(plant, t, [[L1, L2], [L1, L2]], [d, d])
    np.testing.assert_allclose(values, want, rtol=0, atol=1e-6)
    assert plant.parameters['A1_1_1'] == -2.0 and plant.parameters['C2_0'] == 2.0
    assert plant.parameters['d1'] == cross['gain']
    assert ('d1_kd' in plant.parameters) == (cross['type'] == 'derivative')
    # Identical channels and identical inputs give identical outputs.
    same = make_plant('layered', params, {'g1': INPUTS['g1'], 'g2': INPUTS['g1']})
    _, v = simulate(same, 10.0, 50.0)
    np.testing.assert_allclose(v[:, 2::2], v[:, 3::2], rtol=0, atol=1e-13)


def test_layered_non_identical_channels_and_asymmetric_cross():
    l2b = _layer([[0.0, 1.0], [-3.0, -2.0]], [0.0, 1.5], [1.0, 0.2])
    params = {'layers': [L1, L2],
              'cross': [{'type': 'derivative', 'gain': 0.5, 'kd': 0.2}],
              'channels': {2: {'layers': {2: l2b},
                               'cross': [{'type': 'derivative', 'gain': -0.5, 'kd': -0.2}]}}}
    plant = make_plant('layered', params, INPUTS)
    t, values = simulate(plant, 30.0, 100.0)
    want = _layered_reference(plant, t, [[L1, L2], [L1, l2b]], [(0.5, 0.2), (-0.5, -0.2)])
    np.testing.assert_allclose(values, want, rtol=0, atol=1e-6)
    p = plant.parameters
    assert p['A1_0_1'] == 0.5                          # layer 1 still shared
    assert p['A2_1_0_ch1'] == -2.0 and p['A2_1_0_ch2'] == -3.0
    assert p['d1_kd_ch1'] == 0.2 and p['d1_kd_ch2'] == -0.2
    same = make_plant('layered', params, {'g1': INPUTS['g1'], 'g2': INPUTS['g1']})
    _, v = simulate(same, 10.0, 50.0)
    assert np.max(np.abs(v[:, 4] - v[:, 5])) > 1e-2
    # plant.config (also after a JSON round trip) rebuilds the same plant.
    again = make_plant('layered', json.loads(json.dumps(plant.config)), INPUTS)
    assert again.parameters == plant.parameters
    np.testing.assert_array_equal(simulate(again, 30.0, 100.0)[1], values)


def test_layered_nested_cross_connection_derivative_of_derivative():
    # Three layers, d_1 differentiating and nested in d_2 (eq 2 as read in the docs):
    # v_1,2 = d_2[y_2,2 + d_1[v_2,1]], v_2,1 = d_1[y_1,1]: needs y_1,1'' (exact: C^T B = 0).
    d1, d2 = (0.5, 0.3), 0.4
    l3 = _layer([[-2.0]], [1.0], [1.0])
    params = {'layers': [L3, L2, l3],
              'cross': [{'type': 'derivative', 'gain': d1[0], 'kd': d1[1]}, d2]}
    plant = make_plant('layered', params, INPUTS)
    t, values = simulate(plant, 20.0, 100.0)
    g = [plant.inputs['g1'], plant.inputs['g2']]
    (a1, b1, c1), (a2, b2, c2), (a3, b3, c3) = _mats(L3), _mats(L2), _mats(l3)

    def rhs(t, s):
        x1, x2, x3 = [s[0:2], s[2:4]], [s[4:6], s[6:8]], [s[8:9], s[9:10]]
        out = [None] * 6
        y, dy, ddy, v1 = [0, 0], [0, 0], [0, 0], [0, 0]
        for i in (0, 1):
            u = g[i].value(t) - c3 @ x3[i]
            out[i] = a1 @ x1[i] + b1 * u
            y[i], dy[i] = c1 @ x1[i], c1 @ out[i]
            ddy[i] = c1 @ a1 @ out[i]                   # C^T B = 0
        for i in (0, 1):
            j = 1 - i
            v1[i] = d1[0] * y[j] + d1[1] * dy[j]
            out[2 + i] = a2 @ x2[i] + b2 * (y[i] + v1[i])
        for i in (0, 1):
            j = 1 - i
            dv1_j = d1[0] * dy[i] + d1[1] * ddy[i]      # v_j,1 = d_1[y_i,1]
            nested = d1[0] * v1[j] + d1[1] * dv1_j
            v2 = d2 * (c2 @ x2[j] + nested)
            out[4 + i] = a3 @ x3[i] + b3 * (c2 @ x2[i] + v2)
        return np.concatenate(out)

    ref = _solve(rhs, np.zeros(10), t)
    want = np.column_stack([g[0].value(t), g[1].value(t), ref[:, 0:2] @ c1, ref[:, 2:4] @ c1,
                            ref[:, 4:6] @ c2, ref[:, 6:8] @ c2, ref[:, 8], ref[:, 9]])
    np.testing.assert_allclose(values, want, rtol=0, atol=1e-6)


@pytest.mark.parametrize('params, message', [
    ({'layers': [_layer([[0.5]], [1], [1])]}, "'layers[1].A' is not Hurwitz"),
    ({'layers': [L1, _layer([[-1, 0], [0, 0.1]], [1, 0], [1, 0])], 'cross': [0.5]},
     "'layers[2].A' is not Hurwitz"),
    ({'layers': [L1], 'channels': {2: {'layers': {1: {'A': [[1, 0], [0, -1]]}}}}},
     "'channels.2.layers[1].A' is not Hurwitz"),
    ({'layers': [_layer([[-1.0]], [1, 2], [1])]}, "'layers[1].B' must be a vector of length 1"),
    ({'layers': [_layer([[-1.0, 0]], [1], [1])]}, "'layers[1].A' must be a square matrix"),
    ({'layers': [_layer([[-1.0]], [1], ['x'])]}, "'layers[1].C' must be numeric"),
    ({'layers': [_layer([[float('inf')]], [1], [1])]}, "'layers[1].A' must be finite"),
    ({'layers': [{'A': [[-1.0]], 'B': [1]}]}, "'layers[1].C' is missing"),
    ({'layers': [L1], 'gain': 2}, "unknown parameter 'gain'"),
    ({'layers': [L1, L2]}, "'cross' must list 1 cross-connection"),
    ({'layers': [L1, L2], 'cross': [{'type': 'derivative', 'gain': 1}]},
     "'cross[1].kd' is missing"),
    ({'layers': [L1, L2], 'cross': [{'type': 'integral', 'gain': 1}]},
     "'cross[1].type' must be 'constant' or 'derivative'"),
    ({'layers': [L1], 'channels': {3: {}}}, "unknown parameter 'channels.3'"),
    ({'layers': [L1, L2, L1], 'cross': [{'type': 'derivative', 'gain': 1, 'kd': 1}] * 2},
     'algebraic loop'),
])
def test_layered_config_errors(params, message):
    with pytest.raises(PlantConfigError) as info:
        make_plant('layered', params)
    assert message in str(info.value) and '\n' not in str(info.value)


@pytest.mark.parametrize('system, params, inputs, message', [
    ('tracker', None, None, "unknown system 'tracker'"),
    ('tracking', {'kx': 1.0}, None, "unknown parameter 'kx'"),
    ('tracking', {'k': 'five'}, None, "parameter 'k' must be a number"),
    ('tracking', {'k': True}, None, "parameter 'k' must be a number"),
    ('corrector', {'mu2': float('nan')}, None, "parameter 'mu2' must be finite"),
    ('corrector', None, {'g1': 1.0}, "unknown input 'g1'"),
    ('tracking', None, {'g': {'type': 'sine', 'omega': -1}}, "signal 'g': 'omega'"),
])
def test_plant_config_errors(system, params, inputs, message):
    with pytest.raises(PlantConfigError) as info:
        make_plant(system, params, inputs)
    assert message in str(info.value)
    with pytest.raises(PlantConfigError):
        make_plant('tracking', max_step=0.0)


# ---------------------------------------------------------------------------------------------
# Sampling, stepping and noise.

def test_sample_times_are_exact_and_steps_equal_simulate():
    plant = make_plant('corrector')
    t, values = simulate(plant, 10.0, 30.0)
    assert t.size == 301 and values.shape == (301, 4)
    np.testing.assert_array_equal(t, np.arange(301) / 30.0)
    assert t[-1] == 10.0 and plant.t == 10.0
    # Stepping sample by sample with advance_to gives the same numbers as simulate.
    plant.reset()
    assert plant.t == 0.0
    np.testing.assert_array_equal(plant.sample(), values[0])
    for k in range(1, 151):
        plant.advance_to(k / 30.0)
        np.testing.assert_array_equal(plant.sample(), values[k])
    assert simulate(plant, 0.0, 10.0)[1].shape == (1, 4)
    with pytest.raises(ValueError):
        plant.advance(-0.1)


def test_advance_uses_equal_substeps_within_max_step():
    coarse = make_plant('tracking', max_step=0.05)
    fine = make_plant('tracking', max_step=1e-3)
    for plant in (coarse, fine):
        for _ in range(13):
            plant.advance(0.0731)      # not a multiple of max_step
    assert coarse.t == pytest.approx(13 * 0.0731)
    np.testing.assert_allclose(coarse.sample(), fine.sample(), atol=1e-6)


def test_noise_reproducible_and_sample_by_sample():
    plant = make_plant('tracking')
    _, clean = simulate(plant, 5.0, 20.0)
    _, a = simulate(plant, 5.0, 20.0, noise_std=0.1, seed=7)
    _, b = simulate(plant, 5.0, 20.0, noise_std=0.1, seed=7)
    _, c = simulate(plant, 5.0, 20.0, noise_std=0.1, seed=8)
    np.testing.assert_array_equal(a, b)
    assert np.all(a != clean) and np.any(a != c)
    assert np.std(a - clean) == pytest.approx(0.1, rel=0.1)
    noise = MeasurementNoise(0.1, seed=7)
    rows = np.array([noise.apply(row) for row in clean])
    np.testing.assert_array_equal(rows, a)
    np.testing.assert_array_equal(MeasurementNoise(0.0, 3).apply(clean), clean)
    with pytest.raises(ValueError):
        MeasurementNoise(-1.0)


def test_simulate_argument_errors():
    plant = make_plant('tracking')
    for duration, rate in ((-1.0, 10.0), (1.0, 0.0), (math.inf, 10.0), (1.0, math.nan)):
        with pytest.raises(ValueError):
            simulate(plant, duration, rate)
