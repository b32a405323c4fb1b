# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""The generated kernel: model expressions only, commented, path-free, compiled once per model."""

import shutil

import numpy as np

from tcs_identifier.core import identifier as identifier_module
from tcs_identifier.core import kernel
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.laws import LAWS
from tcs_identifier.core.models import find_model, load_model
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs


def test_source_does_not_depend_on_where_the_model_file_is(tmp_path):
    shipped = find_model('corrector')
    copy = tmp_path / 'elsewhere' / 'corrector.yaml'
    copy.parent.mkdir()
    shutil.copy(shipped, copy)
    step = LAWS['gradient'].step
    a = kernel.source(load_model(str(shipped)), step)
    b = kernel.source(load_model(str(copy)), step)
    assert a == b
    assert str(tmp_path) not in b and str(shipped.parent) not in a


def test_generated_lines_say_where_they_come_from():
    model = load_model('corrector')
    lines = kernel.model_functions(model)
    body = [ln for ln in lines if ln.startswith('    ') and ' = ' in ln]
    assert body and all('  # ' in ln for ln in body)
    # The regressor of eq (41) with the relay u = |x1| sign(x2) is named with its equation.
    assert any('equation 41, regressor of alphahat_pu' in ln and 'sign(x2)' in ln
               for ln in body)
    # The sample loop is not generated: it is the hand-written one, copied verbatim.
    src = kernel.source(model, LAWS['gradient'].step)
    assert src.count('def advance(') == 1
    assert 'for i in range(k_all):' in src


def test_set_gains_compiles_nothing_and_gains_are_data(monkeypatch):
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, v = simulate(plant, 30.0, 100.0)
    a = Identifier('tracking')
    b = Identifier('tracking')
    cols = [plant.signal_names.index(s) for s in a.signal_names]
    calls = []
    monkeypatch.setattr(identifier_module, 'compile_kernel',
                        lambda *args: calls.append(args))
    monkeypatch.setattr(kernel, 'source', lambda *args: calls.append(args))
    b.set_gains(chi={'36.1': 3.0}, gamma={'ahat_x': 10.0},
                law_options={'power_window': 5.0, 'warmup': 0.0})
    assert calls == [] and b._kernel is a._kernel
    a.run(t, v[:, cols])
    b.run(t, v[:, cols])
    assert np.max(np.abs(a.estimates - b.estimates)) > 1e-3
