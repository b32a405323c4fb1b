# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""package.xml declares what the package imports, and nothing it does not."""

import ast
from pathlib import Path
import sys
import xml.etree.ElementTree as ET

ROOT = Path(__file__).resolve().parents[1]
#: Python modules that are not ROS packages: their rosdep keys.
ROSDEP = {'numpy': 'python3-numpy', 'yaml': 'python3-yaml', 'numba': 'python3-numba',
          'rosbags': 'python3-rosbags-pip', 'scipy': 'python3-scipy',
          'pytest': 'python3-pytest', 'hypothesis': 'python3-hypothesis',
          'matplotlib': 'python3-matplotlib', 'xmlschema': 'python3-xmlschema',
          'mujoco': 'python3-mujoco-pip'}
#: Optional decompressors of MCAP chunks, imported only when a bag needs them (rosbags');
#: Dask distributed, imported only by tcs-identify --scheduler (one line without it,
#: docs/fleet.md): rosdep has no key for it, so a buildfarm could not resolve it.
OPTIONAL = {'compression', 'backports', 'lz4', 'distributed'}
#: Used without an import: the pytest.ini timeout setting needs pytest-timeout; the launch
#: test runs under launch_testing; test_flake8.py imports ament_flake8 in the script of a
#: subprocess.
INDIRECT = {'python3-pytest-timeout', 'launch_testing', 'ament_flake8'}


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
    need = {ROSDEP.get(m, m) for m in imported(files)}
    exec_deps = declared('exec_depend')
    assert need - exec_deps == set()
    assert exec_deps - need - INDIRECT == set()


def test_test_depends_cover_the_tests():
    files = list((ROOT / 'test').rglob('*.py'))
    local = {p.stem for p in files}
    need = {ROSDEP.get(m, m) for m in imported(files)} - local
    have = declared('exec_depend') | declared('test_depend')
    assert need - have == set()
    assert declared('test_depend') - need - INDIRECT == set()
    assert declared('license') == {'Apache-2.0'}
    assert 'Apache License' in (ROOT / 'LICENSE').read_text()
