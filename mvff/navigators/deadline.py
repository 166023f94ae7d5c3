"""A deadline for a call into an in-process navigator (its `__init__`, `init_state`, `step`).

A process navigator's every reply has a deadline (mvff.navigators.process); an in-process one
runs in mvff's own thread, so a `step` that sleeps or loops would hang a run or a campaign
worker for ever. The deadline is a POSIX interval timer (SIGALRM) whose handler raises
`CallTimedOut` in the navigator's frame: that interrupts sleeps, waits and Python loops. It
cannot interrupt one long call into C code that holds the GIL and never returns to the
interpreter; and signals reach only the main thread, so where the call runs in another
thread (a Dask worker thread) or on a platform without setitimer the call runs without a
deadline: the campaign's process-pool workers and `mvff run` run navigators in the main thread.

`CallTimedOut` derives from BaseException so that a navigator's own `except Exception` does
not swallow it.
"""

from __future__ import annotations

import _signal
import signal
import threading
import time

__all__ = ["CallTimedOut", "call_deadline", "deadline_available"]


class CallTimedOut(BaseException):
    """The call outlasted its deadline."""


def deadline_available() -> bool:
    return hasattr(signal, "setitimer") and threading.current_thread() is threading.main_thread()


def _expired(signum, frame) -> None:
    raise CallTimedOut()


class call_deadline:  # noqa: N801 (used as `with call_deadline(s):`, as the generator it replaced)
    """Raise CallTimedOut in the body once timeout_s seconds (wall clock) have passed; None or
    no usable timer (see the module docstring): no deadline.

    The process has one real-time timer: a deadline set by the caller (a test harness's alarm)
    is kept. When it is due first it stays as it is; otherwise it is re-armed afterwards with
    the time it has left.

    A class rather than a generator context manager, and the handler swapped with the C-level
    `_signal.signal`: it wraps every call into a navigator, every guidance step of every group,
    and took 14 us a call, 10 of them in `signal.signal`'s conversion of the handler it returns
    to an enum member (a callable is looked up as an enum value first, and that raises and is
    caught); about 1.3 % of a campaign's samples. `_signal.signal` is the function
    `signal.signal` wraps: it takes and returns the handlers as they are (SIG_DFL and SIG_IGN as
    their ints), and what it returns is what is put back."""

    __slots__ = ("_timeout_s", "_armed", "_previous", "_outer", "_start")

    def __init__(self, timeout_s: float | None):
        self._timeout_s = timeout_s
        self._armed = False

    def __enter__(self) -> None:
        if self._armed:     # one instance arms one deadline at a time (a second would lose the first's)
            raise RuntimeError("call_deadline: this deadline is armed already; use a new call_deadline(...)")
        timeout_s = self._timeout_s
        if timeout_s is None or not deadline_available():
            return
        outer_delay, outer_interval = signal.getitimer(signal.ITIMER_REAL)
        if outer_delay and outer_delay <= timeout_s:
            return               # the caller's deadline comes first: it is the one that applies
        self._previous = _signal.signal(signal.SIGALRM, _expired)
        self._outer = (outer_delay, outer_interval)
        self._start = time.monotonic()
        self._armed = True
        signal.setitimer(signal.ITIMER_REAL, timeout_s)

    def __exit__(self, *exc) -> None:
        if not self._armed:
            return
        self._armed = False
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        _signal.signal(signal.SIGALRM, self._previous)
        outer_delay, outer_interval = self._outer
        if outer_delay:
            left = outer_delay - (time.monotonic() - self._start)
            signal.setitimer(signal.ITIMER_REAL, max(left, 1e-3), outer_interval)
