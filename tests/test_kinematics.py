"""Kinematics and coordinates against finite differences and closed forms (issue 2).

* Jacobians (com_jacobian, foot_jacobian, generalized.foot_jacobian) against central
  differences of the positions they differentiate (step H = 1e-6, tolerance FD);
* velocities against central differences of positions along a smooth motion;
* round trips between the absolute description and the paper's q_s / q_f;
* joint positions, link COMs and the COM of a two-link chain against a closed form;
* foot_from_com / com_position consistency;
* statics of the flat foot: at rest, with the torques inverse dynamics says hold the robot
  still, the centre of pressure is under the COM (moment balance about the foot tip).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import jumpbot
from jumpbot import coordinates, kinematics
from jumpbot.dynamics import generalized

H = 1e-6  # central-difference step (rad or m)
FD = 1e-8  # absolute, m or m/rad: truncation ~H^2 * |x'''| (~1e-12) plus rounding ~1e-16/H
ALGEBRA = 1e-12

BUILTINS = [jumpbot.load_robot("paper"), jumpbot.load_robot("humanoid4")]


@st.composite
def chains(draw, n_min: int = 1, n_max: int = 6):
    n = draw(st.integers(n_min, n_max))
    f = st.floats
    links = [{"name": f"l{i}", "length": draw(f(0.05, 1.0)), "com_ratio": draw(f(0.0, 1.0)),
              "mass": draw(f(0.05, 10.0)), "inertia": draw(f(1e-4, 1.0))} for i in range(n)]
    return jumpbot.robot_from_dict({"name": "random", "links": links,
                                    "joints": [{"name": f"j{i}"} for i in range(n - 1)]})


@st.composite
def states(draw, n_min: int = 1):
    robot = draw(st.one_of(st.sampled_from([r for r in BUILTINS if r.n >= n_min]),
                           chains(n_min=n_min)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = robot.n
    return (robot, rng.uniform(-np.pi, np.pi, n), rng.uniform(-3, 3, n),
            rng.uniform(-1, 1, 2), rng.uniform(-2, 2, 2))


def _jacobian_fd(f, x):
    """Central-difference Jacobian of f: R^k -> R^d at x, (d, k)."""
    cols = []
    for j in range(x.size):
        e = np.zeros(x.size)
        e[j] = H
        cols.append((f(x + e) - f(x - e)) / (2 * H))
    return np.stack(cols, axis=-1)


def _size(robot) -> float:
    return float(np.sum(robot.lengths))


# --------------------------------------------------------------------------------------
# Jacobians
# --------------------------------------------------------------------------------------

@settings(max_examples=30, deadline=None)
@given(states())
def test_com_jacobian_is_the_derivative_of_the_com(args):
    robot, theta, _, foot, _ = args
    J = kinematics.com_jacobian(robot, theta)
    assert J.shape == (2, robot.n)
    J_fd = _jacobian_fd(lambda th: kinematics.com_position(robot, th, foot), theta)
    assert_allclose(J, J_fd, rtol=0, atol=FD * _size(robot))


@settings(max_examples=30, deadline=None)
@given(states())
def test_foot_jacobian_flight_coordinates(args):
    """v_foot = J (v_cm, omega): J = d foot_from_com / d (x_cm, y_cm, theta)."""
    robot, theta, _, com, _ = args
    n = robot.n
    J = kinematics.foot_jacobian(robot, theta)
    assert J.shape == (2, n + 2)
    J_fd = _jacobian_fd(lambda x: kinematics.foot_from_com(robot, x[2:], x[:2]), np.r_[com, theta])
    assert_allclose(J, J_fd, rtol=0, atol=FD * (1 + _size(robot)))


@settings(max_examples=30, deadline=None)
@given(states())
def test_generalized_foot_jacobian_in_q_f(args):
    """eq. 12's J: the derivative of the foot tip with respect to q_f = (q_b, q_n, x_cm, y_cm)."""
    robot, theta, _, com, _ = args
    n = robot.n
    q_s, _ = coordinates.to_stance_coordinates(robot, theta)
    q_f = np.r_[q_s, com]

    def foot_of(q):
        th, _ = coordinates.from_stance_coordinates(robot, q[:n])
        return kinematics.foot_from_com(robot, th, q[n:])

    J = generalized.foot_jacobian(robot, q_f)
    assert J.shape == (2, n + 2)
    assert_allclose(J, _jacobian_fd(foot_of, q_f), rtol=0, atol=FD * (1 + n * _size(robot)))


def test_jacobians_batch():
    robot = BUILTINS[1]
    theta = np.random.default_rng(1).uniform(-3, 3, (4, 2, robot.n))
    Jb = kinematics.com_jacobian(robot, theta)
    Fb = kinematics.foot_jacobian(robot, theta)
    assert Jb.shape == (4, 2, 2, robot.n) and Fb.shape == (4, 2, 2, robot.n + 2)
    for idx in np.ndindex(4, 2):
        assert_allclose(Jb[idx], kinematics.com_jacobian(robot, theta[idx]), rtol=1e-15, atol=0)
        assert_allclose(Fb[idx], kinematics.foot_jacobian(robot, theta[idx]), rtol=1e-15, atol=0)


# --------------------------------------------------------------------------------------
# velocities along a motion
# --------------------------------------------------------------------------------------

@settings(max_examples=30, deadline=None)
@given(states())
def test_velocities_are_derivatives_of_positions(args):
    """theta(t) = theta0 + omega0 t + a t^2 / 2 (a fixed), foot(t) likewise; at t = 0.1 s."""
    robot, theta0, omega0, foot0, foot_v0 = args
    rng = np.random.default_rng(7)
    a_th, a_ft = rng.uniform(-2, 2, robot.n), rng.uniform(-2, 2, 2)

    def theta(t):
        return theta0 + omega0 * t + 0.5 * a_th * t**2

    def foot(t):
        return foot0 + foot_v0 * t + 0.5 * a_ft * t**2

    t = 0.1
    omega, foot_vel = omega0 + a_th * t, foot_v0 + a_ft * t

    def d_dt(f):
        return (f(t + H) - f(t - H)) / (2 * H)

    scale = FD * (1 + _size(robot)) * 10
    v_cm = kinematics.com_velocity(robot, theta(t), omega, foot_vel)
    assert_allclose(v_cm, d_dt(lambda s: kinematics.com_position(robot, theta(s), foot(s))),
                    rtol=0, atol=scale)
    v_links = kinematics.link_com_velocities(robot, theta(t), omega, foot_vel)
    assert_allclose(v_links, d_dt(lambda s: kinematics.link_com_positions(robot, theta(s), foot(s))),
                    rtol=0, atol=scale)
    # in flight the foot follows from the COM: foot_velocity(v_cm) is d/dt foot_from_com
    com = lambda s: kinematics.com_position(robot, theta(s), foot(s))  # noqa: E731
    assert_allclose(kinematics.foot_velocity(robot, theta(t), omega, v_cm),
                    d_dt(lambda s: kinematics.foot_from_com(robot, theta(s), com(s))),
                    rtol=0, atol=scale)
    assert_allclose(kinematics.foot_velocity(robot, theta(t), omega, v_cm), foot_vel,
                    rtol=0, atol=ALGEBRA * (1 + _size(robot)))
    # the COM velocity is the mass-weighted link COM velocity
    assert_allclose(robot.masses @ v_links / robot.total_mass, v_cm, rtol=0,
                    atol=ALGEBRA * (1 + _size(robot)))


# --------------------------------------------------------------------------------------
# coordinates
# --------------------------------------------------------------------------------------

@settings(max_examples=30, deadline=None)
@given(states())
def test_stance_coordinate_round_trips(args):
    robot, theta, omega, _, _ = args
    n = robot.n
    q, qd = coordinates.to_stance_coordinates(robot, theta, omega)
    # the documented meaning: q_i = theta_{i+1} - theta_i, q_n = theta_1 (the foot)
    assert_allclose(q[:n - 1], np.diff(theta), rtol=0, atol=1e-15)
    assert q[n - 1] == theta[0]
    assert_allclose(qd, np.r_[np.diff(omega), omega[0]], rtol=0, atol=1e-15)
    th2, om2 = coordinates.from_stance_coordinates(robot, q, qd)
    assert_allclose(th2, theta, rtol=0, atol=1e-14)
    assert_allclose(om2, omega, rtol=0, atol=1e-14)
    # theta_i = q_n + sum_{k<i} q_k, written out
    by_hand = np.array([q[n - 1] + sum(q[k] for k in range(i)) for i in range(n)])
    assert_allclose(coordinates.from_stance_coordinates(robot, q)[0], by_hand, rtol=0, atol=1e-14)
    assert_allclose(coordinates.angle_map(n) @ q, by_hand, rtol=0, atol=1e-14)
    # and the other way: q -> theta -> q
    q_back, _ = coordinates.to_stance_coordinates(robot, by_hand)
    assert_allclose(q_back, q, rtol=0, atol=1e-14)


@settings(max_examples=20, deadline=None)
@given(states())
def test_flight_coordinate_round_trip_single(args):
    robot, theta, omega, com, com_vel = args
    n = robot.n
    q_f, qd_f = coordinates.to_flight_coordinates(robot, theta, omega, com, com_vel)
    assert q_f.shape == qd_f.shape == (n + 2,)
    assert_allclose(q_f, np.r_[np.diff(theta), theta[0], com], rtol=0, atol=1e-15)
    assert_allclose(qd_f, np.r_[np.diff(omega), omega[0], com_vel], rtol=0, atol=1e-15)
    back = coordinates.from_flight_coordinates(robot, q_f, qd_f)
    for got, want in zip(back, (theta, omega, com, com_vel)):
        assert_allclose(got, want, rtol=0, atol=1e-14)


@pytest.mark.parametrize("shape", [(5,), (2, 3)])
def test_flight_coordinate_round_trip_batch(shape):
    robot = BUILTINS[1]
    rng = np.random.default_rng(3)
    n = robot.n
    theta, omega = rng.uniform(-3, 3, shape + (n,)), rng.uniform(-3, 3, shape + (n,))
    com, vel = rng.uniform(-1, 1, shape + (2,)), rng.uniform(-1, 1, shape + (2,))
    q_f, qd_f = coordinates.to_flight_coordinates(robot, theta, omega, com, vel)
    assert q_f.shape == shape + (n + 2,)
    assert_allclose(q_f[..., n:], com, rtol=0, atol=0)
    assert_allclose(q_f[..., n - 1], theta[..., 0], rtol=0, atol=0)
    assert_allclose(q_f[..., :n - 1], np.diff(theta, axis=-1), rtol=0, atol=1e-15)
    back = coordinates.from_flight_coordinates(robot, q_f, qd_f)
    for got, want in zip(back, (theta, omega, com, vel)):
        assert_allclose(got, want, rtol=0, atol=1e-14)
    # q_f -> absolute -> q_f
    q2, qd2 = coordinates.to_flight_coordinates(robot, *back)
    assert_allclose(q2, q_f, rtol=0, atol=1e-14)
    assert_allclose(qd2, qd_f, rtol=0, atol=1e-14)


# --------------------------------------------------------------------------------------
# closed forms
# --------------------------------------------------------------------------------------

TWO_LINK = jumpbot.robot_from_dict({
    "name": "two", "gravity": 9.81,
    "links": [{"name": "a", "length": 0.3, "com_ratio": 0.25, "mass": 2.0, "inertia": 0.01},
              {"name": "b", "length": 0.5, "com_ratio": 0.6, "mass": 1.0, "inertia": 0.02}],
    "joints": [{"name": "j"}]})


@pytest.mark.parametrize("theta", [(0.0, 0.0), (np.pi / 2, 0.0), (0.3, -1.1), (-2.0, 2.5)])
@pytest.mark.parametrize("foot", [None, (0.4, -0.7)])
def test_two_link_closed_form(theta, foot):
    """P_1 = foot, P_2 = P_1 + l_1 u(theta_1), P_3 = P_2 + l_2 u(theta_2); COMs at alpha l."""
    t1, t2 = theta
    l1, l2, a1, a2, m1, m2 = 0.3, 0.5, 0.25, 0.6, 2.0, 1.0
    f = np.zeros(2) if foot is None else np.array(foot)
    u1, u2 = np.array([np.cos(t1), np.sin(t1)]), np.array([np.cos(t2), np.sin(t2)])
    P = np.array([f, f + l1 * u1, f + l1 * u1 + l2 * u2])
    c = np.array([f + a1 * l1 * u1, f + l1 * u1 + a2 * l2 * u2])
    com = (m1 * c[0] + m2 * c[1]) / (m1 + m2)
    assert_allclose(kinematics.joint_positions(TWO_LINK, theta, foot), P, rtol=0, atol=1e-15)
    assert_allclose(kinematics.link_com_positions(TWO_LINK, theta, foot), c, rtol=0, atol=1e-15)
    assert_allclose(kinematics.com_position(TWO_LINK, theta, foot), com, rtol=0, atol=1e-15)
    # d r_cm / d theta: column j is b_j (-sin, cos)(theta_j), b_1 = (m1 a1 l1 + m2 l1) / m
    b1, b2 = (m1 * a1 * l1 + m2 * l1) / (m1 + m2), m2 * a2 * l2 / (m1 + m2)
    J = np.array([[-b1 * np.sin(t1), -b2 * np.sin(t2)], [b1 * np.cos(t1), b2 * np.cos(t2)]])
    assert_allclose(kinematics.com_jacobian(TWO_LINK, theta), J, rtol=0, atol=1e-15)


def test_two_link_upright_numbers():
    """Straight up: joints at (0, 0), (0, 0.3), (0, 0.8); COM height (2*0.075 + 1*0.6)/3."""
    P = kinematics.joint_positions(TWO_LINK, [np.pi / 2, np.pi / 2])
    assert_allclose(P, [[0, 0], [0, 0.3], [0, 0.8]], rtol=0, atol=1e-15)
    assert_allclose(kinematics.com_position(TWO_LINK, [np.pi / 2, np.pi / 2]),
                    [0.0, (2 * 0.075 + 0.6) / 3], rtol=0, atol=1e-15)


@settings(max_examples=30, deadline=None)
@given(states())
def test_foot_from_com_inverts_com_position(args):
    robot, theta, _, foot, com = args
    r = kinematics.com_position(robot, theta, foot)
    assert_allclose(kinematics.foot_from_com(robot, theta, r), foot, rtol=0, atol=1e-14)
    f = kinematics.foot_from_com(robot, theta, com)
    assert_allclose(kinematics.com_position(robot, theta, f), com, rtol=0, atol=1e-14)
    # P_1 of joint_positions is the foot, and the COM is the mass-weighted link COM
    assert_allclose(kinematics.joint_positions(robot, theta, f)[0], f, rtol=0, atol=0)
    c = kinematics.link_com_positions(robot, theta, f)
    assert_allclose(robot.masses @ c / robot.total_mass, com, rtol=0, atol=1e-14)
    # each link COM lies at alpha_i l_i along its link
    P = kinematics.joint_positions(robot, theta, f)
    a = robot.com_ratios[:, None]
    assert_allclose(c, P[:-1] + a * (P[1:] - P[:-1]), rtol=0, atol=1e-14)
    # the points are cumulative sums: rounding scales with the chain's size, not each length
    assert_allclose(np.linalg.norm(P[1:] - P[:-1], axis=-1), robot.lengths, rtol=0,
                    atol=1e-14 * (1.0 + np.abs(P).max()))


# --------------------------------------------------------------------------------------
# statics of the flat foot: the centre of pressure lies under the COM
# --------------------------------------------------------------------------------------

@settings(max_examples=30, deadline=None)
@given(states(n_min=2), st.booleans())
def test_static_center_of_pressure_is_under_the_com(args, back):
    """At rest (omega = 0) with the torques that hold the robot still, the ground carries the
    weight, F = (0, m g), and the moment balance about the foot tip gives x_cop F_n = m g x_cm,
    so x_cop = x_cm (foot tip at the origin)."""
    robot, theta, _, _, _ = args
    theta = theta.copy()
    theta[0] = np.pi if back else 0.0
    omega = np.zeros(robot.n)
    hold = jumpbot.inverse_dynamics(robot, "flat", theta, omega, np.zeros(robot.n))
    fd = jumpbot.forward_dynamics(robot, "flat", theta, omega, hold.tau)
    m, g = robot.total_mass, robot.gravity
    x_cm = float(robot.masses @ kinematics.link_com_positions(robot, theta)[:, 0]) / m
    assert_allclose(fd.alpha, 0.0, rtol=0, atol=1e-9)
    assert_allclose(fd.ground_force, [0.0, m * g], rtol=1e-12, atol=1e-9 * m * g)
    assert_allclose(fd.center_of_pressure, x_cm, rtol=0, atol=1e-10 * _size(robot))
    assert_allclose(fd.ground_torque, m * g * x_cm, rtol=0, atol=1e-10 * m * g * _size(robot))
    # the holding torques by hand: joint i carries the weight of links i+1..n about joint i
    P = kinematics.joint_positions(robot, theta)
    c = kinematics.link_com_positions(robot, theta)
    for i in range(robot.n - 1):  # joint i+1 (1-based) at P[i+1]
        above = slice(i + 1, robot.n)
        moment = g * np.sum(robot.masses[above] * (c[above, 0] - P[i + 1, 0]))
        assert_allclose(hold.tau[i], moment, rtol=1e-12, atol=1e-12 * m * g * _size(robot))


def test_static_center_of_pressure_paper_squat():
    """paper robot, foot flat, crus and thigh in a squat: COP = x_cm, inside the foot."""
    robot = BUILTINS[0]
    theta = np.array([0.0, 1.2, 2.2])
    hold = jumpbot.inverse_dynamics(robot, "flat", theta, np.zeros(3), np.zeros(3))
    fd = jumpbot.forward_dynamics(robot, "flat", theta, np.zeros(3), hold.tau)
    x_cm = kinematics.com_position(robot, theta)[0]
    # closed form of x_cm: sum_i m_i x_i / m with the link COMs written out
    l, a, m = robot.lengths, robot.com_ratios, robot.masses
    x1 = a[0] * l[0]
    x2 = l[0] + a[1] * l[1] * np.cos(1.2)
    x3 = l[0] + l[1] * np.cos(1.2) + a[2] * l[2] * np.cos(2.2)
    assert_allclose(x_cm, (m[0] * x1 + m[1] * x2 + m[2] * x3) / m.sum(), rtol=1e-14, atol=0)
    assert_allclose(fd.center_of_pressure, x_cm, rtol=1e-10, atol=1e-14)
