# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
A pan-tilt unit in MuJoCo: an independent physics engine as the reference of pan_tilt.

Two hinge joints (pan about z, tilt about y on the pan link), each driven by a MuJoCo
position actuator (torque kp (ctrl - q)), with joint damping, rotor armature, a joint
spring and a fixed-tendon spring between the joints.  The tilt link is a body of
isotropic inertia centred on the axes' intersection, so the joint-space mass matrix is
constant (no Coriolis terms, no gravity torque): the plant is linear, and the values it
implies for config/systems/pan_tilt.yaml are read from the compiled MuJoCo model (its
mass matrix, actuator gains, damping and stiffnesses), not from the numbers written here.

Used by test/test_mujoco_pan_tilt.py and bench/bench_pan_tilt.py; imports nothing of
tcs_identifier.
"""

from typing import Dict, Tuple

import mujoco
import numpy as np

SETS = {
    # inertias [kg m^2]: pan link about z, tilt link (isotropic), rotor armatures
    'light': {'i_pan': 0.0015, 'j_tilt': 0.0003, 'arm_pan': 0.0002, 'arm_tilt': 0.0012,
              'kp_pan': 0.8, 'kp_tilt': 0.7, 'd_pan': 0.056, 'd_tilt': 0.042,
              'k_pan': 0.1, 'k_tilt': 0.05, 'k_between': 0.1},
}
SETS['heavy'] = dict(SETS['light'], **{k: 10.0 * SETS['light'][k]
                                       for k in ('i_pan', 'j_tilt', 'arm_pan', 'arm_tilt')})
"""Two parameter sets whose inertias differ by 10x (everything else equal)."""

COMMANDS = {
    'g1': ((0.3, 0.7, 0.0), (0.3, 2.3, 0.5), (0.2, 6.1, 1.0), (0.1, 13.0, 1.5)),
    'g2': ((0.3, 1.1, 0.2), (0.3, 3.7, 0.9), (0.2, 8.9, 0.3), (0.1, 17.0, 2.0)),
}
"""Commanded angles [rad]: (amplitude, omega [rad/s], phase) per component."""


def mjcf(p: Dict[str, float]) -> str:
    """Return the MJCF text of the pan-tilt unit with parameters ``p`` (one of SETS)."""
    return """
<mujoco model="pan_tilt">
  <option timestep="0.0005" integrator="RK4" gravity="0 0 0"/>
  <worldbody>
    <body name="pan_link">
      <joint name="pan" type="hinge" axis="0 0 1" damping="{d_pan}" armature="{arm_pan}"
             stiffness="{k_pan}"/>
      <inertial pos="0 0 0" mass="0.3" diaginertia="{i_pan} {i_pan} {i_pan}"/>
      <body name="tilt_link">
        <joint name="tilt" type="hinge" axis="0 1 0" damping="{d_tilt}"
               armature="{arm_tilt}" stiffness="{k_tilt}"/>
        <inertial pos="0 0 0" mass="0.2" diaginertia="{j_tilt} {j_tilt} {j_tilt}"/>
      </body>
    </body>
  </worldbody>
  <tendon>
    <fixed name="between" stiffness="{k_between}">
      <joint joint="pan" coef="1"/>
      <joint joint="tilt" coef="-1"/>
    </fixed>
  </tendon>
  <actuator>
    <position name="pan_servo" joint="pan" kp="{kp_pan}"/>
    <position name="tilt_servo" joint="tilt" kp="{kp_tilt}"/>
  </actuator>
</mujoco>
""".format(**p)


def command(name: str, t: np.ndarray) -> np.ndarray:
    """Return the commanded angle ``name`` (g1 pan, g2 tilt) at times ``t``."""
    return sum(a * np.sin(w * t + ph) for a, w, ph in COMMANDS[name])


def implied(model: 'mujoco.MjModel') -> Dict[str, float]:
    """
    Return the pan_tilt parameters the compiled MuJoCo model implies.

    With I the joint-space mass matrix (constant here: checked), kp the actuator gains,
    d the damping, k_j the joint stiffness and k_s the tendon stiffness:
    b = kp / I, a = d / I, s = (k_j + k_s) / kp, c = k_s / kp per joint.
    """
    data = mujoco.MjData(model)
    masses = []
    for q in ((0.0, 0.0), (0.7, -0.9)):
        data.qpos[:] = q
        mujoco.mj_forward(model, data)
        full = np.zeros((model.nv, model.nv))
        mujoco.mj_fullM(model, data, full)
        masses.append(full)
    if not (np.allclose(masses[0], masses[1], rtol=1e-12, atol=1e-15)
            and abs(masses[0][0, 1]) < 1e-15):
        raise AssertionError('the mass matrix is not constant and diagonal: %r' % masses)
    inertia = np.diag(masses[0])
    kp = model.actuator_gainprm[:, 0]
    d = model.dof_damping
    kj = model.jnt_stiffness
    ks = float(model.tendon_stiffness[0])
    out = {}
    for i, joint in enumerate(('pan', 'tilt')):
        out['b_' + joint] = kp[i] / inertia[i]
        out['a_' + joint] = d[i] / inertia[i]
        out['s_' + joint] = (kj[i] + ks) / kp[i]
        out['c_' + joint] = ks / kp[i]
    return {k: float(v) for k, v in out.items()}


def simulate(p: Dict[str, float], duration: float = 120.0,
             rate: float = 200.0) -> Tuple[np.ndarray, Dict[str, np.ndarray], Dict[str, float]]:
    """
    Simulate the unit from rest under COMMANDS; return (t, signals, implied parameters).

    ``signals`` by pan_tilt's names: g1, g2 (commands), y1_1, y2_1 (joint velocities),
    y1_2, y2_2 (joint positions), sampled at ``rate``.  Each RK4 step holds the command
    of its midpoint (second order in the step, like the integrator's other terms).
    """
    model = mujoco.MjModel.from_xml_string(mjcf(p))
    data = mujoco.MjData(model)
    dt = model.opt.timestep
    every = int(round(1.0 / (rate * dt)))
    steps = int(round(duration / dt))
    mid = (np.arange(steps) + 0.5) * dt
    ctrl = np.stack([command('g1', mid), command('g2', mid)], axis=1)
    n = steps // every + 1
    q = np.zeros((n, 2))
    v = np.zeros((n, 2))
    for k in range(steps):
        if k % every == 0:
            q[k // every] = data.qpos
            v[k // every] = data.qvel
        data.ctrl[:] = ctrl[k]
        mujoco.mj_step(model, data)
    q[-1] = data.qpos
    v[-1] = data.qvel
    t = np.arange(n) * every * dt
    signals = {'g1': command('g1', t), 'g2': command('g2', t), 'y1_1': v[:, 0],
               'y2_1': v[:, 1], 'y1_2': q[:, 0], 'y2_2': q[:, 1]}
    return t, signals, implied(model)


def write_csv(path, t: np.ndarray, signals: Dict[str, np.ndarray]) -> None:
    """Write the samples as a CSV of docs/data_formats.md (header t, then the signals)."""
    names = list(signals)
    table = np.column_stack([t] + [signals[k] for k in names])
    np.savetxt(path, table, delimiter=',', header=','.join(['t'] + names), comments='',
               fmt='%.17g')
