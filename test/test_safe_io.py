# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""The safe YAML loader (core/safeyaml.py) and outputs that never lose a file (data/atomic.py)."""

import os
import time

import pytest

from tcs_identifier.core import expressions as ex
from tcs_identifier.core.safeyaml import load_yaml, load_yaml_file, MAX_NODES, YamlError
from tcs_identifier.data.atomic import atomic_path, check_outputs, OutputPathError

BOMB = '\n'.join(['a0: &a0 [x, x, x, x, x, x, x, x, x, x]'] + [
    'a%d: &a%d [*a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d, *a%d]'
    % ((i, i) + (i - 1,) * 10) for i in range(1, 9)] + ['description: *a8'])


@pytest.mark.parametrize('text,value', [('1e1', 10.0), ('1e300', 1e300), ('-2.5E-3', -2.5e-3),
                                        ('1.0e3', 1000.0), ('.5e1', 5.0), ('12', 12),
                                        ('1.5', 1.5), ('.inf', float('inf')), ('e1', 'e1'),
                                        ('1e', '1e'), ('1_000', 1000)])
def test_yaml_12_numbers(text, value):
    assert load_yaml('v: %s' % text, 'x')['v'] == value


def test_alias_bomb_is_refused_fast():
    start = time.monotonic()
    with pytest.raises(YamlError, match='more than %d nodes' % MAX_NODES):
        load_yaml(BOMB, 'bomb.yaml')
    assert time.monotonic() - start < 2.0


def test_ordinary_aliases_still_work():
    data = load_yaml('base: &b {gamma: 3.0}\nlaw:\n  <<: *b\n  power_window: 20.0\n', 'x')
    assert data['law'] == {'gamma': 3.0, 'power_window': 20.0}


@pytest.mark.parametrize('text,match', [
    ('a: &a [*a]', 'refers to itself'),
    ('[' * 500 + ']' * 500, 'nested'),
    ('a: [1, 2', 'not valid YAML'),
    ('x' * 1_000_001, 'too large'),
])
def test_refused_documents_give_one_line(text, match):
    with pytest.raises(YamlError, match=match) as info:
        load_yaml(text, 'f.yaml')
    assert '\n' not in str(info.value)
    assert str(info.value).startswith('f.yaml:')


def test_non_utf8_file(tmp_path):
    path = tmp_path / 'm.yaml'
    path.write_bytes('name: caf\xe9\n'.encode('latin-1'))
    with pytest.raises(YamlError, match=r'not UTF-8 text \(byte 0xe9 at offset 9\)'):
        load_yaml_file(path)


@pytest.mark.parametrize('text,match', [('-' * 10000 + 'x', 'too long'),
                                        ('+'.join(['x'] * 100000), 'too long'),
                                        ('-' * 1500 + 'x', 'nested too deeply'),
                                        ('x+' * 400 + 'x', 'nested too deeply')])
def test_huge_or_deep_expressions_give_a_short_line(text, match):
    with pytest.raises(ex.ExpressionError, match=match) as info:
        ex.parse(text, 'm.yaml: equation 1: output', ['x'])
    assert len(str(info.value)) < 120


def test_output_equal_to_input_is_refused(tmp_path):
    src = tmp_path / 'run.csv'
    src.write_text('data')
    os.link(src, tmp_path / 'hard.csv')
    (tmp_path / 'sym.csv').symlink_to(src)
    for out in (src, tmp_path / 'hard.csv', tmp_path / 'sym.csv', tmp_path / '.' / 'run.csv'):
        with pytest.raises(OutputPathError, match='is also an input'):
            check_outputs({'--out-csv': out}, [src])
    bag = tmp_path / 'bag'
    bag.mkdir()
    with pytest.raises(OutputPathError, match='is also an input'):
        check_outputs({'--out-csv': bag / 'x.csv'}, [bag])
    with pytest.raises(OutputPathError, match='name the same path'):
        check_outputs({'--out-csv': tmp_path / 'a', '--out-bag': tmp_path / 'a'}, [src])
    check_outputs({'--out-csv': tmp_path / 'out.csv', '--out-bag': None}, [src])
    assert src.read_text() == 'data'


def test_failing_write_leaves_the_file_as_it_was(tmp_path):
    out = tmp_path / 'out.csv'
    out.write_text('precious')
    with pytest.raises(RuntimeError):
        with atomic_path(out) as tmp:
            tmp.write_text('half')
            raise RuntimeError('boom')
    assert out.read_text() == 'precious'
    assert sorted(p.name for p in tmp_path.iterdir()) == ['out.csv']
    with atomic_path(out) as tmp:
        tmp.write_text('new')
    assert out.read_text() == 'new'
    assert sorted(p.name for p in tmp_path.iterdir()) == ['out.csv']


def test_folder_outputs_are_renamed_whole(tmp_path):
    out = tmp_path / 'bag'
    with pytest.raises(RuntimeError):
        with atomic_path(out, folder=True) as tmp:
            tmp.mkdir()
            (tmp / 'a').write_text('x')
            raise RuntimeError('boom')
    assert list(tmp_path.iterdir()) == []
    with atomic_path(out, folder=True) as tmp:
        tmp.mkdir()
        (tmp / 'a').write_text('x')
    assert (out / 'a').read_text() == 'x'
