# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Saved estimates: a YAML file to resume identification after a restart.

:func:`snapshot` turns a :class:`~tcs_identifier.core.session.Session` into a plain
mapping, :func:`save` writes it (atomically), :func:`load` reads and checks one, and
:func:`resume` applies one to a session.  :func:`check_save_target` is the one guard of
every save (``tcs-identify --save``, identifier_node's ``~/save``): never a symbolic link,
a device, a FIFO or a folder (:func:`~tcs_identifier.data.atomic.check_target`), and never
an existing file that does not start with :data:`HEADER` (not a save of this package).
The file holds:

- ``model``, ``system``, ``law`` (type and options), ``chi``, ``gamma``, ``constants``:
  what the estimates were made with (a resume with other values warns, see :func:`resume`);
- ``estimates`` (thetahat by model parameter), ``physical`` (the model file's physical
  parameters), ``uncertainty`` and ``physical_uncertainty`` (standard deviations per
  model and physical parameter from the law's covariance, :mod:`.uncertainty`: the RLS
  law gives them once it can; null for the gradient laws, which keep no covariance),
  ``identifiable`` and ``min_eigenvalue`` (the excitation check at saving time),
  ``samples``;
- ``state``: the whole per-sample state (filters p of eq 35, zhat, the law's own state,
  the excitation window), the time origin and the last stamp.

**Resume**: with ``state`` (the default) the identifier continues exactly where it was
saved: the same stream continued gives the same estimates as an uninterrupted run, bit
for bit (test/test_persist.py).  Without it (``use_state=False``, or a file edited by
hand to keep ``estimates`` only) the estimates start from the saved values but filters,
observer and law state start afresh at the first sample, as after ``~/reset``: the
estimates then differ from an uninterrupted run by a transient that decays with the
observer and filter time constants (docs/nodes.md, "Saving and resuming").  No rclpy.
"""

import math
import os
from pathlib import Path
from typing import Any, Dict, List, Optional

import yaml

from .safeyaml import load_yaml_file, YamlError
from .session import Session
from ..data.atomic import atomic_path, check_target, OutputPathError
from ..errors import TcsError

__all__ = ['check_save_target', 'FORMAT', 'FORMATS', 'HEADER', 'load', 'PersistError', 'resume',
           'save', 'snapshot']

#: The ``format`` key of a saved file.
FORMAT = 'tcs_identifier estimates 1'
#: The formats :func:`load` reads.
FORMATS = (FORMAT,)
#: The first line of every saved file: a save replaces only a file that starts with it.
HEADER = '# tcs_identifier saved estimates (docs/nodes.md, "Saving and resuming")'
_MARK = HEADER.split(' (')[0]


class PersistError(TcsError, ValueError):
    """A saved-estimates file that cannot be used; the one-line message says why."""


def snapshot(session: Session) -> Dict[str, Any]:
    """Return the session's estimates, settings and state as plain YAML-able values."""
    ident = session.identifier
    model = ident.model
    check = ident.identifiability()
    gate = session.gate
    std_theta, std_physical = ident.standard_deviations()
    return {
        'format': FORMAT,
        'model': model.name,
        'system': model.system,
        'law': {k: _plain(v) for k, v in ident.law_options.items()},
        'chi': dict(zip(ident.output_names, map(float, ident.chi))),
        'gamma': dict(zip(ident.parameter_names, map(float, ident.gamma))),
        'constants': {k: float(v) for k, v in model.constants.items()},
        'estimates': ident.estimates_dict(),
        'physical': {k: _finite_or_none(v) for k, v in ident.physical_dict().items()},
        'uncertainty': _stds(ident.parameter_names, std_theta),
        'physical_uncertainty': _stds(ident.physical_names, std_physical),
        'identifiable': {k: bool(v) for k, v in check.identifiable.items()},
        'min_eigenvalue': float(check.min_eigenvalue),
        'samples': int(ident.samples),
        'state': dict(ident.export_state(), origin_ns=session.origin_ns,
                      last_t=gate.last_t),
    }


def check_save_target(path: str, probe: bool = False) -> Path:
    """
    Return the path a save may write; PersistError (one line) if it must not be written.

    Refused: a symbolic link, a folder, a device, a FIFO, a socket, a missing folder (and
    with ``probe`` a folder that cannot be written), and an existing file whose first line
    is not :data:`HEADER`'s mark: a save replaces only an earlier save.
    """
    target = Path(path).expanduser()
    try:
        check_target(target, probe=probe)
    except OutputPathError as exc:
        raise PersistError(str(exc)) from None
    if os.path.lexists(target) and not _is_save(target):
        raise PersistError('%s exists and is not a saved-estimates file (its first line is '
                           "not '%s'); not replacing it: remove it or choose another path"
                           % (path, _MARK))
    return target


def _is_save(target: Path) -> bool:
    """Return True if the regular file ``target`` starts with the mark of a save."""
    flags = os.O_RDONLY | getattr(os, 'O_NOFOLLOW', 0) | getattr(os, 'O_NONBLOCK', 0)
    try:
        fd = os.open(target, flags)
    except OSError:
        return False
    with os.fdopen(fd, 'rb') as f:
        return f.read(len(_MARK)) == _MARK.encode()


def save(path: str, session: Session) -> Dict[str, Any]:
    """
    Write :func:`snapshot` to ``path`` after :func:`check_save_target`.

    Written to a temporary file in the same folder and renamed (never half written); a
    refused or failing save leaves ``path`` as it was and raises PersistError (one line).
    """
    data = snapshot(session)
    target = check_save_target(path)
    text = HEADER + '\n' + yaml.safe_dump(data, sort_keys=False, width=99)
    try:
        with atomic_path(target) as tmp:
            tmp.write_text(text, encoding='utf-8')
            check_save_target(path)         # again, just before the rename
    except OutputPathError as exc:
        raise PersistError(str(exc)) from None
    except OSError as exc:
        raise PersistError('%s: cannot write: %s' % (path, exc.strerror or exc)) from None
    return data


def load(path: str) -> Dict[str, Any]:
    """
    Read a saved-estimates file; PersistError (one line) if it is not one.

    Read through the one YAML loader (:mod:`.safeyaml`: UTF-8, sizes, duplicate keys).
    A ``format`` other than :data:`FORMATS` is refused, naming the one found; a file
    without ``format`` (written by hand, estimates only) is read as the current one.
    """
    try:
        data = load_yaml_file(Path(path).expanduser())
    except YamlError as exc:
        raise PersistError('%s: %s' % (path, exc.problem)) from None
    if not isinstance(data, dict) or not isinstance(data.get('estimates'), dict):
        raise PersistError('%s: not a saved-estimates file (no estimates: mapping)' % path)
    found = data.get('format', FORMAT)
    if found not in FORMATS:
        raise PersistError('%s: format %r is not supported (supported: %s)'
                           % (path, found, ', '.join(repr(f) for f in FORMATS)))
    return data


def resume(session: Session, data: Dict[str, Any], use_state: bool = True,
           where: str = 'initial_estimates') -> List[str]:
    """
    Start ``session`` from saved ``data``; return warnings (settings that differ).

    PersistError if the file is for another model or names unknown parameters.  The
    state is restored only when ``use_state`` and the law, gains and constants match
    (else the estimates alone, with a warning saying so).
    """
    ident = session.identifier
    model = ident.model
    if data.get('model') not in (None, model.name):
        raise PersistError('%s: saved for model %s, this identifier runs model %s'
                           % (where, data.get('model'), model.name))
    try:
        ident.set_initial({k: float(v) for k, v in data['estimates'].items()})
    except (TypeError, ValueError) as exc:
        raise PersistError('%s: %s' % (where, exc)) from None
    current = snapshot(session)
    differ = [k for k in ('law', 'chi', 'gamma', 'constants')
              if k in data and data[k] != current[k]]
    warnings = []
    state = data.get('state') if use_state else None
    if state and differ:
        warnings.append('%s: %s differ from the saved ones: estimates resumed, filter and '
                        'law state start afresh' % (where, ', '.join(differ)))
        state = None
    if state:
        try:
            ident.restore_state(state)
        except (KeyError, TypeError, ValueError) as exc:
            raise PersistError('%s: state: %s' % (where, exc)) from None
        session.origin_ns = state.get('origin_ns')
        session.gate.last_t = state.get('last_t')
    return warnings


def _stds(names, values) -> Dict[str, Optional[float]]:
    """Return standard deviations by name (None for all when the law gives none)."""
    if values is None:
        return dict.fromkeys(names)
    return {k: _finite_or_none(float(v)) for k, v in zip(names, values)}


def _plain(value: Any) -> Any:
    if isinstance(value, float):
        return float(value)
    return value


def _finite_or_none(value: float) -> Optional[float]:
    return float(value) if math.isfinite(value) else None
