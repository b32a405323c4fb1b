# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The main job works where users run it: the README's examples in the environment demo.sh builds.

A fresh copy of the repository (:func:`checkout.fresh_copy`) gets its ``.venv`` from
``scripts/setup.sh`` without ``--test``, exactly as ``scripts/demo.sh`` builds it (no test
tools: the test suite's own environment has scipy and more, and once hid that the runtime
one lacked it).  Then every ``bash scripts/demo.sh ...`` line of the README's section
"The main job", and the bare main job of its first line, runs there as written; the live
ones (not ``--offline``) with ``--duration`` cut to :data:`LIVE_DURATION` simulated seconds,
after the offline ones (which leave numba's caches warm, as a user's earlier runs do: a
first live run on a cold copy of a busy machine spends the plant's subscriber wait compiling).
Each must print the result table, never an internal error or a fatal one, and exit 0; a
live run may also exit 3 when it says samples were lost (tcs-demo's documented answer to a
machine too busy for its rate, README "The main job"), having received some.
"""

import os
from pathlib import Path
import re
import shlex
import subprocess
import sys

from checkout import fresh_copy
import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Simulated seconds of a live example in this test (two ROS processes at 20x: 1.5 s).
LIVE_DURATION = '30'
pytestmark = pytest.mark.slow


def main_job_examples(readme: str):
    """Return the argument lists of the README's main-job examples (first: the bare job)."""
    section = readme.split('\n## The main job\n', 1)[1].split('\n## ', 1)[0]
    examples = [[]]
    for line in section.splitlines():
        command = line.split('#', 1)[0].strip()
        if command.startswith('bash scripts/demo.sh'):
            examples.append(shlex.split(command)[2:])
    return sorted(examples, key=lambda a: '--offline' not in a)    # offline first, stable


EXAMPLES = main_job_examples((ROOT / 'README.md').read_text())


def as_run(args):
    """Return the arguments this test runs: a live example for LIVE_DURATION seconds."""
    if '--offline' in args:
        return list(args)
    out = list(args)
    if '--duration' in out:
        out[out.index('--duration') + 1] = LIVE_DURATION
    else:
        out += ['--duration', LIVE_DURATION]
    return out


def user_env():
    """Return the environment of a user's shell: nothing of the test suite's venv."""
    venv = os.path.dirname(os.path.dirname(sys.executable))
    env = {k: v for k, v in os.environ.items()
           if k not in ('VIRTUAL_ENV', 'AMENT_PREFIX_PATH', 'PYTHONPATH', 'ROS_DOMAIN_ID')}
    env['PATH'] = os.pathsep.join(p for p in os.environ['PATH'].split(os.pathsep)
                                  if not p.startswith(venv))
    return env


@pytest.fixture(scope='module')
def runtime_copy(tmp_path_factory):
    """Return a fresh copy whose .venv scripts/setup.sh built without the test tools."""
    copy = fresh_copy(tmp_path_factory.mktemp('runtime') / 'tcs_identifier')
    run = subprocess.run(['timeout', '-k', '30', '900', 'bash', 'scripts/setup.sh'], cwd=copy,
                         env=user_env(), capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
    return copy


def test_the_runtime_environment_has_no_test_tools(runtime_copy):
    """The copy's .venv is demo.sh's: pytest and hypothesis are not in it, scipy is."""
    python = str(runtime_copy / '.venv' / 'bin' / 'python')
    for module, present in (('pytest', False), ('hypothesis', False), ('scipy', True),
                            ('numba', True)):
        run = subprocess.run([python, '-c', 'import %s' % module], capture_output=True,
                             timeout=120)
        assert (run.returncode == 0) == present, (module, run.stderr)


def test_the_readme_lists_both_systems_and_every_law_offline():
    """The examples cover what a user may pick: both paper systems, every law, offline."""
    offline = [a for a in EXAMPLES if '--offline' in a]
    systems = {a[a.index('--system') + 1] if '--system' in a else 'tracking' for a in offline}
    laws = {a[a.index('--law') + 1] if '--law' in a else 'gradient' for a in offline}
    assert {'tracking', 'corrector'} <= systems
    assert laws == {'gradient', 'normalized-gradient', 'rls'}


@pytest.mark.parametrize('args', EXAMPLES, ids=lambda a: ' '.join(a) or '(main job)')
def test_readme_main_job_example_runs(runtime_copy, args):
    """``bash scripts/demo.sh ARGS`` exits 0 with the result table, no internal error."""
    run = subprocess.run(['timeout', '-k', '30', '900', 'bash', 'scripts/demo.sh']
                         + as_run(args), cwd=runtime_copy, env=user_env(),
                         capture_output=True, text=True)
    out = run.stdout + run.stderr
    for bad in ('internal error', 'Fatal', 'Traceback', 'needs scipy'):
        assert bad not in out, out
    assert '.venv is up to date' in run.stdout, 'demo.sh rebuilt the environment: ' + out
    if '--offline' in args:
        assert run.returncode == 0, out
        assert re.search(r'^Physical parameters\n  name +true +estimate +error', run.stdout,
                         re.M), out
        return
    assert re.search(r'^parameter +true value +estimate +rel\. error +identifiable +trusted$',
                     run.stdout, re.M), out
    got = re.search(r'^samples: sent (\d+), received (\d+),', run.stdout, re.M)
    assert got and int(got.group(2)) > 0, out
    if run.returncode == 3:
        assert 'tcs-demo: error: the result is not reliable: samples were lost' in run.stderr
    else:
        assert run.returncode == 0, out
