"""Ship models: one file per model, each a pure step of batched state arrays."""

from mvff.ships.lee2004 import Lee2004Params, derivatives, rk4_step, steady_turn

__all__ = ["Lee2004Params", "derivatives", "rk4_step", "steady_turn"]
