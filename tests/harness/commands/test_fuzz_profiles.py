"""The fuzz tier, extended (issue 25): mutated oracle and generation profiles through `mvff run`
and `mvff campaign`, and arbitrary navigator commands through the simulator (fuzz_profiles).

A few inputs of each kind in the default (ci) profile; 500 of each, 1,500 in all, under
`--hypothesis-profile nightly`. Every outcome is a valid answer or exit 2 naming the file and
field (for commands: accepted exactly when the protocol's rules say the command can be sailed);
never a traceback, never a hang.
"""

from __future__ import annotations

import random
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))
import fuzz_profiles as fz  # noqa: E402

pytestmark = pytest.mark.slow  # slow tier: mutated generation profiles, each a campaign

# ci: 4 inputs of each kind (seconds); nightly: 500 of each.
EXAMPLES = 4 if settings().max_examples <= 25 else settings().max_examples // 2


@pytest.fixture(scope="module")
def workdir(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("fuzz-profiles")


@settings(max_examples=EXAMPLES, deadline=None)
@given(st.randoms(use_true_random=False))
def test_mutated_oracle_profiles_are_answered_cleanly(workdir, rnd):
    inp = fz.oracle_input(random.Random(rnd.getrandbits(64)))
    outcome = fz.check_oracles(inp, workdir)
    assert outcome.ok, f"{inp.mutation}: {outcome.why}"


@settings(max_examples=EXAMPLES, deadline=None)
@given(st.randoms(use_true_random=False))
def test_mutated_generation_profiles_are_answered_cleanly(workdir, rnd):
    inp = fz.generation_input(random.Random(rnd.getrandbits(64)))
    outcome = fz.check_generation(inp, workdir)
    assert outcome.ok, f"{inp.mutation}: {outcome.why}"


@settings(max_examples=EXAMPLES, deadline=None)
@given(st.randoms(use_true_random=False))
def test_arbitrary_navigator_commands_are_accepted_exactly_when_sailable(workdir, rnd):
    spec = fz.command_navigator(workdir)
    outcome = fz.check_command(fz.command_case(random.Random(rnd.getrandbits(64)), 1), spec,
                               fz.command_scenario(workdir, spec))
    assert outcome.ok, outcome.why


def test_the_rules_tell_sailable_from_not():
    """The test's own oracle (fuzz_profiles.sailable) on hand-made cases, so that it can fail."""
    import numpy as np

    ok = fz.CommandCase(np.array([0.1]), np.array([12 / 60]), None, {})
    assert fz.sailable(ok, 1)
    for bad in (fz.CommandCase(np.array([0.1]), np.array([-5 / 60]), None, {}),
                fz.CommandCase(np.array([0.1]), np.array([61 / 60]), None, {}),
                fz.CommandCase(np.array([0.1 + 0j]), None, None, {}),
                fz.CommandCase(np.array([0.1]), None, np.array([99], dtype=np.int8), {}),
                fz.CommandCase(np.array(["a"]), None, None, {})):
        assert not fz.sailable(bad, 1)
