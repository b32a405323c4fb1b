# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The package's error base class: one-line messages and declared fields.

Every error a user can fix (bad data, configuration, model, command line) derives from
:class:`TcsError`; commands print its message as one line (``cli.common.run_main``) and
nodes log it as one line.  A subclass declares the extra values it carries in ``fields``;
they are set from keyword arguments and read as attributes (never with getattr).
"""

from typing import Any, ClassVar, Tuple

__all__ = ['TcsError']


class TcsError(Exception):
    """A problem the user can fix; the message is folded onto one line."""

    #: Names of the attributes this error carries (set from keyword arguments).
    fields: ClassVar[Tuple[str, ...]] = ()

    def __init__(self, message: object = '', **values: Any) -> None:
        """Store the one-line message and the declared fields (None when not given)."""
        unknown = sorted(set(values) - set(self.fields))
        if unknown:
            raise TypeError('%s has no field %s (fields: %s)' % (
                type(self).__name__, ', '.join(unknown), ', '.join(self.fields) or 'none'))
        super().__init__(' '.join(str(message).split()))
        for name in self.fields:
            setattr(self, name, values.get(name))
