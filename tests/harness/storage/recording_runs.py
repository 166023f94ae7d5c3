"""Real simulated runs for the recording tests (test_mcap_fast, test_recording_state), and one run
written by either writer. The module name is unique on purpose: test directories here have no
__init__.py."""

from __future__ import annotations

from harness.campaign import CampaignConfig
from harness.campaign.runner import unit_scenarios
from harness.pipeline import HarnessContext, evaluate_batch
from harness.storage import McapOptions, write_run_mcap
from mvff.scenario_io import scenario_to_toml


def generated_batch():
    """7 generated encounters: one of each kind, a static obstacle and several targets among them."""
    config = CampaignConfig(count=7, seed=5, navigators=("mvff",))
    return evaluate_batch(unit_scenarios(config, config.units()[0]), HarnessContext.default())


def write_recording(path, res, i, reference, options=McapOptions()):
    """Run `i` of the batch result `res` recorded at `path`, by the reference (format 2) writer or
    the present one."""
    traj = res.trajectory
    return write_run_mcap(path, traj, i, tcpa_min=res.cpa.tcpa_min[i], dcpa_nm=res.cpa.dcpa_nm[i],
                          oracle_events=[r.to_dict() for r in res.oracle_results[i] if r.applicable and not r.passed],
                          scenario_toml=scenario_to_toml(traj.scenarios[i]), metadata={"run_id": res.run_ids[i]},
                          target_encounters=list(res.encounters[i]), reference=reference, options=options)
