# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Theorems 4 and 5 (conditions (24), (27) and their comparison systems), and Theorems 1-3.

For an equation o with generalised input P (its regressor), observer gain chi and gain
matrix Gamma, the paper bounds V_e = 0.5 e^2 and V_Delta = 0.5 dA^T Gamma^-1 dA by the
comparison system S' = A_S S + B_S,

    A_S = [[-chi/2, 2 theta_P / chi], [4 upsilon, -upsilon eta / 2]],  B_S = [alpha_f/chi, 0],

with S(t) = e^{A_S (t - t0)} S(t0) + int e^{A_S (t - tau)} B_S dtau, if chi^2 eta > 8 theta_P
(Theorem 4, layer 1, eta = pi_P lambda_min(Gamma)^2) or chi^2 eta > 32 theta_P (Theorem 5,
layer k >= 2, eta = pi_P lambda_min(Gamma)).  The quantities, as computed here:

* lambda_min(Gamma): the smallest gain of the equation's parameters.  With
  ``gain_scaling: power`` the law's gain is Gamma_i = gamma_i chi_i / P_i (P_i the running
  power of phi_i^2); it is taken constant at its value for the mean power over the span.
* theta_P: the largest ||P P^T|| = ||P||^2 over the span (pointwise, as ||P P^T|| <= theta_P).
* pi_P: the smallest eigenvalue of the window Gram matrices (1/T) int P P^T over the span
  (the EC lower bound of P, :mod:`.excitation`).
* upsilon (condition 4: e dA^T P = upsilon (e^2 + (dA^T P)^2)): the ratio of integrals
  int e w / int (e^2 + w^2) over the span, with w = dA^T P from the truth when it is known,
  else w = e' + chi e (the right-hand side of (16), (23): dA^T P + f).
* alpha_f (condition 3: |f|^2 <= alpha_f): with the truth, the largest (e' + chi e - dA^T P)^2
  (what the error equation does not explain: discretisation, noise); without it, the largest
  (e' + chi e)^2 (all of it counted as f: an upper bound).
* (24) prints pi_P in A_S where (27) prints theta_P; theta_P is used in both (a bound of
  the cross term needs the upper bound of P P^T).  The printed conditions (8 and 32) are
  reported as printed; whether A_S is Hurwitz (chi^2 eta > 32 theta_P for this A_S) is
  reported too, since only then does the bound stay finite.

Theorems 1-3 need the state vectors X_{i,k} and the matrices of the state-space model (5);
condition (9) is evaluated for a layer-1 equation whose output is a measured signal and
whose regressors are filter-free (a state model like (36.1): A the coefficient of the
output, B the others, lambda read as chi, R_1 = 1, channel 1 only); otherwise what is
missing is said.
"""

from typing import Dict, Optional, Sequence

import numpy as np

from .windows import cumulative

IMPLEMENTS_45 = ('Theorems 4 (layer 1, (24), chi^2 eta > 8 theta_P, eta = pi_P '
                 'lambda_min(Gamma)^2) and 5 (layer k >= 2, (27), chi^2 eta > 32 theta_P, '
                 "eta = pi_P lambda_min(Gamma)); comparison system S' = A_S S + B_S")
SERIES_POINTS = 400
CROSS_MISSING = ', and the cross-connection operator d_{k-1} with its bound omega'


def _num(x) -> Optional[float]:
    if x is None:
        return None
    x = float(x)
    return x if np.isfinite(x) else None


def expm2(a: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """e^{A tau} for a real 2x2 A at each tau (closed form, Cayley-Hamilton)."""
    s = 0.5 * np.trace(a)
    q2 = s * s - np.linalg.det(a)
    q = np.sqrt(complex(q2))
    tau = np.asarray(tau, dtype=float)
    m = a - s * np.eye(2)
    if abs(q) < 1e-12:
        c, f = np.ones_like(tau), tau
    else:
        c, f = np.cosh(q * tau), np.sinh(q * tau) / q
    out = np.exp(s * tau)[:, None, None] * (np.real(c)[:, None, None] * np.eye(2)
                                            + np.real(f)[:, None, None] * m)
    return out


def comparison_solution(a: np.ndarray, b: np.ndarray, s0: np.ndarray,
                        tau: np.ndarray) -> np.ndarray:
    """S(t0 + tau) = e^{A tau} S0 + int_0^tau e^{A r} B dr, shape (len(tau), 2)."""
    e = expm2(a, tau)
    hom = e @ s0
    if abs(np.linalg.det(a)) > 1e-300:
        forced = np.linalg.solve(a, (e @ b - b).T).T     # A^-1 (e^{A tau} - I) B
    else:   # singular: integrate the forced part numerically
        forced = np.zeros_like(hom)
        for k in range(1, tau.shape[0]):
            r = np.linspace(0, tau[k], 200)
            forced[k] = cumulative(r, expm2(a, r) @ b)[-1]
    return hom + forced


def effective_gains(law, gamma: np.ndarray, power: np.ndarray) -> np.ndarray:
    """
    Return Gamma_i of ``law`` (an identifier's) at regressor power ``power`` (mean phi_i^2).

    gamma_i with constant gains, gamma_i chi_i / power_i with ``gain_scaling: power``.
    """
    if law.opts.get('gain_scaling') != 'power':
        return np.array(gamma, dtype=float)
    with np.errstate(divide='ignore', invalid='ignore'):
        return np.where(power > 1e-300, gamma * law.chi_p / power, 0.0)


#: The readings of Theorem 4's eta: as the derivation of dV_Delta/dt gives it (linear in
#: lambda_min(Gamma), as Theorem 5 prints it) and as (24) prints it (squared).  The first
#: is the verdict (docs/analysis.md, "Theorem 4's eta").
READINGS = {'linear': 'eta = pi_P lambda_min(Gamma) (the derivation; as Theorem 5 prints)',
            'printed': 'eta = pi_P lambda_min(Gamma)^2 (as (24) prints it)'}
VERDICTS = {'held': 'the condition holds, A_S is Hurwitz and V_e, V_Delta stay below the bound',
            'violated': 'the condition holds and A_S is Hurwitz, but V_e or V_Delta exceed '
                        'the bound: the data contradict this reading',
            'vacuous': 'the condition fails or A_S is not Hurwitz: the bound is not '
                       'guaranteed (the theorem promises nothing; the data can neither '
                       'confirm nor contradict it)'}


def theorem45(name: str, layer: int, t: np.ndarray, p: np.ndarray, e: np.ndarray,
              theta: np.ndarray, chi: float, gains: np.ndarray, pi_p: float,
              truth: Optional[np.ndarray], window: float) -> dict:
    """
    Theorem 4 or 5 for one equation over the span's samples (see module docstring).

    The top-level figures are those of the consistent reading (eta linear in
    lambda_min(Gamma)); ``readings`` holds each reading (Theorem 4: ``linear`` and
    ``printed``; Theorem 5 prints the linear form) with its condition, A_S, bound check
    and ``verdict`` (:data:`VERDICTS`).
    """
    which = 4 if layer == 1 else 5
    lmin = float(np.min(gains)) if gains.size else 0.0
    lmax = float(np.max(gains)) if gains.size else 0.0
    theta_p = float(np.max(np.sum(p ** 2, axis=1)))
    pi_p = max(float(pi_p), 0.0)
    factor = 8.0 if which == 4 else 32.0
    de = np.gradient(e, t)
    rhs16 = de + chi * e
    known = truth is not None and np.all(np.isfinite(truth))
    w = np.sum((theta - truth) * p, axis=1) if known else rhs16
    den = float(cumulative(t, e ** 2 + w ** 2)[-1])
    upsilon = float(cumulative(t, e * w)[-1]) / den if den > 0 else 0.0
    f = rhs16 - w if known else rhs16
    alpha_f = float(np.max(f ** 2))
    names = ('linear', 'printed') if which == 4 else ('linear',)
    readings = {}
    for r in names:
        eta = pi_p * lmin ** 2 if r == 'printed' else pi_p * lmin
        readings[r] = _reading(r, which, eta, chi, theta_p, upsilon, alpha_f, factor, pi_p,
                               lmin, t, e, theta, truth, gains, lmax, window, known)
    if which == 5:
        readings['linear']['reading'] += '; Theorem 5 prints this form'
    main = readings['linear']
    out = {'implements': 'Theorem %d, (%s)' % (which, '24' if which == 4 else '27'),
           'theorem': which, 'layer': layer, 'chi': chi, 'reading': 'linear',
           'lambda_min_gamma': _num(lmin), 'lambda_max_gamma': _num(lmax),
           'theta_P': _num(theta_p), 'pi_P': _num(pi_p),
           'upsilon': _num(upsilon), 'alpha_f': _num(alpha_f),
           'upsilon_from': 'truth' if known else 'prediction error (16)',
           'condition': 'chi^2 eta > %g theta_P' % factor}
    out.update({k: v for k, v in main.items() if k != 'reading'})
    main.pop('series', None)        # the top level's (one copy in the JSON)
    out['readings'] = readings
    if known:
        out['V_Delta_decay_rate'] = main.get('V_Delta_decay_rate')
    else:
        out['bound_reason'] = ('the truth is unknown (give --truth or data with recorded '
                               'parameters): V_Delta(t0), hence the bound, cannot be started')
    return out


def _reading(r, which, eta, chi, theta_p, upsilon, alpha_f, factor, pi_p, lmin, t, e, theta,
             truth, gains, lmax, window, known) -> dict:
    """One reading of eta: its condition, A_S, bound check and verdict."""
    lhs, rhs = chi ** 2 * eta, factor * theta_p
    holds = bool(lhs > rhs)
    a_s = np.array([[-chi / 2, 2 * theta_p / chi], [4 * upsilon, -upsilon * eta / 2]])
    b_s = np.array([alpha_f / chi, 0.0])
    ev = np.linalg.eigvals(a_s)
    hurwitz = bool(np.all(np.real(ev) < 0))
    guaranteed = holds and hurwitz
    out = {'reading': READINGS[r], 'eta': _num(eta), 'lhs': _num(lhs), 'rhs': _num(rhs),
           'holds': holds, 'A_S': a_s.tolist(), 'B_S': b_s.tolist(),
           'A_S_eigenvalues': [[_num(z.real), _num(z.imag)] for z in ev],
           'comparison_hurwitz': hurwitz, 'guaranteed': guaranteed,
           'V_Delta_rate_claimed': _num(upsilon * eta / 2),
           'bound': None, 'bound_held': None,
           'verdict': None if guaranteed and not known else (
               'vacuous' if not guaranteed else None),
           'meaning': _meaning(which, 2 if r == 'printed' else 1, holds, hurwitz, pi_p, chi,
                               lmin, theta_p, factor)}
    if hurwitz and abs(np.linalg.det(a_s)) > 0:
        out['asymptotic_bound'] = [_num(x) for x in -np.linalg.solve(a_s, b_s)]
    if known:
        out.update(_bound_check(t, e, theta - truth, gains, a_s, b_s, hurwitz, lmax, window))
        if guaranteed:
            ok = out['bound_held'] or out['bound_held_from_window_max']
            out['verdict'] = 'held' if ok else 'violated'
    out['verdict_text'] = VERDICTS.get(out['verdict'], 'the truth is unknown: the bound '
                                       'cannot be checked against V_e, V_Delta')
    return out


def _decay_rate(t: np.ndarray, v: np.ndarray) -> Optional[float]:
    """Mean exponential decay rate of V over the span: slope of -log V (least squares)."""
    ok = np.isfinite(v) & (v > 0)
    if ok.sum() < 3:
        return None
    return _num(-np.polyfit(t[ok] - t[ok][0], np.log(v[ok]), 1)[0])


def _below(v_e, v_d, s) -> np.ndarray:
    tol = 1e-9 * np.maximum(1.0, np.abs(np.where(np.isfinite(s), s, 0.0)))
    return (v_e <= s[:, 0] + tol[:, 0]) & (v_d <= s[:, 1] + tol[:, 1])


def _bound_check(t, e, dtheta, gains, a_s, b_s, hurwitz, lmax, window) -> dict:
    """Actual V_e(t), V_Delta(t) against the comparison system's solution from t0."""
    with np.errstate(divide='ignore', invalid='ignore'):
        inv = np.where(gains > 0, 1.0 / gains, np.inf)
    v_e = 0.5 * e ** 2
    v_d = 0.5 * np.sum(dtheta ** 2 * inv, axis=1)
    s0 = np.array([v_e[0], v_d[0]])
    tau = t - t[0]
    with np.errstate(over='ignore', invalid='ignore'):
        s = comparison_solution(a_s, b_s, s0, tau)
    s = np.where(np.isfinite(s), s, np.inf)     # an overflowing (growing) bound is no bound
    ok = _below(v_e, v_d, s)
    held = bool(np.all(ok))
    # The theorem allows any majorant start s(t0) >= V(t0): also from the largest V over
    # the first window, which spares the bound the start's phase of the oscillating error.
    first_window = max(1, int(np.searchsorted(t, t[0] + window)))
    s0w = np.array([v_e[:first_window].max(), v_d[:first_window].max()])
    with np.errstate(over='ignore', invalid='ignore'):
        sw = comparison_solution(a_s, b_s, s0w, tau)
    sw = np.where(np.isfinite(sw), sw, np.inf)
    okw = _below(v_e, v_d, sw)
    step = max(1, t.shape[0] // SERIES_POINTS)
    sel = slice(None, None, step)
    first = last = None
    if not held:
        bad = np.nonzero(~ok)[0]
        first, last = float(t[bad[0]]), float(t[bad[-1]])
    final = float(np.sqrt(2 * lmax * max(s[-1, 1], 0.0))) if np.isfinite(s[-1, 1]) else None
    return {'bound_held': held, 'bound_first_violation_t': first,
            'V_Delta_decay_rate': _decay_rate(t, v_d),
            'bound_last_violation_t': last,
            'bound_violated_fraction': float(np.mean(~ok)),
            'bound_held_from_window_max': bool(np.all(okw)),
            'bound_vacuous': not hurwitz,
            'V_e_final': _num(v_e[-1]), 'V_Delta_final': _num(v_d[-1]),
            'bound_final': [_num(s[-1, 0]), _num(s[-1, 1])],
            'parameter_error_bound_final': _num(final),
            'series': {'t': t[sel].tolist(), 'V_e': v_e[sel].tolist(),
                       'V_Delta': v_d[sel].tolist(),
                       'bound_V_e': [_num(x) for x in s[sel, 0]],
                       'bound_V_Delta': [_num(x) for x in s[sel, 1]]}}


def _meaning(which, power, holds, hurwitz, pi_p, chi, lmin, theta_p, factor) -> str:
    if pi_p <= 0 or not np.isfinite(pi_p):
        return ('P is not exciting in every direction (pi_P = 0): no gain satisfies the '
                "condition; this is Theorem %d's case of biased estimates: the estimates "
                'converge only in the excited directions, the others stay where they '
                'started. Change the input (see the advice).' % which)
    if holds and not hurwitz:
        return ('the condition holds, but its comparison matrix A_S is not Hurwitz '
                '(that needs chi^2 eta > 32 theta_P): the bound grows, so the theorem '
                'guarantees no decay; expect the estimates to converge only as fast as the '
                'excitation allows')
    if holds:
        return ('the condition holds: the identification error system is exponentially '
                'dissipative and V_e, V_Delta stay below the comparison bound')
    need = (factor * theta_p / (chi ** 2 * pi_p)) ** (1.0 / power)
    chi_need = np.sqrt(factor * theta_p / max(pi_p * lmin ** power, 1e-300))
    text = ('the condition fails: the bound is not guaranteed (the theorem promises '
            'nothing; the estimates may still converge, see the tables). It would hold '
            'with lambda_min(Gamma) > %.3g (now %.3g: gains x %.3g) '
            'or chi > %.3g (now %.3g)' % (need, lmin, need / lmin if lmin > 0 else np.inf,
                                          chi_need, chi))
    if hurwitz:
        text += '; the comparison matrix A_S is Hurwitz all the same, so its bound applies'
    return text + '.'


def theorems13(model, signals: Sequence[str], layer_of: Dict[str, int],
               ec: Dict[str, dict], t: np.ndarray, e: np.ndarray, theta: np.ndarray,
               truth: Optional[Dict[str, float]], index: Dict[str, int]) -> dict:
    """Theorems 1-3: (9) where an equation is a measured state model, else what is missing."""
    from .. import expressions as ex
    out = {}
    for o, eq in enumerate(model.equations):
        layer = layer_of.get(eq.name, 1)
        state = isinstance(eq.output, ex.Var) and eq.output.name in signals
        plain = not any(r.uses_filters() for r in eq.regressors)
        if layer != 1 or not state or not plain:
            out[eq.name] = {
                'implements': 'Theorem %s, (%s)' % (('1', '9') if layer == 1 else
                                                    ('2/3', '11)/(12')),
                'evaluated': False,
                'missing': ('the state vector X_{i,%d} of this layer and the matrices of its '
                            'state-space model (5): the data hold only outputs (information '
                            'structure (3)), the model is an input-output representation '
                            '(13)-(17)%s' % (layer, '' if layer == 1 else CROSS_MISSING))}
            continue
        out[eq.name] = _condition9(eq, ec, t, e[:, o], theta, truth, index)
    return out


def _condition9(eq, ec, t, e, theta, truth, index) -> dict:
    from .. import expressions as ex
    a_params = [p for p, r in zip(eq.params, eq.regressors)
                if isinstance(r, ex.Var) and r.name == eq.output.name]
    b_params = [p for p in eq.params if p not in a_params]
    res = {'implements': 'Theorem 1, (9): pi12 ||dA||^2 + 0.5 upsilon12 ||dB||^2 <= '
                         '(lambda - 0.5) V_1, channel 1, R_1 = 1, lambda = chi',
           'evaluated': False, 'state': eq.output.name, 'A': a_params, 'B': b_params}
    x_ec = ec.get(eq.output.name)
    if x_ec is None or truth is None:
        res['missing'] = 'the true parameters (give --truth or data with recorded parameters)'
        return res
    pi12 = 2 * (x_ec['alpha_max'] or 0.0)
    b_max = [ec['%s:%s' % (eq.name, p)]['alpha_max'] for p in b_params
             if '%s:%s' % (eq.name, p) in ec]
    ups12 = float(sum(x or 0.0 for x in b_max))
    da = sum((theta[:, index[p]] - truth[p]) ** 2 for p in a_params)
    db = sum((theta[:, index[p]] - truth[p]) ** 2 for p in b_params)
    lhs = pi12 * da + 0.5 * ups12 * db
    rhs = (eq.chi - 0.5) * 0.5 * e ** 2
    ok = lhs <= rhs
    res.update({'evaluated': True, 'pi12': _num(pi12), 'upsilon12': _num(ups12),
                'fraction_of_span_held': _num(np.mean(ok)), 'lhs_final': _num(lhs[-1]),
                'rhs_final': _num(rhs[-1]),
                'note': '(9) compares parameter mismatch with the observer error; as both '
                        'vanish together in a converging run, it holds only where the '
                        'error is large against the mismatch (docs/analysis.md)'})
    return res
