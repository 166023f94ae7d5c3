"""The cost of each realism factor, side by side with the plain simulator in one run.

Simulation: the head-on batch of `benchmarks.simulator` (N scenarios, targets inside the 4 nm
circle from the first step, no run ending early), simulated as is and with each factor added
to every scenario: a constant current, a time-varying current (3 breakpoints) with a wind drift,
AIS-like sensors (noise on everything, 10 s reports, 3 s latency, 10 % dropouts, 20 nm range),
all of them at once, and reactive: the target navigates with own ship's navigator (MVFF), so
the simulator steps two ships and returns, after each scenario's run, the run seen from the
target (mvff.sim.traffic). Judging: the same plain trajectory judged by the full pipeline
(`harness.pipeline.judge`: classification, every oracle, metrics) under each collision rule.
Variants are timed in turns (best of `repeats` rounds, each variant once per round), so load
from other processes falls on all of them alike. Ratios are to the plain variant.

    python -m benchmarks --only realism [--quick]
"""

from __future__ import annotations

import time
from collections.abc import Callable

from benchmarks.config import RealismBenchConfig
from benchmarks.results import Section
from benchmarks.simulator import head_on_scenarios
from harness.oracles import default_oracle_config
from harness.pipeline import HarnessContext, judge
from mvff.scenario import Scenario
from mvff.scenario_io import scenario_from_dict
from mvff.sim import SimContext, build_batch, simulate

CONSTANT_CURRENT = {"current": {"set_deg": 90.0, "drift_kn": 2.0}}
VARYING_ENVIRONMENT = {
    "current": {"breakpoints": [{"t_min": 0.0, "set_deg": 90.0, "drift_kn": 2.0},
                                {"t_min": 5.0, "set_deg": 45.0, "drift_kn": 1.0},
                                {"t_min": 10.0, "set_deg": 270.0, "drift_kn": 2.0}]},
    "wind_drift": {"set_deg": 180.0, "drift_kn": 0.5},
}
SENSORS = {"position_sigma_nm": 0.02, "course_sigma_deg": 2.0, "speed_sigma_kn": 0.3,
           "update_interval_s": 10.0, "latency_s": 3.0, "dropout_probability": 0.1,
           "detection_range_nm": 20.0}
RULES = ("centre-distance", "hull-overlap", "ship-domain")


def _with(scenarios: list[Scenario], **fields) -> list[Scenario]:
    out = []
    for i, s in enumerate(scenarios):
        data = s.model_dump(mode="json", exclude_none=True)
        data.update(fields)
        data["id"], data["seed"] = f"{s.id}-{i}", i
        if "length_m" in fields:
            del data["length_m"], data["beam_m"]
            data["own_ship"].update(length_m=fields["length_m"], beam_m=fields["beam_m"])
            for ob in data["obstacles"]:
                ob.update(length_m=fields["length_m"], beam_m=fields["beam_m"])
        out.append(scenario_from_dict(data, "benchmarks.realism"))
    return out


def _reactive(scenarios: list[Scenario]) -> list[Scenario]:
    """The scenarios with every moving target navigating with own ship's navigator (the
    generation profile's [realism.reactive] navigator = "own-ship")."""
    from harness.encounters.realism import OWN_SHIP_NAVIGATOR, with_realism

    return [with_realism(s, {"navigating": [{"navigator": OWN_SHIP_NAVIGATOR}] * len(s.obstacles)})
            for s in scenarios]


def _in_turns(cases: dict[str, Callable[[], object]], repeats: int) -> dict[str, float]:
    """Best seconds per call of each case, the cases called in turns (one untimed warm-up each)."""
    for fn in cases.values():
        fn()
    best = {name: float("inf") for name in cases}
    for _ in range(repeats):
        for name, fn in cases.items():
            start = time.perf_counter()
            fn()
            best[name] = min(best[name], time.perf_counter() - start)
    return best


def _table(title: str, unit: str, seconds: dict[str, float], work: int) -> list[str]:
    base = seconds[next(iter(seconds))]
    lines = [f"{title}", "", f"| variant | s per call | {unit} | time / plain |", "|---|---:|---:|---:|"]
    for name, s in seconds.items():
        lines.append(f"| {name} | {s:.3f} | {work / s:,.0f} | {s / base:.2f}x |")
    return lines + [""]


def run_realism(cfg: RealismBenchConfig, ctx: SimContext | None = None) -> Section:
    ctx = ctx or SimContext.default()
    plain = head_on_scenarios(cfg.scenarios, cfg.duration_min)
    plain = _with(plain)        # distinct ids and seeds, as the other variants have
    variants = {
        "plain": plain,
        "constant current": _with(plain, environment=CONSTANT_CURRENT),
        "varying current + wind drift": _with(plain, environment=VARYING_ENVIRONMENT),
        "sensors": _with(plain, sensors=SENSORS),
        "all factors": _with(plain, environment=VARYING_ENVIRONMENT, sensors=SENSORS),
        "reactive (target runs mvff)": _reactive(plain),
    }
    batches = {name: build_batch(s) for name, s in variants.items()}
    sim_s = _in_turns({name: (lambda b=b: simulate(b, ctx)) for name, b in batches.items()}, cfg.repeats)
    batch = batches["plain"]
    ship_steps = batch.x0.shape[1] * (batch.n_steps - 1) * batch.inner_steps

    sized = _with(plain, length_m=150.0, beam_m=25.0)
    traj = simulate(sized, ctx)
    contexts = {rule: HarnessContext(sim=ctx, oracles=default_oracle_config().with_changes(collision={"rule": rule}))
                for rule in RULES}
    judge_s = _in_turns({f"judge, {rule}": (lambda c=c: judge(traj, c)) for rule, c in contexts.items()},
                        cfg.repeats)

    reactive = batches["reactive (target runs mvff)"]
    details = (_table(f"Simulation, {cfg.scenarios} head-on scenarios x {batch.n_steps - 1} guidance steps "
                      f"(best of {cfg.repeats} rounds in turns):", "ship-steps/s", sim_s, ship_steps)
               + [f"Ship-steps count own ships; reactive steps {reactive.x0.shape[1]} ships (each navigating "
                  f"target one more batch row) for the same {batch.x0.shape[1]} scenarios.", ""]
               + _table(f"Judging the same {cfg.scenarios} runs (150 m x 25 m ships) under each collision rule:",
                        "runs/s", judge_s, cfg.scenarios))
    facts = {f"sim.{name}.ratio": s / sim_s["plain"] for name, s in sim_s.items()}
    facts.update({f"{name}.ratio": s / judge_s["judge, centre-distance"] for name, s in judge_s.items()})
    return Section(name="realism", details=tuple(details), facts=facts)
