# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Salvage scan of damaged MCAP files.

rosbags needs an intact MCAP footer to open a file.  A recording that was
killed, or a file cut short, has none.  This module walks the records from
the start of the file, following the MCAP format specification, and
returns every complete message before the first damaged or missing byte.
Only used after rosbags has refused a file.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
import struct
import sys
from zlib import crc32

MAGIC = b'\x89MCAP0\r\n'
SCHEMA, CHANNEL, MESSAGE, CHUNK, DATA_END, FOOTER = 0x03, 0x04, 0x05, 0x06, 0x0F, 0x02
#: Record kinds allowed in the data section, and inside a chunk.
TOP_LEVEL = frozenset(range(0x01, 0x10))
IN_CHUNK = frozenset((SCHEMA, CHANNEL, MESSAGE))


class Damage(Exception):
    """The file cannot be read past this point; the text says where and why."""


@dataclass
class Scan:
    """What a salvage scan found: topics, messages in file order, and the damage."""

    topics: dict[int, tuple[str, str]] = field(default_factory=dict)
    messages: list[tuple[int, int, bytes]] = field(default_factory=list)
    damage: str = ''


def decompress(data: bytes, compression: str, size: int) -> bytes:
    """Return the records of a compressed chunk (zstd or lz4); Damage for other kinds."""
    if compression == '':
        return data
    if compression == 'zstd':
        if sys.version_info >= (3, 14):  # pragma: no cover
            from compression import zstd
        else:
            from backports import zstd
        return zstd.decompress(data)
    if compression == 'lz4':
        from lz4.frame import decompress
        return decompress(data)
    raise Damage(f'unsupported chunk compression {compression!r}')


class _Records:
    """Walk the MCAP records of a buffer, collecting topics and messages into a Scan."""

    def __init__(self, data: memoryview, scan: Scan, schemas: dict[int, str]) -> None:
        self.data = data
        self.scan = scan
        self.schemas = schemas

    def string(self, pos: int) -> tuple[str, int]:
        size, = struct.unpack_from('<I', self.data, pos)
        end = pos + 4 + size
        if end > len(self.data):
            raise struct.error('string runs past the record')
        return bytes(self.data[pos + 4:end]).decode(), end

    def walk(self, pos: int, end: int, where: str, in_chunk: bool) -> int:
        """Read records from ``pos`` to ``end``; return the offset after the last one."""
        data = self.data
        allowed = IN_CHUNK if in_chunk else TOP_LEVEL
        while pos < end:
            if pos + 9 > end:
                raise Damage(f'{where}: truncated record header at byte {pos}')
            op = data[pos]
            size, = struct.unpack_from('<Q', data, pos + 1)
            body = pos + 9
            if op not in allowed:
                raise Damage(f'{where}: unexpected record kind 0x{op:02x} at byte {pos}')
            if op in (DATA_END, FOOTER):
                return pos
            if body + size > end:
                if op == CHUNK and not in_chunk:
                    try:
                        self.chunk(body, end, where, truncated=True)
                    except (struct.error, UnicodeDecodeError):
                        pass
                raise Damage(f'{where}: record at byte {pos} is cut off '
                             f'({body + size - end} of {size} bytes missing)')
            try:
                self.record(op, body, body + size, where)
            except (struct.error, UnicodeDecodeError, ValueError) as err:
                raise Damage(f'{where}: bad record at byte {pos} ({err})') from None
            pos = body + size
        return pos

    def record(self, op: int, pos: int, end: int, where: str) -> None:
        data = self.data
        if op == SCHEMA:
            key, = struct.unpack_from('<H', data, pos)
            name, _ = self.string(pos + 2)
            self.schemas[key] = name
        elif op == CHANNEL:
            key, schema = struct.unpack_from('<HH', data, pos)
            topic, _ = self.string(pos + 4)
            self.scan.topics[key] = (topic, self.schemas.get(schema, ''))
        elif op == MESSAGE:
            channel, _, log_time, _ = struct.unpack_from('<HIQQ', data, pos)
            if channel not in self.scan.topics:
                raise ValueError(f'message on unknown channel {channel}')
            self.scan.messages.append((channel, log_time, bytes(data[pos + 22:end])))
        elif op == CHUNK:
            self.chunk(pos, end, where, truncated=False)

    def chunk(self, pos: int, end: int, where: str, truncated: bool) -> None:
        """Read the records of a chunk; of a cut-off chunk, those that are complete."""
        start = pos - 9
        size, crc = struct.unpack_from('<QI', self.data, pos + 16)
        compression, pos = self.string(pos + 28)
        length, = struct.unpack_from('<Q', self.data, pos)
        pos += 8
        if not compression:
            if not truncated and crc and crc32(self.data[pos:pos + length]) != crc:
                raise ValueError('chunk CRC does not match its contents')
            try:
                self.walk(pos, min(end, pos + length), where, in_chunk=True)
            except Damage:
                if not truncated:
                    raise
            return
        if truncated:
            return
        raw = decompress(bytes(self.data[pos:pos + length]), compression, size)
        if len(raw) != size or (crc and crc32(raw) != crc):
            raise ValueError('chunk size or CRC does not match its contents')
        inner = _Records(memoryview(raw), self.scan, self.schemas)
        inner.walk(0, len(raw), f'{where}: chunk at byte {start}: uncompressed', in_chunk=True)


def scan_mcap(path: Path) -> Scan:
    """Read what can be read of an MCAP file; ``damage`` says where reading stopped."""
    scan = Scan()
    try:
        data = memoryview(path.read_bytes())
    except OSError as err:
        scan.damage = f'{path}: cannot read ({err.strerror})'
        return scan
    if bytes(data[:8]) != MAGIC:
        scan.damage = f'{path}: not an MCAP file (no MCAP magic at the start)'
        return scan
    records = _Records(data, scan, {})
    try:
        stop = records.walk(8, len(data), str(path), in_chunk=False)
    except Damage as err:
        scan.damage = str(err)
        return scan
    if stop >= len(data):
        scan.damage = f'{path}: file ends after byte {len(data)} without the MCAP footer'
    elif len(data) < 8 or bytes(data[-8:]) != MAGIC:
        scan.damage = f'{path}: the summary after byte {stop} is damaged or cut off'
    return scan
