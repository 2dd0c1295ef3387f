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
from jumpbot.robot_export import URDF_INF
from jumpbot.robot_files import to_mjcf, to_urdf
from jumpbot.servo import servo_limits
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


# -- import: load_robot("x.xml") through mujoco.MjSpec, load_robot("x.urdf") through Pinocchio --

def same_robot(a, b, tol=1e-12, skip_top_length=False):
    """``a`` and ``b`` equal to ``tol`` (relative) in every number, names and flags exact."""
    def near(x, y):
        return x == y or abs(x - y) <= tol * max(1.0, abs(x))   # x == y: inf (no limit)

    assert a.name == b.name and a.stance_pivot == b.stance_pivot and a.n == b.n
    assert near(a.gravity, b.gravity)
    for k, (x, y) in enumerate(zip(a.links, b.links, strict=True)):
        assert x.name == y.name
        assert near(x.mass, y.mass) and near(x.inertia, y.inertia), (x, y)
        if skip_top_length and k == a.n - 1:  # the top link's end lies beyond its COM: the
            # joint-to-COM distance is what the file says
            assert near(math.hypot(x.com_ratio * x.length, x.com_offset),
                        y.com_ratio * y.length) and y.com_offset == 0.0, (x, y)
        else:
            assert near(x.length, y.length) and near(x.com_ratio, y.com_ratio), (x, y)
            assert near(x.com_offset, y.com_offset), (x, y)
    for x, y in zip(a.joints, b.joints, strict=True):
        assert x.name == y.name
        for side in ("lower", "upper"):
            u, v = getattr(x, side), getattr(y, side)
            assert (u is None and v is None) or near(u, v), (x, y)
        assert (x.actuator is None) == (y.actuator is None), (x, y)
        if x.actuator is not None:
            assert near(x.actuator.stall_torque, y.actuator.stall_torque)
            assert near(x.actuator.no_load_speed, y.actuator.no_load_speed)


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_round_trip_mjcf_and_urdf(robot, tmp_path):
    path = tmp_path / "leg.xml"
    path.write_text(to_mjcf(robot))
    back = jumpbot.load_robot(path)
    assert back.source == str(path)
    same_robot(robot, back)
    path = tmp_path / "leg.urdf"
    path.write_text(to_urdf(robot))
    # URDF carries no gravity: it reads back as 9.81 m/s^2
    same_robot(dataclasses.replace(robot, gravity=9.81), jumpbot.load_robot(str(path)))


@pytest.mark.parametrize("base", ["free", "pinned"])
def test_import_mujoco_layout(base, tmp_path):
    """The reference models' own layout: the x-z plane, hinges about -y, gravity along -z."""
    from tests.reference import mujoco_model as mm

    for _, robot in reference_robots()[2:]:
        path = tmp_path / "leg.xml"
        path.write_text(mm.mjcf(robot, base))
        back = jumpbot.load_robot(path)
        # the file names its bodies link1.., and has no end point for the top link
        names = [dataclasses.replace(lk, name=f"link{i + 1}") for i, lk in enumerate(robot.links)]
        want = dataclasses.replace(robot, links=tuple(names))
        same_robot(want, back, skip_top_length=True)


def _mjcf(body2: str, root='<joint type="hinge" axis="0 0 1"/>', extra: str = "") -> str:
    return ('<mujoco model="bad"><compiler angle="radian"/><worldbody>'
            f'<body name="foot">{root}<inertial pos="0.1 0 0" mass="1" diaginertia="1 1 1"/>'
            f'{body2}</body>{extra}</worldbody></mujoco>')


_B2 = '<inertial pos="0.1 0 0" mass="1" diaginertia="1 1 1"/>'


@pytest.mark.parametrize("text, words", [
    (_mjcf(f'<body name="shin" pos="0.2 0 0"><joint name="kneeslide" type="slide"/>{_B2}</body>'),
     ["shin", "kneeslide", "one hinge"]),
    (_mjcf(f'<body name="shin" pos="0.2 0 0"><joint name="k" axis="1 0 0"/>{_B2}</body>'),
     ["'k'", "not parallel"]),
    (_mjcf(f'<body name="a" pos="0.2 0 0"><joint/>{_B2}</body>'
           f'<body name="b" pos="0.2 0 0"><joint/>{_B2}</body>'),
     ["foot", "2 child bodies", "serial chain"]),
    (_mjcf('<body name="shin" pos="0.2 0 0"><joint name="k" axis="0 0 1"/></body>'),
     ["shin", "no mass", "inertial"]),
])
def test_mjcf_refusals(tmp_path, text, words):
    path = tmp_path / "bad.xml"
    path.write_text(text)
    with pytest.raises(jumpbot.errors.RobotFileError) as exc:
        jumpbot.load_robot(path)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(str(path))
    for w in words:
        assert w in msg, msg


_INERTIAL = ('<inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="1" ixy="0" '
             'ixz="0" iyy="1" iyz="0" izz="1"/></inertial>')


def _urdf(joints: str, links: str) -> str:
    return (f'<robot name="bad"><link name="world"/><joint name="root" type="planar">'
            f'<parent link="world"/><child link="foot"/><axis xyz="0 0 1"/></joint>'
            f'<link name="foot">{_INERTIAL}</link>{links}{joints}</robot>')


def _uj(name, kind, parent, child, extra='<limit lower="-1" upper="1" effort="1" velocity="1"/>'):
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0.2 0 0"/><axis xyz="0 0 1"/>{extra}</joint>')


@pytest.mark.parametrize("text, words", [
    (_urdf(_uj("slider", "prismatic", "foot", "shin"), f'<link name="shin">{_INERTIAL}</link>'),
     ["slider", "revolute"]),
    (_urdf(_uj("a", "revolute", "foot", "l1") + _uj("b", "revolute", "foot", "l2"),
           f'<link name="l1">{_INERTIAL}</link><link name="l2">{_INERTIAL}</link>'),
     ["foot", "branches", "serial chain"]),
    (_urdf(_uj("knee", "revolute", "foot", "shin"), '<link name="shin"/>'),
     ["shin", "no mass"]),
])
def test_urdf_refusals(tmp_path, text, words):
    path = tmp_path / "bad.urdf"
    path.write_text(text)
    with pytest.raises(jumpbot.errors.RobotFileError) as exc:
        jumpbot.load_robot(str(path))
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(str(path))
    for w in words:
        assert w in msg, msg


def test_cli_reads_exported_files(capsys, tmp_path):
    path = tmp_path / "p.urdf"
    assert cli(capsys, "export", "--format", "urdf", "--out", str(path))[0] == 0
    code, out, err = cli(capsys, "robots", str(path))
    assert code == 0, err
    assert '"crus"' in out
    bad = tmp_path / "bad.xml"
    bad.write_text("<mujoco><worldbody><body/></worldbody>")
    code, out, err = cli(capsys, "robots", str(bad))
    assert code == 2 and len(err.strip().splitlines()) == 1 and "bad.xml" in err


# A hand-written URDF in the ROS layout: the chain in the x-z plane, gravity along -z, a
# prismatic-prismatic-revolute root, links that hang along their frames' -z axes, turned
# origins and one joint about the opposite axis (its angle and limits flip sign).
_ROS_URDF = """<robot name="ros_leg">
  <link name="world"/>
  <link name="rail_x"/><link name="rail_z"/>
  <joint name="px" type="prismatic"><parent link="world"/><child link="rail_x"/>
    <axis xyz="1 0 0"/><limit lower="-10" upper="10" effort="100" velocity="10"/></joint>
  <joint name="pz" type="prismatic"><parent link="rail_x"/><child link="rail_z"/>
    <axis xyz="0 0 1"/><limit lower="-10" upper="10" effort="100" velocity="10"/></joint>
  <joint name="pitch" type="continuous"><parent link="rail_z"/><child link="foot"/>
    <origin xyz="0 0 0" rpy="0 0.3 0"/><axis xyz="0 1 0"/></joint>
  <link name="foot"><inertial><origin xyz="0 0 -0.04"/><mass value="0.3"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.01"/></inertial></link>
  <joint name="ankle" type="revolute"><parent link="foot"/><child link="shin"/>
    <origin xyz="0 0 -0.1" rpy="0 -0.2 0"/><axis xyz="0 1 0"/>
    <limit lower="-1.0" upper="0.5" effort="3" velocity="7"/></joint>
  <link name="shin"><inertial><origin xyz="0 0 -0.15" rpy="0.1 0.2 0.3"/><mass value="1.2"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.011" iyz="0" izz="0.02"/></inertial></link>
  <joint name="knee" type="revolute"><parent link="shin"/><child link="thigh"/>
    <origin xyz="0 0 -0.3" rpy="0 0.5 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.2" upper="1.9" effort="5" velocity="9"/></joint>
  <link name="thigh"><inertial><origin xyz="0 0 -0.1"/><mass value="2.5"/>
    <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.05"/></inertial></link>
  <joint name="thigh_tip_joint" type="fixed"><parent link="thigh"/><child link="thigh:tip"/>
    <origin xyz="0 0 -0.35"/></joint>
  <link name="thigh:tip"/>
</robot>
"""


def test_import_ros_layout_agrees_with_pinocchio(tmp_path):
    path = tmp_path / "ros_leg.urdf"
    path.write_text(_ROS_URDF)
    robot = jumpbot.load_robot(path)
    assert [lk.name for lk in robot.links] == ["foot", "shin", "thigh"]
    assert [j.name for j in robot.joints] == ["ankle", "knee"]
    close([lk.length for lk in robot.links], [0.1, 0.3, 0.35])
    close([lk.com_ratio * lk.length for lk in robot.links], [0.04, 0.15, 0.1])
    close([lk.mass for lk in robot.links], [0.3, 1.2, 2.5])
    close(robot.inertias[[0, 2]], [0.002, 0.03])
    assert robot.gravity == 9.81
    # joint angles: a positive hinge about +y turns x towards -z; the plane's normal is the
    # root hinge's axis (+y), so ankle keeps its sign and knee (axis -y) flips it; the
    # origins' pitch (-0.2, +0.5) is the angle between the links at the file's zero
    close([robot.joints[0].lower, robot.joints[0].upper], [-1.2, 0.3])
    close([robot.joints[1].lower, robot.joints[1].upper], [0.5 - 1.9, 0.5 + 0.2])
    assert robot.joints[1].actuator == jumpbot.Actuator(5.0, 9.0)

    model = pin.buildModelFromUrdf(str(path))
    model.gravity.linear = np.array([0.0, 0.0, -9.81])
    data = model.createData()
    # jumpbot's plane seen from the file: y = up = +z, normal = +y, x = y x normal = -x
    ex, ey, nz = np.array([-1.0, 0, 0]), np.array([0, 0, 1.0]), np.array([0, 1.0, 0])
    rng = np.random.default_rng(7)
    tip = model.getFrameId("thigh:tip")
    for _ in range(6):
        q = pin.randomConfiguration(model, -np.ones(model.nq), np.ones(model.nq))
        q[model.joints[3].idx_q:model.joints[3].idx_q + 2] = (
            lambda a: (math.cos(a), math.sin(a)))(rng.uniform(-np.pi, np.pi))
        v = rng.uniform(-3, 3, model.nv)
        a = pin.aba(model, data, q, v, np.zeros(model.nv))
        pin.forwardKinematics(model, data, q, v, a)
        pin.updateFramePlacements(model, data)
        ends = [data.oMi[j].translation for j in (3, 4, 5)] + [data.oMf[tip].translation]
        theta = np.array([math.atan2((e1 - e0) @ ey, (e1 - e0) @ ex)
                          for e0, e1 in zip(ends[:-1], ends[1:], strict=True)])
        lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
        omega = np.array([pin.getVelocity(model, data, j, lwa).angular @ nz for j in (3, 4, 5)])
        alpha = np.array([pin.getClassicalAcceleration(model, data, j, lwa).angular @ nz
                          for j in (3, 4, 5)])
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        pin.centerOfMass(model, data, q, v)
        v_cm = np.array([data.vcom[0] @ ex, data.vcom[0] @ ey])
        close(jumpbot.kinetic_energy(robot, theta, omega, v_cm), 0.5 * v @ M @ v)
        res = jumpbot.forward_dynamics(robot, "flight", theta, omega, np.zeros(2))
        close(res.alpha, alpha, floor=1.0)


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
def test_import_free_root(name, tmp_path):
    """A free (6-D floating) root instead of the planar one reads back the same robot."""
    robot = jumpbot.load_robot(name)
    text = to_mjcf(robot)
    root = ('<joint name="root_x" type="slide" axis="1 0 0"/><joint name="root_y" '
            'type="slide" axis="0 1 0"/><joint name="root_z" type="hinge" axis="0 0 1"/>')
    assert root in text
    (tmp_path / "f.xml").write_text(text.replace(root, '<freejoint name="root"/>'))
    same_robot(robot, jumpbot.load_robot(tmp_path / "f.xml"))
    text = to_urdf(robot)
    assert 'type="planar"' in text
    (tmp_path / "f.urdf").write_text(text.replace('type="planar"', 'type="floating"'))
    assert pin.buildModelFromUrdf(str(tmp_path / "f.urdf")).joints[1].shortname() == \
        "JointModelFreeFlyer"
    same_robot(dataclasses.replace(robot, gravity=9.81), jumpbot.load_robot(tmp_path / "f.urdf"))


# -- MJCF motors without jumpbot's no-load speed: the box limit alone --------------------

def _motor_leg(motor: str, custom: str = "") -> str:
    """A two-link MJCF leg (planar root) whose knee carries ``motor``."""
    return ('<mujoco model="leg"><compiler angle="radian"/><option gravity="0 -9.81 0"/>'
            f'<custom>{custom}</custom><worldbody>'
            '<body name="foot"><joint name="rx" type="slide" axis="1 0 0"/>'
            '<joint name="ry" type="slide" axis="0 1 0"/>'
            '<joint name="rz" type="hinge" axis="0 0 1"/>'
            '<inertial pos="0.1 0.01 0" mass="1" diaginertia="0.01 0.01 0.01"/>'
            '<body name="shin" pos="0.2 0 0"><joint name="knee" type="hinge" axis="0 0 1"/>'
            '<inertial pos="0.1 0 0" mass="1" diaginertia="0.01 0.01 0.01"/></body>'
            f'</body></worldbody><actuator>{motor}</actuator></mujoco>')


@pytest.mark.parametrize("motor, stall", [
    ('<motor joint="knee" gear="3" ctrlrange="-2 2"/>', 6.0),
    ('<motor joint="knee" gear="3" forcerange="-0.5 0.5"/>', 1.5),
    ('<motor joint="knee" gear="-3" ctrlrange="-2 2" forcerange="-0.5 0.7"/>', 1.5),
    ('<motor joint="knee" gear="2" ctrlrange="-0.1 2" forcerange="-0.5 0.5"/>', 0.2),
    ('<motor joint="knee" gear="2" ctrlrange="-0.25 4"/>', 0.5),
])
def test_mjcf_motor_without_no_load_speed_is_the_box(tmp_path, motor, stall):
    """No ``no_load_speed`` numeric: stall = gear x the largest force MuJoCo lets the motor
    exert both ways (its ctrlrange and forcerange), no torque-speed line; MuJoCo's own
    joint force at a saturated control is that stall torque."""
    path = tmp_path / "leg.xml"
    path.write_text(_motor_leg(motor))
    robot = jumpbot.load_robot(path)
    act = robot.joints[0].actuator
    assert act.stall_torque == pytest.approx(stall, rel=1e-15)
    assert act.no_load_speed == math.inf
    lo, hi = servo_limits(robot).bounds(np.array([1e3]))
    assert hi[0] == stall and lo[0] == -stall            # the box at any speed
    model = mujoco.MjModel.from_xml_path(str(path))
    data = mujoco.MjData(model)
    exerted = []
    for u in (100.0, -100.0):
        data.ctrl[0] = u
        mujoco.mj_forward(model, data)
        exerted.append(abs(data.qfrc_actuator[3]))
    assert min(exerted) == pytest.approx(stall, rel=1e-15)     # the weaker direction
    # the same file with jumpbot's numeric gets its torque-speed line back
    path.write_text(_motor_leg(motor, '<numeric name="no_load_speed:knee" data="6.5"/>'))
    assert jumpbot.load_robot(path).joints[0].actuator == jumpbot.Actuator(act.stall_torque, 6.5)


@pytest.mark.parametrize("motor, custom, words", [
    ('<motor joint="knee" gear="3"/>', "", ["actuator", "no forcerange or ctrlrange"]),
    ('<position joint="knee" kp="10" ctrlrange="-1 1"/>', "", ["no forcerange", "bias"]),
    ('<motor joint="knee" ctrlrange="-1 1"/>', '<numeric name="no_load_speed:knee" data="-2"/>',
     ["no_load_speed:knee", "-2", "> 0"]),
    ('<motor joint="knee" ctrlrange="-1 1"/>',
     '<numeric name="no_load_speed:knee" data="2 3"/>', ["no_load_speed:knee", "one number"]),
])
def test_mjcf_motor_refusals(tmp_path, motor, custom, words):
    path = tmp_path / "leg.xml"
    path.write_text(_motor_leg(motor, custom))
    with pytest.raises(jumpbot.errors.RobotFileError) as exc:
        jumpbot.load_robot(path)
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(str(path))
    for w in words:
        assert w in msg, msg


def test_box_only_actuator_round_trips(tmp_path):
    """no_load_speed = inf (the box alone) in a Robot, its dict, TOML, MJCF and URDF."""
    paper = jumpbot.load_robot("paper")
    box = jumpbot.Actuator(1.0787, math.inf)
    joints = (paper.joints[0], dataclasses.replace(paper.joints[1], actuator=box))
    robot = dataclasses.replace(paper, joints=joints)
    assert jumpbot.robot_from_dict(robot.to_dict()).joints[1].actuator == box
    mj = to_mjcf(robot)
    assert "no_load_speed:knee" not in mj and "no_load_speed:ankle" in mj
    (tmp_path / "b.xml").write_text(mj)
    same_robot(robot, jumpbot.load_robot(tmp_path / "b.xml"))
    (tmp_path / "b.urdf").write_text(to_urdf(robot))
    same_robot(dataclasses.replace(robot, gravity=9.81), jumpbot.load_robot(tmp_path / "b.urdf"))


@pytest.mark.parametrize("value, ok", [("inf", True), ("-inf", False), ("nan", False),
                                       ("0.0", False)])
def test_toml_no_load_speed_may_be_inf(tmp_path, value, ok):
    from importlib import resources

    text = resources.files("jumpbot.robots").joinpath("paper.toml").read_text()
    assert text.count("no_load_speed = 8.055") == 2
    path = tmp_path / "p.toml"
    path.write_text(text.replace("no_load_speed = 8.055", f"no_load_speed = {value}", 1))
    if ok:
        robot = jumpbot.load_robot(path)
        assert robot.joints[0].actuator.no_load_speed == math.inf
        return
    with pytest.raises(jumpbot.errors.RobotFileError) as exc:
        jumpbot.load_robot(path)
    msg = str(exc.value)
    assert "\n" not in msg and "no_load_speed" in msg and "inf" in msg and "joints[1]" in msg
