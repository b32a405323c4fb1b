# Example 2 of the paper: the pseudo-linear two-channel corrector (38), identified with
# models (39), (40) in filtered form, and (41).  Format: docs/models.md.
# Measured signals: g x1 x2 x6 (tcs-simulate corrector).
#
# Model (40) as printed needs (g - x6)' = g' - x7, and x7 is not measured.  Filtering the
# whole equation through 1/(s + lam) removes the derivative exactly:
#   p_x2' = -alpha2 p_x2 + mu2 q_w + beta2 p_w,  p_x2 = filt(x2), p_w = filt(g - x6),
#   q_w = dfilt(g - x6) (the filtered derivative, realised without differentiation).
# Model (41): p_x6 and p_u are the filters (35) of x6 and u = |x1| sign(x2) at pole mu6.
# The paper gives neither k1, k2, k6, the filter poles, the gains nor the initial estimates:
# the values below are ours (docs/models.md, "Example 2").
name: corrector
system: corrector
description: >-
  Pseudo-linear corrector, eq (38): model (39) for x1, filtered (40) for x2, (41) for x6;
  physical alpha1 beta1 alpha2 mu2 beta2 alpha01 alpha02 beta0.
signals: [g, x1, x2, x6]
interpolation:      # between samples: inputs may be switched (PRBS, steps) at sample instants
  g: auto
constants:
  lam: 1.0          # filter pole of the filtered (40)
  mu6: 3.0          # filter pole of (41): near the object's bandwidth
law:
  type: gradient
  gamma: 3.0
  gain_scaling: power
  power_window: 20.0
  sigma_bound: 100.0 # the leakage box of the paper-reproduction runs (default: no box)
excitation:
  window: 50.0
  threshold: 1.0e-4
equations:
  - name: '39'
    description: x1' = -alpha1 x1 + beta1 (g - x6)
    output: x1
    chi: 2.0          # k1
    regressors:
      alphahat_1: x1
      betahat_1: g - x6
  - name: '40'
    description: filtered (40), p_x2' = -alpha2 p_x2 + mu2 dfilt(g - x6) + beta2 p_w
    output: filt(x2, lam)
    chi: 2.0          # k2
    regressors:
      alphahat_2: filt(x2, lam)
      muhat_2: dfilt(g - x6, lam)
      betahat_2: filt(g - x6, lam)
  - name: '41'
    description: >-
      x6' = th1 x6 + th2 p_x6 + th3 p_u, th1 = mu6 - alpha01,
      th2 = alpha01 mu6 - mu6^2 - alpha02, th3 = beta0
    output: x6
    chi: 2.0          # k6
    regressors:
      alphahat_01: x6
      alphahat_px6: filt(x6, mu6)
      alphahat_pu: filt(abs(x1) * sign(x2), mu6)
initial: {}
gamma:              # (41) adapts slower: its regressor p_u carries the relay's switching,
  alphahat_01: 1.0  # which samples reconstruct only approximately; a lower gain averages
  alphahat_px6: 1.0 # that error (wander at 100 Hz: about 1.5 % against 4.5 % at gamma 3)
  alphahat_pu: 1.0
parameters:
  alpha1: -alphahat_1
  beta1: betahat_1
  alpha2: -alphahat_2
  mu2: muhat_2
  beta2: betahat_2
  alpha01: mu6 - alphahat_01
  alpha02: (mu6 - alphahat_01) * mu6 - mu6 * mu6 - alphahat_px6
  beta0: alphahat_pu
structures:         # for tcs-analyze (docs/analysis.md); format: docs/models.md
  inputs: [g]       # one master input; the corrector's two channels (amplitude x1, phase x2)
                    # share it, so no structure pairs (secant test (18)) are declared
  layers:           # (39), (40) see g - x6 directly (layer 1); (41) sees the regulator u
    '39': 1
    '40': 1
    '41': 2
  true_values:
    alphahat_1: -alpha1
    betahat_1: beta1
    alphahat_2: -alpha2
    muhat_2: mu2
    betahat_2: beta2
    alphahat_01: mu6 - alpha01
    alphahat_px6: alpha01 * mu6 - mu6 * mu6 - alpha02
    alphahat_pu: beta0
