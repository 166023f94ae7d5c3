"""A writer process for the concurrency test: waits for a start file, then writes batches."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from harness.storage import RunColumns, RunDataset

from storage_fakes import fake_encounters, fake_run_rows, fake_target_extra, fake_trajectory


def main(root: str, campaign: str, n_batches: int, go_file: str) -> None:
    deadline = time.monotonic() + 30.0
    while not Path(go_file).exists():
        if time.monotonic() > deadline:
            raise SystemExit("start file never appeared")
        time.sleep(0.005)
    columns = RunColumns.from_rows(fake_run_rows(fake_trajectory(2)))
    ds = RunDataset(root, run_columns=columns)
    for b in range(n_batches):
        traj = fake_trajectory(4, first=4 * b)
        per_run, _ = fake_encounters(traj)
        ds.write_batch(traj, fake_run_rows(traj, campaign_tag=campaign), campaign=campaign,
                       encounter_by_run=per_run, target_rows_extra=fake_target_extra(traj),
                       part_name=f"batch-{b:03d}")


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4])
