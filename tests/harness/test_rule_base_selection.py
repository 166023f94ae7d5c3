"""Selecting a rule base by name: spec field, CLI option, run identity and storage."""

import json
from pathlib import Path

import pytest

from harness.cli import main
from harness.oracles import default_oracle_config
from harness.pipeline import HarnessContext, run_id
from mvff.errors import InputError
from mvff.fuzzy import DEFAULT_RULE_BASE, load_rule_base, rule_base_names
from mvff.scenario_io import load_scenario, scenario_from_dict

PAPER = Path(__file__).resolve().parents[2] / "scenarios" / "paper"
FIG23 = PAPER / "paper-c-fig23.toml"


def test_unknown_rule_base_in_a_scenario_is_an_input_error():
    data = load_scenario(FIG23).model_dump(mode="json")
    data["own_ship"]["navigator"]["rule_base"] = "no-such-base"
    with pytest.raises(InputError, match="rule_base"):
        scenario_from_dict(data, "probe.toml")


def test_default_rule_base_keeps_the_scenario_content_hash():
    scenario = load_scenario(FIG23)
    assert scenario.own_ship.navigator.rule_base is None
    named = scenario.with_rule_base(DEFAULT_RULE_BASE)
    assert '"rule_base"' not in scenario.canonical_json() and '"rule_base"' in named.canonical_json()


@pytest.mark.parametrize("name", rule_base_names())
def test_selecting_a_rule_base_changes_the_run_id(name, capsys):
    scenario = load_scenario(FIG23)
    keys = {n: load_rule_base(n).key for n in rule_base_names()}
    profile = default_oracle_config().hash
    ids = {n: run_id(scenario, k, profile) for n, k in keys.items()}
    assert len(set(ids.values())) == len(ids)
    main(["run", str(FIG23), "--json", "--rule-base", name])
    rec = json.loads(capsys.readouterr().out)
    assert rec["rule_base"] == name and rec["run_id"] == ids[name]
    ctx = HarnessContext.for_rule_base(name)
    assert ctx.sim.rule_base_of(scenario).name == name


def test_scenario_naming_a_rule_base_runs_on_it_and_stores_it(tmp_path, capsys):
    other = [n for n in rule_base_names() if n != DEFAULT_RULE_BASE]
    if not other:
        pytest.skip("only one packaged rule base")
    path = tmp_path / "named.toml"
    text = FIG23.read_text().replace('kind = "mvff"', f'kind = "mvff"\nrule_base = "{other[0]}"', 1)
    path.write_text(text)
    main(["run", str(path), "--json", "--out", str(tmp_path / "out"), "--mcap", "none"])
    rec = json.loads(capsys.readouterr().out)
    assert rec["rule_base"] == other[0]
    from harness.storage import query
    stored = query(tmp_path / "out" / "dataset", "SELECT rule_base, rule_base_hash FROM runs")
    assert stored.to_dict("records") == [{"rule_base": other[0], "rule_base_hash": load_rule_base(other[0]).hash}]
