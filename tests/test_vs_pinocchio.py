"""jumpbot's dynamics in every phase against Pinocchio (CRBA, ABA, RNEA, constrained dynamics).

Reference model: tests/reference/pinocchio_model.py (planar floating base PX, PY, RZ at the
foot tip, then one RZ per joint; ``v = (v_tip, omega_1, qd_1..qd_{n-1})``). Robots: the
built-ins ``paper`` and ``humanoid4`` and two seeded random chains for each n = 1..6
(tests/reference/chains.py); several random states each.

Checked, coordinate-free where possible:

(a) flight mass matrix: jumpbot's kinetic energy vs 1/2 v^T M_crba v for the same motion (the
    COM velocity taken from Pinocchio), and blockdiag(m I_2, M(theta)) vs A^T M_crba A, where
    A maps jumpbot's (v_cm, omega) to Pinocchio's v using Pinocchio's COM Jacobian;
(b) flight forward dynamics (aba): absolute angular accelerations and the COM acceleration;
(c) pinned stance: ``pin.forwardDynamics`` with the foot-tip frame's 2-D linear contact
    Jacobian: accelerations and ground force (``data.lambda_c``: the force on the robot,
    as M a + b = tau + J^T lambda; its sign is pinned down by a closed form below), passive
    and actuated pivot;
(d) flat foot: a fixed-base Pinocchio model of links 2..n (built here; ``buildReducedModel``
    of Pinocchio 4.1 crashed on this model): mass matrix, velocity + gravity terms
    (``nonLinearEffects``), aba accelerations; and the
    full model with the foot locked (3 constraint rows): ground force, ground torque and the
    centre of pressure = ground torque / normal force;
(e) inverse dynamics (rnea) in flight, pinned stance and flat foot, and round trips;
and a hypothesis test over any drawn chain (n = 2..6, max_examples = 20) of (b)-(d).

Tolerance: RTOL = 1e-9 relative; ATOL = 1e-9 times the largest |entry| of the reference
array (entries that cancel to ~0 are held to the scale of the quantity, not to themselves);
for a quantity that can vanish as a whole (ground force with g = 0 in the hypothesis test),
ATOL = 1e-9 times its physical scale, m (1 + g) N or m (1 + g) sum(l) N m; and there the
rtol is raised to the reference's own rounding bound eps * cond(M) where that exceeds 1e-9
(see reference_rtol).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.dynamics import flat, flight, stance
from tests.reference import pinocchio_model as pm
from tests.reference.chains import (
    random_flat_state,
    random_state,
    reference_robots,
    robots,
)
from tests.reference.tolerance import close

RTOL = 1e-9
STATES = 4  # random states per robot and test

ROBOTS = reference_robots()
IDS = [name for name, _ in ROBOTS]
ROBOT_LIST = [r for _, r in ROBOTS]
MULTI = [r for r in ROBOT_LIST if r.n >= 2]
MULTI_IDS = [name for name, r in ROBOTS if r.n >= 2]

def rng_for(robot, salt: int):
    return np.random.default_rng([salt, robot.n, int(robot.total_mass * 1e6) % (2**31)])


def crba(model, data, q):
    M = pin.crba(model, data, q)
    return np.triu(M) + np.triu(M, 1).T


def pin_tau(robot, tau, base=(0.0, 0.0, 0.0)):
    return np.concatenate([np.asarray(base, float), np.asarray(tau, float)])


def joint_rates(omega):
    """Pinocchio's rotational v block (omega_1, qd_1..) from absolute rates (L omega)."""
    omega = np.asarray(omega, float)
    return np.concatenate([omega[:1], np.diff(omega)])


def rates_map(n):
    """L (n, n) with Pinocchio's rotational v = L omega."""
    L = np.eye(n)
    L[1:, :-1] -= np.eye(n - 1)
    return L


# -- (a) mass matrix through kinetic energy ----------------------------------------------------

@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_flight_kinetic_energy_and_mass_matrix(robot):
    model, data = pm.build_model(robot)
    rng = rng_for(robot, 1)
    n = robot.n
    for _ in range(STATES):
        theta, omega, _ = random_state(rng, robot)
        foot = rng.uniform(-1, 1, 2)
        foot_vel = rng.uniform(-3, 3, 2)
        q, v = pm.to_pinocchio(theta, omega, foot, foot_vel)
        M = crba(model, data, q)
        pin.centerOfMass(model, data, q, v)
        v_cm = data.vcom[0][:2].copy()
        close(jumpbot.kinetic_energy(robot, theta, omega, v_cm), 0.5 * v @ M @ v)
        close(flight.kinetic_energy(robot, theta, omega, v_cm), 0.5 * v @ M @ v)
        # the whole matrix: A maps (v_cm, omega) -> v; foot_vel = v_cm - Jc_rot L omega
        Jc = pin.jacobianCenterOfMass(model, data, q)[:2]
        L = rates_map(n)
        A = np.zeros((n + 2, n + 2))
        A[:2, :2] = np.eye(2)
        A[:2, 2:] = -Jc[:, 2:] @ L
        A[2:, 2:] = L
        D = np.zeros((n + 2, n + 2))
        D[:2, :2] = robot.total_mass * np.eye(2)
        D[2:, 2:] = flight.mass_matrix(robot, theta)
        close(D, A.T @ M @ A)


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_stance_mass_matrix_through_kinetic_energy(robot):
    """The pinned-stance M_s is the CRBA block of the rotational coordinates (foot at rest)."""
    model, data = pm.build_model(robot)
    rng = rng_for(robot, 2)
    L = rates_map(robot.n)
    thetas, omegas = [], []
    for _ in range(STATES):
        theta, omega, _ = random_state(rng, robot)
        thetas.append(theta)
        omegas.append(omega)
    Ms = stance.mass_matrix(robot, np.array(thetas))  # one batch call
    Ks = stance.kinetic_energy(robot, np.array(thetas), np.array(omegas))
    for k, (theta, omega) in enumerate(zip(thetas, omegas)):
        q, v = pm.to_pinocchio(theta, omega)
        M = crba(model, data, q)
        close(Ks[k], 0.5 * v @ M @ v)
        close(Ms[k], L.T @ M[2:, 2:] @ L)


# -- (b) flight forward dynamics -----------------------------------------------------------------

@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_flight_forward_dynamics(robot):
    model, data = pm.build_model(robot)
    rng = rng_for(robot, 3)
    states = [random_state(rng, robot) for _ in range(STATES)]
    th, om, ta = (np.array(x) for x in zip(*states))
    batch = jumpbot.forward_dynamics(robot, "flight", th, om, ta)
    for k, (theta, omega, tau) in enumerate(states):
        foot_vel = rng.uniform(-2, 2, 2)
        q, v = pm.to_pinocchio(theta, omega, rng.uniform(-1, 1, 2), foot_vel)
        a = pin.aba(model, data, q, v, pin_tau(robot, tau))
        alpha_ref = pm.absolute_rates(a)
        pin.centerOfMass(model, data, q, v, a)
        acc_ref = data.acom[0][:2].copy()
        single = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
        close(single.alpha, alpha_ref, floor=1.0)  # torque-free rod: alpha = 0 exactly
        close(single.com_acc, acc_ref)
        assert single.ground_force is None and single.center_of_pressure is None
        alpha, com_acc = flight.accelerations(robot, theta, omega, tau)
        close(alpha, alpha_ref, floor=1.0)  # torque-free rod: alpha = 0 exactly
        close(com_acc, acc_ref)
        close(batch.alpha[k], alpha_ref, floor=1.0)  # torque-free rod: alpha = 0 exactly
        close(batch.com_acc[k], acc_ref)


# -- (c) pinned stance: constrained dynamics --------------------------------------------------

def pinned_reference(robot, model, data, theta, omega, tau, tau_ground=0.0):
    """(alpha, com_acc, ground force) of Pinocchio's contact dynamics with the foot tip held."""
    q, v = pm.to_pinocchio(theta, omega)
    fid = model.getFrameId("foot_tip")
    pin.computeJointJacobians(model, data, q)
    pin.framesForwardKinematics(model, data, q)
    J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:2].copy()
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    drift = pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED).linear[:2]
    a = pin.forwardDynamics(model, data, q, v, pin_tau(robot, tau, (0.0, 0.0, tau_ground)),
                            J, drift.copy())
    a = a.copy()
    force = data.lambda_c.copy()
    pin.centerOfMass(model, data, q, v, a)
    return pm.absolute_rates(a), data.acom[0][:2].copy(), force, a


def test_pinocchio_contact_force_sign_closed_form():
    """Pins down lambda_c's sign: a one-link pendulum released horizontally, foot tip pinned.

    alpha = -m g c / (I + m c^2) (c = alpha_1 l_1), the ground pushes up with
    m (g + c alpha) > 0 and no horizontal force (the COM velocity is zero).
    """
    robot = jumpbot.robot_from_dict({"name": "rod", "links": [
        {"name": "rod", "length": 0.8, "com_ratio": 0.5, "mass": 2.0, "inertia": 0.1}]})
    model, data = pm.build_model(robot)
    alpha, _, force, _ = pinned_reference(robot, model, data, [0.0], [0.0], [])
    c, m, I, g = 0.4, 2.0, 0.1, robot.gravity
    a = -m * g * c / (I + m * c * c)
    assert_allclose(alpha, [a], rtol=1e-12, atol=0)
    assert_allclose(force, [0.0, m * (g + c * a)], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_pinned_stance_forward_dynamics(robot):
    model, data = pm.build_model(robot)
    rng = rng_for(robot, 4)
    states = [random_state(rng, robot) for _ in range(STATES)]
    th, om, ta = (np.array(x) for x in zip(*states))
    batch = jumpbot.forward_dynamics(robot, "stance", th, om, ta)
    for k, (theta, omega, tau) in enumerate(states):
        alpha_ref, acc_ref, force_ref, _ = pinned_reference(robot, model, data, theta, omega, tau)
        res = jumpbot.forward_dynamics(robot, "stance", theta, omega, tau)
        close(res.alpha, alpha_ref)
        close(res.com_acc, acc_ref)
        close(res.ground_force, force_ref)
        assert res.center_of_pressure is None
        close(res.ground_torque, 0.0)
        alpha, com_acc, force = stance.accelerations(robot, theta, omega, tau)
        close(alpha, alpha_ref)
        close(force, force_ref)
        close(batch.alpha[k], alpha_ref)
        close(batch.ground_force[k], force_ref)


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_pinned_stance_actuated_pivot(robot):
    """stance_pivot = "actuated": n torques, the first from the ground on link 1."""
    robot = dataclasses.replace(robot, stance_pivot="actuated")
    model, data = pm.build_model(robot)
    rng = rng_for(robot, 5)
    for _ in range(STATES):
        theta, omega, tau = random_state(rng, robot)
        tau_g = rng.uniform(-1, 1) * robot.total_mass * robot.gravity * float(robot.lengths[0])
        alpha_ref, acc_ref, force_ref, _ = pinned_reference(robot, model, data, theta, omega,
                                                            tau, tau_g)
        res = jumpbot.forward_dynamics(robot, "stance", theta, omega,
                   np.r_[tau_g, tau])
        close(res.alpha, alpha_ref)
        close(res.com_acc, acc_ref)
        close(res.ground_force, force_ref)
        close(res.ground_torque, tau_g)


# -- (d) flat foot ----------------------------------------------------------------------------

def flat_reference(robot, model, data, theta, omega, tau):
    """Pinocchio with the foot held: fixed-base model (M, b, aba) and full model (wrench)."""
    n = robot.n
    q, v = pm.to_pinocchio(theta, omega)
    fixed, fdata = pm.fixed_base_model(robot, float(theta[0]))
    qr, vr = q[3:], v[3:]
    Mr = crba(fixed, fdata, qr)
    br = pin.nonLinearEffects(fixed, fdata, qr, vr).copy()
    ar = pin.aba(fixed, fdata, qr, vr, np.asarray(tau, float)).copy()
    # the full model with the foot tip position and link 1's angle held: 3 rows [I_3 0]
    J = np.zeros((3, n + 2))
    J[:, :3] = np.eye(3)
    a = pin.forwardDynamics(model, data, q, v, pin_tau(robot, tau), J, np.zeros(3)).copy()
    wrench = data.lambda_c.copy()  # (F_x, F_y, torque about the foot tip) on the robot
    pin.centerOfMass(model, data, q, v, a)
    return Mr, br, ar, a, wrench, data.acom[0][:2].copy()


@pytest.mark.parametrize("robot", MULTI, ids=MULTI_IDS)
def test_flat_foot(robot):
    model, data = pm.build_model(robot)
    rng = rng_for(robot, 6)
    n = robot.n
    Lr = np.tril(np.ones((n - 1, n - 1)))  # omega_2..n = Lr qd (theta_1 held)
    states = [random_flat_state(rng, robot) for _ in range(STATES)]
    th, om, ta = (np.array(x) for x in zip(*states))
    batch = jumpbot.forward_dynamics(robot, "flat", th, om, ta)
    for k, (theta, omega, tau) in enumerate(states):
        Mr, br, ar, a, wrench, acc_ref = flat_reference(robot, model, data, theta, omega, tau)
        # mass matrix and velocity + gravity terms, mapped to Pinocchio's joint coordinates
        close(Lr.T @ flat.mass_matrix(robot, theta) @ Lr, Mr)
        bias = flat.velocity_terms(robot, theta, omega) + flat.gravity_torques(robot, theta)
        close(Lr.T @ bias, br)
        # accelerations: reduced-model aba and the locked full model agree with jumpbot
        alpha_ref = np.concatenate([[0.0], np.cumsum(ar)])
        close(pm.absolute_rates(a), alpha_ref)
        res = jumpbot.forward_dynamics(robot, "flat", theta, omega, tau)
        close(res.alpha, alpha_ref)
        close(res.com_acc, acc_ref)
        close(res.ground_force, wrench[:2])
        close(res.ground_torque, wrench[2])
        if wrench[1] > 0:
            close(res.center_of_pressure, wrench[2] / wrench[1])
        else:
            assert np.isnan(res.center_of_pressure)
        close(batch.alpha[k], alpha_ref)
        close(batch.ground_force[k], wrench[:2])
        close(batch.ground_torque[k], wrench[2])


@pytest.mark.parametrize("theta1", [0.0, np.pi])
def test_flat_foot_center_of_pressure_standing(theta1):
    """humanoid4 standing nearly still: the normal force is positive, the CoP a real number."""
    robot = jumpbot.load_robot("humanoid4")
    model, data = pm.build_model(robot)
    theta = np.array([theta1, 1.5, 1.6, 1.65])
    omega = np.array([0.0, 0.1, -0.2, 0.1])
    tau = np.array([5.0, -3.0, 2.0])
    *_, wrench, _ = flat_reference(robot, model, data, theta, omega, tau)
    assert wrench[1] > 0
    res = jumpbot.forward_dynamics(robot, "flat", theta, omega, tau)
    close(res.center_of_pressure, wrench[2] / wrench[1])


# -- (e) inverse dynamics -----------------------------------------------------------------------

@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_flight_inverse_dynamics(robot):
    model, data = pm.build_model(robot)
    rng = rng_for(robot, 7)
    n = robot.n
    for _ in range(STATES):
        theta, omega, tau = random_state(rng, robot)
        q, v = pm.to_pinocchio(theta, omega, rng.uniform(-1, 1, 2), rng.uniform(-2, 2, 2))
        # round trip: torques -> aba -> jumpbot inverse gives them back, nothing external
        a = pin.aba(model, data, q, v, pin_tau(robot, tau))
        alpha = pm.absolute_rates(a)
        inv = jumpbot.inverse_dynamics(robot, "flight", theta, omega, alpha)
        scale = np.max(np.abs(np.r_[tau, 1.0 * robot.total_mass * robot.gravity]))
        assert_allclose(inv.tau, tau, rtol=RTOL, atol=RTOL * scale)
        assert_allclose(inv.base_torque, 0.0, rtol=0, atol=RTOL * scale)
        assert_allclose(inv.base_force, 0.0, rtol=0, atol=RTOL * scale)
        # any accelerations with the COM in free fall: what the motion needs from outside is a
        # pure couple on link 1 (a residual force would have a point of application that
        # changes the joint torques; jumpbot's convention is a force at the COM, Pinocchio's
        # at its base). The rnea forces on the base: (0, 0, couple), then the joint torques.
        alpha = rng.uniform(-50, 50, n)
        com_acc = np.array([0.0, -robot.gravity])
        a = np.concatenate([[0.0, 0.0], joint_rates(alpha)])
        pin.centerOfMass(model, data, q, v, a)
        a[:2] = com_acc - data.acom[0][:2]  # a moving base translates the COM one to one
        f = pin.rnea(model, data, q, v, a).copy()
        pin.centerOfMass(model, data, q, v, a)
        close(data.acom[0][:2], com_acc)
        scale = np.max(np.abs(f))
        assert_allclose(f[:2], 0.0, rtol=0, atol=RTOL * scale)
        for inv in (jumpbot.inverse_dynamics(robot, "flight", theta, omega, alpha),
                    jumpbot.inverse_dynamics(robot, "flight", theta, omega, alpha, com_acc)):
            assert_allclose(inv.tau, f[3:], rtol=RTOL, atol=RTOL * scale)
            assert_allclose(inv.base_torque, f[2], rtol=RTOL, atol=RTOL * scale)
            assert_allclose(inv.base_force, 0.0, rtol=0, atol=RTOL * scale)
        # a COM acceleration other than free fall needs m (com_acc + g y) from outside
        com_acc = rng.uniform(-20, 20, 2)
        inv = jumpbot.inverse_dynamics(robot, "flight", theta, omega, alpha, com_acc)
        close(inv.base_force, robot.total_mass * (com_acc + np.array([0.0, robot.gravity])))


@pytest.mark.parametrize("robot", ROBOT_LIST, ids=IDS)
def test_stance_inverse_dynamics(robot):
    model, data = pm.build_model(robot)
    rng = rng_for(robot, 8)
    n = robot.n
    for _ in range(STATES):
        theta, omega, _ = random_state(rng, robot)
        alpha = rng.uniform(-50, 50, n)
        q, v = pm.to_pinocchio(theta, omega)
        a = np.concatenate([[0.0, 0.0], joint_rates(alpha)])
        f = pin.rnea(model, data, q, v, a).copy()  # (F_x, F_y, ground torque, tau)
        inv = jumpbot.inverse_dynamics(robot, "stance", theta, omega, alpha)
        if n > 1:
            close(inv.tau, f[3:])
        close(inv.base_torque, f[2])
        close(inv.base_force, f[:2])
        # round trip through Pinocchio's contact dynamics (passive pivot: f[2] must be zero,
        # so rebuild a reachable motion from the torques)
        if n > 1:
            alpha_ref, _, force_ref, _ = pinned_reference(robot, model, data, theta, omega, f[3:])
            inv2 = jumpbot.inverse_dynamics(robot, "stance", theta, omega, alpha_ref)
            close(inv2.tau, f[3:])
            assert_allclose(inv2.base_torque, 0.0, rtol=0, atol=RTOL * np.max(np.abs(f)))
            close(inv2.base_force, force_ref)


@pytest.mark.parametrize("robot", MULTI, ids=MULTI_IDS)
def test_flat_inverse_dynamics(robot):
    model, data = pm.build_model(robot)
    rng = rng_for(robot, 9)
    n = robot.n
    for _ in range(STATES):
        theta, omega, _ = random_flat_state(rng, robot)
        alpha = rng.uniform(-50, 50, n)
        alpha[0] = 0.0
        q, v = pm.to_pinocchio(theta, omega)
        a = np.concatenate([[0.0, 0.0], joint_rates(alpha)])
        f = pin.rnea(model, data, q, v, a).copy()
        inv = jumpbot.inverse_dynamics(robot, "flat", theta, omega, alpha)
        close(inv.tau, f[3:])
        close(inv.base_torque, f[2])
        close(inv.base_force, f[:2])
        # forward again with those torques gives alpha back
        res = jumpbot.forward_dynamics(robot, "flat", theta, omega, inv.tau)
        close(res.alpha, alpha)


# -- hypothesis: any valid chain ------------------------------------------------------------------

def reference_rtol(model, data, q):
    """RTOL, or the reference's own rounding bound eps * cond(M_crba) when that is larger.

    Pinocchio's floating-base solve is backward stable, so its accelerations carry a
    relative error up to ~eps * cond(M); for the drawn chains with mass ratios up to 5000
    this reaches 1e-9 (one chain in ~1500: jumpbot matched a 40-digit mpmath solution of
    the same equations to 5e-16 where Pinocchio and MuJoCo were 1e-9 and 2e-9 off).
    """
    return max(RTOL, np.finfo(float).eps * np.linalg.cond(crba(model, data, q)))


@settings(max_examples=20, deadline=None)
@given(robot=robots(min_n=2, max_n=6), seed=st.integers(0, 2**32 - 1))
def test_any_chain_flight_stance_flat(robot, seed):
    """Flight, pinned-stance and flat-foot accelerations and ground forces for drawn chains."""
    model, data = pm.build_model(robot)
    rng = np.random.default_rng(seed)
    theta, omega, tau = random_state(rng, robot)
    # scales for quantities that can vanish exactly (g = 0, COMs on the joints)
    f0 = robot.total_mass * (1.0 + robot.gravity)
    t0 = f0 * float(np.sum(robot.lengths))
    q, v = pm.to_pinocchio(theta, omega)
    tol = reference_rtol(model, data, q)
    alpha_ref = pm.absolute_rates(pin.aba(model, data, q, v, pin_tau(robot, tau)))
    close(jumpbot.forward_dynamics(robot, "flight", theta, omega, tau).alpha, alpha_ref, tol)
    alpha_ref, acc_ref, force_ref, _ = pinned_reference(robot, model, data, theta, omega, tau)
    res = jumpbot.forward_dynamics(robot, "stance", theta, omega, tau)
    close(res.alpha, alpha_ref, tol)
    close(res.ground_force, force_ref, tol, floor=f0)
    theta, omega, tau = random_flat_state(rng, robot)
    _, _, ar, _, wrench, _ = flat_reference(robot, model, data, theta, omega, tau)
    tol = reference_rtol(model, data, pm.to_pinocchio(theta, omega)[0])
    res = jumpbot.forward_dynamics(robot, "flat", theta, omega, tau)
    close(res.alpha, np.concatenate([[0.0], np.cumsum(ar)]), tol)
    close(res.ground_force, wrench[:2], tol, floor=f0)
    close(res.ground_torque, wrench[2], tol, floor=t0)
