# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Named input presets for the paper's systems: the paper's own inputs and rich ones.

``paper`` is section 3's input (Example 1: g = g1 = 1.5 sin(0.1 pi t); Example 2:
g = sin(0.05 pi t)); with it the tracking model (36.2) is not identifiable.  ``rich`` has
several frequencies per channel and g1 != g (method notes: all four (36.2) parameters
reach 1 % in 30-40 s), and a few sines for the corrector.  Used by ``tcs-demo``, the
shipped bags and the tests, so they all mean the same signals.  The presets themselves
are facts of each system in the registry (:mod:`.systems`).
"""

from typing import Dict, Optional

from .systems import multisine, SYSTEMS

__all__ = ['PRESETS', 'inputs', 'multisine']

#: The presets of every system that has some, by system and preset name.
PRESETS: Dict[str, Dict[str, Optional[dict]]] = {
    name: dict(s.presets) for name, s in SYSTEMS.items() if s.presets}


def inputs(system: str, preset: str) -> Optional[dict]:
    """Return the input specs of a preset (None: the plant's defaults, the paper's input)."""
    if system not in SYSTEMS:
        raise KeyError('no input preset %r for system %r (presets: none)' % (preset, system))
    return SYSTEMS[system].preset(preset)
