"""The fuzz tier's profile and navigator-command engines (issue 25).

- Oracle profiles: the packaged default profile, mutated like the scenario inputs
  (fuzz_inputs.mutated), passed as `mvff run SHORT --oracles FILE --json`.
- Generation profiles: the packaged realism profile, mutated, passed as
  `mvff campaign --count 2 --generation FILE` (track keeping, in-process).
- Navigator commands: arbitrary `Command`s (dtypes, shapes, NaN, infinities, huge and negative
  speeds, unknown modes, odd diagnostics) returned by an in-process navigator, simulated.

Acceptable: valid input answered (exit 0/1), or exit 2 naming the file and a field; for commands,
a run that completes exactly when the command is one mvff can sail (checked here against the
rules of docs/navigator_protocol.md, not against mvff's own check) and a NavigatorStepError
otherwise. Anything else - another exit code, a traceback, an exception escaping, a hang - is a
failure. Also a script:

    python tests/harness/commands/fuzz_profiles.py N [SEED]    # N inputs of each kind
"""

from __future__ import annotations

import copy
import json
import math
import os
import random
import signal
import sys
import tempfile
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import tomli_w

sys.path.insert(0, str(Path(__file__).resolve().parent))
from fuzz_inputs import ROOT, TIMEOUT_S, Input, Outcome, mutated, run_cli  # noqa: E402

ORACLES = ROOT / "harness" / "data" / "oracles_default.toml"
GENERATION = ROOT / "harness" / "data" / "generation_realism.toml"
FIG23 = ROOT / "scenarios" / "paper" / "paper-c-fig23.toml"
MAX_SPEED_KN = 60.0     # docs/navigator_protocol.md: speed_kn in [0, 60]
MODES = (0, 1, 2)       # track keeping, escape, collision avoidance


def short_scenario(directory: Path) -> Path:
    path = directory / "short.toml"
    if not path.exists():
        path.write_text(FIG23.read_text().replace("duration_min = 150.0", "duration_min = 2.0"))
    return path


_FACTORS = [0.0, 0.5, 0.9, 1.1, 1.5, 2.0, 3.0, 10.0, 1e6, -1.0, 1e-9]


def _perturbed(rnd: random.Random, doc) -> Input:
    """The document with one to three numbers scaled (in range or not): mostly still valid TOML
    of the right types, so the checks between fields are what is exercised."""
    doc = copy.deepcopy(doc)
    leaves = []

    def walk(node):
        items = node.items() if isinstance(node, dict) else enumerate(node)
        for key, value in items:
            if isinstance(value, (dict, list)):
                walk(value)
            elif isinstance(value, (int, float)) and not isinstance(value, bool):
                leaves.append((node, key))
    walk(doc)
    changed = []
    for node, key in rnd.sample(leaves, min(len(leaves), rnd.randint(1, 3))):
        factor = rnd.choice(_FACTORS)
        value = node[key] * factor
        node[key] = int(value) if isinstance(node[key], int) and abs(value) < 2**62 else float(value)
        changed.append(f"{key}*{factor:g}")
    return Input(".toml", tomli_w.dumps(doc).encode(), "perturb " + ",".join(changed))


def _profile_input(rnd: random.Random, path: Path) -> Input:
    doc = tomllib.loads(path.read_text())
    return _perturbed(rnd, doc) if rnd.random() < 0.4 else mutated(rnd, ".toml", doc)


def oracle_input(rnd: random.Random) -> Input:
    return _profile_input(rnd, ORACLES)


def generation_input(rnd: random.Random) -> Input:
    return _profile_input(rnd, GENERATION)


def check_oracles(inp: Input, directory: Path) -> Outcome:
    path = directory / "oracles.toml"
    path.write_bytes(inp.data)
    try:
        return run_cli(path, ["run", str(short_scenario(directory)), "--oracles", str(path), "--json"])
    finally:
        path.unlink(missing_ok=True)


def check_generation(inp: Input, directory: Path) -> Outcome:
    path = directory / "generation.toml"
    path.write_bytes(inp.data)
    try:
        return run_cli(path, ["campaign", "--count", "2", "--workers", "1", "--navigator", "track-keeping",
                              "--generation", str(path)], lines=None)
    finally:
        path.unlink(missing_ok=True)


# --- navigator commands ------------------------------------------------------------------------

_VALUES = [0.0, -0.0, 0.3, -2.0, 3.2, 1e-300, 1e9, -1e9, 1e308, -1e308, math.nan, math.inf, -math.inf, 7.0]
_DTYPES = ["float64", "float64", "float32", "int64", "bool", "complex128", "str", "object"]


def _array(rnd: random.Random, k: int, values=_VALUES, sane: tuple[float, float] = (-3.2, 3.2)):
    if rnd.random() < 0.5:      # a well-formed array, so that valid commands are common
        return np.array([rnd.uniform(*sane) for _ in range(k)])
    shape = rnd.choice([(k,)] * 6 + [(k + 1,), (k, 1), ()])
    dtype = rnd.choice(_DTYPES)
    data = [rnd.choice(values) for _ in range(int(np.prod(shape)) if shape else 1)]
    if dtype == "str":
        return np.array([str(v) for v in data], dtype=str).reshape(shape)
    if dtype == "object":
        return np.array(data, dtype=object).reshape(shape)
    with np.errstate(invalid="ignore", over="ignore"):
        try:
            return np.array(data, dtype=float).astype(dtype).reshape(shape)
        except (OverflowError, ValueError):
            return np.array(data, dtype=float).reshape(shape)


@dataclass(frozen=True)
class CommandCase:
    heading: object
    speed: object
    mode: object
    diagnostics: dict

    def describe(self) -> str:
        def d(a):
            return None if a is None else f"{np.asarray(a).dtype}{np.shape(a)}:{np.asarray(a).ravel()[:3].tolist()}"
        return (f"heading {d(self.heading)} speed {d(self.speed)} mode {d(self.mode)} "
                f"diagnostics {[(n, d(v)) for n, v in self.diagnostics.items()]}")


def command_case(rnd: random.Random, k: int) -> CommandCase:
    heading = _array(rnd, k)
    speed = None if rnd.random() < 0.3 else _array(rnd, k, _VALUES + [5 / 60, 12 / 60, 60 / 60, 61 / 60],
                                                   sane=(0.0, 25 / 60))
    mode = None if rnd.random() < 0.5 else rnd.choice([
        np.full(k, rnd.choice([0, 1, 2, 3, -1, 99]), dtype=np.int8), _array(rnd, k, [0.0, 1.0, 2.0, 2.5])])
    diagnostics = {}
    for _ in range(rnd.choice([0, 0, 1, 2])):
        diagnostics[rnd.choice(["d", "psi_x", "psi_y", "", 3])] = _array(rnd, k)
    return CommandCase(heading, speed, mode, diagnostics)


def _real(a) -> bool:
    return np.asarray(a).dtype.kind in "fiu"


def sailable(case: CommandCase, k: int) -> bool:
    """The protocol's rules, written out independently of mvff.navigators.commands."""
    for a in (case.heading, case.speed, case.mode, *case.diagnostics.values()):
        if a is not None and (np.shape(a) != (k,) or not _real(a)):
            return False
    if not np.all(np.isfinite(np.asarray(case.heading, dtype=float))):
        return False
    if case.speed is not None:
        kn = np.asarray(case.speed, dtype=float) * 60.0
        if not all(math.isnan(v) or 0.0 <= v <= MAX_SPEED_KN for v in kn.tolist()):
            return False
    if case.mode is not None:
        m = np.asarray(case.mode)
        if m.dtype.kind not in "iu" or not all(int(v) in MODES for v in m.tolist()):
            return False
    return all(isinstance(n, str) and n for n in case.diagnostics)


_NAVIGATOR = '''
from mvff.navigators.api import Command, Navigator, StepResult

class Replay(Navigator):
    name = "fuzz-commands"
    version = "1"
    case = None

    def step(self, obs, state):
        c = type(self).case
        return StepResult(Command(c.heading, speed_nm_per_min=c.speed, mode=c.mode, diagnostics=c.diagnostics))
'''


def command_navigator(directory: Path) -> str:
    path = directory / "fuzz_commands_navigator.py"
    if not path.exists():
        path.write_text(_NAVIGATOR)
    return f"{path}:Replay"


def check_command(case: CommandCase, spec: str, scenario) -> Outcome:
    from mvff.navigators.registry import resolve_navigator
    from mvff.sim import SimContext, simulate
    from mvff.sim.simulator import NavigatorStepError

    resolve_navigator(spec).case = case
    old = signal.signal(signal.SIGALRM, lambda *a: (_ for _ in ()).throw(TimeoutError()))
    signal.alarm(TIMEOUT_S)
    try:
        simulate([scenario], SimContext.default())
        accepted, why = True, ""
    except NavigatorStepError as exc:
        accepted, why = False, str(exc)
    except TimeoutError:
        return Outcome(False, None, f"no answer within {TIMEOUT_S} s: {case.describe()}")
    except Exception as exc:  # noqa: BLE001 - anything else is the finding
        return Outcome(False, None, f"{type(exc).__name__}: {exc} for {case.describe()}")
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
    expected = sailable(case, 1)
    if accepted != expected:
        return Outcome(False, None, f"{'accepted' if accepted else 'refused'} ({why[:300]}) but the rules "
                                    f"say {'sailable' if expected else 'not sailable'}: {case.describe()}")
    return Outcome(True, 0 if accepted else 2, "valid" if accepted else "rejected")


def command_scenario(directory: Path, spec: str):
    from mvff.scenario_io import load_scenario

    return load_scenario(short_scenario(directory)).with_navigator(spec)


def main(n: int, seed: int = 0) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    counts: dict[str, dict[str, int]] = {"oracles": {}, "generation": {}, "commands": {}}
    failures: list[tuple[str, str]] = []
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        spec = command_navigator(d)
        scenario = command_scenario(d, spec)
        for i in range(n):
            rnd = random.Random(seed * 1_000_003 + i)
            for kind, res in (("oracles", lambda: check_oracles(oracle_input(rnd), d)),
                              ("generation", lambda: check_generation(generation_input(rnd), d)),
                              ("commands", lambda: check_command(command_case(rnd, 1), spec, scenario))):
                out = res()
                key = out.why if out.ok else "FAILURE"
                counts[kind][key] = counts[kind].get(key, 0) + 1
                if not out.ok:
                    failures.append((kind, out.why.splitlines()[-1][:300] if out.why else ""))
    print(json.dumps({"inputs_per_kind": n, "seed": seed, "outcomes": counts}, sort_keys=True))
    for kind, why in failures:
        print(f"  {kind}: {why}")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]), int(sys.argv[2]) if len(sys.argv) > 2 else 0))
