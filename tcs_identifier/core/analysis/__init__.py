# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The paper's analysis of a record: excitation constancy, directions, secants, Theorems 1-5.

Plain Python, no rclpy.  One module per part:

* :mod:`.recording` -- the identifier's run with every sample's regressors P, outputs,
  estimates and prediction errors (the one :class:`~tcs_identifier.core.identifier.Identifier`);
* :mod:`.windows` -- the analysed span [t0, t1] and sliding windows of length T;
* :mod:`.excitation` -- the EC condition (8) per signal and per generalised input P;
* :mod:`.directions` -- Gram matrix per equation, eigenvalues, condition number, rank,
  unexcited directions as named parameter combinations and the physical parameters they touch;
* :mod:`.advice` -- a ``tcs-simulate --input`` spec that excites what is unexcited;
* :mod:`.secants` -- the secant test (18) of the cross-connection type (section 1.2);
* :mod:`.theorems` -- Theorems 4 and 5 ((24), (27), comparison system, actual V_e, V_Delta)
  and Theorems 1-3 ((9), or what is missing);
* :mod:`.report` -- :func:`analyze`, which runs them all.

API (also for plotting)::

    from tcs_identifier.core.analysis import analyze, needed_signals
    from tcs_identifier.core.models import load_model
    model = load_model('tracking')
    a = analyze(model, t, {name: samples for name in needed_signals(model)},
                truth={'a_x': 1.2, ...}, window=None, t0=None, delta=None)
    a.result        # the dict tcs-analyze --json prints (keys below)
    a.trace         # Trace: t (K,), phi (K, m, n), z (K, m), theta (K, n), errors (K, m)
    a.arrays        # 't', 'theta', 'errors', 'pair:<name>:u', 'pair:<name>:y' (K,) arrays

    # or from a CSV / bag, exactly as tcs-analyze reads it:
    from tcs_identifier.data import read_data
    a = analyze_stream(model, read_data('run.csv'))   # truth: the recorded parameters

``a.result`` keys: ``excitation_constancy`` (signals and generalised_inputs, each with
alpha_min, alpha_max, holds, reason), ``excitation`` (per equation eigenvalues,
condition_number, rank, unexcited; ``unexcited``: list of {parameters: {name: weight},
eigenvalue, equation, text, physical}; ``timeline``: per equation {t, relative_eigenvalues}
over sliding windows, for plots of excitation over time), ``advice`` (inputs, command),
``cross_connection`` (verdict, slopes, intercepts, delta, window, pairs: with each pair's
slope, intercept, u, y), ``theorems_4_5`` (per equation the quantities, the condition,
A_S, and with a known truth ``series``: t, V_e, V_Delta, bound_V_e, bound_V_Delta, plus
bound_held and ``verdict``: held / violated / vacuous, all for eta linear in
lambda_min(Gamma); ``readings`` holds each reading of eta, Theorem 4's as printed too),
``theorems_1_3`` and ``summary``.  Each part has ``implements`` and ``window``
({t0, t1, T}).  ``docs/analysis.md`` explains every reading and decision.
"""

from .report import Analysis, analyze, analyze_stream, needed_signals, true_thetas
from .windows import AnalysisError

__all__ = ['Analysis', 'AnalysisError', 'analyze', 'analyze_stream', 'needed_signals',
           'true_thetas']
