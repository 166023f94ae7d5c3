"""Real simulated runs for the recording tests (test_mcap_fast, test_recording_state), one run
written by either writer, and the code change that moves every stored run's digest (test_record,
test_replay). The module name is unique on purpose: test directories here have no __init__.py."""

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


def change_the_code(monkeypatch) -> None:
    """MVFF's collision-avoidance offset one part in 10^9 larger: every run that avoids something
    (each of the tests' stored campaigns) gets another trajectory digest. Undone by monkeypatch."""
    import mvff.navigators.builtins as builtins

    original = builtins.collision_avoidance_offset

    def changed(*args, **kwargs):
        psi_ca, avoiding = original(*args, **kwargs)
        return psi_ca * (1.0 + 1e-9), avoiding

    monkeypatch.setattr(builtins, "collision_avoidance_offset", changed)
