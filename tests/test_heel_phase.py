"""The heel phase (the foot pivoting on its heel, the tip in the air) against Pinocchio.

In the whole-jump kernel the heel phase runs the flight equations about the COM with the
heel (link 1's far end) held on the ground by a force (kernels/jump.py
``_heel_accelerations``). Pinocchio's constrained forward dynamics on the floating-base
model, with the heel's two rows and their drift, gives the same motion: the absolute
angular accelerations and the ground's force on the heel, for the torques the kernel's own
controller commands at that state (no servo limits, no stops, so the joints get exactly
those). Several states per robot, the foot tilted both ways, rates of both signs.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import jumpbot
from jumpbot.kernels import jump as K
from jumpbot.kinematics import com_position, com_velocity
from jumpbot.options import Actuation
from jumpbot.program_design import stand_posture
from jumpbot.programs import JumpProgram, Stage
from jumpbot.references import StepReference
from jumpbot.sim.jump import kernel_parameters
from jumpbot.state import s_to_theta
from tests.reference.pinocchio_model import build_model, to_pinocchio


def _kernel_heel(robot, s, sd):
    """(absolute angular accelerations, ground force on the heel, joint torques) of the
    kernel's heel phase at s, sd (the heel at the origin, at rest)."""
    m = robot.n - 1
    target = tuple(np.asarray(s[1:]) + 0.3)     # a command the joints have to follow
    prog = JumpProgram((Stage(StepReference(target)),))
    P = kernel_parameters(robot, prog, K.HEEL, s,
                          actuation=Actuation(servo=False, joint_stops=False))
    theta, omega = s_to_theta(s), s_to_theta(sd)
    l1 = robot.lengths[0]
    tip = -l1 * np.array([np.cos(theta[0]), np.sin(theta[0])])
    tip_vel = l1 * omega[0] * np.array([np.sin(theta[0]), -np.cos(theta[0])])
    com = tip + com_position(robot, theta)
    com_vel = tip_vel + com_velocity(robot, theta, omega)
    y = K.initial_state(P, s, sd, com, com_vel)
    dy = np.zeros_like(y)
    K.evaluate(0.0, y, dy, P)
    aux = K.read_aux(P.aux[None, :], robot.n)
    return (np.cumsum(aux.sdd[0]), aux.ground_force[0], aux.tau[0][:m], tip, tip_vel, theta,
            omega)


def _pinocchio_heel(robot, theta, omega, tip, tip_vel, tau):
    model, data = build_model(robot)
    q, v = to_pinocchio(theta, omega, tip, tip_vel)
    pin.computeJointJacobians(model, data, q)
    J = pin.getJointJacobian(model, data, 4, pin.LOCAL_WORLD_ALIGNED)[:2]   # joint 1: heel
    pin.forwardKinematics(model, data, q, v, np.zeros(model.nv))
    drift = pin.getClassicalAcceleration(model, data, 4, pin.LOCAL_WORLD_ALIGNED).linear[:2]
    a = pin.forwardDynamics(model, data, q, v, np.r_[0.0, 0.0, 0.0, tau], J, drift)
    return np.cumsum(a[2:]), data.lambda_c.copy(), J @ a + drift


STATES = [(-0.15, 0.7), (0.1, -1.5), (-0.05, 2.5)]   # (theta_1, rate scale)


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
@pytest.mark.parametrize("tilt,rate", STATES)
def test_heel_phase_matches_pinocchio(name, tilt, rate):
    robot = jumpbot.load_robot(name)
    rng = np.random.default_rng(abs(hash((name, tilt))) % 2**32)
    q = stand_posture(robot, 0.3) + rng.uniform(-0.1, 0.1, robot.n - 1)
    s = np.r_[tilt, q]
    sd = rate * rng.uniform(-1.0, 1.0, robot.n)
    alpha, force, tau, tip, tip_vel, theta, omega = _kernel_heel(robot, s, sd)
    ref_alpha, ref_force, heel_acc = _pinocchio_heel(robot, theta, omega, tip, tip_vel, tau)
    assert np.abs(heel_acc).max() <= 1e-9 * (1 + np.abs(ref_alpha).max())   # held
    scale = 1 + np.abs(ref_alpha).max()
    np.testing.assert_allclose(alpha, ref_alpha, rtol=0, atol=1e-9 * scale)
    weight = robot.total_mass * robot.gravity
    np.testing.assert_allclose(force, ref_force, rtol=0,
                               atol=1e-9 * (weight + np.abs(ref_force).max()))


def test_a_heel_first_landing_is_a_touchdown_and_a_landing_of_the_program():
    """paper falling with its foot tilted heel-down: the heel strikes first (flight -> heel,
    no longer ``fell``), and the program's ``landing`` switch fires at that instant, so the
    landing stage starts there (it is the one event of a landing that comes heel first)."""
    from jumpbot.jumps import jump
    from jumpbot.references import CaptureReference, Switch
    from jumpbot.state import FlightState

    robot = jumpbot.load_robot("paper")
    q = stand_posture(robot, 0.3)
    s = np.r_[-0.2, q]                          # theta_1 < 0: the heel below the tip
    theta = s_to_theta(s)
    l1 = robot.lengths[0]
    heel_above = 0.005
    tip = np.array([0.0, heel_above - l1 * np.sin(theta[0])])
    com = tip + com_position(robot, theta)
    prog = JumpProgram((Stage(CaptureReference(tuple(q), 0.1), Switch("event", event="landing"),
                              name="fall"),
                        Stage(CaptureReference(tuple(q), 0.3, keep_rates=False), None,
                              name="landed")))
    tr = jump(robot, prog, 0.1, start=FlightState(s, com, np.zeros(robot.n),
                                                   np.array([0.0, -0.5])))
    first = next(e for e in tr.events if e.kind in ("heel_strike", "touchdown", "fell"))
    assert first.kind == "heel_strike" and first.phase_before == "flight"
    assert first.phase_after in ("heel", "flat")
    switch = next(e for e in tr.events if e.kind == "program")
    assert switch.t == first.t and switch.data["stage"] == 2
