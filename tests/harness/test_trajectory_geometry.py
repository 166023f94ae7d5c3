"""harness.trajectory_geometry: one geometry for the oracles and the metrics."""

import numpy as np

import harness.metrics
import harness.oracles.analysis
import harness.trajectory_geometry as geometry


def test_the_metrics_and_the_oracles_read_one_geometry():
    assert harness.metrics.own_course_deg is geometry.own_course_deg
    assert harness.metrics.masked_max is geometry.masked_max
    assert harness.oracles.analysis.own_velocity_kn is geometry.own_velocity_kn
    assert harness.oracles.analysis.first_true is geometry.first_true


def test_masked_extremes_take_the_first_index_and_nan_for_an_empty_mask():
    values = np.array([[3.0, 7.0, 7.0, 1.0], [5.0, 5.0, 5.0, 5.0]])
    mask = np.array([[True, True, True, False], [False, False, False, False]])
    best, index = geometry.masked_max(values, mask)
    assert best[0] == 7.0 and index[0] == 1 and np.isnan(best[1])
    low, index = geometry.masked_min(values, mask)
    assert low[0] == 3.0 and index[0] == 0
    assert geometry.take_t(values, np.array([2, 0])).tolist() == [7.0, 5.0]
