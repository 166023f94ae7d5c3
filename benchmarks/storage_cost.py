"""Storage cost of a campaign, measured side by side in one run (issue: storage < 20 % of time).

The same campaign (mvff navigator, one in-process worker, seed 0) runs three times: without
storage, with the Parquet dataset only (`--mcap none`), and with the default MCAP selection.
Printed: CPU and wall seconds, the overhead against the run without storage, runs written per
second of storage time, and bytes of Parquet per run-step. Run:

    python -m benchmarks.storage_cost [--count 1000]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from harness.campaign import CampaignConfig, run_campaign
from harness.storage import query


def _timed(config: CampaignConfig) -> tuple[float, float, object]:
    wall, cpu = time.perf_counter(), time.process_time()
    result = run_campaign(config)
    return time.perf_counter() - wall, time.process_time() - cpu, result


def _size_bytes(root: Path) -> int:
    return sum(f.stat().st_size for f in root.rglob("*.parquet"))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--count", type=int, default=1000, help="encounters (default 1000)")
    args = parser.parse_args(argv)
    base = dict(count=args.count, navigators=("mvff",), workers=1)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        wall0, cpu0, _ = _timed(CampaignConfig(**base))
        rows.append(("no storage", wall0, cpu0, None))
        out1 = Path(tmp) / "parquet"
        wall1, cpu1, res1 = _timed(CampaignConfig(**base, out=out1, mcap="none"))
        rows.append(("Parquet (--mcap none)", wall1, cpu1, res1))
        out2 = Path(tmp) / "default"
        wall2, cpu2, res2 = _timed(CampaignConfig(**base, out=out2))
        rows.append((f"Parquet + MCAP ({res2.mcap_files} recordings)", wall2, cpu2, res2))
        counts = query(out1 / "dataset", "select (select count(*) from runs) as runs, "
                       "(select count(*) from steps) as steps, (select count(*) from target_steps) as tsteps")
        run_steps = int(counts["steps"][0])
        parquet_bytes = _size_bytes(out1 / "dataset")
    print(f"campaign: {args.count} encounters, mvff, 1 worker (CPU seconds are this process's)")
    print("| configuration | wall s | CPU s | CPU overhead vs no storage |")
    print("|---|---:|---:|---:|")
    for name, wall, cpu, _ in rows:
        print(f"| {name} | {wall:.2f} | {cpu:.2f} | {100.0 * (cpu - cpu0) / cpu0:+.1f} % |")
    storage_cpu = max(cpu1 - cpu0, 1e-9)
    print(f"\nParquet: {args.count / storage_cpu:.0f} runs written per CPU second of storage; "
          f"{parquet_bytes / run_steps:.1f} bytes per run-step ({parquet_bytes / 2**20:.1f} MiB for "
          f"{run_steps} steps and {int(counts['tsteps'][0])} target steps)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
