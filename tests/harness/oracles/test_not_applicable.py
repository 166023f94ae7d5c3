"""The one rule for why an encounter oracle does not apply (analysis.not_applicable_notes)."""

from types import SimpleNamespace

import numpy as np

from harness.oracles.analysis import no_risk_note, not_applicable_notes
from harness.oracles.config import default_oracle_config


def test_the_first_failing_reason_is_given_in_order_and_nothing_where_the_oracle_applies():
    config = default_oracle_config()
    types = np.array([["head-on", "crossing-stand-on", "crossing-stand-on", "crossing-stand-on",
                       "crossing-stand-on", "crossing-stand-on"]], dtype=object)
    role = types == "crossing-stand-on"
    an = SimpleNamespace(present=np.array([[True, True, True, True, True, False]]),
                         opened=np.array([[True, False, True, True, True, True]]))
    first = np.array([[True, True, False, True, True, False]])
    second = np.array([[True, True, False, False, True, False]])
    notes = not_applicable_notes(types, an, config, role, "stand-on",
                                 (first, lambda n, j: f"first {j}"), (second, lambda n, j: f"second {j}"))
    assert notes.tolist() == [["encounter type 'head-on' is not stand-on", no_risk_note(config),
                               "first 2", "second 3", "", ""]]
