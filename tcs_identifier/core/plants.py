# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Simulated plants: the paper's two examples and the general layered two-channel system.

Plants of the registered systems (:mod:`.systems` lists them with their facts; the layered
system's structure is parsed and turned into matrices in :mod:`.layered`).  Equation
numbers are the paper's:

* ``tracking`` -- the two-channel target-angle tracking system, eqs (31)-(34);
* ``corrector`` -- the pseudo-linear two-channel corrector, eq (38);
* ``layered`` -- the n-layer two-channel system with cross-connections, eqs (1)-(2).

Integration is classic fixed-step RK4 with equal internal substeps no larger than
``max_step``; the stepping loops are compiled with numba. Inputs enter only through their
values: the derivative terms of the equations ((g1 - y1)' in (32), (g - x6)' in (38), the
differentiating cross-connections of (2)) are removed by a state transformation, so square and
PRBS inputs are handled exactly (no impulses are lost). Every plant starts at rest (all
original states 0) at t = 0 with its inputs switched on at t = 0; where a derivative term
sees a nonzero g(0), the affected states jump at t = 0 (see ``docs/signals_and_plants.md``).
"""

import math

import numba
import numpy as np

from tcs_identifier.core.layered import (
    is_number, layered_config_json, layered_matrices, layered_parameters, PlantConfigError)
from tcs_identifier.core.limits import SAMPLES_MAX

__all__ = ['check_run', 'CorrectorPlant', 'LayeredPlant', 'MeasurementNoise', 'Plant',
           'PlantConfigError', 'TrackingPlant', 'make_plant', 'simulate']

_STAGE_POINTS_PER_CHUNK = 200000


# ---------------------------------------------------------------------------------------------
# Compiled RK4 kernels. Interval k has nsub substeps of length h[k]; U[k, s, :, :] holds the
# inputs of substep s at its start (right limit), midpoint and end (left limit, so that a jump
# exactly at a substep boundary acts only after it). The state after interval k goes to out[k].

@numba.njit(cache=True)
def _linear_rhs(m, nmat, z, u, dz):
    nz = z.size
    for r in range(nz):
        acc = 0.0
        for c in range(nz):
            acc += m[r, c] * z[c]
        for c in range(u.size):
            acc += nmat[r, c] * u[c]
        dz[r] = acc


@numba.njit(cache=True)
def _rk4_linear(z, m, nmat, u_stages, h, out):
    n_int, nsub = u_stages.shape[0], u_stages.shape[1]
    nz = z.size
    k1 = np.empty(nz)
    k2 = np.empty(nz)
    k3 = np.empty(nz)
    k4 = np.empty(nz)
    tmp = np.empty(nz)
    for k in range(n_int):
        hk = h[k]
        for s in range(nsub):
            u0 = u_stages[k, s, 0]
            u1 = u_stages[k, s, 1]
            u2 = u_stages[k, s, 2]
            _linear_rhs(m, nmat, z, u0, k1)
            for r in range(nz):
                tmp[r] = z[r] + 0.5 * hk * k1[r]
            _linear_rhs(m, nmat, tmp, u1, k2)
            for r in range(nz):
                tmp[r] = z[r] + 0.5 * hk * k2[r]
            _linear_rhs(m, nmat, tmp, u1, k3)
            for r in range(nz):
                tmp[r] = z[r] + hk * k3[r]
            _linear_rhs(m, nmat, tmp, u2, k4)
            for r in range(nz):
                z[r] += hk / 6.0 * (k1[r] + 2.0 * k2[r] + 2.0 * k3[r] + k4[r])
        out[k, :] = z


@numba.njit(cache=True)
def _corrector_rhs(p, z, g, dz):
    # z = (x1, q2, x6, x7) with q2 = x2 - mu2 (g - x6); p as _CORRECTOR_PARAMS.
    alpha1, beta1, alpha2, mu2, beta2, alpha01, alpha02, beta0 = (
        p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7])
    e = g - z[2]
    x2 = z[1] + mu2 * e
    u = abs(z[0]) * np.sign(x2)
    dz[0] = -alpha1 * z[0] + beta1 * e
    dz[1] = -alpha2 * x2 + beta2 * e
    dz[2] = z[3]
    dz[3] = -alpha01 * z[3] - alpha02 * z[2] + beta0 * u


@numba.njit(cache=True)
def _rk4_corrector(z, p, u_stages, h, out):
    n_int, nsub = u_stages.shape[0], u_stages.shape[1]
    k1 = np.empty(4)
    k2 = np.empty(4)
    k3 = np.empty(4)
    k4 = np.empty(4)
    tmp = np.empty(4)
    for k in range(n_int):
        hk = h[k]
        for s in range(nsub):
            g0 = u_stages[k, s, 0, 0]
            g1 = u_stages[k, s, 1, 0]
            g2 = u_stages[k, s, 2, 0]
            _corrector_rhs(p, z, g0, k1)
            for r in range(4):
                tmp[r] = z[r] + 0.5 * hk * k1[r]
            _corrector_rhs(p, tmp, g1, k2)
            for r in range(4):
                tmp[r] = z[r] + 0.5 * hk * k2[r]
            _corrector_rhs(p, tmp, g1, k3)
            for r in range(4):
                tmp[r] = z[r] + hk * k3[r]
            _corrector_rhs(p, tmp, g2, k4)
            for r in range(4):
                z[r] += hk / 6.0 * (k1[r] + 2.0 * k2[r] + 2.0 * k3[r] + k4[r])
        out[k, :] = z


# ---------------------------------------------------------------------------------------------
# The plant base class.

class Plant:
    """
    A simulated plant: integrate with ``advance``, read the noise-free outputs with ``sample``.

    Attributes: ``system`` ('tracking', 'corrector' or 'layered'), ``signal_names`` (measured
    signals in output order), ``parameters`` (true physical parameters by name), ``inputs``
    (input name -> Signal), ``max_step`` and ``t`` (current simulated time).
    """

    system = ''
    signal_names = ()
    input_names = ()

    def __init__(self, parameters, inputs, max_step, n_state):
        self.parameters = dict(parameters)
        self.inputs = dict(inputs)
        self.max_step = max_step
        self._n_state = n_state
        self.reset()

    @property
    def config(self):
        """Return the parameters in the form make_plant accepts (here the flat dict)."""
        return dict(self.parameters)

    def reset(self):
        """Go back to the initial state (at rest) at t = 0."""
        self.t = 0.0
        self._z = np.zeros(self._n_state)

    def advance(self, dt):
        """Integrate over dt >= 0 with equal RK4 substeps no longer than max_step."""
        dt = _positive_or_zero(dt, 'dt')
        self.advance_to(self.t + dt)

    def advance_to(self, t_end):
        """Integrate up to the absolute time t_end >= t; afterwards ``t == t_end`` exactly."""
        t_end = float(t_end)
        if not math.isfinite(t_end) or t_end < self.t:
            raise ValueError('t_end must be a finite time >= t = %r, got %r' % (self.t, t_end))
        if t_end > self.t:
            self._integrate(np.array([self.t, t_end]))

    def sample(self):
        """Return the noise-free measured values at t, in ``signal_names`` order."""
        u = self._input_values(np.array([self.t]))
        return self._outputs(self._z[None, :], u)[0]

    def run(self, times, progress=None):
        """
        Integrate through the increasing absolute times (times[0] == t) and sample at each.

        Returns an array (len(times), len(signal_names)); the plant ends at times[-1].
        ``progress(fraction)`` is called after each chunk of work if given.
        """
        times = np.asarray(times, dtype=float)
        if times.ndim != 1 or times.size == 0 or times[0] != self.t:
            raise ValueError('times must be a 1-D array starting at t = %r' % self.t)
        if times.size > 1 and not np.all(np.diff(times) > 0):
            raise ValueError('times must be strictly increasing')
        values = np.empty((times.size, len(self.signal_names)))
        values[0] = self.sample()
        self._integrate(times, values, progress)
        return values

    # -- internals ----------------------------------------------------------------------------

    def _integrate(self, times, values=None, progress=None):
        n_int = times.size - 1
        if n_int == 0:
            return
        widest = float(np.max(np.diff(times)))
        nsub = max(1, int(math.ceil(widest / self.max_step * (1.0 - 1e-12))))
        frac = np.arange(2 * nsub + 1) / (2.0 * nsub)
        chunk = max(1, min(_STAGE_POINTS_PER_CHUNK // (3 * nsub), -(-n_int // 20)))
        for k0 in range(0, n_int, chunk):
            k1 = min(n_int, k0 + chunk)
            a = times[k0:k1]
            b = times[k0 + 1:k1 + 1]
            grid = a[:, None] + (b - a)[:, None] * frac[None, :]
            grid[:, 0] = a
            grid[:, -1] = b
            stage_t = np.empty((k1 - k0, nsub, 3))
            stage_t[:, :, 0] = grid[:, 0:-1:2]
            stage_t[:, :, 1] = grid[:, 1::2]
            stage_t[:, :, 2] = np.nextafter(grid[:, 2::2], -np.inf)
            u = self._input_values(stage_t)
            states = np.empty((k1 - k0, self._n_state))
            self._kernel(self._z, u, (b - a) / nsub, states)
            self.t = float(b[-1])
            if values is not None:
                values[k0 + 1:k1 + 1] = self._outputs(states, self._input_values(b))
            if progress is not None:
                progress(k1 / n_int)

    def _input_values(self, t):
        u = np.empty(t.shape + (len(self.input_names),))
        for j, name in enumerate(self.input_names):
            u[..., j] = self.inputs[name].value(t)
        return u

    def _kernel(self, z, u_stages, h, out):
        raise NotImplementedError

    def _outputs(self, states, u):
        raise NotImplementedError


class _LinearPlant(Plant):
    """
    A linear plant X' = M X + N G + P G' with measured values Cx X + Dx G.

    It is integrated in Z = X - P G (Z' = M Z + (M P + N) G), so G' is never needed; Z(0) = 0
    means X(0) = P G(0): at rest before t = 0, the input switched on at t = 0.
    """

    def __init__(self, parameters, inputs, max_step, m, n, p, cx, dx):
        self.state_matrix = np.array(m, dtype=float)
        self._nz = self.state_matrix @ p + n
        self._p = np.array(p, dtype=float)
        self._cz = np.array(cx, dtype=float)
        self._dz = self._cz @ p + dx
        super().__init__(parameters, inputs, max_step, self.state_matrix.shape[0])

    def state(self):
        """Return the original state X at t (X = Z + P G)."""
        return self._z + self._p @ self._input_values(np.array([self.t]))[0]

    def _kernel(self, z, u_stages, h, out):
        _rk4_linear(z, self.state_matrix, self._nz, u_stages, h, out)

    def _outputs(self, states, u):
        return states @ self._cz.T + u @ self._dz.T


# ---------------------------------------------------------------------------------------------
# Example 1: the tracking system, eqs (31)-(34).

TRACKING_DEFAULTS = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}
TRACKING_CROSS = ('antisymmetric', 'symmetric')   # (34) as printed | the test variant


class TrackingPlant(_LinearPlant):
    """
    Two-channel target-angle tracking system, eqs (31)-(34) (a_r, b_r in (31) mean a_x, b_x).

        x'   = -a_x x  + b_x (g - y)                                  (31)
        y''  = -a_y y' + b_y (x  - (g1 - y1) - k (g1 - y1)')          (32)
        x1'  = -a_x x1 + b_x (g1 - y1)                                (33)
        y1'' = -a_y y1' + b_y (x1 + (g - y) + k (g - y)')             (34)

    Original state X = (x, y, y', x1, y1, y1'); the k g1' and k g' terms are absorbed by
    q = y' + b_y k g1 and q1 = y1' - b_y k g (the ``_LinearPlant`` transformation). At rest at
    t = 0 with the inputs switched on then, y'(0+) = -b_y k g1(0) and y1'(0+) = b_y k g(0).

    ``cross='symmetric'`` is a test variant of (34) for the secant test (18): channel 2
    receives -(g - y) - k (g - y)' as channel 1 receives -(g1 - y1) - k (g1 - y1)'; it is
    unstable for strong coupling (b_y k of about 3.5 and more, the paper's values included).
    """

    system = 'tracking'
    signal_names = ('g', 'g1', 'x', 'x1', 'y', 'y1')
    input_names = ('g', 'g1')
    state_names = ('x', 'y', 'dy', 'x1', 'y1', 'dy1')

    def __init__(self, parameters, inputs, max_step):
        parameters = dict(parameters)     # 'cross' is a choice, not a true parameter
        cross = parameters.pop('cross', TRACKING_CROSS[0])
        ax, bx, ay, by, k = (parameters[n] for n in ('a_x', 'b_x', 'a_y', 'b_y', 'k'))
        self.cross = cross
        c = 1.0 if cross == 'antisymmetric' else -1.0   # sign of channel 2's cross input
        m = np.zeros((6, 6))
        n = np.zeros((6, 2))
        p = np.zeros((6, 2))
        m[0, 0], m[0, 1], n[0, 0] = -ax, -bx, bx
        m[1, 2] = 1.0
        m[2, 2], m[2, 0], m[2, 4], m[2, 5] = -ay, by, by, by * k
        n[2, 1], p[2, 1] = -by, -by * k
        m[3, 3], m[3, 4], n[3, 1] = -ax, -bx, bx
        m[4, 5] = 1.0
        m[5, 5], m[5, 3], m[5, 1], m[5, 2] = -ay, by, -c * by, -c * by * k
        n[5, 0], p[5, 0] = c * by, c * by * k
        cx = np.zeros((6, 6))
        dx = np.zeros((6, 2))
        dx[0, 0] = dx[1, 1] = 1.0
        for row, col in enumerate((0, 3, 1, 4), start=2):
            cx[row, col] = 1.0
        super().__init__(parameters, inputs, max_step, m, n, p, cx, dx)


# ---------------------------------------------------------------------------------------------
# Example 2: the pseudo-linear corrector, eq (38).

_CORRECTOR_PARAMS = ('alpha1', 'beta1', 'alpha2', 'mu2', 'beta2', 'alpha01', 'alpha02', 'beta0')
CORRECTOR_DEFAULTS = {'alpha1': 1.05, 'beta1': 3.5, 'alpha2': 2.2, 'mu2': 2.7, 'beta2': 2.2,
                      'alpha01': 3.0, 'alpha02': 5.03, 'beta0': 5.2}


class CorrectorPlant(Plant):
    """
    Pseudo-linear two-channel corrector, eq (38), with u = |x1| sign(x2) (x1 sign(x1) = |x1|).

        x1' = -alpha1 x1 + beta1 (g - x6)
        x2' = -alpha2 x2 + mu2 (g - x6)' + beta2 (g - x6)
        x6' = x7,   x7' = -alpha01 x7 - alpha02 x6 + beta0 |x1| sign(x2)

    Integrated in (x1, q2, x6, x7) with q2 = x2 - mu2 (g - x6), q2' = -alpha2 x2 + beta2 (g - x6),
    so g' is never needed; x2(0+) = mu2 g(0). sign(0) = 0. The paper does not give mu2: the
    default 2.7 reproduces its 0.94 correlation between x1 and x2 (mu2 = 1 is degenerate).
    """

    system = 'corrector'
    signal_names = ('g', 'x1', 'x2', 'x6')
    input_names = ('g',)
    state_names = ('x1', 'q2', 'x6', 'x7')

    def __init__(self, parameters, inputs, max_step):
        self._p = np.array([parameters[n] for n in _CORRECTOR_PARAMS])
        super().__init__(parameters, inputs, max_step, 4)

    def _kernel(self, z, u_stages, h, out):
        _rk4_corrector(z, self._p, u_stages, h, out)

    def _outputs(self, states, u):
        g = u[:, 0]
        x2 = states[:, 1] + self.parameters['mu2'] * (g - states[:, 2])
        return np.column_stack([g, states[:, 0], x2, states[:, 2]])


# ---------------------------------------------------------------------------------------------
# The general layered two-channel system, eqs (1)-(2).

class LayeredPlant(_LinearPlant):
    """
    The n-layer two-channel system with cross-connections, eqs (1)-(2).

    Per channel i and layer k: X_ik' = A_ik X_ik + B_ik u_ik, y_ik = C_ik^T X_ik, with
    u_i1 = v_i1 = g_i - y_in (eq 1) and, for k > 1 (eq 2, j the other channel),
    u_ik = y_i,k-1 + v_i,k-1,  v_i,k-1 = d_k-1[y_j,k-1 + d_k-2[v_j,k-2]],
    where the nested term is absent for k = 2 and d_k-1, d_k-2 are channel i's operators.
    Every signal is kept as a linear functional of (X, G, G'); derivatives are exact
    (y' = C^T (A X + B u)). A configuration needing G'' or a derivative of a state whose
    equation is not yet formed (an algebraic loop) raises PlantConfigError.
    """

    system = 'layered'
    input_names = ('g1', 'g2')

    def __init__(self, config, inputs, max_step):
        self._config = config
        n_layers = len(config['layers'][1])
        self.signal_names = ('g1', 'g2') + tuple(
            'y%d_%d' % (i, k) for k in range(1, n_layers + 1) for i in (1, 2))
        m, n, p, cx, dx = layered_matrices(config)
        super().__init__(layered_parameters(config), inputs, max_step, m, n, p, cx, dx)

    @property
    def config(self):
        """Return the normalised structured parameters; make_plant accepts them unchanged."""
        return layered_config_json(self._config)


# ---------------------------------------------------------------------------------------------
# Construction.

def make_plant(system, parameters=None, inputs=None, max_step=None):
    """Build a plant of a registered system (:func:`tcs_identifier.core.systems.make_plant`)."""
    from tcs_identifier.core.systems import make_plant as make
    return make(system, parameters, inputs, max_step)


def _positive_or_zero(x, where):
    if not is_number(x) or not math.isfinite(x) or x < 0:
        raise PlantConfigError('%s must be a finite number >= 0, got %r' % (where, x))
    return float(x)


# ---------------------------------------------------------------------------------------------
# Sampling.

class MeasurementNoise:
    """
    Additive Gaussian measurement noise N(0, std^2), reproducible from ``seed``.

    ``std`` is one number for every signal or one per signal (:func:`signal_noise_std`).
    ``apply(values)`` returns values plus fresh noise of the same shape; the draws come from
    one stream in row-major order, so applying it sample by sample gives the same noise as
    applying it once to the whole (N, m) array.
    """

    def __init__(self, std=0.0, seed=None):
        if np.ndim(std):
            self.std = np.array([_positive_or_zero(x, 'noise std') for x in std])
        else:
            self.std = _positive_or_zero(std, 'noise std')
        self.seed = seed
        self._rng = np.random.default_rng(seed)

    def apply(self, values):
        """Return values + noise (a new float array; unchanged copy when std == 0)."""
        values = np.array(values, dtype=float)
        if not np.any(self.std):
            return values
        return values + self.std * self._rng.standard_normal(values.shape)


def signal_noise_std(values, absolute=0.0, relative=0.0):
    """
    Return the noise standard deviation of each signal (column of ``values``, noise-free).

    std_j = sqrt(absolute^2 + (relative * RMS_j)^2), RMS_j the root mean square of column j:
    ``relative`` 0.05 is noise at 5 % of each signal's RMS.
    """
    absolute = _positive_or_zero(absolute, 'noise std')
    relative = _positive_or_zero(relative, 'relative noise')
    rms = np.sqrt(np.mean(np.asarray(values, dtype=float) ** 2, axis=0))
    return np.sqrt(absolute ** 2 + (relative * rms) ** 2)


def check_run(duration, rate, noise_std=0.0, noise_relative=0.0):
    """
    Return (duration, rate) of a simulated run as floats; PlantConfigError if not possible.

    Both finite, the rate positive, the noise levels finite and >= 0, and at most
    :data:`~tcs_identifier.core.limits.SAMPLES_MAX` samples (``tcs-demo --offline``
    checks before it starts, :func:`simulate` again).
    """
    duration = _positive_or_zero(duration, 'duration')
    if not is_number(rate) or not math.isfinite(rate) or not rate > 0:
        raise PlantConfigError('rate must be a positive number, got %r' % (rate,))
    _positive_or_zero(noise_std if np.ndim(noise_std) == 0 else 0.0, 'noise std')
    _positive_or_zero(noise_relative, 'relative noise')
    if duration * rate + 1 > SAMPLES_MAX:
        raise PlantConfigError('duration x rate = %.3g samples: more than a run can hold in '
                               'memory (at most %.3g); shorten the run or lower the rate'
                               % (duration * rate + 1, SAMPLES_MAX))
    return duration, float(rate)


def simulate(plant, duration, rate, noise_std=0.0, seed=None, progress=None,
             noise_relative=0.0):
    """
    Reset the plant and sample it at t_k = k / rate, k = 0 .. round(duration * rate).

    Returns (t, values): t of shape (N,), values of shape (N, len(plant.signal_names)), with
    Gaussian measurement noise of ``noise_std`` (seeded by ``seed``) added to every measured
    signal, and with ``noise_relative`` > 0 noise of that fraction of each signal's RMS over
    the run as well (:func:`signal_noise_std`). ``progress(fraction)`` is called as the
    integration proceeds, if given.
    """
    duration, rate = check_run(duration, rate, noise_std, noise_relative)
    plant.reset()
    t = np.arange(int(round(duration * rate)) + 1) / float(rate)
    values = plant.run(t, progress)
    std = signal_noise_std(values, noise_std, noise_relative) if noise_relative else noise_std
    return t, MeasurementNoise(std, seed).apply(values)
