# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The laws normalized-gradient and rls against continuous-time references (scipy, DOP853).

Like test_discretisation.py (whose plant, filters and inputs these references reuse):
the identifier sees only samples, the reference integrates plant and law as one ODE with
the exact input functions.  For rls the reference is the exact continuous-time
least-squares solution in information form, R' = -lambda (R - R0) + sum psi psi^T,
r' = -lambda (r - R0 theta) + sum psi y, theta = R^-1 r, with y = z - chi p_z and psi the
regressors filtered at chi (docs/laws.md).  The estimates are compared during
convergence and at the end.
"""

import numpy as np
import pytest
from test_discretisation import CHI_X, CHI_Y, DURATION, identify, plant_and_filters, \
    plant_and_law, samples, solve, WARMUP

P0 = 1.0
RLS_TIMES = (2.0, 5.0, 20.0, DURATION)
GRADIENT_TIMES = (WARMUP + 5.0, WARMUP + 20.0, 80.0, DURATION)   # held before WARMUP


def rls_reference(lam):
    """Return the rhs of plant, filters and the continuous RLS law (forgetting ``lam``)."""
    chi = np.array([CHI_X] * 2 + [CHI_Y] * 4)
    r0 = np.eye(6) / P0

    def rhs(t, s):
        head, phi, x, y = plant_and_filters(t, s)
        pzx, pzy = s[9:11]
        psi = s[11:17]
        big_r = s[17:53].reshape(6, 6)
        small_r = s[53:59]
        theta = np.linalg.solve(big_r, small_r)
        yx, yy = x - CHI_X * pzx, y - CHI_Y * pzy
        yv = np.array([yx] * 2 + [yy] * 4)
        dpsi = -chi * psi + phi
        outer = np.zeros((6, 6))
        outer[:2, :2] = np.outer(psi[:2], psi[:2])
        outer[2:, 2:] = np.outer(psi[2:], psi[2:])
        dr = -lam * (big_r - r0) + outer
        dsr = -lam * (small_r - r0 @ theta) + psi * yv
        return np.concatenate([head, [-CHI_X * pzx + x, -CHI_Y * pzy + y], dpsi,
                               dr.reshape(-1), dsr])
    return rhs


def initial_rls():
    s = np.zeros(59)
    s[17:53] = (np.eye(6) / P0).reshape(-1)
    return s


@pytest.fixture(scope='module', params=[0.0, 0.05], ids=['no-forgetting', 'forgetting'])
def rls_ref(request):
    lam = request.param
    rate = 1000.0
    from scipy.integrate import solve_ivp
    t = np.arange(int(DURATION * rate) + 1) / rate
    sol = solve_ivp(rls_reference(lam), (0.0, DURATION), initial_rls(), t_eval=t,
                    method='DOP853', rtol=1e-10, atol=1e-12)
    assert sol.success
    theta = np.array([np.linalg.solve(sol.y[17:53, k].reshape(6, 6), sol.y[53:59, k])
                      for k in range(t.shape[0])])
    return lam, (t, sol.y), theta


@pytest.fixture(scope='module')
def ng_ref():
    return solve(lambda t, s: plant_and_law(t, s, normalised=True), 24)


def compare(ts, theta, t_ref, theta_ref, tol, times):
    for tc in times:
        k = int(np.argmin(np.abs(ts - tc)))
        kr = int(np.argmin(np.abs(t_ref - tc)))
        rel = np.abs(theta[k] - theta_ref[kr]) / np.max(np.abs(theta_ref[kr]))
        assert rel.max() < tol, (tc, rel)


@pytest.mark.parametrize('rate', [100.0, 1000.0])
def test_rls_matches_continuous_least_squares(rls_ref, rate):
    lam, ref, theta_ref = rls_ref
    ts, cols = samples(ref, rate)
    # The reference integrates rls from t = 0: no start-up hold (transient_skip 0).
    theta = identify(ts, cols, 'rls', record=True, forgetting=lam, initial_covariance=P0,
                     sigma_mode='off', transient_skip=0.0)
    compare(ts, theta, ref[0], theta_ref, 2e-3 if rate == 100.0 else 2e-4, RLS_TIMES)


@pytest.mark.parametrize('rate', [100.0, 1000.0])
def test_normalized_gradient_matches_continuous_reference(ng_ref, rate):
    ts, cols = samples(ng_ref, rate)
    theta_ref = ng_ref[1][11:17].T
    theta = identify(ts, cols, 'normalized-gradient', record=True, sigma_mode='off')
    compare(ts, theta, ng_ref[0], theta_ref, 2e-3 if rate == 100.0 else 2e-4,
            GRADIENT_TIMES)
