"""Bad inputs that used to be read by conversion or to end in an internal error (issue 24's
"the last bad inputs"): text and booleans for numbers, '_' inside a number on the command
line, a binary program file, a program's negative gain. Each is one clear line."""

from __future__ import annotations

import numpy as np
import pytest

import jumpbot
from jumpbot.cli import main
from jumpbot.errors import InputError
from jumpbot.programs import load_program

PAPER = jumpbot.load_robot("paper")
TH, OM, V = np.array([0.8, 1.2, 1.5]), np.array([0.3, -0.2, 0.1]), np.array([0.1, -1.0])


def run(capsys, *argv):
    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("kw,word", [
    ({"restitution": "0.5"}, "restitution"),
    ({"restitution": True}, "restitution"),
    ({"restitution": np.array(["0.5"])}, "restitution"),
    ({"model": "sticking", "mu": "0.8"}, "mu"),
    ({"model": "sticking", "mu": [True]}, "mu"),
    ({"model": "sticking", "mu": True}, "mu"),
])
def test_text_and_booleans_are_not_numbers_in_the_api(kw, word):
    with pytest.raises(InputError, match=word) as info:
        jumpbot.impact(PAPER, TH, OM, V, **kw)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize("field", ["theta", "omega", "com_vel"])
@pytest.mark.parametrize("bad", ["text", "bool"])
def test_state_arrays_refuse_text_and_booleans(field, bad):
    args = {"theta": TH, "omega": OM, "com_vel": V}
    good = args[field]
    args[field] = [str(x) for x in good] if bad == "text" else [True] * len(good)
    with pytest.raises(InputError, match=f"{field} = .*not text or booleans"):
        jumpbot.impact(PAPER, args["theta"], args["omega"], args["com_vel"])


def test_numbers_still_pass_as_lists_ints_and_object_arrays():
    ref = jumpbot.impact(PAPER, TH, OM, V, 0.3)
    for theta in (TH.tolist(), np.array(TH, dtype=object)):
        r = jumpbot.impact(PAPER, theta, OM, V, 0.3)
        np.testing.assert_array_equal(r.omega_plus, ref.omega_plus)
    assert jumpbot.impact(PAPER, TH, OM, [0, -1], 1).impulse[1] > 0


@pytest.mark.parametrize("argv,word", [
    (["impact", "--robot", "paper", "--theta", "1_0,1,2", "--omega", "0,0,0",
      "--com-vel", "0,-1"], "1_0"),
    (["impact", "--robot", "paper", "--theta", "1,1,2", "--omega", "0,0,0",
      "--com-vel", "0,-1", "--restitution", "0_5"], "0_5"),
    (["plan", "--robot", "paper", "--mesh", "1_6,6,8"], "mesh"),
])
def test_underscores_inside_numbers_are_usage_errors(capsys, argv, word):
    code, out, err = run(capsys, *argv)
    assert code == 2, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and word in lines[0] and "Traceback" not in err, err


def test_a_binary_program_file_is_one_clear_line(tmp_path):
    f = tmp_path / "prog.toml"
    f.write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe")
    with pytest.raises(InputError, match="not UTF-8 text") as info:
        load_program(f)
    assert "\n" not in str(info.value)
    with pytest.raises(InputError, match="directory"):
        load_program(tmp_path)


def test_a_binary_program_file_on_the_command_line_exits_2(capsys, tmp_path):
    f = tmp_path / "prog.toml"
    f.write_bytes(b"\xff\xfe\x00garbage")
    code, out, err = run(capsys, "jump", "--robot", "paper", "--program", str(f), "--no-gif",
                         "--out", str(tmp_path / "o"))
    assert code == 2 and "not UTF-8" in err and "internal error" not in err, err


@pytest.mark.parametrize("gains", ["Kp = -400.0", "Kv = 0.0", "Kp = [400.0, -1.0]",
                                   "Kp = [[1.0, 2.0], [2.0, 1.0]]"])
def test_a_program_with_a_gain_that_is_not_positive_is_refused(tmp_path, gains):
    f = tmp_path / "prog.toml"
    f.write_text(f'[controller]\nname = "computed_torque"\n{gains}\n[[stages]]\n'
                 'reference = {kind = "step", target = [1.0, 0.3]}\n')
    with pytest.raises(InputError, match="gains must be > 0") as info:
        load_program(f)
    assert "controller.K" in str(info.value)
    f.write_text('[controller]\nname = "computed_torque"\nKp = 400.0\nKv = 40.0\n'
                 '[[stages]]\nreference = {kind = "step", target = [1.0, 0.3]}\n')
    assert np.all(np.asarray(load_program(f).controller.Kp) == 400.0)


@pytest.mark.parametrize("name,text,word", [
    ("empty.urdf", "", "XML_ERROR_EMPTY_DOCUMENT"),
    ("broken.urdf", '<robot name="x"><link name="a"/>', "XML_ERROR_PARSING"),
    ("nan.xml", '<mujoco><worldbody><body name="a"><joint type="hinge"/><inertial pos="0 0 0" '
                'mass="nan" diaginertia="1 1 1"/><body name="b" pos="1 0 0"><joint '
                'type="hinge"/><inertial pos="0 0 0" mass="1" diaginertia="1 1 1"/></body>'
                '</body></worldbody></mujoco>', "NaN"),
])
def test_a_parser_s_own_output_is_folded_into_the_one_line(capfd, tmp_path, monkeypatch,
                                                           name, text, word):
    """urdfdom's two-line "Error:" block and MuJoCo's warning no longer reach the terminal
    before jumpbot's line: they are in it; MuJoCo writes no MUJOCO_LOG.TXT."""
    monkeypatch.chdir(tmp_path)
    f = tmp_path / name
    f.write_text(text)
    capfd.readouterr()
    with pytest.raises(jumpbot.RobotFileError) as info:
        jumpbot.load_robot(f)
    out, err = capfd.readouterr()
    assert out == "" and err == "", (out, err)
    msg = str(info.value)
    assert "\n" not in msg and word in msg and "the parser said" in msg, msg
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_a_named_pipe_is_refused_not_read(tmp_path):
    """`jumpbot robots FIFO` blocked forever on the read; now it is a usage error at once
    (run in a subprocess with a timeout, so that a regression fails instead of hanging)."""
    import os
    import subprocess
    import sys

    fifo = tmp_path / "robot.toml"
    os.mkfifo(fifo)
    prog = tmp_path / "prog.toml"
    os.mkfifo(prog)
    for argv in (["robots", str(fifo)],
                 ["jump", "--robot", "paper", "--program", str(prog), "--no-gif", "--out",
                  str(tmp_path / "o")]):
        r = subprocess.run([sys.executable, "-m", "jumpbot", *argv], capture_output=True,
                           text=True, timeout=60)
        assert r.returncode == 2, r.stderr
        assert "not a regular file" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_a_trajectory_file_has_the_permissions_of_every_other_output(tmp_path):
    """trajectory.parquet was written 0600 (a mkstemp file) where every other file is 0644
    (the umask's default): it now goes through outputs.atomic_write like the rest."""
    import os
    import stat

    tr = jumpbot.simulate_flight(PAPER, (TH, OM, (0.0, 1.0), V), 0.05)
    p = tr.to_parquet(tmp_path / "trajectory.parquet")
    other = tmp_path / "other.txt"
    jumpbot.outputs.atomic_write_text(other, "x")
    assert stat.S_IMODE(os.stat(p).st_mode) == stat.S_IMODE(os.stat(other).st_mode)
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(os.stat(p).st_mode) == 0o666 & ~umask
    assert jumpbot.Trajectory.from_parquet(p).t.shape == tr.t.shape


def test_writers_through_a_symlink_and_its_target_take_one_lock(tmp_path):
    """The folder lock was per path string: a writer through a symlink and one through its
    target ran at once. The lock is now on the resolved path."""
    import os

    from jumpbot.outputs import FolderLock

    real = tmp_path / "real"
    real.mkdir()
    link = tmp_path / "link"
    os.symlink(real, link)
    first = FolderLock(link)
    first.acquire()
    try:
        with pytest.raises(InputError, match="being written by another jumpbot run"):
            FolderLock(real).acquire()
    finally:
        first.release()
    second = FolderLock(real)     # free again once released
    second.acquire()
    second.release()


def test_a_huge_plan_mesh_is_refused_at_once(capsys):
    from jumpbot.planning import collocation

    with pytest.raises(InputError, match="at most 400 intervals"):
        collocation.PlanSolver(mesh=collocation.Mesh(100_000, 100_000, 100_000))
    code, out, err = run(capsys, "plan", "--robot", "paper", "--mesh", "100000,100000,100000")
    errors = [ln for ln in err.strip().splitlines() if "error" in ln]
    assert code == 2 and len(errors) == 1 and "at most 400 intervals" in errors[0], err
    assert "Traceback" not in err
