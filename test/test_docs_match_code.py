# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The docs name what the code declares: scripts, options, parameters, topics, services.

- every console script of setup.py is in the README;
- every option of every command's parser (``--help`` shows it) is in the README or docs/;
- every parameter a node declares is in that node's parameter tables (docs/nodes.md for
  plant_node and identifier_node, docs/bags.md for recorder and bag_player), and every
  name those tables list is declared (for one of the systems or models): no stale row;
- every topic and service a node offers or subscribes to is named in its section.
"""

import argparse
import importlib
from pathlib import Path
import re
import tempfile

import pytest
from rclpy.parameter import Parameter

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / 'README.md').read_text()
DOCS = README + '\n'.join(p.read_text() for p in sorted((ROOT / 'docs').glob('*.md')))
SCRIPTS = dict(re.findall(r"'([\w-]+) = (tcs_identifier\.[\w.]+):main'",
                          (ROOT / 'setup.py').read_text()))
#: Parameters every rclpy node has, documented by ROS itself.
RCLPY = {'use_sim_time', 'start_type_description_service'}
#: node: (docs file, heading of its section), and the configurations to build it in.
NODES = {
    'plant_node': ('nodes.md', '## plant_node',
                   [{}, {'system': 'corrector'}, {'system': 'layered'}]),
    'identifier_node': ('nodes.md', '## identifier_node', [{}, {'model': 'corrector'}]),
    'recorder': ('bags.md', '## Recording: `recorder`', [{'output': None}]),
    'bag_player': ('bags.md', '## Live replay: `bag_player`',
                   [{'bag': str(ROOT / 'bags' / 'tracking_rich')}]),
}


def section(doc, heading):
    """Return the text of ``docs/doc`` from ``heading`` to the next heading of its level."""
    text = (ROOT / 'docs' / doc).read_text()
    start = text.index(heading + '\n')
    level = heading.split(' ')[0] + ' '
    end = text.find('\n' + level, start + len(heading))
    return text[start:] if end < 0 else text[start:end]


def documented_parameters(text):
    """Return the names in the ``name``/``parameter`` column of every table of ``text``."""
    names, column = [], None
    for line in text.splitlines():
        if not line.startswith('|'):
            column = None
            continue
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if column is None:
            column = next((i for i, c in enumerate(cells) if c in ('name', 'parameter')), -1)
            continue
        if column < 0 or column >= len(cells) or set(cells[0]) <= set('-: '):
            continue
        full = None
        for token in re.findall(r'`([^`]+)`', cells[column]):
            if token.startswith('.') and full:      # `source.<s>.topic`, `.type`: same stem
                token = full.rsplit('.', 1)[0] + token
            names.append(token)
            full = token
    return names


def matches(name, documented):
    """Return True if ``name`` is a documented name or fits a pattern like ``chi.<eq>``."""
    for d in documented:
        pattern = re.escape(d).replace(r'\<', '<').replace(r'\>', '>')
        if re.fullmatch(re.sub(r'<[^>]+>', '.+', pattern), name):
            return True
    return False


def foreign_law_options():
    """Return the ``law.<option>`` parameters only laws of other modules declare (plug-ins)."""
    from tcs_identifier.core.laws import LAWS

    def options(shipped):
        return {'law.' + o.name for cls in LAWS.values()
                if cls.__module__.startswith('tcs_identifier.') == shipped for o in cls.options}
    return options(False) - options(True)


def build(node, context, overrides, tmp):
    """Return the node built in ``context`` with ``overrides`` (None: a fresh path)."""
    from tcs_identifier.nodes.bag_player import BagPlayer
    from tcs_identifier.nodes.identifier_node import IdentifierNode
    from tcs_identifier.nodes.plant_node import PlantNode
    from tcs_identifier.nodes.recorder import Recorder
    cls = {'plant_node': PlantNode, 'identifier_node': IdentifierNode, 'recorder': Recorder,
           'bag_player': BagPlayer}[node]
    values = {k: (v if v is not None else tempfile.mkdtemp(dir=tmp) + '/rec')
              for k, v in overrides.items()}
    return cls(context=context,
               parameter_overrides=[Parameter(k, value=v) for k, v in values.items()])


def test_every_console_script_is_in_the_readme():
    assert len(SCRIPTS) >= 11
    missing = [s for s in SCRIPTS if not re.search('`%s[` ]' % re.escape(s), README)]
    assert not missing, missing


def _options(parser):
    out = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for sub in action.choices.values():
                out += _options(sub)
        elif action.help != argparse.SUPPRESS:
            out += [o for o in action.option_strings
                    if o.startswith('--') and o not in ('--help', '--version')]
    return out


@pytest.mark.parametrize('script', sorted(s for s in SCRIPTS if s.startswith('tcs-')))
def test_every_command_option_is_documented(script):
    parser = importlib.import_module(SCRIPTS[script]).build_parser()
    assert parser.prog == script
    options = _options(parser)
    assert options
    missing = [o for o in options if not re.search(re.escape(o) + r'(?![\w-])', DOCS)]
    assert not missing, (script, missing)


@pytest.mark.parametrize('node', sorted(NODES))
def test_node_parameters_topics_and_services_are_documented(node, context, tmp_path):
    doc, heading, configurations = NODES[node]
    text = section(doc, heading)
    listed = documented_parameters(text)
    assert listed, 'no parameter table found under %r in docs/%s' % (heading, doc)
    declared, names = set(), set()
    for overrides in configurations:
        made = build(node, context, overrides, tmp_path)
        try:
            declared |= set(made._parameters) - RCLPY
            names |= {e.topic_name for e in list(made.publishers) + list(made.subscriptions)}
            names |= {s.srv_name for s in made.services if s.srv_name.startswith('~/')}
        finally:
            made.destroy_node()
    declared -= foreign_law_options()
    undocumented = sorted(p for p in declared if not matches(p, listed))
    assert not undocumented, '%s declares but docs/%s does not list: %s' % (
        node, doc, undocumented)
    stale = sorted(p for p in listed if '<' not in p and p not in declared)
    assert not stale, 'docs/%s lists for %s what it does not declare: %s' % (doc, node, stale)
    names -= {'/parameter_events', '/rosout'}
    unnamed = sorted(n for n in names if '`%s`' % n.lstrip('/') not in text
                     and '`%s`' % n not in text)
    assert not unnamed, '%s: not named under %r: %s' % (node, heading, unnamed)
