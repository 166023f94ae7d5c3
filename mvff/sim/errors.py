"""The errors a run raises: a diverged state, a navigator that failed (both exit 2)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mvff.errors import RULE_BROKEN, InputError
from mvff.ships.lee2004 import EAST, NORTH, PSI, SURGE, SWAY, YAW_RATE

__all__ = ["NavigatorStepError", "NonFiniteStateError", "check_finite"]


_STATE_NAMES = {NORTH: "north_nm", EAST: "east_nm", PSI: "heading", SURGE: "surge",
                SWAY: "sway", YAW_RATE: "yaw_rate"}


class NonFiniteStateError(InputError):
    """A run's state became NaN or infinite: the run is stopped and never judged (exit 2)."""

    def __init__(self, scenario_id: str, variable: str, t_min: float):
        super().__init__(
            scenario_id, variable,
            f"a finite simulation state (it diverged between t = {t_min:g} min and the next step; "
            "check the ship model parameters, the controller gains and dt_min)", "NaN or infinity")


def check_finite(x: np.ndarray, delta: np.ndarray, runs: np.ndarray, batch, t: float) -> None:
    """NonFiniteStateError for the first of the batch columns `runs` of x (6, N) and delta (N,)
    that holds a NaN or an infinity."""
    # A diverged run must stop here: NaN compares False everywhere, so every oracle downstream
    # would read it as "nothing violated".
    bad = ~(np.isfinite(x).all(axis=0) & np.isfinite(delta))[runs]
    if bad.any():
        k = int(runs[int(np.flatnonzero(bad)[0])])
        rows = [r for r in range(x.shape[0]) if not np.isfinite(x[r, k])]
        name = _STATE_NAMES.get(rows[0], f"state[{rows[0]}]") if rows else "rudder"
        raise NonFiniteStateError(batch.scenarios[k].id, name, t)


class NavigatorStepError(InputError):
    """A navigator failed inside `step` or returned a malformed command: the error names the
    navigator, its runs and the time (exit 2: the navigator under test is the user's input)."""

    def __init__(self, navigator: str, scenario_ids: Sequence[str], t_min: float, problem: str):
        shown = ", ".join(scenario_ids[:5]) + (f" and {len(scenario_ids) - 5} more" if len(scenario_ids) > 5 else "")
        super().__init__(f"navigator {navigator}", "step",
                         f"a Command for its runs ({shown}) at t = {t_min:g} min; {problem}", RULE_BROKEN)
        self.navigator = navigator
        self.scenario_ids = tuple(scenario_ids)
        self._args = (navigator, tuple(scenario_ids), t_min, problem)

    def __reduce__(self):
        return (type(self), self._args)
