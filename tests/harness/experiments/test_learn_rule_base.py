"""The learning experiment (issue 30): its start, its split, its objective, its quick run."""

import json

import numpy as np
import pytest

from harness.experiments import learn_rule_base as learn
from mvff.errors import InputError
from mvff.fuzzy import family, load_rule_base, rule_base_names
from mvff.fuzzy.consequents import N_OFFSETS


def test_the_start_vector_decodes_to_the_identified_base():
    x = learn.identified_vector()
    member, packaged = family.decode(x), load_rule_base("identified")
    for a, b in zip(member.collision.inputs + (member.track_d,), packaged.collision.inputs + (packaged.track_d,)):
        assert np.allclose(a.array, b.array, atol=1e-4), a.name
    assert member.phi_from == packaged.phi_from and member.table1_rows == packaged.table1_rows


def test_only_collision_memberships_are_learned():
    names = [family.NAMES[i] for i in learn.LEARNED]
    assert len(names) == 32
    assert not any(n.startswith("tk_") for n in names)
    assert not any(family.PARAMS[i].integer for i in learn.LEARNED)


def test_training_on_an_out_of_sample_seed_is_an_input_error():
    with pytest.raises(InputError, match="ci/nightly"):
        learn.training_set(7, (0,), quick=True)


def test_the_objective_orders_collisions_before_distance_before_the_rest():
    base = {"collision": 0.0, "min-passing-distance": 1.0, "give-way-starboard-first": 1.0,
            "action-readily-apparent": 1.0, "all": 1.0}
    one_collision = dict(base, collision=0.01)
    all_distance_fail = dict(base, **{"min-passing-distance": 0.0})
    everything_else_fails = dict(base, **{"give-way-starboard-first": 0.0, "action-readily-apparent": 0.0,
                                          "all": 0.0})
    assert learn.objective_value(base, 0) == 0
    assert learn.objective_value(everything_else_fails, 0) < learn.objective_value(all_distance_fail, 0)
    # One collision in 100 runs costs as much as 10 % of runs too close.
    assert learn.objective_value(one_collision, 0) == pytest.approx(
        learn.objective_value(dict(base, **{"min-passing-distance": 0.9}), 0))
    # A paper-case violation outweighs any training figure.
    worst = dict(base, collision=1.0, **{"min-passing-distance": 0.0, "give-way-starboard-first": 0.0,
                                         "action-readily-apparent": 0.0, "all": 0.0})
    assert learn.objective_value(base, 1) > learn.objective_value(worst, 0)


def test_quick_learning_runs_logs_and_measures_the_start(tmp_path, capsys):
    log = tmp_path / "learn.jsonl"
    assert learn.main(["--quick", "--log", str(log)]) == 0
    out = json.loads(capsys.readouterr().out)
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    meta = json.loads(log.with_suffix(".meta.json").read_text())
    assert rows[0]["generation"] == 0 and np.allclose(rows[0]["x"], learn.identified_vector())
    assert rows[0]["rates"]["runs"] == 7 and rows[0]["hard"] == 0   # identified meets its own constraints
    assert out["evaluations"] == len(rows) == meta["evaluations"] >= 2
    assert out["best_f"] <= out["start_f"]


LEARNED_BASES = [n for n in rule_base_names() if n not in ("identified", "ruspini")]


@pytest.mark.parametrize("name", LEARNED_BASES)
def test_each_packaged_learned_base_keeps_the_papers_12_cases(name):
    # The packaging gate, kept as a test: learning or streamlining must not cost a paper case.
    held, rows = learn.paper_check(name)
    assert held == 12, "\n".join(rows)
    entered = [r.split(" | ")[0].strip("| ") for r in rows if r.split(" | ")[4] == "yes"]
    assert len(entered) >= 11   # identified's 11: paper-b-b never enters (test_paper.py's strict xfail)


def test_the_learned_base_keeps_table_1():
    learned, identified = load_rule_base("learned"), load_rule_base("identified")
    assert np.array_equal(learned.collision.consequents, identified.collision.consequents)
    assert np.allclose(learned.track_d.array, identified.track_d.array)


def test_a_consequent_candidate_shifts_table_1_and_zero_offsets_are_the_start():
    x = learn.identified_vector("learned")
    start = learn.member_of(x, None)
    same = learn.member_of(x, np.zeros(N_OFFSETS))
    assert np.array_equal(start.collision.consequents, same.collision.consequents)
    assert same.consequents_source == "learned" and same.hash != start.hash
    z = np.zeros(N_OFFSETS)
    z[14] = 20.0                   # d_obs Near, phi LB
    moved = learn.member_of(x, z)
    diff = moved.collision.consequents - start.collision.consequents
    assert (diff[0, :, :, 0] >= 0).all() and diff[0, :, :, 0].any() and not diff[1].any()
    assert learn.split_candidate("both", x, np.r_[x[list(learn.LEARNED)], z])[1] is not None
    assert learn.split_candidate("memberships", x, x[list(learn.LEARNED)])[1] is None


def test_quick_consequent_learning_logs_offsets(tmp_path, capsys):
    log = tmp_path / "learn.jsonl"
    assert learn.main(["--quick", "--params", "consequents", "--start", "learned", "--log", str(log)]) == 0
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    assert rows[0]["offsets"] == [0.0] * N_OFFSETS and all(len(r["offsets"]) == N_OFFSETS for r in rows)
    assert json.loads(log.with_suffix(".meta.json").read_text())["params"] == "consequents"


def test_the_default_change_rule_needs_every_headline_figure():
    old = {"collision": 0.05, "min-passing-distance": 0.6, "give-way-starboard-first": 1.0,
           "action-readily-apparent": 0.6, "all": 0.25}
    assert learn.better_everywhere(dict(old, collision=0.01, all=0.3), old)
    assert not learn.better_everywhere(dict(old, collision=0.01, all=0.2), old)
    assert not learn.better_everywhere(old, old)


def test_a_voyage_that_never_arrives_costs_like_a_collision_unless_its_weight_is_zero():
    base = {"collision": 0.0, "min-passing-distance": 1.0, "give-way-starboard-first": 1.0,
            "action-readily-apparent": 1.0, "all": 1.0, "goal-reached": 1.0}
    stuck = dict(base, **{"goal-reached": 0.99})
    assert learn.objective_value(stuck, 0) == pytest.approx(learn.objective_value(dict(base, collision=0.01), 0))
    assert learn.objective_value(stuck, 0, dict(learn.OBJECTIVE_WEIGHTS, **{"goal-reached": 0.0})) == 0


def test_the_v_rel_groups_move_one_relative_speed_and_zero_is_the_start():
    from mvff.fuzzy.consequents import N_OFFSETS_VREL, offset_consequents
    table = load_rule_base("learned-consequents").collision.consequents
    assert N_OFFSETS_VREL == 60
    assert np.array_equal(offset_consequents(table, np.zeros(N_OFFSETS_VREL)), table)
    z = np.zeros(N_OFFSETS_VREL)
    z[24 + 7 * 0 + 2] = 10.0       # (v_rel S, theta LF)
    diff = offset_consequents(table, z) - table
    assert not diff[:, 1:].any() and not diff[:, :, [0, 1, 3, 4, 5, 6]].any()
    assert (diff[:, 0, 2] >= 0).all() and diff[:, 0, 2].any()
    z = np.zeros(N_OFFSETS_VREL)
    z[45 + 5 * 2 + 4] = -10.0      # (v_rel B, phi RB)
    diff = offset_consequents(table, z) - table
    assert not diff[:, :2].any() and (diff[:, 2, :, 4] <= 0).all() and diff[:, 2, :, 4].any()
    with pytest.raises(ValueError, match="24 or 60"):
        offset_consequents(table, np.zeros(30))


def test_a_stage_started_from_a_learned_base_shifts_its_cells():
    # Stage 3 starts from `learned-consequents`: its memberships read back, its cells the ones shifted.
    from mvff.fuzzy.consequents import N_OFFSETS_VREL
    packaged = load_rule_base("learned-consequents")
    x, cells = learn.identified_vector("learned-consequents"), learn.start_cells("learned-consequents")
    assert learn.start_cells("learned") is None       # Table 1's consequents: the family's own cells
    same = learn.member_of(x, np.zeros(N_OFFSETS_VREL), cells=cells)
    assert np.array_equal(same.collision.consequents, packaged.collision.consequents)
    for a, b in zip(same.collision.inputs, packaged.collision.inputs):
        assert np.allclose(a.array, b.array, atol=1e-4), a.name
    assert same.consequents_source == "learned"


def test_quick_learning_from_a_learned_base_logs_60_offsets_and_reports_from_a_gzipped_log(tmp_path, capsys):
    import gzip
    from mvff.fuzzy.consequents import N_OFFSETS_VREL
    log = tmp_path / "learn-3.jsonl"
    assert learn.main(["--quick", "--params", "consequents", "--start", "learned-consequents",
                       "--offset-groups", "d+v_rel", "--log", str(log)]) == 0
    capsys.readouterr()
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    meta = json.loads((tmp_path / "learn-3.meta.json").read_text())
    assert all(len(r["offsets"]) == N_OFFSETS_VREL for r in rows)
    assert meta["cells_from"] == "learned-consequents" and meta["offset_groups"] == "d+v_rel"
    packed = tmp_path / "learn-3.jsonl.gz"
    packed.write_bytes(gzip.compress(log.read_bytes()))
    log.unlink()
    read, read_meta = learn._read_log(packed)
    assert len(read) == len(rows) and read_meta == meta and read[0]["cells_from"] == "learned-consequents"
    report = tmp_path / "report.md"
    assert learn.main(["--quick", "--from-log", str(packed), "--first-stage", "3", "--oos-count", "0",
                       "--bases", "identified", "--report", str(report)]) == 0
    text = report.read_text()
    assert "Stage 3: the 60 grouped consequent offsets" in text and "shifting the cells of `learned-consequents`" in text
    assert "--offset-groups d+v_rel" in text and "--log learn-3.jsonl" in text
    assert text.count("python -m harness.experiments.learn_rule_base --seed") == 3   # stages 1 and 2 quoted
    with pytest.raises(InputError, match="first-stage"):
        learn.main(["--from-log", str(packed), "--first-stage", "2", "--oos-count", "0"])


def test_learned_3_is_a_candidate_of_the_kept_stage_3_log():
    # The committed log reproduces the packaged base: one of its candidates decodes to learned-3's cells.
    from pathlib import Path
    log, meta = learn._read_log(Path(learn.ROOT) / "docs" / "data" / "learn-3.jsonl.gz")
    assert meta["cells_from"] == "learned-consequents" and meta["offset_groups"] == "d+v_rel"
    assert not set(meta["train_seeds"]) & {0, learn.VALIDATE_SEED}
    packaged = load_rule_base("learned-3")
    cells = learn.start_cells(meta["cells_from"])
    hits = [r for r in log if r["hard"] == 0 and np.array_equal(
        learn.member_of(np.array(r["x"]), r["offsets"], cells=cells).collision.consequents,
        packaged.collision.consequents)]
    assert hits, "no logged candidate gives learned-3's cells"
    member = learn.member_of(np.array(hits[0]["x"]), hits[0]["offsets"], cells=cells)
    for a, b in zip(member.collision.inputs, packaged.collision.inputs):
        assert np.allclose(a.array, b.array, atol=1e-4), a.name
