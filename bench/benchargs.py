# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Command-line options shared by the bench scripts (not a test).

A bench script declares its numeric options as a table of (flag, default, help) rows;
:func:`parser` turns the table into an :class:`argparse.ArgumentParser` whose description
is the first paragraph of the script's docstring, each option typed like its default and
its help ending in the default.  Used by bench_nodes.py and soak.py.
"""

import argparse
from typing import Iterable, Tuple, Union

Number = Union[int, float]
Row = Tuple[str, Number, str]


def parser(doc: str, numbers: Iterable[Row] = ()) -> argparse.ArgumentParser:
    """Return a parser described by ``doc``'s first paragraph with the ``numbers`` options."""
    p = argparse.ArgumentParser(description=doc.strip().split('\n\n')[0])
    for flag, default, text in numbers:
        p.add_argument(flag, type=type(default), default=default,
                       help='%s (default %g)' % (text, default))
    return p
