"""Streamlined rule bases (mvff.fuzzy.streamline): merged terms and merged rules."""

import numpy as np
import pytest

from harness.experiments.streamline_rule_base import pareto_front
from mvff.fuzzy import load_rule_base
from mvff.fuzzy.streamline import VARIANTS, merge_partition, streamline

BASE = load_rule_base("identified")


@pytest.mark.parametrize("name", list(VARIANTS))
def test_each_variant_has_the_rule_count_its_name_says(name):
    rb = streamline(BASE, VARIANTS[name], name)
    assert rb.collision.consequents.size == int(name.split("-")[1])
    assert rb.name == name and rb.hash != BASE.hash


def test_a_merged_term_spans_its_group_and_keeps_the_others():
    phi = BASE.collision.inputs[3]
    merged = merge_partition(phi, (("LB", "LS"), ("F",), ("RS", "RB")))
    assert merged.terms == ("LB+LS", "F", "RS+RB")
    lb, ls, f, rs, rb = phi.trapezoids
    assert merged.trapezoids == ((lb[0], lb[1], ls[2], ls[3]), f, (rs[0], rs[1], rb[2], rb[3]))


def test_groups_out_of_order_are_rejected():
    with pytest.raises(ValueError, match="in order"):
        merge_partition(BASE.collision.inputs[3], (("LS", "LB"), ("F",), ("RS", "RB")))


def test_a_merged_rule_is_the_mean_of_the_rules_it_replaces():
    rb = streamline(BASE, VARIANTS["streamlined-84"], "s84")
    c, full = rb.collision.consequents, BASE.collision.consequents
    # d_obs Near, v_rel S+M, theta F, phi LB+LS
    assert c[0, 0, 3, 0] == pytest.approx(full[0, 0:2, 3, 0:2].mean())
    assert c[1, 1, 6, 1] == pytest.approx(full[1, 2, 6, 2])
    # Where one merged rule alone fires (Far, B, theta RB, phi RS+RB), it is the output.
    x = np.array([3.9]), np.array([0.9]), np.array([175.0]), np.array([170.0])
    assert rb.collision.evaluate(*x)[0] == pytest.approx(full[1, 2, 6, 3:5].mean())


def test_pareto_front_keeps_only_undominated_points():
    points = [(210, 0.30), (126, 0.25), (84, 0.30), (36, 0.10), (60, 0.29)]
    assert sorted(pareto_front(points)) == [2, 3, 4]


@pytest.mark.parametrize("name", list(VARIANTS))
def test_a_variant_on_the_papers_term_sets_counts_its_rules_and_stacks_with_the_full_base(name):
    from harness.experiments.streamline_rule_base import merged_variant
    from mvff.fuzzy.consequents import merged_cells_share_outputs
    from mvff.fuzzy.stack import RuleBaseStack

    rb = merged_variant(BASE, VARIANTS[name], name)
    terms = {p.name: p.terms for p in rb.collision.inputs}
    assert rb.rule_count == int(name.split("-")[1]) and rb.collision.consequents.size == 210
    assert merged_cells_share_outputs(rb.collision.consequents, terms, dict(rb.merges)) == []
    stack = RuleBaseStack.of([BASE, rb])          # shared term sets: one batch may mix them
    x = (np.array([1.0, 1.0]), np.array([0.3, 0.3]), np.array([10.0, 10.0]), np.array([-100.0, -100.0]))
    both = stack.psi_ca_deg(*x, np.array([0, 1]))
    assert both[0] == pytest.approx(BASE.collision.evaluate(*[v[:1] for v in x])[0])
    assert both[1] == pytest.approx(rb.collision.evaluate(*[v[:1] for v in x])[0])
