"""Helpers for the navigator tests: observations from real scenarios, scripted child processes,
and an in-process reference of the starboard rule of examples/navigators/starboard_client.py."""

from __future__ import annotations

import importlib.util
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from mvff.guidance.route import leg_geometry
from mvff.navigators.api import Observation
from mvff.navigators.process import ProcessNavigator
from starboard_reference import StarboardReference  # noqa: F401  (re-exported for the tests)
from mvff.scenario_io import load_scenario
from mvff.sim import SimContext, simulate
from mvff.sim.simulator import build_batch
from mvff.sim.trajectory import GuidanceMode
from mvff.units import body_to_ne_velocity, course_to_velocity, kn_to_nm_per_min, wrap_pi

ROOT = Path(__file__).resolve().parents[3]
FAKE = Path(__file__).with_name("fake_navigator.py")
EXAMPLES = ROOT / "examples" / "navigators"


@dataclass(frozen=True)
class Batch:
    scenarios: tuple
    observations: list[Observation]


def observations_from_simulation(scenarios, every: int = 1) -> list[Observation]:
    """What a navigator of this group would have seen at every `every`-th guidance step of the
    scenarios' own runs (simulated with their own navigator), rows dropping out as they end."""
    traj = simulate(scenarios, SimContext.default())
    batch = build_batch(scenarios)
    ids = tuple(s.id for s in scenarios)
    out = []
    for k in range(0, len(traj.t_min), every):
        rows = np.flatnonzero(traj.mode[:, k] != GuidanceMode.FINISHED)
        if not rows.size:
            break
        pos = np.stack([traj.own_north_nm[rows, k], traj.own_east_nm[rows, k]], axis=1)
        heading = np.radians(traj.own_heading_deg[rows, k])
        vn, ve = body_to_ne_velocity(traj.own_heading_deg[rows, k], traj.own_surge_kn[rows, k],
                                     traj.own_sway_kn[rows, k])
        leg = leg_geometry(pos, batch.waypoints[rows], traj.leg_index[rows, k].astype(np.intp))
        tgt_pos = np.stack([traj.target_north_nm[rows, :, k], traj.target_east_nm[rows, :, k]], axis=-1)
        tgt_vel = course_to_velocity(traj.target_course_deg[rows, :, k], traj.target_speed_kn[rows, :, k])
        out.append(Observation(
            rows=rows.astype(np.intp), t_min=np.full(rows.size, traj.t_min[k]),
            scenario_ids=tuple(ids[i] for i in rows), own_pos_nm=pos, own_heading_rad=wrap_pi(heading),
            own_vel_nm_per_min=kn_to_nm_per_min(np.stack([vn, ve], axis=1)),
            service_speed_nm_per_min=kn_to_nm_per_min(np.array([scenarios[i].own_ship.speed_kn for i in rows])),
            leg=leg, target_ids=tuple(traj.target_ids(i) for i in rows), target_pos_nm=tgt_pos,
            target_vel_nm_per_min=tgt_vel, target_present=traj.target_present[rows]))
    return out


# The first 40 minutes hold the encounters of the paper's moving-obstacle cases and of the
# generated ones; simulating the whole voyages would only add track keeping, at many times the cost.
OBSERVED_MIN = 40.0


def _first_minutes(scenarios):
    return tuple(s.model_copy(update={"duration_min": min(s.duration_min, OBSERVED_MIN)}) for s in scenarios)


@pytest.fixture(scope="session")
def paper_batch() -> Batch:
    """The paper's 12 obstacle cases (Simulations B and C) under MVFF, every 2nd guidance step."""
    files = sorted((ROOT / "scenarios" / "paper").glob("paper-[bc]-*.toml"))
    scenarios = _first_minutes(load_scenario(f) for f in files)
    return Batch(scenarios, observations_from_simulation(scenarios, every=2))


@pytest.fixture(scope="session")
def campaign_batch() -> Batch:
    """14 generated encounters of every kind (two of each, multi-target ones included)."""
    from harness.campaign.generate import generate_encounters, generate_scenarios

    scenarios = _first_minutes(generate_scenarios(generate_encounters(14, seed=0), "mvff"))
    return Batch(scenarios, observations_from_simulation(scenarios, every=2))


def make_process_navigator(argv, *, name="fake", version="0", timeout_s=5.0, params_model=None, **attrs):
    """A ProcessNavigator class running argv, as a plugin file would declare it."""
    body = {"name": name, "version": version, "command": tuple(argv), "timeout_s": timeout_s,
            "startup_timeout_s": attrs.pop("startup_timeout_s", 30.0), **attrs}
    if params_model is not None:
        body["Params"] = params_model
    return type("FakeProcessNavigator", (ProcessNavigator,), body)


@pytest.fixture
def fake_navigator():
    """make(behaviour, at_step, scenarios, **class attrs) -> a ProcessNavigator (closed after the test)."""
    made: list[ProcessNavigator] = []

    def make(behaviour: str, at_step: int = 0, scenarios=(), **attrs) -> ProcessNavigator:
        cls = make_process_navigator([sys.executable, str(FAKE), behaviour, str(at_step)], **attrs)
        nav = cls(scenarios, [cls.Params() for _ in scenarios], SimContext.default())
        made.append(nav)
        return nav

    yield make
    for nav in made:
        nav.close()


def load_example(file: str, attr: str):
    """A class from a file under examples/navigators (as `path/file.py:attr` will load it)."""
    path = EXAMPLES / file
    spec = importlib.util.spec_from_file_location(f"_example_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return getattr(module, attr)
