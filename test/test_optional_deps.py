# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""A missing dependency is one line naming it, never a traceback or a numba fatal error."""

import subprocess
import sys

from conftest import ROOT, ros_env
import pytest

BAG = ROOT / 'bags' / 'tracking_rich'


def without(module, *argv, cwd):
    """Run ``tcs-<argv[0]> argv[1:]`` in a Python where ``module`` cannot be imported."""
    script = ('import sys; sys.modules[%r] = None; '
              'from tcs_identifier.cli.%s import main; sys.exit(main(%r))'
              % (module, argv[0], list(argv[1:])))
    return subprocess.run(['timeout', '-k', '10', '300', sys.executable, '-c', script],
                          cwd=cwd, env=ros_env(), capture_output=True, text=True)


@pytest.fixture(scope='module')
def csv(tmp_path_factory):
    """Return a 60 s tracking run as CSV."""
    path = tmp_path_factory.mktemp('optional') / 'run.csv'
    run = without('rosbags', 'simulate', 'tracking', '-o', str(path), '--duration', '60',
                  cwd=path.parent)
    assert run.returncode == 0, run.stderr
    return path


def test_without_rosbags_csv_works_and_bags_say_what_is_missing(csv, tmp_path):
    run = without('rosbags', 'identify', str(csv), '--json', cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert '"samples": 6001' in run.stdout
    for argv in (('identify', str(BAG)), ('analyze', str(BAG), '--model', 'tracking'),
                 ('identify', str(csv), '--out-bag', str(tmp_path / 'out')),
                 ('simulate', 'tracking', '--bag', '-o', str(tmp_path / 'bag'),
                  '--duration', '5')):
        run = without('rosbags', *argv, cwd=tmp_path)
        assert run.returncode == 2, (argv, run.stdout, run.stderr)
        assert run.stderr.splitlines() == [
            'tcs-%s: error: bag support needs rosbags: pip install rosbags' % argv[0]], argv
    assert list(tmp_path.iterdir()) == [], 'a refused command wrote a file'


def test_without_scipy_rls_says_what_is_missing_and_gradient_works(csv, tmp_path):
    run = without('scipy', 'identify', str(csv), '--law', 'rls', cwd=tmp_path)
    assert run.returncode == 2, run.stdout + run.stderr
    assert run.stderr.splitlines() == [
        'tcs-identify: error: the rls law needs scipy: pip install scipy']
    assert 'Fatal' not in run.stderr
    run = without('scipy', 'identify', str(csv), '--law', 'gradient', '--json', cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    assert '"law": "gradient"' in run.stdout


def test_kernels_of_environments_with_and_without_scipy_never_share_a_cache(monkeypatch,
                                                                            tmp_path):
    """Shared, numba's cache would load LAPACK-linked code where scipy is gone: fatal."""
    import numba
    import numpy as np
    from tcs_identifier.core import kernel
    monkeypatch.setenv('TCS_KERNEL_CACHE', str(tmp_path))
    with_scipy = kernel.cache_dir()
    assert with_scipy.parent == tmp_path
    assert with_scipy.name == 'numba%s-numpy%s-scipy%s' % (
        numba.__version__, np.__version__, kernel.metadata.version('scipy'))

    def absent(name):
        raise kernel.metadata.PackageNotFoundError(name)
    monkeypatch.setattr(kernel.metadata, 'version', absent)
    assert kernel.cache_dir() == tmp_path / ('numba%s-numpy%s-scipynone' % (
        numba.__version__, np.__version__))
