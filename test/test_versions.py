# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""One version, one set of supported ranges: setup.py, package.xml, CHANGELOG, requirements."""

import ast
from pathlib import Path
import re
import xml.etree.ElementTree as ET

from packaging.requirements import Requirement
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
#: package.xml's rosdep keys of the requirements with a declared lower bound.
ROSDEP = {'numpy': 'python3-numpy', 'numba': 'python3-numba', 'scipy': 'python3-scipy',
          'pyyaml': 'python3-yaml'}


def setup_keywords():
    """Return the literal keyword arguments of setup.py's setup() call."""
    tree = ast.parse((ROOT / 'setup.py').read_text())
    call = next(n for n in ast.walk(tree) if isinstance(n, ast.Call)
                and getattr(n.func, 'id', '') == 'setup')
    return {k.arg: k.value.value for k in call.keywords if isinstance(k.value, ast.Constant)}


def package_xml():
    return ET.parse(ROOT / 'package.xml').getroot()


def requirements():
    """Return requirements.txt's requirements by lower-case name."""
    out = {}
    for line in (ROOT / 'requirements.txt').read_text().splitlines():
        line = line.split('#')[0].strip()
        if line:
            req = Requirement(line)
            out[req.name.lower()] = req
    return out


def pins(name):
    """Return the == pins of a constraints file by lower-case name."""
    out = {}
    for line in (ROOT / name).read_text().splitlines():
        line = line.split('#')[0].strip()
        if line:
            pkg, _, version = line.partition('==')
            out[pkg.strip().lower()] = Version(version.strip())
    return out


def lower_bound(req):
    return next(Version(s.version) for s in req.specifier if s.operator == '>=')


def test_setup_py_package_xml_and_changelog_agree_on_the_version():
    version = package_xml().findtext('version')
    assert re.fullmatch(r'\d+\.\d+\.\d+', version), version
    assert setup_keywords()['version'] == version
    headings = re.findall(r'^(\S.*)\n-+$', (ROOT / 'CHANGELOG.rst').read_text(), re.M)
    assert headings, 'CHANGELOG.rst has no section'
    released = [h.split()[0] for h in headings if h != 'Forthcoming']
    assert headings[0] == 'Forthcoming' or released[0] == version, headings[0]
    assert all(Version(v) <= Version(version) for v in released), released
    assert released == sorted(released, key=Version, reverse=True)


def test_setup_py_and_package_xml_name_the_same_maintainer_and_licence():
    root = package_xml()
    kw = setup_keywords()
    maintainer = root.find('maintainer')
    assert (kw['maintainer'], kw['maintainer_email']) == (
        maintainer.text, maintainer.get('email'))
    assert kw['license'] == root.findtext('license')


def test_the_lowest_versions_are_the_lower_bounds_everywhere():
    """constraints-lowest.txt pins each requirement's lower bound, package.xml says the same."""
    reqs = requirements()
    lowest = pins('constraints-lowest.txt')
    bounded = {name: lower_bound(r) for name, r in reqs.items()
               if any(s.operator == '>=' for s in r.specifier)}
    assert {'numpy', 'numba', 'scipy', 'matplotlib', 'pyyaml', 'rosbags'} <= set(bounded)
    for name, low in bounded.items():
        if name in lowest:
            assert lowest[name] == low, name
        else:       # not replaced: the newest pins are also the lowest tested
            assert pins('constraints.txt')[name] == low, name
    gte = {e.text: e.get('version_gte') for e in package_xml().iter('exec_depend')}
    for name, key in ROSDEP.items():
        assert gte[key] == str(bounded[name]), key


def test_both_pin_sets_are_within_the_supported_ranges():
    reqs = requirements()
    newest = pins('constraints.txt')
    lowest = dict(newest, **pins('constraints-lowest.txt'))
    for name, req in reqs.items():
        for pinned in (newest, lowest):
            assert name in pinned, name
            assert req.specifier.contains(pinned[name]), (name, pinned[name], req)
