# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The graded excitation scale (core/identifiability.py; docs/models.md "The excitation scale").

excited / weakly excited / not excited per parameter, from the relative eigenvalue of the
windowed Gram matrix, the window and the data seen since the filters started; information
for the user: the trust rule does not change with it.
"""


from cli_helpers import identify_json
import numpy as np
import pytest

from tcs_identifier.cli import simulate
from tcs_identifier.cli.table import format_result
from tcs_identifier.core.identifiability import assess, EPS, LEVELS, weak_threshold
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.plants import make_plant
from tcs_identifier.core.presets import inputs

NAMES = ('a', 'b', 'c')


def _gram(rho: float) -> np.ndarray:
    """Gram matrix: a excited, b and c nearly collinear: b - c at relative eigenvalue rho."""
    d = 2 * rho / (1 + rho)           # eigenvalues 1, d, 2 - d: d / (2 - d) = rho
    scale = np.diag([1.0, 2.0, 3.0])    # regressors of different size: scaled away
    return scale @ np.array([[1.0, 0, 0], [0, 1.0, 1 - d], [0, 1 - d, 1.0]]) @ scale


def test_levels_follow_the_relative_eigenvalue_and_the_data_seen():
    g = _gram(5e-5)
    # within the first window nothing below the threshold counts as weakly excited
    early = assess(g, NAMES, 1e-4, 1e-6, 50.0, seen=50.0, samples=5000)
    assert early.weak_threshold == pytest.approx(1e-4)
    assert early.levels == {'a': 'excited', 'b': 'not excited', 'c': 'not excited'}
    # rho * seen >= threshold * window: after 100 s the direction at 5e-5 is weakly excited
    assert assess(g, NAMES, 1e-4, 1e-6, 50.0, 99.0, 5000).levels['c'] == 'not excited'
    late = assess(g, NAMES, 1e-4, 1e-6, 50.0, 101.0, 5000)
    assert late.levels['c'] == late.levels['b'] == 'weakly excited'
    assert late.identifiable['c'] is False and late.levels['a'] == 'excited'
    assert late.weak_threshold == pytest.approx(1e-4 * 50.0 / 101.0)
    # a direction at rounding level stays not excited however long the run
    rounding = assess(_gram(1e-14), NAMES, 1e-4, 1e-6, 50.0, 1e12, 5000)
    assert rounding.weak_threshold == pytest.approx(3 * 5000 * EPS)
    assert rounding.levels['c'] == 'not excited'
    # excited is exactly the identifiability flag of the trust rule
    for idf in (early, late, rounding):
        assert all((idf.levels[p] == 'excited') == idf.identifiable[p] for p in NAMES)
    assert weak_threshold(1e-4, 50.0, None, 100, 3) is None
    assert assess(g, NAMES, 1e-4, 1e-6, 50.0).levels['c'] == 'not excited'   # nothing seen
    assert LEVELS == ('not excited', 'weakly excited', 'excited')


@pytest.fixture(scope='module')
def paper_runs(tmp_path_factory):
    """Return {system: CSV}: the paper's inputs, corrector 1000 s and tracking 300 s, 100 Hz."""
    assert inputs('corrector', 'paper') is None and inputs('tracking', 'paper') is None
    d = tmp_path_factory.mktemp('scale')
    out = {}
    for system, duration in (('corrector', 1000), ('tracking', 300)):
        path = d / ('%s_paper.csv' % system)
        # no --input: tcs-simulate's default inputs are the paper's (docs/signals_and_plants.md)
        argv = [system, '-o', str(path), '--duration', str(duration), '--rate', '100',
                '--quiet']
        assert simulate.run(argv) == 0
        out[system] = path
    return out


def test_corrector_41_with_the_paper_input_reads_weakly_excited(paper_runs, capsys):
    # Issue 23: (41) was red "not identifiable" for the whole run while alpha01, alpha02,
    # beta0 converge (-3 %, -7.5 %, -10 % at 1000 s); its smallest relative eigenvalue is
    # 5.4e-5 against the threshold 1e-4.
    res = identify_json(capsys, paper_runs['corrector'])
    exc = res['excitation']
    assert 1e-5 < exc['min_relative_eigenvalue'] < exc['threshold']
    assert exc['seen'] == pytest.approx(1000.0, abs=0.1)
    assert exc['weak_threshold'] == pytest.approx(exc['threshold'] * exc['window'] / 1000.0,
                                                  rel=1e-3)
    level = res['excitation_level']
    for p in ('alphahat_01', 'alphahat_px6', 'alphahat_pu', 'alpha01', 'alpha02', 'beta0'):
        assert level[p] == 'weakly excited', p
        assert res['trusted'][p] is False       # the trust rule is unchanged
    for p in ('alphahat_1', 'betahat_1', 'alpha1', 'beta1'):
        assert level[p] == 'excited' and res['identifiable'].get(p, True)
    for p in ('alpha01', 'alpha02', 'beta0'):
        assert -0.15 < res['relative_errors'][p] < 0          # converging, not yet there
    text = format_result(res)
    assert 'alpha01    ' in text and 'NO (weak)' in text
    assert 'WEAKLY EXCITED among them: alphahat_01, alphahat_px6, alphahat_pu' in text


def test_tracking_36_2_with_the_paper_input_reads_not_excited(paper_runs, capsys):
    res = identify_json(capsys, paper_runs['tracking'])
    level = res['excitation_level']
    assert res['excitation']['min_relative_eigenvalue'] < 1e-12
    for p in ('ahat_y', 'ahat_py', 'ahat_theta', 'ahat_upsilon', 'a_y', 'b_y', 'k'):
        assert level[p] == 'not excited', p
    assert level['ahat_x'] == level['a_x'] == 'excited'
    assert 'WEAKLY EXCITED' not in format_result(res)


def test_levels_restart_with_the_filters():
    # after a gap the filters restart: the data seen count from there (weakly excited
    # needs a further threshold/rho windows)
    plant = make_plant('corrector')      # the paper's input
    from tcs_identifier.core.plants import simulate as run
    t, v = run(plant, 300.0, 50.0)
    ident = Identifier('corrector')
    values = v[:, [plant.signal_names.index(s) for s in ident.signal_names]]
    ident.run(t, values)
    assert ident.identifiability().seen == pytest.approx(300.0)
    ident.restart()
    ident.run(t[:100] + 400.0, values[:100])
    assert ident.identifiability().seen == pytest.approx(t[99])
    state = ident.export_state()
    other = Identifier('corrector')
    other.restore_state(state)
    assert other.segment_start == ident.segment_start
