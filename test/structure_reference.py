# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Continuous-time reference for generated models: plant, filters (35) and z' - theta^T phi.

Integrates a plant right-hand side together with every filter of a model with scipy's
DOP853 at tight tolerances and evaluates, at the sample times, the residual
z' - theta^T phi of each equation with the true model parameters -- the check the method
notes made for (36.2).  Used by test/test_structure.py.
"""

import numpy as np
from scipy.integrate import solve_ivp

from tcs_identifier.core import expressions as ex


def _value(node, sig, p):
    if isinstance(node, ex.Const):
        return node.value
    if isinstance(node, ex.Var):
        return sig[node.name]
    if isinstance(node, ex.Filter):
        return p[node.index]
    if isinstance(node, ex.Unary):
        a = _value(node.arg, sig, p)
        if node.op == 'neg':
            return -a
        return {'abs': np.abs, 'sign': np.sign}.get(node.op, getattr(np, node.op, None))(a)
    a = _value(node.left, sig, p)
    b = _value(node.right, sig, p)
    return {'+': a + b, '-': a - b, '*': a * b}.get(node.op, a / b if node.op == '/' else None)


def residuals(model, truth, rhs, signals, n_state, t_eval):
    """
    Max |z' - theta^T phi| per equation over t_eval (plant at rest at t = 0).

    ``rhs(t, x)`` is the plant's state derivative, ``signals(t, x, dx)`` returns the
    measured signals and their exact derivatives as two dicts.  ``truth`` maps the model
    parameters to values; a list of such maps gives a list of results from one integration.
    """
    nf = len(model.filters)

    def full(t, w):
        x, p = w[:n_state], w[n_state:]
        dx = rhs(t, x)
        sig, _ = signals(t, x, dx)
        dp = np.array([-f.mu * p[f.index] + _value(f.arg, sig, p) for f in model.filters])
        return np.concatenate([dx, dp])

    w0 = np.zeros(n_state + nf)
    sig0, _ = signals(0.0, w0[:n_state], rhs(0.0, w0[:n_state]))
    for f in model.filters:
        if f.init_input:
            w0[n_state + f.index] = _value(f.arg, sig0, w0[n_state:]) / f.mu
    sol = solve_ivp(full, (0.0, t_eval[-1]), w0, method='DOP853', rtol=1e-12, atol=1e-13,
                    t_eval=t_eval)
    truths = truth if isinstance(truth, list) else [truth]
    outs = [dict.fromkeys((eq.name for eq in model.equations), 0.0) for _ in truths]
    for k, t in enumerate(sol.t):
        w = sol.y[:, k]
        x, p = w[:n_state], w[n_state:]
        dx = rhs(t, x)
        sig, dsig = signals(t, x, dx)
        dp = full(t, w)[n_state:]
        for eq in model.equations:
            z = eq.output
            dz = dsig[z.name] if isinstance(z, ex.Var) else dp[z.index]
            phi = [_value(r, sig, p) for r in eq.regressors]
            for values, out in zip(truths, outs):
                pred = sum(values[name] * r for name, r in zip(eq.params, phi))
                out[eq.name] = max(out[eq.name], abs(dz - pred))
    return outs if isinstance(truth, list) else outs[0]
