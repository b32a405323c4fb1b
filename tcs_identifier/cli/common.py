# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Shared pieces of the command-line tools: one-line errors, KEY=VALUE options, progress.

Every command (``tcs-identify``, ``tcs-simulate``, ``tcs-demo``) runs through
:func:`run_main` and reports progress with :class:`Progress`.
"""

import os
import sys
import time

from ..errors import TcsError


class CliError(TcsError):
    """A user-facing error of a command line: printed as one line, exit status 2."""


def fail(prog: str, message: str, status: int = 2) -> int:
    """Print ``prog: error: message`` (one line) to stderr and return ``status``."""
    text = ' '.join(str(message).split())
    print('%s: error: %s' % (prog, text), file=sys.stderr)
    return status


def key_values(items, what: str, numeric: bool = True) -> dict:
    """Parse repeated ``NAME=VALUE`` options."""
    out = {}
    for item in items or ():
        name, sep, value = item.partition('=')
        if not sep or not name:
            raise CliError('%s: expected NAME=VALUE, got %r' % (what, item))
        if numeric:
            try:
                out[name] = float(value)
            except ValueError:
                raise CliError('%s: %s: not a number: %r' % (what, name, value)) from None
        else:
            out[name] = value
    return out


class Progress:
    """
    Report progress to stderr at most every ``every`` seconds, once a run takes > 1 s.

    The first call only starts the clock, so a run that ends at its first report (a short
    one, or one stopped at once) prints no progress line.
    Called as ``progress(done, total)``; ``unit`` names what is counted (samples, or
    simulated seconds).
    """

    def __init__(self, prog: str, label: str, enabled: bool = True, every: float = 2.0,
                 unit: str = 'samples') -> None:
        """Prepare a report; the clock starts at the first call (the work has begun)."""
        self.prog = prog
        self.label = label
        self.enabled = enabled
        self.every = every
        self.unit = unit
        self.start = self.last = None

    def __call__(self, done: float, total: float) -> None:
        """Report ``done`` of ``total`` if it is time to."""
        now = time.monotonic()
        if self.start is None:
            self.start = self.last = now
            return
        if not self.enabled or now - self.last < self.every or now - self.start < 1.0:
            return
        self.last = now
        print('%s: %s %.6g/%.6g %s (%.0f %%), %.1f s' % (
            self.prog, self.label, done, total, self.unit, 100.0 * done / max(total, 1),
            now - self.start), file=sys.stderr, flush=True)


def quiet_broken_pipe() -> int:
    """Exit quietly when stdout was closed early (``tcs-identify ... | head``)."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return 0


def run_main(prog: str, fn, args, errors=()) -> int:
    """
    Call ``fn(args)`` and turn user-facing errors into one line and an exit status.

    Every :class:`~tcs_identifier.errors.TcsError` and the classes in ``errors`` mean bad
    input (their message is shown, status 2); Ctrl-C (also rclpy's shutdown on it) exits
    130, a closed stdout (``| head``) exits quietly, and anything else is reported as an
    internal error on one line (status 2), never as a traceback.
    """
    try:
        return fn(args)
    except (TcsError,) + tuple(errors) as exc:
        return fail(prog, exc)
    except KeyboardInterrupt:
        return fail(prog, 'interrupted', 130)
    except BrokenPipeError:
        return quiet_broken_pipe()
    except Exception as exc:  # noqa: B902 - never show a traceback to the user
        if type(exc).__name__ == 'ExternalShutdownException':
            return fail(prog, 'interrupted', 130)
        return fail(prog, 'internal error: %s: %s' % (type(exc).__name__, exc))


class _Default(str):
    """The default of an option, told apart from the same text given on the command line."""


#: The default ``--topic``: 'signals' (:func:`topic_given` tells it from a given one).
DEFAULT_TOPIC = _Default('signals')


def topic_given(args) -> bool:
    """Return True if ``--topic`` was given on the command line (not its default)."""
    return not isinstance(getattr(args, 'topic', DEFAULT_TOPIC), _Default)


def add_data_arguments(parser, truth_use: str, data_nargs=None) -> None:
    """
    Add the options every command reading recorded data takes (tcs-identify, tcs-analyze).

    DATA, ``--model``, ``--json``, ``--topic``, ``--map`` and ``--truth`` (``truth_use`` says
    what the truth is for).  ``data_nargs``: argparse's ``nargs`` of DATA (``'+'``: several,
    a list; ``'?'``: optional; default one).
    """
    parser.add_argument('data', nargs=data_nargs,
                        help='CSV file, bag directory, or .mcap/.db3 file%s'
                        % (' (several: a batch, docs/fleet.md)' if data_nargs == '+' else ''))
    parser.add_argument('--model', '-m', help="model: 'tracking', 'corrector' (shipped) or a "
                        "path to a model file; default: the data's recorded system")
    parser.add_argument('--json', action='store_true',
                        help='print one JSON object instead of tables')
    parser.add_argument('--topic', default=DEFAULT_TOPIC,
                        help='JointState topic of a bag (default: signals)')
    parser.add_argument('--map', action='append', metavar='MODEL=DATA', default=[],
                        help='take model signal MODEL from data column/name DATA (repeatable)')
    parser.add_argument('--truth', action='append', metavar='NAME=VALUE', default=[],
                        help='true physical parameter %s (repeatable; default: the true '
                        'parameters recorded in the data, if any)' % truth_use)
