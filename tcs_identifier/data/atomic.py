# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Outputs that never destroy a file: checked against the inputs, written aside, renamed.

A command that writes a file (``tcs-identify --out-csv``, ``tcs-simulate -o``) must not
lose data when it fails or when the user names an input as the output:

* :func:`check_outputs` refuses an output path that is one of the inputs (the same file
  through another spelling, a symlink or a hard link included), or lies inside an input
  bag (a bag is a folder: given by its folder or by one of its storage files);
* :func:`check_target` refuses a file output that is not a new name or a regular file:
  a symbolic link (never followed, never replaced), a folder, a device, a FIFO, a socket;
  with ``probe`` it also tries the folder (a file created and removed), so a read-only
  folder is refused before any work.  Every file output goes through it (``atomic_path``
  calls it before and after writing; ``--save`` and identifier_node's ``~/save`` too,
  through :func:`tcs_identifier.core.persist.check_save_target`);
* :func:`atomic_path` yields a temporary path in the output's own folder; when the block
  ends normally the temporary file (or folder: a bag) is renamed onto the output, so an
  existing file is replaced in one step; when it raises (an error, Ctrl-C), the
  temporary file or folder is removed and an existing output is left exactly as it was.
  A bag is written as ``.NAME.XXXX.tmp/NAME`` and renamed to ``NAME``, so its storage
  files carry the bag's own name, as ``ros2 bag record`` names them.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping, Sequence
import contextlib
import os
from pathlib import Path
import shutil
import stat
import tempfile

from .errors import DataError

__all__ = ['atomic_files', 'atomic_path', 'check_outputs', 'check_target', 'OutputPathError',
           'same_file']


class OutputPathError(DataError):
    """An output path cannot be used (it is an input, or two outputs coincide)."""


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """Return True if ``a`` and ``b`` name the same file or folder (existing or not)."""
    pa, pb = Path(a), Path(b)
    try:
        if pa.exists() and pb.exists():
            return os.path.samefile(pa, pb)
    except OSError:
        pass
    return pa.resolve() == pb.resolve()


def _contains(folder: Path, path: Path) -> bool:
    try:
        path.resolve().relative_to(folder.resolve())
    except ValueError:
        return False
    return folder.is_dir()


def _bag_folder(path: Path) -> Path:
    """Return the bag folder of a bag's storage file (metadata.yaml beside it), else path."""
    if path.is_file() and (path.parent / 'metadata.yaml').is_file():
        return path.parent
    return path


def check_outputs(outputs: Mapping[str, str | os.PathLike[str] | None],
                  inputs: Sequence[str | os.PathLike[str]]) -> None:
    """
    Refuse outputs that would overwrite an input or each other.

    ``outputs`` maps an option name (``'--out-csv'``) to its path (None: not given);
    ``inputs`` are the files and folders the command reads.  Raises
    :class:`OutputPathError` naming the option and the path.
    """
    given = [(k, Path(v)) for k, v in outputs.items() if v is not None]
    for name, out in given:
        for src in inputs:
            src = Path(src)
            if same_file(out, src) or _contains(_bag_folder(src), out):
                raise OutputPathError('%s: %s is also an input of this command; choose '
                                      'another output path (nothing was written)'
                                      % (name, out))
    for i, (name, out) in enumerate(given):
        for other, out2 in given[i + 1:]:
            if same_file(out, out2):
                raise OutputPathError('%s and %s name the same path %s' % (name, other, out))


_KINDS = ((stat.S_ISCHR, 'a character device'), (stat.S_ISBLK, 'a block device'),
          (stat.S_ISFIFO, 'a FIFO'), (stat.S_ISSOCK, 'a socket'))


def check_target(path: str | os.PathLike[str], probe: bool = False) -> Path:
    """
    Return ``path`` if a file may be written there; :class:`OutputPathError` (one line) if not.

    Refused: a symbolic link (``lstat``: never followed, never replaced by a file), a
    folder, anything that is not a regular file (device, FIFO, socket), a folder that does
    not exist or is not a folder.  With ``probe``, a file is created in the folder and
    removed again, so a folder the user may not write is refused now, not after the work.
    """
    target = Path(path)
    parent = target.parent if str(target.parent) else Path('.')
    try:
        mode = os.lstat(target).st_mode
    except FileNotFoundError:
        mode = None
    except OSError as exc:
        raise OutputPathError('%s: %s' % (target, exc.strerror or exc)) from None
    if mode is not None:
        if stat.S_ISLNK(mode):
            raise OutputPathError('%s is a symbolic link; not following or replacing it (name '
                                  'the file itself)' % target)
        if stat.S_ISDIR(mode):
            raise OutputPathError('%s is a folder; not overwriting it' % target)
        if not stat.S_ISREG(mode):
            kind = next((k for test, k in _KINDS if test(mode)), 'a special file')
            raise OutputPathError('%s is %s, not a regular file; not writing to it'
                                  % (target, kind))
    if not parent.is_dir():
        raise OutputPathError('%s: folder %s does not exist' % (target, parent))
    if probe:
        try:
            fd, name = tempfile.mkstemp(prefix='.%s.' % target.name, suffix='.tmp', dir=parent)
        except OSError as exc:
            raise OutputPathError('%s: cannot write in folder %s: %s'
                                  % (target, parent, exc.strerror or exc)) from None
        os.close(fd)
        os.unlink(name)
    return target


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str], folder: bool = False) -> Iterator[Path]:
    """
    Yield a temporary path beside ``path``; rename it onto ``path`` if the block succeeds.

    With ``folder`` the temporary path does not exist yet (a bag writer creates it), and
    has the name of ``path`` inside a hidden temporary folder beside it; a folder output
    is only renamed onto a path that does not exist (bags are never replaced).  A file
    output is checked by :func:`check_target` before and again just before the rename (a
    symbolic link, a device, a FIFO or a folder is never written).  On an
    exception the temporary path is removed and ``path`` is untouched.  Messages of a
    :class:`DataError` raised in the block name ``path``, not the temporary path.
    """
    target = Path(path)
    parent = target.parent if str(target.parent) else Path('.')
    if folder and not parent.exists():     # as a bag writer does: missing folders made
        try:
            parent.mkdir(parents=True)
        except OSError as exc:
            raise OutputPathError('%s: cannot create folder %s: %s'
                                  % (target, parent, exc.strerror or exc)) from None
    if not parent.is_dir():
        raise OutputPathError('%s: folder %s does not exist' % (target, parent))
    if folder and (target.exists() or target.is_symlink()):
        raise OutputPathError('%s already exists; not overwriting' % target)
    if not folder:
        check_target(target)
    try:
        if folder:
            box = Path(tempfile.mkdtemp(prefix='.%s.' % target.name, suffix='.tmp',
                                        dir=parent))
            tmp = box / target.name
        else:
            fd, tmp_name = tempfile.mkstemp(prefix='.%s.' % target.name, suffix='.tmp',
                                            dir=parent)
            os.close(fd)
            tmp = Path(tmp_name)
    except OSError as exc:
        raise OutputPathError('%s: cannot write in folder %s: %s'
                              % (target, parent, exc.strerror or exc)) from None
    try:
        yield tmp
        if folder:
            if target.exists() or target.is_symlink():
                raise OutputPathError('%s already exists; not overwriting' % target)
            os.rename(tmp, target)
            box.rmdir()
        else:
            check_target(target)
            mode = target.stat().st_mode & 0o777 if target.exists() else _default_mode()
            os.chmod(tmp, mode)
            os.replace(tmp, target)
    except DataError as exc:
        _remove(box if folder else tmp)
        if type(exc) is DataError and str(tmp) in str(exc):
            raise DataError(str(exc).replace(str(tmp), str(target))) from None
        raise
    except BaseException:
        _remove(box if folder else tmp)
        raise


@contextlib.contextmanager
def atomic_files(folder: str | os.PathLike[str],
                 inputs: Sequence[str | os.PathLike[str]] = ()) -> Iterator[Path]:
    """
    Yield a temporary folder to fill; move its files into ``folder`` if the block succeeds.

    The output of ``tcs-report`` (figures, ``summary.json``, ``index.html``): a new
    ``folder`` is the temporary folder renamed whole; into an existing one (an earlier
    report) each file is renamed over its namesake, after checking that none of them is
    one of ``inputs`` and that each is a regular file or new (:func:`check_target`).  When
    the block raises, nothing in ``folder`` has changed.
    """
    target = Path(folder)
    target.parent.mkdir(parents=True, exist_ok=True)
    if not target.exists():
        with atomic_path(target, folder=True) as tmp:
            tmp.mkdir()
            yield tmp
        return
    box = Path(tempfile.mkdtemp(prefix='.%s.' % target.name, suffix='.tmp', dir=target.parent))
    try:
        yield box
        names = sorted(p.name for p in box.iterdir())
        check_outputs({'--out (%s)' % n: target / n for n in names}, inputs)
        for n in names:     # no folder, link, device or FIFO of a report file's name
            check_target(target / n)
        for n in names:
            os.replace(box / n, target / n)
    finally:
        _remove(box)


def _remove(tmp: Path) -> None:
    """Remove a temporary file or folder, whatever it holds."""
    if tmp.is_dir() and not tmp.is_symlink():
        shutil.rmtree(tmp, ignore_errors=True)
    else:
        with contextlib.suppress(OSError):
            tmp.unlink()


def _default_mode() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask
