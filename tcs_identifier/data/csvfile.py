# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
CSV sample files.

Layout (see docs/data_formats.md): an optional block of ``# key: <json>``
metadata comments, a header line ``t,<name>,<name>...`` and one line of
numbers per sample.  Lines starting with ``#`` are comments anywhere in the
file; blank lines are ignored.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
import re
from typing import Any, TextIO, TYPE_CHECKING

import numpy as np

from .atomic import atomic_path
from .errors import DataError
from .streams import check_writable, meta_json, SampleStream

if TYPE_CHECKING:
    from collections.abc import Iterator, Sequence

#: A metadata comment: ``# key: value``, the key a name as streams.META_KEY.
META_LINE = re.compile(r'#\s*([A-Za-z_][A-Za-z0-9_.-]*):\s?(.*)$')


def _one_line(text: object) -> str:
    return ' '.join(str(text).split())


def _fail(path: Path, line: int, col: int, problem: str) -> DataError:
    return DataError(f'{path}:{line}:{col}: {problem}')


def _cell_starts(line: str) -> list[int]:
    """Return the 1-based column of the first non-blank character of each cell."""
    starts, pos = [], 0
    for cell in line.split(','):
        starts.append(pos + len(cell) - len(cell.lstrip()) + 1)
        pos += len(cell) + 1
    return starts


def _parse_meta(path: Path, lineno: int, line: str, meta: dict[str, Any],
                seen: dict[str, int]) -> None:
    """Add a ``# key: <json>`` comment to ``meta``; other comments are ignored."""
    text = line.strip()
    match = META_LINE.match(text)
    if not match:
        return
    key, value = match.group(1), match.group(2).strip()
    col = line.index('#') + match.start(2) + 1
    try:
        parsed = json.loads(value)
    except ValueError as err:
        if value[:1] not in '{["' or not value:
            return  # free text such as '# note: recorded on rig 2'
        col += getattr(err, 'pos', 0)
        raise _fail(path, lineno, col, f'metadata {key!r} is not valid JSON '
                    f'({_one_line(getattr(err, "msg", err))})') from None
    if key in seen:
        raise _fail(path, lineno, line.index('#') + 1,
                    f'metadata {key!r} given twice (first on line {seen[key]})')
    seen[key] = lineno
    meta[key] = parsed


def _parse_header(path: Path, lineno: int, line: str) -> tuple[str, ...]:
    cells = [x.strip() for x in line.split(',')]
    cells = [x[1:-1] if len(x) > 1 and x[0] == x[-1] == '"' else x for x in cells]
    starts = _cell_starts(line)
    if cells[0] != 't':
        try:
            float(cells[0])
        except ValueError:
            problem = f"first column is {cells[0]!r}, expected 't' (header 't,<signal names>')"
        else:
            problem = "no header line: expected 't,<signal names>' before the data"
        raise _fail(path, lineno, starts[0], problem)
    if len(cells) < 2:
        raise _fail(path, lineno, len(line) + 1, "header names no signal columns after 't'")
    first: dict[str, int] = {}
    for i, name in enumerate(cells):
        if not name:
            raise _fail(path, lineno, starts[i], f'column {i + 1} has an empty name')
        if name in first:
            raise _fail(path, lineno, starts[i], f'duplicate column name {name!r} '
                        f'(columns {first[name] + 1} and {i + 1})')
        first[name] = i
    return tuple(cells[1:])


def _bad_row(path: Path, lineno: int, line: str, columns: Sequence[str]) -> DataError:
    """Describe why a data line does not parse as len(columns) numbers."""
    cells = line.split(',')
    starts = _cell_starts(line)
    if len(cells) != len(columns):
        col = starts[len(columns)] if len(cells) > len(columns) else len(line.rstrip()) + 1
        return _fail(path, lineno, col,
                     f'{len(cells)} cells, the header has {len(columns)} columns')
    for i, cell in enumerate(cells):
        text = cell.strip()
        try:
            if '_' in text:
                raise ValueError(text)
            value = float(text)
        except ValueError:
            shown = repr(text) if text else 'empty cell'
            return _fail(path, lineno, starts[i],
                         f'{shown} in column {columns[i]!r} is not a number')
        if i == 0 and not math.isfinite(value):
            return _fail(path, lineno, starts[i],
                         f"{text!r} in column 't': a stamp must be a finite number")
    return _fail(path, lineno, 1, 'cannot parse the line')  # pragma: no cover


def _check_stamps(path: Path, data: np.ndarray, lines: Sequence[str],
                  linenos: Sequence[int]) -> None:
    """Raise DataError for the first t that is NaN or Inf (not a stamp)."""
    bad = np.flatnonzero(~np.isfinite(data[:, 0]))
    if bad.size:
        i = int(bad[0])
        cell = lines[i].split(',')[0].strip()
        raise _fail(path, linenos[i], _cell_starts(lines[i])[0],
                    f"{cell!r} in column 't': a stamp must be a finite number")


def _read_text(path: Path) -> str:
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise DataError(f'{path}: no such file') from None
    except OSError as err:
        raise DataError(f'{path}: cannot read ({err.strerror})') from None
    try:
        return raw.decode('utf-8-sig')
    except UnicodeDecodeError as err:
        line = raw.count(b'\n', 0, err.start) + 1
        col = err.start - (raw.rfind(b'\n', 0, err.start) + 1) + 1
        raise _fail(path, line, col, 'not UTF-8 text') from None


def read_csv(path: str | os.PathLike[str]) -> SampleStream:
    """
    Read a CSV sample file.

    Raises DataError, with ``file:line:column`` in its one-line message, for
    an empty file, a missing header or one whose first column is not ``t``,
    duplicate column names, a row with the wrong number of cells, a cell
    that is not a number, a ``t`` that is NaN or Inf, and fewer than two
    samples.  NaN or Inf values and stamps out of order are read as they are
    (``nan``, ``inf``): the session that identifies the samples checks them
    and names the line (``stream.lines``).
    """
    path = Path(path)
    text = _read_text(path)
    if not text.strip():
        raise DataError(f"{path}: empty file (expected a header line 't,<signal names>')")
    meta: dict[str, Any] = {}
    seen: dict[str, int] = {}
    columns: tuple[str, ...] = ()
    rows: list[list[float]] = []
    linenos: list[int] = []
    lines: list[str] = []
    for lineno, line in enumerate(text.split('\n'), start=1):
        line = line.rstrip('\r')
        stripped = line.strip()
        if not stripped:
            continue
        if stripped[0] == '#':
            _parse_meta(path, lineno, line, meta, seen)
            continue
        if not columns:
            columns = ('t', *_parse_header(path, lineno, line))
            continue
        cells = line.split(',')
        try:
            if len(cells) != len(columns) or '_' in line:
                raise ValueError(line)
            rows.append([float(x) for x in cells])
        except ValueError:
            _check_stamps(path, np.array(rows, dtype=np.float64).reshape(-1, len(columns)),
                          lines, linenos)
            raise _bad_row(path, lineno, line, columns) from None
        linenos.append(lineno)
        lines.append(line)
    if not columns:
        raise DataError(f"{path}: no header line (expected 't,<signal names>'; "
                        'the file has only comments)')
    if len(rows) < 2:
        raise DataError(f'{path}: {len(rows)} data rows, need at least 2 samples')
    data = np.array(rows, dtype=np.float64)
    _check_stamps(path, data, lines, linenos)
    return SampleStream(data[:, 0], columns[1:], data[:, 1:], meta, str(path),
                        lines=np.array(linenos))


def check_names(names: Sequence[str], where: str) -> None:
    """Raise DataError for signal names that would not read back unchanged."""
    for name in names:
        if name == 't':
            raise DataError(f"{where}: signal name 't' is reserved for the stamps")
        bad = [c for c in ',"#\r\n' if c in name]
        if not name or name != name.strip() or bad:
            raise DataError(f'{where}: signal name {name!r} cannot be written (it must be '
                            'non-empty, without surrounding blanks, commas, quotes, # or '
                            'newlines)')


def csv_lines(stream: SampleStream, where: str, comments: Sequence[str] = (),
              samples: bool = True) -> Iterator[str]:
    """
    Yield the lines (without newlines) of ``stream`` as a CSV sample file.

    Free-text ``comments`` come first (``# text``; they must not look like
    ``key: <json>``), then the meta as ``# key: <json>`` lines, the header and
    one row per sample at full precision (Python repr of the floats).
    Raises DataError for names or meta that would not read back; with
    ``samples`` (a sample file, not a table of results that may hold NaN) also
    for samples the readers would reject.
    """
    if samples:
        check_writable(stream, where)
    check_names(stream.names, where)
    for text in comments:
        yield '# ' + _one_line(text)
    for key, text in meta_json(stream.meta, where).items():
        yield f'# {key}: {text}'
    yield ','.join(('t', *stream.names))
    data = np.column_stack([stream.t, stream.values]).tolist()
    for row in data:
        yield ','.join(map(repr, row))


def write_csv(path: str | os.PathLike[str] | TextIO, stream: SampleStream,
              comments: Sequence[str] = (), samples: bool = True) -> None:
    """
    Write ``stream`` as a CSV sample file that read_csv reads back unchanged.

    The one CSV writer of the package (``tcs-simulate``, ``tcs-identify
    --out-csv``); lines as :func:`csv_lines`.  ``path`` is a file path (the
    file is replaced atomically) or an open text stream (e.g. sys.stdout);
    ``samples`` False writes a table of results (NaN allowed).
    """
    if not isinstance(path, (str, os.PathLike)):
        for line in csv_lines(stream, getattr(path, 'name', '<stream>'), comments,
                              samples):
            path.write(line + '\n')
        path.flush()
        return
    path = Path(path)
    text = '\n'.join(csv_lines(stream, str(path), comments, samples)) + '\n'
    try:
        with atomic_path(path) as tmp:
            tmp.write_text(text, encoding='utf-8')
    except OSError as err:
        raise DataError(f'{path}: cannot write ({err.strerror})') from None
