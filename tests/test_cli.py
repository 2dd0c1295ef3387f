"""The ``jumpbot`` command line (issue 2, item 8): in-process through ``jumpbot.cli.main`` and,
at least once, as a real subprocess (``python -m jumpbot``).

The printed values must be the library's own; usage and library errors exit with status 2
and a one-line message on stderr, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import types

import numba as nb
import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.cli import build_parser, main

PAPER = jumpbot.load_robot("paper")
KEYS = {"alpha", "com_acc", "ground_force", "center_of_pressure", "kinetic_energy",
        "angular_momentum_com"}


def run(capsys, *argv: str) -> tuple[int, str, str]:
    """Run the CLI in-process; returns (exit status, stdout, stderr)."""
    try:
        code = main(list(argv))
    except SystemExit as exc:  # argparse: usage errors and --help
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys, *argv: str) -> dict:
    code, out, err = run(capsys, *argv, "--json")
    assert code == 0, err
    # stderr holds at most notes (a flat foot that would tip or lift), never errors
    assert all(line.startswith("jumpbot dynamics: note: ") for line in err.splitlines()), err
    data = json.loads(out)  # exactly one JSON object, nothing else on stdout
    assert isinstance(data, dict) and set(data) == KEYS
    return data


def _csv(values) -> str:
    return ",".join(repr(float(v)) for v in values)


# --------------------------------------------------------------------------------------
# dynamics: JSON equals the library
# --------------------------------------------------------------------------------------

THETA = np.array([-0.5, 0.2, 1.0])
OMEGA = np.array([0.3, -1.2, 2.0])
TAU = np.array([0.4, -0.25])


def test_dynamics_json_flight(capsys):
    com_vel = np.array([0.7, -1.5])
    data = run_json(capsys, "dynamics", "--robot", "paper", "--phase", "flight",
                    "--theta", _csv(THETA), "--omega", _csv(OMEGA), "--tau", _csv(TAU),
                    "--com-vel", _csv(com_vel))
    fd = jumpbot.forward_dynamics(PAPER, "flight", THETA, OMEGA, TAU)
    assert_allclose(data["alpha"], fd.alpha, rtol=1e-14, atol=0)
    assert_allclose(data["com_acc"], [0.0, -PAPER.gravity], rtol=1e-15, atol=0)
    assert data["ground_force"] is None and data["center_of_pressure"] is None
    assert_allclose(data["kinetic_energy"], jumpbot.kinetic_energy(PAPER, THETA, OMEGA, com_vel),
                    rtol=1e-14, atol=0)
    assert_allclose(data["angular_momentum_com"],
                    jumpbot.angular_momentum_com(PAPER, THETA, OMEGA), rtol=1e-14, atol=0)


def test_dynamics_json_stance(capsys):
    data = run_json(capsys, "dynamics", "--robot", "paper", "--phase", "stance",
                    "--theta", _csv(THETA), "--omega", _csv(OMEGA), "--tau", _csv(TAU))
    fd = jumpbot.forward_dynamics(PAPER, "stance", THETA, OMEGA, TAU)
    assert_allclose(data["alpha"], fd.alpha, rtol=1e-14, atol=0)
    assert_allclose(data["com_acc"], fd.com_acc, rtol=1e-14, atol=0)
    assert_allclose(data["ground_force"], fd.ground_force, rtol=1e-14, atol=0)
    assert data["center_of_pressure"] is None
    # the foot tip is at rest in stance: the kinetic energy of the pinned chain
    assert_allclose(data["kinetic_energy"], jumpbot.kinetic_energy(PAPER, THETA, OMEGA),
                    rtol=1e-14, atol=0)
    assert_allclose(data["angular_momentum_com"],
                    jumpbot.angular_momentum_com(PAPER, THETA, OMEGA), rtol=1e-14, atol=0)


def test_dynamics_json_flat_and_defaults(capsys):
    theta = np.array([0.0, 1.3, 2.1])
    omega = np.array([0.0, 0.5, -0.4])
    data = run_json(capsys, "dynamics", "--phase", "flat", "--theta", _csv(theta),
                    "--omega", _csv(omega), "--tau", "0.05,0.01")  # --robot defaults to paper
    fd = jumpbot.forward_dynamics(PAPER, "flat", theta, omega, [0.05, 0.01])
    assert data["alpha"][0] == 0.0
    assert_allclose(data["alpha"], fd.alpha, rtol=1e-14, atol=0)
    assert_allclose(data["ground_force"], fd.ground_force, rtol=1e-14, atol=0)
    assert isinstance(data["center_of_pressure"], float)
    assert_allclose(data["center_of_pressure"], fd.center_of_pressure, rtol=1e-14, atol=0)
    # --omega and --tau default to zero
    data0 = run_json(capsys, "dynamics", "--phase", "flat", "--theta", _csv(theta))
    fd0 = jumpbot.forward_dynamics(PAPER, "flat", theta, np.zeros(3), np.zeros(2))
    assert_allclose(data0["alpha"], fd0.alpha, rtol=1e-14, atol=0)
    assert data0["kinetic_energy"] == 0.0 and data0["angular_momentum_com"] == 0.0


def test_dynamics_robot_file_and_humanoid(capsys, tmp_path):
    robot = jumpbot.load_robot("humanoid4")
    theta = np.array([0.0, 1.5, 1.2, 1.8])
    data = run_json(capsys, "dynamics", "--robot", "humanoid4", "--phase", "flat",
                    "--theta", _csv(theta), "--tau", "1,-2,3")
    fd = jumpbot.forward_dynamics(robot, "flat", theta, np.zeros(4), [1.0, -2.0, 3.0])
    assert_allclose(data["alpha"], fd.alpha, rtol=1e-14, atol=0)
    path = tmp_path / "copy.toml"
    path.write_text(_toml(robot.to_dict()))
    again = run_json(capsys, "dynamics", "--robot", str(path), "--phase", "flat",
                     "--theta", _csv(theta), "--tau", "1,-2,3")
    assert again == data


def _toml(d: dict) -> str:
    lines = [f'name = "{d["name"]}"', f'gravity = {d["gravity"]!r}']
    for lk in d["links"]:
        lines += ["[[links]]"] + [f'{k} = {v!r}' if k != "name" else f'name = "{v}"'
                                  for k, v in lk.items()]
    for j in d["joints"]:
        lines += ["[[joints]]"] + [f'{k} = {v!r}' if k != "name" else f'name = "{v}"'
                                   for k, v in j.items() if k != "actuator"]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("phase", ["flight", "stance"])
def test_negative_numbers_both_spellings(capsys, phase):
    spaced = run_json(capsys, "dynamics", "--phase", phase, "--theta", "-0.5,0.2,1",
                      "--omega", "-1,-2,-3", "--tau", "-0.1,-0.2")
    glued = run_json(capsys, "dynamics", "--phase", phase, "--theta=-0.5,0.2,1",
                     "--omega=-1,-2,-3", "--tau=-0.1,-0.2")
    assert spaced == glued
    fd = jumpbot.forward_dynamics(PAPER, phase, [-0.5, 0.2, 1.0], [-1.0, -2.0, -3.0], [-0.1, -0.2])
    assert_allclose(spaced["alpha"], fd.alpha, rtol=1e-14, atol=0)
    # a leading '-.5' as well
    dot = run_json(capsys, "dynamics", "--phase", phase, "--theta", "-.5,0.2,1",
                   "--omega", "-1,-2,-3", "--tau", "-0.1,-0.2")
    assert dot == spaced


def test_readable_table(capsys):
    code, out, err = run(capsys, "dynamics", "--phase", "stance", "--theta", "-0.5,0.2,1",
                         "--omega", "0.3,-1.2,2", "--tau", "0.4,-0.25")
    assert code == 0 and err == ""
    with pytest.raises(json.JSONDecodeError):
        json.loads(out)
    fd = jumpbot.forward_dynamics(PAPER, "stance", [-0.5, 0.2, 1.0], [0.3, -1.2, 2.0],
                                  [0.4, -0.25])
    rows = {line.split()[0]: line for line in out.splitlines() if line.strip()}
    for key in KEYS:
        assert key in rows, out
    assert f"{fd.alpha[0]:.6g}" in rows["alpha"]
    assert f"{fd.ground_force[1]:.6g}" in rows["ground_force"]
    assert "paper" in out and "stance" in out


def test_robots_lists_the_builtins(capsys):
    code, out, err = run(capsys, "robots")
    assert code == 0 and err == ""
    names = [line.split()[0] for line in out.splitlines() if line.strip()]
    assert "paper" in names and "humanoid4" in names
    code, out, _ = run(capsys, "robots", "paper")
    assert code == 0 and json.loads(out)["name"] == "paper"


# --------------------------------------------------------------------------------------
# errors: status 2, one line on stderr, no traceback
# --------------------------------------------------------------------------------------

ONE_LINK = """name = "stick"
[[links]]
name = "stick"
length = 1.0
com_ratio = 0.5
mass = 1.0
inertia = 0.08
"""


def _error_cases(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(ONE_LINK.replace("mass = 1.0", "mass = -1.0"))
    stick = tmp_path / "stick.toml"
    stick.write_text(ONE_LINK)
    garbage = tmp_path / "garbage.toml"
    garbage.write_text("name = \n")
    d = ["dynamics", "--phase"]
    return {
        "no command": ([], None),
        "unknown command": (["fly"], "fly"),
        "missing --theta": (d + ["flight"], "theta"),
        "unknown phase": (d + ["swim", "--theta", "0,0,0"], "swim"),
        "bad robot value": (d + ["flight", "--robot", str(bad), "--theta", "0"], "mass"),
        "missing robot file": (d + ["flight", "--robot", str(tmp_path / "none.toml"),
                                    "--theta", "0,0,0"], "none.toml"),
        "invalid TOML": (d + ["flight", "--robot", str(garbage), "--theta", "0"], "garbage.toml"),
        "too few angles": (d + ["flight", "--theta", "0,1"], "theta"),
        "too many torques": (d + ["stance", "--theta", "0,1,2", "--tau", "1,2,3"], "tau"),
        "wrong omega": (d + ["stance", "--theta", "0,1,2", "--omega", "1"], "omega"),
        "NaN angle": (d + ["flight", "--theta", "nan,0,1"], "nan"),
        "inf torque": (d + ["flight", "--theta", "0,0,1", "--tau", "inf,0"], "inf"),
        "not a number": (d + ["flight", "--theta", "0,x,1"], "0,x,1"),
        "flat foot lifted": (d + ["flat", "--theta", "0.3,1,2"], "theta"),
        "flat foot turning": (d + ["flat", "--theta", "0,1,2", "--omega", "1,0,0"], "omega"),
        "flat one-link": (d + ["flat", "--robot", str(stick), "--theta", "0"], "link"),
        "com-vel in stance": (d + ["stance", "--theta", "0,1,2", "--com-vel", "1,0"], "com-vel"),
        "com-vel size": (d + ["flight", "--theta", "0,1,2", "--com-vel", "1,0,0"], "com-vel"),
    }


def test_errors_exit_2_with_one_line(capsys, tmp_path):
    for name, (argv, word) in _error_cases(tmp_path).items():
        code, out, err = run(capsys, *argv)
        assert code == 2, (name, code, out, err)
        assert out == "", (name, out)
        lines = err.strip().splitlines()
        assert len(lines) == 1, (name, err)  # one line: no usage block, no traceback
        message = lines[0]
        assert message.startswith("jumpbot"), (name, err)
        assert "error" in message, (name, err)
        assert "Traceback" not in err, (name, err)
        if word is not None:
            assert word in message, (name, word, err)


@pytest.mark.parametrize("command", sorted(
    next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction)).choices))
def test_help_for_each_command(capsys, command):
    code, out, err = run(capsys, command, "--help")
    assert code == 0 and err == ""
    assert out.startswith("usage:") and command in out


def test_top_level_help_and_version(capsys):
    code, out, _ = run(capsys, "--help")
    assert code == 0 and "dynamics" in out and "robots" in out
    code, out, _ = run(capsys, "--version")
    assert code == 0 and jumpbot.__version__ in out


# --------------------------------------------------------------------------------------
# as a real process
# --------------------------------------------------------------------------------------

def _subprocess(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "jumpbot", *argv], capture_output=True,
                          text=True, timeout=120)


def test_subprocess_dynamics_json():
    proc = _subprocess("dynamics", "--robot", "paper", "--phase", "stance",
                       "--theta", "-0.5,0.2,1", "--omega=0.3,-1.2,2", "--tau", "0.4,-0.25",
                       "--json")
    assert proc.returncode == 0, proc.stderr
    data = json.loads(proc.stdout)
    assert set(data) == KEYS
    fd = jumpbot.forward_dynamics(PAPER, "stance", [-0.5, 0.2, 1.0], [0.3, -1.2, 2.0],
                                  [0.4, -0.25])
    assert_allclose(data["alpha"], fd.alpha, rtol=1e-14, atol=0)
    assert_allclose(data["ground_force"], fd.ground_force, rtol=1e-14, atol=0)


def _error_lines(stderr: str) -> list[str]:
    """stderr's lines less the notice that numba kernels are compiling."""
    from jumpbot.compile_notice import PREFIX

    return [line for line in stderr.strip().splitlines() if not line.startswith(PREFIX)]


def test_subprocess_library_error(tmp_path):
    proc = _subprocess("dynamics", "--phase", "flat", "--theta", "0.3,1,2")
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert len(_error_lines(proc.stderr)) == 1, proc.stderr
    assert "Traceback" not in proc.stderr and "theta" in proc.stderr


def test_flat_notes_say_when_the_foot_would_tip_or_lift(capsys):
    # COP 0.12 m from the tip, beyond the 0.06 m foot
    code, out, err = run(capsys, "dynamics", "--phase", "flat", "--theta", "0,1,2",
                         "--omega", "0,.5,-1", "--tau", ".1,.05")
    assert code == 0 and "outside the foot" in err and err.count("\n") == 1
    # the ground would have to pull: no centre of pressure (null in JSON)
    code, out, err = run(capsys, "dynamics", "--phase", "flat", "--theta", "0,1.9058,2.2918",
                         "--omega", "0,-14.07,-25.31", "--tau=-0.6233,0.0413", "--json")
    assert code == 0 and "would lift off" in err
    assert json.loads(out)["center_of_pressure"] is None


def test_overflowing_state_is_an_error_not_nulls(capsys):
    code, out, err = run(capsys, "dynamics", "--phase", "flight", "--theta", "1,2,3",
                         "--omega", "1e308,1e308,1e308", "--json")
    assert code == 2 and out == "" and "overflow" in err and err.count("\n") == 1


# --------------------------------------------------------------------------------------
# issue 12: robots --show, a closed or full stdout, the compile notice, bugs in one line
# --------------------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(jumpbot.builtin_robots()))
def test_robots_show_prints_a_toml_template_that_loads_back(capsys, tmp_path, name):
    code, out, err = run(capsys, "robots", "--show", name)
    assert code == 0 and err == ""
    assert out.startswith("#")  # the file's comments come along: a template to edit
    path = tmp_path / "my_robot.toml"
    path.write_text(out)
    assert jumpbot.load_robot(path) == jumpbot.load_robot(name)


def test_robots_show_refuses_an_unknown_name(capsys):
    code, out, err = run(capsys, "robots", "--show", "paperr")
    assert code == 2 and out == "" and err.count("\n") == 1 and "built-in" in err


def _sh(script: str, *argv: str) -> subprocess.CompletedProcess:
    return subprocess.run(["sh", "-c", script, "sh", sys.executable, "-m", "jumpbot", *argv],
                          capture_output=True, text=True, timeout=120)


def test_closed_stdout_is_an_error_not_exit_0():
    proc = _sh('"$@" >&-', "robots")
    assert proc.returncode == 2, proc
    lines = _error_lines(proc.stderr)
    assert len(lines) == 1 and "standard output is closed" in lines[0], proc.stderr


def test_full_stdout_is_an_error_not_exit_0():
    if not __import__("os").path.exists("/dev/full"):
        pytest.skip("no /dev/full")
    proc = _sh('"$@" > /dev/full', "robots", "--show", "paper")
    assert proc.returncode == 2, proc
    lines = _error_lines(proc.stderr)
    assert len(lines) == 1 and "cannot write standard output" in lines[0], proc.stderr


def _probe_kernel(monkeypatch):
    """A fresh numba function that counts as a jumpbot kernel (module jumpbot.kernels.*),
    never cached: calling it compiles it."""
    module = types.ModuleType("jumpbot.kernels._probe")
    monkeypatch.setitem(sys.modules, module.__name__, module)
    namespace = {"__name__": module.__name__}
    exec("def probe(x):\n    return x + 1.0\n", namespace)
    return nb.njit(cache=False)(namespace["probe"])


def test_the_notice_says_when_a_kernel_compiles_and_when_it_is_done(monkeypatch):
    """A line when a kernel module's first compile in the process starts and one when that
    compile ends, whenever it happens (numba's compile events), not only on a first run."""
    import io

    from numba.core import event

    from jumpbot import compile_notice

    stream = io.StringIO()
    notice = compile_notice._Notice(stream)
    probe = _probe_kernel(monkeypatch)
    with event.install_listener("numba:compile", notice):
        probe(1.0)              # compiles: two lines
        probe(2.0)              # compiled already: nothing
        assert len(probe.signatures) == 1
        probe(np.ones(2))       # a new signature, quicker than QUIET_S: no word
        assert len(probe.signatures) == 2
        monkeypatch.setattr(compile_notice, "QUIET_S", 0.0)
        probe(np.ones((2, 2)))  # one that runs past QUIET_S (0): its own two lines
        assert len(probe.signatures) == 3
    lines = stream.getvalue().splitlines()
    assert all(line.startswith(compile_notice.PREFIX) for line in lines), lines
    assert len(lines) == 4, lines
    assert "the _probe kernels (jumpbot/kernels/_probe.py" in lines[0]
    assert lines[1].startswith(f"{compile_notice.PREFIX} done: _probe in ")
    assert lines[2].startswith(f"{compile_notice.PREFIX} more of the _probe kernels (")
    assert lines[3].startswith(f"{compile_notice.PREFIX} done: _probe in ")


def test_a_long_later_compile_is_announced_from_the_timer(monkeypatch):
    """A compile of a module already named that runs past QUIET_S is announced while it
    runs (the timer thread), and one that ends first says nothing."""
    import io
    import threading

    from jumpbot import compile_notice

    stream = io.StringIO()
    notice = compile_notice._Notice(stream)
    notice.announced.add("_probe")
    namespace = {"__name__": "jumpbot.kernels._probe"}
    exec("def slow(x):\n    return x\n", namespace)
    ev = type("E", (), {"data": {"dispatcher": type("D", (), {"py_func": staticmethod(
        namespace["slow"])})()}})()
    monkeypatch.setattr(compile_notice, "QUIET_S", 0.05)
    notice.on_start(ev)
    threading.Event().wait(0.5)    # past QUIET_S: announced by now
    assert "more of the _probe kernels (slow: " in stream.getvalue()
    notice.on_end(ev)
    assert stream.getvalue().splitlines()[-1].startswith(f"{compile_notice.PREFIX} done")
    monkeypatch.setattr(compile_notice, "QUIET_S", 30.0)
    before = stream.getvalue()
    notice.on_start(ev)
    notice.on_end(ev)             # ended first: no word, and the timer is cancelled
    assert stream.getvalue() == before and notice.timer is None


def test_the_notice_ignores_other_packages_numba_functions(monkeypatch):
    import io

    from numba.core import event

    from jumpbot import compile_notice

    stream = io.StringIO()
    with event.install_listener("numba:compile", compile_notice._Notice(stream)):
        nb.njit(cache=False)(lambda x: x * 2.0)(1.0)
    assert stream.getvalue() == ""


def test_the_notice_is_only_for_the_jumpbot_command(monkeypatch, capsys):
    """main() called from Python (argv given) installs no listener; the command line does,
    before the command runs, so a kernel compiled by the command is announced."""
    import jumpbot.cli as cli
    from jumpbot import compile_notice

    monkeypatch.setattr(compile_notice, "_installed", None)
    code, out, err = run(capsys, "robots")
    assert code == 0 and compile_notice._installed is None
    monkeypatch.setattr(sys, "argv", ["jumpbot", "robots"])
    try:
        assert cli.main() == 0
        assert compile_notice._installed is not None
        capsys.readouterr()
        _probe_kernel(monkeypatch)(1.0)
        err = capsys.readouterr().err
        assert err.startswith(f"{compile_notice.PREFIX} the _probe kernels"), err
    finally:
        from numba.core import event
        if compile_notice._installed is not None:
            event.unregister("numba:compile", compile_notice._installed)


def test_a_bug_is_one_line_on_the_command_line(monkeypatch, capsys):
    import jumpbot.cli.cmd_robots as cmd

    def broken(args):
        raise AttributeError("'list' object has no attribute 'T'")

    monkeypatch.setattr(cmd, "run", broken)
    monkeypatch.setattr(sys, "argv", ["jumpbot", "robots"])
    monkeypatch.delenv("JUMPBOT_TRACEBACK", raising=False)
    assert main() == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "internal error: AttributeError" in err
    assert "Traceback" not in err and "JUMPBOT_TRACEBACK" in err
    with pytest.raises(AttributeError):  # called from Python (tests): the real exception
        main(["robots"])


# --------------------------------------------------------------------------------------
# make bench's runner: a missed target shows in the summary and the exit status
# --------------------------------------------------------------------------------------

def _bench_runner(tmp_path, monkeypatch):
    import importlib.util
    from pathlib import Path

    root = Path(__file__).resolve().parent.parent
    spec = importlib.util.spec_from_file_location("bench_run", root / "bench" / "run.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    (tmp_path / "bench_miss.py").write_text(
        "import os, sys\nprint('single-state target PASS')\nprint('batch target FAIL: 3x')\n"
        "sys.exit(1 if os.environ.get('JUMPBOT_BENCH_STRICT') == '1' else 0)\n")
    (tmp_path / "bench_good.py").write_text("print('target PASS')\n")
    (tmp_path / "bench_crash.py").write_text("raise SystemExit(3)\n")
    monkeypatch.setattr(mod, "HERE", tmp_path)
    return mod


def test_bench_runner_fails_on_a_missed_target(tmp_path, monkeypatch, capsys):
    mod = _bench_runner(tmp_path, monkeypatch)
    assert mod.main(["good"]) == 0
    assert "ok" in capsys.readouterr().out
    assert mod.main(["miss", "good"]) == 1
    out = capsys.readouterr().out
    summary = out.split("=== summary")[1]
    assert "bench_miss.py" in summary and "target missed" in summary
    assert "batch target FAIL" in summary and " ok " not in summary.split("bench_miss.py")[1]
    # --report-only: reported, exit 0; a crash still fails
    assert mod.main(["miss", "--report-only"]) == 0
    assert "target missed" in capsys.readouterr().out.split("=== summary")[1]
    assert mod.main(["crash", "--report-only"]) == 1
    assert "FAILED (exit 3)" in capsys.readouterr().out
