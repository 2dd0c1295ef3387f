"""jumpbot's dynamics against MuJoCo (mj_forward, mj_fullM, qfrc_bias, mj_inverse, energy).

Reference models: tests/reference/mujoco_model.py, MJCF generated from the link parameters
(the chain in MuJoCo's x-z plane, hinges about -y): free base (flight), the foot tip on a
world hinge (pinned stance), links 2..n on a welded foot (flat foot). Robots: ``paper``,
``humanoid4`` and two seeded random chains for each n = 1..6; several random states each.

Checked:

* flight: MuJoCo's own kinetic energy (``data.energy[1]``) and 1/2 v^T M v (mj_fullM) vs
  jumpbot's kinetic energy for the same motion (COM velocity from MuJoCo's ``subtree_linvel``);
  accelerations (qacc) and the COM acceleration with random joint torques (qfrc_applied);
* pinned stance: M, qfrc_bias, MuJoCo's kinetic and potential energy (``data.energy``),
  qacc with random torques; the ground force as the generalized force that
  mj_inverse of the free model needs on the two slides for that motion, whose hinge entry
  must vanish (passive pivot);
* flat foot: the fixed-base M and qfrc_bias (velocity + gravity terms) mapped to MuJoCo's
  joint coordinates, qacc, and from mj_inverse of the free model the ground force, the
  torque on link 1 and the centre of pressure.

Tolerance: RTOL = 1e-9 relative; ATOL = 1e-9 times the largest |entry| of the reference.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.dynamics import flat, flight, stance
from tests.reference import mujoco_model as mm
from tests.reference.chains import random_flat_state, random_state, reference_robots
from tests.reference.tolerance import close

RTOL = 1e-9
STATES = 4

ROBOTS = reference_robots()
IDS = [name for name, _ in ROBOTS]
ROBOT_LIST = [r for _, r in ROBOTS]
MULTI = [r for r in ROBOT_LIST if r.n >= 2]
MULTI_IDS = [name for name, r in ROBOTS if r.n >= 2]

def rng_for(robot, salt: int):
    return np.random.default_rng([salt, 77, robot.n, int(robot.total_mass * 1e6) % (2**31)])


def qpos_free(theta, foot=(0.0, 0.0)):
    theta = np.asarray(theta, float)
    return np.concatenate([np.asarray(foot, float), theta[:1], np.diff(theta)])


def rates_map(n):
    L = np.eye(n)
    L[1:, :-1] -= np.eye(n - 1)
    return L


def com_of(model, data):
    """MuJoCo's whole-body COM position and velocity in our (x, y) (after mj_forward)."""
    mujoco.mj_subtreeVel(model, data)
    r = data.subtree_com[1][[0, 2]].copy()
    v = data.subtree_linvel[1][[0, 2]].copy()
    return r, v


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_flight_kinetic_energy_and_mass_matrix(robot):
    model, data = mm.build_free(robot)
    rng = rng_for(robot, 1)
    n = robot.n
    L = rates_map(n)
    for _ in range(STATES):
        theta, omega, _ = random_state(rng, robot)
        qpos = qpos_free(theta, rng.uniform(-1, 1, 2))
        qvel = np.concatenate([rng.uniform(-3, 3, 2), L @ omega])
        _, M, _ = mm.forward(model, data, qpos, qvel)
        ke_mj = float(data.energy[1])
        _, v_cm = com_of(model, data)
        close(0.5 * qvel @ M @ qvel, ke_mj)
        close(jumpbot.kinetic_energy(robot, theta, omega, v_cm), ke_mj)
        # the rotational block with the foot tip at rest is the pinned-stance mass matrix
        close(stance.mass_matrix(robot, theta), L.T @ M[2:, 2:] @ L)
        # Schur complement of the translation block: the flight rotational mass matrix
        # (minimising the kinetic energy over the foot velocity = moving with the COM)
        Mt, Mc, Mr = M[:2, :2], M[:2, 2:], M[2:, 2:]
        schur = Mr - Mc.T @ np.linalg.solve(Mt, Mc)
        close(flight.mass_matrix(robot, theta), L.T @ schur @ L)
        close(Mt, robot.total_mass * np.eye(2))


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_flight_accelerations(robot):
    model, data = mm.build_free(robot)
    rng = rng_for(robot, 2)
    states = [random_state(rng, robot) for _ in range(STATES)]
    th, om, ta = (np.array(x) for x in zip(*states))
    batch = jumpbot.forward_dynamics(robot, "flight", th, om, ta)
    for k, (theta, omega, tau) in enumerate(states):
        qpos = qpos_free(theta, rng.uniform(-1, 1, 2))
        qvel = np.concatenate([rng.uniform(-3, 3, 2), rates_map(robot.n) @ omega])
        qacc, _, _ = mm.forward(model, data, qpos, qvel, np.r_[0.0, 0.0, 0.0, tau])
        alpha_ref = np.cumsum(qacc[2:])
        # MuJoCo's own inverse of its qacc: nothing on the slides and the foot hinge (free
        # fall, no external couple), the joint torques back
        f = mm.inverse(model, data, qpos, qvel, qacc)
        scale = robot.total_mass * robot.gravity * float(np.sum(robot.lengths))
        assert_allclose(f, np.r_[0.0, 0.0, 0.0, tau], rtol=RTOL, atol=RTOL * scale)
        res = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
        # 1 rad/s^2 floor: the torque-free rod (n = 1) has alpha = 0 exactly
        close(res.alpha, alpha_ref, floor=1.0)
        close(batch.alpha[k], alpha_ref, floor=1.0)
        close(res.com_acc, [0.0, -robot.gravity])  # f[:2] = m (a_cm + g y) = 0 above
        alpha, _ = flight.accelerations(robot, theta, omega, tau)
        close(alpha, alpha_ref, floor=1.0)


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_pinned_stance(robot):
    pinned, pdata = mm.build_pinned(robot)
    free, fdata = mm.build_free(robot)
    rng = rng_for(robot, 3)
    L = rates_map(robot.n)
    states = [random_state(rng, robot) for _ in range(STATES)]
    th, om, ta = (np.array(x) for x in zip(*states))
    batch = jumpbot.forward_dynamics(robot, "stance", th, om, ta)
    for k, (theta, omega, tau) in enumerate(states):
        qpos = qpos_free(theta)[2:]
        qvel = L @ omega
        qacc, M, bias = mm.forward(pinned, pdata, qpos, qvel, np.r_[0.0, tau])
        close(stance.mass_matrix(robot, theta), L.T @ M @ L)
        # MuJoCo's energies (foot tip at the origin): kinetic, and potential m g y_cm
        close(jumpbot.kinetic_energy(robot, theta, omega), pdata.energy[1])
        close(stance.kinetic_energy(robot, theta, omega), pdata.energy[1])
        close(jumpbot.potential_energy(robot, theta), pdata.energy[0])
        close(stance.potential_energy(robot, theta), pdata.energy[0])
        h = stance.velocity_terms(robot, theta, omega) + stance.gravity_torques(robot, theta)
        close(h, L.T @ bias)  # generalized forces: Q_theta = L^T Q_q
        alpha_ref = np.cumsum(qacc)
        res = jumpbot.forward_dynamics(robot, "stance", theta, omega, tau)
        close(res.alpha, alpha_ref)
        close(batch.alpha[k], alpha_ref)
        f = mm.inverse(free, fdata, qpos_free(theta), np.r_[0.0, 0.0, qvel], np.r_[0.0, 0.0, qacc])
        scale = np.max(np.abs(f))
        assert_allclose(f[2], 0.0, rtol=0, atol=RTOL * scale)  # passive pivot
        if robot.n > 1:
            close(f[3:], tau)
        close(res.ground_force, f[:2])
        close(batch.ground_force[k], f[:2])


@pytest.mark.parametrize("robot", MULTI, ids=MULTI_IDS)
def test_flat_foot(robot):
    free, fdata = mm.build_free(robot)
    rng = rng_for(robot, 4)
    n = robot.n
    Lr = np.tril(np.ones((n - 1, n - 1)))  # omega_2..n = Lr qvel (theta_1 held)
    for _ in range(STATES):
        theta, omega, tau = random_flat_state(rng, robot)
        model, data = mm.build_fixed(robot, float(theta[0]))
        qpos = np.diff(theta)
        qvel = np.diff(omega)
        qacc, M, bias = mm.forward(model, data, qpos, qvel, tau)
        close(Lr.T @ flat.mass_matrix(robot, theta) @ Lr, M)
        h = flat.velocity_terms(robot, theta, omega) + flat.gravity_torques(robot, theta)
        close(Lr.T @ h, bias)
        alpha_ref = np.concatenate([[0.0], np.cumsum(qacc)])
        res = jumpbot.forward_dynamics(robot, "flat", theta, omega, tau)
        close(res.alpha, alpha_ref)
        f = mm.inverse(free, fdata, qpos_free(theta), np.r_[0.0, 0.0, 0.0, qvel],
                       np.r_[0.0, 0.0, 0.0, qacc])
        close(f[3:], tau)
        close(res.ground_force, f[:2])
        close(res.ground_torque, f[2])
        if f[1] > 0:
            close(res.center_of_pressure, f[2] / f[1])
        else:
            assert np.isnan(res.center_of_pressure)
        # COM acceleration: Newton on the whole robot, force from MuJoCo
        close(res.com_acc, f[:2] / robot.total_mass - np.array([0.0, robot.gravity]))
