# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
tcs-model: generate an identification model from a declared system structure.

``tcs-model generate SYSTEM [-o MODEL.yaml]`` reads a system description
(docs/systems.md; a path, or a shipped name from ``config/systems``), derives the
noncanonical representation (17) of every element with the filters (35), and writes an
ordinary model file (docs/models.md) that ``tcs-identify --model MODEL.yaml`` and
``identifier_node`` load.  It prints which physical parameters the model recovers, and
which not and why.  ``tcs-model show SYSTEM`` prints that analysis only.  Both refuse,
with the same line, a description ``tcs-simulate`` refuses (a name taken by another
system, differentiating links in a loop, an unstable linear part:
:func:`..core.structure.registry.check`).
"""

import argparse
from pathlib import Path
import sys

from .common import CliError, run_main
from ..core.models import load_model
from ..core.structure.description import load_system
from ..core.structure.registry import check
from ..core.structure.representation import build
from ..core.structure.writer import model_dict, model_text, summary_lines
from ..data.atomic import atomic_path, check_outputs
from ..errors import TcsError

PROG = 'tcs-model'


def build_parser() -> argparse.ArgumentParser:
    """Return the argparse parser of tcs-model."""
    p = argparse.ArgumentParser(prog=PROG, description='Generate the identification model '
                                '(17) of a system described in YAML (docs/systems.md).')
    sub = p.add_subparsers(dest='command', required=True)
    g = sub.add_parser('generate', help='write the model file')
    g.add_argument('system', help='system description: a .yaml path or a shipped name')
    g.add_argument('-o', '--output', default='-', help="model file to write ('-' standard "
                   'output, the default)')
    g.add_argument('--force', action='store_true', help='overwrite an existing output file')
    s = sub.add_parser('show', help='print the model parameters and what they recover')
    s.add_argument('system', help='system description: a .yaml path or a shipped name')
    return p


def run(args) -> int:
    """Run one tcs-model command."""
    desc = load_system(args.system)
    check(desc, args.system)        # what tcs-simulate refuses (name, loops, stability)
    rep = build(desc)
    if args.command == 'show':
        print('\n'.join(summary_lines(rep)))
        return 0
    text = model_text(rep)
    try:                                 # the generated model must load as any model file
        load_model(model_dict(rep))
    except TcsError as exc:
        raise CliError('%s: the generated model does not load (check identification.law '
                       'and identification.excitation): %s' % (rep.system.source, exc)) from None
    if args.output == '-':
        sys.stdout.write(text)
        return 0
    out = Path(args.output)
    if Path(args.system).exists():
        check_outputs({'--output': out}, [args.system])
    if out.exists() and not args.force:
        raise CliError('%s exists; not overwriting (use --force)' % out)
    try:
        with atomic_path(out) as tmp:            # written aside, renamed when complete
            tmp.write_text(text, encoding='utf-8')
    except OSError as exc:
        raise CliError('%s: cannot write: %s' % (out, exc.strerror)) from None
    print('%s: wrote %s (%d equations, %d model parameters)'
          % (PROG, out, len(rep.equations), len(rep.theta)))
    print('\n'.join(summary_lines(rep)))
    return 0


def main(argv=None) -> int:
    """Entry point of ``tcs-model``."""
    return run_main(PROG, run, build_parser().parse_args(argv))


if __name__ == '__main__':
    sys.exit(main())
