"""Compliance matrix from hand-made summaries: counts, worst margins, collisions, rendering."""

import math

from harness.campaign import OracleVerdict, RunSummary, compliance_matrix
from harness.campaign.summary import oracle_verdicts, summary_from_row


def verdict(name, passed, margin, units="nm"):
    return OracleVerdict(name=name, passed=passed, margin=margin, units=units, t_min=1.0, target="t1")


def summary(i, nav, kind, oracles, collision=False, min_dist=1.0):
    return RunSummary(index=i, navigator=nav, run_id=f"r{i}-{nav}", scenario_id=f"s{i}", kind=kind,
                      encounter=kind, passed=all(v.passed for v in oracles), collision=collision,
                      min_dist_nm=min_dist, colregs_score=0.5, oracles=tuple(oracles))


RUNS = [
    summary(0, "mvff", "head-on", [verdict("no-collision", True, 0.3), verdict("action-early", True, 2.0, "min")]),
    summary(1, "mvff", "head-on", [verdict("no-collision", False, -0.05), verdict("action-early", True, 0.5, "min")],
            collision=True, min_dist=0.05),
    summary(2, "mvff", "static", [verdict("no-collision", True, 0.6)]),
    summary(0, "vff", "head-on", [verdict("no-collision", True, 0.2)]),
]


def test_cells_count_applicable_runs_passes_and_the_worst_margin():
    m = compliance_matrix(RUNS)
    cells = m.cells.set_index(["navigator", "kind", "oracle"])
    c = cells.loc[("mvff", "head-on", "no-collision")]
    assert (c["runs"], c["passed"], c["failed"], c["worst_margin"], c["units"]) == (2, 1, 1, -0.05, "nm")
    assert cells.loc[("mvff", "head-on", "action-early")]["worst_margin"] == 0.5
    assert ("mvff", "static", "action-early") not in cells.index    # never applicable: no cell
    assert len(m.cells) == 4


def test_collisions_per_navigator_and_kind():
    m = compliance_matrix(RUNS)
    col = m.collisions.set_index(["navigator", "kind"])
    assert col.loc[("mvff", "head-on"), "collisions"] == 1
    assert col.loc[("mvff", "head-on"), "runs_passed"] == 1
    assert col.loc[("mvff", "head-on"), "min_dist_nm"] == 0.05
    assert col.loc[("vff", "head-on"), "collisions"] == 0
    assert m.total_collisions == 1


def test_wide_frame_has_navigator_kind_rows_and_oracle_columns():
    wide = compliance_matrix(RUNS).frame()
    assert list(wide.index) == [("mvff", "head-on"), ("mvff", "static"), ("vff", "head-on")]
    assert wide.loc[("mvff", "head-on"), ("no-collision", "passed")] == 1
    assert math.isnan(wide.loc[("mvff", "static"), ("action-early", "runs")])
    assert list(wide.columns.get_level_values(0).unique()) == ["no-collision", "action-early"]


def test_render_gives_one_table_per_navigator_with_units_and_cells():
    text = compliance_matrix(RUNS).render()
    assert text.count("navigator ") == 2 and text.index("navigator mvff") < text.index("navigator vff")
    mvff = text.split("navigator vff")[0]
    row = next(line for line in mvff.splitlines() if line.startswith("| no-collision [nm]"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1:] == ["1/2 (-0.05)", "1/1 (+0.60)", "2/3 (-0.05)"]
    early = next(line for line in mvff.splitlines() if line.startswith("| action-early [min]"))
    assert "·" in early
    assert "| collisions" in mvff


def test_verdicts_aggregate_targets_and_skip_not_applicable_results():
    results = [
        {"name": "no-collision", "passed": True, "margin": 0.4, "units": "nm", "t_min": 3.0, "target": "t1"},
        {"name": "no-collision", "passed": False, "margin": -0.02, "units": "nm", "t_min": 5.0, "target": "t2"},
        {"name": "goal-reached", "passed": True, "margin": None, "units": "nm", "t_min": None, "applicable": False},
        {"name": "stand-on-speed", "passed": True, "margin": None, "units": "", "t_min": None, "target": "t1"},
    ]
    v = oracle_verdicts(results)
    assert [x.name for x in v] == ["no-collision", "stand-on-speed"]
    assert (v[0].passed, v[0].margin, v[0].t_min, v[0].target) == (False, -0.02, 5.0, "t2")
    assert v[1].margin is None and v[1].passed


def test_stored_and_fresh_rows_give_the_same_summary():
    import json

    oracles = [{"name": "no-collision", "passed": True, "margin": 0.1234567890123, "units": "nm",
                "t_min": 2.5, "target": "t1", "applicable": True}]
    fresh = {"run_id": "r", "collision": False, "min_dist_nm": 0.2234567890123, "colregs_score": float("nan"),
             "oracles": oracles}
    stored = {"run_id": "r", "collision": False, "min_dist_nm": 0.2234567890123, "colregs_score": None,
              "oracles_json": json.dumps(oracles, sort_keys=True)}
    kw = dict(index=3, kind="head-on", encounter="head-on", navigator="mvff", scenario_id="s")
    assert summary_from_row(fresh, **kw) == summary_from_row(stored, **kw)


def test_a_target_view_is_told_by_its_view_of_key_alone(monkeypatch):
    """is_target_view skips parsing a text without the key's name; with it, the parsed key
    decides (a null view_of, or the words in a description, are not a view)."""
    import json

    import harness.campaign.summary as summary
    from harness.campaign.summary import is_target_view

    base = {"id": "s", "description": "", "obstacles": []}
    parsed: list[str] = []
    monkeypatch.setattr(summary.json, "loads", lambda text: parsed.append(text) or json.JSONDecoder().decode(text))
    assert not is_target_view(json.dumps(base, sort_keys=True, separators=(",", ":"))) and parsed == []
    assert not is_target_view(json.dumps({**base, "view_of": None}, sort_keys=True, separators=(",", ":")))
    assert not is_target_view(json.dumps({**base, "description": 'see "view_of": here'}))
    assert is_target_view(json.dumps({**base, "view_of": {"scenario_id": "own", "ship_id": "t1"}},
                                     sort_keys=True, separators=(",", ":")))
    assert len(parsed) == 3          # the three texts that name the key were parsed
