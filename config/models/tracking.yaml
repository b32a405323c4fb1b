# Example 1 of the paper: the two-channel tracking system (31)-(34), identified with
# models (36.1) and (36.2) and the filters (35).  Identical channels: channel 1 only (Note 4).
# Format: docs/models.md.  Measured signals: g g1 x x1 y y1 (tcs-simulate tracking).
name: tracking
system: tracking
description: >-
  Two-channel tracking system, eqs (31)-(34): model (36.1) for x, model (36.2) for y
  with filters (35) at mu1; physical a_x b_x a_y b_y k.
signals: [g, g1, x, x1, y, y1]
interpolation:      # between samples: inputs may be switched (PRBS, steps) at sample instants
  g: auto
  g1: auto
constants:
  mu1: 1.5          # filter pole of (35) (paper: mu_1 = 1.5)
law:
  type: gradient
  gamma: 3.0        # normalised adaptation gain (gain_scaling: power)
  gain_scaling: power
  power_window: 20.0
  sigma_bound: 100.0 # the leakage box of the paper-reproduction runs (default: no box)
excitation:
  window: 50.0
  threshold: 1.0e-4
equations:
  - name: '36.1'
    description: x' = -a_x x + b_x (g - y)   (eq 31)
    output: x
    chi: 1.5          # chi_x (paper: 1.5)
    regressors:
      ahat_x: x
      bhat_x: g - y
  - name: '36.2'
    description: >-
      y' = th1 y + th2 p_y + th3 p_theta + th4 p_upsilon with theta = x - g1 + y1,
      upsilon = (g1 - y1)'; th1 = mu1 - a_y, th2 = mu1 (a_y - mu1), th3 = b_y, th4 = -b_y k
    output: y
    chi: 2.0          # chi_y (paper: 2)
    regressors:
      ahat_y: y
      ahat_py: filt(y, mu1)
      ahat_theta: filt(x - g1 + y1, mu1)
      ahat_upsilon: dfilt(g1 - y1, mu1)
initial: {}         # all estimates start at 0
parameters:
  a_x: -ahat_x
  b_x: bhat_x
  a_y: mu1 - ahat_y
  b_y: ahat_theta
  k: -ahat_upsilon / ahat_theta
structures:         # for tcs-analyze (docs/analysis.md); format: docs/models.md
  inputs: [g, g1]   # master inputs of channel 1 and channel 2
  delta: 0.2        # slope threshold of the secant test (18) (Example 1: 0.2)
  pairs:            # structures S_{u,y} of section 1.2: the cross-connection input of a channel
    - name: y ~ eps1    # channel 1: y against eps1 = g1 - y1 (enters (32))
      u: g1 - y1
      y: y
      input: g
    - name: y1 ~ eps    # channel 2: y1 against eps = g - y (enters (34))
      u: g - y
      y: y1
      input: g1
  layers:           # (36.1) is layer 1 (Theorem 4); (36.2) is layer 2, with the cross-connection
    '36.1': 1
    '36.2': 2
  true_values:      # model parameters from the physical ones (V_Delta against a known truth)
    ahat_x: -a_x
    bhat_x: b_x
    ahat_y: mu1 - a_y
    ahat_py: mu1 * (a_y - mu1)
    ahat_theta: b_y
    ahat_upsilon: -b_y * k
