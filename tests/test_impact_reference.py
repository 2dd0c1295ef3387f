"""The impact map against references nobody here wrote: Pinocchio's impulseDynamics and a
closed form for a falling rod.

Pinocchio (tests/reference/pinocchio_model.py: planar base PX, PY, RZ at the foot tip,
then RZ joints) solves the same impact with its own rigid-body algorithms: CRBA for the
mass matrix, the frame Jacobian of "foot_tip" as the constraint rows (the y row alone for
the frictionless model, both rows for sticking) and ``restitution_coefficient``. We compare
coordinate-free quantities: the absolute angular velocities, the foot-tip and COM
velocities after, the impulse, and the impulse through every joint (the momentum change of
the subtree above it, from Pinocchio's subtree centres of mass).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.coordinates import from_flight_coordinates, to_flight_coordinates
from jumpbot.impact_map import impact
from jumpbot.kinematics import com_position, foot_velocity
from tests.reference.flight_coordinates import impact_flight_coordinates
from tests.reference.pinocchio_model import build_model, to_pinocchio

ALGEBRA = 1e-9  # two different exact algorithms in double precision (issue 3: to 1e-9)


def random_robot(rng: np.random.Generator, n: int) -> jumpbot.Robot:
    links = []
    for i in range(n):
        length = rng.uniform(0.05, 0.6)
        mass = rng.uniform(0.05, 5.0)
        links.append({"name": f"l{i}", "length": length, "com_ratio": rng.uniform(0.0, 1.0),
                      "mass": mass, "inertia": mass * length**2 * rng.uniform(0.01, 0.2)})
    joints = [{"name": f"j{i}"} for i in range(n - 1)]
    return jumpbot.robot_from_dict({"name": f"random{n}", "gravity": 9.81, "links": links,
                                    "joints": joints})


def approaching_state(rng, robot, speed=None):
    """A flight state whose foot tip moves into the ground at ``speed`` (m/s)."""
    n = robot.n
    theta = rng.uniform(-np.pi, np.pi, n)
    omega = rng.normal(0.0, 2.0, n)
    v = rng.normal(0.0, 1.0, 2)
    vf = foot_velocity(robot, theta, omega, v)
    s = rng.uniform(0.05, 3.0) if speed is None else speed
    v = v + np.array([0.0, -s - vf[1]])
    return theta, omega, v


def _pinocchio_impact(robot, theta, omega, com_vel, e, rows):
    model, data = build_model(robot)
    vf = foot_velocity(robot, theta, omega, com_vel)
    q, v = to_pinocchio(theta, omega, foot=(0.0, 0.0), foot_vel=vf)
    fid = model.getFrameId("foot_tip")
    pin.computeJointJacobians(model, data, q)
    J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[rows, :].copy()
    dq = pin.impulseDynamics(model, data, q, v, J, e, 0.0).copy()
    impulse = data.impulse_c.copy()
    # subtree momenta before and after: joint k of Pinocchio (k >= 3) carries links k-2..n;
    # its subtree COM velocity is expressed in joint k's frame (rotate it to the world)
    def momenta(vel):
        pin.centerOfMass(model, data, q, vel, True)
        return np.array([data.mass[k] * (data.oMi[k].rotation @ data.vcom[k])[:2]
                         for k in range(model.njoints)])

    p_before = momenta(v)
    p_after = momenta(dq)
    pin.centerOfMass(model, data, q, dq, False)
    vcom_after = data.vcom[0][:2].copy()
    joint_impulses = (p_after - p_before)[4:]  # subtrees of links 2..n
    return {"omega_plus": np.cumsum(dq[2:]), "foot_vel_plus": dq[:2], "impulse": impulse,
            "com_vel_plus": vcom_after, "joint_impulses": joint_impulses}


def _check_against_pinocchio(robot, theta, omega, v, e, model_name):
    res = impact(robot, theta, omega, v, restitution=e, model=model_name)
    rows = [1] if model_name == "frictionless" else [0, 1]
    ref = _pinocchio_impact(robot, theta, omega, v, e, rows)
    scale_w = 1.0 + np.abs(ref["omega_plus"]).max()
    scale_v = 1.0 + np.abs(ref["foot_vel_plus"]).max()
    scale_f = np.abs(ref["impulse"]).max()
    assert_allclose(res.omega_plus, ref["omega_plus"], rtol=0, atol=ALGEBRA * scale_w)
    assert_allclose(res.foot_vel_plus, ref["foot_vel_plus"], rtol=0, atol=ALGEBRA * scale_v)
    assert_allclose(res.com_vel_plus, ref["com_vel_plus"], rtol=0, atol=ALGEBRA * scale_v)
    if model_name == "frictionless":
        assert_allclose(res.impulse, [0.0, ref["impulse"][0]], rtol=0, atol=ALGEBRA * scale_f)
    else:
        assert_allclose(res.impulse, ref["impulse"], rtol=0, atol=ALGEBRA * scale_f)
    assert_allclose(res.joint_impulses, ref["joint_impulses"].reshape(robot.n - 1, 2),
                    rtol=0, atol=ALGEBRA * scale_f)


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
@pytest.mark.parametrize("model_name,e", [("frictionless", 0.0), ("frictionless", 0.4),
                                          ("frictionless", 1.0), ("sticking", 0.0)])
def test_builtin_robots_match_pinocchio(name, model_name, e):
    robot = jumpbot.load_robot(name)
    rng = np.random.default_rng(abs(hash((name, model_name, e))) % 2**32)
    for _ in range(5):
        theta, omega, v = approaching_state(rng, robot)
        _check_against_pinocchio(robot, theta, omega, v, e, model_name)


@pytest.mark.parametrize("n", [1, 2, 3, 5, 7])
@pytest.mark.parametrize("model_name,e", [("frictionless", 0.0), ("frictionless", 0.7),
                                          ("sticking", 0.0)])
def test_random_chains_match_pinocchio(n, model_name, e):
    rng = np.random.default_rng(100 * n + int(10 * e) + (model_name == "sticking"))
    for _ in range(4):
        robot = random_robot(rng, n)
        theta, omega, v = approaching_state(rng, robot)
        _check_against_pinocchio(robot, theta, omega, v, e, model_name)


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
@pytest.mark.parametrize("model_name", ["frictionless", "sticking"])
def test_batch_matches_pinocchio_state_by_state(name, model_name):
    """A (4, 21) batch: the compiled batch kernel works in blocks of states (plus a tail)."""
    robot = jumpbot.load_robot(name)
    rng = np.random.default_rng(7)
    states = [approaching_state(rng, robot) for _ in range(84)]
    theta, omega, v = (np.array(x).reshape(4, 21, -1) for x in zip(*states, strict=True))
    e = rng.uniform(0, 1, (4, 21)) if model_name == "frictionless" else np.zeros((4, 21))
    res = impact(robot, theta, omega, v, restitution=e, model=model_name)
    assert res.omega_plus.shape == (4, 21, robot.n)
    assert res.joint_impulses.shape == (4, 21, robot.n - 1, 2)
    rows = [1] if model_name == "frictionless" else [0, 1]
    for idx in np.ndindex(4, 21):
        ref = _pinocchio_impact(robot, theta[idx], omega[idx], v[idx], e[idx], rows)
        scale = 1.0 + np.abs(ref["omega_plus"]).max()
        assert_allclose(res.omega_plus[idx], ref["omega_plus"], rtol=0, atol=ALGEBRA * scale)
        F = ref["impulse"] if model_name == "sticking" else [0.0, ref["impulse"][0]]
        assert_allclose(res.impulse[idx], F, rtol=0, atol=ALGEBRA * np.abs(F).max())
        assert_allclose(res.joint_impulses[idx], ref["joint_impulses"], rtol=0,
                        atol=ALGEBRA * np.abs(F).max())


@pytest.mark.parametrize("e", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("tilt", [0.1, 0.6, np.pi / 2, 2.5])
def test_uniform_rod_closed_form(e, tilt):
    """A uniform rod (I = m l^2 / 12) falling at v without spin onto one end, frictionless.

    Normal impulse (1 + e) m v / (1 + 3 cos^2 theta) (theta from horizontal); the COM's
    horizontal velocity is unchanged and the spin after is -6 P cos(theta) / (m l)
    (angular impulse about the COM, (l/2) P cos(theta), clockwise for the lower end).
    """
    m, l, v = 1.7, 0.9, 2.3
    rod = jumpbot.robot_from_dict({"name": "rod", "links": [
        {"name": "rod", "length": l, "com_ratio": 0.5, "mass": m, "inertia": m * l**2 / 12}]})
    res = impact(rod, [tilt], [0.0], [0.4, -v], restitution=e)
    P = (1 + e) * m * v / (1 + 3 * np.cos(tilt) ** 2)
    assert_allclose(res.impulse, [0.0, P], rtol=1e-13, atol=1e-15)
    assert_allclose(res.com_vel_plus, [0.4, -v + P / m], rtol=1e-13, atol=1e-13)
    assert_allclose(res.omega_plus, [-6 * P * np.cos(tilt) / (m * l)], rtol=1e-12, atol=1e-12)
    assert res.joint_impulses.shape == (0, 2)


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
@pytest.mark.parametrize("model_name,e", [("frictionless", 0.3), ("sticking", 0.0)])
def test_paper_coordinates_agree(name, model_name, e):
    """Eq. 15/21-22 in q_f with generalized.D_f and J equals the absolute-angle kernel."""
    robot = jumpbot.load_robot(name)
    rng = np.random.default_rng(3)
    for _ in range(4):
        theta, omega, v = approaching_state(rng, robot)
        com = com_position(robot, theta)
        q_f, qd_f = to_flight_coordinates(robot, theta, omega, com, v)
        qd_f_plus, F = impact_flight_coordinates(robot, q_f, qd_f, e, model_name)
        res = impact(robot, theta, omega, v, e, model_name)
        _, omega_plus, _, v_plus = from_flight_coordinates(robot, q_f, qd_f_plus)
        assert_allclose(F, res.impulse, rtol=1e-10, atol=1e-13)
        assert_allclose(omega_plus, res.omega_plus, rtol=1e-10, atol=1e-10)
        assert_allclose(v_plus, res.com_vel_plus, rtol=1e-10, atol=1e-12)
