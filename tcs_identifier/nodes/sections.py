# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Parameter files and node names: which section of a ``--params-file`` applies to a node.

rcl applies a section of a parameter file to the node whose fully qualified name matches
the section's key (``/**/identifier_node``, ``/robot1/identifier_node``, ``/**``; ``*``
stands for one name, ``**`` for any number), and silently ignores the rest.  A node
renamed on the command line (``-r __node:=pan_identifier``) would therefore lose the
shipped files' ``/**/identifier_node:`` section without a word.  Here:

* :func:`node_identity` reads the node's name and namespace from the ROS arguments
  (``__node:=``, ``__ns:=``, also node-targeted ``identifier_node:__node:=``);
* :func:`fallback_parameters` returns, for a renamed node, the parameters of the
  sections keyed by its **default** name: the node takes them where nothing (its own
  section, ``/**``, ``-p``) gives the parameter, so the shipped files keep working;
* :func:`missing_sections` warns, per file, when no section applies, naming the key the
  file would need.
"""

from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from tcs_identifier.core.safeyaml import load_yaml_file, YamlError

__all__ = ['fallback_parameters', 'matches', 'missing_sections', 'node_identity',
           'params_file_sections']

_PARAMS_KEY = 'ros__parameters'


def ros_arguments(argv: Sequence[str]) -> List[str]:
    """Return the arguments after ``--ros-args`` (until ``--``), of every ``--ros-args``."""
    out, inside = [], False
    for a in list(argv or ())[1:]:
        if a == '--ros-args':
            inside = True
        elif a == '--':
            inside = False
        elif inside:
            out.append(a)
    return out


def node_identity(argv: Sequence[str], default: str) -> Tuple[str, str]:
    """Return (node name, namespace) after the remappings of ``argv`` (namespace '' or /x)."""
    args = ros_arguments(argv)
    name, namespace = default, ''
    for i, a in enumerate(args[:-1]):
        if a not in ('-r', '--remap'):
            continue
        key, _, value = args[i + 1].partition(':=')
        target, _, key = key.rpartition(':')     # 'identifier_node:__node' targets a node
        if (target and target != default) or not value:
            continue
        if key == '__node':
            name = value
        elif key == '__ns':
            namespace = '/' + value.strip('/') if value.strip('/') else ''
    return name, namespace


def matches(key: str, fqn: str) -> bool:
    """Return True if the section ``key`` applies to the node ``fqn`` (rcl's wildcards)."""
    pattern = [t for t in ('/' + key.strip('/')).split('/') if t]
    tokens = [t for t in fqn.split('/') if t]

    def match(p: int, t: int) -> bool:
        if p == len(pattern):
            return t == len(tokens)
        if pattern[p] == '**':
            return any(match(p + 1, u) for u in range(t, len(tokens) + 1))
        if t < len(tokens) and pattern[p] in ('*', tokens[t]):
            return match(p + 1, t + 1)
        return False

    return match(0, 0)


def _files(argv: Sequence[str]) -> List[str]:
    args = ros_arguments(argv)
    return [args[i + 1] for i, a in enumerate(args[:-1]) if a == '--params-file']


def params_file_sections(argv: Sequence[str]) -> List[Tuple[str, Dict[str, object]]]:
    """Return (path, {section key: its mapping}) of every readable ``--params-file``."""
    out = []
    for path in _files(argv):
        try:
            data = load_yaml_file(path)
        except YamlError:
            continue        # rcl reports a file it cannot read
        if isinstance(data, Mapping):
            out.append((path, {str(k): v for k, v in data.items()}))
    return out


def _flatten(values: Mapping, prefix: str = '') -> Dict[str, object]:
    out: Dict[str, object] = {}
    for k, v in values.items():
        name = prefix + str(k)
        if isinstance(v, Mapping):
            out.update(_flatten(v, name + '.'))
        else:
            out[name] = v
    return out


def fallback_parameters(argv: Sequence[str], default: str) -> Dict[str, object]:
    """
    Return the parameters a renamed node takes from its default name's sections.

    Empty when the node keeps its default name (rcl applies those sections itself).
    Sections that apply to the renamed node too (``/**``) are left to rcl; later files
    win, as in rcl.
    """
    name, namespace = node_identity(argv, default)
    if name == default:
        return {}
    mine, theirs = '%s/%s' % (namespace, name), '%s/%s' % (namespace, default)
    out: Dict[str, object] = {}
    for _, sections in params_file_sections(argv):
        for key, body in sections.items():
            if matches(key, theirs) and not matches(key, mine) and isinstance(body, Mapping):
                params = body.get(_PARAMS_KEY)
                if isinstance(params, Mapping):
                    out.update(_flatten(params))
    return out


def missing_sections(argv: Sequence[str], default: str,
                     name: Optional[str] = None) -> List[str]:
    """
    Return one warning per parameter file with no section for the node.

    A misspelt section (``identifer_node:``) is otherwise ignored silently by rcl, and the
    node runs with its defaults.  ``default`` is the node's default name, whose sections
    apply to a renamed node too (:func:`fallback_parameters`).
    """
    own, namespace = node_identity(argv, default)
    own = name or own
    fqns = {'%s/%s' % (namespace, own), '%s/%s' % (namespace, default)}
    need = ' or '.join('/**/%s:' % n for n in dict.fromkeys((own, default)))
    return ['parameter file %s has no section for node %s/%s (sections: %s): its '
            'parameters do not apply to this node; key a section %s'
            % (path, namespace, own, ', '.join(sections) or 'none', need)
            for path, sections in params_file_sections(argv)
            if not any(matches(k, f) for k in sections for f in fqns)]
