# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Property-based tests (hypothesis): generated input never breaks the documented contract.

* the expression grammar raises nothing but ExpressionError, quickly, on any text made
  of its own tokens and a few hostile ones;
* the YAML loader raises nothing but YamlError, quickly, on any text of YAML's
  punctuation, anchors, aliases and numbers;
* a sample stream with any stamps (repeats, steps back, pauses, jumps) and any values
  (NaN, Inf, huge, tiny) never raises anything but SampleError, and never reports a
  non-finite estimate as trusted.
"""

import math
import time

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np

from tcs_identifier.core import expressions as ex
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.safeyaml import load_yaml, YamlError
from tcs_identifier.core.session import Session
from tcs_identifier.core.summary import summarize

FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

TOKENS = ['x', 'y', 'g', 'mu', '1', '0', '2.5', '1e308', '-', '+', '*', '/', '(', ')', ',',
          'abs', 'sign', 'filt', 'dfilt', 'exp', 'sin', '**', '__import__', 'lambda', '"s"',
          '[', ']', ' ', '.', 'x.y', 'if', 'True', '@', '%', ':=', '1j']


@FAST
@given(st.lists(st.sampled_from(TOKENS), max_size=40).map(''.join))
def test_expression_grammar_raises_only_expression_error(text):
    start = time.monotonic()
    try:
        node = ex.parse(text, 'm: regressor', ['x', 'y', 'g'], {'mu': 1.5})
    except ex.ExpressionError as exc:
        assert '\n' not in str(exc)
    else:
        assert isinstance(node, ex.Node)
    assert time.monotonic() - start < 1.0


YAML_TOKENS = ['a', 'b', ':', ' ', '\n', '  ', '-', '[', ']', '{', '}', ',', '&x', '*x', '&y',
               '*y', '<<', '1e1', '1e300', '.5', '0x1F', '~', 'null', '!!str', '!!python/name:x',
               '"', "'", '#', '|', '>', '?', '%YAML 1.1', '---', '...', '\t', '\x00', '\xe9']


@FAST
@given(st.lists(st.sampled_from(YAML_TOKENS), max_size=60).map(''.join))
def test_yaml_loader_raises_only_yaml_error(text):
    start = time.monotonic()
    try:
        load_yaml(text, 'f.yaml')
    except YamlError as exc:
        assert '\n' not in str(exc)
    assert time.monotonic() - start < 1.0


_IDENT = {}
VALUES = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                   st.sampled_from([0.0, 1.0, -1.0, 1e308, -1e308, 1e-308, 1e12]))
STEPS = st.one_of(st.sampled_from([0.01, 0.01, 0.01, 0.0, -0.01, -5.0, 0.05, 0.5, 3600.0]),
                  st.floats(min_value=-10.0, max_value=1e6), st.just(math.nan))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(STEPS, st.lists(VALUES, min_size=5, max_size=5)), min_size=1,
                max_size=60))
def test_sample_stream_never_breaks_or_trusts_a_non_finite_value(samples):
    ident = _IDENT.setdefault('tracking', Identifier('tracking'))
    session = Session(ident)
    session.clear()
    session.guard.check_every = 1
    t = 0.0
    for dt, vals in samples:
        t = t + dt if math.isfinite(dt) else dt
        stamp = int(t * 1e9) if math.isfinite(t) and abs(t) < 9e9 else 0
        session.feed(stamp, vals)
    res = summarize(ident, None, None, guard=session.guard)
    values = dict(res['estimates'], **res['parameters'])
    for name, ok in res['trusted'].items():
        if ok:
            assert values[name] is not None and np.isfinite(values[name])
        else:
            assert res['reasons'][name]
