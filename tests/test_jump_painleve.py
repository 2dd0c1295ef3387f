"""Painleve's paradox in the whole-jump kernel: a point sliding alone (the tip in SLIDE, the
heel in HEEL_SLIDE) accelerates vertically by D F_y + a_free. D and a_free are checked
against Pinocchio's inverse mass matrix and against the closed form of a uniform rod on its
end; a slide that reaches D <= 0 lifts off or ends with ``painleve`` instead of the
integrator's step collapsing."""

from __future__ import annotations

import numpy as np
import pytest

import jumpbot
import jumpbot.jumps as J
from jumpbot.kernels import jump as K
from jumpbot.kinematics import com_position, com_velocity
from jumpbot.model import robot_from_dict
from jumpbot.options import Actuation, Ground
from jumpbot.references import StepReference
from jumpbot.sim.jump import kernel_parameters
from jumpbot.state import s_to_theta


def _slide_normal(robot, phase, s, sd, mu, sigma, tip, tip_vel):
    """The kernel in ``phase`` at (s, sd), the tip at ``tip`` moving at ``tip_vel``: (D,
    a_free, the joint torques applied, F_y)."""
    n = robot.n
    prog = J.JumpProgram((J.Stage(StepReference(tuple(s[1:]))),))
    P = kernel_parameters(robot, prog, phase, np.r_[0.0, s[1:]], ground=Ground(mu=mu),
                          actuation=Actuation(servo=False, joint_stops=False))
    y = np.zeros(K.n_state(n, 0))
    y[:n], y[n:2 * n] = s, sd
    theta, omega = s_to_theta(s), s_to_theta(sd)
    y[2 * n:2 * n + 2] = com_position(robot, theta) + tip
    y[2 * n + 2:2 * n + 4] = com_velocity(robot, theta, omega) + tip_vel
    K.set_slide_sign(P, sigma)
    K.evaluate(0.0, y, np.zeros_like(y), P)
    aux = K.read_aux(P.aux[None, :], n)
    d, a_free = aux.slide_normal[0]
    return d, a_free, aux.tau[0], aux.ground_force[0, 1]


def _state(robot, phase, seed, sigma):
    """A sliding state: the tip on the ground (SLIDE) or the heel on it (HEEL_SLIDE, the tip
    raised), the sliding point moving against sigma, no vertical velocity."""
    n = robot.n
    rng = np.random.default_rng(seed)
    l1 = robot.lengths[0]
    q = J.stand_posture(robot, rng.uniform(0.1, 0.5))
    sd = rng.normal(0.0, 1.0, n)
    if phase == K.SLIDE:
        s = np.r_[rng.uniform(0.05, 0.4), q]
        return s, sd, np.zeros(2), np.array([-sigma * 0.1, 0.0])
    s = np.r_[-rng.uniform(0.02, 0.2), q]
    th1, om1 = s[0], sd[0]
    tip = np.array([0.0, -l1 * np.sin(th1)])
    tip_vel = np.array([-sigma * 0.1, 0.0]) - l1 * om1 * np.array([-np.sin(th1), np.cos(th1)])
    return s, sd, tip, tip_vel


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
@pytest.mark.parametrize("phase", [K.SLIDE, K.HEEL_SLIDE])
@pytest.mark.parametrize("sigma", [1.0, -1.0])
@pytest.mark.parametrize("seed", [0, 1])
def test_the_sliding_points_normal_coefficient_matches_pinocchio(name, phase, sigma, seed):
    """D = (J M^-1 J^T)_yy + sigma mu (J M^-1 J^T)_yx at the sliding point (Pinocchio's crba
    of the floating chain, the tip its root; the heel is joint rz_1's origin), a_free its
    vertical acceleration under the same joint torques with no ground force (aba), and the
    kernel's F_y = -a_free / D."""
    import pinocchio as pin

    from tests.reference.pinocchio_model import build_model, to_pinocchio

    robot = jumpbot.load_robot(name)
    mu = 0.9
    s, sd, tip, tip_vel = _state(robot, phase, seed, sigma)
    d, a_free, tau, fy = _slide_normal(robot, phase, s, sd, mu, sigma, tip, tip_vel)
    model, data = build_model(robot)
    q, v = to_pinocchio(s_to_theta(s), s_to_theta(sd), tip, tip_vel)
    M = pin.crba(model, data, q)
    M = np.triu(M) + np.triu(M, 1).T
    a = pin.aba(model, data, q, v, np.r_[0.0, 0.0, 0.0, tau])
    if phase == K.SLIDE:   # the root's prismatic joints are the tip's world coordinates
        Jp = np.eye(model.nv)[:2]
        a_pt = a[1]
    else:
        pin.computeJointJacobians(model, data, q)
        Jp = pin.getJointJacobian(model, data, 4, pin.LOCAL_WORLD_ALIGNED)[:2]
        pin.forwardKinematics(model, data, q, v, a)
        a_pt = pin.getClassicalAcceleration(model, data, 4, pin.LOCAL_WORLD_ALIGNED).linear[1]
    G = Jp @ np.linalg.solve(M, Jp.T)
    assert d == pytest.approx(G[1, 1] + sigma * mu * G[1, 0], rel=1e-9)
    assert a_free == pytest.approx(a_pt, rel=1e-9, abs=1e-9 * robot.gravity)
    assert fy == pytest.approx(-a_free / d, rel=1e-9)


def _rod(theta1):
    """A uniform rod (1 kg, 1 m) standing on its end at theta1, with a second link of 1e-6 kg
    (jumpbot's chains have a joint): the rod alone to about 1e-6."""
    robot = robot_from_dict({"name": "rod", "gravity": 9.81, "links": [
        {"name": "rod", "length": 1.0, "com_ratio": 0.5, "mass": 1.0, "inertia": 1.0 / 12},
        {"name": "tail", "length": 0.01, "com_ratio": 0.5, "mass": 1e-6, "inertia": 1e-11}],
        "joints": [{"name": "pin"}]})
    return robot, np.array([theta1, 0.3])


@pytest.mark.parametrize("theta1", [0.3, 0.8, 1.107, 1.4])
@pytest.mark.parametrize("smu", [0.5, 1.5, 2.5, -1.5])
def test_a_uniform_rod_on_its_end_has_painleves_closed_form(theta1, smu):
    """For a uniform rod on its end, m D = 1 + 3 cos^2 theta - 3 sigma mu sin theta cos theta
    (Painleve's paradox where that is <= 0: mu > 4/3, least at tan theta = 2)."""
    robot, s = _rod(theta1)
    sigma, mu = np.sign(smu), abs(smu)
    d, _, _, _ = _slide_normal(robot, K.SLIDE, s, np.zeros(2), mu, sigma, np.zeros(2),
                               np.array([-sigma * 0.1, 0.0]))
    c, sn = np.cos(theta1), np.sin(theta1)
    expected = 1.0 + 3.0 * c * c - 3.0 * smu * sn * c
    assert d * robot.total_mass == pytest.approx(expected, rel=2e-5, abs=2e-5)


def _toppling_draw():
    """paper's toppling draw (issue 22's 17.95 mm search, candidate crouch 0.9, draw 0 of
    seed 0): its tip slides at 1.4447 s with D = -2.23 kg^-1 (mu 0.93)."""
    import jumpbot.landing_rate as LR
    from jumpbot.jump_design import JumpCandidate, candidate_program

    robot = jumpbot.load_robot("paper")
    cand = JumpCandidate(crouch=0.9, extend=0.85, Kp=900.0, Kv=60.0, land_time=0.3,
                         cop_margin=0.02, land_stiffness=0.25, lean=0.28, heel_down=0.02)
    program = candidate_program("paper", cand)
    draw = LR._make_draws(robot, LR.PlantDistribution.for_robot(robot), 1, 0)[0]
    start = LR.FlatState(LR.start_posture(robot, program) + np.asarray(draw.start_offset),
                         np.zeros(robot.n - 1), 0.0)
    return robot, program, draw, start


def test_a_slide_in_painleves_paradox_ends_the_run_with_painleve():
    """The tip slides with D < 0 and a_free > 0, but the flight torques would drive it
    straight back: no contact set holds. The run ends ``painleve`` at the slide's start,
    where without the check the slide's self-feeding normal force collapsed the step size
    (a SimulationError). D agrees with Pinocchio's inverse mass matrix of the drawn plant."""
    import pinocchio as pin

    from tests.reference.pinocchio_model import build_model, to_pinocchio

    robot, program, draw, start = _toppling_draw()
    traj = J.jump(robot, program, 1.5, ground=draw.ground,
                  actuation=Actuation(uncertainty=draw.uncertainty), start=start)
    assert traj.status.startswith("ended: painleve")
    last = traj.events[-1]
    assert last.kind == "painleve" and traj.summary.final_event == "painleve"
    assert traj.events[-2].kind == "slide" and traj.events[-2].t == last.t
    d, a_free = last.data["normal_coefficient"], last.data["free_normal_acceleration"]
    assert d < 0.0 and a_free > 0.0
    plant = draw.uncertainty.apply(robot)
    model, data = build_model(plant)
    q, _ = to_pinocchio(traj.theta[-1], traj.omega[-1])
    M = pin.crba(model, data, q)
    Minv = np.linalg.inv(np.triu(M) + np.triu(M, 1).T)
    sigma, mu = last.data["sigma"], last.data["mu"]
    assert d == pytest.approx(Minv[1, 1] + sigma * mu * Minv[1, 0], rel=1e-6)
    from jumpbot.program_design import TERMINAL_EVENTS, landing_failure

    assert "painleve" in TERMINAL_EVENTS
    assert landing_failure(robot, traj) == "painleve"
