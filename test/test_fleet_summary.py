# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
``tcs-report --fleet RUNS.jsonl``: per robot its parameters, trust, outliers across the fleet.

On a constructed fleet (records as ``tcs-identify DATA... --json`` writes them): the
median/MAD rule flags the robot that is off and no other, an untrusted value appears
nowhere as a number (page, CSV) but with its reason, a failed run is listed with its
error; on a real batch of the shipped bags the same holds; bad input is one line.
"""

import csv
import io
import json
from pathlib import Path
import statistics

import pytest

from tcs_identifier.cli import identify, report
from tcs_identifier.fleet.summary import MIN_SPREAD, summarize_fleet, THRESHOLD

ROOT = Path(__file__).resolve().parents[1]
TRUTH = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}
UNTRUSTED_VALUE = 777.123456789      # robot3's k: the law's value, not a result


def record(source, scale, untrusted=(), error=None):
    """Return a tcs-identify record with every parameter at TRUTH * scale[name]."""
    params = {k: v * scale.get(k, 1.0) for k, v in TRUTH.items()}
    trusted = {k: k not in untrusted for k in TRUTH}
    for k in untrusted:
        params[k] = UNTRUSTED_VALUE
    r = {'source': source, 'system': 'tracking', 'model': 'tracking', 'samples': 30001,
         'parameters': params, 'parameters_std': dict.fromkeys(TRUTH, 1e-4),
         'trusted': trusted,
         'reasons': dict.fromkeys(untrusted, 'still moving (more than 1 % over the last 30 s)')}
    if error:
        r['error'] = error
    return r


def fleet_records():
    jitter = [1.0, 1.0008, 0.9993, 1.0004, 0.9998, 1.0011]
    records = [record('robot%d' % i, {'a_x': j, 'k': 2 - j}) for i, j in enumerate(jitter)]
    records[4] = record('robot4', {'a_x': 1.10})                        # a_x 10 % off
    records[3] = record('robot3', {'a_x': 1.0004}, untrusted=('k',))
    records.append({'source': 'robot9/bag', 'error': 'robot9/bag: no such file or directory'})
    return records


def write_runs(path, records):
    path.write_text(''.join(json.dumps(r) + '\n' for r in records))
    return path


def run_report(capsys, *argv):
    status = report.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    assert 'Traceback' not in err
    return status, out, err.strip().splitlines()


def rows(out_dir):
    return list(csv.DictReader(io.StringIO((out_dir / 'fleet.csv').read_text())))


def test_the_outlier_rule_on_a_constructed_fleet():
    fleet = summarize_fleet(fleet_records())
    (group,) = fleet.groups
    assert fleet.failed == [('robot9/bag', 'robot9/bag: no such file or directory')]
    assert group.outliers() == [('robot4', 'a_x')]
    values = [c['a_x'].value for _, c in group.rows]
    centre = group.centres['a_x']
    assert centre.median == statistics.median(values)
    mad = statistics.median(abs(v - centre.median) for v in values)
    assert centre.spread == max(1.4826 * mad, MIN_SPREAD * abs(centre.median))
    robot4 = dict(group.rows)['robot4']['a_x']
    assert robot4.score > THRESHOLD
    k = dict(group.rows)['robot3']['k']
    assert (k.value, k.trusted, k.outlier) == (None, False, None)
    assert group.centres['k'].trusted == 5


def test_fewer_than_three_trusted_values_are_not_judged():
    fleet = summarize_fleet([record('a', {}), record('b', {'a_x': 2.0})])
    (group,) = fleet.groups
    assert not group.centres['a_x'].judged
    assert group.outliers() == []
    assert all(c.outlier is None for _, cells in group.rows for c in cells.values())


def test_page_and_csv_of_a_constructed_fleet(capsys, tmp_path):
    runs = write_runs(tmp_path / 'runs.jsonl', fleet_records())
    status, out, err = run_report(capsys, '--fleet', runs, '--out', tmp_path / 'fleet')
    assert status == 0, err
    page = (tmp_path / 'fleet' / 'index.html').read_text()
    assert out.strip() == str(tmp_path / 'fleet' / 'index.html')
    assert err == [e for e in err if e.startswith('tcs-report: wrote ')]
    assert '1 outliers, 1 without a result' in err[0]
    assert (tmp_path / 'fleet' / 'fleet_tracking.png').stat().st_size > 10000
    assert page.count('OUTLIER') == 1
    assert page.count('class="outlier"') == 1
    cell = page[page.index('<td class="name">robot4</td>'):].split('</tr>')[0]
    assert 'OUTLIER' in cell and '1.32' in cell
    text = page + (tmp_path / 'fleet' / 'fleet.csv').read_text()
    assert '777' not in text                    # the untrusted value, in no form
    assert 'n/a (still moving (more than 1 % over the last 30 s))' in page
    assert 'robot9/bag: no such file or directory' in page
    table = rows(tmp_path / 'fleet')
    assert len(table) == 6 * 5 + 1
    flagged = [(r['source'], r['parameter']) for r in table if r['outlier'] == 'true']
    assert flagged == [('robot4', 'a_x')]
    k3 = next(r for r in table if r['source'] == 'robot3' and r['parameter'] == 'k')
    assert (k3['value'], k3['std'], k3['trusted'], k3['outlier']) == ('n/a', 'n/a', 'false', '')
    assert k3['reason'] == 'still moving (more than 1 % over the last 30 s)'
    ax0 = next(r for r in table if r['source'] == 'robot1' and r['parameter'] == 'a_x')
    assert float(ax0['value']) == 1.2 * 1.0008 and ax0['outlier'] == 'false'
    failed = table[-1]
    assert failed['source'] == 'robot9/bag' and failed['value'] == 'n/a'
    assert failed['reason'] == 'run failed: robot9/bag: no such file or directory'


def test_a_real_batch_into_a_fleet_summary(capsys, tmp_path, monkeypatch):
    paper, rich = str(ROOT / 'bags' / 'tracking_paper'), str(ROOT / 'bags' / 'tracking_rich')
    assert identify.main([paper, rich, '--json', '--quiet', '--no-noise-check']) == 3
    lines = capsys.readouterr().out
    records = [json.loads(x) for x in lines.splitlines()]
    hidden = records[0]['parameters']['a_y']
    assert records[0]['trusted']['a_y'] is False and hidden is not None
    monkeypatch.setattr('sys.stdin', io.StringIO(lines))
    status, _, err = run_report(capsys, '--fleet', '-', '--out', tmp_path / 'f', '--quiet')
    assert status == 0 and err == []
    text = (tmp_path / 'f' / 'index.html').read_text() + (tmp_path / 'f' / 'fleet.csv').read_text()
    assert repr(hidden) not in text and ('%.6g' % hidden) not in text
    table = rows(tmp_path / 'f')
    ay = [r for r in table if r['parameter'] == 'a_y']
    assert [(r['source'], r['trusted']) for r in ay] == [(paper, 'false'), (rich, 'true')]
    assert ay[0]['reason'] == records[0]['reasons']['a_y'] and ay[0]['value'] == 'n/a'
    assert float(ay[1]['value']) == records[1]['parameters']['a_y']


@pytest.mark.parametrize('content, argv, words', [
    ('{"source": "a"\n', [], ['line 1: not JSON']),
    ('\n[1, 2]\n', [], ['line 2: not a record']),
    ('', [], ['no record']),
    ('{"source": "a", "error": "x"}\n', ['--law', 'rls'], ['--law does not apply']),
    ('{"source": "a", "error": "x"}\n', ['bags/tracking_rich'], ['not DATA']),
])
def test_bad_fleet_input_is_one_line(capsys, tmp_path, content, argv, words):
    runs = tmp_path / 'runs.jsonl'
    runs.write_text(content)
    status, out, err = run_report(capsys, '--fleet', runs, '--out', tmp_path / 'out', *argv)
    assert status == 2 and out == ''
    assert len(err) == 1 and err[0].startswith('tcs-report: error: '), err
    for w in words:
        assert w in err[0]
    assert not (tmp_path / 'out').exists()
