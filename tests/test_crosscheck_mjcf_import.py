"""A robot read from an MJCF file is replayed in MuJoCo on the file itself (issue 23, item 4):
its geoms, floor, friction and solref/solimp, with the contact body and point and the joints'
signs and offsets of the import (``robot.file_map``).

* The mapping: a file with jumpbot's own contact geometry (the rebuilt model, saved) but a
  knee axis turned over, an ankle ``ref`` and the root hinge moved off the foot tip (read
  with ``contact=("foot", (0, 0, 0))``) replays as the rebuilt model does.
* The file's own contact: ``paper``'s export with balls at the foot's ends and a changed
  solref (2 ms against 20 ms) gives two different MuJoCo runs; the rebuilt model
  (``model="rebuilt"``) of both files gives the same run. The file's friction is the
  file's: the ground's mu does not change the run.
* Refused, one line naming why: a re-rooted import, a free-joint root, a robot changed
  since it was read, ``model="file"`` for a robot from no MJCF file.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

import jumpbot
from jumpbot import crosscheck as cc
from jumpbot.errors import InputError

from .cli_run import run

ROOT = Path(__file__).resolve().parents[1]
PAPER_PROGRAM = ROOT / "examples" / "programs" / "paper_default.toml"
DURATION = 0.4


@pytest.fixture(scope="module")
def paper():
    return jumpbot.load_robot("paper")


@pytest.fixture(scope="module")
def program():
    return jumpbot.load_program(PAPER_PROGRAM)


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("mjcf")


def _replay(robot, program, **kw):
    return cc.run_mujoco(robot, program, duration=DURATION, ground=jumpbot.Ground(mu=0.8), **kw)


def _balls(paper, folder, name, solref, friction=0.8):
    """paper's export with two balls (r = 4 mm) at the foot's ends as its only foot
    contact, and ``solref`` and ``friction`` on every geom."""
    import mujoco as mj

    spec = mj.MjSpec.from_string(paper.to_mjcf())
    foot = spec.body("foot")
    capsule = next(iter(foot.geoms))
    capsule.contype = capsule.conaffinity = 0
    for x in (0.0, paper.lengths[0]):
        g = foot.add_geom()
        g.name, g.type, g.size, g.pos = f"ball{x:g}", mj.mjtGeom.mjGEOM_SPHERE, [0.004, 0, 0], \
            [x, 0.0, 0.0]
        g.mass, g.contype, g.conaffinity = 0.0, 0, 1
    for g in spec.geoms:
        g.solref = list(solref)
        g.friction = [friction, 0.005, 0.0001]
    path = folder / f"{name}.xml"
    path.write_text(spec.to_xml())
    return jumpbot.load_robot(path)


def test_the_file_maps_to_jumpbot_coordinates(paper, program, folder):
    spec, _, _ = cc._rebuilt_spec(paper, cc.MujocoSettings(), 0.8)
    spec.joint("knee").axis = [0.0, 0.0, -1.0]    # the file's knee turns the other way
    spec.joint("ankle").ref = 0.3                  # and the ankle's zero is elsewhere
    spec.joint("root_z").pos = [0.03, 0.0, 0.0]   # the root hinge mid-foot, not at the tip
    path = folder / "mapped.xml"
    path.write_text(spec.to_xml())
    robot = jumpbot.load_robot(path, contact=("foot", (0.0, 0.0, 0.0)))
    fm = robot.file_map
    assert fm.signs == (1.0, -1.0) and fm.offsets[0] == pytest.approx(-0.3)
    assert np.allclose(robot.lengths, paper.lengths)
    rebuilt = _replay(paper, program)
    own = _replay(robot, program)
    assert own.model == str(path) and rebuilt.model == "rebuilt"
    assert own.outcome == rebuilt.outcome == "stands"
    assert own.times("liftoff") == pytest.approx(rebuilt.times("liftoff"), abs=2e-4)
    assert own.com_pos[:, 1].max() == pytest.approx(rebuilt.com_pos[:, 1].max(), rel=1e-5)
    assert own.q.shape == rebuilt.q.shape
    assert np.max(np.abs(own.q - rebuilt.q)) < 1e-3
    assert np.max(np.abs(own.foot_pos - rebuilt.foot_pos)) < 1e-4


def test_the_file_keeps_its_own_geoms_and_contact(paper, program, folder):
    stiff = _balls(paper, folder, "stiff", (0.002, 1.0))
    soft = _balls(paper, folder, "soft", (0.02, 1.0))
    model = cc.mujoco_model(stiff)
    import mujoco as mj

    ball = mj.mj_name2id(model, mj.mjtObj.mjOBJ_GEOM, "ball0")
    assert ball >= 0 and model.geom_solref[ball].tolist() == [0.002, 1.0]
    assert cc.mujoco_model(soft).geom_solref[ball].tolist() == [0.02, 1.0]
    a, b = _replay(stiff, program), _replay(soft, program)
    assert a.model == str(folder / "stiff.xml")
    # the soft contact stores the push-off as penetration: the foot sinks at its toe, where
    # the program's CoP limit holds the centre of pressure in the rigid model, rolls and
    # lifts off 8.6 ms later than the stiff one, and comes down heel first where the stiff
    # one lands on its toe (recorded: lift-off 0.1671 s against 0.1585 s; a heel strike at
    # 0.2058 s against a touchdown at 0.2114 s); both stand
    assert a.outcome == b.outcome == "stands"
    assert len(a.times("liftoff")) == len(b.times("liftoff")) == 1
    assert b.times("liftoff")[0] - a.times("liftoff")[0] == pytest.approx(0.0086, abs=5e-4)
    assert a.times("touchdown") and not b.times("touchdown") and b.times("heel_strike")
    # the rebuilt model ignores the file's contact: both files give the same run
    ra, rb = _replay(stiff, program, model="rebuilt"), _replay(soft, program, model="rebuilt")
    assert ra.model == rb.model == "rebuilt"
    assert ra.times("liftoff") == rb.times("liftoff") and np.array_equal(ra.q, rb.q)
    # the friction is the file's: the ground's mu goes to jumpbot's run only
    c = cc.run_mujoco(stiff, program, duration=DURATION, ground=jumpbot.Ground(mu=0.05))
    assert np.array_equal(c.q, a.q)


def test_check_names_the_file(paper, folder):
    robot = _balls(paper, folder, "named", (0.002, 1.0))
    chk = cc.mujoco(robot, PAPER_PROGRAM, duration=DURATION)
    assert chk.mujoco.model == str(folder / "named.xml")
    assert "the robot's own MJCF file" in chk.to_markdown()
    assert f"the contacts of {folder / 'named.xml'}" in chk.summary_lines()[0]


def test_cli_replays_the_file(capsys, paper, folder, tmp_path):
    robot = _balls(paper, folder, "cli", (0.002, 1.0))
    out = tmp_path / "jump"
    code, stdout, err = run(capsys, "jump", "--robot", robot.source, "--program",
                            str(PAPER_PROGRAM), "--duration", str(DURATION), "--no-gif",
                            "--check-mujoco", "--out", str(out))
    assert code == 0, err
    assert f"the contacts of {robot.source}" in stdout
    assert "the robot's own MJCF file" in (out / "mujoco_check.md").read_text()


def _one_line(exc_info, *words):
    msg = str(exc_info.value)
    assert "\n" not in msg, msg
    for w in words:
        assert w in msg, msg


def test_a_rerooted_import_is_refused(paper, program, folder):
    path = folder / "whole.xml"
    path.write_text(paper.to_mjcf())
    robot = jumpbot.load_robot(path, contact="thigh")
    assert robot.file_map.rerooted
    with pytest.raises(InputError) as exc:
        cc.mujoco_model(robot)
    _one_line(exc, "re-rooted", "'thigh'", "model='rebuilt'")
    with pytest.raises(InputError) as exc:
        _replay(robot, program)
    _one_line(exc, "re-rooted")
    cc.mujoco_model(robot, model="rebuilt")   # jumpbot's export of it still compiles


def test_a_free_root_is_refused(paper, folder):
    text = paper.to_mjcf().replace(
        '<joint name="root_x" type="slide" axis="1 0 0"/><joint name="root_y" type="slide" '
        'axis="0 1 0"/><joint name="root_z" type="hinge" axis="0 0 1"/>', '<freejoint/>')
    assert "<freejoint/>" in text
    path = folder / "free.xml"
    path.write_text(text)
    with pytest.raises(InputError) as exc:
        cc.mujoco_model(jumpbot.load_robot(path))
    _one_line(exc, "a free joint", "planar root")


def test_a_changed_robot_is_refused(paper, folder):
    robot = _balls(paper, folder, "changed", (0.002, 1.0))
    links = (dataclasses.replace(robot.links[0], mass=2 * robot.links[0].mass),
             *robot.links[1:])
    heavier = dataclasses.replace(robot, links=links)
    with pytest.raises(InputError) as exc:
        cc.mujoco_model(heavier)
    _one_line(exc, "link 'foot'", "changed since it was read")


def test_model_file_needs_an_mjcf_robot(paper):
    with pytest.raises(InputError) as exc:
        cc.mujoco_model(paper, model="file")
    _one_line(exc, "not read from an MJCF file")
    with pytest.raises(InputError) as exc:
        cc.mujoco_model(paper, model="mine")
    _one_line(exc, "model = 'mine'", "auto, file, rebuilt")
    with pytest.raises(InputError) as exc:
        cc.sweep(paper, PAPER_PROGRAM, model="file")
    _one_line(exc, "the sweep varies solref")


def test_cli_refuses_a_rerooted_file_before_any_run(capsys, paper, tmp_path):
    path = tmp_path / "whole.xml"
    path.write_text(paper.to_mjcf())
    for cmd in ("jump", "plan"):
        code, _, err = run(capsys, cmd, "--robot", str(path), "--contact-body", "thigh",
                           "--check-mujoco", "--out", str(tmp_path / cmd))
        assert code == 2, err
        lines = [x for x in err.splitlines() if "error" in x]
        assert len(lines) == 1 and "re-rooted" in lines[0], err
        assert not (tmp_path / cmd).exists()
