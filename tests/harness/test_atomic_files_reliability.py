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


def test_a_full_disk_under_the_recording_writer_is_one_clear_line(tmp_path, capsys, monkeypatch):
    """The recordings' container (harness.storage.mcap_container) writing onto /dev/full: the
    kernel's ENOSPC is one line naming the file. (Under the SDK's writer this was 1,568 lines of
    `error logging message: McapError(...)`, then `attempted another write after a write method
    failed`.)"""
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full")
    import builtins

    from harness.storage import mcap_container

    def onto_a_full_disk(path, mode="r", *args, **kw):
        return builtins.open("/dev/full", "wb") if mode == "xb" else builtins.open(path, mode, *args, **kw)
    monkeypatch.setattr(mcap_container, "open", onto_a_full_disk, raising=False)
    code = main(["run", FIG23, "--navigator", "track-keeping", "--out", str(tmp_path), "--mcap", "all"])
    err = capsys.readouterr().err
    assert code == EXIT_BAD_INPUT
    assert "no space left on device" in err and ".mcap" in err and len(err.splitlines()) < 5
    assert not list(tmp_path.rglob("*.mcap"))


def test_a_full_disk_under_the_mcap_sdk_is_one_clear_error(tmp_path, monkeypatch):
    """The reference writer (format 2) still writes with the SDK: onto /dev/full its first
    logged error gives the cause ("no space left on device"), not 1,568 lines of
    `error logging message: McapError(...)`."""
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full")
    import foxglove

    from harness.campaign import CampaignConfig
    from harness.campaign.runner import unit_scenarios
    from harness.pipeline import HarnessContext, evaluate_batch
    from harness.storage.mcap_writer import write_run_mcap
    from mvff.errors import InputError

    config = CampaignConfig(count=1, seed=21, navigators=("track-keeping",), batch_size=1)
    res = evaluate_batch(unit_scenarios(config, config.units()[0]), HarnessContext.default())
    real = foxglove.open_mcap

    def onto_a_full_disk(path, **kw):
        return real("/dev/full", **{**kw, "allow_overwrite": True})
    monkeypatch.setattr(foxglove, "open_mcap", onto_a_full_disk)
    with pytest.raises(InputError, match="no space left on device"):
        write_run_mcap(tmp_path / "r.mcap", res.trajectory, 0, tcpa_min=res.cpa.tcpa_min[0],
                       dcpa_nm=res.cpa.dcpa_nm[0], reference=True)
