# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""CSV sample files: round trip, metadata comments, and one test per bad input."""

import numpy as np
import pytest
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.models import load_model
from tcs_identifier.core.session import Session
from tcs_identifier.data import (
    DataError, read_csv, read_data, SampleStream, write_csv)

HEADER = 't,u,y\n'
#: A one-equation model of the two columns u, y.
LINEAR = {'name': 'linear', 'signals': ['u', 'y'],
          'equations': [{'name': 'e1', 'output': 'y', 'chi': 1.0, 'regressors': {'a': 'u'}}],
          'parameters': {'a_phys': 'a'}, 'law': {'type': 'gradient'},
          'excitation': {'window': 50.0}}


def stream(n=50, meta=None):
    t = 0.1 + np.arange(n) / 7.0
    values = np.column_stack([np.sin(3 * t), np.exp(-t) * 1e-17 + 1 / 3])
    return SampleStream(t, ('u', 'y'), values, meta or {})


def write(tmp_path, text, name='data.csv'):
    path = tmp_path / name
    path.write_text(text)
    return path


def error(path):
    with pytest.raises(DataError) as info:
        read_csv(path)
    message = str(info.value)
    assert '\n' not in message
    return message


def test_round_trip_is_exact(tmp_path):
    meta = {'system': 'tracking', 'parameters': {'a1': 2.5, 'b': [1, 2]},
            'inputs': {'u': 'sine(1.0, 0.5)'}}
    original = stream(meta=meta)
    path = tmp_path / 'out.csv'
    write_csv(path, original)
    back = read_csv(path)
    assert back.names == original.names
    assert np.array_equal(back.t, original.t)
    assert np.array_equal(back.values, original.values)
    assert back.meta == meta
    text = path.read_text().splitlines()
    assert text[:4] == ['# system: "tracking"',
                        '# parameters: {"a1": 2.5, "b": [1, 2]}',
                        '# inputs: {"u": "sine(1.0, 0.5)"}',
                        't,u,y']


def test_write_replaces_file_and_converts_numpy_meta(tmp_path):
    path = write(tmp_path, 'old contents')
    write_csv(path, stream(meta={'theta': np.array([1.0, 2.0]), 'k': np.float64(3.0)}))
    assert read_csv(path).meta == {'theta': [1.0, 2.0], 'k': 3.0}
    assert [x.name for x in tmp_path.iterdir()] == ['data.csv']


def test_comments_blank_lines_bom_and_crlf(tmp_path):
    text = ('\ufeff# tcs-simulate output\r\n# system: "corrector"\r\n\r\n'
            '# note: free text is only a comment\r\n'
            ' t , u ,y\r\n0,1,2\r\n# mid-file comment\r\n  \r\n1, 3 ,4e-3\r\n')
    back = read_csv(write(tmp_path, text))
    assert back.names == ('u', 'y')
    assert back.t.tolist() == [0.0, 1.0]
    assert back.values.tolist() == [[1.0, 2.0], [3.0, 0.004]]
    assert back.meta == {'system': 'corrector'}


def test_read_data_picks_csv(tmp_path):
    path = tmp_path / 'x.csv'
    write_csv(path, stream())
    assert read_data(path).names == ('u', 'y')
    other = write(tmp_path, 'whatever', 'x.txt')
    with pytest.raises(DataError, match=r'x\.txt: unknown kind of data file'):
        read_data(other)
    with pytest.raises(DataError, match=r'nothere\.csv: no such file'):
        read_data(tmp_path / 'nothere.csv')


def test_columns_order_mapping_and_missing():
    data = SampleStream([0.0, 1.0], ('y', 'u', 'x'), [[1, 2, 3], [4, 5, 6]], source='d.csv')
    assert data.columns(['u', 'y']).tolist() == [[2, 1], [5, 4]]
    assert data.columns(['in', 'out'], {'in': 'x', 'out': 'y'}).tolist() == [[3, 1], [6, 4]]
    with pytest.raises(DataError) as info:
        data.columns(['u', 'z', 'out'], {'out': 'w'})
    assert str(info.value) == (
        "d.csv: no signal 'z', 'w' (for model signal 'out'); the data has: y, u, x")


@pytest.mark.parametrize('text, expected', [
    ('', 'data.csv: empty file'),
    ('\n  \n', 'data.csv: empty file'),
    ('# system: "x"\n# just comments\n', 'data.csv: no header line'),
    ('time,u\n0,1\n1,2\n', "data.csv:1:1: first column is 'time', expected 't'"),
    ('# c\n0,1\n1,2\n', 'data.csv:2:1: no header line'),
    ('t,u,y,u\n0,1,2,3\n', "data.csv:1:7: duplicate column name 'u' (columns 2 and 4)"),
    ('t,u,,y\n', 'data.csv:1:5: column 3 has an empty name'),
    ('t\n0\n1\n', "data.csv:1:2: header names no signal columns after 't'"),
    (HEADER + '0,1,2\n1,2\n', 'data.csv:3:4: 2 cells, the header has 3 columns'),
    (HEADER + '0,1,2\n1,2,3,4\n', 'data.csv:3:7: 4 cells, the header has 3 columns'),
    (HEADER + '0,1,2\n1, abc,3\n', "data.csv:3:4: 'abc' in column 'u' is not a number"),
    (HEADER + '0,1,2\n1,2,\n', "data.csv:3:5: empty cell in column 'y' is not a number"),
    (HEADER + '0,1,2\n1,1_000,3\n', "data.csv:3:3: '1_000' in column 'u' is not a number"),
    (HEADER + '0,1,2\nInfinity,1,3\n',
     "data.csv:3:1: 'Infinity' in column 't': a stamp must be a finite number"),
    (HEADER + '0,1,2\nnan,1,3\n', "data.csv:3:1: 'nan' in column 't': a stamp must be a"),
    (HEADER + '0,1,2\n', 'data.csv: 1 data rows, need at least 2 samples'),
    (HEADER, 'data.csv: 0 data rows, need at least 2 samples'),
    ('# parameters: {"a": 1,\n' + HEADER,
     "data.csv:1:23: metadata 'parameters' is not valid JSON"),
    ('# system: "a"\n#system: "b"\n' + HEADER,
     "data.csv:2:1: metadata 'system' given twice (first on line 1)"),
])
def test_bad_input_names_file_line_and_column(tmp_path, text, expected):
    assert error(write(tmp_path, text)).startswith(str(tmp_path / expected))


def test_first_problem_in_file_order_is_reported(tmp_path):
    text = HEADER + '0,1,2\n-inf,1,2\n2,x,3\n'
    assert "data.csv:3:1: '-inf' in column 't'" in error(write(tmp_path, text))


@pytest.mark.parametrize('text, line, reason', [
    (HEADER + '0,1,2\n1,2,nan\n', 3, 'non_finite'),
    (HEADER + '0,1,2\n1,-inf,3\n', 3, 'non_finite'),
    (HEADER + '0,1,2\n0.5,1,2\n0.5,1,2\n', 4, 'duplicate'),
    (HEADER + '0,1,2\n# c\n-0.5,1,2\n', 4, 'older'),
])
def test_bad_samples_are_read_as_they_are_and_the_session_names_the_line(
        tmp_path, text, line, reason):
    # The reader checks the format only; the one sample path (Session) rejects the sample
    # and the stream says where it is in the file.
    stream = read_csv(write(tmp_path, text))
    assert stream.lines.tolist()[-1] == line
    session = Session(Identifier(load_model(LINEAR)), policy='stop')
    batch = session.feed_batch(stream.ns, stream.columns(('u', 'y')))
    assert batch.stop.reason == reason and batch.index.tolist() == list(range(batch.stop.index))
    assert stream.where(batch.stop.index) == f'{tmp_path / "data.csv"}:{line}'


def test_missing_unreadable_and_binary_files(tmp_path):
    assert error(tmp_path / 'none.csv') == f'{tmp_path / "none.csv"}: no such file'
    assert 'cannot read' in error(tmp_path)
    path = tmp_path / 'bin.csv'
    path.write_bytes(b't,u\n0,1\n1,\xff\n')
    assert error(path) == f'{path}:3:3: not UTF-8 text'


@pytest.mark.parametrize('names, meta, expected', [
    (('u', 'a,b'), {}, "signal name 'a,b' cannot be written"),
    (('u', ' y'), {}, "signal name ' y' cannot be written"),
    (('t', 'y'), {}, "signal name 't' is reserved"),
    (('u', 'y'), {'two words': 1}, "metadata key 'two words' is not a name"),
    (('u', 'y'), {'obj': object()}, "metadata 'obj' cannot be written as JSON"),
])
def test_write_refuses_what_would_not_read_back(tmp_path, names, meta, expected):
    data = SampleStream([0.0, 1.0], names, [[1, 2], [3, 4]], meta)
    with pytest.raises(DataError, match=expected):
        write_csv(tmp_path / 'w.csv', data)
    assert not list(tmp_path.iterdir())


def test_write_refuses_too_few_samples(tmp_path):
    with pytest.raises(DataError, match='only 1 samples, need at least 2'):
        write_csv(tmp_path / 'w.csv', SampleStream([0.0], ('u', 'y'), [[1.0, 2.0]]))


def test_write_keeps_bad_samples_for_the_session_to_judge(tmp_path):
    data = SampleStream([0.0, 0.0, 1.0], ('u', 'y'), [[1.0, 2.0], [1.0, 2.0], [np.inf, 2.0]])
    write_csv(tmp_path / 'w.csv', data)
    back = read_csv(tmp_path / 'w.csv')
    np.testing.assert_array_equal(back.t, data.t)
    np.testing.assert_array_equal(back.values, data.values)


def test_sample_stream_checks_shapes():
    with pytest.raises(ValueError, match='values must have shape'):
        SampleStream([0.0, 1.0], ('u',), [[1.0, 2.0], [3.0, 4.0]])
    with pytest.raises(ValueError, match='not unique'):
        SampleStream([0.0], ('u', 'u'), [[1.0, 2.0]])
