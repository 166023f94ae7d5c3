"""The README's examples are real: its scenario is the file it names, its plugin the example file."""

import re
import tomllib
from pathlib import Path

from mvff.scenario_io import load_scenario, scenario_from_dict

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text(encoding="utf-8")


def fenced(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def test_the_readme_orients_in_at_most_250_lines():
    assert README.count("\n") <= 250


def test_the_scenario_example_is_the_paper_file_it_names_shortened():
    (block,) = fenced("toml")
    short = scenario_from_dict(tomllib.loads(block), "README.md")
    full = load_scenario(ROOT / "scenarios" / "paper" / "paper-c-fig23.toml")
    assert short.own_ship == full.own_ship and short.obstacles == full.obstacles
    assert (short.id, short.duration_min, short.dt_min) == (full.id, full.duration_min, full.dt_min)


def test_the_plugin_example_is_the_example_file_and_ten_lines_of_code():
    (block,) = fenced("python")
    source = (ROOT / "examples" / "navigators" / "keep_heading.py").read_text(encoding="utf-8")
    assert block == source
    code = [line for line in block.splitlines() if line.strip() and not line.strip().startswith(('"""', "#"))]
    assert len(code) <= 10, code


def test_the_two_commands_and_the_docs_it_links_exist():
    assert "make run" in README and "make test" in README
    for target in re.findall(r"\]\((docs/[^)#]+)", README):
        assert (ROOT / target).is_file(), target


def test_the_plugin_example_runs_and_follows_its_leg():
    from mvff.scenario_io import with_navigator
    from mvff.sim import SimContext, simulate

    spec = f"{ROOT / 'examples' / 'navigators' / 'keep_heading.py'}:KeepHeading"
    scenario = with_navigator(load_scenario(ROOT / "scenarios" / "paper" / "paper-c-fig23.toml"), spec)
    traj = simulate([scenario], SimContext.default())
    assert traj.goal_reached[0]
    assert abs(traj.own_north_nm[0] - 10.0).max() < 0.05      # on the leg north = 10 nm, the target ignored
