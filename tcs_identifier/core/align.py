# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Samples from several topics aligned on one time base: the stamps of a master topic.

A real plant publishes its signals apart (commands on one topic, measured joints on
another, each at its own rate and with its own stamps).  The identifier needs one sample
of every model signal at each time t of eqs 35-37, so the :class:`Aligner` makes them:

- every message of the **master** topic gives one sample at its stamp; the signals it
  carries are taken as they are;
- every other topic's signals are **interpolated linearly** between its two messages
  whose stamps bracket the master stamp (a message at exactly that stamp is taken as it
  is); no extrapolation;
- a master sample is **rejected and counted** (``stale``) when a bracketing message is
  further than ``max_age_ns`` from it (the other topic has a gap or is too slow), or
  when no message of that topic at or after its stamp has arrived by the time the master
  stamps have moved more than ``max_wait_ns`` past it (the topic stopped or lags; while
  waiting, the master samples are held, so the identifier lags by up to ``max_wait``);
- a master stamp before the previous one (a bag replayed in a loop, a restarted plant)
  forgets the other topics' buffers and goes on: the session's gate judges the stamp.

Linear interpolation of a signal with second derivative bounded by ``M`` between
messages ``h`` seconds apart errs by at most ``M h^2 / 8`` (docs/nodes.md, "Signals from
several topics").  Messages are handed over in arrival order (live) or recording order
(a bag), so the node and ``tcs-identify --source`` align the same way with the same
code.  Stamps are integer nanoseconds.  No rclpy.
"""

from bisect import bisect_left, insort
from collections import deque
from dataclasses import dataclass
from typing import Deque, Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

__all__ = ['Aligned', 'Aligner', 'CAUSES', 'DEFAULT_MAX_AGE_S', 'DEFAULT_MAX_WAIT_S', 'Rejection',
           'rejection_summary', 'SECONDS_RANGE']

#: Default largest distance between a master stamp and an interpolating message [s].
DEFAULT_MAX_AGE_S = 0.1
#: Default longest wait, in master stamps, for another topic's message [s].
DEFAULT_MAX_WAIT_S = 1.0
#: Admissible range of ``max_age`` and ``max_wait`` [s] (the node's parameters and the
#: commands' options: one range).
SECONDS_RANGE = (1e-9, 1e6)
#: Buffered messages dropped at once when a buffer is trimmed.
_TRIM = 64


#: Why a master sample is rejected, by cause key ('%s': the other topic).
CAUSES = {
    'max_wait': 'no %s message at or after the master stamp within max_wait (the topic '
                'stopped or lags)',
    'before_first': 'no %s message before the master stamp (the topic starts later)',
    'max_age': '%s messages bracketing the master stamp farther than max_age (a gap in the '
               'topic)',
}


class Rejection(str):
    """
    One rejected master sample: its one-line text, with ``stamp_ns``, ``topic``, ``cause``.

    ``cause`` is a key of :data:`CAUSES`; the text is what the node logs.
    """

    stamp_ns: int
    topic: str
    cause: str

    def __new__(cls, stamp_ns: int, topic: str, cause: str, reason: str) -> 'Rejection':
        """Make the text ``sample at <stamp> ns rejected: <reason>``."""
        self = super().__new__(cls, 'sample at %d ns rejected: %s' % (stamp_ns, reason))
        self.stamp_ns, self.topic, self.cause = int(stamp_ns), topic, cause
        return self


def rejection_summary(aligner: 'Aligner', rejected: Sequence[Rejection]) -> dict:
    """
    Return what the alignment did (``tcs-identify --json`` key ``alignment``).

    ``master``, ``master_samples`` (master messages), ``aligned``, ``rejected`` (counts)
    and ``causes``: per cause and topic, ``cause`` (text), ``topic``, ``count``,
    ``first_t`` and ``last_t`` (the first and last rejected master stamp [s]) and
    ``first`` (the first rejection's line), in order of first occurrence.
    """
    causes: Dict[Tuple[str, str], dict] = {}
    for r in rejected:
        key = (getattr(r, 'cause', ''), getattr(r, 'topic', ''))
        entry = causes.get(key)
        t = getattr(r, 'stamp_ns', 0) / 1e9
        if entry is None:
            text = CAUSES[key[0]] % key[1] if key[0] in CAUSES else str(r)
            causes[key] = {'cause': text, 'topic': key[1], 'count': 1, 'first_t': t,
                           'last_t': t, 'first': str(r)}
        else:
            entry['count'] += 1
            entry['first_t'] = min(entry['first_t'], t)
            entry['last_t'] = max(entry['last_t'], t)
    return {'master': aligner.master, 'master_samples': aligner.messages[aligner.master],
            'aligned': aligner.counts['aligned'], 'rejected': len(rejected),
            'causes': list(causes.values())}


@dataclass
class Aligned:
    """What :meth:`Aligner.add` decided: ready samples (stamp ns, row) and rejections."""

    samples: List[Tuple[int, np.ndarray]]
    rejected: List[Rejection]


class Aligner:
    """
    Align the messages of several topics on the stamps of ``master`` (module docstring).

    ``columns`` maps each topic to the indices (in the model's signal order, ``n``
    signals) of the values its messages carry, in the order :meth:`add` receives them.
    """

    def __init__(self, columns: Mapping[str, Sequence[int]], master: str, n: int,
                 max_age_ns: int, max_wait_ns: Optional[int] = None) -> None:
        """Check the topics cover every signal once; ValueError names what is wrong."""
        if master not in columns:
            raise ValueError('master topic %r carries no model signal (topics: %s)'
                             % (master, ', '.join(sorted(columns))))
        seen = sorted(i for cols in columns.values() for i in cols)
        if seen != list(range(n)):
            raise ValueError('the topics must carry each of the %d signals once, got %s'
                             % (n, seen))
        if max_age_ns <= 0:
            raise ValueError('max_age must be > 0, got %r ns' % max_age_ns)
        self.master = master
        self.n = n
        self.max_age_ns = int(max_age_ns)
        self.max_wait_ns = int(max_wait_ns if max_wait_ns is not None
                               else max(max_age_ns, DEFAULT_MAX_WAIT_S * 1e9))
        self._columns = {t: np.asarray(c, dtype=np.intp) for t, c in columns.items()}
        self._others = tuple(t for t in columns if t != master)
        self._stamps: Dict[str, List[int]] = {t: [] for t in self._others}
        self._values: Dict[str, Dict[int, np.ndarray]] = {t: {} for t in self._others}
        self._pending: Deque[Tuple[int, np.ndarray]] = deque()
        self._last_master: Optional[int] = None
        #: Counts: ``aligned`` samples made, ``stale`` master samples rejected,
        #: ``restarts`` master stamps that went back, ``messages`` per topic.
        self.counts: Dict[str, int] = {'aligned': 0, 'stale': 0, 'restarts': 0}
        self.messages: Dict[str, int] = dict.fromkeys(columns, 0)

    @property
    def topics(self) -> Tuple[str, ...]:
        """Return the topics, master first."""
        return (self.master,) + self._others

    def add(self, topic: str, stamp_ns: int, values: Sequence[float]) -> Aligned:
        """Take one message of ``topic`` (its values in ``columns`` order); see module doc."""
        stamp_ns = int(stamp_ns)
        self.messages[topic] += 1
        if topic == self.master:
            if self._last_master is not None and stamp_ns < self._last_master:
                self._restart()
            self._last_master = stamp_ns
            row = np.full(self.n, np.nan)
            row[self._columns[topic]] = values
            self._pending.append((stamp_ns, row))
        else:
            stamps = self._stamps[topic]
            if stamp_ns not in self._values[topic]:
                insort(stamps, stamp_ns)
            self._values[topic][stamp_ns] = np.asarray(values, dtype=np.float64)
        return self._decide(final=False)

    def finish(self) -> Aligned:
        """Decide every pending master sample (the end of a bag): no more messages come."""
        return self._decide(final=True)

    def _restart(self) -> None:
        """Forget the other topics' messages and the pending samples (stamps went back)."""
        self.counts['restarts'] += 1
        self._pending.clear()
        for t in self._others:
            self._stamps[t].clear()
            self._values[t].clear()

    def _decide(self, final: bool) -> Aligned:
        out = Aligned([], [])
        while self._pending:
            stamp, row = self._pending[0]
            waiting = False
            reason = None
            for topic in self._others:
                got = self._interpolate(topic, stamp)
                if got is None:
                    newest = self._last_master
                    if final or newest - stamp > self.max_wait_ns:
                        reason = ('max_wait', topic, 'no %s message at or after the master '
                                  'stamp within max_wait' % topic)
                        break
                    waiting = True
                    break
                if isinstance(got, tuple):
                    reason = got
                    break
                row[self._columns[topic]] = got
            if waiting:
                break
            self._pending.popleft()
            if reason is None:
                self.counts['aligned'] += 1
                out.samples.append((stamp, row))
            else:
                self.counts['stale'] += 1
                out.rejected.append(Rejection(stamp, reason[1], reason[0], reason[2]))
            self._trim(stamp)
        return out

    def _interpolate(self, topic: str, stamp: int):
        """
        Return ``topic``'s values at ``stamp``, None to wait, or a rejection (cause, topic, text).

        Linear between the bracketing messages a <= stamp <= b.
        """
        stamps = self._stamps[topic]
        i = bisect_left(stamps, stamp)
        if i == len(stamps):
            return None
        values = self._values[topic]
        b = stamps[i]
        if b == stamp:
            return values[b]
        if i == 0:
            return 'before_first', topic, 'no %s message before the master stamp' % topic
        a = stamps[i - 1]
        if stamp - a > self.max_age_ns or b - stamp > self.max_age_ns:
            return ('max_age', topic, '%s messages bracketing it are %.6g s and %.6g s away '
                    '(max_age %.6g s)' % (topic, (stamp - a) / 1e9, (b - stamp) / 1e9,
                                          self.max_age_ns / 1e9))
        w = (stamp - a) / (b - a)
        return values[a] + w * (values[b] - values[a])

    def _trim(self, stamp: int) -> None:
        """Drop messages no later master stamp (>= ``stamp``) can need."""
        for topic in self._others:
            stamps = self._stamps[topic]
            i = bisect_left(stamps, stamp) - 1     # keep the last message before ``stamp``
            if i >= _TRIM:
                values = self._values[topic]
                for s in stamps[:i]:
                    del values[s]
                del stamps[:i]
