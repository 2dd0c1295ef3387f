"""The planner's CasADi equations against the numba kernels (through the public functions).

jumpbot.planning.equations re-executes the kernels' own Python source on CasADi symbols;
these tests evaluate the resulting Functions on random states of every phase and compare
them with jumpbot.forward_dynamics, the kinematics and jumpbot.impact (the compiled
kernels, themselves checked against Pinocchio and MuJoCo), to 1e-12 of each quantity's
scale: what is left is the round-off of a different linear solve (CasADi's instead of the
kernels' Cholesky).
"""

from __future__ import annotations

import numpy as np
import pytest

import jumpbot
from jumpbot import kinematics as kin
from jumpbot.planning.equations import phase_functions
from jumpbot.state import s_to_theta

ALGEBRA = 1e-12


def _close(actual, desired):
    actual, desired = np.asarray(actual, float).ravel(), np.asarray(desired, float).ravel()
    scale = max(1.0, float(np.abs(desired).max()))
    np.testing.assert_allclose(actual, desired, rtol=ALGEBRA, atol=ALGEBRA * scale)


def _states(robot, k=25, seed=0):
    """Random (s, sd, tau): joint angles within the robot's limits, theta_1 in (-pi, pi),
    rates within +-8 rad/s, torques within +-2 N m (states far outside, with a nearly
    singular mass matrix, would test the conditioning of the linear solve, not the terms)."""
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(robot.joint_lower), robot.joint_lower, -np.pi)
    hi = np.where(np.isfinite(robot.joint_upper), robot.joint_upper, np.pi)
    n = robot.n
    for _ in range(k):
        s = np.r_[rng.uniform(-np.pi, np.pi), rng.uniform(lo, hi)]
        yield s, rng.uniform(-8, 8, n), rng.uniform(-2, 2, n - 1)


def _ev(f, *args):
    out = f(*args)
    out = out if isinstance(out, tuple) else (out,)  # one output comes back bare
    return [np.array(x, float).ravel() for x in out]


@pytest.fixture(scope="module", params=["paper", "humanoid4"])
def robot(request):
    return jumpbot.load_robot(request.param)


def test_flight_matches_kernel(robot):
    P = phase_functions(robot)
    for s, sd, tau in _states(robot):
        ref = jumpbot.forward_dynamics(robot, "flight", s_to_theta(s), s_to_theta(sd), tau)
        (sdd,) = _ev(P.flight, s, sd, tau)
        _close(s_to_theta(sdd), ref.alpha)


def test_pinned_stance_matches_kernel(robot):
    P = phase_functions(robot)
    for s, sd, tau in _states(robot, seed=1):
        ref = jumpbot.forward_dynamics(robot, "stance", s_to_theta(s), s_to_theta(sd), tau)
        sdd, F, tg = _ev(P.stance, s, sd, tau)
        _close(s_to_theta(sdd), ref.alpha)
        _close(F, ref.ground_force)
        _close(tg, ref.ground_torque)


def test_flat_foot_matches_kernel(robot):
    P = phase_functions(robot)
    for s, sd, tau in _states(robot, seed=2):
        s[0] = sd[0] = 0.0
        ref = jumpbot.forward_dynamics(robot, "flat", s_to_theta(s), s_to_theta(sd), tau)
        sdd, F, tg = _ev(P.flat, s, sd, tau)
        _close(s_to_theta(sdd), ref.alpha)
        _close(F, ref.ground_force)
        _close(tg, ref.ground_torque)


def test_contact_force_of_a_motion_matches_kernel(robot):
    # the ground force and torque a motion needs (the planner's between-the-points contact
    # conditions): on the kernel's own flat and pinned solutions, whatever the torques
    P = phase_functions(robot)
    for kind, seed in (("flat", 3), ("stance", 4)):
        for s, sd, tau in _states(robot, seed=seed):
            if kind == "flat":
                s[0] = sd[0] = 0.0
            ref = jumpbot.forward_dynamics(robot, kind, s_to_theta(s), s_to_theta(sd), tau)
            alpha = np.asarray(ref.alpha, float)
            sdd = np.r_[alpha[0], np.diff(alpha)]   # theta = E s
            F, tg = _ev(P.contact, s, sd, sdd)
            _close(F, ref.ground_force)
            # a sum of the n rows' terms: its round-off is that of the force times the reach
            scale = max(1.0, float(np.abs(F).max()) * float(np.sum(robot.lengths)))
            np.testing.assert_allclose(tg, np.ravel(ref.ground_torque), rtol=0,
                                       atol=10 * ALGEBRA * scale)


def test_chain_points_match_kinematics(robot):
    P = phase_functions(robot)
    for s, sd, _ in _states(robot, seed=3):
        th, om = s_to_theta(s), s_to_theta(sd)
        px, py, vx, vy, com, com_vel = _ev(P.points, s, sd)
        pts = kin.joint_positions(robot, th)
        _close(px, pts[:, 0])
        _close(py, pts[:, 1])
        _close(com, kin.com_position(robot, th))
        _close(com_vel, kin.com_velocity(robot, th, om))
        # the points' velocities: finite differences of their positions would be 1e-6;
        # the velocity of the last point against the link COM velocities' own kinematics
        h = 1e-7
        px2, py2 = _ev(P.points, s + h * sd, sd)[:2]
        np.testing.assert_allclose((px2 - px) / h, vx, atol=1e-5 * max(1, np.abs(vx).max()))
        np.testing.assert_allclose((py2 - py) / h, vy, atol=1e-5 * max(1, np.abs(vy).max()))


def test_touchdown_impact_matches_kernel(robot):
    P = phase_functions(robot)
    done = 0
    for s, sd, _ in _states(robot, k=60, seed=4):
        th, om = s_to_theta(s), s_to_theta(sd)
        vc = np.array([0.4, -2.0])
        try:
            ref = jumpbot.impact(robot, th, om, vc, 0.0, "sticking")
        except jumpbot.InputError:  # the foot tip not moving into the ground: no impact
            continue
        F, sdp, vcp = _ev(P.impact, s, sd, vc)
        _close(F, ref.impulse)
        _close(s_to_theta(sdp), ref.omega_plus)
        _close(vcp, ref.com_vel_plus)
        done += 1
    assert done >= 20
