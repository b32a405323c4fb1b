# Copyright 2026 tcs_identifier developers
# Licensed under the Apache License, Version 2.0.
"""Saving and resuming: save then resume equals an uninterrupted run (core and node)."""

from conftest import rich_tracking
import numpy as np
import pytest
from rclpy.parameter import Parameter
from std_srvs.srv import Trigger
from tcs_identifier.core.identifier import Identifier
from tcs_identifier.core.persist import load, PersistError, resume, save
from tcs_identifier.core.session import Session
from tcs_identifier.nodes.identifier_node import IdentifierNode
from tcs_identifier.nodes.params import ConfigError
import yaml

WALL = 1_790_000_000_123_456_789
HALF = 4000
#: The node test feeds the first NODE_TOTAL samples (NODE_HALF before the restart).
NODE_HALF, NODE_TOTAL = 1500, 3000


@pytest.fixture(scope='module')
def rich():
    return rich_tracking(120.0, WALL)


def uninterrupted(stamps, values):
    session = Session(Identifier('tracking'))
    session.feed_batch(stamps, values)
    return session.identifier


def first_half(rich, path, law='gradient'):
    """Identify the first HALF samples and save them to ``path``; return the session."""
    stamps, values = rich
    first = Session(Identifier('tracking', law_options={'type': law}))
    first.feed_batch(stamps[:HALF], values[:HALF])
    save(str(path), first)
    return first


def test_save_then_resume_equals_uninterrupted(rich, tmp_path):
    stamps, values = rich
    path = tmp_path / 'est.yaml'
    first = first_half(rich, path)
    data = load(str(path))
    assert set(data['estimates']) == set(first.identifier.parameter_names)
    assert set(data['physical']) == {'a_x', 'b_x', 'a_y', 'b_y', 'k'}
    # The gradient law keeps no covariance: no uncertainty is claimed.
    assert data['uncertainty'] == dict.fromkeys(first.identifier.parameter_names)
    assert data['physical_uncertainty'] == dict.fromkeys(first.identifier.physical_names)
    assert data['model'] == 'tracking' and data['samples'] == HALF
    second = Session(Identifier('tracking'))
    assert resume(second, data) == []
    second.feed_batch(stamps[HALF:], values[HALF:])
    ref = uninterrupted(stamps, values)
    assert np.max(np.abs(second.identifier.estimates - ref.estimates)) <= 1e-9
    assert second.identifier.samples == ref.samples


def test_resume_estimates_only_differs_by_a_transient(rich, tmp_path):
    stamps, values = rich
    path = tmp_path / 'est.yaml'
    first = first_half(rich, path)
    second = Session(Identifier('tracking'))
    resume(second, load(str(path)), use_state=False)
    assert np.array_equal(second.identifier.estimates, first.identifier.estimates)
    second.feed_batch(stamps[HALF:], values[HALF:])
    ref = uninterrupted(stamps, values).physical_dict()
    got = second.identifier.physical_dict()
    rel = max(abs(got[k] - ref[k]) / abs(ref[k]) for k in ref)
    # Stated in docs/nodes.md: filters, observer and warm-up restart; 80 s later the
    # physical parameters differ from the uninterrupted run by about 3e-6 (not 1e-9).
    assert 1e-9 < rel < 1e-4, rel


def test_rls_saves_its_uncertainty_and_resumes_exactly(rich, tmp_path):
    stamps, values = rich
    path = tmp_path / 'rls.yaml'
    first = first_half(rich, path, 'rls')
    std, std_phys = first.identifier.standard_deviations()
    data = load(str(path))
    assert std is not None                    # 40 s of rich data: RLS has its covariance
    assert list(data['uncertainty'].values()) == list(std)
    assert list(data['physical_uncertainty'].values()) == list(std_phys)
    second = Session(Identifier('tracking', law_options={'type': 'rls'}))
    assert resume(second, load(str(path))) == []
    second.feed_batch(stamps[HALF:], values[HALF:])
    ref = Session(Identifier('tracking', law_options={'type': 'rls'}))
    ref.feed_batch(stamps, values)
    assert np.max(np.abs(second.identifier.estimates - ref.identifier.estimates)) <= 1e-9


def test_bad_files_are_one_line_errors(tmp_path):
    session = Session(Identifier('tracking'))
    bad = tmp_path / 'bad.yaml'
    bad.write_text('estimates: {nope: 1.0}\n')
    with pytest.raises(PersistError, match='initial estimate nope=1.0: not a finite value'):
        resume(session, load(str(bad)))
    other = tmp_path / 'other.yaml'
    other.write_text('model: corrector\nestimates: {}\n')
    with pytest.raises(PersistError, match='saved for model corrector, this identifier runs '
                                           'model tracking'):
        resume(session, load(str(other)))
    with pytest.raises(PersistError,
                       match='missing.yaml: cannot read: No such file or directory'):
        load(str(tmp_path / 'missing.yaml'))


def test_node_save_service_and_resume(context, executor, spin, make_feeder, rich, tmp_path):
    stamps, values = rich
    stamps, values = stamps[:NODE_TOTAL], values[:NODE_TOTAL]
    HALF = NODE_HALF
    path = tmp_path / 'node.yaml'
    names = Identifier('tracking').signal_names
    first = IdentifierNode(context=context,
                           parameter_overrides=[Parameter('save_path', value=str(path))])
    feeder = make_feeder()
    executor.add_node(first)
    try:
        assert spin.until(executor, lambda: feeder.pub.get_subscription_count() == 1, 10.0)
        for k in range(HALF):
            feeder.publish(feeder.message(int(stamps[k]), names, values[k]))
            if k % 200 == 0:
                spin.until(executor, lambda: first.gate.received == k + 1, 10.0)
        assert spin.until(executor, lambda: first.gate.processed == HALF, 20.0)
        client = first.create_client(Trigger, '~/save')
        future = client.call_async(Trigger.Request())
        assert spin.until(executor, future.done, 10.0)
        assert future.result().success, future.result().message
        assert str(path) in future.result().message
    finally:
        executor.remove_node(first)
        first.destroy_node()
    saved = yaml.safe_load(path.read_text())
    assert saved['samples'] == HALF
    second = IdentifierNode(context=context, parameter_overrides=[
        Parameter('initial_estimates', value=str(path))])
    executor.add_node(second)
    try:
        assert np.array_equal(second.ident.estimates,
                              np.array([saved['estimates'][p] for p in
                                        second.ident.parameter_names]))
        assert spin.until(executor, lambda: feeder.pub.get_subscription_count() == 1, 10.0)
        for k in range(HALF, len(stamps)):
            feeder.publish(feeder.message(int(stamps[k]), names, values[k]))
            if k % 200 == 0:
                spin.until(executor, lambda: second.gate.received == k + 1 - HALF, 10.0)
        assert spin.until(executor, lambda: second.gate.processed == len(stamps) - HALF, 20.0)
        ref = uninterrupted(stamps, values)
        assert np.max(np.abs(second.ident.estimates - ref.estimates)) <= 1e-9
    finally:
        second.destroy_node()


def test_node_refuses_a_bad_initial_file(context, tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('model: corrector\nestimates: {}\n')
    with pytest.raises(ConfigError, match="parameter 'initial_estimates': initial_estimates"):
        IdentifierNode(context=context,
                       parameter_overrides=[Parameter('initial_estimates', value=str(bad))])
