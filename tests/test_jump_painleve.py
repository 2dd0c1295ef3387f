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


def _flat_slide(robot, seed, sigma, mu):
    """A flat foot sliding (FLAT_SLIDE: theta_1 = 0 held, the tip at the origin moving
    against sigma): (P, y, s, sd)."""
    n = robot.n
    rng = np.random.default_rng(seed)
    q = J.stand_posture(robot, rng.uniform(0.1, 0.5)) + rng.normal(0.0, 0.2, n - 1)
    s = np.r_[0.0, q]
    sd = np.r_[0.0, rng.normal(0.0, 1.0, n - 1)]
    prog = J.JumpProgram((J.Stage(StepReference(tuple(s[1:]))),))
    P = kernel_parameters(robot, prog, K.FLAT_SLIDE, s, ground=Ground(mu=mu),
                          actuation=Actuation(servo=False, joint_stops=False))
    theta, omega = s_to_theta(s), s_to_theta(sd)
    tip_vel = np.array([-sigma * 0.1, 0.0])
    y = K.initial_state(P, s, sd, com_position(robot, theta),
                        com_velocity(robot, theta, omega) + tip_vel)
    K.set_slide_sign(P, sigma)
    return P, y, s, sd


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
@pytest.mark.parametrize("sigma", [1.0, -1.0])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_flat_slides_normal_coefficient_matches_pinocchio(name, sigma, seed):
    """The flat foot sliding, held flat by the ground's couple tau_g on link 1: with G =
    M^-1 of Pinocchio's floating chain (x, y the tip's, rz_0 = theta_1), D = G_yy +
    sigma mu G_yx - G_yr (G_ry + sigma mu G_rx) / G_rr and a_free = a_y - G_yr a_r / G_rr
    (aba, no ground force): the tip's vertical acceleration per unit F_y with the couple
    that keeps alpha_1 = 0, and without any ground force but that couple. The two-point
    contact matrix of the tip and the heel (their normal accelerations per unit normal
    force at each, friction included) has a determinant of D's sign; the guard n+5 is D."""
    import pinocchio as pin

    from tests.reference.pinocchio_model import build_model, to_pinocchio

    robot = jumpbot.load_robot(name)
    mu, n = 0.9, robot.n
    P, y, s, sd = _flat_slide(robot, seed, sigma, mu)
    K.evaluate(0.0, y, np.zeros_like(y), P)
    aux = K.read_aux(P.aux[None, :], n)
    d, a_free = aux.slide_normal[0]
    model, data = build_model(robot)
    theta, omega = s_to_theta(s), s_to_theta(sd)
    q, v = to_pinocchio(theta, omega, np.zeros(2), np.array([-sigma * 0.1, 0.0]))
    M = pin.crba(model, data, q)
    G = np.linalg.inv(np.triu(M) + np.triu(M, 1).T)
    a = pin.aba(model, data, q, v, np.r_[0.0, 0.0, 0.0, aux.tau[0]])
    smu = sigma * mu
    d_ref = G[1, 1] + smu * G[1, 0] - G[1, 2] * (G[2, 1] + smu * G[2, 0]) / G[2, 2]
    assert d == pytest.approx(d_ref, rel=1e-9)
    assert a_free == pytest.approx(a[1] - G[1, 2] * a[2] / G[2, 2], rel=1e-9,
                                   abs=1e-9 * robot.gravity)
    assert aux.ground_force[0, 1] == pytest.approx(-a_free / d, rel=1e-9)
    # the tip (x, y) and the heel (at l_1 along the foot): a unit normal force at either,
    # with its friction, as generalized forces
    l1 = robot.lengths[0]
    f_tip = np.zeros(model.nv)
    f_tip[:2] = smu, 1.0
    f_heel = f_tip.copy()
    f_heel[2] = l1 * (np.cos(theta[0]) - smu * np.sin(theta[0]))
    rows = np.zeros((2, model.nv))
    rows[0, 1] = 1.0                                    # the tip's height
    rows[1, 1], rows[1, 2] = 1.0, l1 * np.cos(theta[0])  # the heel's
    A = rows @ G @ np.c_[f_tip, f_heel]
    assert np.linalg.det(A) == pytest.approx(
        l1 ** 2 * np.cos(theta[0]) * (np.cos(theta[0]) - smu * np.sin(theta[0]))
        * G[2, 2] * d, rel=1e-8)
    g = np.zeros(K.n_guards(P))
    K.guard(0.0, y, g, P, K.rhs)
    assert g[n + 5] == d


def _flat_paradox(robot):
    """A flat slide of ``robot`` with D <= 0 (mu 3: a chain leaning onto its sliding
    foot), searched over postures: (P, y, D, a_free)."""
    for seed in range(400):
        for sigma in (1.0, -1.0):
            P, y, s, sd = _flat_slide(robot, seed, sigma, 3.0)
            K.evaluate(0.0, y, np.zeros_like(y), P)
            d, a_free = K.read_aux(P.aux[None, :], robot.n).slide_normal[0]
            if d < 0.0:
                return P, y, d, a_free
    raise AssertionError("no flat slide in Painleve's paradox found")


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
def test_a_flat_slide_in_painleves_paradox_lifts_off_or_ends_painleve(name):
    """The guard n+5 crossing in a flat slide goes to the same rule as a slide alone:
    lift-off where a_free > 0 and the flight torques lift the tip and the heel; otherwise
    ``painleve``, terminal, with D and a_free logged (the paradox found has a_free < 0 on
    both robots: the terminal branch)."""
    robot = jumpbot.load_robot(name)
    P, y, d, a_free = _flat_paradox(robot)
    n = robot.n
    action = K.reset(0.0, y, n + 5, P, K.rhs)
    rows = K.read_log(P)
    kinds = [r.kind for r in rows]
    if "painleve" in kinds:
        assert action == 1
        row = rows[kinds.index("painleve")]
        assert row.numbers[0] == pytest.approx(d) and row.numbers[1] == pytest.approx(a_free)
    else:
        assert a_free > 0.0 and "liftoff" in kinds and action == 0
