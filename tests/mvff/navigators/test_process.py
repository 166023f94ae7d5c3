"""ProcessNavigator: the lockstep protocol against scripted children, each failure a clear
NavigatorProcessError with the child gone, and deterministic commands."""

from __future__ import annotations

import os
import pickle
import sys
import time

import numpy as np
import pytest

from mvff.errors import InputError
from mvff.navigators.api import NavigatorParams
from mvff.navigators.process import FailureKind, NavigatorProcessError, ProcessNavigator
from mvff.navigators.protocol import PROTOCOL_VERSION
from mvff.sim import SimContext
from mvff.sim.trajectory import GuidanceMode

from navigator_helpers import FAKE, make_process_navigator


def _gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    # A zombie (exited, not yet reaped by its parent) is gone for our purposes only if it is
    # not running; read its state where /proc exists.
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ", 1)[1].startswith("Z")
    except OSError:
        return False


def _wait_gone(pid: int, within_s: float = 5.0) -> bool:
    deadline = time.monotonic() + within_s
    while time.monotonic() < deadline:
        if _gone(pid):
            return True
        time.sleep(0.02)
    return False


def _pids(path) -> list[int]:
    return [int(p) for p in path.read_text().split()]


def _run(nav, observations, n_rows):
    nav.init_state(n_rows)
    return [nav.step(obs, None).command for obs in observations]


@pytest.fixture
def batch(paper_batch):
    """The paper batch's first 6 observations (12 rows, targets of every kind)."""
    return paper_batch.scenarios, paper_batch.observations[:6]


def test_commands_follow_replies_in_mvff_units(fake_navigator, batch, tmp_path, monkeypatch):
    scenarios, observations = batch
    monkeypatch.setenv("FAKE_PID_FILE", str(tmp_path / "pid"))
    nav = fake_navigator("ok", scenarios=scenarios)
    commands = _run(nav, observations, len(scenarios))
    obs, cmd = observations[2], commands[2]
    expected = np.radians(np.degrees(obs.own_heading_rad) % 360.0 + 1.0 + obs.rows)
    assert np.allclose(np.exp(1j * cmd.heading_rad), np.exp(1j * expected), atol=1e-12)
    assert np.all((cmd.heading_rad >= -np.pi) & (cmd.heading_rad < np.pi))
    odd = obs.rows % 2 == 1
    assert np.allclose(cmd.speed_nm_per_min[odd], (5.0 + obs.t_min[odd]) / 60.0)
    assert np.isnan(cmd.speed_nm_per_min[~odd]).all()
    assert list(cmd.mode) == [GuidanceMode.COLLISION_AVOIDANCE if o else GuidanceMode.TRACK_KEEPING for o in odd]
    assert list(cmd.diagnostics) == ["targets"]
    assert list(cmd.diagnostics["targets"]) == [float(p.sum()) for p in obs.target_present]
    pid = _pids(tmp_path / "pid")[0]
    nav.close()
    assert _wait_gone(pid)


def test_reset_starts_a_new_batch_in_the_same_child(fake_navigator, batch, tmp_path, monkeypatch):
    scenarios, observations = batch
    monkeypatch.setenv("FAKE_RECORD", str(tmp_path / "received"))
    nav = fake_navigator("ok", scenarios=scenarios)
    _run(nav, observations[:2], len(scenarios))
    _run(nav, observations[:1], len(scenarios))
    nav.close()
    kinds = [line.split('"type":"')[1].split('"')[0] for line in (tmp_path / "received").read_text().splitlines()]
    assert kinds == ["hello", "reset", "step", "step", "reset", "step", "shutdown"]


def test_same_replies_give_identical_messages_and_commands(fake_navigator, batch, tmp_path, monkeypatch):
    scenarios, observations = batch
    runs = []
    for k in range(2):
        monkeypatch.setenv("FAKE_RECORD", str(tmp_path / f"received{k}"))
        nav = fake_navigator("ok", scenarios=scenarios)
        runs.append(_run(nav, observations, len(scenarios)))
        nav.close()
    assert (tmp_path / "received0").read_bytes() == (tmp_path / "received1").read_bytes()
    for a, b in zip(*runs):
        assert a.heading_rad.tobytes() == b.heading_rad.tobytes()
        assert a.speed_nm_per_min.tobytes() == b.speed_nm_per_min.tobytes()
        assert a.mode.tobytes() == b.mode.tobytes()
        assert {k: v.tobytes() for k, v in a.diagnostics.items()} == {k: v.tobytes() for k, v in b.diagnostics.items()}


def test_floats_reach_the_child_exactly(fake_navigator, batch, tmp_path, monkeypatch):
    import json

    scenarios, observations = batch
    monkeypatch.setenv("FAKE_RECORD", str(tmp_path / "received"))
    nav = fake_navigator("ok", scenarios=scenarios)
    _run(nav, observations[:1], len(scenarios))
    nav.close()
    step = json.loads((tmp_path / "received").read_text().splitlines()[2])
    obs = observations[0]
    assert [r["own"]["north_nm"] for r in step["rows"]] == [float(x) for x in obs.own_pos_nm[:, 0]]
    assert [r["leg"]["cross_track_nm"] for r in step["rows"]] == [float(x) for x in obs.leg.cross_nm]
    assert [[t["id"] for t in r["targets"]] for r in step["rows"]] == [list(t) for t in obs.target_ids]


def test_step_lines_follow_the_step_schema(paper_batch, campaign_batch):
    import json

    from mvff.navigators.process import step_line
    from mvff.navigators.protocol import Step, encode

    for obs in (paper_batch.observations[0], paper_batch.observations[-1], campaign_batch.observations[5]):
        line = step_line(3, 7, obs)
        assert line.endswith(b"\n") and line.count(b"\n") == 1
        data = json.loads(line)
        model = Step.model_validate(data)  # strict: every key known, every type exact
        assert json.loads(encode(model)) == data
        assert (model.batch, model.step, [r.row for r in model.rows]) == (3, 7, obs.rows.tolist())


# --- failures: a clear error, the child gone, nothing hanging ------------------------------


FAILURES = [
    # behaviour, at step, kind, words the message must contain
    ("crash", 2, FailureKind.CRASHED, ["step 2 reply", "exited with code 3", "segmentation fault (pretend)"]),
    ("malformed", 1, FailureKind.MALFORMED, ["step 1 reply", "one JSON object on one line"]),
    ("not-an-object", 0, FailureKind.MALFORMED, ["step 0 reply", "a JSON object"]),
    ("nan", 0, FailureKind.MALFORMED, ["no NaN"]),
    ("duplicate-key", 0, FailureKind.MALFORMED, ["each key once", "duplicate key 'step'"]),
    ("wrong-rows", 3, FailureKind.MALFORMED, ["step 3 reply.commands", "12 command(s)", "11 command(s)"]),
    ("swapped-rows", 0, FailureKind.MALFORMED, ["in their order", "rows [11, 10"]),
    ("stale-step", 2, FailureKind.OUT_OF_ORDER, ["batch 0, step 2", "got batch 0, step 1"]),
    ("ready-instead", 1, FailureKind.OUT_OF_ORDER, ["step 1 reply.type", "'command' (the reply to 'step')", "'ready'"]),
    ("error", 0, FailureKind.REPORTED, ["an error reply: 'lost the radar picture'"]),
    ("string-heading", 0, FailureKind.MALFORMED, ["step 0 reply.commands.0.heading_deg", "'90'"]),
    ("extra-key", 0, FailureKind.MALFORMED, ["commands.0.rudder_deg", "unknown field"]),
    ("too-fast", 0, FailureKind.MALFORMED, ["commands.0.speed_kn", "less than or equal to 60"]),
    ("unknown-mode", 0, FailureKind.MALFORMED, ["commands.0.mode", "'panic'"]),
    ("bad-diagnostic-name", 0, FailureKind.MALFORMED, ["commands.0.diagnostics", "Bad Name"]),
    ("hang", 1, FailureKind.TIMED_OUT, ["step 1 reply", "within 0.5 s"]),
]


@pytest.mark.parametrize("behaviour, at_step, kind, words", FAILURES, ids=[f[0] for f in FAILURES])
def test_a_failing_child_is_a_clear_error_and_is_killed(fake_navigator, batch, tmp_path, monkeypatch,
                                                        behaviour, at_step, kind, words):
    scenarios, observations = batch
    monkeypatch.setenv("FAKE_PID_FILE", str(tmp_path / "pid"))
    nav = fake_navigator(behaviour, at_step, scenarios=scenarios, timeout_s=0.5)
    nav.init_state(len(scenarios))
    for obs in observations[:at_step]:
        nav.step(obs, None)
    started = time.monotonic()
    with pytest.raises(NavigatorProcessError) as info:
        nav.step(observations[at_step], None)
    assert time.monotonic() - started < 5.0
    err = info.value
    assert isinstance(err, InputError)  # exit 2, like all bad input
    assert err.kind is kind
    text = str(err)
    assert text.startswith("navigator process 'fake' (")
    assert "scenarios paper-b-a, paper-b-b, paper-b-c, paper-b-d, paper-c-fig23 and 7 more" in text
    for w in words:
        assert w in text, text
    assert err.scenario_ids == observations[at_step].scenario_ids
    assert _wait_gone(_pids(tmp_path / "pid")[0])
    with pytest.raises(RuntimeError, match="without a running child"):
        nav.step(observations[at_step], None)


@pytest.mark.parametrize("behaviour, kind, words", [
    ("bad-protocol", FailureKind.MISMATCH, ["hello reply.protocol", f"protocol version {PROTOCOL_VERSION}", "got 2"]),
    ("bad-name", FailureKind.MISMATCH, ["name 'fake', version '0'", "got name 'someone-else', version '0'"]),
    ("junk-before-hello", FailureKind.MALFORMED, ["hello reply", "b'starting up...\\n'"]),
    ("hang-at-hello", FailureKind.TIMED_OUT, ["hello reply", "within 0.5 s"]),
])
def test_handshake_failures(fake_navigator, batch, tmp_path, monkeypatch, behaviour, kind, words):
    scenarios, _ = batch
    monkeypatch.setenv("FAKE_PID_FILE", str(tmp_path / "pid"))
    nav = fake_navigator(behaviour, scenarios=scenarios, startup_timeout_s=0.5)
    with pytest.raises(NavigatorProcessError) as info:
        nav.init_state(len(scenarios))
    assert info.value.kind is kind
    for w in words:
        assert w in str(info.value), str(info.value)
    assert _wait_gone(_pids(tmp_path / "pid")[0])


def test_a_missing_executable_is_a_clear_error(batch):
    scenarios, _ = batch
    cls = make_process_navigator(["./no-such-navigator-binary"])
    nav = cls(scenarios, [cls.Params()] * len(scenarios), SimContext.default())
    with pytest.raises(NavigatorProcessError, match="not-started.*field 'command'.*No such file"):
        nav.init_state(len(scenarios))


@pytest.mark.parametrize("attrs, field", [
    ({"command": ()}, "command"), ({"command": "python nav.py"}, "command"),
    ({"timeout_s": 0}, "timeout_s"), ({"timeout_s": True}, "timeout_s"),
])
def test_a_bad_declaration_is_an_input_error(attrs, field):
    cls = make_process_navigator([sys.executable, str(FAKE), "ok"])
    cls = type("Broken", (cls,), attrs)
    with pytest.raises(InputError, match=f"field '{field}'"):
        cls((), [], SimContext.default())


def test_a_child_that_ignores_shutdown_is_killed(fake_navigator, batch, tmp_path, monkeypatch):
    scenarios, observations = batch
    monkeypatch.setenv("FAKE_PID_FILE", str(tmp_path / "pid"))
    nav = fake_navigator("ignore-shutdown", scenarios=scenarios, shutdown_grace_s=0.2)
    _run(nav, observations[:1], len(scenarios))
    started = time.monotonic()
    nav.close()
    assert time.monotonic() - started < 5.0
    assert _wait_gone(_pids(tmp_path / "pid")[0])


def test_the_childs_own_children_are_killed_with_it(fake_navigator, batch, tmp_path, monkeypatch):
    scenarios, observations = batch
    monkeypatch.setenv("FAKE_PID_FILE", str(tmp_path / "pid"))
    nav = fake_navigator("grandchild", scenarios=scenarios)
    _run(nav, observations[:1], len(scenarios))
    pid, grandchild = _pids(tmp_path / "pid")
    nav.close()
    assert _wait_gone(pid) and _wait_gone(grandchild)


def test_a_dropped_navigator_takes_its_child_with_it(fake_navigator, batch, tmp_path, monkeypatch):
    # The simulator keeps no reference to a navigator after a batch; dropping it must end the child.
    import gc

    scenarios, observations = batch
    monkeypatch.setenv("FAKE_PID_FILE", str(tmp_path / "pid"))
    monkeypatch.setenv("FAKE_RECORD", str(tmp_path / "received"))
    cls = make_process_navigator([sys.executable, str(FAKE), "ok"])
    nav = cls(scenarios, [cls.Params()] * len(scenarios), SimContext.default())
    _run(nav, observations[:1], len(scenarios))
    del nav
    gc.collect()
    assert _wait_gone(_pids(tmp_path / "pid")[0])
    # It was told to shut down, not only killed.
    assert (tmp_path / "received").read_text().splitlines()[-1] == '{"type":"shutdown"}'


def test_params_are_validated_and_sent_in_reset(batch, tmp_path, monkeypatch):
    import json

    class Params(NavigatorParams):
        turn_deg: float = 30.0

    scenarios, observations = batch
    monkeypatch.setenv("FAKE_RECORD", str(tmp_path / "received"))
    cls = make_process_navigator([sys.executable, str(FAKE), "ok"], params_model=Params)
    params = [Params(turn_deg=10.0 + i) for i in range(len(scenarios))]
    with cls(scenarios, params, SimContext.default()) as nav:
        _run(nav, observations[:1], len(scenarios))
    reset = json.loads((tmp_path / "received").read_text().splitlines()[1])
    assert [r["params"] for r in reset["runs"]] == [{"turn_deg": 10.0 + i} for i in range(len(scenarios))]
    assert [r["scenario_id"] for r in reset["runs"]] == [s.id for s in scenarios]
    assert [r["row"] for r in reset["runs"]] == list(range(len(scenarios)))


def test_the_error_survives_pickling():
    # Campaign workers send their exceptions to the parent process.
    err = NavigatorProcessError(FailureKind.TIMED_OUT, "fake", ("a", "b"), "step 3 reply", "a reply", "nothing")
    back = pickle.loads(pickle.dumps(err))
    assert type(back) is NavigatorProcessError and str(back) == str(err)
    assert back.kind is FailureKind.TIMED_OUT and back.scenario_ids == ("a", "b")


def test_process_navigator_is_a_navigator():
    from mvff.navigators.api import Navigator

    assert issubclass(ProcessNavigator, Navigator)
