"""A digest of each run's trajectory, stored in the runs table (`trajectory_digest`).

The steps of most runs are not kept (`--steps failures`), so a run is recorded or replayed later
by simulating its stored scenario again (`harness.storage.record`). The digest says whether that
simulation is the run that was stored: it covers every array the steps tables and the recordings
are built from, at full precision (float64 bytes, not the stored float32), over the run's active
steps. Any change of code path that moves one bit of the trajectory changes it, and the
re-simulation is then refused rather than passed off as the stored run.
"""

from __future__ import annotations

import hashlib

import numpy as np

from mvff.sim.trajectory import Trajectory

# Bump when the digested content changes (a stored digest of another version is not comparable).
DIGEST_VERSION = "t1"
_OWN = ("own_north_nm", "own_east_nm", "own_heading_deg", "own_surge_kn", "own_sway_kn",
        "own_yaw_rate_deg_per_min", "rudder_deg", "psi_tk_deg", "psi_ca_deg", "psi_d_deg", "mode", "leg_index",
        "cross_track_nm")
_TARGET = ("target_north_nm", "target_east_nm", "target_course_deg", "target_speed_kn")


def trajectory_digests(traj: Trajectory) -> list[str]:
    """`<DIGEST_VERSION>:<32 hex>` for each run of a batch."""
    active = traj.active()
    n_active = active.sum(axis=1)
    # A run's active steps are its first ones (time ascends): a slice of each array, converted
    # to little-endian float64 once for the batch, is handed to the hash as it is (a row of a
    # C-contiguous array is one buffer), the same bytes as index arrays and copies gave.
    prefix = np.array_equal(active, np.arange(traj.n_steps)[None, :] < n_active[:, None])
    f8 = lambda a: np.ascontiguousarray(a, dtype="<f8")  # noqa: E731
    t_min = f8(traj.t_min)
    own = [(name.encode(), f8(getattr(traj, name))) for name in _OWN]
    speed_cmd = None if traj.speed_cmd_kn is None else f8(traj.speed_cmd_kn)
    diagnostics = [(name.encode(), f8(traj.diagnostics[name])) for name in sorted(traj.diagnostics)]
    targets = [f8(getattr(traj, name)) for name in _TARGET]
    out = []
    for k in range(traj.n_scenarios):
        steps = slice(0, int(n_active[k])) if prefix else np.flatnonzero(active[k])
        slots = np.flatnonzero(traj.target_present[k])
        h = hashlib.sha256()
        h.update(t_min[steps])
        for name, values in own:
            h.update(name)
            h.update(values[k, steps])
        # What the run itself holds, not what its batch does: no speed command is NaN whether or
        # not another navigator of the batch commands speeds (then the batch has the array), and
        # only the diagnostics this run's navigator reports count (a batch holds every
        # navigator's names, NaN for the others' runs; the steps tables and recordings leave
        # NaN diagnostics out too).
        h.update(b"speed_cmd_kn")
        h.update(np.full(int(n_active[k]), np.nan, dtype="<f8") if speed_cmd is None else speed_cmd[k, steps])
        for name, series in diagnostics:
            values = series[k, steps]
            if np.isnan(values).all():
                continue
            h.update(name)
            h.update(values)
        h.update(",".join(traj.target_ids(k)[m] for m in slots).encode())
        for values in targets:
            h.update(np.ascontiguousarray(values[k][slots][:, steps]))
        out.append(f"{DIGEST_VERSION}:{h.hexdigest()[:32]}")
    return out
