"""
Named input presets for the paper's systems: the paper's own inputs and rich ones.

``paper`` is section 3's input (Example 1: g = g1 = 1.5 sin(0.1 pi t); Example 2:
g = sin(0.05 pi t)); with it the tracking model (36.2) is not identifiable.  ``rich`` has
several frequencies per channel and g1 != g (method notes: all four (36.2) parameters
reach 1 % in 30-40 s), and a few sines for the corrector.  Used by ``tcs-demo``, the
shipped bags and the tests, so they all mean the same signals.
"""

from typing import Dict, Optional


def multisine(*components, phase: float = 0.0) -> dict:
    """Return a multisine spec from (amplitude, omega) pairs."""
    return {'type': 'multisine',
            'components': [{'amplitude': float(a), 'omega': float(w), 'phase': phase}
                           for a, w in components]}


PRESETS: Dict[str, Dict[str, Optional[dict]]] = {
    'tracking': {
        'paper': None,     # the plant's defaults: g = g1 = 1.5 sin(0.1 pi t)
        'rich': {'g': multisine((1.0, 0.2), (1.0, 0.9), (1.0, 5.0)),
                 'g1': multisine((1.0, 7.0), (1.0, 7.7))},
    },
    'corrector': {
        'paper': None,     # g = sin(0.05 pi t)
        'rich': {'g': multisine((1.0, 0.3), (0.6, 1.1), (0.4, 2.9))},
    },
}


def inputs(system: str, preset: str) -> Optional[dict]:
    """Return the input specs of a preset (None: the plant's defaults, the paper's input)."""
    try:
        return PRESETS[system][preset]
    except KeyError:
        raise KeyError('no input preset %r for system %r (presets: %s)' % (
            preset, system, ', '.join(sorted(PRESETS.get(system, {}))) or 'none')) from None
