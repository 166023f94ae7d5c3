import shutil

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mvff.errors import InputError
from mvff.fuzzy.partition import Partition
from mvff.fuzzy.rulebase import CA_INPUTS, load_rule_base, read_table1, table1_to_rules
from mvff.fuzzy.sugeno import TNorm

RULES = load_rule_base()
CA = RULES.collision


def test_every_partition_is_a_partition_of_unity():
    for part in CA.inputs + (RULES.track_d,):
        b = part.breakpoints
        x = np.linspace(b[0] - 10.0, b[-1] + 10.0, 2001)
        mu = part.memberships(x)
        assert np.allclose(mu.sum(axis=-1), 1.0)
        assert ((mu > 0).sum(axis=-1) <= 2).all()
        # each term peaks at 1 on its core
        for k, (lo, hi) in enumerate(part.cores):
            assert part.memberships(np.array([lo, hi]))[:, k] == pytest.approx([1.0, 1.0])


def test_partition_rejects_overlapping_cores():
    with pytest.raises(ValueError, match="ordered"):
        Partition("x", "nm", ("A", "B"), ((0.0, 2.0), (1.0, 3.0)))


def test_rule_table_has_every_combination_once_with_paper_term_sets():
    assert [p.name for p in CA.inputs] == list(CA_INPUTS)
    assert [p.terms for p in CA.inputs] == [("Near", "Far"), ("S", "M", "B"),
                                             ("LB", "LS", "LF", "F", "RF", "RS", "RB"),
                                             ("LB", "LS", "F", "RS", "RB")]
    assert CA.consequents.shape == (2, 3, 7, 5) and CA.consequents.size == 210


def test_rules_file_is_table1_under_the_documented_reading_with_45_5_read_as_45():
    printed = read_table1()
    assert sorted(printed[printed % 22.5 != 0]) == [45.5, 45.5]
    terms = {p.name: p.terms for p in CA.inputs}
    mapped = table1_to_rules(np.where(printed == 45.5, 45.0, printed), RULES.table1_rows,
                             RULES.table1_columns, terms)
    assert np.array_equal(mapped, CA.consequents)


def test_consequents_are_starboard_or_zero():
    # COLREG rule 1 of Section 4: a positive angle is a right (starboard) turn, and every
    # consequent is >= 0, so the collision-avoidance offset can never command a port turn.
    assert (CA.consequents >= 0).all()
    out = CA.evaluate(np.random.default_rng(0).uniform(0, 4, 10000), np.random.default_rng(1).uniform(0, 0.6, 10000),
                      np.random.default_rng(2).uniform(-180, 180, 10000), np.random.default_rng(3).uniform(-180, 180, 10000))
    assert (out >= 0).all() and (out <= 90).all()


def test_singleton_inputs_at_core_give_the_table_entry():
    rng = np.random.default_rng(7)
    for _ in range(50):
        idx = tuple(rng.integers(0, s) for s in CA.consequents.shape)
        xs = [p.cores[i][0] for p, i in zip(CA.inputs, idx)]
        assert CA.evaluate(*xs) == pytest.approx(CA.consequents[idx])


@given(st.lists(st.tuples(st.floats(-1, 6), st.floats(-0.1, 1.2), st.floats(-200, 200), st.floats(-200, 200)),
                min_size=1, max_size=50))
def test_fast_engine_equals_dense_reference(points):
    x = np.array(points).T
    for t_norm in TNorm:
        import dataclasses
        eng = dataclasses.replace(CA, t_norm=t_norm)
        assert np.allclose(eng.evaluate(*x), eng.evaluate_dense(*x), atol=1e-9)


def test_track_alpha_beta_follow_rules_6():
    d = np.array([0.0, 0.5, 1.0])
    assert RULES.track_alpha.evaluate(d) == pytest.approx([1.0, 0.5, 0.0])  # Near: alpha B
    assert RULES.track_beta.evaluate(d) == pytest.approx([0.0, 0.5, 1.0])   # Far: beta B


def test_broken_rules_file_is_rejected_naming_file_and_line(tmp_path):
    from importlib import resources
    src = resources.files("mvff") / "data"
    for name in ("memberships.toml", "ca_rules.csv", "table1_printed.csv"):
        shutil.copy(src / name, tmp_path / name)
    lines = (tmp_path / "ca_rules.csv").read_text().splitlines()
    header_at = next(i for i, line in enumerate(lines) if line.startswith("d_obs,"))
    lines[header_at + 2] = lines[header_at + 1]  # duplicate one rule, losing another
    (tmp_path / "ca_rules.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=r"ca_rules.csv.*exactly once"):
        load_rule_base(tmp_path)
