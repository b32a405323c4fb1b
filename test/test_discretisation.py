# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The discrete identifier against a continuous-time reference (scipy, DOP853).

The reference integrates plant (31)-(34) and the continuous identification law of
model (36) -- filters (35), observer, gradient law with power-normalised gains -- as
one ODE with the exact input functions, written here independently of the package.
The package's identifier only sees the samples.  Their final estimates must agree
within 0.2 % at 100 Hz (a hold-and-Euler step is off by about 7 % there).
"""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.models import load_model

AX, BX, AY, BY, K = 1.2, 2.0, 5.95, 1.0, 5.0
MU, CHI_X, CHI_Y, GAMMA, TAU_P = 1.5, 1.5, 2.0, 1.0, 20.0
WARMUP = TAU_P
DURATION = 150.0


def g(t):
    return np.sin(0.2 * t) + np.sin(0.9 * t) + np.sin(5.0 * t)


def g1(t):
    return np.sin(7.0 * t) + np.sin(7.7 * t)


def plant_and_filters(t, s):
    """
    Plant (31)-(34) with q = y' + b_y k (g1 - y1) (s[:6]) and the filters (35) (s[6:9]).

    Returns (derivatives of s[:9], phi of (36.1)-(36.2), x, y).
    """
    x, x1, y, q, y1, q1 = s[:6]
    py, pth, pw = s[6:9]            # filt(y), filt(x - g1 + y1), filt0(g1 - y1)
    w1, w = g1(t) - y1, g(t) - y
    yd, y1d = q - BY * K * w1, q1 + BY * K * w
    plant = [-AX * x + BX * w, -AX * x1 + BX * w1, yd, -AY * yd + BY * (x - w1),
             y1d, -AY * y1d + BY * (x1 + w)]
    phi = np.array([x, w, y, py, pth, w1 - MU * pw])
    filt = [-MU * py + y, -MU * pth + (x - w1), -MU * pw + w1]
    return plant + filt, phi, x, y


def plant_and_law(t, s, normalised=False):
    """Plant, filters and model (36) with its law (normalised: normalized-gradient)."""
    head, phi, x, y = plant_and_filters(t, s)
    xh, yh = s[9:11]
    th = s[11:17]
    ps = s[17:23]
    pw_w = s[23]
    ex, ey = xh - x, yh - y
    obs = [-CHI_X * ex + th[0] * phi[0] + th[1] * phi[1],
           -CHI_Y * ey + th[2:6] @ phi[2:6]]
    chi = np.array([CHI_X] * 2 + [CHI_Y] * 4)
    err = np.array([ex] * 2 + [ey] * 4)
    p = ps / pw_w if pw_w > 0 else np.zeros(6)
    d = np.maximum(p, 0.1 * phi ** 2)
    gain = np.divide(GAMMA * chi, d, out=np.zeros(6), where=d > 1e-300)
    if normalised:
        gain /= (1.0 + np.sum(np.divide(phi ** 2, d, out=np.zeros(6), where=d > 1e-300))) / 7.0
    dth = -gain * err * phi if t >= WARMUP else np.zeros(6)
    dps = -ps / TAU_P + phi ** 2
    dw = -pw_w / TAU_P + 1.0
    return np.concatenate([head, obs, dth, dps, [dw]])


def solve(rhs, n_states):
    rate = 1000.0
    t = np.arange(int(DURATION * rate) + 1) / rate
    # zhat(0) = z(0) = 0; filt0 starts at (g1(0) - y1(0)) / mu = 0.
    sol = solve_ivp(rhs, (0.0, DURATION), np.zeros(n_states), t_eval=t, method='DOP853',
                    rtol=1e-10, atol=1e-12)
    assert sol.success
    return t, sol.y


@pytest.fixture(scope='module')
def reference():
    return solve(plant_and_law, 24)


def samples(reference, rate):
    t, y = reference
    stride = int(round(1000.0 / rate))
    ts = t[::stride]
    cols = {'g': g(ts), 'g1': g1(ts), 'x': y[0, ::stride], 'x1': y[1, ::stride],
            'y': y[2, ::stride], 'y1': y[4, ::stride]}
    return ts, cols


def identify(ts, cols, law='gradient', record=False, **options):
    model = load_model('tracking', {'constants': {'mu1': MU},
                                    'law': {'type': 'gradient', 'gamma': GAMMA,
                                            'gain_scaling': 'power', 'power_window': TAU_P}})
    assert [e.chi for e in model.equations] == [CHI_X, CHI_Y]
    ident = Identifier(model, dict(type=law, **options))
    hist = ident.run(ts, np.column_stack([cols[s] for s in ident.signal_names]), record=record)
    return hist.theta if record else ident.estimates


@pytest.mark.parametrize('rate', [100.0, 1000.0])
def test_discrete_law_matches_continuous_reference(reference, rate):
    ts, cols = samples(reference, rate)
    theta_ref = reference[1][11:17, -1]
    theta = identify(ts, cols)
    rel = np.abs(theta - theta_ref) / np.abs(theta_ref)
    assert rel.max() < 2e-3, rel
    if rate == 1000.0:
        assert rel.max() < 2e-4, rel


def test_hold_and_euler_is_biased(reference):
    """The trap the notes warn about: the same law stepped by holding samples is biased."""
    ts, cols = samples(reference, 100.0)
    theta_ref = reference[1][11:17, -1]
    h = 0.01
    th = np.zeros(6)
    py = pth = pw = 0.0
    xh, yh = cols['x'][0], cols['y'][0]
    ps = np.zeros(6)
    w = 0.0
    chi = np.array([CHI_X] * 2 + [CHI_Y] * 4)
    for k in range(ts.shape[0] - 1):
        x, y, gg, gg1, y1 = (cols[n][k] for n in ('x', 'y', 'g', 'g1', 'y1'))
        w1 = gg1 - y1
        phi = np.array([x, gg - y, y, py, pth, w1 - MU * pw])
        ex, ey = xh - x, yh - y
        err = np.array([ex] * 2 + [ey] * 4)
        d = np.maximum(ps / w if w > 0 else 0.0, 0.1 * phi ** 2)
        gain = np.divide(GAMMA * chi, d, out=np.zeros(6), where=d > 1e-300)
        xh += h * (-CHI_X * ex + th[:2] @ phi[:2])
        yh += h * (-CHI_Y * ey + th[2:] @ phi[2:])
        if k * h >= WARMUP:
            th = th - h * gain * err * phi
        ps += h * (-ps / TAU_P + phi ** 2)
        w += h * (-w / TAU_P + 1.0)
        py += h * (-MU * py + y)
        pth += h * (-MU * pth + x - w1)
        pw += h * (-MU * pw + w1)
    rel = np.abs(th - theta_ref) / np.abs(theta_ref)
    assert rel.max() > 2e-2, rel
