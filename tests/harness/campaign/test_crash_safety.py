"""Crash safety: a campaign killed at its critical moments, then rerun, loses nothing and doubles
nothing; no temporaries survive; two campaigns into one directory store each run once; killing
the campaign's process ends its workers."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from harness.cli import main
from harness.storage import query

pytestmark = pytest.mark.slow  # slow tier: campaigns killed and rerun in child processes

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
ARGS = ["--count", "3", "--navigator", "track-keeping", "--workers", "1", "--seed", "3"]


def _proc(out: Path, moment: str, *extra: str) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(HERE)]))
    return subprocess.Popen([sys.executable, str(HERE / "crash_proc.py"), str(out), moment, *ARGS, *extra],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def _raw_rows(out: Path, table: str, columns: list[str]) -> list[tuple]:
    rows = []
    for path in (out / "dataset" / table).rglob("*.parquet"):
        if not path.name.startswith((".", "_")):
            t = pq.read_table(path, columns=columns)
            rows.extend(zip(*(t.column(c).to_pylist() for c in columns)))
    return rows


def _check_complete(out: Path) -> None:
    runs = _raw_rows(out, "runs", ["run_id"])
    steps = _raw_rows(out, "steps", ["run_id", "step"])
    targets = _raw_rows(out, "target_steps", ["run_id", "target_id", "step"])
    assert len(runs) == len(set(runs)) == 3, "every run stored exactly once (raw runs table)"
    assert len(steps) == len(set(steps)) and {r for r, _ in steps} == {r for (r,) in runs}
    assert len(targets) == len(set(targets))
    temporaries = [p for p in out.rglob("*") if ".tmp-" in p.name]
    assert temporaries == []
    stored = query(out / "dataset", "SELECT run_id, collision FROM runs")
    recorded = {p.stem for p in (out / "mcap").rglob("*.mcap")}
    assert set(stored.loc[stored["collision"].astype(bool), "run_id"]) <= recorded
    for path in (out / "mcap").rglob("*.mcap"):
        assert path.read_bytes()[:8] == b"\x89MCAP0\r\n" and path.stat().st_size > 1000


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("ref")
    assert main(["campaign", "--out", str(out), *ARGS]) == 1
    return query(out / "dataset", "SELECT * EXCLUDE (part_id) FROM runs ORDER BY run_id"), \
        sorted(p.name for p in (out / "mcap").rglob("*.mcap"))


@pytest.mark.parametrize("moment", ["before-runs", "mid-mcap", "before-mcap"])
def test_killed_at_a_critical_moment_then_rerun_loses_and_doubles_nothing(tmp_path, moment, reference, capsys):
    proc = _proc(tmp_path, moment)
    assert proc.wait(timeout=120) == -signal.SIGKILL, proc.stderr.read().decode()[-2000:]
    if moment == "mid-mcap":
        assert [p for p in tmp_path.rglob("*") if ".tmp-" in p.name], "the kill should leave a temporary"
    assert main(["campaign", "--out", str(tmp_path), *ARGS]) == 1
    capsys.readouterr()
    _check_complete(tmp_path)
    runs, mcaps = reference
    again = query(tmp_path / "dataset", "SELECT * EXCLUDE (part_id) FROM runs ORDER BY run_id")
    assert again.drop(columns=["code_version"], errors="ignore").equals(runs.drop(columns=["code_version"], errors="ignore"))
    assert sorted(p.name for p in (tmp_path / "mcap").rglob("*.mcap")) == mcaps


def test_two_campaigns_into_one_directory_store_each_run_once(tmp_path, reference):
    a, b = _proc(tmp_path, "none"), _proc(tmp_path, "none")
    assert a.wait(timeout=120) == 1 and b.wait(timeout=120) == 1
    _check_complete(tmp_path)


def _children(pid: int) -> list[int]:
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = (Path("/proc") / str(pid) / "stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")
def test_killing_the_campaign_process_ends_its_workers(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-m", "harness.cli", "campaign", "--count", "200", "--batch-size", "10",
                             "--workers", "2", "--navigator", "mvff", "--mcap", "none", "--out", str(tmp_path)],
                            env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    workers: list[int] = []
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.2)
        workers = [c for c in _children(proc.pid) if "spawn" in (Path("/proc") / str(c) / "cmdline").read_bytes().decode(errors="replace")]
    assert workers, "the campaign never started its workers"
    # Kill once the workers are working (a unit committed), not while they still import.
    while time.monotonic() < deadline and not list((tmp_path / "dataset" / "runs").rglob("*.parquet")):
        time.sleep(0.2)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers), "workers outlived the campaign"
