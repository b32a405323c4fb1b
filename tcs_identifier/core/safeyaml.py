# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
One YAML loader for every file and string a user gives (models, inputs, parameters).

``yaml.safe_load`` executes nothing, but it is not safe against the input a user can
write by mistake or on purpose:

* an alias bomb (``a: &a [x, x]``, ``b: &b [*a, *a]``, ...) is small on disk and small
  as a node graph, but expands exponentially as soon as anything walks it (``str()`` of
  a description, a JSON dump): :func:`load_yaml` counts the expanded size of the node
  graph first and refuses more than :data:`MAX_NODES` nodes, or a cycle;
* a document of megabytes, or nested thousands of levels deep, exhausts memory or the
  stack: refused above :data:`MAX_CHARS` characters or :data:`MAX_DEPTH` levels;
* YAML 1.1 reads ``1e300``, ``1e1`` and ``1.0e3`` as strings (it wants a dot and a
  signed exponent): :class:`Loader` reads them as numbers, as YAML 1.2 does;
* a file that is not UTF-8 gives a clear line instead of a UnicodeDecodeError;
* a key given twice in one mapping (``gamma: 1`` ... ``gamma: 3``) silently keeps the last
  value in PyYAML: :class:`Loader` refuses it, naming the key and both lines (a merge
  ``<<: *base`` may still be overridden by the mapping's own keys).

Every failure is a :class:`YamlError` whose message is one line naming the source.
"""

from __future__ import annotations

import os
import re
from typing import Any

import yaml

from ..errors import TcsError

__all__ = ['Loader', 'load_yaml', 'load_yaml_file', 'MAX_CHARS', 'MAX_DEPTH', 'MAX_NODES',
           'YamlError']

MAX_CHARS = 1_000_000
"""Largest document read, in characters (the shipped model files are about 3 kB)."""

MAX_NODES = 100_000
"""Largest number of YAML nodes after expanding every alias."""

MAX_DEPTH = 100
"""Deepest nesting of mappings and sequences."""

_FLOAT_12 = re.compile(r'^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$')


class YamlError(TcsError):
    """
    A YAML document could not be read; the message is one line naming its source.

    ``where`` names the source, ``problem`` says what is wrong (the message is both).
    """

    fields = ('where', 'problem')

    def __init__(self, where: str, problem: str) -> None:
        """Store the source and the problem; the message is ``where: problem``."""
        super().__init__('%s: %s' % (where, problem), where=where, problem=problem)


class _DuplicateKey(yaml.YAMLError):
    """A mapping gives one key twice (raised while constructing; see :class:`Loader`)."""

    def __init__(self, key: Any, line: int, first: int) -> None:
        super().__init__('line %d: duplicate key %r (first given at line %d); give each key '
                         'once' % (line, key, first))


class Loader(yaml.SafeLoader):
    """
    ``yaml.SafeLoader`` that reads YAML 1.2 floats (``1e1``, ``1.0e3``), refuses duplicate keys.

    A key given twice in one mapping raises (PyYAML keeps the last value silently);
    the keys a merge (``<<``) brings in may be overridden by the mapping's own keys.
    """

    def construct_mapping(self, node: yaml.Node, deep: bool = False) -> dict:
        """Construct a mapping; refuse a key that the mapping itself gives twice."""
        if isinstance(node, yaml.MappingNode):
            seen: dict[Any, int] = {}
            for key_node, _ in node.value:
                if key_node.tag == 'tag:yaml.org,2002:merge' or \
                        not isinstance(key_node, yaml.ScalarNode):
                    continue
                key = self.construct_object(key_node)
                line = key_node.start_mark.line + 1
                try:
                    if key in seen:
                        raise _DuplicateKey(key, line, seen[key])
                    seen[key] = line
                except TypeError:       # unhashable: the base class says so
                    continue
        return super().construct_mapping(node, deep=deep)


Loader.yaml_implicit_resolvers = {
    k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
for _first in list('-+0123456789.'):
    Loader.yaml_implicit_resolvers.setdefault(_first, []).insert(
        0, ('tag:yaml.org,2002:float', _FLOAT_12))


def _expanded_size(root: yaml.Node, where: str) -> int:
    """
    Count the nodes of ``root`` with every alias expanded; refuse cycles, depth, size.

    Shared nodes (aliases) are counted once per use, but computed once: the walk is
    linear in the node graph however large the expansion.
    """
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    active: set[int] = set()
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        children = _children(node)
        if done:
            active.discard(key)
            size[key] = 1 + sum(size[id(c)] for c in children)
            depth[key] = 1 + max((depth[id(c)] for c in children), default=0)
            if size[key] > MAX_NODES:
                raise YamlError(where, 'YAML document too large: more than %d nodes once its '
                                'aliases are expanded (an alias bomb?)' % MAX_NODES)
            if depth[key] > MAX_DEPTH:
                raise YamlError(where, 'YAML document nested more than %d levels deep' % MAX_DEPTH)
            continue
        if key in size:
            continue
        if key in active:
            raise YamlError(where, 'YAML document refers to itself (a recursive alias)')
        active.add(key)
        stack.append((node, True))
        stack.extend((c, False) for c in children if id(c) not in size)
    return size[id(root)]


def _children(node: yaml.Node) -> list[yaml.Node]:
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    if isinstance(node, yaml.MappingNode):
        return [x for pair in node.value for x in pair]
    return []


def _mark(exc: yaml.YAMLError) -> str:
    mark = getattr(exc, 'problem_mark', None)
    return 'line %d: ' % (mark.line + 1) if mark is not None else ''


def load_yaml(text: str, where: str) -> Any:
    """
    Parse one YAML document from ``text``; ``where`` names it in error messages.

    Returns what ``yaml.safe_load`` would, except that YAML 1.2 floats are numbers.
    Raises :class:`YamlError` (one line) for any document it refuses.
    """
    if not isinstance(text, str):
        raise YamlError(where, 'expected YAML text, got %s' % type(text).__name__)
    if len(text) > MAX_CHARS:
        raise YamlError(where, 'YAML document too large (%d characters, at most %d)'
                        % (len(text), MAX_CHARS))
    loader = None
    try:
        loader = Loader(text)
        node = loader.get_single_node()
        if node is None:
            return None
        _expanded_size(node, where)
        return loader.construct_document(node)
    except YamlError:
        raise
    except _DuplicateKey as exc:
        raise YamlError(where, str(exc)) from None
    except yaml.YAMLError as exc:
        problem = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
        raise YamlError(where, '%snot valid YAML: %s' % (_mark(exc), problem)) from None
    except RecursionError:
        raise YamlError(where, 'YAML document nested too deeply') from None
    except (ValueError, TypeError, OverflowError) as exc:
        # e.g. a timestamp or a number the constructor cannot build
        raise YamlError(where, 'not valid YAML: %s' % str(exc).splitlines()[0]) from None
    finally:
        if loader is not None:
            loader.dispose()


def load_yaml_file(path: str | os.PathLike[str]) -> Any:
    """Read a UTF-8 YAML file (see :func:`load_yaml`); a clear line if it is not UTF-8."""
    where = os.fspath(path)
    try:
        with open(path, 'rb') as f:
            raw = f.read(MAX_CHARS * 4 + 1)
    except OSError as exc:
        raise YamlError(where, 'cannot read: %s' % (exc.strerror or exc)) from None
    if len(raw) > MAX_CHARS * 4:
        raise YamlError(where, 'YAML file too large (more than %d bytes)' % (MAX_CHARS * 4))
    try:
        text = raw.decode('utf-8-sig')
    except UnicodeDecodeError as exc:
        raise YamlError(where, 'not UTF-8 text (byte 0x%02x at offset %d); save the file as '
                        'UTF-8' % (raw[exc.start], exc.start)) from None
    return load_yaml(text, where)
