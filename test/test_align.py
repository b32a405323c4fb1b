# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""core/align.Aligner: master stamps, linear interpolation, max_age, max_wait, restarts."""

import pytest
from tcs_identifier.core.align import Aligner

MS = 1_000_000


def aligner(max_age=50 * MS, max_wait=200 * MS):
    # Signal 0 on the master 'm', signals 1 and 2 on 'o'.
    return Aligner({'m': [0], 'o': [1, 2]}, 'm', 3, max_age, max_wait)


def test_interpolates_between_the_bracketing_messages():
    a = aligner()
    a.add('o', 0, [0.0, 10.0])
    got = a.add('m', 10 * MS, [1.0])
    assert got.samples == []                       # waits for an 'o' message after it
    got = a.add('o', 40 * MS, [4.0, 6.0])
    (stamp, row), = got.samples
    assert stamp == 10 * MS
    assert row == pytest.approx([1.0, 1.0, 9.0], abs=1e-12)


def test_exact_stamp_is_taken_as_it_is():
    a = aligner()
    a.add('o', 0, [0.0, 0.0])
    a.add('o', 10 * MS, [2.0, 3.0])
    (stamp, row), = a.add('m', 10 * MS, [1.0]).samples
    assert list(row) == [1.0, 2.0, 3.0]


def test_bracket_farther_than_max_age_is_rejected_and_counted():
    a = aligner()
    a.add('o', 0, [0.0, 0.0])
    a.add('m', 30 * MS, [1.0])
    got = a.add('o', 90 * MS, [1.0, 1.0])          # 30 ms before, 60 ms after
    assert got.samples == [] and len(got.rejected) == 1
    assert 'max_age 0.05 s' in got.rejected[0]
    assert a.counts['stale'] == 1 and a.counts['aligned'] == 0


def test_first_master_sample_before_any_other_message_is_rejected():
    a = aligner()
    a.add('m', 0, [1.0])
    got = a.add('o', 5 * MS, [0.0, 0.0])
    assert 'no o message before the master stamp' in got.rejected[0]


def test_a_stopped_topic_rejects_after_max_wait():
    a = aligner()
    a.add('o', 0, [0.0, 0.0])
    a.add('o', 10 * MS, [0.0, 0.0])
    assert a.add('m', 20 * MS, [1.0]).rejected == []
    assert a.add('m', 200 * MS, [1.0]).rejected == []       # 180 ms: still waiting
    got = a.add('m', 221 * MS, [1.0])
    assert len(got.rejected) == 1 and 'within max_wait' in got.rejected[0]
    assert len(a.finish().rejected) == 2                     # the end: nothing more comes


def test_master_stamps_going_back_forget_the_others():
    a = aligner()
    a.add('o', 0, [0.0, 0.0])
    a.add('m', 5 * MS, [1.0])
    a.add('o', 10 * MS, [1.0, 1.0])
    a.add('m', 1 * MS, [2.0])
    assert a.counts['restarts'] == 1
    got = a.add('o', 2 * MS, [0.0, 0.0])
    assert got.samples == [] and 'before the master stamp' in got.rejected[0]


def test_many_messages_are_trimmed_and_stay_exact():
    a = aligner(max_age=10 * MS)
    out = []
    for k in range(2000):
        a.add('o', k * MS, [k * 0.5, -k * 1.0])
        if k % 3 == 1 and k > 2:
            out += a.add('m', k * MS - MS // 2, [float(k)]).samples
    out += a.finish().samples
    assert len(out) == len(range(4, 2000, 3))
    for stamp, row in out:
        t = stamp / MS
        assert row[1:] == pytest.approx([t * 0.5, -t], abs=1e-9)
    assert len(a._stamps['o']) < 200


def test_bad_columns_are_refused():
    with pytest.raises(ValueError, match='carry each of the 3 signals once'):
        Aligner({'m': [0], 'o': [1]}, 'm', 3, MS)
    with pytest.raises(ValueError, match="master topic 'x' carries no model signal"):
        Aligner({'m': [0, 1, 2]}, 'x', 3, MS)
    assert Aligner({'m': [0, 1, 2]}, 'm', 3, MS).max_wait_ns == 1_000_000_000   # default
