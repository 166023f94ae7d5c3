"""benchmarks.sbmpc_forms and benchmarks.shared_counterfactual at tiny sizes: they run every way,
print a ratio and report identical summaries (exit 0); no timing checks."""

from benchmarks import sbmpc_forms, shared_counterfactual
import pytest

pytestmark = pytest.mark.slow  # slow tier: benchmarks run side by side


def test_sbmpc_forms_compares_the_three_forms(capsys):
    from mvff.navigators.builtins import SBMPC

    assert sbmpc_forms.main(["--count", "2", "--rounds", "1"]) == 0
    out = capsys.readouterr().out
    assert "numpy / compiled every candidate" in out and "every candidate / least cost only" in out
    assert "summaries identical: True (2 runs" in out
    assert SBMPC.compiled and SBMPC.least_only                  # the defaults are put back


def test_shared_counterfactual_compares_the_two_ways(capsys):
    assert shared_counterfactual.main(["--count", "2", "--rounds", "1", "--navigators", "mvff,track-keeping"]) == 0
    out = capsys.readouterr().out
    assert "per navigator / shared" in out and "summaries identical: True" in out and out.startswith("4 runs")
