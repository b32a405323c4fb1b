# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Every Python source file of the package carries the licence header that package.xml promises."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEADER = ('# Copyright 2026 tcs_identifier developers',
          '# Licensed under the Apache License, Version 2.0.')
SOURCES = sorted(
    [ROOT / 'setup.py']
    + [p for folder in ('tcs_identifier', 'test', 'bench', 'launch', 'scripts')
       for p in (ROOT / folder).rglob('*.py')])


@pytest.mark.parametrize('path', SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_source_file_has_the_licence_header(path: Path) -> None:
    """The first two lines (after a shebang) are the Apache-2.0 header."""
    lines = path.read_text(encoding='utf-8').splitlines()
    if lines and lines[0].startswith('#!'):
        lines = lines[1:]
    assert tuple(lines[:2]) == HEADER, f'{path.relative_to(ROOT)}: licence header missing'


def test_the_licence_file_is_apache_2() -> None:
    """LICENSE holds the Apache License text."""
    assert 'Apache License' in (ROOT / 'LICENSE').read_text(encoding='utf-8')[:200]
