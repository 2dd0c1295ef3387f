"""The slide phases of a jump (kernels/jump.py): consistency checks against the phases they
generalise, and the friction law they impose."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import jumpbot
import jumpbot.jumps as J
from jumpbot.kernels import jump as K
from jumpbot.kinematics import com_position, com_velocity
from jumpbot.options import Actuation, Ground
from jumpbot.references import StepReference
from jumpbot.sim.jump import kernel_parameters
from jumpbot.state import s_to_theta

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "robots"


def _evaluate(robot, phase, y_s, mu, sigma, servo=False, tip=(0.0, 0.0), tip_vel=(0.0, 0.0)):
    m, n = robot.n - 1, robot.n
    q0 = y_s[1:n]
    prog = J.JumpProgram((J.Stage(StepReference(tuple(q0))),))   # hold the posture
    P = kernel_parameters(robot, prog, phase, np.r_[0.0, q0], ground=Ground(mu=mu),
                          actuation=Actuation(servo=servo, joint_stops=False))
    y = np.zeros(K.n_state(n, 0))
    y[:2 * n] = y_s
    theta, omega = s_to_theta(y_s[:n]), s_to_theta(y_s[n:])
    if phase in K.COM_BASED:   # the base point is the COM (the tip at tip, moving at tip_vel)
        y[2 * n:2 * n + 2] = com_position(robot, theta) + tip
        y[2 * n + 2:2 * n + 4] = com_velocity(robot, theta, omega) + tip_vel
    K.set_slide_sign(P, sigma)
    dy = np.zeros_like(y)
    K.evaluate(0.0, y, dy, P)
    aux = K.read_aux(P.aux[None, :], n)
    return (dy[n:2 * n].copy(), np.r_[aux.ground_force[0], aux.ground_torque[0]], dy,
            aux.tau[0])


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_frictionless_slides_equal_the_pinned_phases_when_the_ground_force_is_vertical(name,
                                                                                   seed):
    """With mu = 0 a slide has no tangential force; a pinned phase whose tangential force
    happens to be 0 is then the same motion. Drive the joints with the flat/stance model's
    own torques at rest: the horizontal ground force is not zero in general, so compare
    instead the normal force, the couple and the accelerations of the flat foot when F_x is
    removed on both sides: the flat slide with mu = 0 must reproduce F_y and tau_g of the
    pinned flat phase at a static state whose COM does not accelerate sideways."""
    robot = jumpbot.load_robot(name)
    n = robot.n
    rng = np.random.default_rng(seed)
    q = J.stand_posture(robot, rng.uniform(0.0, 0.6))
    y = np.r_[0.0, q, np.zeros(n)]
    sdd_flat, (fx, fy, tg), _, _ = _evaluate(robot, K.FLAT, y, 0.8, 1.0)
    # the computed-torque law holds the posture: no acceleration, so no sideways force
    assert np.max(np.abs(sdd_flat)) < 1e-9 and abs(fx) < 1e-9
    sdd_s, (fx_s, fy_s, tg_s), _, _ = _evaluate(robot, K.FLAT_SLIDE, y, 0.0, 1.0)
    np.testing.assert_allclose(sdd_s, sdd_flat, atol=1e-9)
    assert abs(fx_s) == 0.0
    np.testing.assert_allclose([fy_s, tg_s], [fy, tg], rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("phase", [K.SLIDE, K.FLAT_SLIDE])
@pytest.mark.parametrize("sigma", [1.0, -1.0])
def test_a_slide_keeps_the_tip_on_the_ground_with_coulomb_friction(phase, sigma):
    """In a slide F_x = sigma mu F_y, and the tip's vertical acceleration is 0: the COM's
    acceleration equals the tip's plus the chain's relative one."""
    robot = jumpbot.load_robot("paper")
    n = robot.n
    rng = np.random.default_rng(5)
    s = np.r_[0.0 if phase == K.FLAT_SLIDE else 0.2, J.stand_posture(robot, 0.3)]
    sd = np.r_[0.0 if phase == K.FLAT_SLIDE else 0.7, rng.normal(0, 1.0, n - 1)]
    sdd, (fx, fy, tg), dy, _ = _evaluate(robot, phase, np.r_[s, sd], 0.6, sigma)
    assert fx == pytest.approx(sigma * 0.6 * fy, rel=1e-14)
    # tip height = c_y - sum b_j sin theta_j: its second derivative must vanish
    theta, omega = s_to_theta(s), s_to_theta(sd)
    alpha = np.cumsum(sdd)
    b = robot.barycentric_offsets
    cy_dd = dy[2 * n + 3]
    tip_dd = cy_dd - np.sum(b * (np.cos(theta) * alpha - np.sin(theta) * omega**2))
    assert abs(tip_dd) < 1e-10
    if phase == K.FLAT_SLIDE:
        assert sdd[0] == 0.0


def _heel_state(robot, seed, sigma):
    """A state of the foot on its heel (theta_1 < 0: the heel at y = 0, the tip raised), the
    heel's vertical velocity 0 and its horizontal one against sigma (friction opposes the
    sliding): (s, sd, tip position, tip velocity)."""
    n = robot.n
    rng = np.random.default_rng(seed)
    l1 = robot.lengths[0]
    s = np.r_[-rng.uniform(0.02, 0.2), J.stand_posture(robot, rng.uniform(0.1, 0.5))]
    sd = rng.normal(0.0, 1.0, n)
    th1, om1 = s[0], sd[0]
    tip = np.array([0.0, -l1 * np.sin(th1)])
    heel_vel = np.array([-sigma * 0.1, 0.0])
    tip_vel = heel_vel - l1 * om1 * np.array([-np.sin(th1), np.cos(th1)])
    return s, sd, tip, tip_vel


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
@pytest.mark.parametrize("sigma", [1.0, -1.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_a_sliding_heel_matches_pinocchio(name, sigma, seed):
    """HEEL_SLIDE: the foot on its heel, the heel sliding with Coulomb friction F_x = sigma
    mu F_y and its height held. Pinocchio's floating-base model (the tip as its root) with
    the same joint torques and that force at the heel (joint rz_1's origin), M a + h =
    S^T tau + J_h^T (sigma mu, 1) F_y and the heel's vertical acceleration J_h,y a +
    (J_h' v)_y = 0, solved for (a, F_y): the accelerations, F_y and the COM's acceleration
    must be the kernel's."""
    import pinocchio as pin

    from tests.reference.pinocchio_model import build_model, to_pinocchio

    robot = jumpbot.load_robot(name)
    n = robot.n
    mu = 0.7
    s, sd, tip, tip_vel = _heel_state(robot, seed, sigma)
    # tau: the joint torques the kernel applied (no servo, friction or stops: the command)
    sdd, (fx, fy, _), dy, tau = _evaluate(robot, K.HEEL_SLIDE, np.r_[s, sd], mu, sigma,
                                          tip=tip, tip_vel=tip_vel)
    assert fx == pytest.approx(sigma * mu * fy, rel=1e-14)
    theta, omega = s_to_theta(s), s_to_theta(sd)

    model, data = build_model(robot)
    q, v = to_pinocchio(theta, omega, tip, tip_vel)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    h = pin.nonLinearEffects(model, data, q, v)
    pin.computeJointJacobians(model, data, q)
    Jh = pin.getJointJacobian(model, data, 4, pin.LOCAL_WORLD_ALIGNED)[:2]
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    drift = pin.getClassicalAcceleration(model, data, 4, pin.LOCAL_WORLD_ALIGNED).linear[:2]
    assert abs(Jh[1] @ v) < 1e-12                    # the heel does not move vertically
    direction = Jh.T @ np.array([sigma * mu, 1.0])
    A = np.zeros((model.nv + 1, model.nv + 1))
    A[:model.nv, :model.nv] = M
    A[:model.nv, -1] = -direction
    A[-1, :model.nv] = Jh[1]
    rhs = np.r_[np.r_[0.0, 0.0, 0.0, tau] - h, -drift[1]]
    sol = np.linalg.solve(A, rhs)
    a, Fy = sol[:-1], sol[-1]
    np.testing.assert_allclose(sdd, a[2:], rtol=1e-8, atol=1e-8 * (1 + np.abs(a).max()))
    assert fy == pytest.approx(Fy, rel=1e-8)
    pin.centerOfMass(model, data, q, v, a)
    np.testing.assert_allclose(dy[2 * n + 2:2 * n + 4], data.acom[0][:2], rtol=1e-8,
                               atol=1e-8 * robot.gravity)


def _heel_acc(robot, theta, omega, tip, tip_vel, tau):
    """Pinocchio: the floating chain (the tip its root) in flight under the joint torques
    tau: (accelerations a, the heel's vertical acceleration, the COM's acceleration)."""
    import pinocchio as pin

    from tests.reference.pinocchio_model import build_model, to_pinocchio

    model, data = build_model(robot)
    q, v = to_pinocchio(theta, omega, tip, tip_vel)
    a = pin.aba(model, data, q, v, np.r_[0.0, 0.0, 0.0, tau])
    pin.forwardKinematics(model, data, q, v, a)
    heel = pin.getClassicalAcceleration(model, data, 4, pin.LOCAL_WORLD_ALIGNED).linear[1]
    pin.centerOfMass(model, data, q, v, a)
    return a, heel, data.acom[0][:2].copy()


@pytest.mark.parametrize("name", ["humanoid4", str(EXAMPLES / "humanoid4_actuated.toml")])
def test_a_grazing_heel_blends_the_two_laws_to_stay_on_the_ground(name):
    """GRAZE: the ground law lifts the heel off, the flight law drives it back down. The
    kernel's torque must be the convex blend lam tau_ground + (1 - lam) tau_flight of the
    two laws' torques (the kernel's HEEL and FLIGHT evaluations at the same state) with
    lam = a_f / (a_f - a_g), a_g > 0 > a_f the heel's vertical accelerations in flight
    under each law's torques, all three from Pinocchio's aba; under the blend Pinocchio's
    heel does not accelerate vertically, the accelerations are the kernel's, and the ground
    exerts nothing (the COM falls freely). Checked on every heel state of a random search
    where the laws disagree so (at least five per robot; on paper's heel states both laws
    let the heel fall, so paper has none)."""
    robot = jumpbot.load_robot(name)
    n = robot.n
    found = 0
    for seed in range(60):
        s, sd, tip, tip_vel = _heel_state(robot, seed, 1.0)
        tip_vel = tip_vel + np.array([0.1, 0.0])          # the heel at rest
        theta, omega = s_to_theta(s), s_to_theta(sd)
        _, _, _, tau_g = _evaluate(robot, K.HEEL, np.r_[s, sd], 0.7, 1.0, tip=tip,
                                   tip_vel=tip_vel)
        _, _, _, tau_f = _evaluate(robot, K.FLIGHT, np.r_[s, sd], 0.7, 1.0, tip=tip,
                                   tip_vel=tip_vel)
        _, a_g, _ = _heel_acc(robot, theta, omega, tip, tip_vel, tau_g)
        _, a_f, _ = _heel_acc(robot, theta, omega, tip, tip_vel, tau_f)
        if not (a_g > 1e-3 and a_f < -1e-3):
            continue
        found += 1
        sdd, force, dy, tau = _evaluate(robot, K.GRAZE, np.r_[s, sd], 0.7, 1.0, tip=tip,
                                        tip_vel=tip_vel)
        lam = a_f / (a_f - a_g)
        np.testing.assert_allclose(tau, lam * tau_g + (1 - lam) * tau_f, rtol=1e-9,
                                   atol=1e-9 * np.abs(tau_g).max())
        a, heel, acom = _heel_acc(robot, theta, omega, tip, tip_vel, tau)
        assert abs(heel) < 1e-8 * (abs(a_g) + abs(a_f))
        np.testing.assert_allclose(sdd, a[2:], rtol=1e-8, atol=1e-8 * (1 + np.abs(a).max()))
        assert np.all(force == 0.0)
        np.testing.assert_allclose(dy[2 * n + 2:2 * n + 4], [0.0, -robot.gravity], atol=1e-12)
        np.testing.assert_allclose(acom, [0.0, -robot.gravity], atol=1e-8 * robot.gravity)
    assert found >= 5
