"""mvff.sim._recorder_kernels: the recorder's conversions give numpy's bits, in run-major order."""

import numpy as np
import pytest

from mvff.sim import _recorder_kernels as kernels
from mvff.sim.recorder import _DEG_PER_RAD
from mvff.units import compass_deg, nm_per_min_to_kn


def _edge_cases(n_steps: int = 70, n: int = 9) -> np.ndarray:
    """(n_steps, n) radians: random over several turns, and the values where the float
    remainder and the fold of 360 to 0 decide the bits."""
    rng = np.random.default_rng(7)
    x = rng.uniform(-20.0, 20.0, (n_steps, n))
    special = [0.0, -0.0, -1e-18, 1e-300, -1e-300, 2 * np.pi, -2 * np.pi, np.pi, -np.pi, np.nan,
               np.inf, -np.inf, 1e6, -1e6, np.nextafter(2 * np.pi, 0.0), np.nextafter(-2 * np.pi, 0.0)]
    x.flat[:len(special)] = special
    x[-1] = np.radians(rng.integers(-1080, 1081, n).astype(float))   # whole degrees, exact multiples of 360
    return x


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def test_the_scale_of_np_degrees_is_the_recorder_s():
    x = _edge_cases()
    assert _same_bits(x * _DEG_PER_RAD, np.degrees(x))


def test_compass_degrees_run_major_equal_compass_deg_of_the_transposed_samples_bit_for_bit():
    x = _edge_cases()
    out = kernels.run_major(x, _DEG_PER_RAD, True, np.empty(x.shape[::-1]))
    with np.errstate(invalid="ignore"):        # inf % 360 is NaN in both forms
        expected = compass_deg(np.ascontiguousarray(x.T))
    assert _same_bits(out, expected)
    assert not np.signbit(out[np.isfinite(out)]).any()       # -0.0 folds to +0.0, as numpy's remainder
    assert ((out[np.isfinite(out)] >= 0.0) & (out[np.isfinite(out)] < 360.0)).all()


@pytest.mark.parametrize("scale", [_DEG_PER_RAD, 60.0])
def test_scaled_run_major_equals_the_numpy_conversion_of_the_transposed_samples(scale):
    x = _edge_cases()
    out = kernels.run_major(x, scale, False, np.empty(x.shape[::-1]))
    numpy_form = np.degrees if scale == _DEG_PER_RAD else nm_per_min_to_kn
    assert _same_bits(out, numpy_form(np.ascontiguousarray(x.T)))


def test_target_course_run_major_equals_the_numpy_form_where_speed_is_zero_or_not():
    rng = np.random.default_rng(3)
    vn, ve = rng.normal(0.0, 0.2, (2, 50, 12))
    vn[::3], ve[::3] = 0.0, 0.0                      # stopped targets: course 0
    vn[1, :4], ve[1, :4] = [0.0, -0.0, 0.0, -0.0], [-0.0, 0.0, 1e-300, np.nan]
    speed = np.hypot(vn, ve)
    out = kernels.course_run_major(np.arctan2(ve, vn), speed, _DEG_PER_RAD, np.empty((12, 50)))
    expected = np.where(speed.T > 0, compass_deg(np.arctan2(ve.T, vn.T)), 0.0)
    assert _same_bits(out, np.ascontiguousarray(expected))
