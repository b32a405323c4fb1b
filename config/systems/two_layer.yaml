# A two-layer two-channel system (1)-(2) with identical channels and antisymmetric
# differentiating cross-links (the paper's Example 1 kind, Krasovskii's antisymmetric
# connections).  Format: docs/systems.md.  `tcs-model generate two_layer` writes its model
# (config/models/two_layer.yaml); the channels are identical, so both channels' equations
# share one set of parameters (Note 4).
name: two_layer
description: >-
  Two layers, two identical channels: layer 1 b1/(s + a1), layer 2 b2/(s^2 + a21 s + a22);
  cross-links into layer 2: v1 = d y2_1 + kd y2_1', v2 = -(d y1_1 + kd y1_1').
channels: 2
parameters:          # physical parameters: their true values (the simulation uses them)
  a1: 1.0
  b1: 2.0
  a21: 3.0
  a22: 2.0
  b2: 2.5
  d: 0.5
  kd: 0.2
layers:
  - {A: [[-a1]], B: [b1], C: [1]}                            # layer 1, every channel
  - {A: [[0, 1], [-a22, -a21]], B: [0, b2], C: [1, 0]}        # layer 2, every channel
links:               # u_i2 = y_i1 + v_i1 (eq 2); the links are the v
  - {to: y1_2, from: y2_1, type: derivative, gain: d, kd: kd}
  - {to: y2_2, from: y1_1, type: derivative, gain: -d, kd: -kd}
inputs:              # a rich input: several frequencies per channel (near the elements'
                     # bandwidths), different in the two channels
  g1: {type: multisine, components: [{omega: 0.7}, {omega: 1.9}, {omega: 3.3}]}
  g2: {type: multisine, components: [{omega: 1.1, phase: 0.4}, {omega: 2.6}, {omega: 4.7}]}
measured: all
identification:
  mu: 1.5            # filter pole of (35); this example keeps the paper-style numbers
  chi: 2.0           # and the paper's gradient law explicitly (without them: auto, rls)
  law: {type: gradient, gamma: 10.0, gain_scaling: power, power_window: 20.0, sigma_bound: 100.0}
  excitation: {window: 50.0}
simulation: {duration: 300.0, rate: 100.0}
