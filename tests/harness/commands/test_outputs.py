"""Output-side errors: checked before simulating where possible, clear (exit 2) otherwise, and
never a replaced device node; `mvff query` is read-only and confined to its directory."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from harness.cli import EXIT_BAD_INPUT, main

ROOT = Path(__file__).resolve().parents[3]
FIG23 = str(ROOT / "scenarios" / "paper" / "paper-c-fig23.toml")
FIG24 = str(ROOT / "scenarios" / "paper" / "paper-c-fig24.toml")
SITUATION = str(ROOT / "tests" / "data" / "trafficgen" / "tg_head_on.json")


def _err(capsys) -> str:
    return capsys.readouterr().err


def test_import_to_dev_full_refuses_and_keeps_the_device(capsys):
    """Before: the device node was replaced by a regular file and "wrote /dev/full" printed."""
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full")
    assert main(["import", SITUATION, "-o", "/dev/full"]) == EXIT_BAD_INPUT
    assert "character device" in _err(capsys)
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


@pytest.mark.parametrize("target, words", [
    ("dir", "a directory"),
    ("missing/s.toml", "does not exist"),
])
def test_import_to_a_directory_or_missing_parent_is_exit_2(tmp_path, capsys, target, words):
    (tmp_path / "dir").mkdir()
    assert main(["import", SITUATION, "-o", str(tmp_path / target)]) == EXIT_BAD_INPUT
    assert words in _err(capsys)


@pytest.mark.parametrize("command", [["run", FIG23], ["campaign", "--count", "1", "--workers", "1"]])
def test_out_naming_a_regular_file_fails_before_simulating(tmp_path, capsys, monkeypatch, command):
    import harness.pipeline as pipeline

    def must_not_run(*a, **k):
        raise AssertionError("simulated before checking the destination")
    monkeypatch.setattr(pipeline, "simulate", must_not_run)
    out = tmp_path / "file"
    out.write_text("x")
    assert main([*command, "--out", str(out)]) == EXIT_BAD_INPUT
    assert "an existing regular file" in _err(capsys)


def test_full_disk_while_recording_is_a_clear_error(tmp_path, capsys, monkeypatch):
    """Before: "FoxgloveError: MCAP error" traceback after the whole simulation."""
    import harness.storage.mcap_writer as writer

    def full(tmp, *a, **k):
        Path(tmp).write_bytes(b"partial")
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(writer, "_write", full)
    assert main(["run", FIG23, "--navigator", "track-keeping", "--out", str(tmp_path)]) == EXIT_BAD_INPUT
    err = _err(capsys)
    assert "no space left on device" in err and ".mcap" in err and "Traceback" not in err
    assert not [p for p in tmp_path.rglob("*.tmp-*")]


def test_written_files_have_normal_permissions(tmp_path, capsys):
    """Before: `mvff import` wrote 0600 (mkstemp); now 0644 subject to the umask."""
    old = os.umask(0o022)
    try:
        assert main(["import", SITUATION, "-o", str(tmp_path / "s.toml")]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat(tmp_path / "s.toml").st_mode) == 0o644


# --- query --------------------------------------------------------------------------------------


def test_query_on_a_missing_directory_is_exit_2(tmp_path, capsys):
    assert main(["query", str(tmp_path / "nothere"), "SELECT count(*) FROM runs"]) == EXIT_BAD_INPUT
    assert "no such directory" in _err(capsys)


@pytest.fixture(scope="module")
def stored(tmp_path_factory):
    base = tmp_path_factory.mktemp("q")
    assert main(["run", FIG23, "--out", str(base / "star*"), "--mcap", "none"]) in (0, 1)
    assert main(["run", FIG24, "--out", str(base / "starX"), "--mcap", "none"]) in (0, 1)
    return base


def test_query_escapes_glob_characters_in_the_directory(stored, capsys):
    assert main(["query", str(stored / "star*"), "SELECT count(*) AS n FROM runs", "--csv"]) == 0
    assert capsys.readouterr().out.split() == ["n", "1"]


@pytest.mark.parametrize("sql, words", [
    ("SELECT * FROM read_text('/etc/hostname')", "Permission Error"),
    ("COPY (SELECT 1) TO 'out.csv'", "read-only query"),
    ("ATTACH 'x.db'", "read-only query"),
    ("SET enable_external_access = true", "read-only query"),
])
def test_query_is_read_only_and_confined(stored, capsys, tmp_path, sql, words, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["query", str(stored / "star*"), sql]) == EXIT_BAD_INPUT
    assert words in _err(capsys)
    assert list(tmp_path.iterdir()) == []


def test_query_errors_print_as_text_not_a_repr(stored, capsys):
    assert main(["query", str(stored / "star*"), "SELECT nope FROM runs"]) == EXIT_BAD_INPUT
    err = _err(capsys)
    assert "Binder Error" in err and "\\n" not in err
