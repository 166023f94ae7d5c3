"""The metrics schema (`metrics_pb`) for any diagnostic names a navigator reports."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from harness.storage import read_run_mcap, topics, write_run_mcap
from harness.storage.metrics_pb import schema_bytes
from mvff.errors import InputError

from storage_fakes import fake_cpa, fake_encounters, fake_trajectory


def _write(tmp_path, diagnostics):
    traj = fake_trajectory(1, n_steps=9)
    shape = traj.own_north_nm.shape
    traj = dataclasses.replace(traj, diagnostics={name: np.full(shape, float(i)) for i, name in enumerate(diagnostics)})
    _, per_target = fake_encounters(traj)
    cpa = fake_cpa(traj)
    return write_run_mcap(tmp_path / "r.mcap", traj, 0, tcpa_min=cpa["tcpa_min"][0], dcpa_nm=cpa["dcpa_nm"][0],
                          target_encounters=list(per_target[0]))


def test_names_that_camel_case_would_merge_stay_apart(tmp_path):
    """x_1 and x1 (protobuf's default JSON names would both be x1), cost and cost_, upper case."""
    names = ("x_1", "x1", "cost", "cost_", "Psi_TK")
    run = read_run_mcap(_write(tmp_path, names))
    metrics = [m for _, m in run.messages[topics.TOPIC_METRICS]]
    assert metrics and all(m["diagnostics"] == {n: float(i) for i, n in enumerate(names)} for m in metrics)


@pytest.mark.parametrize("name", ["bad-name", "1st", "a.b", ""])
def test_a_name_that_is_no_protobuf_identifier_is_refused_naming_it(tmp_path, name):
    with pytest.raises(InputError, match="diagnostics.*protobuf identifiers"):
        _write(tmp_path, ("fine", name))
    assert not (tmp_path / "r.mcap").exists()


def test_the_schema_is_the_same_bytes_for_the_same_names():
    assert schema_bytes(("a", "b")) == schema_bytes(("a", "b")) != schema_bytes(("b", "a"))
