"""Robot files described from the torso down, re-rooted at the contact the user names, and a
real robot file from a pip package (gymnasium's MuJoCo ``hopper.xml``).

* Hand-written torso-down MJCF and URDF files of random chains with off-line COMs
  (``com_offset``), random hinge-axis signs and joint limits, generated here from a jumpbot
  robot R in a random reference posture: ``load_robot(path, contact=(foot, toe))`` must give
  R back to 1e-12 (lengths, COMs, offsets, inertias, limits in jumpbot's joint angles), and
  its ``file_map`` must take jumpbot's joint angles and torques to the file's.
* MuJoCo's own model of the MJCF files and Pinocchio's of the URDF files
  (tests/reference/file_model.py: ``mujoco.MjSpec``, ``pin.buildModelFromUrdf``) against
  jumpbot in every phase (flight, pinned stance, flat foot) and in the impact map
  (frictionless with restitution, sticking), to 1e-9: coordinate-free quantities (absolute
  angular accelerations, ground force, centre of pressure, kinetic energy, link COMs); the
  same for the hand-written ROS-layout URDF of tests/test_robot_files_export.py.
* ``hopper.xml`` as gymnasium ships it: refused with one line for its armature; loaded
  re-rooted at the toe with ``ignore=("armature", "damping", "actuators")`` and compared
  with MuJoCo's model of the file (armature and damping removed, contacts off) in every
  phase; ``walker2d.xml`` (two legs) is refused as a branching tree.
"""

from __future__ import annotations

import dataclasses
import math
import os

import numpy as np
import pytest

import jumpbot
from jumpbot.errors import InputError, RobotFileError
from jumpbot.servo import servo_limits
from tests.reference.chains import random_robot, random_state
from tests.reference.file_model import FileModel, PinocchioFileModel
from tests.reference.tolerance import close
from tests.test_robot_files_export import same_robot

gymnasium = pytest.importorskip("gymnasium")
ASSETS = os.path.join(os.path.dirname(gymnasium.__file__), "envs", "mujoco", "assets")
HOPPER = os.path.join(ASSETS, "hopper.xml")
WALKER = os.path.join(ASSETS, "walker2d.xml")


def _fmt(x):
    return repr(float(x))


def torso_down(robot, rng, kind="mjcf"):
    """``robot`` written from the torso down: (text, axis signs of the root and joints)."""
    n = robot.n
    # joint angles within (-2, 2) rad at the reference posture (jumpbot reads a joint's
    # zero offset into (-pi, pi])
    theta0 = rng.uniform(-np.pi, np.pi) + np.concatenate([[0.0], np.cumsum(
        rng.uniform(-2.0, 2.0, n - 1))])
    ln = robot.lengths
    P = np.vstack([[0.0, 0.0], np.cumsum(ln[:, None] * np.c_[np.cos(theta0), np.sin(theta0)],
                                         axis=0)])
    P = P + rng.uniform(-1, 1, 2)
    # frames: the torso at its hip (P_n) along its own direction; link i < n at its distal
    # joint P_{i+1}, its x axis back towards P_i
    origin = [P[i + 1] for i in range(n - 1)] + [P[n - 1]]
    angle = [theta0[i] + np.pi for i in range(n - 1)] + [theta0[n - 1]]
    signs = rng.choice([-1.0, 1.0], n)  # hinge axis +-z: the root's, then joint n-1 .. 1

    def rel(i, parent):
        c, s = math.cos(angle[parent]), math.sin(angle[parent])
        d = origin[i] - origin[parent]
        return (c * d[0] + s * d[1], -s * d[0] + c * d[1]), angle[i] - angle[parent]

    def com(i):
        lk = robot.links[i]
        if i == n - 1:
            return lk.com_ratio * lk.length, lk.com_offset
        return (1.0 - lk.com_ratio) * lk.length, -lk.com_offset

    def file_range(i):
        """File range of the hinge in link i's body (jumpbot joint i + 1, i < n - 1)."""
        j = robot.joints[i]
        c = theta0[i + 1] - theta0[i]        # jumpbot's q at the file's reference posture
        s = signs[i + 1]
        ends = [None if v is None else -s * (v - c) for v in (j.lower, j.upper)]
        if s > 0:
            ends = ends[::-1]
        return ends

    if kind == "mjcf":
        def body(i, inner):
            lk = robot.links[i]
            cx, cy = com(i)
            if i == n - 1:
                (px, py), a = (origin[i][0], origin[i][1]), angle[i]
                joints = ('<joint name="rx" type="slide" axis="1 0 0"/>'
                          '<joint name="ry" type="slide" axis="0 1 0"/>'
                          f'<joint name="rz" type="hinge" axis="0 0 {_fmt(signs[0])}"/>')
                extra = f'<site name="{lk.name}:tip" pos="{_fmt(lk.length)} 0 0"/>'
            else:
                (px, py), a = rel(i, i + 1)
                j = robot.joints[i]
                lo, hi = file_range(i)
                lim = ""
                if lo is not None or hi is not None:
                    lim = (f' limited="true" range="{_fmt(-np.inf if lo is None else lo)} '
                           f'{_fmt(np.inf if hi is None else hi)}"')
                joints = (f'<joint name="{j.name}" type="hinge" '
                          f'axis="0 0 {_fmt(signs[i + 1])}"{lim}/>')
                extra = ""
            quat = f"{_fmt(math.cos(a / 2))} 0 0 {_fmt(math.sin(a / 2))}"
            return (f'<body name="{lk.name}" pos="{_fmt(px)} {_fmt(py)} 0" quat="{quat}">'
                    f'<inertial pos="{_fmt(cx)} {_fmt(cy)} 0" mass="{_fmt(lk.mass)}" '
                    f'diaginertia="{_fmt(lk.inertia)} {_fmt(lk.inertia)} '
                    f'{_fmt(lk.inertia)}"/>{joints}{extra}{inner}</body>')

        inner = ""
        for i in range(n - 1):
            inner = body(i, inner)
        tree = body(n - 1, inner)
        return (f'<mujoco model="{robot.name}"><compiler angle="radian" autolimits="true"/>'
                f'<option gravity="0 {_fmt(-robot.gravity)} 0"/>'
                f"<worldbody>{tree}</worldbody></mujoco>"), signs
    # URDF: the same frames as joint origins (rpy about z)
    out = [f'<robot name="{robot.name}"><link name="world"/>']
    top = robot.links[n - 1]
    out.append(f'<joint name="rz" type="planar"><parent link="world"/><child link="{top.name}"/>'
               f'<origin xyz="{_fmt(origin[n - 1][0])} {_fmt(origin[n - 1][1])} 0" '
               f'rpy="0 0 {_fmt(angle[n - 1])}"/><axis xyz="0 0 {_fmt(signs[0])}"/></joint>')
    for i in range(n - 1, -1, -1):
        lk = robot.links[i]
        cx, cy = com(i)
        I = _fmt(lk.inertia)  # noqa: E741
        out.append(f'<link name="{lk.name}"><inertial><origin xyz="{_fmt(cx)} {_fmt(cy)} 0"/>'
                   f'<mass value="{_fmt(lk.mass)}"/><inertia ixx="{I}" ixy="0" ixz="0" '
                   f'iyy="{I}" iyz="0" izz="{I}"/></inertial></link>')
        if i < n - 1:
            (px, py), a = rel(i, i + 1)
            j = robot.joints[i]
            lo, hi = file_range(i)
            big = "1.7976931348623157e+308"
            limited = lo is not None or hi is not None
            limit = (f'<limit lower="{"-" + big if lo is None else _fmt(lo)}" '
                     f'upper="{big if hi is None else _fmt(hi)}" effort="{big}" '
                     f'velocity="{big}"/>') if limited else ""
            out.append(f'<joint name="{j.name}" type="{"revolute" if limited else "continuous"}">'
                       f'<parent link="{robot.links[i + 1].name}"/><child link="{lk.name}"/>'
                       f'<origin xyz="{_fmt(px)} {_fmt(py)} 0" rpy="0 0 {_fmt(a)}"/>'
                       f'<axis xyz="0 0 {_fmt(signs[i + 1])}"/>{limit}</joint>')
    out.append(f'<link name="{top.name}:tip"/><joint name="tipj" type="fixed">'
               f'<parent link="{top.name}"/><child link="{top.name}:tip"/>'
               f'<origin xyz="{_fmt(top.length)} 0 0"/></joint></robot>')
    return "".join(out), signs


def limited(robot, rng):
    """``robot`` with random joint limits (both sides, one, none), no actuators."""
    js = []
    for k, j in enumerate(robot.joints):
        lo = float(rng.uniform(-2.5, -0.1)) if k % 3 != 2 else None
        hi = float(rng.uniform(0.1, 2.5)) if k % 3 != 1 else None
        js.append(dataclasses.replace(j, lower=lo, upper=hi, actuator=None))
    return dataclasses.replace(robot, joints=tuple(js))


def mirrored(robot):
    """``robot`` seen from the other side of its plane: offsets and joint angles negated."""
    links = [dataclasses.replace(lk, com_offset=-lk.com_offset) for lk in robot.links]
    joints = [dataclasses.replace(j, lower=None if j.upper is None else -j.upper,
                                  upper=None if j.lower is None else -j.lower)
              for j in robot.joints]
    return dataclasses.replace(robot, links=tuple(links), joints=tuple(joints))


CHAINS = [(n, seed) for n, seed in ((1, 0), (2, 1), (3, 2), (4, 3), (5, 4))]


def _chain(n, seed):
    rng = np.random.default_rng([20261218, n, seed])
    return limited(random_robot(rng, n, f"td{n}", offsets=True), rng), rng


def _toe(robot):
    """Link 1's proximal end in its body's frame (torso_down: at its distal joint, x back
    towards the toe; a one-link robot is its own torso, framed at the toe)."""
    return (robot.links[0].name, (robot.links[0].length if robot.n > 1 else 0.0, 0.0, 0.0))


@pytest.mark.parametrize("n, seed", CHAINS)
def test_torso_down_mjcf_and_urdf_reroot_to_the_same_robot(n, seed, tmp_path):
    robot, rng = _chain(n, seed)
    for kind in ("mjcf", "urdf"):
        text, signs = torso_down(robot, rng, kind)
        path = tmp_path / f"leg.{'xml' if kind == 'mjcf' else 'urdf'}"
        path.write_text(text)
        back = jumpbot.load_robot(path, contact=_toe(robot))
        want = robot if kind == "mjcf" else dataclasses.replace(robot, gravity=9.81)
        if signs[0] < 0 and kind == "mjcf":  # the root hinge turns about -z: jumpbot's
            want = mirrored(want)  # plane is the mirror image (a URDF planar joint has no sign)
        same_robot(want, back, tol=1e-11)
        fm = back.file_map
        assert fm.rerooted == (n > 1) and fm.root_joint == "rz"
        assert fm.links == tuple(lk.name for lk in robot.links)
        assert fm.joints == tuple(j.name for j in robot.joints)
        # a re-rooted joint turns the other way when its axis is +z (the plane's normal is
        # the root hinge's axis): sign = -(axis sign * root axis sign)
        s0 = signs[0] if kind == "mjcf" else 1.0
        assert fm.signs == tuple(-signs[i + 1] * s0 for i in range(n - 1))
        q = rng.uniform(-1, 1, n - 1)
        close(fm.joint_angles_from_file(fm.joint_angles_to_file(q)), q, floor=1.0)
        tau = rng.uniform(-1, 1, n - 1)
        close(fm.torques_from_file(fm.torques_to_file(tau)), tau, floor=1.0)


@pytest.mark.parametrize("n, seed", CHAINS[1:])
def test_torso_down_mjcf_agrees_with_mujoco_in_every_phase(n, seed, tmp_path):
    robot, rng = _chain(n, seed)
    text, _ = torso_down(robot, rng, "mjcf")
    path = tmp_path / "leg.xml"
    path.write_text(text)
    back = jumpbot.load_robot(path, contact=_toe(robot))
    check_every_phase(back, FileModel(path, back), rng)


@pytest.mark.parametrize("n, seed", CHAINS[1:])
def test_torso_down_urdf_agrees_with_pinocchio_in_every_phase(n, seed, tmp_path):
    robot, rng = _chain(n, seed)
    text, _ = torso_down(robot, rng, "urdf")
    path = tmp_path / "leg.urdf"
    path.write_text(text)
    back = jumpbot.load_robot(path, contact=_toe(robot))
    assert back.has_com_offset
    check_every_phase(back, PinocchioFileModel(path, back), rng)


def test_ros_layout_urdf_agrees_with_pinocchio_in_every_phase(tmp_path):
    """The hand-written ROS-layout URDF (x-z plane, prismatic-prismatic-revolute root,
    turned origins, a joint about -y) in every phase and the impact map."""
    from tests.test_robot_files_export import _ROS_URDF

    path = tmp_path / "ros_leg.urdf"
    path.write_text(_ROS_URDF)
    robot = jumpbot.load_robot(path)
    check_every_phase(robot, PinocchioFileModel(path, robot), np.random.default_rng(3),
                      states=4)


def check_every_phase(robot, ref, rng, states=3):
    """jumpbot against MuJoCo's model of the file (FileModel) in every phase, to 1e-9."""
    n = robot.n
    for _ in range(states):
        theta, omega, tau = random_state(rng, robot)
        tip_vel = rng.uniform(-2, 2, 2)
        ref.set_state(theta, omega, tip_vel=tip_vel)
        # the mapping: every link's COM where MuJoCo has it, the same kinetic energy
        close(ref.link_coms(), jumpbot.kinematics.link_com_positions(robot, theta), floor=1.0)
        v_cm = jumpbot.kinematics.com_velocity(robot, theta, omega, tip_vel)
        close(jumpbot.kinetic_energy(robot, theta, omega, v_cm), ref.kinetic_energy())
        # flight
        res = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
        close(res.alpha, ref.flight(theta, omega, tau), floor=1.0)
        # pinned stance
        res = jumpbot.forward_dynamics(robot, "stance", theta, omega, tau)
        alpha, force, _ = ref.contact(theta, omega, tau)
        close(res.alpha, alpha, floor=1.0)
        close(res.ground_force, force, floor=1.0)
        # flat foot
        th, om = theta.copy(), omega.copy()
        th[0], om[0] = float(rng.integers(0, 2)) * np.pi, 0.0
        res = jumpbot.forward_dynamics(robot, "flat", th, om, tau)
        alpha, force, torque = ref.contact(th, om, tau, flat=True)
        close(res.alpha, alpha, floor=1.0)
        close(res.ground_force, force, floor=1.0)
        if force[1] > 1e-6 * robot.total_mass * robot.gravity:
            close(res.center_of_pressure, torque / force[1], floor=1.0)
        # touchdown: frictionless with restitution, and sticking
        tv = np.array([tip_vel[0], -abs(tip_vel[1]) - 0.5])
        v_cm = jumpbot.kinematics.com_velocity(robot, theta, omega, tv)
        imp = jumpbot.impact(robot, theta, omega, v_cm, 0.4)
        w_ref, lam, vp = ref.impact(theta, omega, tv, restitution=0.4)
        close(imp.omega_plus, w_ref, floor=1.0)
        close(imp.impulse, lam, floor=1.0)
        imp = jumpbot.impact(robot, theta, omega, v_cm, 0.0, model="sticking")
        w_ref, lam, vp = ref.impact(theta, omega, tv, sticking=True)
        close(imp.omega_plus, w_ref, floor=1.0)
        close(imp.impulse, lam, floor=1.0)
        close(imp.foot_vel_plus, vp, floor=1.0)
    assert n == robot.n


# -- a real robot file: gymnasium's hopper.xml -------------------------------------------------

TOE = ("foot", (0.13, 0.0, 0.1))  # the foot capsule's front end, in the foot body's frame
IGNORE = ("armature", "damping", "actuators")


def test_hopper_as_shipped_is_refused_in_one_line():
    with pytest.raises(RobotFileError) as exc:
        jumpbot.load_robot(HOPPER, contact=TOE)
    msg = str(exc.value)
    assert "\n" not in msg and "thigh_joint" in msg and "armature" in msg and "ignore=" in msg


def test_hopper_motors_load_as_the_box_limit():
    """hopper.xml's motors (gear 200, ctrlrange +-1) have no no-load speed: each joint's
    actuator is the box |tau| <= 200 N m with no torque-speed line, which is what MuJoCo
    lets the motor exert (checked on MuJoCo's model of the file)."""
    import mujoco

    robot = jumpbot.load_robot(HOPPER, contact=TOE, ignore=("armature", "damping"))
    acts = {j.name: j.actuator for j in robot.joints}
    assert all(a is not None and a.stall_torque == pytest.approx(200.0)
               and a.no_load_speed == math.inf for a in acts.values()), acts
    lim = servo_limits(robot)
    qd = np.array([-50.0, 0.0, 80.0])
    lo, hi = lim.bounds(qd)
    assert np.all(hi == 200.0) and np.all(lo == -200.0)     # at any speed
    ref = FileModel(HOPPER, robot)
    m, d = ref.model, ref.data
    d.ctrl[:] = 7.0                                          # far beyond the ctrlrange
    mujoco.mj_forward(m, d)
    for a in range(m.nu):
        jid = int(m.actuator_trnid[a, 0])
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, jid)
        assert abs(d.qfrc_actuator[m.jnt_dofadr[jid]]) == pytest.approx(
            acts[name].stall_torque, rel=1e-12)


def test_hopper_rerooted_at_the_toe():
    robot = jumpbot.load_robot(HOPPER, contact=TOE, ignore=IGNORE)
    assert [lk.name for lk in robot.links] == ["foot", "leg", "thigh", "torso"]
    assert [j.name for j in robot.joints] == ["foot_joint", "leg_joint", "thigh_joint"]
    fm = robot.file_map
    assert fm.rerooted and fm.root_joint == "rooty" and fm.root_link == 3
    # the hopper's geometry (hopper.xml): toe (0.26, 0.1) -> ankle (0, 0.1) -> knee (0, 0.6)
    # -> hip (0, 1.05) -> torso top (0, 1.45); COMs at the capsules' centres
    close(robot.lengths, [0.26, 0.5, 0.45, 0.4], floor=1.0)
    close(robot.com_ratios, [0.75, 0.5, 0.5, 0.5], floor=1.0)
    close(robot.perpendicular_offsets, np.zeros(4), floor=1.0)
    assert robot.gravity == pytest.approx(9.81)
    # the file's joint limits, mapped: foot_joint in [-45, 45] deg is q_1 in 90 +- 45 deg
    close(robot.joint_lower, np.radians([45.0, -150.0, -150.0]), floor=1.0)
    close(robot.joint_upper, np.radians([135.0, 0.0, 0.0]), floor=1.0)
    ref = FileModel(HOPPER, robot)
    check_every_phase(robot, ref, np.random.default_rng(5), states=4)


def test_hopper_file_map_drives_mujoco():
    """Torques through file_map.torques_to_file move MuJoCo's model as jumpbot predicts."""
    import mujoco

    robot = jumpbot.load_robot(HOPPER, contact=TOE, ignore=IGNORE)
    ref = FileModel(HOPPER, robot)
    rng = np.random.default_rng(8)
    theta, omega, tau = random_state(rng, robot)
    qpos, qvel = ref.set_state(theta, omega)
    m, d = ref.model, ref.data
    for name, v in robot.file_map.joint_angles_to_file(np.diff(theta)).items():
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        assert qpos[m.jnt_qposadr[jid]] == pytest.approx(v)
    d.qfrc_applied[:] = ref.joint_forces(tau)
    m.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)  # no joint-limit forces
    mujoco.mj_forward(m, d)
    qdd = robot.file_map.torques_to_file(np.diff(
        jumpbot.forward_dynamics(robot, "flight", theta, omega, tau).alpha))
    for name, v in qdd.items():
        jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        close(d.qacc[m.jnt_dofadr[jid]], v, floor=1.0)


def test_walker2d_is_refused_as_a_branching_tree():
    with pytest.raises(RobotFileError) as exc:
        jumpbot.load_robot(WALKER, contact="foot", ignore=IGNORE)
    msg = str(exc.value)
    assert "\n" not in msg and "serial chain" in msg


@pytest.mark.parametrize("contact, words", [
    ("thigh", ["middle of the chain", "'foot'", "'torso'"]),
    ("nose", ["no such body", "torso"]),
    (("foot", (0, 1)), ["contact", "(x, y, z)"]),
])
def test_bad_contacts(contact, words):
    with pytest.raises(InputError) as exc:
        jumpbot.load_robot(HOPPER, contact=contact, ignore=IGNORE)
    msg = str(exc.value)
    assert "\n" not in msg
    for w in words:
        assert w in msg, msg


def test_contact_needs_a_robot_file():
    with pytest.raises(InputError, match="MJCF and URDF files only"):
        jumpbot.load_robot("paper", contact="foot")
    with pytest.raises(InputError, match="ignore"):
        jumpbot.load_robot(HOPPER, contact=TOE, ignore=("mass",))
