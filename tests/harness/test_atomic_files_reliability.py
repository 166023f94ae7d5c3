"""Issue 25 items 14 and 16: stale temporaries of dead (zombie) or replaced writers are removed,
and an output path that is a device is described as one."""

from __future__ import annotations

import os
import subprocess
import sys
import time
import uuid
from pathlib import Path

import pytest

from harness.atomic_files import remove_stale_temporaries
from harness.cli import EXIT_BAD_INPUT, main

ROOT = Path(__file__).resolve().parents[2]
FIG23 = str(ROOT / "scenarios" / "paper" / "paper-c-fig23.toml")
linux_only = pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="needs /proc")


def _temporary(directory: Path, pid: int) -> Path:
    path = directory / f".part.mcap.tmp-{pid}-{uuid.uuid4().hex[:12]}"
    path.write_bytes(b"partial")
    return path


@linux_only
def test_a_zombie_writers_temporary_is_removed(tmp_path):
    """Before: a killed worker not yet reaped (a zombie) looked alive, and its temporary stayed
    through the completing rerun."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    deadline = time.monotonic() + 30
    while Path(f"/proc/{child.pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z":
        assert time.monotonic() < deadline
        time.sleep(0.02)
    try:
        tmp = _temporary(tmp_path, child.pid)
        assert remove_stale_temporaries(tmp_path) == [tmp]
        assert not tmp.exists()
    finally:
        child.wait()


@linux_only
def test_a_reused_pid_does_not_keep_a_temporary(tmp_path):
    """A live process that started after the temporary was last written is not its writer."""
    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        old = _temporary(tmp_path, child.pid)
        past = time.time() - 3600
        os.utime(old, (past, past))
        fresh = _temporary(tmp_path, child.pid)
        assert remove_stale_temporaries(tmp_path) == [old]
        assert fresh.exists()          # its pid is alive and started before it: a live writer's
    finally:
        child.kill()
        child.wait()


def test_own_temporaries_stay(tmp_path):
    mine = _temporary(tmp_path, os.getpid())
    assert remove_stale_temporaries(tmp_path) == [] and mine.exists()


def test_out_on_a_device_says_what_it_is(capsys):
    """Before: `--out /dev/full` was described as "an existing file"."""
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full")
    assert main(["run", FIG23, "--out", "/dev/full"]) == EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "a character device" in err and "an existing file" not in err


def test_out_on_a_regular_file_says_so(tmp_path, capsys):
    target = tmp_path / "f"
    target.write_text("x")
    assert main(["run", FIG23, "--out", str(target)]) == EXIT_BAD_INPUT
    assert "an existing regular file" in capsys.readouterr().err


def test_a_full_disk_under_the_mcap_sdk_is_one_clear_line(tmp_path, capsys, monkeypatch):
    """Before: 1,568 lines of `error logging message: McapError(...)`, then `attempted another
    write after a write method failed`, instead of "no space left on device"."""
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full")
    import foxglove

    real = foxglove.open_mcap

    def onto_a_full_disk(path, **kw):
        return real("/dev/full", **{**kw, "allow_overwrite": True})
    monkeypatch.setattr(foxglove, "open_mcap", onto_a_full_disk)
    code = main(["run", FIG23, "--navigator", "track-keeping", "--out", str(tmp_path), "--mcap", "all"])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert "no space left on device" in err and ".mcap" in err
    assert "error logging message" not in err and len(err.splitlines()) < 5
