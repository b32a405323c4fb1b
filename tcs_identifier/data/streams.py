# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Sample streams: stamped multi-signal data, as read from any source."""

from __future__ import annotations

from dataclasses import dataclass, field
import json
import re
from typing import Any, TYPE_CHECKING

import numpy as np

from .errors import DataError
from .jointstate import seconds_to_ns

if TYPE_CHECKING:
    from collections.abc import Mapping, Sequence


@dataclass(eq=False)
class SampleStream:
    """
    Stamped samples of named signals.

    ``t`` holds N stamps in seconds, ``values`` the N x len(names) samples,
    ``meta`` free-form information about the data (for example ``system``,
    true ``parameters`` and ``inputs`` written by tcs-simulate) and
    ``source`` names where the data came from, for error messages.
    ``stamps_ns`` holds the stamps as recorded, in integer nanoseconds (a
    bag's header.stamp; None: ``t`` rounded to the nanosecond, see
    :attr:`ns`); ``lines`` the line of each sample in its file (CSV), for
    error messages; ``raws`` the recorded CDR bytes of each sample (a bag
    read with ``raw=True``).  Readers check the format only: NaN and Inf values and
    stamps out of order are handed over as they are, and the session that
    identifies them (:mod:`tcs_identifier.core.session`) decides.
    """

    t: np.ndarray
    names: tuple[str, ...]
    values: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)
    source: str = ''
    stamps_ns: np.ndarray | None = None
    lines: np.ndarray | None = None
    raws: list[bytes] | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        """Convert the fields to float arrays and check their shapes agree."""
        self.t = np.asarray(self.t, dtype=np.float64)
        self.names = tuple(str(x) for x in self.names)
        self.values = np.asarray(self.values, dtype=np.float64)
        if self.t.ndim != 1:
            raise ValueError(f'SampleStream t must be 1-D, got shape {self.t.shape}')
        if self.values.shape != (len(self.t), len(self.names)):
            raise ValueError(
                f'SampleStream values must have shape {(len(self.t), len(self.names))} '
                f'(samples, names), got {self.values.shape}')
        if len(set(self.names)) != len(self.names):
            raise ValueError(f'SampleStream names are not unique: {list(self.names)}')
        if self.stamps_ns is not None:
            self.stamps_ns = np.asarray(self.stamps_ns, dtype=np.int64)
            if self.stamps_ns.shape != self.t.shape:
                raise ValueError(f'SampleStream stamps_ns must have shape {self.t.shape}, '
                                 f'got {self.stamps_ns.shape}')

    @property
    def ns(self) -> np.ndarray:
        """Return the stamps in integer nanoseconds (as recorded, else ``t`` rounded)."""
        if self.stamps_ns is None:
            self.stamps_ns = seconds_to_ns(self.t)
        return self.stamps_ns

    def where(self, index: int) -> str:
        """Return where sample ``index`` is in the source: a CSV line or a message index."""
        if self.lines is not None:
            return f'{self.source}:{int(self.lines[index])}'
        return f'{self.source or "data"} message {index}'

    def rows(self, index: np.ndarray) -> SampleStream:
        """Return the stream of the samples ``index`` (stamps, lines and meta kept)."""
        return SampleStream(self.t[index], self.names, self.values[index], self.meta,
                            self.source, self.ns[index],
                            None if self.lines is None else self.lines[index])

    def __len__(self) -> int:
        """Return the number of samples."""
        return len(self.t)

    def columns(self, required: Sequence[str],
                mapping: Mapping[str, str] | None = None) -> np.ndarray:
        """
        Return the samples of the model signals ``required``, in that order.

        ``mapping`` maps a model signal name to the data's name for it; names
        not in the mapping are looked up as they are.  A missing name raises a
        DataError that lists the names the data has.
        """
        mapping = mapping or {}
        index = {name: i for i, name in enumerate(self.names)}
        wanted = [mapping.get(name, name) for name in required]
        missing = [
            repr(data) if data == name else f'{data!r} (for model signal {name!r})'
            for name, data in zip(required, wanted) if data not in index
        ]
        if missing:
            where = self.source or 'data'
            has = ', '.join(self.names) or 'no signals'
            raise DataError(f'{where}: no signal {", ".join(missing)}; the data has: {has}')
        return self.values[:, [index[x] for x in wanted]]


def check_writable(stream: SampleStream, where: str) -> None:
    """Raise DataError if ``stream`` cannot be written as samples (fewer than 2, no signals)."""
    if len(stream) < 2:
        raise DataError(f'{where}: only {len(stream)} samples, need at least 2')
    if not stream.names:
        raise DataError(f'{where}: the stream has no signals')


#: Metadata key names: what a CSV ``# key: <json>`` comment can carry.
META_KEY = re.compile(r'[A-Za-z_][A-Za-z0-9_.-]*$')


def json_default(value: Any) -> Any:
    """Convert the numpy values json cannot encode (for ``json.dumps(default=...)``)."""
    if isinstance(value, (np.ndarray, np.generic)):
        return value.tolist()
    raise TypeError(f'{type(value).__name__} is not JSON serializable')


def meta_json(meta: Mapping[str, Any], where: str) -> dict[str, str]:
    """Return each metadata value as one line of JSON; raise DataError for bad keys or values."""
    out = {}
    for key, value in meta.items():
        if not isinstance(key, str) or not META_KEY.match(key):
            raise DataError(f'{where}: metadata key {key!r} is not a name '
                            '(letters, digits, _ . -; not starting with a digit)')
        try:
            out[key] = json.dumps(value, default=json_default)
        except (TypeError, ValueError) as err:
            text = ' '.join(str(err).split())
            raise DataError(
                f'{where}: metadata {key!r} cannot be written as JSON ({text})') from None
    return out
