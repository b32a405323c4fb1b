# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""The whitelist grammar of model expressions: what it accepts, what it refuses, and why."""

import numpy as np
import pytest

from tcs_identifier.core import expressions as ex

SIGNALS = ('x', 'y', 'g')
CONSTANTS = {'mu1': 1.5}


def parse(text, **kw):
    return ex.parse(text, "m.yaml: model 'm': regressor 'th'", SIGNALS, CONSTANTS, **kw)


def test_arithmetic_and_functions_evaluate_like_numpy():
    node = parse('-(x - 2*y) / g + abs(x) * sign(y) + sin(x) + exp(-y) + tanh(g) + sqrt(g)')
    v = {'x': np.array([0.3, -1.2]), 'y': np.array([-0.5, 2.0]), 'g': np.array([2.0, 4.0])}
    want = (-(v['x'] - 2 * v['y']) / v['g'] + np.abs(v['x']) * np.sign(v['y'])
            + np.sin(v['x']) + np.exp(-v['y']) + np.tanh(v['g']) + np.sqrt(v['g']))
    np.testing.assert_allclose(ex.evaluate_point(node, v), want, rtol=0, atol=1e-15)


def test_constants_are_folded_and_filters_read_their_pole():
    node = parse('filt(x - g, 2 * mu1)')
    assert isinstance(node, ex.Filter)
    assert node.mu == 3.0
    assert node.init_input is False


def test_dfilt_is_realised_without_differentiation():
    node = parse('dfilt(x, mu1)')
    # e - mu * filt0(e): a filter initialised at e(t0)/mu, no derivative anywhere.
    assert isinstance(node, ex.Binary) and node.op == '-'
    inner = ex.filters_in(node)
    assert len(inner) == 1 and inner[0].init_input and inner[0].mu == 1.5


def test_switching_arguments_are_found_for_signal_only_arguments():
    node = parse('abs(x) * sign(y - g) + sign(filt(x, 1))')
    keys = sorted(a.key for a in ex.switching_arguments(node))
    assert keys == ['(y - g)', 'x']


@pytest.mark.parametrize('text, token', [
    ('__import__("os")', '__import__'),
    ('x.real', 'x.real'),
    ('x ** 2', 'x ** 2'),
    ('open(x)', 'open'),
    ('z + 1', 'z'),
    ('filt(x)', 'filt'),
    ('filt(x, y)', 'y'),
    ('filt(x, -1)', '-1'),
    ('x + ', 'end of expression'),
    ('lambda: 1', 'lambda: 1'),
    ('"text"', '"text"'),
    ('x if y else g', 'x if y else g'),
    ('sign(x, y)', 'sign'),
])
def test_refused_expressions_name_file_model_and_token(text, token):
    with pytest.raises(ex.ExpressionError) as info:
        parse(text)
    msg = str(info.value)
    assert msg.startswith("m.yaml: model 'm': regressor 'th'")
    assert token in msg
    assert '\n' not in msg


def test_parameter_maps_may_not_use_filters_or_signals():
    with pytest.raises(ex.ExpressionError, match='not allowed here'):
        ex.parse('filt(a, 1)', 'where', (), {}, ('a',), allow_filters=False)
    with pytest.raises(ex.ExpressionError, match="unknown name .* at 'x'"):
        ex.parse('a + x', 'where', (), {}, ('a',), allow_filters=False)
    node = ex.parse('-b / a', 'where', (), {}, ('a', 'b'), allow_filters=False)
    assert ex.evaluate_scalar(node, {'a': 2.0, 'b': 5.0}) == -2.5
