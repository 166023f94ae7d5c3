"""A stand-in campaign runner with the call shape benchmarks.campaign documents (for the smoke test)."""

from pathlib import Path


def run(encounters: int, workers: int, out_dir: Path, navigators: tuple[str, ...]) -> int:
    (out_dir / "marker").write_text(f"{encounters} {workers}")
    return encounters * len(navigators)
