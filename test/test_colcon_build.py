# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""The package builds and tests with colcon as an ament_python package; its install tree works."""

import os
from pathlib import Path
import re
import shutil
import subprocess
import sys

from checkout import fresh_copy
import pytest

ROOT = Path(__file__).resolve().parents[1]
colcon = shutil.which('colcon', path=os.path.dirname(sys.executable))


@pytest.mark.skipif(colcon is None, reason='colcon is not installed in this environment')
def test_colcon_build_installs_the_ament_layout(tmp_path):
    fresh_copy(tmp_path / 'src' / 'tcs_identifier')
    r = subprocess.run([colcon, 'build', '--packages-select', 'tcs_identifier'], cwd=tmp_path,
                       capture_output=True, text=True, timeout=240)
    assert r.returncode == 0, r.stdout + r.stderr
    inst = tmp_path / 'install' / 'tcs_identifier'
    share = inst / 'share' / 'tcs_identifier'
    assert (inst / 'share' / 'ament_index' / 'resource_index' / 'packages'
            / 'tcs_identifier').is_file()
    assert (share / 'package.xml').is_file()
    for f in ('config/models/tracking.yaml', 'config/models/corrector.yaml',
              'config/dds/loopback.xml', 'config/sros2/policy.xml'):
        assert (share / f).is_file(), f
    for exe in ('plant_node', 'identifier_node', 'tcs-identify', 'tcs-simulate', 'tcs-demo',
                'tcs-report'):
        assert os.access(inst / 'lib' / 'tcs_identifier' / exe, os.X_OK), exe
    # The installed package finds its shipped models through the ament index.
    site = next((inst / 'lib').glob('python3*/site-packages'))
    env = dict(os.environ, AMENT_PREFIX_PATH=str(inst) + os.pathsep
               + os.environ.get('AMENT_PREFIX_PATH', ''), PYTHONPATH=str(site))
    r = subprocess.run([sys.executable, '-c', 'import tcs_identifier.core.models as m; '
                        "print(m.__file__); print(m.find_model('tracking'))"],
                       env=env, capture_output=True, text=True, timeout=60, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    mod, model = r.stdout.split()
    assert mod.startswith(str(site))
    assert model == str(share / 'config' / 'models' / 'tracking.yaml')

    # colcon test runs the package's pytest suite from the build (here two quick files:
    # the whole suite is the main CI run); colcon test-result fails on a failed test.
    r = subprocess.run([colcon, 'test', '--packages-select', 'tcs_identifier', '--pytest-args',
                        'test/test_versions.py', 'test/test_package_xml.py'], cwd=tmp_path,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    r = subprocess.run([colcon, 'test-result', '--verbose'], cwd=tmp_path, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
    summary = re.search(r'Summary: (\d+) tests, 0 errors, 0 failures, 0 skipped', r.stdout)
    assert summary and int(summary.group(1)) >= 8, r.stdout
