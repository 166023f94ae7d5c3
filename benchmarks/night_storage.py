"""What nights store on disk, by part, and the year it projects to (issue 23: at most 20 MB per
night and navigator, at most 30 GB for a year of four navigators).

    python -m benchmarks.night_storage NIGHT_DIR [NIGHT_DIR ...]

The table of harness.experiments.night_storage (which also writes it into docs/lean_nightly.md
with --write), stamped with the commit, date and machine. It reads sizes only; it runs nothing.
"""

from __future__ import annotations

from harness.experiments.night_storage import main

if __name__ == "__main__":
    raise SystemExit(main())
