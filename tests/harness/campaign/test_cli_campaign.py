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
])
def test_bad_input_exits_2_naming_the_field(args, field, capsys):
    assert main(["campaign", *args]) == 2
    assert f"field '{field}'" in capsys.readouterr().err
