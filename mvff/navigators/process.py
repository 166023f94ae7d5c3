"""A navigator in another process: the lockstep JSON-lines protocol (mvff.navigators.protocol)
over a child's stdin and stdout.

Declare one by subclassing `ProcessNavigator` in a Python file, and name that class like any
plugin (`--navigator path/to/file.py:MyNavigator`):

    class MyNavigator(ProcessNavigator):
        name = "my-navigator"          # what the child must say it is in its hello reply
        version = "1.2"
        command = ("./my_navigator", "--quiet")
        timeout_s = 5.0                 # per reply

Why a subclass and not one registered `process` navigator with the command in its params: a
navigator's name and version are part of every run id and stored with every run, and they must
be known before any child is started (a campaign decides which runs exist from them). One
`process` name would file every external navigator under the same name, told apart only by a
hash of a command line. The subclass declares the identity; the child's hello must confirm it,
so a stale declaration is an error rather than a mislabelled run. Its `Params` are the child's
own parameters, validated here and passed on in `reset`.

Lifecycle: the child is started at the first `init_state` (the start of a batch), says hello,
gets a `reset` per batch and a `step` per guidance step; `close()` sends `shutdown`. The child
is killed (with its process group) whenever anything goes wrong, and when the navigator object
is closed, collected or the interpreter exits: it is never left behind. Every read has a
deadline, so nothing waits for ever. Failures raise `NavigatorProcessError` (an InputError:
exit 2), naming the navigator, the scenarios of the rows concerned, the message and what was
expected.

Determinism: what mvff sends is a function of the observations alone (floats written as their
shortest round-trip decimal), and the commands are a function of the replies alone.
"""

from __future__ import annotations

import collections
import json
import os
import queue
import signal
import subprocess
import sys
import threading
import weakref
from collections.abc import Mapping, Sequence
from enum import Enum
from typing import Any, ClassVar

import numpy as np
from pydantic import ValidationError

from mvff.version import __version__
from mvff.errors import (RULE_BROKEN, DuplicateKeyError, InputError, NonFiniteNumberError, Unshortened, echo,
                         strict_json_loads, validation_errors)
from mvff.navigators.api import Command, Navigator, Observation, StepResult
from mvff.navigators.protocol import (
    PROTOCOL_VERSION, REPLY_TO, CommandReply, Hello, HelloReply, MessageType, Ready, Reset, RunSpec, Shutdown,
    encode,
)
from mvff.navigators.modes import GuidanceMode
from mvff.units import compass_deg, kn_to_nm_per_min, nm_per_min_to_kn, wrap_pi

__all__ = ["FailureKind", "NavigatorProcessError", "ProcessNavigator"]

# A reply line longer than this is malformed (a runaway writer must not exhaust memory).
MAX_REPLY_BYTES = 16 * 1024 * 1024
# The tail of the child's stderr kept for error messages.
STDERR_TAIL_BYTES = 4000
# Scenario ids named in an error message; the rest are counted.
MAX_NAMED_SCENARIOS = 5


class FailureKind(str, Enum):
    """How a navigator process failed."""

    NOT_STARTED = "not-started"        # the command could not be executed
    CRASHED = "crashed"                # exited, or closed its stdout, before replying
    TIMED_OUT = "timed-out"            # no complete reply within the timeout
    MALFORMED = "malformed"            # a reply that is not valid JSON or breaks its schema
    OUT_OF_ORDER = "out-of-order"      # a valid message, but not the reply that was due
    MISMATCH = "mismatch"              # protocol version, name or version differ from mvff's
    REPORTED = "reported"              # the navigator replied with an error message


class NavigatorProcessError(InputError):
    """A navigator process failed (exit 2): which navigator and runs, the message it was
    answering, what was expected and what came. The child has been killed when this is raised."""

    def __init__(self, kind: FailureKind, navigator: str, scenario_ids: Sequence[str], message: str,
                 expected: str, got: object):
        self.kind = FailureKind(kind)
        self.navigator = navigator
        self.scenario_ids = tuple(scenario_ids)
        self.message = message
        super().__init__(f"navigator process {navigator!r} ({self.kind.value}; {_scenarios_text(self.scenario_ids)})",
                         message, expected, got)

    def __reduce__(self):  # picklable, so a campaign worker's failure reaches the parent intact
        return (type(self), (self.kind, self.navigator, self.scenario_ids, self.message, self.expected, self.got))


def _scenarios_text(ids: Sequence[str]) -> str:
    if not ids:
        return "no runs"
    named = ", ".join(ids[:MAX_NAMED_SCENARIOS])
    more = f" and {len(ids) - MAX_NAMED_SCENARIOS} more" if len(ids) > MAX_NAMED_SCENARIOS else ""
    return f"scenario{'s' if len(ids) > 1 else ''} {named}{more}"


class _Said:
    """A 'got' that prints as plain words (the child's own text is echoed by the caller)."""

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text


_EOF = object()


class _Child:
    """The running child: its pipes, a reader thread per output stream and a writer thread, so
    that neither a child that stops reading nor one that stops writing can block mvff."""

    def __init__(self, command: Sequence[str], env: Mapping[str, str] | None, cwd: str | None):
        posix = os.name == "posix"
        self.proc = subprocess.Popen(
            list(command), stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
            env=None if env is None else {**os.environ, **env}, cwd=cwd,
            # Its own process group, so a wrapper script's children are killed with it.
            start_new_session=posix, preexec_fn=_die_with_parent())
        self.lines: queue.Queue = queue.Queue()
        self.outbox: queue.Queue = queue.Queue()
        self.stderr_tail: collections.deque = collections.deque()
        self._stderr_bytes = 0
        self._lock = threading.Lock()
        self.closed = False
        self._threads = [threading.Thread(target=f, daemon=True) for f in (self._read, self._drain, self._write)]
        for t in self._threads:
            t.start()

    def _read(self) -> None:
        out = self.proc.stdout
        try:
            while True:
                line = out.readline(MAX_REPLY_BYTES + 1)
                if not line:
                    break
                self.lines.put(line)
                if len(line) > MAX_REPLY_BYTES:
                    break
        except (OSError, ValueError):
            pass
        self.lines.put(_EOF)

    def _drain(self) -> None:
        err = self.proc.stderr
        try:
            while chunk := err.read1(4096) if hasattr(err, "read1") else err.read(4096):
                with self._lock:
                    self.stderr_tail.append(chunk)
                    self._stderr_bytes += len(chunk)
                    while self._stderr_bytes - len(self.stderr_tail[0]) >= STDERR_TAIL_BYTES:
                        self._stderr_bytes -= len(self.stderr_tail.popleft())
        except (OSError, ValueError):
            pass

    def _write(self) -> None:
        stdin = self.proc.stdin
        while (data := self.outbox.get()) is not None:
            try:
                stdin.write(data)
                stdin.flush()
            except (OSError, ValueError):
                return  # the child is gone; the reader reports it

    def send(self, data: bytes) -> None:
        self.outbox.put(data)

    def receive(self, timeout_s: float) -> bytes | object | None:
        """The next line, _EOF when the child closed its stdout, None on timeout."""
        try:
            return self.lines.get(timeout=timeout_s)
        except queue.Empty:
            return None

    def stderr_text(self) -> str:
        with self._lock:
            raw = b"".join(self.stderr_tail)[-STDERR_TAIL_BYTES:]
        return raw.decode("utf-8", "replace").strip()

    def exit_code(self, wait_s: float) -> int | None:
        try:
            return self.proc.wait(timeout=wait_s)
        except subprocess.TimeoutExpired:
            return None

    def close(self, grace_s: float = 0.0) -> None:
        """Let the child exit within grace_s (after a shutdown), then kill it and its group."""
        if self.closed:
            return
        self.closed = True
        self.outbox.put(None)
        if grace_s > 0:
            # The writer sends what is queued (shutdown), then stdin is closed: a child that
            # reads to the end of its input exits now; one that does not is killed below.
            self._threads[2].join(timeout=grace_s)
            if not self._threads[2].is_alive():  # else blocked on a full pipe: the kill below ends it
                self._close_stream(self.proc.stdin)
            self.exit_code(grace_s)
        self._kill()
        for t in self._threads:
            t.join(timeout=1.0)
        # A thread still blocked on its pipe holds the stream's lock, and closing the stream
        # would wait for it for ever: that happens when a grandchild in a session of its own
        # (out of reach of the group kill) keeps the pipe open. Such a stream is left to the
        # daemon thread, which ends when the grandchild closes its end.
        for t, stream in zip(self._threads, (self.proc.stdout, self.proc.stderr, self.proc.stdin)):
            if not t.is_alive():
                self._close_stream(stream)

    @staticmethod
    def _close_stream(stream) -> None:
        try:
            stream.close()
        except (OSError, ValueError):
            pass

    def _kill(self) -> None:
        proc = self.proc
        if os.name == "posix":
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # the group outlives a child that exited
            except (ProcessLookupError, PermissionError):
                pass
        if proc.poll() is None:
            proc.kill()
        proc.wait()


def _die_with_parent():
    """A preexec_fn that has the kernel SIGKILL the child when mvff dies, even by SIGKILL
    (Linux prctl PR_SET_PDEATHSIG; elsewhere None: there only a live mvff kills its children).
    It covers the child itself, not the processes it starts, which the group kill reaches
    while mvff lives."""
    if not sys.platform.startswith("linux"):
        return None
    import ctypes

    try:
        prctl = ctypes.CDLL(None, use_errno=True).prctl  # looked up before the fork
    except (OSError, AttributeError):
        return None
    parent = os.getpid()
    pr_set_pdeathsig = 1

    def preexec() -> None:
        prctl(pr_set_pdeathsig, int(signal.SIGKILL))
        if os.getppid() != parent:  # mvff died before the prctl took effect
            os._exit(1)

    return preexec


def _shut_down(child: _Child, grace_s: float) -> None:
    """The end of a child that did nothing wrong: `shutdown`, then closed within grace_s."""
    if not child.closed:
        child.send(encode(Shutdown()))
        child.close(grace_s=grace_s)


class ProcessNavigator(Navigator):
    """A navigator whose `step` runs in a child process speaking docs/navigator_protocol.md.

    Subclass it and set `name`, `version` (both confirmed by the child's hello), `command` (the
    argv of the child) and, if needed, `Params` (the child's parameters), `timeout_s` (seconds
    for each reply), `startup_timeout_s` (for the hello reply, which includes the child's own
    start-up), `env` (variables added to the environment) and `cwd`.
    """

    command: ClassVar[Sequence[str]] = ()
    # Every reply has its own deadline (timeout_s, startup_timeout_s): no second one around it.
    step_timeout_s: ClassVar[float | None] = None
    timeout_s: ClassVar[float] = 10.0
    startup_timeout_s: ClassVar[float] = 30.0
    shutdown_grace_s: ClassVar[float] = 2.0
    env: ClassVar[Mapping[str, str] | None] = None
    cwd: ClassVar[str | None] = None

    def __init__(self, scenarios, params, ctx) -> None:
        super().__init__(scenarios, params, ctx)
        cls = type(self)
        source = f"{cls.__module__}.{cls.__qualname__}"
        if not getattr(cls, "name", None) or not isinstance(cls.name, str):
            raise InputError(source, "name", "a navigator name (a non-empty string)", getattr(cls, "name", None))
        if (isinstance(cls.command, str) or not cls.command
                or not all(isinstance(a, str) and a for a in cls.command)):
            raise InputError(source, "command", "the child's argv: a non-empty sequence of non-empty strings",
                             cls.command)
        for attr in ("timeout_s", "startup_timeout_s", "shutdown_grace_s"):
            value = getattr(cls, attr)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
                raise InputError(source, attr, "a positive number of seconds", value)
        self._child: _Child | None = None
        self._finalizer: weakref.finalize | None = None
        self._batch = -1
        self._step = 0

    # --- the Navigator interface ---------------------------------------------------------------

    def init_state(self, n: int) -> None:
        """Start of a batch: start the child if needed, then `reset` all rows. The rows' state
        lives in the child."""
        self._ensure_started()
        self._batch += 1
        self._step = 0
        runs = [RunSpec(row=i, scenario_id=s.id, seed=s.seed, dt_min=s.dt_min, duration_min=s.duration_min,
                        params=p.model_dump(mode="json"))
                for i, (s, p) in enumerate(zip(self.scenarios, self.params))]
        reply: Ready = self._request(MessageType.RESET, encode(Reset(batch=self._batch, runs=runs)), self._all_ids(),
                                     self.timeout_s, "reset reply")
        if reply.batch != self._batch:
            self._fail(FailureKind.OUT_OF_ORDER, self._all_ids(), "reset reply.batch",
                       f"the batch of the reset ({self._batch})", reply.batch)
        return None

    def step(self, obs: Observation, state: Any) -> StepResult:
        if self._child is None:
            raise RuntimeError(f"{type(self).__qualname__}.step without a running child: before init_state, "
                               "or after close or a failure")
        ids = tuple(obs.scenario_ids)
        what = f"step {self._step} reply"
        reply: CommandReply = self._request(MessageType.STEP, step_line(self._batch, self._step, obs), ids,
                                            self.timeout_s, what)
        if (reply.batch, reply.step) != (self._batch, self._step):
            self._fail(FailureKind.OUT_OF_ORDER, ids, f"{what}.batch, step",
                       f"batch {self._batch}, step {self._step}", _Said(f"batch {reply.batch}, step {reply.step}"))
        rows = [int(r) for r in obs.rows]
        got_rows = [c.row for c in reply.commands]
        if got_rows != rows:
            self._fail(FailureKind.MALFORMED, ids, f"{what}.commands",
                       f"one command per row sent, in their order: {len(rows)} command(s) for rows {echo(rows)}",
                       _Said(f"{len(got_rows)} command(s) for rows {echo(got_rows)}"))
        self._step += 1
        return StepResult(command_from_reply(reply))

    # --- lifecycle -----------------------------------------------------------------------------

    def close(self) -> None:
        """Send `shutdown`, give the child `shutdown_grace_s` to exit, then make sure it is gone."""
        child, self._child = self._child, None
        if self._finalizer is not None:
            self._finalizer.detach()
            self._finalizer = None
        if child is not None:
            _shut_down(child, self.shutdown_grace_s)

    def __enter__(self) -> "ProcessNavigator":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _ensure_started(self) -> None:
        if self._child is not None:
            return
        cls = type(self)
        try:
            child = _Child(cls.command, cls.env, cls.cwd)
        except OSError as exc:
            raise NavigatorProcessError(FailureKind.NOT_STARTED, cls.name, self._all_ids(), "command",
                                        f"an executable command (argv {echo(list(cls.command))})",
                                        _Said(exc.strerror or str(exc))) from None
        self._child = child
        self._batch = -1  # batches are numbered per child
        # Killed when the navigator is collected or at exit; the callback holds the child, not
        # the navigator, so it never keeps the navigator alive.
        self._finalizer = weakref.finalize(self, _shut_down, child, cls.shutdown_grace_s)
        hello = Hello(mvff_version=__version__, navigator=cls.name, navigator_version=cls.version)
        reply: HelloReply = self._request(MessageType.HELLO, encode(hello), self._all_ids(), cls.startup_timeout_s,
                                          "hello reply")
        if reply.protocol != PROTOCOL_VERSION:
            self._fail(FailureKind.MISMATCH, self._all_ids(), "hello reply.protocol",
                       f"protocol version {PROTOCOL_VERSION} (the version mvff speaks)", reply.protocol)
        if (reply.name, reply.version) != (cls.name, cls.version):
            self._fail(FailureKind.MISMATCH, self._all_ids(), "hello reply.name, version",
                       f"the navigator declared by {cls.__qualname__}: name {cls.name!r}, version {cls.version!r}",
                       _Said(f"name {reply.name!r}, version {reply.version!r}"))

    # --- one exchange --------------------------------------------------------------------------

    def _request(self, kind: MessageType, line: bytes, ids: Sequence[str], timeout_s: float, what: str):
        """Send one request line and return its validated reply (or fail, the child killed)."""
        reply_type, model = REPLY_TO[kind]
        child = self._child
        if child is None:
            raise RuntimeError(f"{type(self).__qualname__}: a request without a running child (after close or a failure)")
        child.send(line)
        line = child.receive(timeout_s)
        if line is None:
            self._fail(FailureKind.TIMED_OUT, ids, what, f"a {reply_type.value!r} reply within {timeout_s:g} s",
                       Unshortened("nothing" + self._stderr_note(child)))
        if line is _EOF:
            code = child.exit_code(1.0)
            status = "closed its stdout" if code is None else f"exited with code {code}"
            self._fail(FailureKind.CRASHED, ids, what, f"a {reply_type.value!r} reply",
                       Unshortened(f"no reply: the process {status}" + self._stderr_note(child)))
        if len(line) > MAX_REPLY_BYTES:
            self._fail(FailureKind.MALFORMED, ids, what, f"a line of at most {MAX_REPLY_BYTES} bytes",
                       _Said("a longer line"))
        data = self._parse(line, ids, what)
        got_type = data.get("type")
        if got_type == MessageType.ERROR.value:
            text = data.get("message")
            self._fail(FailureKind.REPORTED, ids, what, f"a {reply_type.value!r} reply",
                       _Said(f"an error reply: {echo(text) if isinstance(text, str) else echo(data)}"))
        if got_type != reply_type.value:
            known = {t.value for t in MessageType}
            self._fail(FailureKind.OUT_OF_ORDER if got_type in known else FailureKind.MALFORMED, ids,
                       f"{what}.type", f"{reply_type.value!r} (the reply to {kind.value!r})", got_type)
        try:
            return model.model_validate(data)
        except ValidationError as exc:
            first = validation_errors(what, exc)[0]
            self._fail(FailureKind.MALFORMED, ids, f"{what}.{first.field}", first.expected,
                       first.got if first.got is not RULE_BROKEN else _Said("a value breaking the rule"))

    def _parse(self, line: bytes, ids: Sequence[str], what: str) -> dict:
        try:
            text = line.decode("utf-8")
            data = strict_json_loads(text)
        except (UnicodeDecodeError, ValueError, RecursionError) as exc:
            # The strict reader's own errors are named as the ValueErrors they are.
            kind = "ValueError" if isinstance(exc, (DuplicateKeyError, NonFiniteNumberError)) else type(exc).__name__
            self._fail(FailureKind.MALFORMED, ids, what, "one JSON object on one line (UTF-8, no NaN/Infinity, "
                       "each key once)", _Said(f"{kind}: {exc}; the line starts {echo(line[:80])}"))
        if not isinstance(data, dict):
            self._fail(FailureKind.MALFORMED, ids, what, "a JSON object", data)
        return data

    def _stderr_note(self, child: _Child) -> str:
        """The child's stderr tail (its last STDERR_TAIL_BYTES), whole and as written, one line per
        line: the error that made it crash is usually its last line."""
        tail = child.stderr_text()
        if not tail:
            return ""
        return (f"; its stderr ends (last {STDERR_TAIL_BYTES} bytes at most):\n    "
                + tail.replace("\n", "\n    "))

    def _fail(self, kind: FailureKind, ids: Sequence[str], message: str, expected: str, got: object):
        child, self._child = self._child, None
        if self._finalizer is not None:
            self._finalizer.detach()
            self._finalizer = None
        if child is not None:
            child.close()  # killed before the error is seen, so nothing is left behind
        raise NavigatorProcessError(kind, type(self).name, ids, message, expected, got)

    def _all_ids(self) -> tuple[str, ...]:
        return tuple(s.id for s in self.scenarios)


# --- conversion at the protocol's edge (internal units <-> degrees, knots) ---------------------


def _course_speed(vel_nm_per_min: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    course = compass_deg(np.arctan2(vel_nm_per_min[..., 1], vel_nm_per_min[..., 0]))
    return course, nm_per_min_to_kn(np.hypot(vel_nm_per_min[..., 0], vel_nm_per_min[..., 1]))


def step_line(batch: int, step: int, obs: Observation) -> bytes:
    """The `step` message of an observation, as one line: degrees, knots and nm.

    Written from the arrays' `tolist()` with json, not through the pydantic models (the cost per
    row of building six models was most of a step's time, benchmarks/process_navigator.py); the
    keys are those of `protocol.Step`, and a test validates the lines against it. Python writes
    a float as its shortest round-trip decimal, and refuses NaN (the simulator stops a
    non-finite run before it is observed).
    """
    heading = compass_deg(obs.own_heading_rad).tolist()
    own_course, own_speed = (a.tolist() for a in _course_speed(obs.own_vel_nm_per_min))
    service = nm_per_min_to_kn(obs.service_speed_nm_per_min).tolist()
    tgt_course, tgt_speed = (a.tolist() for a in _course_speed(obs.target_vel_nm_per_min))
    pos, tgt_pos = obs.own_pos_nm.tolist(), obs.target_pos_nm.tolist()
    leg = obs.leg
    start, end = leg.start.tolist(), leg.end.tolist()
    length, along, cross, to_end = (a.tolist() for a in (leg.length_nm, leg.along_nm, leg.cross_nm, leg.to_end_nm))
    present = obs.target_present.tolist()
    rows = []
    for k, (row, t) in enumerate(zip(obs.rows.tolist(), obs.t_min.tolist())):
        slots = [j for j, p in enumerate(present[k]) if p]
        ids = obs.target_ids[k]
        if len(slots) != len(ids):
            raise ValueError(f"row {row}: {len(slots)} present target slots but {len(ids)} target ids")
        rows.append({
            "row": row, "scenario_id": obs.scenario_ids[k], "t_min": t,
            "own": {"north_nm": pos[k][0], "east_nm": pos[k][1], "heading_deg": heading[k],
                    "course_deg": own_course[k], "speed_kn": own_speed[k], "service_speed_kn": service[k]},
            "leg": {"start": {"north_nm": start[k][0], "east_nm": start[k][1]},
                    "end": {"north_nm": end[k][0], "east_nm": end[k][1]},
                    "length_nm": length[k], "along_nm": along[k], "cross_track_nm": cross[k], "to_end_nm": to_end[k]},
            "targets": [{"id": tid, "north_nm": tgt_pos[k][j][0], "east_nm": tgt_pos[k][j][1],
                         "course_deg": tgt_course[k][j], "speed_kn": tgt_speed[k][j]} for tid, j in zip(ids, slots)],
        })
    message = {"type": MessageType.STEP.value, "batch": batch, "step": step, "rows": rows}
    return json.dumps(message, separators=(",", ":"), allow_nan=False).encode("utf-8") + b"\n"


def command_from_reply(reply: CommandReply) -> Command:
    """The Command of a validated reply, in radians and nm/min.

    Speed: None when no row commands one (the simulator then keeps the service thrust bit for
    bit), else NaN for the rows that do not. Mode: None when no row names one, else track
    keeping for those that do not. Diagnostics: every name any row gives, NaN where a row gives
    none (or null), in sorted order.
    """
    cmds = reply.commands
    heading = wrap_pi(np.radians(np.array([c.heading_deg for c in cmds], dtype=float)))
    speed = None
    if any(c.speed_kn is not None for c in cmds):
        speed = kn_to_nm_per_min(np.array([np.nan if c.speed_kn is None else c.speed_kn for c in cmds], dtype=float))
    mode = None
    if any(c.mode is not None for c in cmds):
        mode = np.array([GuidanceMode.TRACK_KEEPING if c.mode is None else c.mode.guidance_mode for c in cmds],
                        dtype=np.int8)
    names = sorted({name for c in cmds for name in c.diagnostics})
    diagnostics = {name: np.array([np.nan if c.diagnostics.get(name) is None else c.diagnostics[name] for c in cmds],
                                  dtype=float) for name in names}
    return Command(heading_rad=heading, speed_nm_per_min=speed, mode=mode, diagnostics=diagnostics)
