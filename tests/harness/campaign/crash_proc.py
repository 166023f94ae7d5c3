"""A campaign process that kills itself (SIGKILL: no cleanup runs) at a chosen moment.

    python crash_proc.py OUT MOMENT [campaign args...]

MOMENT: `before-runs` (steps parts written, runs part not), `mid-mcap` (runs committed, one
recording half written under its temporary name), `before-mcap` (runs committed, no recording
yet), `none` (run to the end).
"""

from __future__ import annotations

import os
import signal
import sys
from pathlib import Path


def _die() -> None:
    os.kill(os.getpid(), signal.SIGKILL)


def main(out: str, moment: str, *args: str) -> int:
    import harness.storage.dataset as dataset
    import harness.storage.mcap_writer as mcap_writer

    if moment == "before-runs":
        original = dataset.write_part

        def write_part(path: Path, table) -> None:
            if path.parts[-4] == "runs":
                _die()
            original(path, table)
        dataset.write_part = write_part
    elif moment == "mid-mcap":
        def _write(tmp, *a, **k) -> None:
            Path(tmp).write_bytes(b"\x89MCAP0\r\n partial")
            _die()
        mcap_writer._write = _write
    elif moment == "before-mcap":
        import harness.storage.record as record

        def write_recordings(*a, **k):     # every recording goes through it (store_batch, mvff record)
            _die()
        record.write_recordings = write_recordings
    from harness.cli import main as cli

    return cli(["campaign", "--out", out, *args])


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:]))
