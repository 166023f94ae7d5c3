"""The example client (examples/navigators/starboard_client.py, no mvff import) gives, step by step,
the commands of an in-process reference of the same rule, on observations from real scenarios."""

from __future__ import annotations

import ast

import numpy as np
import pytest

from mvff.sim import SimContext
from mvff.sim.trajectory import GuidanceMode

from navigator_helpers import EXAMPLES, StarboardReference, load_example
from starboard_reference import Held

# The client works in degrees and knots, the reference in radians and nm/min: the same numbers
# up to the rounding of the unit conversions at the protocol's edge.
HEADING_ATOL_RAD = 1e-9
DIAG_RTOL = 1e-9


class _Stepper:
    """Steps the in-process reference as the simulator does: its state sliced to the
    observation's rows before `step`, and the rows written back after."""

    def __init__(self, nav, n: int):
        self.nav, self.state = nav, nav.init_state(n)

    def step(self, obs):
        result = self.nav.step(obs, Held(self.state.slot[obs.rows]))
        self.state.slot[obs.rows] = result.state.slot
        return result.command


def _compare(batch):
    process_cls = load_example("starboard_process.py", "StarboardProcess")
    ctx = SimContext.default()
    n = len(batch.scenarios)
    ref = _Stepper(StarboardReference(batch.scenarios, [StarboardReference.Params()] * n, ctx), n)
    counts = {"steps": 0, "rows": 0, "avoiding": 0, "turns": 0}
    with process_cls(batch.scenarios, [process_cls.Params()] * n, ctx) as nav:
        nav.init_state(n)
        before = np.zeros(n, dtype=bool)
        for obs in batch.observations:
            out, want = nav.step(obs, None).command, ref.step(obs)
            where = f"t = {obs.t_min[0]:g} min"
            assert out.mode.tolist() == want.mode.tolist(), where
            diff = np.angle(np.exp(1j * (out.heading_rad - want.heading_rad)))
            assert np.abs(diff).max() <= HEADING_ATOL_RAD, where
            assert out.speed_nm_per_min is None
            assert out.diagnostics["held_target_slot"].tolist() == want.diagnostics["held_target_slot"].tolist(), where
            assert sorted(out.diagnostics) == ["held_target_slot"]
            avoiding = want.mode == GuidanceMode.COLLISION_AVOIDANCE
            counts["steps"] += 1
            counts["rows"] += len(obs.rows)
            counts["avoiding"] += int(avoiding.sum())
            counts["turns"] += int((avoiding & ~before[obs.rows]).sum())
            before[obs.rows] = avoiding
    return counts


def test_paper_cases_in_and_out_of_process(paper_batch):
    counts = _compare(paper_batch)
    # Both branches of the rule are exercised, turns are started, held and ended.
    assert counts["avoiding"] > 50 and counts["rows"] - counts["avoiding"] > 1000 and counts["turns"] >= 3, counts


def test_generated_encounters_in_and_out_of_process(campaign_batch):
    counts = _compare(campaign_batch)
    assert counts["avoiding"] > 20 and counts["rows"] - counts["avoiding"] > 500 and counts["turns"] >= 5, counts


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
    n = len(scenarios)
    ref = _Stepper(StarboardReference(scenarios, [StarboardReference.Params(turn_deg=turn_deg)] * n,
                                      SimContext.default()), n)
    with process_cls(scenarios, [process_cls.Params(turn_deg=turn_deg)] * n, SimContext.default()) as nav:
        nav.init_state(n)
        turning = 0
        for obs in paper_batch.observations[:40]:
            got, want = nav.step(obs, None).command, ref.step(obs)
            assert np.abs(np.angle(np.exp(1j * (got.heading_rad - want.heading_rad)))).max() <= HEADING_ATOL_RAD
            turning += int((want.mode == GuidanceMode.COLLISION_AVOIDANCE).sum())
    assert turning > 0


def test_the_declared_params_are_those_of_the_in_process_plugin():
    process_cls = load_example("starboard_process.py", "StarboardProcess")
    try:
        plugin = load_example("starboard_rule.py", "StarboardRule")
    except FileNotFoundError:
        pytest.skip("examples/navigators/starboard_rule.py (the in-process plugin) is not in this tree")
    assert process_cls.Params.model_json_schema()["properties"] == plugin.Params.model_json_schema()["properties"]
