"""Cheap synthetic runs for the storage tests: straight-line own ship and straight-line targets.

The simulator is not needed: a `Trajectory` is only a set of arrays, so these fakes build one
directly (own ship steaming at constant heading and speed, targets at constant course and speed),
with a few goal-reached runs so `Trajectory.active()` cuts some runs short.
The module name is unique on purpose: test directories here have no __init__.py.
"""

from __future__ import annotations

import numpy as np

from mvff.scenario import Scenario
from mvff.scenario_io import scenario_from_dict
from mvff.sim.trajectory import GuidanceMode, Trajectory
from mvff.units import course_to_velocity

ENCOUNTERS = ("head-on", "crossing-give-way", "overtaking-give-way")


def fake_scenario(i: int, n_targets: int, *, seed: int = 0, duration_min: float = 30.0) -> Scenario:
    """A small valid scenario: own ship heading north, `n_targets` targets ahead of it."""
    obstacles = []
    for m in range(n_targets):
        if m == n_targets - 1 and n_targets >= 3:
            obstacles.append({"id": f"buoy-{m}", "kind": "static", "north_nm": 6.0, "east_nm": -3.0})
        else:
            obstacles.append({
                "id": f"t{m}",
                "kind": "moving",
                "north_nm": 8.0 + m,
                "east_nm": 2.0 * m - 1.0,
                "course_deg": (180.0 + 25.0 * m + i) % 360.0,
                "speed_kn": 10.0 + m,
            })
    return scenario_from_dict({
        "id": f"fake-{i:04d}",
        "duration_min": duration_min,
        "dt_min": 1.0,
        "seed": seed,
        "origin": {"lat_deg": 59.9, "lon_deg": 10.7},
        "own_ship": {
            "north_nm": 0.0,
            "east_nm": 0.0,
            "heading_deg": 0.0,
            "speed_kn": 15.0,
            "waypoints": [{"north_nm": 8.0, "east_nm": 0.0}, {"north_nm": 16.0, "east_nm": 1.0}],
            "navigator": {"ca_radius_nm": 3.0},
        },
        "obstacles": obstacles,
    })


def fake_trajectory(n_runs: int = 4, *, n_steps: int = 31, max_targets: int = 3, first: int = 0,
                    seed: int = 0) -> Trajectory:
    """A batch of `n_runs` straight-line runs; run k has 1 + (k % max_targets) targets.

    Every third run reaches its goal at t = 20 min, so its later steps are inactive.
    """
    rng = np.random.default_rng(seed + first)
    t_min = np.arange(n_steps, dtype=float)
    n_targets = [1 + (k % max_targets) for k in range(n_runs)]
    scenarios = tuple(fake_scenario(first + k, n_targets[k], seed=seed, duration_min=float(n_steps - 1))
                      for k in range(n_runs))
    N, M, T = n_runs, max_targets, n_steps

    heading = np.full((N, T), 0.0) + rng.uniform(0, 5, (N, 1))
    v_own = course_to_velocity(heading, 15.0)                       # (N, T, 2) nm/min
    own_n = np.cumsum(np.concatenate([np.zeros((N, 1)), v_own[:, :-1, 0]], axis=1), axis=1)
    own_e = np.cumsum(np.concatenate([np.zeros((N, 1)), v_own[:, :-1, 1]], axis=1), axis=1)

    tn = np.zeros((N, M, T))
    te = np.zeros((N, M, T))
    tc = np.zeros((N, M, T))
    ts = np.zeros((N, M, T))
    present = np.zeros((N, M), dtype=bool)
    for k, sc in enumerate(scenarios):
        for m, ob in enumerate(sc.obstacles):
            present[k, m] = True
            course = ob.course_deg or 0.0
            speed = ob.speed_kn or 0.0
            v = course_to_velocity(course, speed)
            tn[k, m] = ob.north_nm + v[0] * t_min
            te[k, m] = ob.east_nm + v[1] * t_min
            tc[k, m] = course
            ts[k, m] = speed

    mode = np.full((N, T), GuidanceMode.TRACK_KEEPING, dtype=np.int8)
    mode[:, T // 3: T // 2] = GuidanceMode.COLLISION_AVOIDANCE
    mode[:, T // 2] = GuidanceMode.ESCAPE
    goal_reached = np.array([k % 3 == 2 for k in range(N)])
    goal_time = np.where(goal_reached, 20.0, np.nan)
    mode[goal_reached, 20:] = GuidanceMode.FINISHED

    return Trajectory(
        scenarios=scenarios,
        t_min=t_min,
        own_north_nm=own_n,
        own_east_nm=own_e,
        own_heading_deg=heading,
        own_surge_kn=np.full((N, T), 15.0) + rng.normal(0, 0.1, (N, T)),
        own_sway_kn=rng.normal(0, 0.05, (N, T)),
        own_yaw_rate_deg_per_min=rng.normal(0, 1.0, (N, T)),
        rudder_deg=rng.uniform(-35, 35, (N, T)),
        psi_tk_deg=heading.copy(),
        psi_ca_deg=rng.uniform(-45, 45, (N, T)),
        psi_d_deg=(heading + 10.0) % 360.0,
        mode=mode,
        leg_index=np.zeros((N, T), dtype=np.int16),
        cross_track_nm=rng.normal(0, 0.2, (N, T)),
        target_north_nm=tn,
        target_east_nm=te,
        target_course_deg=tc,
        target_speed_kn=ts,
        target_present=present,
        goal_reached=goal_reached,
        goal_time_min=goal_time,
    )


def fake_run_rows(traj: Trajectory, *, campaign_tag: str = "c") -> list[dict]:
    """Run rows as a campaign would pass them: provenance, scalar metrics, oracle results."""
    dist = traj.target_distance_nm()
    rows = []
    for k, sc in enumerate(traj.scenarios):
        min_d = float(np.nanmin(dist[k]))
        rows.append({
            "run_id": f"{sc.id}:{campaign_tag}:{sc.seed}",
            "navigator_config_hash": "nav0123456789abc",
            "rule_base": "ruspini",
            "rule_base_hash": "rb0123456789abcd",
            "code_version": "0.1.0+test",
            "oracles_name": "test",
            "oracles_hash": "0123456789ab",
            "min_distance_nm": min_d,
            "goal_reached": bool(traj.goal_reached[k]),
            "n_mode_changes": 3,
            "oracles": [
                {"name": "min-distance", "passed": min_d > 0.5, "margin": min_d - 0.5, "t_min": 12.0,
                 "expected": "> 0.5 nm", "units": "nm"},
                {"name": "rule14_starboard", "passed": k % 2 == 0, "margin": -1.0 + k, "t_min": None},
            ],
        })
    return rows


def fake_encounters(traj: Trajectory) -> tuple[list[str], np.ndarray]:
    """(primary encounter per run, per-target encounter (N, M) with None for padding)."""
    per_run = [ENCOUNTERS[k % len(ENCOUNTERS)] for k in range(traj.n_scenarios)]
    per_target = np.full(traj.target_present.shape, None, dtype=object)
    for k in range(traj.n_scenarios):
        for m in range(traj.max_targets):
            if traj.target_present[k, m]:
                per_target[k, m] = ENCOUNTERS[(k + m) % len(ENCOUNTERS)]
    return per_run, per_target


def fake_cpa(traj: Trajectory) -> dict[str, np.ndarray]:
    """The CPA a run's evaluation hands storage ("tcpa_min", "dcpa_nm", (N, M, T), NaN where the
    slot is padding or the run has ended), computed here from the fake states (still water)."""
    from harness.encounters.cpa import cpa_from_states

    valid = traj.target_present[:, :, None] & traj.active()[:, None, :]
    own = lambda a: a[:, None, :]  # noqa: E731
    tcpa, dcpa = cpa_from_states(own(traj.own_north_nm), own(traj.own_east_nm), own(traj.own_heading_deg),
                                 own(traj.own_surge_kn), own(traj.own_sway_kn), traj.target_north_nm,
                                 traj.target_east_nm, traj.target_course_deg, traj.target_speed_kn)
    return {"tcpa_min": np.where(valid, tcpa, np.nan), "dcpa_nm": np.where(valid, dcpa, np.nan)}


def fake_target_extra(traj: Trajectory, *, with_encounter: bool = True) -> dict[str, np.ndarray]:
    """`write_batch`'s target_rows_extra as the store passes it: the CPA and the encounters."""
    extra = fake_cpa(traj)
    if with_encounter:
        extra["encounter"] = fake_encounters(traj)[1]
    return extra


def without_targets(traj: Trajectory) -> Trajectory:
    """The same runs with no targets at all (max_targets = 0)."""
    import dataclasses

    return dataclasses.replace(
        traj,
        scenarios=tuple(sc.model_copy(update={"obstacles": []}) for sc in traj.scenarios),
        target_north_nm=traj.target_north_nm[:, :0], target_east_nm=traj.target_east_nm[:, :0],
        target_course_deg=traj.target_course_deg[:, :0], target_speed_kn=traj.target_speed_kn[:, :0],
        target_present=traj.target_present[:, :0],
    )
