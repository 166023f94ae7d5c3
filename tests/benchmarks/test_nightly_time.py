"""benchmarks.nightly_time: the table judges each target from the measured values (the commands
themselves take minutes and run from `make docs`, not here)."""

from benchmarks.nightly_time import Timed, render, timed


def _t(label, wall_s, rss_gb=1.0, code=1):
    return Timed(label, ("mvff",), wall_s, wall_s * 1.5, rss_gb, code)


def test_the_table_judges_each_target():
    campaigns = [_t("mvff (defaults)", 59.0), _t("sbmpc (defaults)", 121.0)]
    nights = [_t(n, 100.0, rss) for n, rss in (("mvff", 1.2), ("track-keeping", 2.1), ("vff", 1.0), ("sbmpc", 1.3))]
    table = render(campaigns, nights, 10000, quick=False)
    rows = table.splitlines()
    assert "under 60 s | met" in rows[2]
    assert "under 120 s | **not met**" in rows[3]
    # 400 s of nights: under 10 min; the largest process 2.1 GB: over 2 GB
    assert rows[-1].endswith("| met, **not met** |") and "**6.7 min**" in rows[-1] and "**2.10 GB**" in rows[-1]


def test_quick_sizes_are_not_judged():
    table = render([_t("mvff (defaults)", 5.0)], [_t("mvff", 10.0)], 1000, quick=True)
    assert "met" not in table.replace("not judged", "")


def test_a_command_is_timed_from_outside_and_an_error_exit_is_refused():
    import sys

    import pytest
    run = timed("sleep", [sys.executable, "-c", "import time, sys; time.sleep(0.2); sys.exit(1)"])
    assert run.exit_code == 1 and run.wall_s >= 0.2 and run.peak_rss_gb > 0
    with pytest.raises(RuntimeError, match="exited 2"):
        timed("bad", [sys.executable, "-c", "import sys; sys.exit(2)"])


def test_then_and_now_are_compared_over_all_rounds():
    from benchmarks.campaign_then_now import render

    runs = {"mvff": {"then": [_t("mvff", 80.0), _t("mvff", 60.0)], "now": [_t("mvff", 50.0), _t("mvff", 20.0)]}}
    lines = render({"then": "aaa", "now": "bbb", "count": 10000, "rounds": 2, "workers": 2, "runs": runs})
    assert sum(line.startswith("| mvff | then | aaa |") for line in lines) == 2
    # 70 s now over 140 s then, wall and CPU alike (_t's CPU is 1.5 x its wall)
    assert lines[-1] == "All rounds: mvff: now / then wall **0.50x**, CPU 0.50x."
