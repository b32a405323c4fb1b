# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Find a named YAML file (a shipped model or system description) or take a path as given."""

import os
from pathlib import Path
from typing import List, Sequence, Type


def names_in(folders: Sequence[Path]) -> List[str]:
    """Return the names (file stems) of the ``*.yaml`` files in the folders, sorted."""
    return sorted({f.stem for d in folders if d.is_dir() for f in d.glob('*.yaml')})


def find_named(name_or_path: str, folders: Sequence[Path], kind: str,
               error: Type[Exception]) -> Path:
    """
    Resolve ``name_or_path``: an existing path (or one ending in .yaml/.yml), else a name.

    A name is looked up as ``<name>.yaml`` in ``folders``, in order.  ``error`` is raised
    with a one-line message naming the shipped ``kind`` files when nothing is found.
    """
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') or os.sep in str(name_or_path) or p.exists():
        if not p.is_file():
            raise error('%s: %s file not found' % (name_or_path, kind))
        return p
    for d in folders:
        cand = d / ('%s.yaml' % name_or_path)
        if cand.is_file():
            return cand
    raise error("unknown %s '%s' (shipped %ss: %s; or give a path to a .yaml file)"
                % (kind, name_or_path, kind, ', '.join(names_in(folders)) or 'none found'))


def read_yaml(path: Path, where: str, error: Type[Exception]) -> object:
    """Parse a YAML file with the safe loader (core/safeyaml.py); ``error`` with one line."""
    from .safeyaml import load_yaml_file, YamlError
    try:
        return load_yaml_file(path)
    except YamlError as exc:
        raise error('%s: %s' % (where, exc.problem)) from None
