# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Open rosbag2 bags for reading, or the readable part of damaged ones.

rosbags opens intact bags.  When it refuses one (a recording that was not
closed, a file cut short, a damaged index) the MCAP files are scanned
record by record and every complete message before the damage is kept;
``Bag.damage`` then says what is wrong.
"""

from __future__ import annotations

from contextlib import contextmanager
from pathlib import Path
import re
from typing import Any, NamedTuple, TYPE_CHECKING

from .errors import DataError
from .mcapscan import scan_mcap
from .rosbagsapi import need_rosbags, Reader

if TYPE_CHECKING:
    from collections.abc import Collection, Iterator


def one_line(err: object) -> str:
    """Return an exception's text on one line (its type name if it has none)."""
    text = ' '.join(str(err).split())
    return text or type(err).__name__


class Bag:
    """An opened bag: its topics, message iteration and, if damaged, what is wrong."""

    def __init__(self, topics: dict[str, set[str]], damage: str = '') -> None:
        self.topics = topics
        self.damage = damage

    def messages(self, topics: Collection[str]) -> Iterator[tuple[Any, int, bytes]]:
        """Iterate over (channel, recording time in ns, raw CDR); channel.topic is the topic."""
        raise NotImplementedError

    def count(self, topic: str) -> int:
        """Return the number of messages the bag's index lists for a topic (0: unknown)."""
        return 0

    def mcap_files(self) -> list[Path]:
        """Return the uncompressed MCAP files of the bag, for a strict scan."""
        return []


class ReaderBag(Bag):
    """A bag rosbags could open."""

    def __init__(self, reader: Reader, damage: str = '') -> None:
        self.reader = reader
        topics: dict[str, set[str]] = {}
        for conn in reader.connections:
            topics.setdefault(conn.topic, set()).add(conn.msgtype)
        super().__init__(topics, damage)

    def messages(self, topics: Collection[str]) -> Iterator[tuple[Any, int, bytes]]:
        """Iterate over (connection, recording time in ns, raw CDR) of some topics."""
        conns = [x for x in self.reader.connections if x.topic in topics]
        return self.reader.messages(conns) if conns else iter(())

    def count(self, topic: str) -> int:
        """Return the number of messages the bag's index lists for a topic."""
        return sum(x.msgcount for x in self.reader.connections if x.topic == topic)

    def mcap_files(self) -> list[Path]:
        """Return the uncompressed MCAP files of the bag, for a strict scan."""
        path = Path(self.reader.path)
        if path.is_dir():
            return sorted(path.glob('*.mcap'), key=_natural)
        return [path] if path.suffix == '.mcap' else []


class _Channel(NamedTuple):
    """The channel of a salvaged message."""

    topic: str


class ScanBag(Bag):
    """The readable part of damaged MCAP files."""

    def __init__(self, paths: list[Path]) -> None:
        topics: dict[str, set[str]] = {}
        self.found: list[tuple[_Channel, int, bytes]] = []
        damage = ''
        for path in paths:
            scan = scan_mcap(path)
            channels = {}
            for key, (topic, msgtype) in scan.topics.items():
                topics.setdefault(topic, set()).add(msgtype)
                channels[key] = _Channel(topic)
            self.found.extend((channels[channel], stamp, raw)
                              for channel, stamp, raw in scan.messages if channel in channels)
            damage = scan.damage
            if damage:
                break
        self.found.sort(key=lambda x: x[1])
        super().__init__(topics, damage)

    def messages(self, topics: Collection[str]) -> Iterator[tuple[Any, int, bytes]]:
        """Iterate over (channel, recording time in ns, raw CDR) of some topics."""
        return (x for x in self.found if x[0].topic in topics)


def _natural(path: Path) -> list[int | str]:
    """Sort key putting name_2.mcap before name_10.mcap."""
    return [int(x) if x.isdigit() else x for x in re.split(r'(\d+)', path.name)]


def _try_reader(path: Path) -> tuple[ReaderBag | None, str]:
    """Open a bag with rosbags; return it, or None and why it failed."""
    try:
        reader = Reader(path)
        reader.open()
    except Exception as err:  # noqa: B902 - rosbags raises several kinds
        return None, one_line(err)
    return ReaderBag(reader), ''


def _salvage(path: Path, reason: str) -> Bag:
    """Open what is readable of a bag rosbags refused, or raise DataError."""
    if path.is_dir():
        files = sorted(path.glob('*.mcap'), key=_natural)
        dbs = sorted(path.glob('*.db3'), key=_natural)
        if not files and not dbs and not (path / 'metadata.yaml').exists():
            raise DataError(f'{path}: not a rosbag2 bag (the directory has no metadata.yaml, '
                            '.mcap or .db3 file)')
        if not files and len(dbs) == 1 and not (path / 'metadata.yaml').exists():
            bag, why = _try_reader(dbs[0])
            if bag:
                bag.damage = f'{path}: metadata.yaml is missing (recording not closed cleanly?)'
                return bag
            reason = why
    else:
        files = [path] if path.suffix == '.mcap' else []
    if not files:
        raise DataError(f'{path}: not a readable rosbag2 bag ({reason})')
    scanned = ScanBag(files)
    if not scanned.topics:
        raise DataError(f'{path}: not a readable rosbag2 bag ({scanned.damage or reason})')
    if path.is_dir() and not (path / 'metadata.yaml').exists():
        scanned.damage = scanned.damage or f'{path}: metadata.yaml is missing'
    scanned.damage = scanned.damage or reason
    return scanned


@contextmanager
def open_bag(path: Path) -> Iterator[Bag]:
    """Open a bag, or the readable part of a damaged one; raise DataError if neither."""
    need_rosbags()
    if not path.exists():
        raise DataError(f'{path}: no such file or directory')
    if not path.is_dir() and path.suffix not in ('.mcap', '.db3'):
        raise DataError(f'{path}: not a rosbag2 bag (expected a bag directory, '
                        'a .mcap or a .db3 file)')
    opened, reason = _try_reader(path)
    bag = opened or _salvage(path, reason)
    try:
        yield bag
    finally:
        if isinstance(bag, ReaderBag):
            bag.reader.close()


def guarded(messages: Iterator[tuple[Any, int, bytes]],
            errors: list[Exception]) -> Iterator[tuple[Any, int, bytes]]:
    """Yield the messages; on a storage error, record it and stop."""
    try:
        yield from messages
    except Exception as err:  # noqa: B902 - storage errors part way through
        errors.append(err)
