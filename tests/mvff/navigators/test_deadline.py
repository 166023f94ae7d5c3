"""mvff.navigators.deadline: the in-process call deadline, and a caller's own alarm kept."""

from __future__ import annotations

import signal
import time

import pytest

from mvff.navigators.deadline import CallTimedOut, call_deadline, deadline_available

pytestmark = pytest.mark.skipif(not deadline_available(), reason="needs setitimer in the main thread")


def test_a_sleep_is_interrupted_at_the_deadline():
    start = time.monotonic()
    with pytest.raises(CallTimedOut):
        with call_deadline(0.2):
            time.sleep(30)
    assert time.monotonic() - start < 10
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_a_callers_alarm_survives_a_deadline():
    old = signal.signal(signal.SIGALRM, lambda *a: None)
    try:
        signal.setitimer(signal.ITIMER_REAL, 100.0)
        with call_deadline(5.0):
            pass
        left, _ = signal.getitimer(signal.ITIMER_REAL)
        assert 90.0 < left <= 100.0
        assert signal.getsignal(signal.SIGALRM) is not None
        with call_deadline(500.0):           # the caller's comes first: left as it is
            assert 90.0 < signal.getitimer(signal.ITIMER_REAL)[0] <= 100.0
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)


def test_no_deadline_with_none():
    with call_deadline(None):
        time.sleep(0.01)
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)


def test_one_deadline_is_not_armed_twice():
    """Each call gets its own `call_deadline(...)`: entering an armed one again would let the
    inner exit cancel the outer deadline, so it is refused."""
    deadline = call_deadline(5.0)
    with deadline:
        with pytest.raises(RuntimeError, match="armed already"):
            with deadline:
                pass
        assert signal.getitimer(signal.ITIMER_REAL)[0] > 0.0      # the outer deadline still runs
    assert signal.getitimer(signal.ITIMER_REAL) == (0.0, 0.0)
    with deadline:       # used again one after the other: fine
        pass
