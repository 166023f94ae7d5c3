"""The fuzzy engine before and after free-overlap partitions, side by side on the same inputs.

- `previous (2 terms)`: the engine mvff had before rule bases could overlap freely: each input
  located by a binary search among its Ruspini breakpoints, two candidate terms per input, 16
  corner rules. Kept here, compactly, only as the yardstick the new engine is measured against.
- `windowed v1, <rule base>`: the first windowed engine (as committed with the identified rule
  base): a window of `max_firing` adjacent terms per input, one (batch,) pass per corner rule with
  its own gather from the 210-rule table. Kept compactly as the yardstick of the present one.
- `windowed v2, <rule base>`: the second windowed engine: the same windows, the corner strengths
  as one (corners, batch) array, inputs grouped by window position (a radix sort), the sums over
  the corners added row by row. Kept compactly as the yardstick of the present one.
- `windowed, <rule base>`: the numpy engine (`SugenoController.evaluate_windowed`): inputs
  grouped by cell (window position and, for windows of 4 or more terms, the terms that actually
  fire), one reduction per sum.
- `compiled, <rule base>`: the present engine (`SugenoController.evaluate`, mvff/fuzzy/compiled.py):
  one compiled loop per input over its firing corner rules, bit-identical to `windowed` (checked
  on 200,000 random inputs per rule base in each run). Timed after one call that compiles the
  loop or loads it from numba's cache; that first call is reported on its own.
On each packaged rule base (2 terms per input for Ruspini; 2x3x5x2 for `identified`) and on
`overlap-4`, a synthetic base whose terms reach across both neighbours' cores (up to 4 terms
firing per input, 2x3x4x4 = 96 corners) with the Ruspini consequents.
- `stacked, 2 rule bases`: `RuleBaseStack` (every rule dense, per-input rule base), the path the
  simulator takes when one batch mixes rule bases and the identification takes for candidates.

Run: `python -m benchmarks --only fuzzy-engines` (part of `python -m benchmarks`).
"""

from __future__ import annotations

import time

import numpy as np

from benchmarks.config import FuzzyConfig
from benchmarks.results import Engine, Measure, Row, Section
from benchmarks.timing import best_time
from mvff.fuzzy import SugenoController, TNorm, load_rule_base, rule_base_names
from mvff.fuzzy.partition import Partition
from mvff.fuzzy.stack import RuleBaseStack
from mvff.fuzzy.sugeno import sequential_weighted_average

BLOCK = 1 << 14



def _corner_average(groups, table, both, n: int) -> np.ndarray:
    """The Sugeno weighted average over every corner rule: per input a list of (table offset,
    membership) pairs, combined pairwise by the t-norm `both` (offsets add, strengths combine)."""
    while len(groups) > 1:
        merged = [[(oa + ob, both(sa, sb)) for oa, sa in a for ob, sb in b]
                  for a, b in zip(groups[0::2], groups[1::2])]
        groups = merged + ([groups[-1]] if len(groups) % 2 else [])
    num = np.zeros(n)
    den = np.zeros(n)
    for offset, strength in groups[0]:
        num += strength * table[offset]
        den += strength
    return num / den

def previous_engine(controller: SugenoController, xs: list[np.ndarray]) -> np.ndarray:
    """The former two-term fast path (Ruspini partitions only)."""
    out = np.empty(xs[0].size)
    strides = np.array(controller.consequents.strides) // controller.consequents.itemsize
    table = controller.consequents.reshape(-1)
    both = np.minimum if controller.t_norm is TNorm.MIN else np.multiply
    for start in range(0, out.size, BLOCK):
        stop = min(start + BLOCK, out.size)
        groups = []
        for part, x, size, stride in zip(controller.inputs, xs, controller.consequents.shape, strides):
            b = np.array([v for core in part.cores for v in core])
            x = np.clip(x[start:stop], b[0], b[-1])
            seg = np.clip(np.searchsorted(b, x, side="right") - 1, 0, b.size - 2)
            on_ramp = (seg % 2) == 1
            lo = seg // 2
            w = np.where(on_ramp, (x - b[seg]) / np.where(on_ramp, b[seg + 1] - b[seg], 1.0), 0.0)
            groups.append([(lo * stride, 1.0 - w), (np.minimum(lo + 1, size - 1) * stride, w)])
        out[start:stop] = _corner_average(groups, table, both, stop - start)
    return out


def _window_v1(part: Partition, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The first windowed engine's memberships: (batch, max_firing), four parameter gathers."""
    x = np.clip(x, *part.domain)
    a, rise, d, fall, last = part._fast
    first = np.minimum(np.searchsorted(last, x, side="left"), len(part.terms) - part.max_firing)
    cols = first[:, None] + np.arange(part.max_firing)
    xc = x[:, None]
    mu = np.minimum((xc - a.take(cols)) * rise.take(cols), (d.take(cols) - xc) * fall.take(cols))
    return first, np.clip(mu, 0.0, 1.0, out=mu)


def windowed_v1_engine(controller: SugenoController, xs: list[np.ndarray]) -> np.ndarray:
    """The first windowed engine (one pass and one table gather per corner rule)."""
    out = np.empty(xs[0].size)
    strides = np.array(controller.consequents.strides) // controller.consequents.itemsize
    table = controller.consequents.reshape(-1)
    both = np.minimum if controller.t_norm is TNorm.MIN else np.multiply
    for start in range(0, out.size, BLOCK):
        stop = min(start + BLOCK, out.size)
        groups = []
        for part, x, stride in zip(controller.inputs, xs, strides):
            first, mu = _window_v1(part, x[start:stop])
            groups.append([((first + j) * stride, mu[:, j]) for j in range(part.max_firing)])
        out[start:stop] = _corner_average(groups, table, both, stop - start)
    return out


def windowed_v2_engine(controller: SugenoController, xs: list[np.ndarray]) -> np.ndarray:
    """The second windowed engine: (corners, n) strengths per window position, row-by-row sums."""
    both = np.minimum if controller.t_norm is TNorm.MIN else np.multiply
    corners = controller._corners
    table, block = corners.table, corners.block

    def average(windows, consequents):
        while len(windows) > 1:
            merged = [both(a[:, None, :], b[None, :, :]).reshape(-1, a.shape[-1])
                      for a, b in zip(windows[0::2], windows[1::2])]
            windows = merged + ([windows[-1]] if len(windows) % 2 else [])
        return sequential_weighted_average(windows[0], consequents)

    out = np.empty(xs[0].size)
    for lo in range(0, out.size, 1 << 16):
        x = [p.clip(v[lo:lo + (1 << 16)]) for p, v in zip(controller.inputs, xs)]
        n = x[0].size
        starts = [p.window_start(v) for p, v in zip(controller.inputs, x)]
        position = sum(s * stride for s, stride in zip(starts, corners.position_strides)).astype(np.uint16)
        if n < 256 * table.shape[1]:
            out[lo:lo + n] = np.concatenate([average(
                [p.window_memberships(v[c], s[c]) for p, v, s in zip(controller.inputs, x, starts)],
                np.take(table, position[c], axis=1)) for c in (slice(i, i + block) for i in range(0, n, block))])
            continue
        order = np.argsort(position, kind="stable")
        position, x = position[order], [v[order] for v in x]
        bounds = [0, *(np.flatnonzero(np.diff(position)) + 1).tolist(), n]
        part_out = np.empty(n)
        for a, b in zip(bounds[:-1], bounds[1:]):
            p = int(position[a])
            for i in range(a, b, block):
                j = min(i + block, b)
                part_out[i:j] = average([q.rows(v[i:j], s, s + q.max_firing) for q, v, s
                                         in zip(controller.inputs, x, corners.starts[p])], table[:, p, None])
        out[lo:lo + n][order] = part_out
    return out


def wide_overlap(part: Partition) -> Partition:
    """Term k of a Ruspini partition stretched from the core of term k-2 to that of k+2.

    Inside a core three terms fire, on a ramp four (partitions of four or more terms).
    """
    cores = part.cores
    traps = tuple((cores[k - 2][1] if k >= 2 else cores[0][0], lo, hi,
                   cores[k + 2][0] if k + 2 < len(cores) else cores[-1][1])
                  for k, (lo, hi) in enumerate(cores))
    return Partition(part.name, part.units, part.terms, traps)


def run_fuzzy_engines(cfg: FuzzyConfig) -> Section:
    rng = np.random.default_rng(cfg.seed)
    bases = [load_rule_base(n) for n in rule_base_names()]
    ruspini = next(b for b in bases if b.collision.inputs[0].is_ruspini and
                   all(p.is_ruspini for p in b.collision.inputs))
    n = max(cfg.batch_sizes)
    pool = [rng.uniform(*p.domain, n) for p in ruspini.collision.inputs]
    stack = RuleBaseStack.of(bases[:2]) if len(bases) > 1 else RuleBaseStack.of([ruspini, ruspini])
    rows_of = rng.integers(0, len(stack.members), n)
    controllers = {b.name: b.collision for b in bases}
    controllers["overlap-4"] = SugenoController(tuple(wide_overlap(p) for p in ruspini.collision.inputs),
                                                ruspini.collision.consequents, ruspini.collision.t_norm)
    rows, details, facts = [], [], {}
    started = time.perf_counter()
    ruspini.collision.evaluate(*[x[:1] for x in pool])
    first_call_s = time.perf_counter() - started
    details.append(f"compiled engine, first call in this process (compile, or load from numba's cache): "
                   f"{first_call_s:.2f} s")
    facts["engines.compiled_first_call_s"] = first_call_s
    for size in cfg.batch_sizes:
        xs = [x[:size] for x in pool]
        measures: dict[str, Measure] = {}

        def rate(fn) -> Measure:
            t = best_time(fn, cfg.repeat_s, cfg.repeats)
            return Measure(size / t.seconds_per_call, size * t.calls)

        measures["previous (2 terms), ruspini"] = rate(lambda: previous_engine(ruspini.collision, xs))
        for name, c in controllers.items():
            firing = "x".join(str(p.max_firing) for p in c.inputs)
            measures[f"windowed v1, {name} ({firing} terms)"] = rate(lambda c=c: windowed_v1_engine(c, xs))
            measures[f"windowed v2, {name} ({firing} terms)"] = rate(lambda c=c: windowed_v2_engine(c, xs))
            measures[f"windowed, {name} ({firing} terms)"] = rate(lambda c=c: c.evaluate_windowed(*xs))
            measures[f"compiled, {name} ({firing} terms)"] = rate(lambda c=c: c.evaluate(*xs))
        if size <= 100_000:
            measures[f"stacked, {len(stack.members)} rule bases"] = rate(
                lambda: stack.psi_ca_deg(*xs, rows_of[:size]))
        ref = measures["previous (2 terms), ruspini"].value
        for name, m in measures.items():
            facts[f"engines.{size}.{name}"] = m.value
        details.append(f"batch {size:,}: " + "; ".join(
            f"{name} {m.value / 1e6:.2f} M evals/s ({m.value / ref:.2f}x previous)" for name, m in measures.items()))
        for name, c in controllers.items():
            firing = "x".join(str(p.max_firing) for p in c.inputs)
            now = measures[f"compiled, {name} ({firing} terms)"]
            numpy_now = measures[f"windowed, {name} ({firing} terms)"]
            v1, v2 = (measures[f"windowed {v}, {name} ({firing} terms)"] for v in ("v1", "v2"))
            rows.append(Row(f"fuzzy engine: collision avoidance, {name} ({firing} terms firing)", size, "evals/s",
                            {Engine.MVFF: now}, f"{now.value / numpy_now.value:.2f}x the numpy engine "
                            f"(windowed, {numpy_now.value:,.0f} evals/s); "
                            f"{now.value / v2.value:.2f}x windowed v2; {now.value / v1.value:.2f}x windowed v1; "
                            f"{now.value / ref:.2f}x the previous 2-term engine on ruspini"))
    sample = [x[:10_000] for x in pool]
    agree = float(np.abs(previous_engine(ruspini.collision, sample) - ruspini.collision.evaluate(*sample)).max())
    details.append(f"previous vs windowed engine on the Ruspini rule base: max |difference| {agree:.1e} deg "
                   "on 10,000 random inputs")
    facts["engines.previous_vs_windowed_max_abs"] = agree
    for name, c in controllers.items():
        v1 = float(np.abs(windowed_v1_engine(c, sample) - c.evaluate(*sample)).max())
        big = [x[:200_000] for x in pool]
        windowed = c.evaluate_windowed(*big)
        v2_same = bool(np.array_equal(windowed_v2_engine(c, big), windowed))
        compiled_same = bool(np.array_equal(c.evaluate(*big), windowed))
        details.append(f"windowed v2 vs windowed on {name}: bit-identical on 200,000 random inputs: {v2_same}; "
                       f"compiled vs windowed: {compiled_same}")
        facts[f"engines.{name}.v2_vs_windowed_identical"] = float(v2_same)
        facts[f"engines.{name}.compiled_vs_windowed_identical"] = float(compiled_same)
        dense = float(np.abs(c.evaluate_dense(*sample) - c.evaluate(*sample)).max())
        details.append(f"windowed v1 vs windowed on {name}: max |difference| {v1:.1e} deg; against every rule "
                       f"fired densely {dense:.1e} deg (10,000 random inputs)")
        facts[f"engines.{name}.v1_vs_windowed_max_abs"] = v1
        facts[f"engines.{name}.dense_vs_windowed_max_abs"] = dense
    return Section("fuzzy-engines", tuple(rows), tuple(details), facts)


if __name__ == "__main__":
    for line in run_fuzzy_engines(FuzzyConfig()).details:
        print(line)
