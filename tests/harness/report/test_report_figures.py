"""harness.report.figures: the histograms bin whatever finite values come."""

from harness.report.figures import histogram_svg


def test_values_a_few_ulps_apart_are_binned_as_equal_values():
    # Two ships of one encounter measure the same CPA to within rounding; numpy refused to make
    # 30 finite bins of that range. Binned as equal values, the figure is the one of two
    # exactly equal values.
    close = histogram_svg([0.9179666659813596, 0.9179666659813597], "h", xlabel="nm", title="CPA")
    equal = histogram_svg([0.9179666659813596, 0.9179666659813596], "h", xlabel="nm", title="CPA")
    assert close.lstrip().startswith("<svg") and close == equal


def test_spread_values_draw_another_figure():
    spread = histogram_svg([0.1, 0.5, 2.0], "h", xlabel="nm", title="CPA")
    assert spread != histogram_svg([0.5, 0.5, 0.5], "h", xlabel="nm", title="CPA")
