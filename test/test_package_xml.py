# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""package.xml and requirements.txt declare what the package imports, and nothing else."""

import ast
from pathlib import Path
import re
import sys
import xml.etree.ElementTree as ET

ROOT = Path(__file__).resolve().parents[1]
#: Python modules that are not ROS packages: their rosdep keys.
ROSDEP = {'numpy': 'python3-numpy', 'yaml': 'python3-yaml', 'numba': 'python3-numba',
          'rosbags': 'python3-rosbags-pip', 'scipy': 'python3-scipy',
          'pytest': 'python3-pytest', 'hypothesis': 'python3-hypothesis',
          'matplotlib': 'python3-matplotlib', 'packaging': 'python3-packaging',
          'xmlschema': 'python3-xmlschema', 'mujoco': 'python3-mujoco-pip'}
#: Optional decompressors of MCAP chunks, imported only when a bag needs them (rosbags');
#: Dask distributed, imported only by tcs-identify --scheduler (one line without it,
#: docs/fleet.md): rosdep has no key for it, so a buildfarm could not resolve it.
OPTIONAL = {'compression', 'backports', 'lz4', 'distributed'}
#: Of those, the ones requirements.txt installs all the same.
OPTIONAL_PIP = {'distributed'}
#: In requirements.txt but not in package.xml: rosbags' only rosdep key is a pip one, which
#: a binary buildfarm cannot resolve; bag support is optional (tcs_identifier/data/rosbagsapi.py).
NOT_ROSDEP = {'python3-rosbags-pip'}
#: Used without an import: the pytest.ini timeout setting needs pytest-timeout; the launch
#: test runs under launch_testing; test_flake8.py imports ament_flake8 in the script of a
#: subprocess; numba's np.linalg (the rls law) calls LAPACK through scipy.
INDIRECT = {'python3-pytest-timeout', 'launch_testing', 'ament_flake8', 'python3-scipy'}
#: Distribution names on the package registry where they differ from the module's; ROS
#: packages (the modules not in ROSDEP) are ``ros-`` + their name with dashes.
PIP = {'yaml': 'PyYAML'}
#: ROS packages not on the package registry (the vendored wheels or a ROS install):
#: launch/*.launch.py and tcs_identifier/launchers.py import them, so launch files need them.
NOT_ON_PIP = {'launch', 'launch_ros', 'launch_testing'}
#: Run-time requirements used without an import: the only RMW on the registry (rclpy does
#: not pull one in) and scipy (numba's np.linalg).
PIP_INDIRECT = {'ros-rmw-fastrtps-cpp', 'scipy'}


def imported(paths):
    """Return the top-level modules imported by the files."""
    names = set()
    for path in paths:
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if isinstance(node, ast.Import):
                names.update(a.name.split('.')[0] for a in node.names)
            elif isinstance(node, ast.ImportFrom) and node.level == 0:
                names.add(node.module.split('.')[0])
    return names - set(sys.stdlib_module_names) - OPTIONAL - {'tcs_identifier'}


def declared(tag):
    root = ET.parse(ROOT / 'package.xml').getroot()
    return {e.text for e in root.iter(tag)}


def test_exec_depends_match_the_imports():
    files = list((ROOT / 'tcs_identifier').rglob('*.py')) + list((ROOT / 'launch').glob('*.py'))
    need = {ROSDEP.get(m, m) for m in imported(files)} - NOT_ROSDEP
    exec_deps = declared('exec_depend')
    assert need - exec_deps == set()
    assert exec_deps - need - INDIRECT == set()


def test_test_depends_cover_the_tests():
    files = list((ROOT / 'test').rglob('*.py'))
    local = {p.stem for p in files}
    need = {ROSDEP.get(m, m) for m in imported(files)} - local - NOT_ROSDEP
    have = declared('exec_depend') | declared('test_depend')
    assert need - have == set()
    assert declared('test_depend') - need - INDIRECT == set()
    assert declared('license') == {'Apache-2.0'}
    assert 'Apache License' in (ROOT / 'LICENSE').read_text()


def pip_name(module):
    """Return the package-registry distribution of a top-level module."""
    if module in ROSDEP:
        return PIP.get(module, module)
    return 'ros-' + module.replace('_', '-')


def required(name):
    """Return the distribution names a requirements file lists (without versions)."""
    out = set()
    for line in (ROOT / name).read_text().splitlines():
        line = line.split('#')[0].strip()
        if line:
            out.add(re.split(r'[<>=!~;\[ ]', line, maxsplit=1)[0])
    return out


def test_requirements_cover_the_runtime_imports():
    """Every module tcs_identifier/ and launch/ import is in requirements.txt, and only those."""
    files = list((ROOT / 'tcs_identifier').rglob('*.py')) + list((ROOT / 'launch').glob('*.py'))
    need = {pip_name(m) for m in imported(files) - NOT_ON_PIP}
    have = required('requirements.txt')
    assert need - have == set(), 'imported but not in requirements.txt'
    assert have - need - PIP_INDIRECT - OPTIONAL_PIP == set(), 'not imported'
    assert PIP_INDIRECT | OPTIONAL_PIP <= have, 'needed, not in requirements.txt'
    assert required('requirements-test.txt') & have == set(), 'run-time needs in the test file'


def test_test_requirements_cover_the_tests():
    """Every module the tests import is in requirements.txt or requirements-test.txt."""
    files = list((ROOT / 'test').rglob('*.py'))
    local = {p.stem for p in files}
    need = {pip_name(m) for m in imported(files) - local - NOT_ON_PIP}
    assert need - required('requirements.txt') - required('requirements-test.txt') == set()
