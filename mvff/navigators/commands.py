"""What a navigator may command: the one check of a `Command`, for in-process and process
navigators alike (the process protocol's reply schema uses the same bounds, and every command
a process navigator returns passes through here too, as all commands do in the simulator).

A command the simulator cannot sail is refused, never clipped: a negative speed sails astern, a
speed of 1e9 kn teleports the ship past every target (and the oracles then pass a run that never
met them), a complex or string heading is not an angle, and a mode that names no
`GuidanceMode` is stored as nonsense.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

import numpy as np

from mvff.navigators.modes import GuidanceMode
from mvff.units import kn_to_nm_per_min

__all__ = ["MAX_SPEED_KN", "command_problem"]

# A commanded speed above the scenario schema's plausibility bound is refused, not simulated.
MAX_SPEED_KN = 60.0
_MAX_SPEED_NM_PER_MIN = kn_to_nm_per_min(MAX_SPEED_KN)
# The modes a navigator may report (FINISHED is the simulator's own, for a run that has ended).
COMMAND_MODES = tuple(int(m) for m in GuidanceMode if m is not GuidanceMode.FINISHED)
# The same set as a lookup table over 0..max: a command is checked at every guidance step, and
# np.isin costs about 30 us a call on 500 rows, the table 3 us.
_MODE_OK = np.zeros(max(COMMAND_MODES) + 1, dtype=bool)
_MODE_OK[list(COMMAND_MODES)] = True
_FLOAT64 = np.dtype(np.float64)
_NO_MODES = np.zeros(0, dtype=np.int8)


def _real(value: object) -> np.ndarray | None:
    """value as a float array, or None when it is not real numbers (strings, complex, objects)."""
    try:
        arr = np.asarray(value)
    except Exception:  # noqa: BLE001 (a navigator's odd object is reported, not raised)
        return None
    if arr.dtype.kind not in "fiub" or arr.dtype.kind == "b":
        return None
    return arr.astype(float, copy=False)


def command_problem(heading_rad: object, speed_nm_per_min: object, mode: object,
                    diagnostics: Mapping[object, object], k: int) -> str | None:
    """Why a command for k rows cannot be sailed, or None when it can."""
    if _plainly_sailable(heading_rad, speed_nm_per_min, mode, diagnostics, k):
        return None
    return _problem(heading_rad, speed_nm_per_min, mode, diagnostics, k)


def _plainly_sailable(heading_rad: object, speed_nm_per_min: object, mode: object,
                      diagnostics: Mapping[object, object], k: int) -> bool:
    """True only for a command `_problem` finds nothing wrong with, in the form every built-in
    navigator returns: plain (k,) float64 arrays (integer modes in native byte order) whose
    values pass. Anything else (another type or dtype, an array subclass, a value `_problem`
    would refuse) is False and goes to `_problem`, which then names the problem or finds none.

    Why: the command is checked at every guidance step of every navigator group, and
    `_problem`'s general form took 20 to 28 us a call on 500 rows (numpy reductions of a few us
    each, and its Python): about 2 % of a campaign's samples. Here the types are checked in
    Python and the values in one compiled pass (`_command_kernel.values_sailable`, the same
    comparisons as `_problem`), about 5 us."""
    def plain(v: object) -> bool:
        return type(v) is np.ndarray and v.shape == (k,)

    if not (plain(heading_rad) and heading_rad.dtype == _FLOAT64):
        return False
    for name, v in diagnostics.items():
        if type(name) is not str or not name or not (plain(v) and v.dtype.kind in "fiu"):
            return False
    has_speed, has_mode = speed_nm_per_min is not None, mode is not None
    if has_speed and not (plain(speed_nm_per_min) and speed_nm_per_min.dtype == _FLOAT64):
        return False
    # (numba types native byte order only)
    if has_mode and not (plain(mode) and mode.dtype.kind in "iu" and mode.dtype.isnative):
        return False
    # An absent speed or mode is passed as a placeholder of the kernel's type, never read.
    return bool(_values_kernel()(heading_rad, speed_nm_per_min if has_speed else heading_rad, has_speed,
                                 mode if has_mode else _NO_MODES, has_mode, _MODE_OK, _MAX_SPEED_NM_PER_MIN))


@lru_cache(maxsize=1)
def _values_kernel():
    from mvff.navigators._command_kernel import values_sailable
    return values_sailable


def _problem(heading_rad: object, speed_nm_per_min: object, mode: object,
             diagnostics: Mapping[object, object], k: int) -> str | None:
    """`command_problem` in its general form: any value a navigator may return."""
    arrays = {"heading_rad": heading_rad, "speed_nm_per_min": speed_nm_per_min, "mode": mode,
              **{f"diagnostics[{n!r}]": v for n, v in diagnostics.items()}}
    for name, value in arrays.items():
        if value is None:
            continue
        if np.shape(value) != (k,):
            return f"{name} has shape {np.shape(value)}, expected ({k},), one per row of the observation"
        if _real(value) is None:
            return f"{name} must hold real numbers, got dtype {np.asarray(value).dtype}"
    if not np.isfinite(_real(heading_rad)).all():
        return "heading_rad holds NaN or infinite values"
    if speed_nm_per_min is not None:
        speed = _real(speed_nm_per_min)
        # (NaN compares false: "not inside the bounds" and "not NaN" is outside them.)
        bad = ~((speed >= 0.0) & (speed <= _MAX_SPEED_NM_PER_MIN)) & ~np.isnan(speed)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            return (f"speed_nm_per_min[{i}] = {speed[i]!r} nm/min ({speed[i] * 60.0:g} kn): expected NaN (keep the "
                    f"service speed) or a speed in [0, {MAX_SPEED_KN:g}] kn")
    if mode is not None:
        modes = np.asarray(mode)
        if modes.dtype.kind not in "iu":
            return f"mode must hold integers (mvff.sim.trajectory.GuidanceMode), got dtype {modes.dtype}"
        if modes.size and (modes.min() < 0 or modes.max() >= _MODE_OK.size):
            bad = (modes < 0) | (modes >= _MODE_OK.size)
        else:
            bad = ~_MODE_OK[modes]
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            return (f"mode[{i}] = {int(modes[i])}: expected one of {list(COMMAND_MODES)} "
                    f"({', '.join(GuidanceMode(m).name for m in COMMAND_MODES)})")
    for name in diagnostics:
        if not isinstance(name, str) or not name:
            return f"diagnostic names must be non-empty strings, got {name!r}"
    return None
