# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Adaptation laws, one class per law, found by name in :data:`LAWS`.

The contract a law fulfils (options, state layout, step function) is in :mod:`.base`;
the paper's gradient law in :mod:`.gradient`.  Adding a law is one module with one
class decorated by :func:`register` (imported here, or announced through the
entry-point group ``tcs_identifier.laws``), plus its test and docs.
"""

from importlib.metadata import entry_points
from typing import List

from .base import choice, Law, LAWS, number, Option, parameter_options, real, register
from .gradient import GradientLaw
from .normalized_gradient import NormalizedGradientLaw
from .rls import RLSLaw

__all__ = ['choice', 'GradientLaw', 'Law', 'LAWS', 'load_plugins', 'NormalizedGradientLaw',
           'number', 'Option', 'parameter_options', 'real', 'register', 'RLSLaw']

_PLUGINS_LOADED: List[str] = []


def load_plugins() -> List[str]:
    """
    Load the laws announced in the entry-point group ``tcs_identifier.laws`` (once).

    Each entry point names a module or a law class; loading it registers the law.
    Returns the names of the entry points loaded.
    """
    if not _PLUGINS_LOADED:
        _PLUGINS_LOADED.append('')
        for ep in entry_points(group='tcs_identifier.laws'):
            try:
                ep.load()
            except Exception as exc:  # noqa: B902 - any failure of a foreign module
                raise ImportError("law plug-in '%s' (%s) failed to load: %s"
                                  % (ep.name, ep.value, exc)) from exc
            _PLUGINS_LOADED.append(ep.name)
    return [n for n in _PLUGINS_LOADED if n]


load_plugins()
