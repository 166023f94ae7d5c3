"""The example client (examples/navigators/starboard_client.py, no mvff import) gives, step by step,
the commands of an in-process reference of the same rule, on observations from real scenarios."""

from __future__ import annotations

import ast

import numpy as np
import pytest

from mvff.sim import SimContext
from mvff.sim.trajectory import GuidanceMode

from navigator_helpers import EXAMPLES, StarboardReference, load_example

# The client works in degrees and knots, the reference in radians and nm/min: the same numbers
# up to the rounding of the unit conversions at the protocol's edge.
HEADING_ATOL_RAD = 1e-9
DIAG_RTOL = 1e-9


def _compare(batch):
    process_cls = load_example("starboard_process.py", "StarboardProcess")
    ctx = SimContext.default()
    ref = StarboardReference(batch.scenarios, [StarboardReference.Params()] * len(batch.scenarios), ctx)
    counts = {"steps": 0, "rows": 0, "avoiding": 0}
    with process_cls(batch.scenarios, [process_cls.Params()] * len(batch.scenarios), ctx) as nav:
        nav.init_state(len(batch.scenarios))
        ref.init_state(len(batch.scenarios))
        for obs in batch.observations:
            out, want = nav.step(obs, None).command, ref.step(obs, None).command
            where = f"t = {obs.t_min[0]:g} min"
            assert out.mode.tolist() == want.mode.tolist(), where
            diff = np.angle(np.exp(1j * (out.heading_rad - want.heading_rad)))
            assert np.abs(diff).max() <= HEADING_ATOL_RAD, where
            assert out.speed_nm_per_min is None
            assert sorted(out.diagnostics) == sorted(want.diagnostics)
            for name, value in want.diagnostics.items():
                np.testing.assert_allclose(out.diagnostics[name], value, rtol=DIAG_RTOL, atol=1e-12, err_msg=where)
            counts["steps"] += 1
            counts["rows"] += len(obs.rows)
            counts["avoiding"] += int((want.mode == GuidanceMode.COLLISION_AVOIDANCE).sum())
    return counts


def test_paper_cases_in_and_out_of_process(paper_batch):
    counts = _compare(paper_batch)
    # Both branches of the rule are exercised, not only track keeping.
    assert counts["avoiding"] > 50 and counts["rows"] - counts["avoiding"] > 1000, counts


def test_generated_encounters_in_and_out_of_process(campaign_batch):
    counts = _compare(campaign_batch)
    assert counts["avoiding"] > 20 and counts["rows"] - counts["avoiding"] > 500, counts


def test_the_client_needs_nothing_but_the_standard_library():
    import sys

    tree = ast.parse((EXAMPLES / "starboard_client.py").read_text())
    imported = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported |= {n.module.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    assert imported <= set(sys.stdlib_module_names), imported - set(sys.stdlib_module_names)


def test_client_and_declaration_agree_on_identity_and_defaults():
    cls = load_example("starboard_process.py", "StarboardProcess")
    client = load_example("starboard_client.py", "DEFAULTS")
    assert cls.Params().model_dump() == client
    assert StarboardReference.Params().model_dump() == client


@pytest.mark.parametrize("turn_deg", [30.0, 45.0])
def test_params_from_the_scenario_reach_the_client(paper_batch, turn_deg):
    process_cls = load_example("starboard_process.py", "StarboardProcess")
    scenarios = paper_batch.scenarios
    params = [process_cls.Params(turn_deg=turn_deg)] * len(scenarios)
    ref = StarboardReference(scenarios, [StarboardReference.Params(turn_deg=turn_deg)] * len(scenarios),
                             SimContext.default())
    obs = next(o for o in paper_batch.observations
               if (ref.step(o, None).command.mode == GuidanceMode.COLLISION_AVOIDANCE).any())
    with process_cls(scenarios, params, SimContext.default()) as nav:
        nav.init_state(len(scenarios))
        got = nav.step(obs, None).command.heading_rad
    want = ref.step(obs, None).command.heading_rad
    assert np.abs(np.angle(np.exp(1j * (got - want)))).max() <= HEADING_ATOL_RAD
