# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The fleet table: per source (robot) its physical parameters, trust and outliers.

Read from the JSON Lines of ``tcs-identify DATA... --json`` (:func:`read_records`), the
records are grouped by (system, model) (:func:`summarize_fleet`).  Per group and physical
parameter, the fleet's centre and spread come from the **trusted** values only:

- centre m = median of the trusted values;
- spread s = max(1.4826 MAD, :data:`MIN_SPREAD` |m|), MAD = median |x - m| (1.4826 MAD
  estimates a standard deviation for normal data and ignores a few wild values);
- a trusted value is an **outlier** when |x - m| > :data:`THRESHOLD` s (the modified
  z-score rule of Iglewicz and Hoaglin); with fewer than :data:`MIN_SOURCES` trusted
  values nothing is judged (``outlier`` None).

The floor :data:`MIN_SPREAD` (0.5 % of the median) keeps a fleet of identical robots,
whose trusted estimates agree to far better than the trust rule's own tolerance (an
estimate is settled when it moves less than 1 % and its std is under 0.5 %), from calling
a 0.1 % difference an outlier.  An untrusted value is never shown as a number: its cell
carries its reason (the record's ``reasons``), and a record with ``error`` (the run
stopped or could not start) makes every cell of that source untrusted with that error.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import json
import math
from typing import Dict, Iterable, List, Optional, TextIO, Tuple

from ..errors import TcsError

#: Outlier threshold in spreads (modified z-score 3.5).
THRESHOLD = 3.5
#: Smallest spread, relative to the median.
MIN_SPREAD = 0.005
#: Fewest trusted values of a parameter for the outlier rule to judge.
MIN_SOURCES = 3
#: 1.4826 MAD is the standard deviation of normal data.
MAD_TO_STD = 1.4826


class FleetError(TcsError):
    """A fleet input that is not JSON Lines of tcs-identify records (one line, status 2)."""


@dataclass
class Cell:
    """One source's value of one physical parameter, as the fleet summary shows it."""

    value: Optional[float]          # None unless trusted (never shown otherwise)
    std: Optional[float]            # the law's standard deviation (rls), None otherwise
    trusted: bool
    reason: Optional[str]           # why not trusted
    score: Optional[float] = None   # (x - m) / s, trusted values of a judged parameter
    outlier: Optional[bool] = None  # None: not judged (untrusted, or too few trusted)


@dataclass
class Centre:
    """The fleet's median and spread of one parameter (over its trusted values)."""

    median: Optional[float]
    spread: Optional[float]
    trusted: int                    # how many trusted values
    judged: bool                    # at least MIN_SOURCES trusted values


@dataclass
class Group:
    """The sources identified with one model, one row each."""

    system: str
    model: str
    parameters: Tuple[str, ...]
    rows: List[Tuple[str, Dict[str, Cell]]] = field(default_factory=list)
    centres: Dict[str, Centre] = field(default_factory=dict)

    def outliers(self) -> List[Tuple[str, str]]:
        """Return the (source, parameter) pairs flagged as outliers."""
        return [(src, p) for src, cells in self.rows for p, c in cells.items() if c.outlier]


@dataclass
class Fleet:
    """The groups, and the sources whose record has no result at all (only an error)."""

    groups: List[Group]
    failed: List[Tuple[str, str]]   # (source, error)
    records: int


def read_records(stream: TextIO, where: str) -> List[dict]:
    """
    Return the records of a JSON Lines stream (blank lines skipped).

    Each line must be a JSON object with a ``source`` string; FleetError naming the line
    otherwise.
    """
    out = []
    for number, line in enumerate(stream, 1):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except ValueError as exc:
            raise FleetError('%s: line %d: not JSON (%s); expected the JSON Lines of '
                             'tcs-identify DATA... --json' % (where, number, exc)) from None
        if not isinstance(record, dict) or not isinstance(record.get('source'), str):
            raise FleetError('%s: line %d: not a record of tcs-identify DATA... --json (a '
                             'JSON object with "source")' % (where, number))
        if 'error' not in record and not isinstance(record.get('parameters'), dict):
            raise FleetError('%s: line %d: record of %s has neither "parameters" nor "error"'
                             % (where, number, record['source']))
        out.append(record)
    if not out:
        raise FleetError('%s: no record (expected the JSON Lines of tcs-identify DATA... '
                         '--json)' % where)
    return out


def _number(x) -> Optional[float]:
    if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
        return None
    return float(x)


def cell(record: dict, name: str) -> Cell:
    """Return the cell of physical parameter ``name`` of a record (the trust rule's verdict)."""
    value = _number((record.get('parameters') or {}).get(name))
    std = _number((record.get('parameters_std') or {}).get(name))
    if record.get('error'):
        return Cell(None, None, False, 'run failed: %s' % record['error'])
    if (record.get('trusted') or {}).get(name) is not True:
        reason = (record.get('reasons') or {}).get(name) or 'not trusted'
        return Cell(None, None, False, reason)
    if value is None:
        return Cell(None, None, False, 'undefined')
    return Cell(value, std, True, None)


def _median(xs: List[float]) -> float:
    xs = sorted(xs)
    k = len(xs) // 2
    return xs[k] if len(xs) % 2 else 0.5 * (xs[k - 1] + xs[k])


def centre(values: List[float]) -> Centre:
    """Return the median and the spread (floored) of trusted values."""
    if not values:
        return Centre(None, None, 0, False)
    m = _median(values)
    mad = _median([abs(x - m) for x in values])
    return Centre(m, max(MAD_TO_STD * mad, MIN_SPREAD * abs(m)), len(values),
                  len(values) >= MIN_SOURCES)


def judge(group: Group) -> None:
    """Set each parameter's centre and each trusted cell's score and outlier flag."""
    for p in group.parameters:
        cells = [cells[p] for _, cells in group.rows]
        c = centre([x.value for x in cells if x.trusted])
        group.centres[p] = c
        if not c.judged:
            continue
        for x in cells:
            if not x.trusted:
                continue
            d = x.value - c.median
            if c.spread > 0:
                x.score = d / c.spread
                x.outlier = abs(x.score) > THRESHOLD
            else:           # every trusted value is 0: only a value off 0 stands out
                x.score = 0.0 if d == 0 else math.copysign(math.inf, d)
                x.outlier = d != 0


def summarize_fleet(records: Iterable[dict]) -> Fleet:
    """Group the records by (system, model), build the cells, judge the outliers."""
    groups: Dict[Tuple[str, str], Group] = {}
    failed = []
    count = 0
    for r in records:
        count += 1
        params = r.get('parameters')
        if not isinstance(params, dict):
            failed.append((r['source'], str(r.get('error'))))
            continue
        key = (str(r.get('system')), str(r.get('model')))
        g = groups.get(key)
        if g is None:
            g = groups[key] = Group(key[0], key[1], tuple(params))
        elif tuple(params) != g.parameters:
            raise FleetError('%s: model %s with other physical parameters (%s) than earlier '
                             'records (%s)' % (r['source'], key[1], ', '.join(params),
                                               ', '.join(g.parameters)))
        g.rows.append((r['source'], {p: cell(r, p) for p in g.parameters}))
    for g in groups.values():
        judge(g)
    return Fleet(list(groups.values()), failed, count)
