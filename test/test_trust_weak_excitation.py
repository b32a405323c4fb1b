# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Poorly exciting inputs through tcs-simulate and tcs-identify: nothing far off is trusted.

Two cases where the shipped models once labelled a wrong estimate right (docs/models.md,
"Identifiability flag"):

- tracking, g = g1 = 1.5 sin(0.03 t): (36.2) has exact unexcited directions; ahat_theta has
  0.1 % of its squared length in them, so the old ``direction_tolerance`` 0.01 called it
  identifiable, and b_y = ahat_theta, which the law never moves there, looked settled 75 %
  off.  The tolerance is 1e-6 now;
- corrector, g = sin 2t: (40) is excited, but weakly in one direction; mu2 moved by 0.5 % per
  window while 7 % off.  Its equation's other estimates still move, and one equation's
  estimates are solved together: none of (40) is final while one of them moves.

Noise-free, 20 Hz (cheap); without the noise checks, which only add reasons.
"""


from cli_helpers import identify_json
import pytest

from tcs_identifier.cli import simulate

CASES = {
    'tracking_slow': ('tracking', 300, 'g={type: sine, amplitude: 1.5, omega: 0.03}',
                      'g1={type: sine, amplitude: 1.5, omega: 0.03}'),
    'corrector_sine': ('corrector', 1000, 'g={type: sine, amplitude: 1.0, omega: 2.0}'),
}


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    """Return {case: CSV path} simulated by tcs-simulate."""
    d = tmp_path_factory.mktemp('weak')
    out = {}
    for name, (system, duration, *specs) in CASES.items():
        path = d / ('%s.csv' % name)
        argv = [system, '-o', str(path), '--duration', str(duration), '--rate', '20',
                '--quiet']
        for spec in specs:
            argv += ['--input', spec]
        assert simulate.run(argv) == 0
        out[name] = path
    return out


def assert_nothing_far_off_trusted(res):
    far = {p: e for p, e in res['relative_errors'].items() if abs(e) > 0.05}
    assert far, 'the case must have estimates far off'
    assert not any(res['trusted'][p] for p in far), (far, res['trusted'])


def test_unexcited_share_is_not_identifiable(runs, capsys, tmp_path):
    res = identify_json(capsys, runs['tracking_slow'])
    assert_nothing_far_off_trusted(res)
    assert res['relative_errors']['b_y'] < -0.5
    assert not res['identifiable']['ahat_theta']
    assert res['reasons']['b_y'] == 'not excited (ahat_theta)'
    # the same model with the old tolerance calls ahat_theta identifiable: the case is real
    from tcs_identifier.core.models import load_model
    import yaml
    raw = dict(load_model('tracking').raw)
    raw['excitation'] = dict(raw['excitation'], direction_tolerance=0.01)
    model = tmp_path / 'tracking_tolerance_0.01.yaml'
    model.write_text(yaml.safe_dump(raw))
    old = identify_json(capsys, runs['tracking_slow'], '--model', model)
    assert old['identifiable']['ahat_theta']
    assert old['estimates'] == pytest.approx(res['estimates'], rel=1e-12)   # same run


def test_weak_direction_keeps_its_whole_equation_unsettled(runs, capsys):
    res = identify_json(capsys, runs['corrector_sine'])
    assert_nothing_far_off_trusted(res)
    err = res['relative_errors']
    assert abs(err['mu2']) > 0.05 and res['identifiable']['muhat_2']
    for p in ('alpha2', 'mu2', 'beta2'):
        # 'moving' first; the residual test (docs/trust.md) may see the same misfit.
        why = res['settled_reasons'][p]
        assert why[0] == 'moving' and set(why) <= {'moving', 'residual'}, (p, why)
        assert not res['trusted'][p], p
        assert res['reasons'][p].startswith('still moving'), res['reasons'][p]
    # (39) is unaffected: trusted and right
    for p in ('alpha1', 'beta1'):
        assert res['trusted'][p] and abs(err[p]) < 0.01, (p, err[p])


def test_live_settling_judges_an_equation_as_one():
    """identifier_node's test (two estimates a window apart) widens to the equation too."""
    import numpy as np
    from tcs_identifier.core.identifier import Identifier
    from tcs_identifier.core.summary import settled_between
    ident = Identifier('corrector')
    names = list(ident.parameter_names)
    then = np.array([-1.0, 3.5, -1.5, 2.5, 1.5, -0.5, -5.0, 5.0])
    now = then.copy()
    now[names.index('alphahat_2')] *= 1.05            # one estimate of (40) moves 5 %
    ok = settled_between(ident, now, then)
    assert not ok['mu2'] and not ok['beta2'] and not ok['muhat_2']
    assert ok['alpha1'] and ok['beta1'] and ok['alpha01'] and ok['beta0']
