"""`mvff campaign`: the matrix on stdout, exit 1 on failed oracles, 2 on bad input."""

import pytest

from harness.campaign import generate_encounter
from harness.cli import main
from harness.encounters import GenerationConfig


def head_on_seed_with_small_dcpa(limit_nm=0.03):
    """The first seed whose encounter 0 (always head-on) passes within limit_nm without action."""
    return next(s for s in range(1000)
                if abs(generate_encounter(s, 0, "head-on", GenerationConfig()).targets[0].params.dcpa_nm) <= limit_nm)


def test_track_keeping_collides_head_on_and_exits_1(capsys):
    seed = head_on_seed_with_small_dcpa()
    code = main(["campaign", "--count", "1", "--seed", str(seed), "--navigator", "track-keeping", "--workers", "1"])
    out = capsys.readouterr()
    assert code == 1
    assert "navigator track-keeping" in out.out and "head-on" in out.out
    row = next(line for line in out.out.splitlines() if line.startswith("| collisions"))
    assert [c.strip() for c in row.strip("|").split("|")][1:] == ["1", "1"]
    assert f"ci-s{seed}-n1" in out.err and "1 collision(s)" in out.err


def test_out_stores_runs_and_a_rerun_reads_them_back(tmp_path, capsys):
    args = ["campaign", "--count", "2", "--navigator", "mvff", "--workers", "1", "--mcap", "none",
            "--out", str(tmp_path)]
    first = main(args)
    first_out = capsys.readouterr()
    assert "stored 2 new run(s)" in first_out.err
    again = main(args)
    again_out = capsys.readouterr()
    assert again == first and again_out.out == first_out.out
    assert "(1 read back from --out)" in again_out.err and "stored 0 new run(s)" in again_out.err


@pytest.mark.parametrize("args,field", [
    (["--count", "0"], "count"),
    (["--navigator", "autopilot"], "navigator"),
    (["--profile", "weekly"], "profile"),
    (["--workers", "0"], "workers"),
    (["--scheduler", "127.0.0.1:8786"], "scheduler"),
    (["--mcap", "best"], "mcap"),
    (["--witness-sample", "-1"], "--witness-sample"),
])
def test_bad_input_exits_2_naming_the_field(args, field, capsys):
    # A navigator spec is checked by argparse (it exits 2 itself); the other fields by the command.
    try:
        code = main(["campaign", *args])
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    out = capsys.readouterr()
    assert f"field '{field}'" in out.err
    assert "campaign ci-" not in out.err         # refused before any run, not after the campaign


@pytest.mark.slow
def test_every_collision_gets_a_recording_by_default_and_reruns_add_missing_ones(tmp_path, capsys):
    """Before: the `worst` selection ranked raw margins across units and recorded 5 runs per
    unit, missing collisions; and a rerun asking for recordings of stored runs wrote none."""
    import json

    from harness.storage import query

    base = ["campaign", "--count", "8", "--navigator", "track-keeping", "--workers", "1", "--out", str(tmp_path)]
    assert main([*base, "--mcap", "none"]) == 1
    capsys.readouterr()
    assert not (tmp_path / "mcap").exists()
    assert main(base) == 1  # default selection: worst
    err = capsys.readouterr().err
    runs = query(tmp_path / "dataset", "SELECT run_id, collision, oracles_json FROM runs")
    collided = set(runs.loc[runs["collision"].astype(bool), "run_id"])
    assert collided, "the campaign must contain collisions for this test to mean anything"
    recorded = {p.stem for p in (tmp_path / "mcap").rglob("*.mcap")}
    assert collided <= recorded
    assert "stored 0 new run(s)" in err and "most severe run:" in err and "collision" in err
    assert main([*base, "--mcap", "all"]) == 1
    assert {p.stem for p in (tmp_path / "mcap").rglob("*.mcap")} == set(runs["run_id"])
    for payload in runs["oracles_json"]:
        json.loads(payload)
