"""The recorded facts of a batch of runs: what every oracle, metric, store and report reads.

Arrays are indexed (scenario, step) for own ship and (scenario, target, step) for targets, one
step per guidance (outer-loop) sample, t_min[0] = 0 being the initial state. Targets are padded to
the largest count in the batch; `target_present` says which slots are real. The rows of a
simulated batch are the scenarios given, then one per navigating target (the scenario seen from
that ship, `Scenario.view_of`; mvff.sim.traffic).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from mvff.navigators.modes import GuidanceMode  # re-exported: where callers have found it
from mvff.scenario import Scenario


@dataclass(frozen=True)
class Trajectory:
    scenarios: tuple[Scenario, ...]
    t_min: np.ndarray                   # (T,)
    own_north_nm: np.ndarray            # (N, T)
    own_east_nm: np.ndarray             # (N, T)
    own_heading_deg: np.ndarray         # (N, T) compass degrees [0, 360)
    own_surge_kn: np.ndarray            # (N, T) u, body-fixed forward speed
    own_sway_kn: np.ndarray             # (N, T) v, body-fixed starboard speed
    own_yaw_rate_deg_per_min: np.ndarray  # (N, T)
    rudder_deg: np.ndarray              # (N, T) positive = starboard
    psi_tk_deg: np.ndarray              # (N, T) track-keeping heading command, compass
    psi_ca_deg: np.ndarray              # (N, T) collision-avoidance offset, + = starboard
    psi_d_deg: np.ndarray               # (N, T) desired heading, compass
    mode: np.ndarray                    # (N, T) int8 GuidanceMode
    leg_index: np.ndarray               # (N, T) int16 index of the active route leg
    cross_track_nm: np.ndarray          # (N, T) signed distance to the active leg, + = starboard of it
    target_north_nm: np.ndarray         # (N, M, T)
    target_east_nm: np.ndarray          # (N, M, T)
    target_course_deg: np.ndarray       # (N, M, T) compass degrees (0 for static)
    target_speed_kn: np.ndarray         # (N, M, T)
    target_present: np.ndarray          # (N, M) bool
    goal_reached: np.ndarray            # (N,) bool
    goal_time_min: np.ndarray           # (N,) NaN where not reached
    # (N, T) speed commanded by the navigator, NaN = none (service speed); None for
    # trajectories read back from a store written before it was stored.
    speed_cmd_kn: np.ndarray | None = None
    # The navigators' named diagnostics (mvff.navigators.api.Command.diagnostics), (N, T) float
    # each, NaN where a run's navigator does not report it (psi_tk_rad and psi_ca_rad are not
    # repeated here: they are psi_tk_deg / psi_ca_deg).
    diagnostics: Mapping[str, np.ndarray] = field(default_factory=dict)

    @property
    def n_scenarios(self) -> int:
        return self.own_north_nm.shape[0]

    @property
    def n_steps(self) -> int:
        return self.t_min.shape[0]

    @property
    def max_targets(self) -> int:
        return self.target_present.shape[1]

    def target_static(self) -> np.ndarray:
        """(N, M) bool: which target slots are static obstacles (slot m is scenario.obstacles[m])."""
        out = np.zeros(self.target_present.shape, dtype=bool)
        for i, s in enumerate(self.scenarios):
            for j, ob in enumerate(s.obstacles):
                out[i, j] = ob.kind.value == "static"
        return out

    def target_ids(self, index: int) -> tuple[str, ...]:
        return tuple(ob.id for ob in self.scenarios[index].obstacles)

    def end_time_min(self) -> np.ndarray:
        """(N,) the time a run ends: when its goal was reached, else its scenario's duration."""
        duration = np.array([s.duration_min for s in self.scenarios], dtype=float)
        return np.fmin(duration, self.goal_time_min)

    def active(self) -> np.ndarray:
        """(N, T) bool: the steps of each run, up to and including the one where it ended."""
        return self.t_min[None, :] <= self.end_time_min()[:, None] + 1e-9

    def active_of(self, k: int) -> np.ndarray:
        """(T,) bool: row k of `active()`, without the other runs' (a recording needs one run's)."""
        end = np.fmin(np.float64(self.scenarios[k].duration_min), self.goal_time_min[k])
        return self.t_min <= end + 1e-9

    def target_distance_nm(self) -> np.ndarray:
        """(N, M, T) range from own ship to each target; NaN for padding slots."""
        dn = self.target_north_nm - self.own_north_nm[:, None, :]
        de = self.target_east_nm - self.own_east_nm[:, None, :]
        dist = np.hypot(dn, de)
        return np.where(self.target_present[:, :, None], dist, np.nan)

    def select(self, index) -> "Trajectory":
        """The sub-batch of the given scenario indices (a slice or an index array)."""
        idx = np.arange(self.n_scenarios)[index]
        # A run of consecutive rows that is at least half of the batch (the runs of a batch
        # apart from their counterfactuals) is taken as views of the batch's arrays, not copies:
        # views of rows are C-contiguous as the copies were, and keep at most the other half
        # alive beside them. Trajectories are not written to after they are made.
        if idx.ndim == 1 and idx.size and 2 * idx.size >= self.n_scenarios and (np.diff(idx) == 1).all():
            idx = slice(int(idx[0]), int(idx[-1]) + 1)
        fields = {}
        for name, value in self.__dict__.items():
            if name == "scenarios":
                fields[name] = tuple(self.scenarios[idx]) if isinstance(idx, slice) else tuple(self.scenarios[i] for i in idx)
            elif name == "t_min" or value is None:
                fields[name] = value
            elif name == "diagnostics":
                fields[name] = {k: v[idx] for k, v in value.items()}
            else:
                fields[name] = value[idx]
        return Trajectory(**fields)
