"""Sample streams: stamped multi-signal data, as read from any source."""

from __future__ import annotations

from dataclasses import dataclass, field
import json
import re
from typing import Any, NamedTuple, TYPE_CHECKING

import numpy as np

from .errors import DataError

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
    """

    t: np.ndarray
    names: tuple[str, ...]
    values: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)
    source: str = ''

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


class Problem(NamedTuple):
    """First bad sample: its index, column (0 for t, j + 1 for signal j) and reason."""

    index: int
    column: int
    reason: str


def first_bad_sample(t: np.ndarray, values: np.ndarray,
                     names: Sequence[str]) -> Problem | None:
    """Return the first sample that is not finite or not after its predecessor."""
    bad_t = np.flatnonzero(~np.isfinite(t))
    bad_v = np.flatnonzero(~np.isfinite(values).all(axis=1)) if values.size else bad_t[:0]
    steps = np.flatnonzero(~(np.diff(t) > 0)) + 1
    candidates = []
    if bad_t.size:
        i = int(bad_t[0])
        candidates.append(Problem(i, 0, f't is {float(t[i])!r}, not a finite number'))
    if bad_v.size:
        i = int(bad_v[0])
        j = int(np.flatnonzero(~np.isfinite(values[i]))[0])
        candidates.append(Problem(
            i, j + 1, f'{names[j]!r} is {float(values[i, j])!r}, not a finite number'))
    if steps.size:
        i = int(steps[0])
        if np.isfinite(t[i - 1]) and np.isfinite(t[i]):
            candidates.append(Problem(
                i, 0, f't={float(t[i])!r} is not after the previous t={float(t[i - 1])!r}'))
    return min(candidates, default=None)


def check_writable(stream: SampleStream, where: str) -> None:
    """Raise DataError if ``stream`` holds data the readers would reject."""
    if len(stream) < 2:
        raise DataError(f'{where}: only {len(stream)} samples, need at least 2')
    if not stream.names:
        raise DataError(f'{where}: the stream has no signals')
    problem = first_bad_sample(stream.t, stream.values, stream.names)
    if problem:
        raise DataError(f'{where}: sample {problem.index}: {problem.reason}')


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
