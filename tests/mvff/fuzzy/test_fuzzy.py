import dataclasses
import shutil

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mvff.errors import InputError
from mvff.fuzzy.partition import Partition
from mvff.fuzzy.rulebase import (CA_INPUTS, consequents_from_table, load_rule_base, read_table1, rule_base_names,
                                 table1_corrected, table1_to_rules)
from mvff.fuzzy.consequents import merged_cells_share_outputs
from mvff.fuzzy.stack import RuleBaseStack
from mvff.fuzzy.sugeno import SugenoController, TNorm

RULES = load_rule_base("ruspini")
CA = RULES.collision
ALL = [load_rule_base(name) for name in rule_base_names()]


def test_the_ruspini_reconstruction_is_a_partition_of_unity():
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
        Partition.from_cores("x", "nm", ("A", "B"), ((0.0, 2.0), (1.0, 3.0)))


def test_partition_rejects_unordered_terms_and_gaps():
    with pytest.raises(ValueError, match="ordered"):
        Partition("x", "nm", ("A", "B"), ((0, 0, 2, 3), (-1, 1, 4, 4)))
    with pytest.raises(ValueError, match="covers"):
        Partition("x", "nm", ("A", "B"), ((0, 0, 1, 1.5), (2, 3, 4, 4)))


def test_overlapping_terms_fire_three_at_once_and_the_window_holds_them():
    part = Partition("theta", "deg", ("L", "F", "R"), ((-90, -90, -45, 20), (-30, -5, 5, 30), (-20, 45, 90, 90)))
    assert part.max_firing == 3 and not part.is_ruspini
    assert (part.memberships(np.array([0.0])) > 0).sum() == 3
    x = np.linspace(-100, 100, 4001)
    start, mu = part.window(x)
    dense = part.memberships(x)
    rebuilt = np.zeros_like(dense)
    np.put_along_axis(rebuilt, start[:, None] + np.arange(part.max_firing), mu.T, axis=-1)
    assert np.allclose(rebuilt, dense, atol=1e-9)


@pytest.mark.parametrize("rb", ALL, ids=[r.name for r in ALL])
def test_every_rule_base_file_validates(rb):
    # load_rule_base already rejects a missing or duplicated rule; check the term sets and order.
    assert [p.terms for p in rb.collision.inputs] == [("Near", "Far"), ("S", "M", "B"),
                                                     ("LB", "LS", "LF", "F", "RF", "RS", "RB"),
                                                     ("LB", "LS", "F", "RS", "RB")]
    assert rb.collision.consequents.size == 210 and np.isfinite(rb.collision.consequents).all()
    for part in rb.collision.inputs + (rb.track_d,):
        mids = part.array[:, 1:3].mean(axis=1)
        assert (np.diff(mids) > 0).all() and (np.diff(part.array, axis=0) >= 0).all()
    terms = {p.name: p.terms for p in rb.collision.inputs}
    mapped = consequents_from_table(table1_corrected(read_table1()), rb.table1_rows, rb.table1_columns,
                                    rb.table1_theta_order, rb.table1_phi_order, terms)
    if rb.consequents_source == "table1":
        assert np.array_equal(mapped, rb.collision.consequents)
    else:
        # Learned consequents (mvff.fuzzy.consequents): starboard turns within Table 1's range,
        # not Table 1 itself, and every merged group of a streamlined base shares one output.
        assert rb.consequents_source == "learned"
        assert (rb.collision.consequents >= 0).all() and (rb.collision.consequents <= 90).all()
        assert not np.array_equal(mapped, rb.collision.consequents)
    assert merged_cells_share_outputs(rb.collision.consequents, terms, dict(rb.merges)) == []
    assert rb.rule_count == (210 if not rb.merges else
                             int(np.prod([len(dict(rb.merges).get(n, terms[n])) for n in CA_INPUTS])))


def test_unknown_rule_base_name_is_an_input_error():
    with pytest.raises(InputError, match="rule_base"):
        load_rule_base("no-such-rule-base")


@given(st.lists(st.tuples(st.floats(-1, 6), st.floats(-0.1, 1.2), st.floats(-200, 200), st.floats(-200, 200)),
                min_size=1, max_size=40))
def test_stack_of_rule_bases_equals_each_alone(points):
    x = np.array(points).T
    overlap = SugenoController(
        (CA.inputs[0], CA.inputs[1],
         Partition("theta", "deg", CA.inputs[2].terms,
                   ((-180, -180, -135, -60), (-150, -90, -90, -30), (-90, -45, -45, 15), (-30, -5, 5, 30),
                    (-15, 45, 45, 90), (30, 90, 90, 150), (60, 135, 180, 180))), CA.inputs[3]),
        CA.consequents, TNorm.PRODUCT)
    other = dataclasses.replace(RULES, collision=overlap)
    stack = RuleBaseStack.of([RULES, other])
    for row, rb in enumerate((RULES, other)):
        rows = np.full(x.shape[1], row)
        assert np.allclose(stack.psi_ca_deg(*x, rows), rb.psi_ca_deg(*x, rows), atol=1e-9)
        assert np.allclose(rb.collision.evaluate(*x), rb.collision.evaluate_dense(*x), atol=1e-9)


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
        xs = [p.cores[i][0] for p, i in zip(CA.inputs, idx)]  # Ruspini: only that term fires there
        assert CA.evaluate(*xs) == pytest.approx(CA.consequents[idx])


@given(st.lists(st.tuples(st.floats(-1, 6), st.floats(-0.1, 1.2), st.floats(-200, 200), st.floats(-200, 200)),
                min_size=1, max_size=50))
def test_fast_engine_equals_dense_reference(points):
    x = np.array(points).T
    for t_norm in TNorm:
        eng = dataclasses.replace(CA, t_norm=t_norm)
        assert np.allclose(eng.evaluate(*x), eng.evaluate_dense(*x), atol=1e-9)


def test_track_alpha_beta_follow_rules_6():
    d = np.array([0.0, 0.5, 1.0])
    assert RULES.track_alpha.evaluate(d) == pytest.approx([1.0, 0.5, 0.0])  # Near: alpha B
    assert RULES.track_beta.evaluate(d) == pytest.approx([0.0, 0.5, 1.0])   # Far: beta B


def test_broken_rules_file_is_rejected_naming_file_and_line(tmp_path):
    from importlib import resources
    src = resources.files("mvff") / "data" / "rule_bases" / "ruspini"
    for name in ("memberships.toml", "ca_rules.csv"):
        shutil.copy(src / name, tmp_path / name)
    lines = (tmp_path / "ca_rules.csv").read_text().splitlines()
    header_at = next(i for i, line in enumerate(lines) if line.startswith("d_obs,"))
    lines[header_at + 2] = lines[header_at + 1]  # duplicate one rule, losing another
    (tmp_path / "ca_rules.csv").write_text("\n".join(lines) + "\n")
    with pytest.raises(InputError, match=r"ca_rules.csv.*exactly once"):
        load_rule_base(tmp_path)


def _wide(part: Partition) -> Partition:
    # Term k stretched from the core of term k-2 to that of k+2: 3 terms fire in a core, 4 on a ramp.
    c = part.cores
    return Partition(part.name, part.units, part.terms,
                     tuple((c[k - 2][1] if k >= 2 else c[0][0], lo, hi, c[k + 2][0] if k + 2 < len(c) else c[-1][1])
                           for k, (lo, hi) in enumerate(c)))


WIDE = SugenoController(tuple(_wide(p) for p in CA.inputs), CA.consequents)


def test_a_moving_window_holds_every_firing_term():
    part = WIDE.inputs[2]
    assert part.max_firing == 4 < len(part.terms)
    x = np.linspace(-200, 200, 8001)
    start, mu = part.window(x)
    assert set(np.unique(start)) == set(range(len(part.terms) - part.max_firing + 1))
    rebuilt = np.zeros((x.size, len(part.terms)))
    np.put_along_axis(rebuilt, start[:, None] + np.arange(part.max_firing), mu.T, axis=-1)
    assert np.allclose(rebuilt, part.memberships(x), atol=1e-12, rtol=0)


@pytest.mark.parametrize("engine", [r.collision for r in ALL] + [WIDE], ids=[r.name for r in ALL] + ["wide"])
def test_engine_result_does_not_depend_on_the_batch(engine):
    # Inputs are grouped by window position inside the engine: a value must not depend on its
    # neighbours, their order or the batch size (determinism across workers and batches).
    rng = np.random.default_rng(3)
    # 20,000 inputs take the grouped path, 7 or 1 the gathered one.
    n = 20_000
    x = [rng.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), n) for lo, hi in (p.domain for p in engine.inputs)]
    whole = engine.evaluate(*x)
    perm = rng.permutation(n)
    assert np.array_equal(engine.evaluate(*[v[perm] for v in x]), whole[perm])
    assert np.array_equal(np.concatenate([engine.evaluate(*[v[i:i + 7] for v in x]) for i in range(0, 3500, 7)]),
                          whole[:3500])
    assert all(engine.evaluate(*[v[i] for v in x]) == whole[i] for i in range(0, n, 797))
    for t_norm in TNorm:
        eng = dataclasses.replace(engine, t_norm=t_norm)
        assert np.allclose(eng.evaluate(*x), eng.evaluate_dense(*x), atol=1e-9)


# Vertical sides inside the domain (F) and at its ends: the fast form ramps over 1e-12 there.
VERTICAL = Partition("theta", "deg", ("LB", "L", "F", "R", "RB"),
                     ((-180, -180, -120, -60), (-150, -90, -90, 0), (-10, -10, 10, 10), (-10, 90, 90, 90),
                      (20, 120, 180, 180)))


@pytest.mark.parametrize("part", [VERTICAL, *WIDE.inputs, *(p for r in ALL for p in r.collision.inputs)],
                         ids=lambda p: p.name)
def test_a_narrowed_window_holds_every_firing_term(part):
    # The engine evaluates only these terms of a wide window: every term of the window that is
    # non-zero in the fast form must be inside, including within 1e-12 of a vertical side.
    pts = part.breakpoints
    near = np.concatenate([pts + d for d in (0.0, -1e-13, 1e-13, -1e-9, 1e-9)])
    x = part.clip(np.concatenate([near, np.linspace(*part.domain, 4001)]))
    pair = part.firing_pair(x, narrow=True)
    first, last = np.divmod(pair, len(part.terms))
    start = part.window_start(x)
    assert (start <= first).all() and (first <= last).all() and (last < start + part.max_firing).all()
    mu = part.rows(x, 0, len(part.terms))
    k = np.arange(len(part.terms))[:, None]
    in_window = (k >= start) & (k < start + part.max_firing)
    assert not (in_window & (mu > 0) & ((k < first) | (k > last))).any()
    whole = np.divmod(part.firing_pair(x, narrow=False), len(part.terms))
    assert np.array_equal(whole[0], start) and np.array_equal(whole[1], start + part.max_firing - 1)


@pytest.mark.parametrize("engine", [r.collision for r in ALL] + [WIDE], ids=[r.name for r in ALL] + ["wide"])
@pytest.mark.parametrize("path", ["evaluate", "evaluate_windowed"])
def test_a_nan_input_gives_nan_on_every_path(engine, path):
    rng = np.random.default_rng(5)
    n = 20_000  # the grouped path of the numpy engine; a single input takes the gathered one
    x = [rng.uniform(lo, hi, n) for lo, hi in (p.domain for p in engine.inputs)]
    x[2][[0, 17, n - 1]] = np.nan
    run = getattr(engine, path)
    out = run(*x)
    assert np.isnan(out[[0, 17, n - 1]]).all() and np.isfinite(np.delete(out, [0, 17, n - 1])).all()
    assert np.isnan(run(*[v[17] for v in x]))


def _inputs_with_breakpoints(engine: SugenoController, n: int, rng) -> list[np.ndarray]:
    """Random inputs over and beyond each domain, a fifth of them on a breakpoint or within
    1e-13 of one, where memberships are 0, 1 or a vertical side."""
    xs = []
    for part in engine.inputs:
        lo, hi = part.domain
        x = rng.uniform(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo), n)
        pts = part.breakpoints
        on = rng.random(n) < 0.2
        x[on] = rng.choice(pts, on.sum()) + rng.choice([0.0, 1e-13, -1e-13], on.sum())
        xs.append(x)
    return xs


THREE = SugenoController(CA.inputs[1:], CA.consequents[0])
FIVE = SugenoController(CA.inputs + (RULES.track_d,),
                        np.repeat(CA.consequents[..., None], len(RULES.track_d.terms), axis=-1))


@pytest.mark.parametrize("engine", [r.collision for r in ALL] + [WIDE, THREE, RULES.track_alpha, RULES.track_beta],
                         ids=[r.name for r in ALL] + ["wide", "three-inputs", "track-alpha", "track-beta"])
@pytest.mark.parametrize("t_norm", list(TNorm), ids=lambda t: t.value)
def test_the_compiled_loop_gives_the_numpy_engines_bits(engine, t_norm):
    # Same operations in the same order (mvff/fuzzy/compiled.py): equal to the last bit, on the
    # grouped (long batch) and the gathered (short batch) paths of the numpy engine alike.
    engine = dataclasses.replace(engine, t_norm=t_norm)
    xs = _inputs_with_breakpoints(engine, 200_000, np.random.default_rng(11))
    assert np.array_equal(engine.evaluate(*xs), engine.evaluate_windowed(*xs))
    short = [x[:300] for x in xs]
    assert np.array_equal(engine.evaluate(*short), engine.evaluate_windowed(*short))


def test_controllers_beyond_the_compiled_loop_run_the_numpy_engine():
    from mvff.fuzzy.compiled import MAX_COMPILED_INPUTS, PackedController
    assert len(FIVE.inputs) > MAX_COMPILED_INPUTS
    with pytest.raises(ValueError, match="at most 4 inputs"):
        PackedController.of(FIVE)
    xs = _inputs_with_breakpoints(FIVE, 2_000, np.random.default_rng(12))
    assert np.array_equal(FIVE.evaluate(*xs), FIVE.evaluate_windowed(*xs))
    assert np.allclose(FIVE.evaluate(*xs), FIVE.evaluate_dense(*xs), atol=1e-9)
