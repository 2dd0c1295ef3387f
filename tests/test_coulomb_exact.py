"""Exact Coulomb friction in track's plant (``coulomb_velocity = 0``: stick and slip as
events of the compiled integrator, kernels/closed_loop.py), against the closed form of a
Coulomb-damped oscillator, against the smoothed law as its width goes to 0, and against
the same runs in a study batch."""

from __future__ import annotations

import math

import numpy as np
import pytest

import jumpbot
from jumpbot.errors import InputError
from jumpbot.references import StepReference
from jumpbot.options import Actuation
from jumpbot.sim.tracking import Case, ControllerSettings, Plant, Solver, track
from jumpbot.studies import track_batch
from jumpbot.studies.batch import TrackRun
from jumpbot.uncertainty import Uncertainty, parse_uncertainty
from jumpbot.options import Actuation


def _arm(gravity=0.0):
    """Two links, the first held flat: the second turns about the ankle with a constant
    joint inertia (no velocity terms), gravity compensated exactly by the PD law."""
    return jumpbot.Robot(
        name="arm", gravity=gravity,
        links=(jumpbot.Link("foot", length=0.06, com_ratio=0.5, mass=0.1, inertia=1e-4),
               jumpbot.Link("shank", length=0.1, com_ratio=0.4, mass=0.05, inertia=5e-5)),
        joints=(jumpbot.Joint("ankle", lower=-3.0, upper=3.0),))


def _oscillator(x0, delta, w, t):
    """x(t) of J x'' = -Kp x - c sign(x') from rest at x0 (delta = c / Kp, w^2 = Kp / J):
    half-cycles about +-delta, each ending at rest with |x| 2 delta smaller, until
    |x| <= delta, where it sticks. Returns (x(t), the stop time, the final x)."""
    x = np.empty_like(t)
    start, xk, k = 0.0, x0, 0
    ends = []
    while abs(xk) > delta:
        centre = delta * np.sign(xk)
        ends.append((start, centre, xk))
        xk = 2 * centre - xk
        start += math.pi / w
        k += 1
    for a, centre, xa in ends:
        sel = (t >= a) & (t <= a + math.pi / w)
        x[sel] = centre + (xa - centre) * np.cos(w * (t[sel] - a))
    x[t > start] = xk
    return x, start, xk


@pytest.mark.parametrize("x0, c, gravity", [(0.095, 0.001, 0.0), (-0.06, 0.0015, 9.81),
                                            (0.3, 0.002, 9.81)])
def test_a_joint_with_coulomb_friction_is_the_coulomb_damped_oscillator(x0, c, gravity):
    robot = _arm(gravity)
    Kp = 0.1
    J = robot.links[1].inertia + robot.links[1].mass * (0.4 * 0.1) ** 2
    w = math.sqrt(Kp / J)
    delta = c / Kp
    T = 1.2 * math.pi / w * (abs(x0) / (2 * delta) + 1)
    t = np.linspace(0.0, T, 4001)
    target = 0.4
    tr = track(robot, ControllerSettings("pd", Kp=Kp, Kv=1e-15),
               StepReference(target=(target,)), T, case=Case(q0=[target + x0]),
               actuation=Actuation(servo=False, joint_stops=False,
                                   uncertainty=Uncertainty(coulomb=c, coulomb_velocity=0.0)),
               solver=Solver(rtol=1e-11, atol=1e-13, t_eval=t))
    x, t_stop, x_end = _oscillator(x0, delta, w, t)
    np.testing.assert_allclose(tr.q[:, 0] - target, x, rtol=0, atol=1e-9)
    # it stops where the closed form says, and stays there, exactly at rest
    late = t > t_stop + 1e-6
    assert late.sum() > 100
    assert np.all(tr.qd[late, 0] == 0.0)
    assert tr.q[-1, 0] - target == pytest.approx(x_end, abs=1e-10)
    # it slides from the start (no event: the modes start consistent), reverses at the
    # end of each half-cycle but the last (a slip the other way), sticks at the last
    kinds = [(e.kind, e.data.get("direction")) for e in tr.events]
    n_half = round(t_stop * w / math.pi)
    assert kinds[-1] == ("stick", None)
    assert kinds[:-1] == [("slip", float(np.sign(x0)) * (-1.0) ** (k + 1))
                          for k in range(1, n_half)]
    stick_t = tr.events[-1].t
    assert stick_t == pytest.approx(t_stop, abs=1e-9)
    assert "exact: stick and slip" in tr.info["uncertainty"]


@pytest.mark.parametrize("load", [1.05, 0.95, 2.5])
def test_a_stuck_joint_breaks_away_when_holding_it_needs_more_than_c(load):
    """The set-point jumps at t_step so that holding the joint needs load x c: above 1 the
    joint slides at once, as the closed form from there; below 1 it stays stuck."""
    robot = _arm(9.81)
    Kp, c, start, t_step = 0.1, 0.002, 0.4, 0.05
    J = robot.links[1].inertia + robot.links[1].mass * (0.4 * 0.1) ** 2
    w = math.sqrt(Kp / J)
    x0 = load * c / Kp                      # the joint's offset from the new set-point
    T = t_step + 2.5 * math.pi / w
    t = np.linspace(0.0, T, 3001)
    tr = track(robot, ControllerSettings("pd", Kp=Kp, Kv=1e-15),
               StepReference(target=(start - x0,), t_step=t_step, initial=(start,)), T,
               case=Case(q0=[start]),
               actuation=Actuation(servo=False, joint_stops=False,
                                   uncertainty=Uncertainty(coulomb=c, coulomb_velocity=0.0)),
               solver=Solver(rtol=1e-11, atol=1e-13, t_eval=t))
    before = t <= t_step
    assert np.all(tr.q[before, 0] == start)
    if load < 1:
        assert np.all(tr.q[:, 0] == start) and len(tr.events) == 0
        return
    x, t_stop, x_end = _oscillator(x0, c / Kp, w, t - t_step)
    after = t > t_step
    np.testing.assert_allclose(tr.q[after, 0] - (start - x0), x[after], rtol=0, atol=1e-9)
    assert tr.events[0].kind == "slip" and tr.events[0].t == pytest.approx(t_step, abs=1e-9)
    assert tr.events[-1].kind == "stick"
    assert tr.events[-1].t == pytest.approx(t_step + t_stop, abs=1e-9)


def test_a_joint_held_by_friction_stays_stuck():
    """|Kp x0| <= c: the friction holds the joint where it starts, at rest."""
    robot = _arm()
    tr = track(robot, ControllerSettings("pd", Kp=0.1, Kv=0.1), StepReference(target=(0.0,)),
               1.0, case=Case(q0=[0.009]),
               actuation=Actuation(servo=False, joint_stops=False,
                                   uncertainty=Uncertainty(coulomb=0.001, coulomb_velocity=0.0)))
    assert np.all(tr.q[:, 0] == 0.009) and np.all(tr.qd[:, 0] == 0.0)
    assert len(tr.events) == 0 or all(e.kind == "stick" for e in tr.events)


def _section4(unc, T, solver=None):
    robot = jumpbot.load_robot("paper")
    return track(robot, ControllerSettings("hybrid"), "paper", T, Plant("flat"),
                 actuation=Actuation(servo=True, joint_stops=False, uncertainty=unc), solver=solver)


def test_the_smoothed_law_tends_to_the_exact_one():
    """The Section 4 hybrid case (two coupled joints, one stuck the whole run, the other
    sticking and slipping): the tanh law of width eps approaches the exact law as eps -> 0,
    its distance shrinking with eps (an exact law that held the wrong torque would not be
    approached)."""
    base = dict(mass=1.1, inertia=0.9, payload=0.01, viscous=0.002, coulomb=0.01)
    T = 4.0
    solver = Solver(rtol=1e-8, atol=1e-10)
    ex = _section4(Uncertainty(**base, coulomb_velocity=0.0), T, solver)
    assert {e.kind for e in ex.events} >= {"stick", "slip"}
    dist = []
    for eps in (1e-2, 1e-3, 1e-4):
        sm = _section4(Uncertainty(**base, coulomb_velocity=eps), T, solver)
        dist.append(float(np.max(np.abs(sm.q - ex.q))))
    assert dist[2] < 0.2 * dist[1] < 0.04 * dist[0]
    assert dist[2] < 2e-4


def test_a_batch_equals_track_with_exact_friction():
    robot = jumpbot.load_robot("paper")
    uncs = [Uncertainty(mass=m, viscous=0.001, coulomb=c, coulomb_velocity=0.0)
            for m, c in ((0.9, 0.004), (1.15, 0.01), (1.0, 0.0))]
    runs = [TrackRun(ControllerSettings("hybrid"), u, (1.0, 0.0), None) for u in uncs]
    b = track_batch(robot, runs, "paper", 3.0, servo=True, threads=2)
    for k, u in enumerate(uncs):
        tr = _section4(u, 3.0)
        assert b.status[k] == 0
        np.testing.assert_allclose(b.q[k], tr.q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(b.tau[k], tr.tau, rtol=0, atol=1e-9)


def test_exact_friction_is_refused_where_it_is_not_built():
    unc = Uncertainty(coulomb=0.01, coulomb_velocity=0.0)
    with pytest.raises(InputError, match="compiled path only"):
        _section4(unc, 0.1, Solver(method="DOP853"))
    with pytest.raises(InputError, match="coulomb_velocity = 0"):
        jumpbot.jump("paper", duration=0.1, actuation=Actuation(uncertainty=unc))
    with pytest.raises(InputError, match=">= 0 rad/s"):
        Uncertainty(coulomb_velocity=-1.0)
    assert parse_uncertainty("coulomb=0.01,coulomb_velocity=0").exact_coulomb
    # without Coulomb friction the width means nothing: the smooth path, no friction events
    tr = _section4(Uncertainty(viscous=0.001, coulomb_velocity=0.0), 0.5)
    assert len(tr.events) == 0
    py = _section4(Uncertainty(viscous=0.001, coulomb_velocity=0.0), 0.5, Solver(method="DOP853"))
    assert np.all(np.isfinite(py.q))
    np.testing.assert_allclose(py.q, tr.q, rtol=0, atol=1e-7)


def test_dense_output_samples_agree_with_steps_landing_on_them():
    """Solver(dense_output=True): the samples from the steps' 4th-order dense output agree
    with steps landing on every sample to the order of the tolerances, in far fewer steps
    (the smoothed and the exact law alike)."""
    for cv in (0.01, 0.0):
        unc = Uncertainty(mass=1.1, payload=0.01, viscous=0.002, coulomb=0.005,
                          coulomb_velocity=cv)
        robot = jumpbot.load_robot("paper")
        a = track(robot, ControllerSettings("hybrid"), "paper", 5.0, Plant("flat"),
                  actuation=Actuation(servo=True, joint_stops=False, uncertainty=unc))
        b = track(robot, ControllerSettings("hybrid"), "paper", 5.0, Plant("flat"),
                  actuation=Actuation(servo=True, joint_stops=False, uncertainty=unc),
                  solver=Solver(dense_output=True))
        assert a.t.size == b.t.size
        np.testing.assert_allclose(b.q, a.q, rtol=0, atol=1e-7)
        np.testing.assert_allclose(b.tau, a.tau, rtol=0, atol=1e-6)
        assert b.info["steps"] < a.info["steps"]


def test_a_stuck_joint_on_the_pinned_foot_makes_one_rigid_pendulum():
    """The stance plant (link 1 free about the pinned foot tip): a joint held by friction
    leaves one rigid body swinging about the tip, theta_1'' = -g sum_i m_i x_i / I_tip with
    I_tip and the COM arms from the link data (SciPy integrates that pendulum here)."""
    from scipy.integrate import solve_ivp
    robot = _arm(9.81)
    (l1, r1, m1, I1), (l2, r2, m2, I2) = [(k.length, k.com_ratio, k.mass, k.inertia)
                                         for k in robot.links]
    q0, th0, T = 0.7, 1.2, 0.4
    arm2 = np.hypot(l1 + r2 * l2 * math.cos(q0), r2 * l2 * math.sin(q0))
    I_tip = I1 + m1 * (r1 * l1) ** 2 + I2 + m2 * arm2 ** 2

    def pendulum(t, y):
        th = y[0]
        x = m1 * r1 * l1 * math.cos(th) + m2 * (l1 * math.cos(th) + r2 * l2 * math.cos(th + q0))
        return [y[1], -robot.gravity * x / I_tip]

    t = np.linspace(0.0, T, 401)
    ref = solve_ivp(pendulum, (0, T), [th0, 0.0], t_eval=t, rtol=1e-12, atol=1e-14).y
    tr = track(robot, ControllerSettings("pd", Kp=0.1, Kv=0.01), StepReference(target=(q0,)),
               T, Plant("stance", base0=(th0, 0.0)), Case(q0=[q0]),
               actuation=Actuation(servo=False, joint_stops=False,
                                   uncertainty=Uncertainty(coulomb=1.0, coulomb_velocity=0.0)),
               solver=Solver(rtol=1e-11, atol=1e-13, t_eval=t))
    assert np.all(tr.q[:, 0] == q0) and np.all(tr.qd[:, 0] == 0.0)
    np.testing.assert_allclose(tr.theta[:, 0], ref[0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(tr.omega[:, 0], ref[1], rtol=0, atol=1e-7)
    assert abs(tr.theta[-1, 0] - th0) > 0.1     # it did swing
