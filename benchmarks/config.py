"""Sizes and budgets of the benchmark suite. Every default says where it comes from.

The slow libraries are timed on a fixed number of evaluations chosen so that each measurement
lasts about two seconds at the speeds measured in REFERENCE section 7 (simpful ~9 ms per
evaluation, scikit-fuzzy ~230 ms per compute()); their rate per evaluation is then applied to
every batch size, since both evaluate one input at a time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from benchmarks.results import Engine


@dataclass(frozen=True)
class FuzzyConfig:
    batch_sizes: tuple[int, ...] = (1, 1_000, 1_000_000)  # the brief (issue 6)
    simpful_evals: int = 200        # ~2 s at ~9 ms per evaluation (REFERENCE section 7)
    skfuzzy_evals: int = 10         # ~2.3 s at ~230 ms per compute() (REFERENCE section 7)
    libraries: tuple[Engine, ...] = (Engine.SIMPFUL, Engine.SKFUZZY)
    # True: the full grid of every input's breakpoints (1,600 points for the collision rules,
    # ~15 s in simpful). False: each breakpoint of each input once, the other inputs at random
    # breakpoints (27 points), enough to hit every core end.
    breakpoint_grid: bool = True
    # Inputs where the closed form of scikit-fuzzy's Mamdani system (validated on its timed calls)
    # is compared with mvff: 20,000 x 210 firing strengths are 34 MB.
    closed_form_points: int = 20_000
    operator_check_points: int = 50  # points where simpful's firing strengths are compared (2x cost each)
    repeat_s: float = 0.2           # each timed repeat of mvff lasts at least this long
    repeats: int = 3                # best of 3 (the timeit convention is best of 5; 3 keeps 10^6 short)
    seed: int = 0


@dataclass(frozen=True)
class SimCase:
    scenarios: int
    duration_min: float             # with dt 0.1 min: duration / 0.1 guidance steps


@dataclass(frozen=True)
class SimulatorConfig:
    # 10 min of a head-on encounter that starts inside the 4 nm collision-avoidance circle: about
    # 4.5 s for 10,000 scenarios on 2 cores; 100,000 scenarios get 5 guidance steps only.
    cases: tuple[SimCase, ...] = (SimCase(1, 10.0), SimCase(100, 10.0), SimCase(10_000, 10.0),
                                  SimCase(100_000, 0.5))
    profile_scenarios: int | None = 10_000  # the case profiled with cProfile (None: no profile)
    profile_top: int = 5
    memory_scenarios: int | None = 100_000  # the case whose peak traced memory is measured
    repeat_s: float = 0.5
    repeats: int = 3


@dataclass(frozen=True)
class CampaignConfig:
    runner: str | None = None       # None: harness.campaign; else "module:function" (benchmarks.campaign)
    encounters: int = 10_000        # the brief (issue 6): a nightly campaign's count
    # MVFF only, so encounters = runs; a nightly runs the three navigators (about 3x the time).
    navigators: tuple[str, ...] = ("mvff",)
    workers: tuple[int, ...] = (1, 2)
    memory_encounters: tuple[int, ...] = (1_000, 10_000)


@dataclass(frozen=True)
class NavigatorBenchConfig:
    """Guidance-step cost per navigator (benchmarks.navigators)."""

    batch_sizes: tuple[int, ...] = (1, 100, 1_000)
    repeat_s: float = 0.2
    repeats: int = 3


@dataclass(frozen=True)
class RealismBenchConfig:
    """benchmarks.realism: head-on scenarios x duration, each variant timed `repeats` times."""

    scenarios: int = 500
    duration_min: float = 10.0
    repeats: int = 3


@dataclass(frozen=True)
class WitnessBenchConfig:
    """benchmarks.witness: the ci campaign's first `count` encounters (70 = the whole ci profile);
    `rounds` of the labelling by 1 and by 2 workers, in turn."""

    count: int = 70
    rounds: int = 2


@dataclass(frozen=True)
class BenchConfig:
    fuzzy: FuzzyConfig = field(default_factory=FuzzyConfig)
    simulator: SimulatorConfig = field(default_factory=SimulatorConfig)
    navigators: NavigatorBenchConfig = field(default_factory=NavigatorBenchConfig)
    campaign: CampaignConfig = field(default_factory=CampaignConfig)
    realism: RealismBenchConfig = field(default_factory=RealismBenchConfig)
    witness: WitnessBenchConfig = field(default_factory=WitnessBenchConfig)

    @staticmethod
    def quick() -> "BenchConfig":
        """Small sizes for a smoke run (about half a minute, most of it scikit-fuzzy's build)."""
        return BenchConfig(
            fuzzy=FuzzyConfig(batch_sizes=(1, 100, 10_000), simpful_evals=10, skfuzzy_evals=2,
                              breakpoint_grid=False, closed_form_points=1_000, operator_check_points=5, repeat_s=0.02, repeats=2),
            simulator=SimulatorConfig(cases=(SimCase(1, 1.0), SimCase(100, 1.0), SimCase(1_000, 0.5)),
                                      profile_scenarios=1_000, memory_scenarios=1_000, repeat_s=0.02,
                                      repeats=2),
            navigators=NavigatorBenchConfig(batch_sizes=(1, 100), repeat_s=0.02, repeats=2),
            campaign=CampaignConfig(encounters=20, workers=(1, 2), memory_encounters=(10, 20)),
            realism=RealismBenchConfig(scenarios=20, duration_min=2.0, repeats=2),
            witness=WitnessBenchConfig(count=14, rounds=1),
        )
