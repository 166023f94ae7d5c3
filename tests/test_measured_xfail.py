"""The measured-xfail helper accepts only the documented failure at its quoted numbers."""

import math

import pytest

from measured_xfail import KnownFailure, Measured, quote

FAILURE = Measured("passes at {actual:.3f} nm", {"actual": quote(0.489, 0.001, "nm")})


def test_quoted_numbers_within_tolerance_raise_the_known_failure():
    with pytest.raises(KnownFailure, match="passes at 0.489 nm"):
        FAILURE.confirm({"actual": 0.4895}, "case")


@pytest.mark.parametrize("measured", [{"actual": 0.4905}, {"actual": math.nan}, {"other": 0.489}, {"actual": None}])
def test_a_moved_or_missing_number_is_a_plain_assertion_error(measured):
    with pytest.raises(AssertionError, match="re-measure") as err:
        FAILURE.confirm(measured, "case")
    assert not isinstance(err.value, KnownFailure)


def test_the_mark_is_strict_and_accepts_only_the_known_failure():
    mark = FAILURE.mark().mark
    assert mark.kwargs["strict"] is True and mark.kwargs["raises"] is KnownFailure
    assert "0.489" in mark.kwargs["reason"] and "± 0.001 nm" in mark.kwargs["reason"]


def test_a_reason_needs_quotes_for_its_placeholders():
    with pytest.raises(KeyError):
        Measured("passes at {actual} nm", {"other": quote(1, 0.1, "nm")})
    with pytest.raises(ValueError):
        Measured("no numbers", {})
