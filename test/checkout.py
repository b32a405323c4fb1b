# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""A fresh copy of the repository, as a new user's clone would be (for build and setup tests)."""

from pathlib import Path
import shutil
import subprocess

ROOT = Path(__file__).resolve().parents[1]


def fresh_copy(dest: Path) -> Path:
    """
    Clone the repository into ``dest`` and return it.

    The uncommitted work of the checkout under test goes along (changed and new files that
    git does not ignore), so a developer tests what they have; CI tests a clean clone
    anyway.  Nothing else of the checkout (.venv, caches, logs) is copied.
    """
    subprocess.run(['git', 'clone', '-q', str(ROOT), str(dest)], check=True, timeout=60)
    for rel in subprocess.run(['git', 'ls-files', '-m', '-o', '--exclude-standard'], cwd=ROOT,
                              capture_output=True, text=True, check=True).stdout.split():
        if (ROOT / rel).is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, dest / rel)
    return dest
