# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""tcs-simulate: CSV header and contents, settings precedence, one-line errors."""

import json
import subprocess
import sys

import numpy as np
import pytest
from tcs_identifier.cli import simulate as cli
from tcs_identifier.core.plants import make_plant, simulate
from tcs_identifier.data import read_csv


def _read(path):
    """Read a tcs-simulate CSV with the package's reader: (meta, header, t and values)."""
    stream = read_csv(path)
    return stream.meta, ['t', *stream.names], np.column_stack([stream.t, stream.values])


def _run(argv, capsys):
    code = cli.run(argv)
    captured = capsys.readouterr()
    return code, captured.err


def test_tracking_csv_header_and_values(tmp_path, capsys):
    out = tmp_path / 'tr.csv'
    code, err = _run(['tracking', '--duration', '5', '--rate', '20', '-o', str(out)], capsys)
    assert code == 0, err
    meta, header, data = _read(out)
    assert header == ['t', 'g', 'g1', 'x', 'x1', 'y', 'y1']
    assert meta['system'] == 'tracking'
    assert meta['parameters'] == {'a_x': 1.2, 'b_x': 2.0, 'a_y': 5.95, 'b_y': 1.0, 'k': 5.0}
    assert meta['inputs']['g']['amplitude'] == 1.5
    assert meta['run']['rate'] == 20.0 and meta['run']['max_step'] == 1e-3
    t, values = simulate(make_plant('tracking'), 5.0, 20.0)
    assert data.shape == (101, 7)
    # Full precision: the CSV round-trips the floats exactly.
    np.testing.assert_array_equal(data[:, 0], t)
    np.testing.assert_array_equal(data[:, 1:], values)
    text = out.read_text()
    assert text.startswith('# ') and '\nt,g,g1,x,x1,y,y1\n' in text


def test_corrector_overrides_and_noise(tmp_path, capsys):
    out = tmp_path / 'co.csv'
    argv = ['corrector', '--duration', '4', '--rate', '10', '--param', 'mu2=2.0',
            '--input', 'g={type: square, amplitude: 0.5, omega: 1.0}',
            '--noise', '0.01', '--seed', '4', '--max-step', '2e-3', '-o', str(out)]
    code, err = _run(argv, capsys)
    assert code == 0, err
    meta, header, data = _read(out)
    assert header == ['t', 'g', 'x1', 'x2', 'x6']
    assert meta['parameters']['mu2'] == 2.0 and meta['parameters']['beta0'] == 5.2
    assert meta['inputs']['g']['type'] == 'square'
    assert meta['run']['noise_std'] == 0.01 and meta['run']['seed'] == 4
    plant = make_plant('corrector', {'mu2': 2.0},
                       {'g': {'type': 'square', 'amplitude': 0.5, 'omega': 1.0}}, 2e-3)
    _, values = simulate(plant, 4.0, 10.0, 0.01, 4)
    np.testing.assert_array_equal(data[:, 1:], values)


def test_config_file_and_flag_precedence(tmp_path, capsys):
    cfg = tmp_path / 'run.yaml'
    cfg.write_text(
        'system: layered\n'
        'duration: 3\n'
        'rate: 10\n'
        'parameters:\n'
        '  layers:\n'
        '    - {A: [[-1.0]], B: [1.0], C: [1.0]}\n'
        '    - {A: [[-2.0]], B: [2.0], C: [1.0]}\n'
        '  cross: [{type: derivative, gain: 0.5, kd: 0.1}]\n'
        '  channels:\n'
        '    2: {cross: [-0.5]}\n'
        'inputs:\n'
        '  g1: {type: sine, omega: 1.0}\n'
        '  g2: 0.5\n')
    out = tmp_path / 'ly.csv'
    code, err = _run(['--config', str(cfg), '--rate', '20', '--input', 'g2=0.25',
                      '-o', str(out)], capsys)
    assert code == 0, err
    meta, header, data = _read(out)
    assert header == ['t', 'g1', 'g2', 'y1_1', 'y2_1', 'y1_2', 'y2_2']
    assert data.shape == (61, 7)                        # --rate 20 beat the file's 10
    np.testing.assert_array_equal(data[:, 2], 0.25)     # --input g2 beat the file's
    assert meta['parameters']['d1_ch1'] == 0.5 and meta['parameters']['d1_ch2'] == -0.5
    assert meta['structure']['channels']['2']['cross'] == [{'type': 'constant', 'gain': -0.5}]


@pytest.mark.parametrize('argv, message', [
    (['tracker', '-o', 'x.csv'], "unknown system 'tracker' (one of: tracking, corrector, layered, "
     'pan_tilt, three_channel, two_layer; or a system description file'),
    (['tracking'], 'required: -o/--output'),
    (['-o', 'x.csv'], 'no SYSTEM given'),
    (['tracking', '--rate', 'fast', '-o', 'x.csv'], 'argument --rate: invalid float value'),
    (['tracking', '--rate', '0', '-o', 'x.csv'], 'rate must be > 0'),
    (['tracking', '--duration', '-1', '-o', 'x.csv'], 'duration must be >= 0'),
    (['tracking', '--param', 'kx=1', '-o', 'x.csv'], "unknown parameter 'kx'"),
    (['tracking', '--param', 'k', '-o', 'x.csv'], "--param 'k': expected NAME=VALUE"),
    (['tracking', '--param', 'k=abc', '-o', 'x.csv'], "parameter 'k' must be a number"),
    (['tracking', '--input', 'g={type: sine, omega: -1}', '-o', 'x.csv'],
     "signal 'g': 'omega' must be a positive number, got -1"),
    (['tracking', '--input', 'g={type: sine', '-o', 'x.csv'], 'cannot parse YAML/JSON'),
    (['tracking', '--input', 'h=1', '-o', 'x.csv'], "unknown input 'h'"),
    (['tracking', '--noise', '-0.1', '-o', 'x.csv'], 'noise std must be >= 0'),
    (['tracking', '--config', 'missing.yaml', '-o', 'x.csv'], 'cannot read config'),
    (['tracking', '-o', 'no/such/dir/x.csv'], 'folder no/such/dir does not exist'),
])
def test_errors_are_one_line_with_status_2(argv, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code, err = _run(argv, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith('tcs-simulate: error: ') and message in lines[0]
    assert not (tmp_path / 'x.csv').exists()


def test_config_errors(tmp_path, capsys):
    cfg = tmp_path / 'bad.yaml'
    cfg.write_text('system: tracking\nsamples: 10\n')
    code, err = _run(['--config', str(cfg), '-o', str(tmp_path / 'o.csv')], capsys)
    assert code == 2 and "unknown key 'samples'" in err and len(err.strip().splitlines()) == 1
    cfg.write_text('system: layered\nparameters: {layers: [{A: [[1.0]], B: [1], C: [1]}]}\n')
    code, err = _run(['--config', str(cfg), '-o', str(tmp_path / 'o.csv')], capsys)
    assert code == 2 and "'layers[1].A' is not Hurwitz" in err


def test_console_script_process(tmp_path):
    # The installed entry point: status 2, one line, no traceback; --help documents options.
    cmd = [sys.executable, '-c', 'from tcs_identifier.cli.simulate import main; main()']
    bad = subprocess.run(cmd + ['tracking', '--param', 'k=x', '-o', str(tmp_path / 'o.csv')],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines() == [
        "tcs-simulate: error: parameter 'k' must be a number, got 'x'"]
    helped = subprocess.run(cmd + ['--help'], capture_output=True, text=True, timeout=120)
    assert helped.returncode == 0
    for word in ('--duration', '--rate', '--param', '--input', '--config', '--noise', '--seed',
                 '--max-step', 'prbs', 'chirp', 'multisine', 'layered', 'corrector'):
        assert word in helped.stdout


def test_bag_output_holds_the_same_run_and_its_truth(tmp_path, capsys):
    from tcs_identifier.data import bag_topics, read_bag
    out = tmp_path / 'run_bag'
    code, err = _run(['corrector', '--duration', '20', '--rate', '50', '--param',
                      'beta0=4.5', '--bag', '-o', str(out), '--quiet'], capsys)
    assert code == 0, err
    assert bag_topics(out)['/signals'] == 'sensor_msgs/msg/JointState'
    stream = read_bag(out)
    plant = make_plant('corrector', {'beta0': 4.5})
    t, v = simulate(plant, 20.0, 50.0)
    assert stream.names == plant.signal_names
    np.testing.assert_allclose(stream.t, t, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(stream.values, v)
    assert stream.meta['system'] == 'corrector'
    assert stream.meta['parameters']['beta0'] == 4.5
    assert stream.meta['run']['rate'] == 50.0
    # An existing path is refused, not overwritten.
    code, err = _run(['tracking', '--bag', '-o', str(out)], capsys)
    assert code == 2 and 'give a new directory' in err


def test_simulated_csv_identifies_without_model(tmp_path):
    # `tcs-simulate tracking -o run.csv && tcs-identify run.csv`, both entry points run as
    # processes: the CSV records its system, so tcs-identify needs no --model; --out-csv
    # is written by the same CSV writer and read back by the same reader.
    out, hist = tmp_path / 'run.csv', tmp_path / 'hist.csv'

    def command(module, *args):
        code = 'import sys; from tcs_identifier.cli.%s import main; sys.exit(main())' % module
        return subprocess.run([sys.executable, '-c', code, *map(str, args)],
                              capture_output=True, text=True, timeout=300)

    simulated = command('simulate', 'tracking', '--duration', '3', '--quiet', '-o', out)
    assert simulated.returncode == 0, simulated.stderr
    identified = command('identify', out, '--json', '--quiet', '--out-csv', hist)
    assert identified.returncode == 0, identified.stderr
    result = json.loads(identified.stdout)
    assert result['model'] == 'tracking' and result['samples'] == 301
    back = read_csv(hist)
    assert back.meta == {'model': 'tracking', 'system': 'tracking'}
    assert len(back) == 301 and back.names[0] == 'est_ahat_x'
    np.testing.assert_array_equal(back.t, read_csv(out).t)
