# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Independent check (not a test) of issue 10's targets for ``tcs-identify --law rls``.

Run from the repository after ``. scripts/env.sh``::

    python bench/verify_laws.py                      # 72 runs (about 10 minutes per system)
    python bench/verify_laws.py --quick              # a few runs, to see that it works
    python bench/verify_laws.py --keep DIR           # keep the CSVs in DIR
    python bench/verify_laws.py --only tracking      # one system (the same draws)
    python bench/verify_laws.py --inputs prbs-grid --noise 0,0.05    # other inputs / noise
    python bench/verify_laws.py --sets               # print the drawn parameter sets

The data are generated here, independently of the package: nothing of ``tcs_identifier``
is imported (no plant, no signal generator, no CSV writer). The two systems of the paper
are integrated from its equations with ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-10,
atol 1e-12):

- tracking, eqs (31)-(34), states x, y, y', x1, y1, y1' (the derivative terms
  (g1 - y1)' = g1' - y1' and (g - y)' = g' - y' make the state form explicit);
- corrector, eq (38), states x1, x2, x6, x7, with u = |x1| sign(x2). sign(x2) is a
  terminal event: the right-hand side is integrated with the sign held fixed and
  restarted at every zero crossing of x2, so the relay is exact. Where the relay slides
  (a second-order sliding mode, Zeno switching) a 20 ms stretch is taken by RK4 at 1e-5 s
  with the sign from each step's start, then the event integration resumes.

Inputs are known functions with analytic derivatives: multisines with random frequencies,
amplitudes and phases, sums of two sines, and a PRBS-like input (random levels switched
every bit period), either with smooth (quintic, 0.2 s) transitions or with true steps
(``prbs-step``: at bit times between samples; ``prbs-grid``: at sample instants).
A step in g or g1 enters (g - y)' as an impulse, i.e. a jump of y' (tracking: y1' jumps by
b_y k dg, y' by -b_y k dg1) or of x2 (corrector: mu2 dg); these jumps are applied exactly.
The plant starts at rest at t = 0 with the input already at g(0).

The samples (100 Hz; some runs at 50 and 200 Hz) get Gaussian noise on every column at a
fraction of that column's RMS, and are written as a CSV in the layout of docs/data_formats.md
(``# system:``, ``# parameters:`` metadata, header ``t`` then the signals). Each CSV is
identified by ``tcs-identify CSV --model M --law rls --json`` (a separate process), and its
``parameters`` are compared with the true ones.

Printed: one line per run (system, set, input, rate, duration, noise, seed), the worst
|relative error| [%] over the physical parameters and which one, whether the issue-10 target
of that case holds (tracking 5 %: 1.5 %; corrector 1 %: 2 %; corrector noise-free: 1 %;
other cases '-'), and every parameter more than 1 % off with its ``trusted`` / ``settled``
flags (T / F). ``BAD`` marks a parameter more than 5 % off that is reported trusted
(issue 9's rule), ``miss`` a target not met. The summary counts both.
"""

import argparse
import bisect
import json
import math
import os
import subprocess
import sys
import tempfile
from typing import Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
from scipy.integrate import solve_ivp

RTOL, ATOL = 1e-10, 1e-12
MU1, MU6 = 1.5, 3.0            # filter poles of the shipped models (36.2), (41)
CHATTER = 0.02                 # length of a fixed-step episode at a sliding relay [s]

# Parameter sets used by the project's tests and benches: the draws must differ from them.
KNOWN = {
    'tracking': [{'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0},
                 {'a_x': 0.8, 'b_x': 1.5, 'a_y': 4.0, 'b_y': 2.0, 'k': 2.0},
                 {'a_x': 2.5, 'b_x': 0.7, 'a_y': 8.0, 'b_y': 0.5, 'k': 8.0}],
    'corrector': [{'alpha1': 1.05, 'beta1': 3.5, 'alpha2': 2.2, 'mu2': 2.7, 'beta2': 2.2,
                   'alpha01': 3.0, 'alpha02': 5.03, 'beta0': 5.2},
                  {'alpha1': 2.0, 'beta1': 1.5, 'alpha2': 1.5, 'mu2': 4.0, 'beta2': 3.0,
                   'alpha01': 2.0, 'alpha02': 3.0, 'beta0': 2.0},
                  {'alpha1': 0.7, 'beta1': 2.5, 'alpha2': 3.0, 'mu2': 2.0, 'beta2': 1.2,
                   'alpha01': 4.0, 'alpha02': 6.0, 'beta0': 3.0}],
}


class Input:
    """A known input: value and derivative functions plus exact steps (times, jumps)."""

    def __init__(self, label: str, value: Callable[[float], float],
                 deriv: Callable[[float], float], deriv2: Callable[[float], float],
                 steps: Sequence[Tuple[float, float]] = ()) -> None:
        """Keep the functions g, g', g'' and the steps [(time, jump), ...]."""
        self.label, self.value, self.deriv, self.deriv2 = label, value, deriv, deriv2
        self.steps = list(steps)

    def values(self, t: np.ndarray) -> np.ndarray:
        """Sample the input at the times t (right-continuous at steps)."""
        return np.array([self.value(float(s)) for s in t])


def sines(label: str, comps: Sequence[Tuple[float, float, float]]) -> Input:
    """Sum of A sin(w t + p) over comps = [(A, w, p), ...]."""
    def value(t: float) -> float:
        return sum(a * math.sin(w * t + p) for a, w, p in comps)

    def deriv(t: float) -> float:
        return sum(a * w * math.cos(w * t + p) for a, w, p in comps)

    def deriv2(t: float) -> float:
        return -sum(a * w * w * math.sin(w * t + p) for a, w, p in comps)
    return Input(label, value, deriv, deriv2)


def prbs(label: str, rng: np.random.Generator, duration: float, amp: float, bit: float,
         ramp: float) -> Input:
    """Random levels +-amp, each bit keeps or flips with p 0.5; ramp 0: true steps."""
    times, levels = [0.0], [amp if rng.random() < 0.5 else -amp]
    n = 1
    while n * bit < duration + 1.0:
        if rng.random() < 0.5:
            times.append(round(n * bit, 9))
            levels.append(-levels[-1])
        n += 1
    if ramp == 0.0:
        steps = [(times[i], levels[i] - levels[i - 1]) for i in range(1, len(times))]

        def value(t: float) -> float:
            return levels[bisect.bisect_right(times, round(t, 9)) - 1]
        return Input(label, value, lambda t: 0.0, lambda t: 0.0, steps)

    def value_s(t: float) -> float:
        i = bisect.bisect_right(times, t) - 1
        if i == 0 or t >= times[i] + ramp:
            return levels[i]
        s = (t - times[i]) / ramp
        return levels[i - 1] + (levels[i] - levels[i - 1]) * s ** 3 * (10 - 15 * s + 6 * s * s)

    def deriv_s(t: float) -> float:
        i = bisect.bisect_right(times, t) - 1
        if i == 0 or t >= times[i] + ramp:
            return 0.0
        s = (t - times[i]) / ramp
        return (levels[i] - levels[i - 1]) * 30 * s * s * (1 - s) ** 2 / ramp

    def deriv2_s(t: float) -> float:
        i = bisect.bisect_right(times, t) - 1
        if i == 0 or t >= times[i] + ramp:
            return 0.0
        s = (t - times[i]) / ramp
        return (levels[i] - levels[i - 1]) * 60 * s * (1 - s) * (1 - 2 * s) / ramp ** 2
    return Input(label, value_s, deriv_s, deriv2_s)


def make_input(kind: str, rng: np.random.Generator, duration: float) -> Input:
    """Draw an input of the given kind."""
    if kind == 'multisine':
        n = int(rng.integers(3, 6))
        w = np.exp(rng.uniform(math.log(0.15), math.log(6.0), n))
        comps = [(float(rng.uniform(0.3, 1.2)), float(wi), float(rng.uniform(0, 2 * math.pi)))
                 for wi in w]
        return sines('ms%d' % n, comps)
    if kind == 'twosine':
        w = np.exp(rng.uniform(math.log(0.2), math.log(4.0), 2))
        comps = [(float(rng.uniform(0.5, 1.2)), float(wi), float(rng.uniform(0, 2 * math.pi)))
                 for wi in w]
        return sines('2sin', comps)
    if kind in ('prbs', 'prbs-step', 'prbs-grid'):
        bit = float(rng.uniform(0.5, 1.2))
        if kind == 'prbs-grid':         # steps at sample instants (bit a multiple of 0.1 s)
            bit = round(bit, 1)
        return prbs(kind, rng, duration, float(rng.uniform(0.6, 1.2)), bit,
                    0.2 if kind == 'prbs' else 0.0)
    raise ValueError(kind)


# ---- the plants, from the paper's equations ------------------------------------------

def tracking_matrix(p: Dict[str, float]) -> np.ndarray:
    """State matrix of (31)-(34), state [x, y, v, x1, y1, v1], inputs off."""
    ax, bx, ay, by, k = p['a_x'], p['b_x'], p['a_y'], p['b_y'], p['k']
    a = np.zeros((6, 6))
    a[0, 0], a[0, 1] = -ax, -bx                     # x' = -a_x x + b_x (g - y)
    a[1, 2] = 1.0
    a[2, 2], a[2, 0], a[2, 4], a[2, 5] = -ay, by, by, by * k   # (32): - (g1-y1) - k(g1'-v1)
    a[3, 3], a[3, 4] = -ax, -bx                     # (33)
    a[4, 5] = 1.0
    a[5, 5], a[5, 3], a[5, 1], a[5, 2] = -ay, by, -by, -by * k  # (34): + (g-y) + k(g'-v)
    return a


def simulate_tracking(p: Dict[str, float], g: Input, g1: Input, duration: float,
                      t_s: np.ndarray) -> Dict[str, np.ndarray]:
    """Integrate (31)-(34) from rest; return the sampled signals g g1 x x1 y y1."""
    ax, bx, ay, by, k = p['a_x'], p['b_x'], p['a_y'], p['b_y'], p['k']

    def rhs(t: float, s: np.ndarray) -> List[float]:
        x, y, v, x1, y1, v1 = s
        gt, g1t = g.value(t), g1.value(t)
        return [-ax * x + bx * (gt - y), v,
                -ay * v + by * (x - (g1t - y1) - k * (g1.deriv(t) - v1)),
                -ax * x1 + bx * (g1t - y1), v1,
                -ay * v1 + by * (x1 + (gt - y) + k * (g.deriv(t) - v))]

    jumps = sorted([(t, 5, by * k * d) for t, d in g.steps]
                   + [(t, 2, -by * k * d) for t, d in g1.steps])
    out = np.zeros((len(t_s), 6))
    state = np.zeros(6)
    edges = [0.0] + [j[0] for j in jumps if 0.0 < j[0] < duration] + [duration]
    ji = 0
    for a, b in zip(edges[:-1], edges[1:]):
        while ji < len(jumps) and jumps[ji][0] <= a and a > 0.0:
            state[jumps[ji][1]] += jumps[ji][2]
            ji += 1
        if b > a:
            sol = solve_ivp(rhs, (a, b), state, method='DOP853', rtol=RTOL, atol=ATOL,
                            dense_output=True)
            sel = (t_s >= a) & ((t_s < b) | (b == duration))
            if sel.any():
                out[sel] = sol.sol(t_s[sel]).T
            state = sol.y[:, -1].copy()
    return {'g': g.values(t_s), 'g1': g1.values(t_s), 'x': out[:, 0], 'x1': out[:, 3],
            'y': out[:, 1], 'y1': out[:, 4]}


def simulate_corrector(p: Dict[str, float], g: Input, duration: float,
                       t_s: np.ndarray) -> Dict[str, np.ndarray]:
    """
    Integrate (38) from rest, the relay sign(x2) as a terminal event.

    Where x2 reaches 0 with x2' = 0 and both relay values push it back, (38) has a
    second-order sliding mode (x2'' = f - mu2 beta0 |x1| sign(x2): infinitely many
    switchings in finite time). When a crossing is found at the very start of a restart
    (an interval below 1e-9 s), the solution is continued for CHATTER seconds by classical
    RK4 with step 1e-5 s and the sign taken at each step's start (a relay chattering at
    100 kHz, which approximates the sliding solution to about the step), then the event
    integration resumes.
    """
    a1, b1, a2, m2, b2 = p['alpha1'], p['beta1'], p['alpha2'], p['mu2'], p['beta2']
    a01, a02, b0 = p['alpha01'], p['alpha02'], p['beta0']
    sgn = [1.0]

    def rhs(t: float, s: np.ndarray) -> List[float]:
        x1, x2, x6, x7 = s
        w = g.value(t) - x6
        return [-a1 * x1 + b1 * w, -a2 * x2 + m2 * (g.deriv(t) - x7) + b2 * w, x7,
                -a01 * x7 - a02 * x6 + b0 * abs(x1) * sgn[0]]

    def cross(t: float, s: np.ndarray) -> float:
        return s[1]
    cross.terminal = True

    def chatter(t0: float, t1: float, state: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        n = max(1, int(math.ceil((t1 - t0) / 1e-5)))
        h = (t1 - t0) / n
        ts, ys = [t0], [state.copy()]
        y = state.copy()
        for i in range(n):
            t = t0 + i * h
            sgn[0] = 1.0 if y[1] > 0 else (-1.0 if y[1] < 0 else sgn[0])
            k1 = np.array(rhs(t, y))
            k2 = np.array(rhs(t + h / 2, y + h / 2 * k1))
            k3 = np.array(rhs(t + h / 2, y + h / 2 * k2))
            k4 = np.array(rhs(t + h, y + h * k3))
            y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            ts.append(t + h)
            ys.append(y.copy())
        return np.array(ts), np.array(ys)

    jumps = [(t, m2 * d) for t, d in g.steps if 0.0 < t < duration]
    edges = [0.0] + [j[0] for j in jumps] + [duration]
    out = np.zeros((len(t_s), 4))
    state = np.zeros(4)
    ji = 0
    for a, b in zip(edges[:-1], edges[1:]):
        if a > 0.0:
            state[1] += jumps[ji][1]
            ji += 1
        t0 = a
        x2dot = rhs(t0, state)[1]
        lead = state[1] if state[1] != 0.0 else x2dot
        sgn[0] = 1.0 if lead > 0 else (-1.0 if lead < 0 else sgn[0])
        while t0 < b:
            cross.direction = -sgn[0]          # only the crossing that leaves this sign
            sol = solve_ivp(rhs, (t0, b), state, method='DOP853', rtol=RTOL, atol=ATOL,
                            dense_output=True, events=cross)
            t1 = float(sol.t[-1])
            if sol.status == 1 and t1 - t0 < 1e-9:
                t1 = min(b, t0 + CHATTER)
                ts, ys = chatter(t0, t1, state)
                sel = (t_s >= t0) & ((t_s < t1) | ((t1 == duration) & (t_s <= t1)))
                for j in range(4):
                    out[sel, j] = np.interp(t_s[sel], ts, ys[:, j])
                state = ys[-1].copy()
                sgn[0] = 1.0 if state[1] > 0 else (-1.0 if state[1] < 0 else sgn[0])
                t0 = t1
                continue
            sel = (t_s >= t0) & ((t_s < t1) | ((t1 == duration) & (t_s <= t1)))
            if sel.any():
                out[sel] = sol.sol(t_s[sel]).T
            state = sol.y[:, -1].copy()
            if sol.status == 1:
                state[1] = 0.0
                sgn[0] = -sgn[0]
            t0 = t1
    return {'g': g.values(t_s), 'x1': out[:, 0], 'x2': out[:, 1], 'x6': out[:, 2]}


# ---- parameter draws -------------------------------------------------------------------

def far_from_known(system: str, p: Dict[str, float]) -> bool:
    """Tell whether p differs by more than 10 % in some parameter from every known set."""
    return all(max(abs(p[n] / q[n] - 1) for n in q) > 0.1 for q in KNOWN[system])


def draw_tracking(rng: np.random.Generator) -> Dict[str, float]:
    """Draw a stable tracking set, a_y away from the filter pole mu_1."""
    while True:
        p = {'a_x': rng.uniform(0.5, 3.0), 'b_x': rng.uniform(0.5, 3.0),
             'a_y': rng.uniform(2.5, 10.0), 'b_y': rng.uniform(0.3, 3.0),
             'k': rng.uniform(0.5, 8.0)}
        p = {n: round(float(v), 3) for n, v in p.items()}
        if np.linalg.eigvals(tracking_matrix(p)).real.max() < -0.05 and \
                far_from_known('tracking', p):
            return p


def draw_corrector(rng: np.random.Generator) -> Dict[str, float]:
    """Draw a corrector set without the (40) pole-zero cancellation beta2 / mu2 = alpha2."""
    while True:
        p = {'alpha1': rng.uniform(0.5, 3.0), 'beta1': rng.uniform(1.0, 4.0),
             'alpha2': rng.uniform(1.0, 3.5), 'mu2': rng.uniform(1.5, 4.5),
             'beta2': rng.uniform(1.0, 4.0), 'alpha01': rng.uniform(1.5, 5.0),
             'alpha02': rng.uniform(2.0, 7.0), 'beta0': rng.uniform(2.0, 6.0)}
        p = {n: round(float(v), 3) for n, v in p.items()}
        cancel = abs(p['beta2'] / p['mu2'] / p['alpha2'] - 1)
        if cancel > 0.3 and abs(MU6 ** 2 - MU6 * p['alpha01'] + p['alpha02']) > 1.0 and \
                far_from_known('corrector', p):
            return p


# ---- CSV, identify, compare ------------------------------------------------------------

def write_csv(path: str, system: str, p: Dict[str, float], t: np.ndarray,
              sig: Dict[str, np.ndarray], note: str) -> None:
    """Write the docs/data_formats.md layout: comments, metadata, header, rows."""
    names = list(sig)
    cols = np.column_stack([t] + [sig[n] for n in names])
    with open(path, 'w') as f:
        f.write('# generated by bench/verify_laws.py (independent of tcs_identifier)\n')
        f.write('# system: %s\n# parameters: %s\n# note: %s\n'
                % (json.dumps(system), json.dumps(p), note))
        f.write(','.join(['t'] + names) + '\n')
        for row in cols:
            f.write(','.join(repr(float(v)) for v in row) + '\n')


def identify(path: str, model: str) -> dict:
    """Run tcs-identify --law rls --json in its own process; return the parsed JSON."""
    res = subprocess.run(['tcs-identify', path, '--model', model, '--law', 'rls', '--json'],
                         capture_output=True, text=True, timeout=900)
    if res.returncode != 0:
        raise RuntimeError('tcs-identify failed (%d): %s' % (res.returncode, res.stderr[-500:]))
    return json.loads(res.stdout)


def find_model(doc: dict, model: str) -> dict:
    """Return the entry of the --json output for one model."""
    models = doc.get('models', doc)
    if isinstance(models, list):
        for m in models:
            if m.get('model', m.get('name')) == model:
                return m
        return models[0]
    return models.get(model, models)


def target(system: str, noise: float, duration: float) -> Optional[float]:
    """Issue 10's bound [%] for this case, None where the issue sets none."""
    if system == 'tracking' and abs(noise - 0.05) < 1e-9:
        return 1.5
    if system == 'corrector' and abs(noise - 0.01) < 1e-9:
        return 2.0
    if system == 'corrector' and noise == 0.0 and duration >= 200.0:
        return 1.0
    return None


def flags(entry: dict, name: str) -> Tuple[Optional[bool], Optional[bool]]:
    """(trusted, settled) of one physical parameter, wherever the JSON keeps them."""
    out = []
    for key in ('trusted', 'settled'):
        v = entry.get(key)
        out.append(v.get(name) if isinstance(v, dict) else v)
    return out[0], out[1]


def run_case(case: dict, workdir: str, keep: bool) -> dict:
    """Generate, write, identify and compare one case."""
    rng = np.random.default_rng(case['seed'])
    system, rate, duration = case['system'], case['rate'], case['duration']
    t = np.arange(int(round(duration * rate)) + 1) / rate
    p = case['parameters']
    if system == 'tracking':
        g = make_input(case['input'], rng, duration)
        g1 = make_input(case['input'], rng, duration)
        sig = simulate_tracking(p, g, g1, duration, t)
    else:
        g = make_input(case['input'], rng, duration)
        sig = simulate_corrector(p, g, duration, t)
    if not all(np.isfinite(v).all() and np.abs(v).max() < 1e3 for v in sig.values()):
        raise RuntimeError('simulation diverged: %r' % case)
    noisy = {}
    for n, v in sig.items():
        rms = float(np.sqrt(np.mean(v * v)))
        noisy[n] = v + case['noise'] * rms * rng.standard_normal(len(v))
    path = os.path.join(workdir, '%s.csv' % case['id'])
    write_csv(path, system, p, t, noisy, json.dumps({k: case[k] for k in (
        'input', 'rate', 'duration', 'noise', 'seed')}))
    doc = identify(path, system)
    if not keep:
        os.remove(path)
    entry = find_model(doc, system)
    est = entry['parameters']
    errs = {n: 100.0 * (est[n] - p[n]) / abs(p[n]) for n in p}
    worst = max(errs, key=lambda n: abs(errs[n]))
    off = []
    bad = 0
    for n in p:
        if abs(errs[n]) > 1.0:
            tr, st = flags(entry, n)
            mark = ''
            if abs(errs[n]) > 5.0 and tr:
                mark, bad = ' BAD', bad + 1
            off.append('%s %+.2f%% t=%s s=%s%s' % (
                n, errs[n], 'T' if tr else 'F', 'T' if st else 'F', mark))
    bound = target(system, case['noise'], duration)
    miss = bound is not None and abs(errs[worst]) > bound
    return {'worst': abs(errs[worst]), 'name': worst, 'bound': bound, 'miss': miss,
            'bad': bad, 'off': off, 'errs': errs}


def cases(quick: bool, only: Optional[str], kinds_given: Optional[List[str]] = None,
          noises: Optional[List[float]] = None) -> List[dict]:
    """List the runs: several drawn sets per system, several inputs, noise levels, seeds."""
    out = []
    n_sets = 2 if quick else 3
    default_kinds = ['multisine', 'prbs', 'twosine', 'prbs-step']
    default_noises = [0.0, 0.01, 0.05]
    plan = {'tracking': (draw_tracking, 300.0), 'corrector': (draw_corrector, 200.0)}
    for system, (draw, duration) in plan.items():
        if only and system != only:
            continue
        rng = np.random.default_rng(20261215)          # the same draws with or without --only
        for si in range(n_sets):
            p = draw(rng)
            seeds = {(k, n): int(rng.integers(1, 10 ** 6))
                     for k in default_kinds for n in default_noises}
            for ki, kind in enumerate(kinds_given or (default_kinds[:2] if quick
                                                      else default_kinds)):
                for noise in noises or ([0.0, 0.05] if quick else default_noises):
                    seed = seeds.get((kind, noise), 7919 * (si + 1) + int(1e4 * noise) + ki)
                    rate = 100.0
                    if not quick and kind == 'multisine' and noise == 0.01:
                        rate = (50.0, 200.0)[si % 2]
                    dur = duration
                    if system == 'corrector' and noise > 0 and kind == 'multisine':
                        dur = 300.0
                    out.append({'system': system, 'set': 'S%d' % (si + 1), 'parameters': p,
                                'input': kind, 'rate': rate, 'duration': dur,
                                'noise': noise, 'seed': seed,
                                'id': '%s_S%d_%s_%g_%g_%d' % (system, si + 1, kind, rate,
                                                              noise, seed)})
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Generate, identify and print the table."""
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--quick', action='store_true', help='a few runs only')
    ap.add_argument('--only', choices=('tracking', 'corrector'))
    ap.add_argument('--keep', metavar='DIR', help='keep the CSVs in DIR')
    ap.add_argument('--sets', action='store_true', help='print the drawn sets and stop')
    ap.add_argument('--inputs', help='comma-separated input kinds instead of the default '
                    'multisine,prbs,twosine,prbs-step (also: prbs-grid)')
    ap.add_argument('--noise', help='comma-separated noise fractions instead of 0,0.01,0.05')
    args = ap.parse_args(argv)
    todo = cases(args.quick, args.only, args.inputs.split(',') if args.inputs else None,
                 [float(x) for x in args.noise.split(',')] if args.noise else None)
    if args.sets:
        seen = set()
        for c in todo:
            key = (c['system'], c['set'])
            if key not in seen:
                seen.add(key)
                print(c['system'], c['set'], json.dumps(c['parameters']))
        return 0
    workdir = args.keep or tempfile.mkdtemp(prefix='verify_laws_')
    os.makedirs(workdir, exist_ok=True)
    print('| system | set | input | rate | T [s] | noise | worst \\|err\\| | param | target '
          '| params > 1 % off (trusted, settled) |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    misses = bads = 0
    for c in todo:
        try:
            r = run_case(c, workdir, bool(args.keep))
        except Exception as exc:        # noqa: B902 - report and go on
            print('| %s | %s | %s | %g | %g | %g %% | ERROR %s |' % (
                c['system'], c['set'], c['input'], c['rate'], c['duration'],
                100 * c['noise'], exc))
            continue
        misses += r['miss']
        bads += r['bad']
        tgt = '-' if r['bound'] is None else '%.1f %% %s' % (
            r['bound'], 'miss' if r['miss'] else 'ok')
        print('| %s | %s | %s | %g | %g | %g %% | %.3f %% | %s | %s | %s |' % (
            c['system'], c['set'], c['input'], c['rate'], c['duration'], 100 * c['noise'],
            r['worst'], r['name'], tgt, '; '.join(r['off']) or '-'), flush=True)
    print('\n%d runs: %d target misses, %d parameters > 5 %% off reported trusted'
          % (len(todo), misses, bads))
    return 0


if __name__ == '__main__':
    sys.exit(main())
