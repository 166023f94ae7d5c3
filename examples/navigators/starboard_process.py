"""The starboard rule as an out-of-process navigator: mvff's side of examples/navigators/
starboard_client.py, a standalone program speaking docs/navigator_protocol.md, which implements
the rule of the in-process plugin examples/navigators/starboard_rule.py:StarboardRule.

    mvff campaign --count 70 --navigator examples/navigators/starboard_process.py:StarboardProcess --out DIR

A navigator in another language is declared the same way: `command` is its argv.
"""

from __future__ import annotations

import sys
from pathlib import Path

from pydantic import Field

from mvff.navigators.api import NavigatorParams
from mvff.navigators.process import ProcessNavigator


class StarboardParams(NavigatorParams):
    """The client's parameters (its defaults are the same), passed to it in `reset`; those of the
    in-process StarboardRule, so one scenario file configures either."""

    turn_deg: float = Field(30.0, gt=0.0, le=90.0)
    tcpa_max_min: float = Field(10.0, gt=0.0)
    dcpa_max_nm: float = Field(1.0, gt=0.0)
    lookahead_nm: float = Field(2.0, gt=0.0)


class StarboardProcess(ProcessNavigator):
    name = "starboard-rule-client"
    version = "1"
    Params = StarboardParams
    # The interpreter running mvff runs the client too; the client itself needs only the
    # standard library.
    command = (sys.executable, str(Path(__file__).resolve().with_name("starboard_client.py")))
    timeout_s = 10.0
