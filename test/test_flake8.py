# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
ament_flake8 over the package (the standard ROS linter test).

flake8 forks worker processes; forking a pytest process whose earlier tests started DDS
threads can deadlock the children, so the linter runs in a fresh interpreter.
"""

import subprocess
import sys

import pytest

SCRIPT = """
import sys
from ament_flake8.main import main_with_errors
rc, errors = main_with_errors(argv=[])
print('\\n'.join(errors))
sys.exit(rc)
"""


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    r = subprocess.run([sys.executable, '-c', SCRIPT], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, 'Found code style errors / warnings:\n' + r.stdout + r.stderr
