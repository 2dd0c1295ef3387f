"""Every size cap of docs/limits.md answers at once with a one-line message naming it.

A robot of 10,000 links ran ``jumpbot dynamics`` for over 300 s into 8 GB; a stiff tracking
run on the SciPy path (gains of 1e12) went 30,150 steps and 250-380 s; a long run of a large
robot would allocate its output arrays for many gigabytes. Each is refused, or stopped,
within seconds now.
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest

import jumpbot
from jumpbot import (
    ControllerSettings,
    InputError,
    Joint,
    Link,
    Robot,
    RobotFileError,
    SimulationError,
)
from jumpbot.cli import main
from jumpbot.model import MAX_LINKS, robot_from_dict
from jumpbot.options import Solver
from jumpbot.sim import stepping


def _chain(n: int) -> Robot:
    """A chain of n equal links, 0.33 m and 0.35 kg in all (paper's size)."""
    length, mass = 0.33 / n, 0.35 / n
    links = tuple(Link(f"l{i}", length, 0.5, mass, mass * length**2 / 6) for i in range(n))
    return Robot(f"chain{n}", links, tuple(Joint(f"j{i}") for i in range(n - 1)))


def _chain_toml(n: int) -> str:
    length, mass = 0.33 / n, 0.35 / n
    parts = [f'name = "chain{n}"']
    for i in range(n):
        parts.append(f'[[links]]\nname = "l{i}"\nlength = {length!r}\ncom_ratio = 0.5\n'
                     f"mass = {mass!r}\ninertia = {mass * length**2 / 6!r}")
    parts += [f'[[joints]]\nname = "j{i}"' for i in range(n - 1)]
    return "\n".join(parts) + "\n"


def _one_line(msg: str) -> str:
    assert "\n" not in msg.strip(), msg
    return msg


# ----------------------------------------------------------------------------- links

def test_a_robot_over_the_link_cap_is_refused_at_once():
    n = MAX_LINKS + 1
    links = tuple(Link(f"l{i}", 0.01, 0.5, 0.01, 1e-6) for i in range(n))
    joints = tuple(Joint(f"j{i}") for i in range(n - 1))
    t0 = time.perf_counter()
    with pytest.raises(RobotFileError) as info:
        Robot("big", links, joints)
    assert time.perf_counter() - t0 < 1.0
    msg = _one_line(str(info.value))
    assert f"{n} links" in msg and f"the {MAX_LINKS} a robot may have" in msg
    assert "MAX_LINKS" in msg
    # a file is refused before a Link is built
    import tomllib

    with pytest.raises(RobotFileError, match=f"{n} links, more than the {MAX_LINKS}"):
        robot_from_dict(tomllib.loads(_chain_toml(n)), "big.toml")


def test_a_robot_at_the_link_cap_is_built_and_its_dynamics_answer():
    robot = _chain(MAX_LINKS)
    t0 = time.perf_counter()
    res = jumpbot.forward_dynamics(robot, "stance", np.full(robot.n, np.pi / 2),
                                   np.zeros(robot.n), np.zeros(robot.n - 1))
    assert np.all(np.isfinite(res.alpha))
    assert time.perf_counter() - t0 < 30.0  # measured about 0.1 s


def test_the_cli_refuses_a_huge_robot_file_in_one_line(tmp_path):
    f = tmp_path / "huge.toml"
    f.write_text(_chain_toml(10_000))
    theta = ",".join(["1.5"] * 10_000)
    t0 = time.monotonic()
    r = subprocess.run([sys.executable, "-m", "jumpbot", "dynamics", "--robot", str(f),
                        "--phase", "flight", "--theta", theta], capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 2, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert "10000 links, more than the 100 a robot may have" in r.stderr
    assert time.monotonic() - t0 < 120  # the run this replaces was over 300 s


# ------------------------------------------------------------ SciPy integration steps

STIFF = ControllerSettings("computed_torque", Kp=1e12, Kv=1e6)


def test_the_scipy_path_caps_its_steps_unless_max_steps_is_given():
    assert stepping.scipy_step_cap(Solver()) == stepping.SCIPY_MAX_STEPS
    assert stepping.scipy_step_cap(Solver(max_steps=123)) == 123
    # an entry point with a default solver of its own (simulate_flight: 10^6 steps)
    assert stepping.scipy_step_cap(Solver(max_steps=10**6), default=10**6) == \
        stepping.SCIPY_MAX_STEPS
    assert stepping.SCIPY_MAX_STEPS <= 10_000  # about 20 s of CPU on paper


def test_a_stiff_scipy_run_stops_at_the_step_cap_with_where_and_how_far(monkeypatch):
    monkeypatch.setattr(stepping, "SCIPY_MAX_STEPS", 200)  # the real cap: same path, longer
    t0 = time.perf_counter()
    with pytest.raises(SimulationError) as info:
        jumpbot.track("paper", STIFF, duration=1.0, solver=Solver(method="DOP853",
                                                                   t_eval=np.linspace(0, 1, 2001)))
    assert time.perf_counter() - t0 < 60.0
    msg = _one_line(str(info.value))
    assert "on the flat plant" in msg and "after 200 steps" in msg, msg
    assert "took its 200 steps" in msg and "reached only t = " in msg and "of 1 s" in msg
    assert "stiff" in msg and "above the default cap 200" in msg
    assert 0 < info.value.t < 1.0
    part = info.value.partial  # what was computed is kept
    assert part.t.size >= 1 and part.t[-1] <= info.value.t and part.q.shape[1] == 2


def test_a_max_steps_given_is_taken_on_the_scipy_path():
    with pytest.raises(SimulationError, match="took its 30 steps") as info:
        jumpbot.track("paper", STIFF, duration=1.0, solver=Solver(method="DOP853",
                                                                   max_steps=30))
    assert "above the default cap" not in str(info.value)


# ------------------------------------------------------------------- output memory

def test_output_arrays_over_the_memory_cap_are_refused_before_the_run():
    robot = _chain(MAX_LINKS)
    t0 = time.perf_counter()
    with pytest.raises(InputError) as info:
        jumpbot.track(robot, duration=2000.0)  # 200,001 samples of 100 links: ~4 GB
    assert time.perf_counter() - t0 < 30.0
    msg = _one_line(str(info.value))
    assert "200,001 output samples" in msg and "GB" in msg and "MAX_OUTPUT_BYTES" in msg
    stepping.check_output_size(200_001, 60, "track")  # paper's size: far below


def test_the_memory_cap_is_the_cli_error_too(capsys, tmp_path):
    f = tmp_path / "chain.toml"
    f.write_text(_chain_toml(MAX_LINKS))
    code = main(["track", "--robot", str(f), "--duration", "2000"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1 and "MAX_OUTPUT_BYTES" in err, err


# ----------------------------------------------------------------------------- design steps

def test_the_default_program_refuses_a_robot_over_its_design_cap_at_once():
    from jumpbot.program_design import MAX_DESIGN_LINKS

    t0 = time.perf_counter()
    with pytest.raises(InputError) as exc:
        jumpbot.default_program(_chain(MAX_DESIGN_LINKS + 1))
    assert time.perf_counter() - t0 < 1.0
    msg = _one_line(str(exc.value))
    assert f"{MAX_DESIGN_LINKS + 1} links" in msg and "MAX_DESIGN_LINKS" in msg
    assert "--program" in msg


def test_the_planner_refuses_a_robot_over_its_cap_at_once():
    from jumpbot.planning import plan
    from jumpbot.planning.plan import MAX_PLAN_LINKS

    t0 = time.perf_counter()
    with pytest.raises(InputError) as exc:
        plan(_chain(MAX_PLAN_LINKS + 1), "height")
    assert time.perf_counter() - t0 < 1.0
    msg = _one_line(str(exc.value))
    assert f"{MAX_PLAN_LINKS + 1} links" in msg and "MAX_PLAN_LINKS" in msg


def test_a_jump_over_the_memory_cap_is_refused_before_the_run(monkeypatch):
    """The whole-jump simulator checks its output arrays as track does (a 100-link robot
    for 500 s would keep about 10 GB); here the cap is lowered for paper's 1.5 s."""
    robot = jumpbot.load_robot("paper")
    program = jumpbot.default_program(robot)   # it simulates its candidates: before the cap
    monkeypatch.setattr(stepping, "MAX_OUTPUT_BYTES", 1e5)
    t0 = time.perf_counter()
    with pytest.raises(InputError) as exc:
        jumpbot.jump(robot, program, duration=1.5)
    assert time.perf_counter() - t0 < 5.0
    msg = _one_line(str(exc.value))
    assert "jump of paper for 1.5 s" in msg and "MAX_OUTPUT_BYTES" in msg
