"""benchmarks.simulation_then_now: the table sums every round and says when the trees' bits
differ (the measurement itself takes minutes and is run by hand, not here)."""

from benchmarks.simulation_then_now import render


def _r(cpu_s, digest="d1", rss=900.0):
    return {"cpu_s": cpu_s, "peak_rss_mb": rss, "digest": digest, "tree": "x"}


def _m(runs):
    return {"then": "aaa", "now": "bbb", "rounds": 2, "count": 500, "witness_from": 1000, "witness_count": 100,
            "runs": runs}


def test_the_ratio_is_over_all_rounds_and_the_same_bits_are_checked():
    lines = render(_m({"sim mvff": {"then": [_r(4.0), _r(2.0)], "now": [_r(2.0), _r(1.0, rss=700.0)]},
                       "witness": {"then": [_r(20.0)], "now": [_r(25.0, digest="d2")]}}))
    assert "| sim mvff | then | aaa | 4.00, 2.00 | 900 | yes |" in lines
    assert "| sim mvff | now | bbb | 2.00, 1.00 | 900 | yes |" in lines
    assert any(line.startswith("| witness | now |") and line.endswith("| **no** (2 digests) |") for line in lines)
    assert lines[-1] == "CPU now / then, all rounds: sim mvff **0.50x**; witness **1.25x**."
