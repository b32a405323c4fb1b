# A pan-tilt unit: two joints, each driven by a position servo, coupled by a spring between
# them (docs/robot.md).  Format: docs/systems.md.  `tcs-model generate pan_tilt` writes its
# model (config/models/pan_tilt.yaml).
#
# Joint i (1 = pan, 2 = tilt) with inertia I (link + rotor armature), viscous damping d,
# servo gain kp (torque kp (g - q) for the command g), a spring k_j to its zero and the
# spring k_s between the joints:
#   I q'' = kp (g - q) - d q' - k_j q - k_s (q - q_other)
# divided by I and written as a velocity layer v = b / (s + a) u and a position layer
# q = v / s, on the servo's input u = g - q - s q + c q_other:
#   b = kp / I,  a = d / I,  s = (k_j + k_s) / kp,  c = k_s / kp.
# Measured: the commands g1, g2 [rad], the joint velocities y1_1, y2_1 [rad/s] and the joint
# positions y1_2, y2_2 [rad].  The numbers below are a hobby servo's; the identifier does
# not read them (only tcs-simulate and plant_node do).
name: pan_tilt
description: >-
  Pan-tilt unit: per joint a position servo on an inertia with damping, a spring to zero
  and a spring between the joints; velocity b/(s + a) of u = g - q - s q + c q_other,
  position q = v/s.
channels: 2
parameters:
  b_pan: 400.0        # kp / I of the pan joint [1/s^2]
  a_pan: 28.0         # d / I [1/s]
  s_pan: 0.25         # (k_j + k_s) / kp
  c_pan: 0.125        # k_s / kp
  b_tilt: 466.7
  a_tilt: 28.0
  s_tilt: 0.214
  c_tilt: 0.143
layers:
  - channels:                                   # joint velocity
      1: {tf: {num: [b_pan], den: [1, a_pan]}}
      2: {tf: {num: [b_tilt], den: [1, a_tilt]}}
  - {tf: {num: [1], den: [1, 0]}}               # joint position: the integral of velocity
links:
  - {to: y1_1, from: y1_2, type: constant, gain: -s_pan}
  - {to: y1_1, from: y2_2, type: constant, gain: c_pan}
  - {to: y2_1, from: y2_2, type: constant, gain: -s_tilt}
  - {to: y2_1, from: y1_2, type: constant, gain: c_tilt}
inputs:               # commands: four frequencies per joint, different on the two joints
  g1: {type: multisine, components: [{omega: 0.7, amplitude: 0.3}, {omega: 2.3, amplitude: 0.3},
                                     {omega: 6.1, amplitude: 0.2}, {omega: 13.0, amplitude: 0.1}]}
  g2: {type: multisine, components: [{omega: 1.1, amplitude: 0.3}, {omega: 3.7, amplitude: 0.3},
                                     {omega: 8.9, amplitude: 0.2}, {omega: 17.0, amplitude: 0.1}]}
measured: all
identification:
  elements: [y1_1, y2_1]   # the velocity layers; the position layers are known (q' = v)
simulation: {duration: 120.0, rate: 200.0}
