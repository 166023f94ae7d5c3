"""Learned consequents and merged cells (mvff.fuzzy.consequents) and how rule files declare them."""

import shutil

import numpy as np
import pytest

from mvff.errors import InputError
from mvff.fuzzy import load_rule_base
from mvff.fuzzy.consequents import (N_OFFSETS, merge_cells, merged_cells_share_outputs, offset_consequents,
                                    rule_count)
from mvff.fuzzy.family import write_rule_base
from mvff.fuzzy.rulebase import rule_base_directory

BASE = load_rule_base("identified")
TERMS = {p.name: p.terms for p in BASE.collision.inputs}
PHI3 = (("LB", "LS"), ("F",), ("RS", "RB"))


def test_zero_offsets_keep_table_1_and_offsets_shift_their_group_only():
    table = BASE.collision.consequents
    assert np.array_equal(offset_consequents(table, np.zeros(N_OFFSETS)), table)
    z = np.zeros(N_OFFSETS)
    z[3] = 10.0                    # d_obs Near, theta F
    out = offset_consequents(table, z)
    changed = out != table
    assert changed[0, :, 3, :].any() and not changed[1].any() and not changed[:, :, [0, 1, 2, 4, 5, 6], :].any()
    assert np.allclose(out[0, :, 3, :], np.clip(table[0, :, 3, :] + 10.0, 0, 90))


def test_offsets_keep_every_cell_a_starboard_turn_of_at_most_90_degrees():
    out = offset_consequents(BASE.collision.consequents, np.r_[np.full(14, -45.0), np.full(10, 45.0)] * 3)
    assert out.min() >= 0.0 and out.max() <= 90.0
    with pytest.raises(ValueError, match="offsets"):
        offset_consequents(BASE.collision.consequents, np.zeros(5))


def test_merged_cells_share_their_mean_and_count_as_one_rule():
    merges = {"phi": PHI3, "v_rel": (("S", "M"), ("B",))}
    merged = merge_cells(BASE.collision.consequents, TERMS, merges)
    assert merged.shape == (2, 3, 7, 5)
    assert merged_cells_share_outputs(merged, TERMS, merges) == []
    assert np.allclose(merged[:, 0, :, 0], np.round(BASE.collision.consequents[:, :2, :, :2].mean(axis=(1, 3)), 1))
    assert rule_count(TERMS, merges) == 2 * 2 * 7 * 3 == 84 and rule_count(TERMS, {}) == 210
    assert merged_cells_share_outputs(BASE.collision.consequents, TERMS, merges) != []


def _copy(tmp_path, name="identified"):
    target = tmp_path / name
    shutil.copytree(rule_base_directory(name), target)
    return target


def test_a_streamlined_file_round_trips_and_a_broken_merge_is_an_input_error(tmp_path):
    import dataclasses
    merges = {"phi": PHI3}
    cons = merge_cells(BASE.collision.consequents, TERMS, merges)
    rb = dataclasses.replace(BASE, collision=dataclasses.replace(BASE.collision, consequents=cons),
                             consequents_source="learned", merges=tuple(merges.items()))
    write_rule_base(rb, tmp_path / "s", "test")
    back = load_rule_base(tmp_path / "s")
    assert back.rule_count == 126 and back.consequents_source == "learned"
    assert np.array_equal(back.collision.consequents, cons)
    # One merged cell edited: the group no longer shares its output.
    path = tmp_path / "s" / "ca_rules.csv"
    lines = path.read_text().splitlines()
    k = next(i for i, line in enumerate(lines) if line.startswith("Near,S,LB,LB,"))
    lines[k] = "Near,S,LB,LB,89.9"
    path.write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match="one output per merged group"):
        load_rule_base(tmp_path / "s")


def test_unknown_consequents_or_streamline_keys_are_input_errors(tmp_path):
    target = _copy(tmp_path)
    toml = target / "memberships.toml"
    text = toml.read_text()
    toml.write_text(text.replace('t_norm = "min"', 'consequents = "guessed"\nt_norm = "min"'))
    with pytest.raises(InputError, match="consequents"):
        load_rule_base(target)
    toml.write_text(text + '\n[streamline]\nphi = [["LB", "F"], ["LS"], ["RS", "RB"]]\n')
    with pytest.raises(InputError, match="streamline.phi"):
        load_rule_base(target)
    toml.write_text(text + '\n[streamline]\npsi = [["x"]]\n')
    with pytest.raises(InputError, match="streamline.psi"):
        load_rule_base(target)
