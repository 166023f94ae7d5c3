"""The navigator registry (mvff.navigators.registry): entry-point, module and file specs, clear
errors for broken plugins, params validated per navigator, and navigator identity."""

from pathlib import Path
from textwrap import dedent

import numpy as np
import pytest

from harness.oracles import default_oracle_config
from harness.pipeline import run_id
from mvff.errors import InputError
from mvff.fuzzy.rulebase import load_rule_base
from mvff.navigators import Command, Navigator, StepResult
from mvff.navigators.builtins import MVFF, SBMPC, TrackKeeping
from mvff.navigators.registry import NavigatorLoadError, builtin_names, resolve_navigator
from mvff.scenario_io import load_scenario, scenario_from_dict
from mvff.sim import SimContext, simulate

ROOT = Path(__file__).resolve().parents[3]
FIG23 = ROOT / "scenarios" / "paper" / "paper-c-fig23.toml"
EXAMPLE = ROOT / "examples" / "navigators" / "starboard_rule.py"


class HoldNorth(Navigator):
    name = "hold-north"
    version = "3"

    def step(self, obs, state):
        return StepResult(Command(np.zeros(obs.rows.size)))


class NotANavigator:
    name = "nope"


def plugin_file(tmp_path: Path, body: str, name: str = "plugin.py") -> Path:
    path = tmp_path / name
    path.write_text(dedent(body))
    return path


def test_the_builtins_are_registered_entry_points_of_the_mvff_package():
    assert builtin_names() == ("colregs", "manoeuvre", "mvff", "sbmpc", "track-keeping", "vff")
    assert resolve_navigator("mvff") is MVFF and resolve_navigator("sbmpc") is SBMPC
    assert resolve_navigator("track-keeping") is TrackKeeping


def test_module_and_file_specs_resolve_to_their_class():
    assert resolve_navigator(f"{__name__}:HoldNorth") is HoldNorth
    cls = resolve_navigator(f"{EXAMPLE}:StarboardRule")
    assert cls.name == "starboard-rule" and issubclass(cls, Navigator)
    # one module per file: resolving again gives the same class
    assert resolve_navigator(f"{EXAMPLE}:StarboardRule") is cls


@pytest.mark.parametrize("body, problem", [
    ("raise RuntimeError('boom')\n", "importing"),
    ("x = 1\n", "has no attribute 'Plugin'"),
    ("class Plugin:\n    pass\n", "not a Navigator subclass"),
    ("""
     from pydantic import Field
     from mvff.navigators.api import Navigator, NavigatorParams
     class P(NavigatorParams):
         gain: float = Field(-1.0, gt=0.0)
     class Plugin(Navigator):
         name = "bad-params"
         Params = P
         def step(self, obs, state):
             raise NotImplementedError
     """, "Params() must work with its defaults"),
    ("""
     from mvff.navigators.api import Navigator
     class Plugin(Navigator):
         name = "Bad Name"
         def step(self, obs, state):
             raise NotImplementedError
     """, "name must be a lower-case name"),
])
def test_a_broken_plugin_is_an_input_error_listing_the_available_navigators(tmp_path, body, problem):
    path = plugin_file(tmp_path, body)
    with pytest.raises(NavigatorLoadError) as info:
        resolve_navigator(f"{path}:Plugin")
    text = str(info.value)
    assert problem in text and "mvff, sbmpc, track-keeping, vff" in text
    assert isinstance(info.value, InputError)


@pytest.mark.parametrize("spec", ["mine", "no.such.module:Thing", "missing/file.py:Thing", f"{__name__}:NotANavigator"])
def test_unknown_specs_are_refused(spec):
    with pytest.raises(NavigatorLoadError, match="mvff, sbmpc, track-keeping, vff"):
        resolve_navigator(spec)


def test_cli_exits_2_for_an_unknown_navigator_and_lists_them(capsys):
    from harness.cli import main

    for args in (["run", str(FIG23), "--navigator", "mine"], ["campaign", "--count", "1", "--navigator", "nope.py:X"],
                 ["nightly", "--navigator", "mine"]):
        # Exit 2, reported with the other inputs' errors (issue 25: not a parse-time stop).
        assert main(args) == 2
        err = capsys.readouterr().err
        assert args[-1] in err and "mvff, sbmpc, track-keeping, vff" in err


def test_mvff_navigators_lists_name_version_and_source(capsys):
    from harness.cli import main

    assert main(["navigators", "--spec", f"{EXAMPLE}:StarboardRule"]) == 0
    out = capsys.readouterr().out
    for line in ("mvff             1        entry point", "sbmpc            2        entry point"):
        assert line in out
    assert "starboard-rule   1        file" in out


def _scenario(navigator: dict, source="<test>"):
    return scenario_from_dict({
        "id": "ho", "duration_min": 30.0, "dt_min": 0.1,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 20.0, "east_nm": 0.0}], "navigator": navigator},
        "obstacles": [{"id": "t", "kind": "moving", "north_nm": 7.0, "east_nm": 0.2, "course_deg": 180.0,
                       "speed_kn": 15.0}],
    }, source)


def test_params_are_validated_by_the_navigators_model_naming_file_and_field():
    with pytest.raises(InputError) as info:
        _scenario({"kind": "sbmpc", "params": {"d_safe_nmm": 2.0}}, "f.toml")
    assert info.value.source == "f.toml" and info.value.field == "own_ship.navigator.params.d_safe_nmm"
    assert "unknown key" in str(info.value) and "d_safe_nm" in str(info.value)
    with pytest.raises(InputError) as info:
        _scenario({"kind": "sbmpc", "params": {"kappa": "10"}})     # strict: no string numbers
    assert info.value.field == "own_ship.navigator.params.kappa"
    with pytest.raises(InputError, match="unknown key"):
        _scenario({"kind": "mvff", "params": {"kappa": 10.0}})      # mvff has no params of its own
    with pytest.raises(InputError) as info:
        _scenario({"kind": "mine"})
    assert info.value.field == "own_ship.navigator.kind" and "track-keeping" in str(info.value)


def test_sbmpc_parameters_are_settable_per_scenario_and_change_the_run():
    default = _scenario({"kind": "sbmpc"})
    wide = _scenario({"kind": "sbmpc", "params": {"d_safe_nm": 2.0, "course_offsets_deg": [0.0, 30.0, 60.0]}})
    traj = simulate([default, wide], SimContext.default())
    assert set(np.round(traj.psi_ca_deg[1], 9)) <= {0.0, 30.0, 60.0}
    assert not np.array_equal(traj.own_east_nm[0], traj.own_east_nm[1])
    # each row of a mixed batch equals its run alone
    alone = simulate([wide], SimContext.default())
    np.testing.assert_array_equal(alone.own_east_nm[0], traj.own_east_nm[1])


def test_an_empty_params_table_keeps_content_hashes():
    scenario = load_scenario(FIG23)
    assert "params" not in scenario.canonical_json()
    assert scenario.content_hash() == "a88caaf1ada9a854"     # the hash before the field existed
    with_params = scenario.with_navigator("sbmpc")
    changed = with_params.model_copy(update={"own_ship": with_params.own_ship.model_copy(update={
        "navigator": with_params.own_ship.navigator.model_copy(update={"params": {"kappa": 5.0}})})})
    assert '"params":{"kappa":5.0}' in changed.canonical_json()


def test_two_navigators_versions_or_param_sets_never_share_a_run_id(tmp_path):
    key, profile = load_rule_base().key, default_oracle_config().hash
    base = load_scenario(FIG23)
    v1 = plugin_file(tmp_path, """
        import numpy as np
        from mvff.navigators.api import Command, Navigator, StepResult
        class Plugin(Navigator):
            name = "mvff"          # a plugin may even reuse a built-in's name: the spec differs
            version = "1"
            def step(self, obs, state):
                return StepResult(Command(np.zeros(obs.rows.size)))
        class Plugin2(Plugin):
            version = "2"
        """)
    specs = ["mvff", "vff", f"{__name__}:HoldNorth", f"{v1}:Plugin", f"{v1}:Plugin2"]
    ids = [run_id(base.with_navigator(s), key, profile) for s in specs]
    sb = base.with_navigator("sbmpc")
    for params in ({}, {"kappa": 5.0}, {"kappa": 6.0}):
        nav = sb.own_ship.navigator.model_copy(update={"params": params})
        ids.append(run_id(sb.model_copy(update={"own_ship": sb.own_ship.model_copy(update={"navigator": nav})}),
                          key, profile))
    assert len(set(ids)) == len(ids)


def test_a_navigator_raising_inside_step_is_named_with_its_runs(tmp_path):
    from mvff.sim.simulator import NavigatorStepError

    path = plugin_file(tmp_path, """
        from mvff.navigators.api import Navigator
        class Crash(Navigator):
            name = "crash"
            def step(self, obs, state):
                raise ZeroDivisionError("plugin bug")
        """)
    with pytest.raises(NavigatorStepError) as info:
        simulate([load_scenario(FIG23).with_navigator(f"{path}:Crash")], SimContext.default())
    text = str(info.value)
    assert "navigator crash" in text and "paper-c-fig23" in text and "ZeroDivisionError: plugin bug" in text
