"""The paper's matrices (jumpbot.dynamics.generalized) against a SymPy mechanics derivation.

tests/reference/sympy_chain.py derives the chain's Lagrange equations symbolically (n = 2
and 3) in the paper's own coordinates: q_f = (q_b, q_n, x_cm, y_cm) in flight and
q_s = (q_b, q_n) in pinned stance, q_n = theta_1. Here, for ``paper`` and seeded random
chains with n = 2, 3, at random states:

* D_f, H_f qd_f, G_f, Gamma_f (eq. 2-5) and D_s, H_s qd_s, G_s, Gamma_s (eq. 9-10);
* forward accelerations: ``generalized.flight_forward_dynamics`` and
  ``generalized.stance_forward_dynamics`` (with a ground torque) in q coordinates, and the
  top-level ``jumpbot.forward_dynamics`` absolute accelerations after mapping the SymPy
  qdd to theta (theta_1 = q_n, theta_{i+1} = theta_i + q_i, done here by hand).

The Kane and Lagrange forms of the derivation are also checked against each other (n = 2).

Tolerance: RTOL = 1e-9 relative; ATOL = 1e-9 times the largest |entry| of the reference.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.dynamics import generalized as gz
from tests.reference import sympy_chain as sc
from tests.reference.chains import seeded_robots

RTOL = 1e-9
STATES = 4

ROBOTS = [("paper", jumpbot.load_robot("paper"))] + seeded_robots((2, 3), per_n=3, seed=31)
IDS = [name for name, _ in ROBOTS]
ROBOT_LIST = [r for _, r in ROBOTS]


def close(actual, desired, rtol=RTOL):
    """assert_allclose with rtol and atol = rtol * max|desired|."""
    desired = np.asarray(desired, dtype=float)
    scale = float(np.max(np.abs(desired))) if desired.size else 0.0
    assert_allclose(actual, desired, rtol=rtol, atol=rtol * max(scale, 1e-300))


def absolute(q_s, qd_s):
    """theta, omega from the paper's q_s, qd_s (q_n = theta_1 last)."""
    n = len(q_s)
    theta = np.empty(n)
    omega = np.empty(n)
    theta[0], omega[0] = q_s[-1], qd_s[-1]
    for i in range(1, n):
        theta[i] = theta[i - 1] + q_s[i - 1]
        omega[i] = omega[i - 1] + qd_s[i - 1]
    return theta, omega


def draw(rng, robot, k):
    q = rng.uniform(-np.pi, np.pi, k)
    qd = rng.uniform(-8.0, 8.0, k)
    tau = rng.uniform(-1, 1, robot.n - 1) * robot.total_mass * robot.gravity * robot.lengths.sum()
    return q, qd, tau


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_flight_matrices(robot):
    n = robot.n
    ref = sc.flight(n)
    p = sc.parameters(robot)
    rng = np.random.default_rng([11, n, int(robot.total_mass * 1e6) % 2**31])
    for _ in range(STATES):
        q, qd, tau = draw(rng, robot, n + 2)
        q[n:] = rng.uniform(-2, 2, 2)
        Hqd, G, Gamma = ref.split(q, qd, tau, p)
        close(gz.flight_mass_matrix(robot, q), ref.mass_matrix(q, p))
        close(gz.flight_coriolis(robot, q, qd), Hqd)
        close(gz.flight_gravity(robot, q), G)
        close(gz.flight_generalized_forces(robot, tau), Gamma)
        qdd_ref = ref.accelerations(q, qd, tau, p)
        close(gz.flight_forward_dynamics(robot, q, qd, tau), qdd_ref)
        theta, omega = absolute(q[:n], qd[:n])
        alpha_ref, _ = absolute(qdd_ref[:n], qdd_ref[:n])  # the same linear map on qdd
        res = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
        close(res.alpha, alpha_ref)
        close(res.com_acc, qdd_ref[n:])


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_stance_matrices(robot):
    n = robot.n
    ref = sc.stance(n)
    p = sc.parameters(robot)
    rng = np.random.default_rng([12, n, int(robot.total_mass * 1e6) % 2**31])
    for _ in range(STATES):
        q, qd, tau = draw(rng, robot, n)
        tau_g = rng.uniform(-1, 1) * robot.total_mass * robot.gravity * robot.lengths[0]
        Hqd, G, Gamma = ref.split(q, qd, np.r_[tau, tau_g], p)
        close(gz.stance_mass_matrix(robot, q), ref.mass_matrix(q, p))
        close(gz.stance_coriolis(robot, q, qd), Hqd)
        close(gz.stance_gravity(robot, q), G)
        close(Gamma, np.r_[tau, tau_g])  # T^T S^T = [I; 0]: Gamma_s = (tau, tau_ground)
        qdd_ref = ref.accelerations(q, qd, np.r_[tau, tau_g], p)
        close(gz.stance_forward_dynamics(robot, q, qd, tau, tau_g), qdd_ref)
        # passive pivot through the top-level API
        qdd0 = ref.accelerations(q, qd, np.r_[tau, 0.0], p)
        close(gz.stance_forward_dynamics(robot, q, qd, tau), qdd0)
        theta, omega = absolute(q, qd)
        alpha_ref, _ = absolute(qdd0, qdd0)
        res = jumpbot.forward_dynamics(robot, "stance", theta, omega, tau)
        close(res.alpha, alpha_ref)
        close(res.ground_torque, 0.0)


@pytest.mark.parametrize("phase", ["flight", "stance"])
def test_kane_and_lagrange_derivations_agree(phase):
    """The reference checks itself: KanesMethod and LagrangesMethod, n = 2."""
    robot = ROBOT_LIST[IDS.index("random2-0")]
    kane, lagrange = getattr(sc, phase)(2, "kane"), getattr(sc, phase)(2, "lagrange")
    p = sc.parameters(robot)
    rng = np.random.default_rng(13)
    for _ in range(STATES):
        q, qd, _ = draw(rng, robot, kane.nq)
        tau = rng.uniform(-5, 5, 2 if phase == "stance" else 1)
        close(kane.mass_matrix(q, p), lagrange.mass_matrix(q, p))
        close(kane.forcing(q, qd, tau, p), lagrange.forcing(q, qd, tau, p))
