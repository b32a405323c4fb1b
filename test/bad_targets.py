# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Output targets a save must refuse, made in a test's folder (test_security.py).

:func:`make_target` builds one kind at ``path``: a symbolic link to a user's file, a FIFO,
a character device (made with ``mknod`` where allowed, as /dev/full: 1, 7), a folder, a
user's own file; :func:`read_only_folder` makes a folder nobody may write into (root
ignores mode bits, so as root the folder is made immutable with ``chattr +i``).
:func:`snapshot` records what is there so a test can assert it is unchanged.
"""

import contextlib
import os
from pathlib import Path
import stat
import subprocess

import pytest

KINDS = ('symlink', 'fifo', 'device', 'folder', 'user file')
USER_TEXT = b'export PATH=$HOME/bin:$PATH  # a user file that must survive\n'


def make_target(path: Path, kind: str) -> Path:
    """Make ``kind`` at ``path``; return the user's file a link points to (else ``path``)."""
    victim = path.parent / ('victim_of_' + path.name)
    if kind == 'symlink':
        victim.write_bytes(USER_TEXT)
        path.symlink_to(victim)
        return victim
    if kind == 'fifo':
        os.mkfifo(path)
    elif kind == 'device':
        try:
            os.mknod(path, stat.S_IFCHR | 0o600, os.makedev(1, 7))
        except PermissionError:
            pytest.skip('mknod needs CAP_MKNOD (root); no device can be made here')
    elif kind == 'folder':
        path.mkdir()
        (path / 'inside.txt').write_bytes(USER_TEXT)
    elif kind == 'user file':
        path.write_bytes(USER_TEXT)
    else:
        raise ValueError(kind)
    return path


def snapshot(path: Path):
    """Return what is at ``path`` (type, link target, bytes, folder listing) to compare."""
    mode = os.lstat(path).st_mode
    if stat.S_ISLNK(mode):
        return ('link', os.readlink(path), Path(os.readlink(path)).read_bytes())
    if stat.S_ISDIR(mode):
        return ('folder', sorted((p.name, p.read_bytes()) for p in path.iterdir()))
    if stat.S_ISREG(mode):
        return ('file', path.read_bytes())
    return ('special', stat.S_IFMT(mode), os.lstat(path).st_rdev)


@contextlib.contextmanager
def read_only_folder(folder: Path):
    """Make ``folder`` unwritable for the block (``chattr +i`` as root, else mode 0555)."""
    if os.geteuid() == 0:
        done = subprocess.run(['chattr', '+i', str(folder)], capture_output=True)
        if done.returncode:
            pytest.skip('as root a read-only folder needs chattr +i: %s'
                        % done.stderr.decode(errors='replace').strip())
        undo = ['chattr', '-i', str(folder)]
    else:
        folder.chmod(0o555)
        undo = None
    try:
        yield folder
    finally:
        if undo:
            subprocess.run(undo, check=True)
        else:
            folder.chmod(0o755)
