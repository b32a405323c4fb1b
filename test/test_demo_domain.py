# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""tcs-demo runs on a private ROS domain: two demos at once on one machine do not mix."""

import re
import subprocess
import sys

from tcs_identifier.nodes.processes import claim_domain, DEMO_DOMAINS


def _demo(tmp_path, name, *extra):
    cmd = ['timeout', '-k', '5', '120', sys.executable, '-m', 'tcs_identifier.cli.live',
           '--duration', '20', '--time-scale', '10', '--log-dir', str(tmp_path / name)]
    return subprocess.Popen(cmd + list(extra), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def test_two_demos_at_once_each_on_its_own_domain(tmp_path, subprocess_env):
    runs = [_demo(tmp_path, 'a'), _demo(tmp_path, 'b')]
    outs = [p.communicate(timeout=150)[0] for p in runs]
    domains = []
    for proc, out in zip(runs, outs):
        assert proc.returncode == 0, out
        # Each identifier heard its own plant only: 2001 samples, not 4002.
        assert 'samples: sent 2001, received 2001' in out, out
        domains.append(int(re.search(r'ROS_DOMAIN_ID (\d+)', out).group(1)))
    assert domains[0] != domains[1] and all(d in DEMO_DOMAINS for d in domains)


def test_domain_option_and_its_check(tmp_path):
    bad = subprocess.run([sys.executable, '-m', 'tcs_identifier.cli.live', '--ros-domain',
                          '300'], capture_output=True, text=True, timeout=60)
    assert bad.returncode == 2
    assert bad.stderr.strip().splitlines()[-1] == (
        'tcs-demo: error: --domain-id must be in 0..232 (Fast DDS), got 300')


def test_claim_domain_skips_held_ones():
    first, handle = claim_domain(DEMO_DOMAINS)
    try:
        second, other = claim_domain(DEMO_DOMAINS)
        assert second != first and second in DEMO_DOMAINS
        other.close()
        none, nothing = claim_domain([first])
        assert none is None and nothing is None
    finally:
        handle.close()
