"""Exported robots (jumpbot.robot_files.to_mjcf / to_urdf) loaded by MuJoCo and Pinocchio.

The exported MJCF is read by ``mujoco.MjModel.from_xml_string`` (qpos = qvel = (x_tip,
y_tip, theta_1, q_1..)), the exported URDF by ``pinocchio.buildModelFromXML`` (planar root:
q = (x, y, cos theta_1, sin theta_1, ..), a continuous joint as (cos q_i, sin q_i); gravity
set by hand). On the built-ins and seeded random chains (tests/reference/chains.py, with
random limits and actuators added), several random states each, coordinate-free checks to
1e-9 (tests/reference/tolerance.py):

* mass matrix: 1/2 v^T M v of a random velocity against jumpbot's kinetic energy of the
  same motion (absolute rates and the COM velocity, taken from the reference);
* bias forces: the accelerations under zero torque (and under random joint torques) as
  absolute angular accelerations, and (Pinocchio) the COM acceleration (0, -g);
* the joint limits and actuator limits read back from the loaded models.
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np
import pinocchio as pin
import pytest

import jumpbot
from jumpbot.robot_files import URDF_INF, to_mjcf, to_urdf
from tests.reference.chains import random_state, reference_robots
from tests.reference.tolerance import close

STATES = 4


def with_limits(robot, seed):
    """``robot`` with random joint limits (both sides, one side, none) and actuators."""
    rng = np.random.default_rng([seed, robot.n, 5])
    joints = []
    for k, j in enumerate(robot.joints):
        kind = (k + seed) % 4
        lo = float(rng.uniform(-2.5, -0.1)) if kind in (0, 1) else None
        hi = float(rng.uniform(0.1, 2.5)) if kind in (0, 2) else None
        act = (jumpbot.Actuator(float(rng.uniform(0.1, 50)), float(rng.uniform(1, 30)))
               if k % 2 == 0 else None)
        joints.append(dataclasses.replace(j, lower=lo, upper=hi, actuator=act))
    return dataclasses.replace(robot, joints=tuple(joints))


ROBOTS = [(name, r if name in ("paper", "humanoid4") else with_limits(r, k))
          for k, (name, r) in enumerate(reference_robots())]
IDS = [name for name, _ in ROBOTS]
ROBOT_LIST = [r for _, r in ROBOTS]


def rng_for(robot, salt):
    return np.random.default_rng([salt, 911, robot.n, int(robot.total_mass * 1e6) % (2**31)])


# -- MuJoCo ---------------------------------------------------------------------------------

def mj_load(robot):
    model = mujoco.MjModel.from_xml_string(to_mjcf(robot))
    data = mujoco.MjData(model)
    return model, data


def mj_forward(model, data, qpos, qvel, qfrc):
    # no constraints (floor contact, joint limits): the free dynamics of the chain
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    data.qpos[:] = qpos
    data.qvel[:] = qvel
    data.qfrc_applied[:] = qfrc
    data.ctrl[:] = 0.0
    mujoco.mj_forward(model, data)
    M = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, M)
    mujoco.mj_subtreeVel(model, data)
    link1 = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, robot_link1(model))
    return data.qacc.copy(), M, data.subtree_linvel[link1][:2].copy()


def robot_link1(model):
    return mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, 1)


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_mjcf_dynamics(robot):
    model, data = mj_load(robot)
    n = robot.n
    assert (model.nq, model.nv) == (n + 2, n + 2)
    assert np.allclose(model.opt.gravity, [0.0, -robot.gravity, 0.0], rtol=0, atol=0)
    rng = rng_for(robot, 1)
    for k in range(STATES):
        theta, omega, tau = random_state(rng, robot)
        if k == 0:
            tau = np.zeros(n - 1)
        qpos = np.concatenate([rng.uniform(-1, 1, 2), theta[:1], np.diff(theta)])
        qvel = np.concatenate([rng.uniform(-3, 3, 2), omega[:1], np.diff(omega)])
        qacc, M, v_cm = mj_forward(model, data, qpos, qvel, np.r_[0.0, 0.0, 0.0, tau])
        close(jumpbot.kinetic_energy(robot, theta, omega, v_cm), 0.5 * qvel @ M @ qvel)
        close(M[:2, :2], robot.total_mass * np.eye(2))
        res = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
        close(res.alpha, np.cumsum(qacc[2:]), floor=1.0)


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_mjcf_limits_and_actuators(robot):
    model, _ = mj_load(robot)
    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_JOINT, i) for i in range(model.njnt)]
    assert names[3:] == [j.name for j in robot.joints]
    assert list(model.jnt_type[:3]) == [mujoco.mjtJoint.mjJNT_SLIDE] * 2 + [
        mujoco.mjtJoint.mjJNT_HINGE]
    assert np.array_equal(model.jnt_axis[:3], np.eye(3))
    assert np.array_equal(model.jnt_axis[3:], np.tile([0.0, 0.0, 1.0], (robot.n - 1, 1)))
    for i, j in enumerate(robot.joints):
        jid = 3 + i
        limited = j.lower is not None or j.upper is not None
        assert bool(model.jnt_limited[jid]) == limited
        if limited:
            lo, hi = model.jnt_range[jid]
            assert lo == (-math.inf if j.lower is None else j.lower)
            assert hi == (math.inf if j.upper is None else j.upper)
    acts = [j for j in robot.joints if j.actuator is not None]
    assert model.nu == len(acts)
    for a, j in enumerate(acts):
        s = j.actuator.stall_torque
        assert model.actuator_trnid[a, 0] == mujoco.mj_name2id(
            model, mujoco.mjtObj.mjOBJ_JOINT, j.name)
        assert model.actuator_gear[a, 0] == 1.0
        assert list(model.actuator_ctrlrange[a]) == [-s, s]
        assert list(model.actuator_forcerange[a]) == [-s, s]
        assert model.actuator_ctrllimited[a] and model.actuator_forcelimited[a]
        nid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_NUMERIC, f"no_load_speed:{j.name}")
        assert model.numeric_data[model.numeric_adr[nid]] == j.actuator.no_load_speed


def test_mjcf_motor_drives_its_joint_and_robot_lands_on_floor():
    robot = jumpbot.load_robot("paper")
    model, data = mj_load(robot)
    data.ctrl[:] = [0.5, -5.0]  # the second clipped to the stall torque
    mujoco.mj_forward(model, data)
    close(data.qfrc_actuator, [0.0, 0.0, 0.0, 0.5, -robot.joints[1].actuator.stall_torque])
    # simulable: dropped upright from 5 cm, it falls onto the floor plane and stays above it
    mujoco.mj_resetData(model, data)
    data.qpos[:] = [0.0, 0.05, math.pi / 2, 0.0, 0.0]
    for _ in range(1000):
        mujoco.mj_step(model, data)
    assert np.isfinite(data.qpos).all()
    sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "foot_tip")
    assert data.ncon >= 1
    assert data.site_xpos[sid][1] > -0.01
    assert data.qpos[1] < 0.05


# -- Pinocchio ------------------------------------------------------------------------------

def pin_load(robot):
    model = pin.buildModelFromXML(to_urdf(robot))
    model.gravity.linear = np.array([0.0, -robot.gravity, 0.0])
    return model, model.createData()


def pin_q(model, theta, foot):
    """Pinocchio's q for absolute angles ``theta`` and the foot tip at ``foot``."""
    q = np.zeros(model.nq)
    q[:2] = foot
    q[2:4] = math.cos(theta[0]), math.sin(theta[0])
    rel = np.diff(theta)
    for i, jm in enumerate(model.joints[2:]):
        if jm.nq == 2:
            q[jm.idx_q:jm.idx_q + 2] = math.cos(rel[i]), math.sin(rel[i])
        else:
            q[jm.idx_q] = rel[i]
    return q


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_urdf_dynamics(robot):
    model, data = pin_load(robot)
    n = robot.n
    assert model.nv == n + 2
    rng = rng_for(robot, 2)
    for k in range(STATES):
        theta, _, tau = random_state(rng, robot)
        if k == 0:
            tau = np.zeros(n - 1)
        q = pin_q(model, theta, rng.uniform(-1, 1, 2))
        v = np.concatenate([rng.uniform(-3, 3, 2), rng.uniform(-10, 10, n)])
        omega = np.cumsum(v[2:])
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        pin.centerOfMass(model, data, q, v)
        v_cm = data.vcom[0][:2].copy()
        close(jumpbot.kinetic_energy(robot, theta, omega, v_cm), 0.5 * v @ M @ v)
        a = pin.aba(model, data, q, v, np.r_[0.0, 0.0, 0.0, tau])
        res = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
        close(res.alpha, np.cumsum(a[2:]), floor=1.0)
        pin.centerOfMass(model, data, q, v, a)
        close(data.acom[0][:2], [0.0, -robot.gravity], floor=1.0)
        # Pinocchio's own absolute angles agree with jumpbot's
        pin.forwardKinematics(model, data, q)
        for i in range(n):
            R = data.oMi[i + 1].rotation
            assert abs(math.remainder(math.atan2(R[1, 0], R[0, 0]) - theta[i], 2 * math.pi)) \
                < 1e-12


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_urdf_limits_and_actuators(robot):
    model, _ = pin_load(robot)
    assert list(model.names)[1:] == ["root"] + [j.name for j in robot.joints]
    assert model.joints[1].shortname() == "JointModelPlanar"
    big = float(URDF_INF)
    for i, j in enumerate(robot.joints):
        jm = model.joints[2 + i]
        limited = j.lower is not None or j.upper is not None
        assert jm.shortname() == ("JointModelRZ" if limited else "JointModelRUBZ")
        if limited:
            assert model.lowerPositionLimit[jm.idx_q] == (-big if j.lower is None else j.lower)
            assert model.upperPositionLimit[jm.idx_q] == (big if j.upper is None else j.upper)
        if j.actuator is not None:
            assert model.effortLimit[jm.idx_v] == j.actuator.stall_torque
            assert model.velocityLimit[jm.idx_v] == j.actuator.no_load_speed
        elif limited:
            assert model.effortLimit[jm.idx_v] == big


def test_names_that_clash_or_need_escaping():
    data = {"name": 'odd <"&> robot', "links": [
        {"name": "world", "length": 0.3, "com_ratio": 0.4, "mass": 1.0, "inertia": 0.01},
        {"name": "a<&>'\"", "length": 0.2, "com_ratio": 0.5, "mass": 0.5, "inertia": 0.002}],
        "joints": [{"name": "root", "lower": -1.0, "upper": 1.0,
                    "actuator": {"stall_torque": 2.0, "no_load_speed": 5.0}}]}
    robot = jumpbot.robot_from_dict(data)
    model = pin.buildModelFromXML(to_urdf(robot))
    assert list(model.names) == ["universe", "root_", "root"]
    mj = mujoco.MjModel.from_xml_string(to_mjcf(robot))
    assert mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_BODY, 1) == "world_"
    assert mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_BODY, 2) == "a<&>'\""
    assert mujoco.mj_id2name(mj, mujoco.mjtObj.mjOBJ_JOINT, 3) == "root"
    assert mj.nu == 1


def test_not_a_robot():
    with pytest.raises(jumpbot.errors.RobotFileError, match="must be a jumpbot.Robot"):
        to_mjcf("paper")
    with pytest.raises(jumpbot.errors.RobotFileError, match="must be a jumpbot.Robot"):
        to_urdf(None)


def test_robot_methods():
    robot = jumpbot.load_robot("humanoid4")
    assert robot.to_mjcf() == to_mjcf(robot)
    assert robot.to_urdf() == to_urdf(robot)


# -- the command line -----------------------------------------------------------------------

def cli(capsys, *argv):
    from jumpbot.cli import main

    try:
        code = main(list(argv))
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 2)
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("fmt", ["mjcf", "urdf"])
def test_cli_export_stdout(capsys, fmt):
    code, out, err = cli(capsys, "export", "--robot", "paper", "--format", fmt)
    assert code == 0, err
    robot = jumpbot.load_robot("paper")
    assert out == (to_mjcf(robot) if fmt == "mjcf" else to_urdf(robot))


def test_cli_export_file(capsys, tmp_path):
    path = tmp_path / "paper.xml"
    code, out, err = cli(capsys, "export", "--robot", "humanoid4", "--format", "mjcf",
                         "--out", str(path))
    assert code == 0, err
    assert str(path) in out
    model = mujoco.MjModel.from_xml_path(str(path))
    assert model.nq == 6
    path = tmp_path / "h.urdf"
    code, out, err = cli(capsys, "export", "--robot", "humanoid4", "--format", "urdf",
                         "--out", str(path))
    assert code == 0, err
    assert pin.buildModelFromUrdf(str(path)).nv == 6


@pytest.mark.parametrize("argv, words", [
    (["--format", "sdf"], ["invalid choice", "mjcf", "urdf"]),
    ([], ["--format"]),
    (["--format", "urdf", "--robot", "nope"], ["nope", "built-in"]),
    (["--format", "urdf", "--out", "/nonexistent-dir/x.urdf"], ["does not exist"]),
])
def test_cli_export_errors(capsys, argv, words):
    code, out, err = cli(capsys, "export", *argv)
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1
    for w in words:
        assert w in err
