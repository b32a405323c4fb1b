# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
The report page in a real browser: headless Chromium (Debian's ``chromium`` package).

tcs-report on the corrector with the paper's input (Theorem 4's case of issue 23 and the
weakly excited (41)), opened from a file:// URL through the DevTools protocol
(``cdp_pipe.py``): every figure loads (naturalWidth > 0, its stated size), the console
shows no error, and a full-page screenshot is kept as a test artefact (``report.png`` in
the test's pytest tmp folder, and in ``$TCS_TEST_ARTEFACTS`` when that names a folder;
docs/report.md).  Skipped, saying why, where chromium is not installed; ``.ci/run``
installs it.
"""

import os
from pathlib import Path
import shutil

from cdp_pipe import chromium, load_page
import pytest
from tcs_identifier.cli import report, simulate

BROWSER = chromium()
pytestmark = pytest.mark.skipif(
    BROWSER is None, reason='chromium is not installed (apt-get install chromium; .ci/run '
                            'installs it): the report page cannot be tested in a browser')


@pytest.fixture(scope='module')
def corrector_report(tmp_path_factory):
    """Return the folder of tcs-report on the corrector, paper's input, 1000 s at 20 Hz."""
    d = tmp_path_factory.mktemp('browser')
    data = d / 'corrector_paper.csv'
    assert simulate.run(['corrector', '-o', str(data), '--duration', '1000', '--rate', '20',
                         '--quiet']) == 0
    out = d / 'report'
    assert report.main([str(data), '--model', 'corrector', '--out', str(out), '--quiet',
                        '--no-noise-check']) == 0
    return out


def keep(shot: Path) -> None:
    """Copy a screenshot to ``$TCS_TEST_ARTEFACTS`` when it names a folder."""
    where = os.environ.get('TCS_TEST_ARTEFACTS')
    if where:
        Path(where).mkdir(parents=True, exist_ok=True)
        shutil.copy(shot, Path(where) / shot.name)


def test_every_figure_loads_without_console_errors(corrector_report, tmp_path):
    shot = tmp_path / 'report.png'
    seen = load_page(BROWSER, (corrector_report / 'index.html').as_uri(), shot)
    keep(shot)
    files = sorted(p.name for p in corrector_report.glob('*.png'))
    assert sorted(i['src'] for i in seen['images']) == files and len(files) >= 12
    for img in seen['images']:
        assert img['complete'] and img['naturalWidth'] > 0, img
        assert img['naturalWidth'] == 1000 and img['naturalHeight'] >= 300, img
    assert seen['errors'] == []
    raw = shot.read_bytes()
    assert raw[:8] == b'\x89PNG\r\n\x1a\n' and len(raw) > 100_000
    import matplotlib.image
    pixels = matplotlib.image.imread(shot)
    assert pixels.shape[0] > 5000 and pixels.std() > 0.05        # the whole page, not blank
    text = seen['text']
    # Theorem 4 on (40): the consistent reading's condition fails; the page says the bound
    # is not guaranteed, never "VIOLATED" in red beside estimates that are right.
    assert 'not guaranteed (condition fails)' in text
    assert 'VIOLATED' not in text
    assert 'Weakly excited, not identifiable yet' in text and 'NO (weakly excited)' in text
    # the figure's caption (and title, the same words) agrees with the analysis table
    caption = next(line for line in text.splitlines() if 'Lyapunov functions of model (40).'
                   in line)
    assert 'fails: bound not guaranteed (condition fails); as printed' in caption
    assert 'condition holds, bound violated' in caption
    row = next(line for line in text.splitlines()
               if line.startswith('(40)') and 'Theorem 4' in line)      # the analysis table
    assert 'not guaranteed (condition fails)' in row and 'condition holds; violated' in row


def test_a_missing_figure_is_seen_by_the_browser(corrector_report, tmp_path):
    # the check can fail: a page whose figure file is missing
    broken = tmp_path / 'broken'
    shutil.copytree(corrector_report, broken)
    (broken / 'errors.png').unlink()
    seen = load_page(BROWSER, (broken / 'index.html').as_uri(), tmp_path / 'broken.png')
    bad = [i for i in seen['images'] if i['naturalWidth'] == 0]
    assert [i['src'] for i in bad] == ['errors.png']
    assert seen['errors'], 'the failed load is reported on the console'
