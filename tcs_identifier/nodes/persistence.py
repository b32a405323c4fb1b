# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
identifier_node's ``~/save`` service and ``initial_estimates`` parameter (core/persist.py).

``~/save`` (std_srvs/Trigger) writes the current estimates, physical parameters, gains,
model and state to ``save_path``; a node started with ``initial_estimates`` set to such a
file resumes from it (with its state unless ``initial_estimates_state`` is false).

``save_path`` is fixed at start (read-only): no participant on the domain can aim
``~/save`` at another file.  The file is checked at start and at every save by
:func:`~tcs_identifier.core.persist.check_save_target` (never a symbolic link, a device, a
FIFO or a folder; never a file that is not an earlier save): a bad one stops the start with
a one-line error naming ``save_path``, and a save refused later answers ``success: false``
with the reason, the file untouched (docs/security.md).
"""

import os
from pathlib import Path

from tcs_identifier.core.persist import check_save_target, load, PersistError, resume, save
from tcs_identifier.nodes.params import ConfigError, ParamSpec

__all__ = ['PERSISTENCE', 'default_save_path', 'resume_from', 'save_target', 'Saver']

PERSISTENCE = (
    ParamSpec('save_path', '',
              "File ~/save writes (YAML, usable as initial_estimates); '' = "
              '$ROS_HOME/tcs_identifier/<node name>.yaml ($ROS_HOME defaults to ~/.ros). '
              'Fixed at start; never a symbolic link, device, FIFO or a file that is not an '
              'earlier save.', read_only=True),
    ParamSpec('initial_estimates', '',
              'Saved-estimates file to start from (written by ~/save or tcs-identify --save); '
              "'' = the model file's initial values.", read_only=True),
    ParamSpec('initial_estimates_state', True,
              'Also restore the saved filter, observer and law state (the identification '
              'continues exactly); false = the saved estimates only, all else afresh.',
              read_only=True),
)


def default_save_path(node_name: str) -> Path:
    """Return $ROS_HOME/tcs_identifier/<node_name>.yaml (ROS_HOME: ~/.ros by default)."""
    home = os.environ.get('ROS_HOME') or os.path.join('~', '.ros')
    return Path(home).expanduser() / 'tcs_identifier' / ('%s.yaml' % node_name)


def resume_from(node, session, values) -> None:
    """Apply ``initial_estimates`` (if set) to ``session``; ConfigError naming the file."""
    path = str(values['initial_estimates'])
    if not path:
        return
    try:
        data = load(path)
        warnings = resume(session, data, bool(values['initial_estimates_state']),
                          "initial_estimates '%s'" % path)
    except PersistError as exc:
        raise ConfigError('parameter %r: %s' % ('initial_estimates', exc)) from None
    except Exception as exc:  # noqa: B902 - any other failure to read it: one line too
        raise ConfigError("parameter 'initial_estimates': cannot load '%s': %s (%s)"
                          % (path, ' '.join(str(exc).split()) or 'unreadable',
                             type(exc).__name__)) from None
    for line in warnings:
        node.get_logger().warning(line)
    node.get_logger().info('resumed from %s: %d samples, estimates %s%s' % (
        path, int(data.get('samples') or 0),
        ', '.join('%s=%.6g' % kv for kv in session.identifier.estimates_dict().items()),
        '' if values['initial_estimates_state'] and not warnings else ' (state afresh)'))


def save_target(node, values) -> str:
    """
    Return the file ``~/save`` writes (``save_path`` or the default), checked now.

    ConfigError naming ``save_path`` if it is a symbolic link, a device, a FIFO, a folder
    or an existing file that is not a save; a folder that does not exist yet is made at
    the first save.
    """
    path = str(values['save_path']) or str(default_save_path(node.get_name()))
    if Path(path).expanduser().parent.is_dir():
        try:
            check_save_target(path)
        except PersistError as exc:
            raise ConfigError('parameter %r: %s' % ('save_path', exc)) from None
    return path


class Saver:
    """The ``~/save`` handler: write the session to the file fixed at start."""

    def __init__(self, node, session_of, path: str) -> None:
        """``session_of()`` returns the node's current session; ``path``: :func:`save_target`."""
        self._node = node
        self._session_of = session_of
        self.path = path

    def __call__(self, request, response):
        """Write the file; the response says where, or why not (the file then untouched)."""
        path = self.path
        try:
            Path(path).expanduser().parent.mkdir(parents=True, exist_ok=True)
            data = save(path, self._session_of())
        except (OSError, PersistError) as exc:
            response.success = False
            response.message = 'cannot save to %s: %s' % (path, exc)
            self._node.get_logger().error(response.message)
            return response
        response.success = True
        response.message = ('saved %d samples of model %s to %s'
                            % (data['samples'], data['model'], path))
        self._node.get_logger().info(response.message)
        return response
