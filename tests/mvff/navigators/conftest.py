"""Fixtures of the navigator tests (defined in navigator_helpers, which tests import too)."""

from navigator_helpers import campaign_batch, fake_navigator, paper_batch  # noqa: F401
