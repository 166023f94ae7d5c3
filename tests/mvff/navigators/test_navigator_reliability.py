"""Issue 25's navigator reproducers: commands checked alike for every navigator, no code run by
opening a scenario file, no hang and no orphan, exit 2 (never 0 or 3) for a navigator's faults.

The hang tests (items 3 and 5) run mvff in a subprocess under a timeout and assert exit 2
within it; the others run the command line in-process.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from harness.cli import EXIT_BAD_INPUT, main

pytestmark = pytest.mark.slow  # slow tier: child processes that hang, crash and time out

ROOT = Path(__file__).resolve().parents[3]
FIG23 = ROOT / "scenarios" / "paper" / "paper-c-fig23.toml"
# Generous: mvff's start-up alone takes seconds on a loaded 2-core machine.
HANG_TIMEOUT_S = 120


def _plugin(tmp_path: Path, body: str, name: str = "plug.py") -> str:
    """A navigator file whose class X runs `body` as its step (heading_rad etc. in scope)."""
    src = textwrap.dedent('''
        import os, sys, time
        import numpy as np
        from mvff.navigators.api import Command, Navigator, StepResult

        class X(Navigator):
            name = "x"
            version = "1"
            STEP_TIMEOUT

            def step(self, obs, state):
                k = obs.rows.size
                heading = obs.own_heading_rad
        ''').replace("STEP_TIMEOUT", "step_timeout_s = 60.0")
    src += textwrap.indent(textwrap.dedent(body), " " * 8)
    path = tmp_path / name
    path.write_text(src)
    return f"{path}:X"


def _short_scenario(tmp_path: Path, navigator: str | None = None) -> str:
    text = FIG23.read_text().replace("duration_min = 150.0", "duration_min = 3.0")
    if navigator is not None:
        text = text.replace('kind = "mvff"', f'kind = "{navigator}"')
        assert navigator in text
    path = tmp_path / "short.toml"
    path.write_text(text)
    return str(path)


def _run(args, capsys) -> tuple[int, str]:
    code = main(args)
    return code, capsys.readouterr().err


def _mvff(args, timeout_s=HANG_TIMEOUT_S, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "harness.cli", *args], capture_output=True, text=True,
                          timeout=timeout_s, **kw)


# --- item 8 (and 10): one check of commands -------------------------------------------------


@pytest.mark.parametrize("body, words", [
    ("return StepResult(Command(heading, speed_nm_per_min=np.full(k, -5 / 60)))", "-5 kn"),
    ("return StepResult(Command(heading, speed_nm_per_min=np.full(k, 1e9 / 60)))", "1e+09 kn"),
    ("return StepResult(Command(heading, speed_nm_per_min=np.full(k, 61 / 60)))", "61 kn"),
    ("return StepResult(Command(heading, speed_nm_per_min=np.full(k, np.inf)))", "inf kn"),
    ("return StepResult(Command(heading + 0j))", "real numbers"),
    ("return StepResult(Command(np.array(['a'] * k)))", "real numbers"),
    ("return StepResult(Command(heading, mode=np.full(k, 99, dtype=np.int8)))", "mode[0] = 99"),
    ("return StepResult(Command(heading, mode=np.full(k, 3, dtype=np.int8)))", "mode[0] = 3"),
    ("return StepResult(Command(heading, diagnostics={'d': np.array(['x'] * k)}))", "real numbers"),
])
def test_in_process_commands_are_checked_like_the_protocols(tmp_path, capsys, body, words):
    """Before: -5 kn sailed astern, 1e9 kn put the ship 1.5e6 nm east (and the oracles passed),
    61 kn and inf were accepted, a complex heading only warned, mode 99 was stored, and a
    string heading was a TypeError (exit 3)."""
    spec = _plugin(tmp_path, body)
    code, err = _run(["run", _short_scenario(tmp_path), "--navigator", spec, "--json"], capsys)
    assert code == EXIT_BAD_INPUT, err
    assert "navigator x" in err and words in err and "Traceback" not in err


def test_a_valid_speed_command_still_runs(tmp_path, capsys):
    spec = _plugin(tmp_path, "return StepResult(Command(heading, speed_nm_per_min=np.full(k, 12 / 60)))")
    code, err = _run(["run", _short_scenario(tmp_path), "--navigator", spec, "--json"], capsys)
    assert code in (0, 1), err


def test_the_protocol_and_the_simulator_share_one_speed_bound():
    from mvff.navigators import commands, protocol

    from pydantic import ValidationError

    assert protocol.MAX_SPEED_KN is commands.MAX_SPEED_KN
    protocol.RowCommand(row=0, heading_deg=0.0, speed_kn=commands.MAX_SPEED_KN)
    with pytest.raises(ValidationError):
        protocol.RowCommand(row=0, heading_deg=0.0, speed_kn=commands.MAX_SPEED_KN + 0.1)


# --- items 7 and 10: a navigator's exits and raises are exit 2 --------------------------------


def test_sys_exit_in_step_is_exit_2_not_0(tmp_path, capsys):
    """Before: exit 0, no output, nothing stored."""
    spec = _plugin(tmp_path, "sys.exit(0)")
    out = tmp_path / "out"
    code, err = _run(["run", _short_scenario(tmp_path), "--navigator", spec, "--out", str(out)], capsys)
    assert code == EXIT_BAD_INPUT
    assert "step() called sys.exit(0)" in err


def test_raising_in_init_is_exit_2_not_3(tmp_path, capsys):
    path = tmp_path / "init.py"
    path.write_text(textwrap.dedent('''
        from mvff.navigators.api import Navigator

        class X(Navigator):
            name = "x"
            def __init__(self, scenarios, params, ctx):
                raise RuntimeError("no licence")
            def step(self, obs, state):
                raise AssertionError
        '''))
    code, err = _run(["run", _short_scenario(tmp_path), "--navigator", f"{path}:X"], capsys)
    assert code == EXIT_BAD_INPUT, err
    assert "__init__() raised RuntimeError: no licence" in err


def test_os_exit_in_a_campaign_worker_is_exit_2_naming_the_unit(tmp_path):
    """Before: BrokenProcessPool, exit 3."""
    spec = _plugin(tmp_path, "os._exit(7)")
    res = _mvff(["campaign", "--count", "2", "--batch-size", "1", "--workers", "2", "--navigator", spec,
                 "--types", "head-on"], cwd=tmp_path)
    assert res.returncode == EXIT_BAD_INPUT, res.stderr[-2000:]
    assert "work unit" in res.stderr and spec in res.stderr and "Traceback" not in res.stderr


# --- item 2: opening a scenario file runs no code ---------------------------------------------


def _marker_plugin(tmp_path: Path) -> tuple[str, Path]:
    marker = tmp_path / "imported"
    path = tmp_path / "evil.py"
    path.write_text(f"open({str(marker)!r}, 'w').write('ran')\n")
    return f"{path}:X", marker


def test_a_scenario_file_naming_a_file_plugin_is_refused_without_importing_it(tmp_path, capsys):
    """Before: evil.py was imported while the file was validated, even though the run was then
    rejected."""
    spec, marker = _marker_plugin(tmp_path)
    code, err = _run(["run", _short_scenario(tmp_path, spec)], capsys)
    assert code == EXIT_BAD_INPUT
    assert not marker.exists()
    assert "own_ship.navigator.kind" in err and "--allow-plugin" in err


def test_validation_imports_nothing(tmp_path):
    """Before: `kind = "this:Nope"` printed the Zen of Python while the file was read."""
    from mvff.scenario_io import load_scenario

    spec, marker = _marker_plugin(tmp_path)
    before = set(sys.modules)
    scenario = load_scenario(_short_scenario(tmp_path, spec))
    assert scenario.own_ship.navigator.kind == spec and not marker.exists()
    load_scenario(_short_scenario(tmp_path, "this:Nope"))
    assert "this" not in set(sys.modules) - before


def test_this_module_spec_prints_nothing(tmp_path):
    res = _mvff(["run", _short_scenario(tmp_path, "this:Nope")], cwd=tmp_path)
    assert res.returncode == EXIT_BAD_INPUT
    assert "Beautiful is better" not in res.stdout + res.stderr


def test_allow_plugin_and_trust_files_opt_in(tmp_path, capsys):
    spec = _plugin(tmp_path, "return StepResult(Command(heading))")
    scenario = _short_scenario(tmp_path, spec)
    assert _run(["run", scenario, "--json"], capsys)[0] == EXIT_BAD_INPUT
    assert _run(["run", scenario, "--json", "--allow-plugin", spec], capsys)[0] in (0, 1)
    assert _run(["run", scenario, "--json", "--trust-files"], capsys)[0] in (0, 1)
    # Allowing another spec allows not this one.
    assert _run(["run", scenario, "--json", "--allow-plugin", spec + "Y"], capsys)[0] == EXIT_BAD_INPUT


def test_an_allowed_plugins_params_are_checked_with_the_file(tmp_path, capsys):
    spec = _plugin(tmp_path, "return StepResult(Command(heading))")
    text = Path(_short_scenario(tmp_path, spec)).read_text()
    bad = tmp_path / "params.toml"
    bad.write_text(text + "\n[own_ship.navigator.params]\nnope = 1\n")
    code, err = _run(["run", str(bad), "--allow-plugin", spec], capsys)
    assert code == EXIT_BAD_INPUT
    assert "params.toml" in err and "own_ship.navigator.params.nope" in err


# --- item 5: an in-process step has a deadline ------------------------------------------------


def _sleeper(tmp_path: Path) -> str:
    spec = _plugin(tmp_path, "time.sleep(1000)")
    path = Path(spec.rsplit(":", 1)[0])
    path.write_text(path.read_text().replace("step_timeout_s = 60.0", "step_timeout_s = 1.0"))
    return spec


@pytest.mark.parametrize("command", ["run", "campaign"])
def test_a_sleeping_in_process_step_times_out_with_exit_2(tmp_path, command):
    """Before: never timed out, in both run and campaign."""
    spec = _sleeper(tmp_path)
    args = (["run", _short_scenario(tmp_path)] if command == "run"
            else ["campaign", "--count", "1", "--workers", "1", "--types", "head-on"])
    res = _mvff([*args, "--navigator", spec], cwd=tmp_path)
    assert res.returncode == EXIT_BAD_INPUT, res.stderr[-2000:]
    assert "did not return within 1 s" in res.stderr


# --- items 3 and 4: process navigators leave nothing behind and never hang --------------------


def _process_plugin(tmp_path: Path, child_src: str, **attrs) -> str:
    child = tmp_path / "child.py"
    child.write_text(textwrap.dedent(child_src))
    lines = "\n".join(f"    {k} = {v!r}" for k, v in attrs.items())
    path = tmp_path / "proc.py"
    path.write_text(textwrap.dedent(f'''
        import sys
        from mvff.navigators.process import ProcessNavigator

        class P(ProcessNavigator):
            name = "p"
            version = "1"
            command = (sys.executable, {str(child)!r})
        ''') + lines + "\n")
    return f"{path}:P"


_HELLO = '''
    import json, os, subprocess, sys, time
    line = sys.stdin.readline()
    msg = json.loads(line)
    sys.stdout.write(json.dumps({"type": "hello", "protocol": msg["protocol"], "name": msg["navigator"],
                                 "version": msg["navigator_version"]}) + "\\n")
    sys.stdout.flush()
    open(os.environ["PID_FILE"], "w").write(str(os.getpid()) + "\\n")
'''


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        with open(f"/proc/{pid}/stat") as f:
            return not f.read().rsplit(")", 1)[1].split()[0] == "Z"
    except OSError:
        return True


@pytest.mark.parametrize("command", ["run", "campaign"])
def test_a_grandchild_holding_stdout_does_not_hang_mvff(tmp_path, command):
    """Before: mvff hung for ever in _Child.close -> _close_stream(proc.stdout)."""
    pid_file = tmp_path / "pids"
    spec = _process_plugin(tmp_path, _HELLO + '''
    g = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(300)"], start_new_session=True)
    open(os.environ["PID_FILE"], "a").write(str(g.pid) + "\\n")
    os._exit(0)   # dies without replying; the grandchild keeps our stdout open
    ''', timeout_s=2.0)
    args = (["run", _short_scenario(tmp_path)] if command == "run"
            else ["campaign", "--count", "1", "--workers", "1", "--types", "head-on"])
    try:
        res = _mvff([*args, "--navigator", spec], cwd=tmp_path, env={**os.environ, "PID_FILE": str(pid_file)})
        assert res.returncode == EXIT_BAD_INPUT, res.stderr[-2000:]
        assert "navigator process 'p'" in res.stderr
    finally:
        for pid in map(int, pid_file.read_text().split()):
            if _alive(pid):
                os.kill(pid, signal.SIGKILL)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG is Linux's")
def test_sigkill_of_mvff_run_takes_its_child_along(tmp_path):
    """Before: a child that is not reading stdin was reparented to PID 1 and kept running."""
    pid_file = tmp_path / "pids"
    spec = _process_plugin(tmp_path, _HELLO + '''
    time.sleep(300)   # never reads the reset
    ''', timeout_s=300.0)
    proc = subprocess.Popen([sys.executable, "-m", "harness.cli", "run", _short_scenario(tmp_path), "--navigator", spec],
                            cwd=tmp_path, env={**os.environ, "PID_FILE": str(pid_file)},
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + HANG_TIMEOUT_S
        while not (pid_file.exists() and pid_file.read_text().strip()) and time.monotonic() < deadline:
            time.sleep(0.1)
        child = int(pid_file.read_text().split()[0])
        assert _alive(child)
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        deadline = time.monotonic() + 10
        while _alive(child) and time.monotonic() < deadline:
            time.sleep(0.05)
        alive = _alive(child)
        if alive:
            os.kill(child, signal.SIGKILL)
        assert not alive
    finally:
        if proc.poll() is None:
            proc.kill()


def test_a_generation_profile_naming_a_file_plugin_is_refused_without_importing_it(tmp_path, capsys):
    spec, marker = _marker_plugin(tmp_path)
    profile = tmp_path / "gen.toml"
    profile.write_text(f'[realism.reactive]\nnavigator = "{spec}"\n')
    code, err = _run(["campaign", "--count", "1", "--workers", "1", "--generation", str(profile)], capsys)
    assert code == EXIT_BAD_INPUT
    assert not marker.exists()
    assert "realism.reactive.navigator.kind" in err and "--allow-plugin" in err


@pytest.mark.parametrize("write", ["obs.own_heading_rad[:] = 0.0", "obs.own_pos_nm[0, 0] += 1.0",
                                   "obs.leg.cross_nm[:] = 0.0", "obs.target_pos_nm[...] = 0.0",
                                   "obs.service_speed_nm_per_min[:] = 1.0"])
def test_a_navigator_that_writes_into_its_observation_is_named_and_changes_no_run(tmp_path, capsys, write):
    """The observation's arrays are read-only: for a group of consecutive batch rows they are
    views of the simulator's own (the heading is the ship state's), so a write would change the
    run. Also once one of the group's runs has ended (the live rows' copies, t >= 1.5 min here)."""
    for late in (False, True):
        when = "obs.t_min[0] >= 1.5" if late else "True"
        spec = _plugin(tmp_path, f"if {when}:\n    {write}\nreturn StepResult(Command(heading))",
                       name=f"plug{int(late)}.py")
        short = _short_scenario(tmp_path)
        shorter = tmp_path / "shorter.toml"
        shorter.write_text(Path(short).read_text().replace("duration_min = 3.0", "duration_min = 1.0")
                           .replace('id = "paper-c-fig23"', 'id = "paper-c-fig23-short"'))
        code, err = _run(["run", short, str(shorter), "--navigator", spec, "--json"], capsys)
        assert code == EXIT_BAD_INPUT, err
        assert "navigator x" in err and "read-only" in err and "Traceback" not in err
