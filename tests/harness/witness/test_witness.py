"""The witness search and the labels: an encounter made unavoidable by construction is labelled
unavoidable, one with a known passing manoeuvre avoidable with a witness that passes when
replayed through the pipeline (what `mvff run` does)."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.oracles import run_passed
from harness.pipeline import HarnessContext, evaluate_batch
from harness.witness import AVOIDABLE, UNAVOIDABLE, search_witnesses
from harness.witness.family import Anchor, candidates
from harness.witness.label import FailedRun, label_failures, sample_failures
from mvff.navigators.manoeuvre import ManoeuvreParams
from mvff.scenario import ObstacleSpec
from mvff.scenario_io import load_scenario

EXAMPLES = Path(__file__).resolve().parents[3] / "examples" / "witness"


@pytest.fixture(scope="module")
def ctx() -> HarnessContext:
    return HarnessContext.default()


@pytest.fixture(scope="module")
def searched(ctx):
    files = ["head-on-avoidable.toml", "head-on-unavoidable.toml"]
    scenarios = [load_scenario(EXAMPLES / f) for f in files]
    return scenarios, search_witnesses(scenarios, ctx)


def test_known_passing_manoeuvre_is_labelled_avoidable_and_its_witness_passes(searched, ctx):
    scenarios, (avoidable, _) = searched
    assert avoidable.found and avoidable.label == AVOIDABLE and avoidable.failed == ()
    assert avoidable.params.kind == "alter" and avoidable.params.side == "starboard"
    assert avoidable.params.size_deg >= 30.0
    # Replayed as a scenario steered by `manoeuvre`: every applicable oracle passes.
    assert avoidable.scenario.own_ship.navigator.kind == "manoeuvre"
    replay = evaluate_batch([avoidable.scenario], ctx)
    assert run_passed(replay.oracle_results[0])
    assert all(m >= 0.0 for m in avoidable.margins.values() if m == m)


def test_encounter_unavoidable_by_construction_is_labelled_unavoidable(searched):
    _, (_, unavoidable) = searched
    assert not unavoidable.found and unavoidable.label == UNAVOIDABLE
    # Starting inside Rule 16's 6 min, no first action can be early.
    assert "action-early" in unavoidable.failed
    assert unavoidable.margins["action-early"] < 0.0
    assert unavoidable.n_candidates > 1


def test_a_failed_encounter_is_searched_once_for_every_navigator(ctx):
    s = load_scenario(EXAMPLES / "head-on-unavoidable.toml")
    runs = [FailedRun("a~1", "c", "mvff", s), FailedRun("b~2", "c", "vff", s.with_navigator("vff"))]
    labels = label_failures(runs, ctx)
    assert [lab.run_id for lab in labels] == ["a~1", "b~2"]
    assert labels[0].witness is labels[1].witness
    assert labels[0].witness.label == UNAVOIDABLE


def test_sample_is_at_most_k_per_navigator_and_the_same_every_time():
    s = load_scenario(EXAMPLES / "head-on-unavoidable.toml")
    runs = [FailedRun(f"r{k}", "c", "mvff" if k % 2 else "vff", s) for k in range(20)]
    picked = sample_failures(runs, 3)
    assert len([r for r in picked if r.navigator == "mvff"]) == 3
    assert len([r for r in picked if r.navigator == "vff"]) == 3
    assert [r.run_id for r in picked] == [r.run_id for r in sample_failures(runs, 3)]
    assert sample_failures(runs, None) == runs


def test_stand_on_candidates_act_between_in_extremis_and_must_act_and_never_to_port_in_a_crossing():
    cands = candidates(2, [Anchor("crossing-stand-on", 30.0)])
    late = [p for p in cands if p.kind == "stand-on-then-act"]
    early = [p for p in cands if p.kind == "alter"]
    assert late and early and len(late) + len(early) == len(cands)
    assert all(24.0 <= p.start_t_min <= 27.0 for p in late)
    # Early ones start before the 12 min risk window opens (TCPA 16 min or more).
    assert all(p.start_t_min <= 30.0 - 16.0 for p in early)
    assert all(p.side == "starboard" for p in cands if p.size_deg > 0)
    assert not set(cands) & set(candidates(1, [Anchor("crossing-stand-on", 30.0)]))


@pytest.mark.parametrize("bad", [dict(kind="hold", size_deg=30.0), dict(kind="alter"),
                                 dict(kind="alter", size_deg=30.0, speed_factor=0.5), dict(kind="slow"),
                                 dict(kind="stand-on-then-act"), dict(kind="veer", size_deg=30.0)])
def test_manoeuvre_params_refuse_fields_their_kind_does_not_use(bad):
    with pytest.raises(ValueError):
        ManoeuvreParams.model_validate(bad, strict=True)


def test_labels_are_the_same_whatever_the_number_of_workers(monkeypatch, ctx):
    """Each stage cut into slices judged in another process gives exactly the serial search:
    the thresholds are lowered so the two example encounters' stages after the first are cut
    between this process and a worker."""
    import harness.witness.search as search

    scenarios = [load_scenario(EXAMPLES / f) for f in ("head-on-avoidable.toml", "head-on-unavoidable.toml")]
    serial = search_witnesses(scenarios, ctx)
    monkeypatch.setattr(search, "MIN_PARALLEL_ENCOUNTERS", 2)
    monkeypatch.setattr(search, "MIN_PARALLEL_JOBS", 2)
    assert search._cuts([1.0] * 6, 2) == [0, 3, 6] and search._cuts([3.0, 1.0, 1.0, 1.0], 2) == [0, 1, 4]
    shared_out: list[int] = []
    judge = search._Judges.judge

    def spy(self, bases, jobs, *args):
        if self._pool is not None and self._calls >= 1:   # a stage after the first: shared out
            shared_out.append(len(jobs))
        return judge(self, bases, jobs, *args)

    monkeypatch.setattr(search._Judges, "judge", spy)
    shared = search_witnesses(scenarios, ctx, workers=2)
    assert len(shared_out) == 2 and min(shared_out) >= 2     # stages 1 and 2 both cut in two
    assert [r.to_dict() for r in shared] == [r.to_dict() for r in serial]
    assert [r.scenario for r in shared] == [r.scenario for r in serial]
    with pytest.raises(ValueError, match="workers"):
        search_witnesses(scenarios, ctx, workers=0)


def test_stages_0_and_1_judged_together_give_the_stage_by_stage_search(ctx, monkeypatch):
    """The search judges the hold and the coarse grid in one round, timed on anchors from a
    one-step run (harness.witness.search._search): every result equals the stage-by-stage
    search's, for encounters whose hold passes (their stage-1 runs are not counted) and for
    those where several stage-1 candidates pass (all of them are ranked)."""
    import harness.witness.search as search
    from harness.campaign.generate import generate_encounters, generate_scenarios
    from harness.encounters import GenerationConfig

    short = GenerationConfig(min_range_nm=2.0, tcpa_min=(6.0, 8.0), max_tcpa_min=30.0)
    bases = generate_scenarios(generate_encounters(36, 3, config=short), "track-keeping")
    bases += [load_scenario(EXAMPLES / f) for f in ("head-on-avoidable.toml", "head-on-unavoidable.toml")]
    # A rock 1 nm to starboard of the track, inside the classifier's 2 nm risk gate (so it has
    # an anchor and stage-1 candidates): own ship holding on passes every oracle.
    rock = ObstacleSpec.model_validate({"id": "rock", "kind": "static", "north_nm": 6.0, "east_nm": 1.0})
    bases.append(bases[-2].model_copy(update={"id": "witness-rock-abeam", "obstacles": [rock]}))
    # A target that navigates itself: the pipeline's own counterfactual path.
    bases.insert(0, load_scenario(Path(__file__).resolve().parents[3] / "scenarios" / "traffic" / "stand-on-overtaken.toml"))

    def run(merge_first: bool, bases=bases):
        with search._Judges(1, bases, ctx) as judges:
            return search._search(bases, ctx, search.DEFAULT_GRID, (), search.DEFAULT_BATCH_RUNS, search.N_STAGES,
                                  judges, merge_first=merge_first)

    merged, staged = run(True), run(False)
    assert [r.to_dict() for r in merged] == [r.to_dict() for r in staged]
    assert [r.scenario for r in merged] == [r.scenario for r in staged]
    assert merged[-1].n_candidates == 1 and merged[-1].found      # the rock: its hold passes
    by_hold = [r for r in staged if r.found and r.n_candidates == 1]
    with search._Judges(1, bases[-1:], ctx) as judges:
        rock = search._start_anchors(bases[-1:], ctx, (), search.DEFAULT_BATCH_RUNS, judges)[0]
    assert rock and search.candidates(1, rock)     # the rock's passing hold skips stage-1 runs
    in_stage_1 = [r for r in staged if r.found and r.n_candidates > 2 and r.params.kind != "hold"]
    assert by_hold and in_stage_1, (len(by_hold), len(in_stage_1))   # both kinds of encounter are here
    # Should the one-step anchors ever differ from the full hold's, stage 1 is judged again on
    # the hold's own: the same results still (an encounter's search does not depend on the
    # others', so the last three are searched alone).
    monkeypatch.setattr(search, "_start_anchors", lambda bases, *args: [[] for _ in bases])
    assert [r.to_dict() for r in run(True, bases[-3:])] == [r.to_dict() for r in staged[-3:]]
