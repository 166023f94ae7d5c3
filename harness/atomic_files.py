"""The one way mvff writes a file: atomically, durably, as a normal file, never over a non-file.

Policy (every writer: Parquet parts, MCAP recordings, reports, baselines, manifests, regressions,
imported scenarios):
- The content goes to a temporary name in the destination's directory
  (`.<name>.tmp-<pid>-<random>`), is flushed and fsynced, and is renamed over the destination
  with os.replace; the directory is fsynced after. A reader sees the old file or the whole new
  one, never part of one.
- Permissions are those of a normal file: 0644 subject to the umask (not mkstemp's 0600).
- Only a regular file (or nothing) is replaced. A directory, a device such as /dev/full, a FIFO
  or a symlink at the destination is refused before anything is written.
- Failures (read-only directory, full disk, a destination of the wrong kind) are InputErrors
  naming the file, which the CLI reports with exit code 2, and leave no temporary behind.
- A process killed mid-write leaves its temporary; `remove_stale_temporaries` deletes those whose
  writer process is gone (the pid in the name), never a live writer's, so two campaigns may share
  a directory.
"""

from __future__ import annotations

import errno
import json
import os
import re
import stat
from collections.abc import Callable
from pathlib import Path
from typing import Any, BinaryIO

from mvff.errors import InputError, Verbatim

__all__ = ["FILE_MODE", "TEMP_RE", "atomic_write", "atomic_write_via_path", "check_destination", "file_mode",
           "fsync_dirs", "output_error", "remove_stale_temporaries", "write_bytes_atomic", "write_json_atomic",
           "write_text_atomic"]

FILE_MODE = 0o644
TEMP_RE = re.compile(r"^\.(?P<name>.+)\.tmp-(?P<pid>\d+)-[0-9a-f]{12}$")


def output_error(path: Path | str, exc: OSError | str) -> InputError:
    """An output that cannot be written, as an InputError naming the file and the reason."""
    if isinstance(exc, OSError):
        reason = exc.strerror or str(exc)
        if exc.errno == errno.ENOSPC:
            reason = "no space left on device"
    else:
        reason = exc
    return InputError(str(path), "<output>", "a writable destination", reason)


def check_destination(path: Path | str, *, make_parents: bool = True) -> Path:
    """Refuse a destination that exists and is not a regular file, or whose directory cannot be
    made (or, with make_parents False, does not exist) or written; return it as a Path. Call
    before long work to fail early."""
    path = Path(path)
    try:
        info = os.lstat(path)
    except FileNotFoundError:
        info = None
    except OSError as exc:
        raise output_error(path, exc) from None
    if info is not None and not stat.S_ISREG(info.st_mode):
        raise InputError(str(path), "<output>", "a regular file to write (or a new name)", _kind(info.st_mode))
    parent = path.parent
    if not make_parents and not parent.exists():
        raise InputError(str(path), "<output>", "a file in an existing directory",
                         f"directory {parent} does not exist")
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise output_error(parent, exc) from None
    if not parent.is_dir():
        raise InputError(str(parent), "<output>", "a directory to write into", "not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise output_error(parent, "permission denied (directory not writable)")
    return path


def check_output_dir(directory: Path | str) -> Path:
    """Refuse an output directory that is a file, or that could not be made or written (checked
    on its nearest existing ancestor); creates nothing, so bad input still leaves no trace."""
    directory = Path(directory)
    if directory.exists() and not directory.is_dir():
        raise InputError(str(directory), "<output>", "a directory (or a new name) for the output",
                         Verbatim(_existing_kind(directory)))
    existing = directory
    while not existing.exists():
        if existing.parent == existing:
            break
        existing = existing.parent
    if not existing.is_dir():
        raise InputError(str(directory), "<output>", "a directory path (every parent a directory)",
                         f"{existing} is a file")
    if not os.access(existing, os.W_OK | os.X_OK):
        raise output_error(existing, "permission denied (directory not writable)")
    return directory


def _existing_kind(path: Path) -> str:
    """What an existing non-directory is, in words: 'an existing regular file', 'a character
    device' (/dev/full is not a file to describe as one)."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return "an existing file"
    return "an existing regular file" if stat.S_ISREG(mode) else f"{_kind(mode)} ({path})"


def _kind(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISCHR, "a character device"),
                       (stat.S_ISBLK, "a block device"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISLNK, "a symbolic link"), (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def _temp_name(path: Path) -> Path:
    return path.with_name(f".{path.name}.tmp-{os.getpid()}-{os.urandom(6).hex()}")


def _fsync_dir(directory: Path) -> None:
    # Makes the rename itself durable; not possible on every platform, harmless to skip there.
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def file_mode() -> int:
    """The mode of a file written here: FILE_MODE under the process's umask, read now (a
    writer of many files reads it once)."""
    return FILE_MODE & ~_umask()


def fsync_dirs(directories) -> None:
    """Make the renames into these directories durable (once each), for writers that commit
    many files with sync_dir=False."""
    for directory in dict.fromkeys(Path(d) for d in directories):
        _fsync_dir(directory)


def _umask() -> int:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def replace_durably(src: Path, dst: Path) -> None:
    """os.replace of a complete file over dst, the directory fsynced after (as a commit here)."""
    os.replace(src, dst)
    _fsync_dir(Path(dst).parent)


def _commit(tmp: Path, path: Path, sync_dir: bool = True) -> None:
    # The destination is checked again just before the rename: it may have appeared meanwhile.
    check_destination(path)
    os.replace(tmp, path)
    if sync_dir:
        _fsync_dir(path.parent)


def atomic_write(path: Path | str, write: Callable[[BinaryIO], None], *, make_parents: bool = True) -> Path:
    """Call write(binary file object) on a temporary beside `path`, then commit it (see module)."""
    path = check_destination(path, make_parents=make_parents)
    tmp = _temp_name(path)
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), FILE_MODE)
        with os.fdopen(fd, "wb") as fh:
            write(fh)
            fh.flush()
            os.fsync(fh.fileno())
        _commit(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise output_error(path, exc) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def atomic_write_via_path(path: Path | str, write_to: Callable[[Path], None],
                          errors: tuple[type[BaseException], ...] = (), *, mode: int | None = None,
                          sync_dir: bool = True) -> Path:
    """For writers that open the file themselves: write_to(temporary path), then the same policy
    (normal permissions, fsync, rename). Exceptions of the types in `errors` are the writer's
    own I/O failures (e.g. the MCAP library's) and become InputErrors naming the file.

    A writer of many files may pass the mode (`file_mode()`, read once) and sync_dir=False, and
    then call `fsync_dirs` on their directories once all are committed."""
    path = check_destination(path)
    tmp = _temp_name(path)
    try:
        write_to(tmp)
        os.chmod(tmp, file_mode() if mode is None else mode)
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        _commit(tmp, path, sync_dir)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise output_error(path, exc) from None
    except errors as exc:
        tmp.unlink(missing_ok=True)
        raise output_error(path, f"{type(exc).__name__}: {exc}") from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return path


def write_bytes_atomic(path: Path | str, data: bytes, *, make_parents: bool = True) -> Path:
    return atomic_write(path, lambda fh: fh.write(data), make_parents=make_parents)


def write_text_atomic(path: Path | str, text: str, *, make_parents: bool = True) -> Path:
    return write_bytes_atomic(path, text.encode("utf-8"), make_parents=make_parents)


def write_json_atomic(path: Path | str, data: Any) -> Path:
    """Sorted keys, one item per line: stable and diff-friendly."""
    return write_text_atomic(path, json.dumps(data, indent=1, sort_keys=True, allow_nan=False) + "\n")


def _alive(pid: int, since: float | None = None) -> bool:
    """Whether the process `pid` that wrote a temporary (last modified at `since`, epoch
    seconds) may still be writing it. Where /proc exists, a zombie (a killed worker its parent
    has not reaped) is not alive, and neither is a process that started after the temporary
    was last written (the pid was reused); elsewhere any existing pid counts as alive."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    started = _proc_start(pid)
    if started is None:
        return True
    state, start_s = started
    if state in ("Z", "X"):
        return False
    return since is None or start_s is None or start_s <= since + 1.0


def _proc_start(pid: int) -> tuple[str, float | None] | None:
    """(state letter, start time in epoch seconds or None) from /proc, or None without it."""
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (OSError, IndexError):
        return None
    try:
        btime = next(int(line.split()[1]) for line in Path("/proc/stat").read_text().splitlines()
                     if line.startswith("btime "))
        return fields[0], btime + int(fields[19]) / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, StopIteration, IndexError):
        return fields[0], None


def remove_stale_temporaries(root: Path | str) -> list[Path]:
    """Delete the temporaries under `root` left by writers that no longer run; return them."""
    root = Path(root)
    removed: list[Path] = []
    if not root.is_dir():
        return removed
    for dirpath, _, filenames in os.walk(root):
        for name in filenames:
            m = TEMP_RE.match(name)
            p = Path(dirpath) / name
            try:
                since = p.stat().st_mtime
            except OSError:
                continue
            if m and not _alive(int(m["pid"]), since):
                try:
                    p.unlink()
                    removed.append(p)
                except FileNotFoundError:
                    pass
    return removed
