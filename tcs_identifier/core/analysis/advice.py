# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Excitation advice: an input that would excite the directions the data leave unexcited.

A linear system driven by one sinusoid excites two directions of any regressor vector
(its in-phase and quadrature parts), so an equation with n parameters needs at least
ceil(n / 2) distinct frequencies in the inputs that reach it; one more is added as a
margin.  Inputs of different channels get different frequencies (identical inputs act as
one, as the paper's g = g1 does).  The frequencies are log-spaced over the band the
identification system resolves: from 0.1 times its slowest pole (filter poles mu of (35)
and observer gains chi) but at least three periods per analysis window, up to 3 times its
fastest pole; neighbours differ by a factor >= 1.3 (close frequencies beat and make short
windows look unexcited).  Each input keeps its present RMS (amplitude split over its
components), so the plant is driven no harder than it was.  The result is a
``tcs-simulate --input`` / plant_node ``inputs`` spec to paste.
"""

import json
import math
from typing import Dict, Sequence

import numpy as np

IMPLEMENTS = ('excitation advice: ceil(n/2) + 1 distinct frequencies per input for the '
              'largest under-excited equation (n parameters), log-spaced over the band of '
              'the filter poles and observer gains, different per channel')
MIN_RATIO = 1.3


def frequencies(count: int, lo: float, hi: float) -> np.ndarray:
    """``count`` log-spaced frequencies in [lo, hi], neighbours at least MIN_RATIO apart."""
    if count <= 1:
        return np.array([math.sqrt(lo * hi)])
    hi = max(hi, lo * MIN_RATIO ** (count - 1))
    return np.geomspace(lo, hi, count)


def _round(x: float) -> float:
    return float('%.3g' % x)


def advise(model, under: Dict[str, int], rms: Dict[str, float], window: float) -> dict:
    """
    Build the ``advice`` part.

    ``under`` maps each under-excited equation to its parameter count, ``rms`` the model
    inputs (``structures.inputs``) to their RMS over the span.
    """
    out = {'implements': IMPLEMENTS, 'needed': bool(under), 'equations': sorted(under),
           'inputs': None, 'command': None, 'reason': None}
    if not under:
        out['reason'] = 'every equation is excited in every direction: no change needed'
        return out
    inputs: Sequence[str] = model.structures.inputs if model.structures else ()
    if not inputs:
        out['reason'] = ('the model file declares no structures.inputs: the advice needs '
                         'to know which signals are the inputs g_i (docs/models.md)')
        return out
    n_max = max(under.values())
    per_input = int(math.ceil(n_max / 2.0)) + 1
    poles = [f.mu for f in model.filters] + [e.chi for e in model.equations]
    lo = max(0.1 * min(poles), 2 * math.pi * 3 / window)
    hi = max(3 * max(poles), lo * MIN_RATIO)
    omegas = frequencies(per_input * len(inputs), lo, hi)
    specs = {}
    for j, name in enumerate(inputs):
        mine = omegas[j::len(inputs)]
        level = rms.get(name) or 0.0
        amp = (level if level > 0 else 1.0) * math.sqrt(2.0 / len(mine))
        specs[name] = {'type': 'multisine',
                       'components': [{'amplitude': _round(amp), 'omega': _round(w)}
                                      for w in mine]}
    out['inputs'] = specs
    out['frequencies_per_input'] = per_input
    out['band'] = [_round(lo), _round(hi)]
    out['command'] = ' '.join("--input '%s=%s'" % (k, json.dumps(v, separators=(',', ':')))
                              for k, v in specs.items())
    out['text'] = ('%s under-excited (%d parameters): give each input %d frequencies, '
                   'different per channel, in %.3g..%.3g rad/s, e.g. tcs-simulate %s ... %s'
                   % (', '.join(sorted(under)), n_max, per_input, lo, hi,
                      model.system, out['command']))
    return out
