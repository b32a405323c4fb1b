# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""
Bad input of issue 20 through the commands, as a user runs them (docs/bad_input.md, I rows).

Options that were ignored, values that gave "internal error: ...", files accepted that
should not be: each is one line naming the option or field and the bad value, exit
status 2, nothing written; what is accepted is used (the recorded truth kept beside
``--truth``, the count and causes of samples the alignment rejected).
"""

import json
from pathlib import Path
import time

from cli_helpers import POINT, point_raw
import numpy as np
import pytest

from tcs_identifier.cli import analyze, identify, model as model_cli, simulate as simulate_cli
from tcs_identifier.core.limits import MODEL_TERMS_MAX
from tcs_identifier.core.models import load_model, ModelError
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.core.presets import inputs
from tcs_identifier.core.safeyaml import load_yaml, YamlError
from tcs_identifier.data import SampleStream, write_csv
from tcs_identifier.data.bagwriter import BagWriter
from tcs_identifier.data.jointstate import encode, JOINT_STATE, split_ns

TRUTH = {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}
ROOT = Path(__file__).resolve().parents[1]
MAPS = ['g=/cmd:sensor_msgs/JointState:g', 'g1=/cmd:sensor_msgs/JointState:g1',
        'x=/cmd:sensor_msgs/JointState:x', 'y=/meas:geometry_msgs/PointStamped:point.x',
        'y1=/meas:geometry_msgs/PointStamped:point.y']


@pytest.fixture(scope='module')
def csv_run(tmp_path_factory, run300):
    """Write the rich tracking run (300 s, 100 Hz) as a CSV recording the system and truth."""
    t, names, v = run300
    path = tmp_path_factory.mktemp('csv') / 'run.csv'
    meta = {'system': 'tracking', 'parameters': TRUTH}
    write_csv(path, SampleStream(t, names, v, meta=meta))
    return path


def run(capsys, main, *args):
    """Run a command's main in this process; return status, stdout, stderr lines."""
    status = main([str(a) for a in args])
    out, err = capsys.readouterr()
    assert 'Traceback' not in err
    return status, out, err.strip().splitlines()


def refused(capsys, main, prog, *args):
    """Run; assert one error line, exit 2, nothing printed on stdout; return the line."""
    status, out, err = run(capsys, main, *args)
    assert status == 2 and not out.strip(), (status, out, err)
    assert len(err) == 1 and err[0].startswith('%s: error: ' % prog), err
    assert 'internal error' not in err[0], err[0]
    return err[0]


# -- values that gave "internal error" -----------------------------------------------------

def test_initial_not_utf8_or_of_an_unknown_format(tmp_path, capsys, csv_run):
    bad = tmp_path / 'bad.yaml'
    bad.write_bytes(b'\xf6\xf6 estimates\n')
    line = refused(capsys, identify.main, 'tcs-identify', csv_run, '--initial', bad)
    assert line.endswith('bad.yaml: not UTF-8 text (byte 0xf6 at offset 0); save the file as '
                         'UTF-8'), line
    saved = tmp_path / 's.yaml'
    status, _, err = run(capsys, identify.main, csv_run, '-q', '--no-noise-check', '--save', saved)
    assert status == 0, err
    later = tmp_path / 'v9.yaml'
    later.write_text(saved.read_text().replace('tcs_identifier estimates 1',
                                               'tcs_identifier estimates 9'))
    line = refused(capsys, identify.main, 'tcs-identify', csv_run, '--initial', later)
    assert line.endswith("v9.yaml: format 'tcs_identifier estimates 9' is not supported "
                         "(supported: 'tcs_identifier estimates 1')"), line
    twice = tmp_path / 'twice.yaml'
    twice.write_text('estimates: {ahat_x: 1.0}\nestimates: {ahat_x: 2.0}\n')
    line = refused(capsys, identify.main, 'tcs-identify', csv_run, '--initial', twice)
    assert "line 2: duplicate key 'estimates' (first given at line 1)" in line, line


def test_node_initial_estimates_uses_the_same_load(tmp_path):
    from tcs_identifier.core.persist import load, PersistError
    bad = tmp_path / 'bad.yaml'
    bad.write_bytes(b'estimates: {ahat_x: \xff}\n')
    with pytest.raises(PersistError, match='not UTF-8 text'):
        load(str(bad))


def test_analyze_t0_nan_and_delta_out_of_range(capsys, csv_run):
    line = refused(capsys, analyze.main, 'tcs-analyze', csv_run, '--model', 'tracking',
                   '--t0', 'nan')
    assert line == 'tcs-analyze: error: --t0 must be a finite time [s], got nan', line
    for delta in ('0', '-1', 'inf', 'nan'):
        line = refused(capsys, analyze.main, 'tcs-analyze', csv_run, '--model', 'tracking',
                       '--delta', delta)
        assert line == ('tcs-analyze: error: --delta must be a finite number > 0, got %r'
                        % float(delta)), line


def test_analyze_accepts_a_delta_in_range(capsys, csv_run):
    status, out, err = run(capsys, analyze.main, csv_run, '--model', 'tracking', '--json',
                           '-q', '--delta', '0.05')
    assert status == 0, err
    assert json.loads(out)['cross_connection']['delta'] == 0.05


# -- options silently ignored --------------------------------------------------------------

def test_truth_unknown_name_is_refused_and_known_ones_keep_the_recorded_truth(capsys, csv_run):
    line = refused(capsys, identify.main, 'tcs-identify', csv_run, '--truth', 'zz=1')
    assert line == ("tcs-identify: error: --truth zz=1: 'zz' is not a physical parameter of "
                    'model tracking (parameters: a_x, b_x, a_y, b_y, k)'), line
    status, out, err = run(capsys, identify.main, csv_run, '--json', '-q', '--no-noise-check',
                           '--truth', 'k=4')
    assert status == 0, err
    res = json.loads(out)
    assert res['true_parameters'] == dict(TRUTH, k=4.0)      # the recorded ones kept
    assert res['relative_errors']['k'] == pytest.approx(res['parameters']['k'] / 4.0 - 1.0)
    assert abs(res['relative_errors']['a_x']) < 0.01


def test_analyze_truth_keeps_the_recorded_truth(capsys, csv_run):
    line = refused(capsys, analyze.main, 'tcs-analyze', csv_run, '--model', 'tracking',
                   '--truth', 'zz=1')
    assert "'zz' is not a physical parameter of model tracking" in line


def test_gamma_with_rls_is_refused(capsys, csv_run):
    line = refused(capsys, identify.main, 'tcs-identify', csv_run, '--law', 'rls',
                   '--gamma', '2')
    assert line.startswith('tcs-identify: error: --gamma 2: law rls has no adaptation gain '
                           'gamma'), line
    assert 'law.initial_covariance' in line and '--law gradient' in line


def test_bag_options_on_a_csv_are_refused(capsys, csv_run, tmp_path):
    for option, value in (('--master', '/cmd'), ('--max-age', '0.2'), ('--topic', 'other'),
                          ('--sources', tmp_path / 'p.yaml')):
        line = refused(capsys, identify.main, 'tcs-identify', csv_run, option, value)
        assert line == ('tcs-identify: error: %s %s: an option of a bag; %s is not a bag (a '
                        'CSV file has no topics)' % (option, value, csv_run)), line
    line = refused(capsys, analyze.main, 'tcs-analyze', csv_run, '--model', 'tracking',
                   '--topic', 'other')
    assert '--topic other: an option of a bag' in line
    # --topic names the samples' topic of --out-bag: used, so accepted
    out = tmp_path / 'res'
    status, _, err = run(capsys, identify.main, csv_run, '-q', '--no-noise-check', '--topic',
                         'samples', '--out-bag', out)
    assert status == 0, err
    assert out.is_dir()


def test_master_on_a_bag_of_one_topic_is_refused(capsys):
    line = refused(capsys, identify.main, 'tcs-identify', ROOT / 'bags' / 'tracking_rich',
                   '--master', '/x')
    assert line.startswith('tcs-identify: error: --master /x: applies to signals from several '
                           'topics'), line


def test_map_of_an_unknown_signal_is_refused(capsys, csv_run):
    line = refused(capsys, identify.main, 'tcs-identify', csv_run, '--map', 'zz=y')
    assert line == ("tcs-identify: error: --map zz=y: 'zz' is not a signal of model tracking "
                    '(signals: g, g1, x, y, y1, x1)'), line
    line = refused(capsys, analyze.main, 'tcs-analyze', csv_run, '--model', 'tracking',
                   '--map', 'zz=y')
    assert "--map zz=y: 'zz' is not a signal of model tracking" in line


@pytest.mark.parametrize('text, key, line, first', [
    ('name: m\nlaw: {gamma: 1.0}\nlaw: {gamma: 3.0}\n', 'law', 3, 2),
    ('a:\n  gamma: 1\n  chi: 2\n  gamma: 3\n', 'gamma', 4, 2),
    ('{a: 1, a: 2}', 'a', 1, 1),
])
def test_duplicate_yaml_keys_are_refused(text, key, line, first):
    with pytest.raises(YamlError) as got:
        load_yaml(text, 'm.yaml')
    assert str(got.value) == ('m.yaml: line %d: duplicate key %r (first given at line %d); '
                              'give each key once' % (line, key, first))


def test_merge_keys_may_still_be_overridden():
    got = load_yaml('base: &b {x: 1, y: 2}\nc:\n  <<: *b\n  x: 5\n', 'm.yaml')
    assert got['c'] == {'x': 5, 'y': 2}


def test_duplicate_key_in_a_model_file(tmp_path, capsys, csv_run):
    text = (ROOT / 'config' / 'models' / 'tracking.yaml').read_text()
    bad = tmp_path / 'm.yaml'
    bad.write_text(text.replace('  gamma: 3.0 ', '  gamma: 3.0\n  gamma: 30.0 '))
    line = refused(capsys, identify.main, 'tcs-identify', csv_run, '--model', bad)
    assert "duplicate key 'gamma'" in line and 'm.yaml: line ' in line, line


def test_shipped_yaml_files_have_no_duplicate_keys():
    from tcs_identifier.core.safeyaml import load_yaml_file
    files = [p for p in ROOT.rglob('*.yaml') if '.venv' not in p.parts and 'log' not in p.parts]
    assert len(files) >= 10
    for path in files:
        load_yaml_file(path)             # raises YamlError on a duplicate key


# -- alignment of several topics -----------------------------------------------------------

def two_topic_bag(path, missing):
    """Tracking, 200 s at 100 Hz: /cmd (g g1 x x1) throughout, /meas (y y1) not in ``missing``."""
    plant = make_plant('tracking', None, inputs('tracking', 'rich'))
    t, values = simulate(plant, 200.0, 100.0)
    col = {s: plant.signal_names.index(s) for s in plant.signal_names}
    stamps = np.round(t * 1e9).astype(np.int64)
    sec, nsec = split_ns(stamps)
    cmd = encode(['g', 'g1', 'x', 'x1'], sec, nsec,
                 values[:, [col[s] for s in ('g', 'g1', 'x', 'x1')]])
    with BagWriter(path) as bag:
        bag.add_topic('/cmd', JOINT_STATE)
        bag.add_topic('/meas', POINT)
        for k, stamp in enumerate(stamps.tolist()):
            bag.write('/cmd', stamp + 200_000, cmd[k])
            if not missing[0] <= t[k] < missing[1]:
                bag.write('/meas', stamp + 300_000,
                          point_raw(stamp, values[k, col['y']], values[k, col['y1']]))
    return path


def identify_bag(capsys, path, *extra):
    args = [path, '--model', 'tracking', '--no-noise-check'] + list(extra)
    for m in MAPS:
        args += ['--map', m]
    return run(capsys, identify.main, *args)


def test_a_topic_that_stops_is_counted_with_its_causes(tmp_path, capsys):
    path = two_topic_bag(tmp_path / 'stop', (100.0, 1e9))
    status, out, err = identify_bag(capsys, path, '--json')
    assert status == 0, err
    res = json.loads(out)
    a = res['alignment']
    assert (a['master'], a['master_samples'], a['aligned'], a['rejected']) == (
        '/cmd', 20001, 10000, 10001)
    assert len(a['causes']) == 1
    c = a['causes'][0]
    assert (c['topic'], c['count'], c['first_t'], c['last_t']) == ('/meas', 10001, 100.0, 200.0)
    assert c['cause'].startswith('no /meas message at or after the master stamp within max_wait')
    assert res['samples'] == 10000 and res['t_end'] == pytest.approx(99.99)
    assert 'tcs-identify: REJECTED 10001 of 20001 samples of the master topic /cmd' in '\n'.join(
        err)
    status, out, err = identify_bag(capsys, path, '-q')
    assert status == 0, err
    assert ('REJECTED 10001 of 20001 samples of the master topic /cmd (alignment of several '
            'topics, docs/nodes.md): the results are from the 10000 aligned samples, up to '
            't = 99.99 s') in out
    assert ('  10001: no /meas message at or after the master stamp within max_wait (the topic '
            'stopped or lags), t = 100 .. 200 s') in out


def test_a_topic_that_pauses_is_a_gap_and_not_trusted(tmp_path, capsys):
    path = two_topic_bag(tmp_path / 'pause', (150.0, 175.0))
    status, out, err = identify_bag(capsys, path, '--json', '-q')
    assert status == 0, err
    res = json.loads(out)
    causes = {c['cause'].split(' (')[0]: c for c in res['alignment']['causes']}
    assert res['alignment']['rejected'] == sum(c['count'] for c in causes.values()) == 2500
    wait = causes['no /meas message at or after the master stamp within max_wait']
    assert (wait['first_t'], wait['count']) == (150.0, 2400)
    assert res['disturbances']['gaps'] == 1
    assert not any(res['trusted'].values())          # the trust consequence: a gap at 175 s
    assert res['reasons']['k'].startswith('gap at t=175 s: filters restarted')


def test_max_age_inf_and_a_word_in_sources_are_refused(tmp_path, capsys):
    path = two_topic_bag(tmp_path / 'bag', (1e9, 1e9))
    args = [path, '--model', 'tracking']
    for m in MAPS:
        args += ['--map', m]
    line = refused(capsys, identify.main, 'tcs-identify', *args, '--max-age', 'inf')
    assert line == ('tcs-identify: error: --max-age must be a number of seconds in 1e-09 ... '
                    '1e+06, got inf'), line
    params = tmp_path / 'p.yaml'
    params.write_text('/**/identifier_node:\n  ros__parameters:\n    align: {max_age: soon}\n'
                      '    source:\n      y: {topic: /meas, type: geometry_msgs/msg/'
                      'PointStamped, field: point.x}\n')
    line = refused(capsys, identify.main, 'tcs-identify', path, '--model', 'tracking',
                   '--sources', params)
    assert line == ('tcs-identify: error: --sources %s: align.max_age must be a number of '
                    "seconds in 1e-09 ... 1e+06, got 'soon'" % params), line


# -- models and system descriptions --------------------------------------------------------

def big_model(path, terms):
    lines = ['name: big', 'system: tracking', 'equations:', "  - name: 'e'", '    output: x',
             '    regressors:']
    lines += ['      th%d: x * %g' % (k, 1 + k * 1e-3) for k in range(terms)]
    path.write_text('\n'.join(lines) + '\n')
    return path


def test_a_model_too_large_is_refused_before_compiling(tmp_path, capsys, csv_run):
    path = big_model(tmp_path / 'big.yaml', 2000)
    start = time.monotonic()
    line = refused(capsys, identify.main, 'tcs-identify', csv_run, '--model', path)
    took = time.monotonic() - start
    assert ('equations: 2000 regressor terms, more than the %d a model may have'
            % MODEL_TERMS_MAX) in line, line
    assert took < 20.0                  # the YAML read only: nothing compiled (was 330 s)


def test_a_model_at_the_limit_loads(tmp_path):
    model = load_model(str(big_model(tmp_path / 'ok.yaml', MODEL_TERMS_MAX)))
    assert len(model.params) == MODEL_TERMS_MAX
    with pytest.raises(ModelError, match='%d regressor terms' % (MODEL_TERMS_MAX + 1)):
        load_model(str(big_model(tmp_path / 'no.yaml', MODEL_TERMS_MAX + 1)))


def descriptions(tmp_path):
    text = (ROOT / 'config' / 'systems' / 'two_layer.yaml').read_text()
    taken = text.replace('name: two_layer', 'name: tracking')
    unstable = text.replace('name: two_layer', 'name: unst').replace('  a1: 1.0', '  a1: -1.0')
    cycle = text.replace('name: two_layer', 'name: cyc').replace(
        'to: y1_2, from: y2_1', 'to: y1_1, from: y2_1').replace(
        'to: y2_2, from: y1_1', 'to: y2_1, from: y1_1')
    out = {}
    for name, body in (('taken', taken), ('unstable', unstable), ('cycle', cycle)):
        assert body != text
        out[name] = tmp_path / ('%s.yaml' % name)
        out[name].write_text(body)
    return out


@pytest.mark.parametrize('case, words', [
    ('taken', "the name 'tracking' is taken by the registered system 'tracking'"),
    ('unstable', 'the interconnected linear part is not stable'),
    ('cycle', 'the differentiating links form an algebraic loop at y1_1, y2_1'),
])
def test_model_generate_refuses_what_simulate_refuses(tmp_path, capsys, case, words):
    desc = descriptions(tmp_path)[case]
    out = tmp_path / 'model.yaml'
    gen = refused(capsys, model_cli.main, 'tcs-model', 'generate', desc, '-o', out)
    assert words in gen and not out.exists()
    sim = refused(capsys, simulate_cli.run, 'tcs-simulate', desc, '-o', tmp_path / 'r.csv',
                  '--duration', '1', '--quiet')
    assert gen.split(': error: ', 1)[1] == sim.split(': error: ', 1)[1]
    show = refused(capsys, model_cli.main, 'tcs-model', 'show', desc)
    assert show == gen


def test_plant_node_topics_parameter_refuses_duplicate_keys():
    from tcs_identifier.nodes.params import ConfigError
    from tcs_identifier.nodes.split import parse_topics
    with pytest.raises(ConfigError, match="parameter 'topics' is not valid YAML: line 2: "
                                          "duplicate key '/a'"):
        parse_topics('/a: {signals: [g]}\n/a: {signals: [x]}\n', ('g', 'x'))
    assert [t.topic for t in parse_topics('/a: {signals: [g]}\n/b: {signals: [x]}\n',
                                          ('g', 'x'))] == ['/a', '/b']
