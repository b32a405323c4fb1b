# A three-channel interconnected system ((28) with three two-layer subsystems) with
# nonlinear couplings.  Format: docs/systems.md.  The first layers differ per channel
# (per-channel models, Note 5); the second layers are identical (one shared set of
# parameters, Note 4).  Channel 3's first layer has an actuator gain km and a sensor gain
# ks that the input-output data determine only as the product km * ks: the generator
# names both as not identifiable.
name: three_channel
description: >-
  Three channels, two layers; layer 1 per channel, layer 2 b2/(s + a2) shared;
  couplings d31 y3_1 -> y1_2, d12 tanh(y1_1) -> y2_2, d23 y2_1 |y2_1| -> y3_2.
channels: 3
parameters:
  a11: 1.0
  b11: 1.5
  a12: 2.0
  b12: 3.0
  a13: 0.8
  km: 2.0
  ks: 0.6
  a2: 1.5
  b2: 2.0
  d31: 0.4
  d12: 0.8
  d23: -0.5
layers:
  - channels:
      1: {A: [[-a11]], B: [b11], C: [1]}
      2: {tf: {num: [b12], den: [1, a12]}}
      3: {A: [[-a13]], B: [km], C: [ks]}
  - {A: [[-a2]], B: [b2], C: [1]}
links:
  - {to: y1_2, from: y3_1, type: constant, gain: d31}
  - {to: y2_2, type: function, gain: d12, function: tanh(y1_1)}
  - {to: y3_2, type: function, gain: d23, function: y2_1 * abs(y2_1)}
inputs:
  g1: {type: multisine, components: [{omega: 0.3}, {amplitude: 0.7, omega: 1.1},
                                     {amplitude: 0.4, omega: 2.9}]}
  g2: {type: multisine, components: [{omega: 0.5, phase: 0.4}, {amplitude: 0.6, omega: 1.7},
                                     {amplitude: 0.3, omega: 4.3}]}
  g3: {type: multisine, components: [{omega: 0.4, phase: 1.0}, {amplitude: 0.6, omega: 2.3},
                                     {amplitude: 0.3, omega: 3.7}]}
measured: all
identification:
  mu: 1.5            # filter pole of (35); this example keeps the paper-style numbers
  chi: 2.0           # and the paper's gradient law explicitly (without them: auto, rls)
  law: {type: gradient, gamma: 10.0, gain_scaling: power, power_window: 20.0, sigma_bound: 100.0}
  excitation: {window: 50.0}
simulation: {duration: 300.0, rate: 100.0}
