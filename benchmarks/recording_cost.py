"""The cost of one MCAP recording, today's writer and the encoded one side by side (issue 23).

The same runs (one generated batch of mvff runs, the campaigns' kinds) are recorded in turn by:

- `today`: the reference writer (`write_run_mcap(reference=True)`: Foxglove message objects built
  step by step on the SDK's typed channels) with the installed-version lookups uncached before
  every recording and the SDK's default writer options, which is the writer as it was before
  this change;
- `reference`: the same writer with those lookups cached (what the reference costs now);
- `encoded`: `write_run_mcap` (harness.storage.pbwire: every per-step message encoded for all
  steps at once).

The writers alternate run by run so the machine's load falls on all of them alike. Every
`encoded` recording is checked against its `reference` twin before timing counts: same
channels, schemas, message bytes and log times, metadata and attachments. Printed: CPU and wall
milliseconds per recording, file size, and the ratios. Run:

    python -m benchmarks.recording_cost [--count 70] [--rounds 2]
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

WRITERS = ("today", "reference", "encoded")


def _content(path: Path):
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        reader = make_reader(fh)
        messages = [(c.topic, s.name if s else None, m.log_time, m.data)
                    for s, c, m in reader.iter_messages(log_time_order=False)]
        return messages, [(r.name, r.metadata) for r in reader.iter_metadata()], \
            [(a.name, a.data) for a in reader.iter_attachments()]


def _sdk_default_options():
    """The writer options of the recordings before this change: the SDK's defaults (1 MiB chunks,
    compression on the SDK's threads)."""
    from foxglove.mcap import MCAPWriteOptions

    return MCAPWriteOptions()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--count", type=int, default=70, help="generated encounters recorded (default 70)")
    parser.add_argument("--rounds", type=int, default=2, help="times each run is recorded by each writer")
    parser.add_argument("--seed", type=int, default=21)
    args = parser.parse_args(argv)

    from harness.campaign import CampaignConfig
    from harness.campaign.runner import unit_scenarios
    from harness.pipeline import HarnessContext, evaluate_batch
    from harness.storage import mcap_writer, schema
    from harness.storage.record import RecordingInputs, write_recording

    config = CampaignConfig(count=args.count, seed=args.seed, navigators=("mvff",), batch_size=args.count)
    result = evaluate_batch(unit_scenarios(config, config.units()[0]), HarnessContext.default())
    rows = result.run_rows()
    n = result.trajectory.n_scenarios
    steps = int(result.trajectory.active()[:n].sum())
    cpu = {w: 0.0 for w in WRITERS}
    wall = {w: 0.0 for w in WRITERS}
    size = {w: 0 for w in WRITERS}
    identical = 0

    def write(path: Path, i: int, writer: str) -> None:
        stored = {**rows[i], "passed": result.passed[i]}
        inputs = RecordingInputs.of_batch(result, i)
        original, options = mcap_writer.write_run_mcap, mcap_writer.writer_options
        if writer == "today":
            schema._versions.cache_clear()
            mcap_writer._dist_version.cache_clear()
            mcap_writer.writer_options = _sdk_default_options
        if writer != "encoded":   # write_recording's own call, with reference=True
            mcap_writer.write_run_mcap = lambda *a, **k: original(*a, **k, reference=True)
        try:
            write_recording(path, inputs, stored)
        finally:
            mcap_writer.write_run_mcap, mcap_writer.writer_options = original, options

    with tempfile.TemporaryDirectory() as tmp:
        for rnd in range(args.rounds):
            for i in range(n):
                paths = {}
                for writer in (WRITERS if (i + rnd) % 2 == 0 else WRITERS[::-1]):
                    path = paths[writer] = Path(tmp) / f"{writer}-{rnd}-{i}.mcap"
                    w0, c0 = time.perf_counter(), time.process_time()
                    write(path, i, writer)
                    cpu[writer] += time.process_time() - c0
                    wall[writer] += time.perf_counter() - w0
                    size[writer] += path.stat().st_size
                if _content(paths["encoded"]) != _content(paths["reference"]):
                    raise SystemExit(f"run {i}: the encoded recording differs from the reference")
                identical += 1
                for path in paths.values():
                    path.unlink()
    k = n * args.rounds
    print(f"recordings of {n} generated mvff runs ({steps} active steps, {steps / n:.0f} per run), each written "
          f"{args.rounds} time(s) by each writer, alternating; load average {os.getloadavg()[0]:.1f} at the end")
    print(f"encoded vs reference: {identical} of {k} recordings with identical messages, metadata and attachments")
    print("| writer | CPU ms per recording | wall ms per recording | KiB per recording | today / this (CPU) |")
    print("|---|---:|---:|---:|---:|")
    for w in WRITERS:
        print(f"| {w} | {cpu[w] / k * 1e3:.1f} | {wall[w] / k * 1e3:.1f} | {size[w] / k / 1024:.0f} | "
              f"{cpu['today'] / cpu[w]:.2f}x |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
