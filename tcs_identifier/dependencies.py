# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Run-time dependencies that a feature needs: one line when one is missing, never a crash.

requirements.txt installs all of them; a package built from package.xml may lack the ones
whose rosdep key a buildfarm cannot resolve (rosbags, README "Supported versions"), and a
hand-made environment may lack any.  :func:`require` is called where a feature starts, so
the user reads ``the rls law needs scipy: pip install scipy`` instead of a numba fatal error.
"""

import importlib
from types import ModuleType

from .errors import TcsError

__all__ = ['MissingDependency', 'require']


class MissingDependency(TcsError):
    """A feature needs a Python package that is not installed (one line, exit status 2)."""


def require(module: str, feature: str, package: str = '') -> ModuleType:
    """
    Import ``module`` for ``feature`` or raise :class:`MissingDependency` saying how to get it.

    ``package`` is the name to pip-install (default: the module's top-level name).
    """
    try:
        return importlib.import_module(module)
    except ImportError:
        name = package or module.split('.')[0]
        raise MissingDependency('%s needs %s: pip install %s' % (feature, name, name)) from None
