"""What own ship's navigator sees of the targets: AIS-like reports with noise, latency, dropouts
and a detection range (a scenario's `sensors`, mvff.scenario.SensorSpec). The oracles judge the
true states, which the simulator records; only the guidance inputs pass through this model.

Reports. Target m of a run is reported at times r_j = phase_m + j * interval (j = 0, 1, ...;
phase_m uniform in [0, interval), so targets do not report in step; without update_interval_s,
interval = dt_min and phase 0: a report at every guidance step). Report j arrives at
r_j + latency and is lost with probability dropout_probability. At time t the navigator sees the
latest report that has arrived and was not lost (looking back at most `LOOKBACK_REPORTS`
reports; a target with none of them is not seen), as reported: the true position at r_j plus
Gaussian noise (position_sigma_nm per axis), and the true course and speed at r_j plus Gaussian
noise (course_sigma_deg, speed_sigma_kn; speed clipped at 0). A target whose true range now
exceeds detection_range_nm is not seen.

Determinism. Every random number is a counter-based hash (splitmix64) of (the run's key, the
target slot, the report index, the quantity), the key taken from the scenario's seed and id. No
state is carried between steps, so a run's noise is the same in any batch, worker or process,
and whatever the other runs do. Everything is arrays over (N runs, M targets): no loop per run
in the stepping.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from mvff.scenario import Scenario
from mvff.world.obstacles import ObstacleBatch, build_obstacles
from mvff.units import course_to_velocity, nm_per_min_to_kn, s_to_min

# A report older than this many report intervals is never used: the track is lost (with a 50 %
# dropout rate, 32 lost reports in a row happen once in 4e9 reports).
LOOKBACK_REPORTS = 32


class _Stream(IntEnum):
    """The quantity a random number is drawn for (a hash input, so streams never collide)."""

    NORTH_A = 1
    NORTH_B = 2
    EAST_A = 3
    EAST_B = 4
    COURSE_A = 5
    COURSE_B = 6
    SPEED_A = 7
    SPEED_B = 8
    DROPOUT = 9
    PHASE = 10


_U64 = np.uint64
_GOLDEN, _MUL1, _MUL2 = _U64(0x9E3779B97F4A7C15), _U64(0xBF58476D1CE4E5B9), _U64(0x94D049BB133111EB)


def _splitmix(x: np.ndarray) -> np.ndarray:
    with np.errstate(over="ignore"):
        z = x + _GOLDEN
        z = (z ^ (z >> _U64(30))) * _MUL1
        z = (z ^ (z >> _U64(27))) * _MUL2
    return z ^ (z >> _U64(31))


def _uniform(key: np.ndarray, slot: np.ndarray, report: np.ndarray, stream: _Stream) -> np.ndarray:
    """Uniform in (0, 1) from the hash of (key, slot, report, stream); arrays broadcast."""
    with np.errstate(over="ignore"):
        h = _splitmix(_splitmix(_splitmix(key + _U64(int(stream))) + slot.astype(_U64)) + report.astype(_U64))
    return ((h >> _U64(11)).astype(float) + 0.5) * 2.0 ** -53


def _normal(key, slot, report, a: _Stream, b: _Stream) -> np.ndarray:
    """A standard normal by Box-Muller from two uniforms."""
    u1, u2 = _uniform(key, slot, report, a), _uniform(key, slot, report, b)
    return np.sqrt(-2.0 * np.log(u1)) * np.cos(2.0 * np.pi * u2)


def run_key(scenario: Scenario) -> int:
    """The 64-bit key of a run's sensor noise: from its scenario's seed and id."""
    digest = hashlib.sha256(f"mvff-sensors:{scenario.seed}:{scenario.id}".encode()).digest()
    return int.from_bytes(digest[:8], "little")


@dataclass(frozen=True)
class SensorBatch:
    """Sensor parameters per run (N,) and the true target motion to take reports from."""

    has_sensors: np.ndarray       # (N,) bool; runs without see the true states
    key: np.ndarray               # (N, 1) uint64
    position_sigma_nm: np.ndarray
    course_sigma_deg: np.ndarray
    speed_sigma_kn: np.ndarray
    interval_min: np.ndarray
    phased: np.ndarray            # (N,) bool: reports at a random phase (an update interval given)
    latency_min: np.ndarray
    dropout: np.ndarray
    range_nm: np.ndarray          # inf = no limit
    obstacles: ObstacleBatch      # the true target motion, `at(t)` (or mvff.sim.traffic.TargetMotion)

    def _col(self, a: np.ndarray) -> np.ndarray:
        return a[:, None]

    def sense(self, step: int, t_min: float, own_pos: np.ndarray, tgt_pos: np.ndarray,
              tgt_vel: np.ndarray, present: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position (N, M, 2), velocity (N, M, 2) in nm/min, seen (N, M)) as reported at t."""
        n, m = present.shape
        if m == 0:
            return tgt_pos, tgt_vel, present
        key = self.key
        slot = np.arange(m)[None, :]
        interval = self._col(self.interval_min)
        phase = np.where(self._col(self.phased),
                         interval * _uniform(key, slot, np.zeros((1, 1), np.int64), _Stream.PHASE), 0.0)
        # Index of the latest report that has arrived; 1e-9 keeps a report due exactly now.
        latest = np.floor((t_min - self._col(self.latency_min) - phase) / interval + 1e-9).astype(np.int64)
        back = np.arange(LOOKBACK_REPORTS)
        candidates = latest[..., None] - back                              # (N, M, L)
        kept = candidates >= 0
        if np.any(self.dropout > 0.0):
            lost = _uniform(key[..., None], slot[..., None], np.maximum(candidates, 0), _Stream.DROPOUT) \
                < self.dropout[:, None, None]
            kept &= ~lost
        has = kept.any(axis=-1)
        j = np.maximum(np.take_along_axis(candidates, np.argmax(kept, axis=-1)[..., None], -1)[..., 0], 0)
        r_min = phase + j * interval
        true_pos, true_vel = self.obstacles.at(r_min)

        def noise(a, b, sigma):
            return np.where(self._col(sigma) > 0.0, self._col(sigma) * _normal(key, slot, j, a, b), 0.0)

        pos = true_pos + np.stack([noise(_Stream.NORTH_A, _Stream.NORTH_B, self.position_sigma_nm),
                                   noise(_Stream.EAST_A, _Stream.EAST_B, self.position_sigma_nm)], axis=-1)
        speed_kn = nm_per_min_to_kn(np.hypot(true_vel[..., 0], true_vel[..., 1]))
        course_deg = np.degrees(np.arctan2(true_vel[..., 1], true_vel[..., 0]))
        speed_kn = np.maximum(speed_kn + noise(_Stream.SPEED_A, _Stream.SPEED_B, self.speed_sigma_kn), 0.0)
        course_deg = course_deg + noise(_Stream.COURSE_A, _Stream.COURSE_B, self.course_sigma_deg)
        vel = course_to_velocity(course_deg, speed_kn)
        in_range = np.hypot(*np.moveaxis(tgt_pos - own_pos[:, None, :], -1, 0)) <= self._col(self.range_nm)
        seen = present & has & in_range
        on = self.has_sensors[:, None]
        return (np.where(on[..., None], pos, tgt_pos), np.where(on[..., None], vel, tgt_vel),
                np.where(on, seen, present))


def build_sensors(scenarios: Sequence[Scenario], dt_min: float, motion=None) -> SensorBatch | None:
    """The batch's sensor model, or None when no scenario has sensors (the navigator then sees
    the true states, computed exactly as before)."""
    specs = [s.sensors for s in scenarios]
    if all(spec is None for spec in specs):
        return None

    def arr(getter, default):
        return np.array([default if spec is None else getter(spec) for spec in specs], dtype=float)

    return SensorBatch(
        has_sensors=np.array([spec is not None for spec in specs]),
        key=np.array([run_key(s) for s in scenarios], dtype=np.uint64)[:, None],
        position_sigma_nm=arr(lambda p: p.position_sigma_nm, 0.0),
        course_sigma_deg=arr(lambda p: p.course_sigma_deg, 0.0),
        speed_sigma_kn=arr(lambda p: p.speed_sigma_kn, 0.0),
        interval_min=arr(lambda p: dt_min if p.update_interval_s is None else s_to_min(p.update_interval_s), dt_min),
        phased=np.array([spec is not None and spec.update_interval_s is not None for spec in specs]),
        latency_min=arr(lambda p: s_to_min(p.latency_s), 0.0),
        dropout=arr(lambda p: p.dropout_probability, 0.0),
        range_nm=arr(lambda p: np.inf if p.detection_range_nm is None else p.detection_range_nm, np.inf),
        obstacles=build_obstacles(list(scenarios)) if motion is None else motion,
    )
