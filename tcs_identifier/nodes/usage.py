# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The ``--help`` text of the node executables, from their ParamSpec tables.

``plant_node --help`` (or ``-h``, before any ``--ros-args``) prints the usage line, what
the node does and every parameter with its type, default, range, whether it can change at
run time, and its description, then exits 0 without starting rclpy or creating a file
(:func:`tcs_identifier.nodes.runtime.run_node`).
"""

import textwrap
from typing import Iterable, Sequence, Tuple

from tcs_identifier.nodes.params import ParamSpec

__all__ = ['usage']

_WIDTH = 92


def _spec_line(spec: ParamSpec) -> str:
    facts = ['%s' % spec.type_name, 'default %r' % (spec.default,)]
    if spec.limits is not None and not isinstance(spec.default, bool):
        facts.append('range %g ... %g' % spec.limits)
    if spec.constraints:
        facts.append(spec.constraints)
    facts.append('read-only' if spec.read_only else 'settable at run time')
    return '  %s (%s)' % (spec.name, ', '.join(facts))


def usage(executable: str, summary: str,
          groups: Iterable[Tuple[str, Sequence[ParamSpec]]]) -> str:
    """Return the help text: usage line, ``summary``'s first line, the (title, specs) groups."""
    lines = ['usage: %s [-h] [--ros-args [-p NAME:=VALUE] [--params-file FILE] '
             '[-r FROM:=TO] [-r __node:=NAME] [-r __ns:=/NS] [--log-level LEVEL]]'
             % executable, '']
    lines += textwrap.wrap(summary.strip().splitlines()[0], _WIDTH)
    lines += ['', 'ROS parameters (-p NAME:=VALUE or a --params-file section keyed '
              '/**/%s:; docs/nodes.md):' % executable]
    for title, specs in groups:
        if title:
            lines += ['', title + ':']
        for spec in specs:
            lines.append(_spec_line(spec))
            lines += textwrap.wrap(' '.join(spec.description.split()), _WIDTH,
                                   initial_indent='      ', subsequent_indent='      ')
    return '\n'.join(lines)
