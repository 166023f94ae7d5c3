"""`python -m benchmarks.search_sampler [--budget N] [--population P]`: the CPU cost of mvff
search's sampler alone, TPE against optuna's random sampler, side by side in one run.

Each generation asks `population` trials (harness.search.space, the search's conditional
space), builds their encounters and tells a value; the value is a seeded pseudo-random number,
so the cost is the sampler's and the encounter construction's, without simulation. Prints a
markdown table of CPU seconds (process time) for the first and last generation and in total.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np


def measure(sampler_name: str, budget: int, population: int, seed: int = 0) -> list[float]:
    import optuna

    from harness.search.runner import SearchConfig, _sampler
    from harness.search.space import encounter_of

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    config = SearchConfig(navigators=("mvff",), budget=budget, population=population, sampler=sampler_name, seed=seed)
    space = config.space()
    study = optuna.create_study(direction="minimize", sampler=_sampler(config, "mvff"))
    rng = np.random.default_rng(seed)
    per_generation = []
    for g in range(config.n_generations):
        t0 = time.process_time()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            trials = [study.ask() for _ in range(population)]
            values = [space.suggest(t) for t in trials]
        for v in values:
            encounter_of(v, config.generation)
        for t in trials:
            study.tell(t, float(rng.random()))
        per_generation.append(time.process_time() - t0)
    return per_generation


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.search_sampler")
    parser.add_argument("--budget", type=int, default=2000)
    parser.add_argument("--population", type=int, default=100)
    args = parser.parse_args(argv)
    rows = {name: measure(name, args.budget, args.population) for name in ("tpe", "random")}
    print(f"| sampler ({args.budget} trials, {args.population} per generation) | first generation CPU s | "
          "last generation CPU s | total CPU s | total / random |")
    print("|---|---:|---:|---:|---:|")
    base = sum(rows["random"])
    for name, gens in rows.items():
        print(f"| {name} | {gens[0]:.2f} | {gens[-1]:.2f} | {sum(gens):.1f} | {sum(gens) / base:.1f}x |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
