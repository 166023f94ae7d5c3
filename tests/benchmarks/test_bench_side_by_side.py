"""benchmarks.sbmpc_forms and benchmarks.shared_counterfactual at tiny sizes: they run both ways,
print a ratio and report identical summaries (exit 0); no timing checks."""

from benchmarks import sbmpc_forms, shared_counterfactual
import pytest

pytestmark = pytest.mark.slow  # slow tier: benchmarks run side by side


def test_sbmpc_forms_compares_the_two_forms(capsys):
    assert sbmpc_forms.main(["--count", "2", "--rounds", "1"]) == 0
    out = capsys.readouterr().out
    assert "numpy / compiled" in out and "summaries identical: True (2 runs" in out


def test_shared_counterfactual_compares_the_two_ways(capsys):
    assert shared_counterfactual.main(["--count", "2", "--rounds", "1", "--navigators", "mvff,track-keeping"]) == 0
    out = capsys.readouterr().out
    assert "per navigator / shared" in out and "summaries identical: True" in out and out.startswith("4 runs")
