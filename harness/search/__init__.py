"""Searching for failures instead of sampling them: `mvff search` (runner), the role-border
generator (borders), shrinking and promoting found failures (shrink), failure maps."""

from harness.search.objective import SEVERITY_OBJECTIVE, objective_value
from harness.search.runner import SearchConfig, SearchResult, Trial, run_search

__all__ = ["SEVERITY_OBJECTIVE", "SearchConfig", "SearchResult", "Trial", "objective_value", "run_search"]
