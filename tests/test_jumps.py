"""Whole jumps (jumpbot.jump, kernels/jump.py) against independent physics.

Every check compares coordinate-free quantities (COM motion, absolute angles, angular
momentum about the COM, foot-tip velocities, impulses, energies) with something computed
outside the hybrid kernel:

1. flight: a torque-free flight against Pinocchio's aba with a planar free root,
   integrated by SciPy's DOP853 (rtol 1e-12) from the same start: COM position and
   velocity, absolute angles and rates, angular momentum about the COM, to 1e-9;
2. apex: in every flight segment the highest COM is y0 + vy0^2 / (2 g) (and the apex
   event's com_y and time), and the angular momentum about the COM is constant to 1e-12
   of its physical scale, also with large joint torques acting in flight;
3. touchdown: each touchdown / bounce recomputed by jumpbot.impact on the event's state
   before the reset: velocities after, impulse (also = m times the COM's velocity jump),
   foot-tip velocity (-e times: the normal part for frictionless, the whole vector for
   sticking, Poisson's (1 + e) times the plastic impulse), energy never gained; the
   fallback to frictionless beyond mu, and a touchdown that cannot stick (into a slide);
4. lift-off: the normal force of jumpbot.forward_dynamics (flat foot) with the delivered
   torques is positive on the grid sample before the event and ~0 at it; the COM velocity
   is continuous across it;
5. Zeno: a rigid rod dropped upright on its tip, frictionless, e = 0.3, 0.5, 0.8: bounce
   times t_k = t0 (1 + 2 (e + .. + e^(k-1))) to 1e-9 s, the number of bounces, the
   accumulation time t0 (1 + e) / (1 - e) to 1e-6, stance afterwards; a dropped robot ends
   in stance under a hard event cap (100), and without the Zeno rule (zeno_speed = 0) the
   run still ends (impact_failed once the bounces are shorter than the event resolution,
   or the cap), never through the Zeno branch;
6. energy: |E(t) - E(0) - (W_servo - losses)| <= 1e-6 (max|E| + servo work) on whole jumps,
   each impact's logged loss, and every loss (friction, impacts, stop dampers) never
   decreasing (this caught friction doing positive work after a flat slide rolled onto
   the toe, PAPER_SLIDE_BUG, since fixed);
7. bad input: one-line InputErrors naming the problem;
8. hypothesis: random frictionless drops of the paper robot with e in [0, 0.9].

The Zeno closed forms are checked on a one-link rod (n = 1, no joints) and on a two-link
chain that stays straight (upright, no torque, vertical impacts: it moves as one rigid
body, through the joint code).

Runtime: the first jump compiles the kernels (about a minute without numba's cache); the
runs are module-scoped fixtures.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import jumpbot
from jumpbot.errors import InputError, SimulationError
from jumpbot.jumps import JumpProgram, Stage
from jumpbot.kernels.jump import GROUND_SKIN
from jumpbot.kinematics import (
    com_position,
    foot_from_com,
    foot_velocity,
    link_com_positions,
    link_com_velocities,
)
from jumpbot.references import StepReference, Switch
from jumpbot.sim.tracking import ControllerSettings, Solver
from jumpbot.state import FlightState, s_to_theta
from tests.reference import pinocchio_model as pm
from jumpbot.options import Actuation, Ground
from jumpbot.state import FlatState
import dataclasses

TIGHT = Solver(rtol=1e-11, atol=1e-12)
ZERO_TORQUE = ControllerSettings("pd", Kp=0.0, Kv=0.0)   # PD: G_q(q) - 0 = 0 in flight


# --------------------------------------------------------------------------------------
# helpers
# --------------------------------------------------------------------------------------

def passive(q, name="passive"):
    """A one-stage program that commands no torque in flight (PD with zero gains: its
    gravity compensation G_q is zero in the flight model)."""
    return JumpProgram((Stage(StepReference(tuple(q)), name=name),), name=name,
                       controller=ZERO_TORQUE)


def drop(robot, s, sd, tip_height, com_vel=(0.0, 0.0), com_x=0.0):
    """A FlightState with the foot tip ``tip_height`` above the ground."""
    s = np.asarray(s, float)
    rel = com_position(robot, s_to_theta(s))          # COM relative to the tip
    return FlightState(s, np.array([com_x, tip_height + rel[1]]), np.asarray(sd, float),
                       np.asarray(com_vel, float))


def around(tr, t):
    """(before, after): the two samples of the event at time t (state before and after its
    reset)."""
    idx = np.flatnonzero(tr.t == t)
    assert idx.size >= 2, f"no event samples at t = {t}"
    return int(idx[0]), int(idx[-1])


def flight_segments(tr):
    """Index arrays of the flight segments: runs of flight samples, cut at every reset that
    may change the velocities (a bounce, a touchdown followed at once by a lift-off, an
    impact that ends the run); only apex and program events leave a flight whole."""
    cuts = {e.t for e in tr.events if e.kind not in ("apex", "program")}
    segs, cur = [], []
    for i, ph in enumerate(tr.phase):
        if ph != "flight":
            if cur:
                segs.append(np.array(cur))
            cur = []
            continue
        if cur and tr.t[i] == tr.t[cur[-1]] and tr.t[i] in cuts:
            segs.append(np.array(cur))
            cur = []
        cur.append(i)
    if cur:
        segs.append(np.array(cur))
    return segs


def momentum_scale(robot, theta, omega, com_pos, com_vel):
    """sum_i m_i |(r_i - c) x (v_i - v_c)| + I_i |omega_i|: the size of the terms whose sum
    is the angular momentum about the COM (a scale that does not vanish when H does)."""
    foot = foot_from_com(robot, theta, com_pos)
    fv = foot_velocity(robot, theta, omega, com_vel)
    r = link_com_positions(robot, theta, foot) - com_pos
    v = link_com_velocities(robot, theta, omega, fv) - com_vel
    cross = np.abs(r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0])
    return float(np.sum(robot.masses * cross + robot.inertias * np.abs(omega)))


def energy_scale(tr):
    return float(np.max(np.abs(tr.energy)) + np.max(np.sum(np.abs(tr.work_servo), axis=1)))


# --------------------------------------------------------------------------------------
# runs shared by the tests
# --------------------------------------------------------------------------------------

HUMANOID = jumpbot.load_robot("humanoid4")
PAPER = jumpbot.load_robot("paper")


@pytest.fixture(scope="module")
def humanoid_program():
    return jumpbot.default_program(HUMANOID)


@pytest.fixture(scope="module")
def humanoid_jump(humanoid_program):
    return jumpbot.jump(HUMANOID, humanoid_program, solver=TIGHT)


@pytest.fixture(scope="module")
def free_flight():
    """humanoid4 thrown up, tumbling, joints swinging, no torque: 0.5 s of flight."""
    s0 = np.array([0.6, 1.0, -0.8, 0.5])
    sd0 = np.array([2.0, -3.0, 4.0, -2.5])
    start = FlightState(s0, np.array([0.1, 2.0]), sd0, np.array([0.7, 1.5]))
    tr = jumpbot.jump(HUMANOID, passive(s0[1:]), 0.5,
                      actuation=Actuation(servo=False, joint_stops=False), start=start,
                      solver=dataclasses.replace(TIGHT, dense_output=False))
    return start, tr


def test_dense_output_samples_agree_with_the_step_ends(free_flight):
    """The default output (samples from each step's dense output) against the run whose
    samples are all step ends: the same flight to 1e-9, and the angular momentum about the
    COM constant to 1e-10 of its scale (6e-12 measured) instead of round-off."""
    start, exact = free_flight
    tr = jumpbot.jump(HUMANOID, passive(start.s[1:]), 0.5,
                      actuation=Actuation(servo=False, joint_stops=False), start=start,
                      solver=TIGHT)
    assert tr.info["dense_output"] and not exact.info["dense_output"]
    assert tr.info["steps"] < exact.info["steps"]
    np.testing.assert_allclose(tr.t, exact.t, rtol=0, atol=1e-12)   # the events to 1e-12 s
    for f in ("theta", "omega", "com_pos", "com_vel"):
        np.testing.assert_allclose(getattr(tr, f), getattr(exact, f), rtol=0, atol=1e-9)
    H = tr.angular_momentum_com
    assert np.ptp(H) <= 1e-10 * np.max(np.abs(H))


@pytest.fixture(scope="module")
def torque_flight():
    """The paper robot thrown up spinning while computed torque drives its joints to a new
    posture (large internal torques, the servos saturated), then its landing."""
    s = np.array([1.2, 0.3, -0.4])
    prog = JumpProgram((Stage(StepReference((-0.5, 0.8)), name="swing"),), name="swing",
                       controller=ControllerSettings("computed_torque", Kp=400.0, Kv=40.0))
    start = drop(PAPER, s, (3.0, -2.0, 2.0), 0.3, com_vel=(0.3, 1.0))
    # every sample a step's end: the dense output's samples hold the angular momentum to
    # about 3e-12 of its scale here, above the 1e-12 checked
    return jumpbot.jump(PAPER, prog, 0.6, ground=Ground(mu=None), start=start,
                        solver=dataclasses.replace(TIGHT, dense_output=False))


ROD2 = jumpbot.Robot(
    name="rod2",
    links=(jumpbot.Link("lower", length=0.5, com_ratio=0.5, mass=0.5, inertia=0.5 / 48),
           jumpbot.Link("upper", length=0.5, com_ratio=0.5, mass=0.5, inertia=0.5 / 48)),
    joints=(jumpbot.Joint("middle"),))
ROD = jumpbot.Robot(name="rod", links=(jumpbot.Link("rod", length=1.0, com_ratio=0.5, mass=1.0,
                                                    inertia=1 / 12),), joints=())
ZENO_H0 = 0.05   # m: the tip's drop height
ZENO_DURATION = 1.2


def zeno_drop(robot, e, **kw):
    n = robot.n
    s = np.r_[math.pi / 2, np.zeros(n - 1)]
    start = FlightState(s, np.array([0.0, 0.5 + ZENO_H0]), np.zeros(n), np.zeros(2))
    return jumpbot.jump(robot, passive(np.zeros(n - 1)), ZENO_DURATION,
                        ground=Ground(restitution=e, mu=None, contact="frictionless"), start=start,
                        solver=TIGHT, **kw)


@pytest.fixture(scope="module")
def zeno_runs():
    return {e: zeno_drop(ROD2, e) for e in (0.3, 0.5, 0.8)}


def upright_paper_drop(e=0.5, max_events=100, zeno_speed=jumpbot.jumps.ZENO_SPEED):
    """The paper robot, held straight up by computed torque, dropped 5 cm on its tip."""
    s = np.array([math.pi / 2, 0.0, 0.0])
    prog = JumpProgram((Stage(StepReference((0.0, 0.0)), name="hold"),), name="hold",
                       controller=ControllerSettings("computed_torque", Kp=400.0, Kv=40.0))
    return jumpbot.jump(PAPER, prog, 1.0,
                        ground=Ground(restitution=e, mu=None, contact="frictionless",
                                      zeno_speed=zeno_speed),
                        start=drop(PAPER, s, np.zeros(3), 0.05),
                        solver=Solver(rtol=1e-11, atol=1e-12, max_events=max_events))


@pytest.fixture(scope="module")
def bouncing_drop():
    return upright_paper_drop(0.5)


# --------------------------------------------------------------------------------------
# 1. flight against Pinocchio
# --------------------------------------------------------------------------------------

def test_free_flight_matches_pinocchio(free_flight):
    start, tr = free_flight
    assert tr.status == "duration reached"
    assert set(tr.phase) == {"flight"}
    assert np.max(np.abs(tr.tau)) == 0.0          # the zero-gain PD commands nothing
    assert np.ptp(tr.q, axis=0).min() > 0.5        # the joints really swing
    model, data = pm.build_model(HUMANOID)
    th0, om0 = s_to_theta(start.s), s_to_theta(start.sd)
    q0, v0 = pm.to_pinocchio(th0, om0, foot_from_com(HUMANOID, th0, start.com_pos),
                             foot_velocity(HUMANOID, th0, om0, start.com_vel))
    nq = model.nq
    zero = np.zeros(nq)

    def f(t, x):
        return np.r_[x[nq:], pin.aba(model, data, x[:nq], x[nq:], zero)]

    sol = solve_ivp(f, (0.0, tr.t[-1]), np.r_[q0, v0], method="DOP853", rtol=1e-12,
                    atol=1e-13, dense_output=True)
    assert sol.success
    X = sol.sol(tr.t).T
    com, vcom, H = [], [], []
    for x in X:
        q, v = x[:nq], x[nq:]
        com.append(pin.centerOfMass(model, data, q, v)[:2].copy())
        vcom.append(data.vcom[0][:2].copy())
        H.append(pin.computeCentroidalMomentum(model, data, q, v).angular[2])
    com, vcom, H = np.array(com), np.array(vcom), np.array(H)
    theta = np.cumsum(X[:, 2:nq], axis=1)
    omega = np.cumsum(X[:, nq + 2:], axis=1)
    tol = 1e-9
    assert np.max(np.abs(tr.com_pos - com)) <= tol * max(1.0, np.max(np.abs(com)))
    assert np.max(np.abs(tr.com_vel - vcom)) <= tol * np.max(np.abs(vcom))
    assert np.max(np.abs(tr.theta - theta)) <= tol * max(1.0, np.max(np.abs(theta)))
    assert np.max(np.abs(tr.omega - omega)) <= tol * np.max(np.abs(omega))
    assert np.max(np.abs(tr.angular_momentum_com - H)) <= tol * np.max(np.abs(H))
    assert np.max(np.abs(tr.foot_pos - X[:, :2])) <= tol * max(1.0, np.max(np.abs(X[:, :2])))


# --------------------------------------------------------------------------------------
# 2. apex height, angular momentum in flight
# --------------------------------------------------------------------------------------

def _check_flight_segments(robot, tr, want_apex=1):
    g = robot.gravity
    apexes = [e for e in tr.events if e.kind == "apex"]
    checked = 0
    segs = flight_segments(tr)
    assert segs, "no flight in this run"
    for seg in segs:
        i0, i1 = seg[0], seg[-1]
        t0, y0, vy0 = tr.t[i0], tr.com_pos[i0, 1], tr.com_vel[i0, 1]
        # angular momentum about the COM: constant in flight, whatever the joint torques
        H = tr.angular_momentum_com[seg]
        scale = momentum_scale(robot, tr.theta[i0], tr.omega[i0], tr.com_pos[i0],
                               tr.com_vel[i0])
        assert np.ptp(H) <= 1e-12 * scale, (t0, np.ptp(H), scale)
        # the COM: a parabola
        ymax = float(np.max(tr.com_pos[seg, 1]))
        if vy0 > 0 and tr.t[i1] > t0 + vy0 / g:
            top = y0 + vy0 ** 2 / (2 * g)
            assert abs(ymax - top) <= 1e-9, (t0, ymax - top)
            mine = [e for e in apexes if t0 < e.t <= tr.t[i1]]
            assert len(mine) == 1, (t0, mine)
            assert abs(mine[0].data["com_y"] - top) <= 1e-9
            assert abs(mine[0].t - (t0 + vy0 / g)) <= 1e-9
            checked += 1
        else:
            assert ymax <= y0 + 1e-12
            assert not [e for e in apexes if t0 < e.t < tr.t[i1]]
    assert checked >= want_apex
    return checked


def test_apex_and_flight_momentum_default_jump(humanoid_jump):
    lift = [e for e in humanoid_jump.events if e.kind == "liftoff"]
    assert len(lift) == 1 and lift[0].t == pytest.approx(0.359, abs=0.01)
    assert _check_flight_segments(HUMANOID, humanoid_jump) == 1


def test_apex_and_flight_momentum_with_torques(torque_flight, free_flight):
    tr = torque_flight
    fl = tr.phase == "flight"
    assert np.max(np.abs(tr.tau[fl])) > 0.1 and tr.saturated[fl].any()
    _check_flight_segments(PAPER, tr)
    _check_flight_segments(HUMANOID, free_flight[1])


def test_apex_of_every_bounce(zeno_runs):
    tr = zeno_runs[0.5]
    n_bounces = sum(e.kind == "bounce" for e in tr.events)
    assert _check_flight_segments(ROD2, tr, want_apex=n_bounces) == n_bounces


# --------------------------------------------------------------------------------------
# 3. touchdown impacts against jumpbot.impact
# --------------------------------------------------------------------------------------

DROPS = {  # robot: (s with theta_1 to be set, sd, com_vel)
    "paper": (PAPER, (None, 0.2, -0.3), (1.0, -1.5, 1.0), (0.3, -0.5)),
    "humanoid4": (HUMANOID, (None, 0.1, -0.2, 0.15), (0.5, -1.0, 0.8, 0.3), (0.3, -0.5)),
}
FOOT_ANGLES = {0.0: 0.5, 0.3: 1.0, 0.6: 1.4}   # e -> theta_1 (several foot orientations)


def _drop_run(name, contact, e, mu=None):
    robot, s, sd, v = DROPS[name]
    th1 = FOOT_ANGLES[e]
    s = np.r_[th1, math.pi / 2 - th1 + s[1], s[2:]]      # link 2 about upright
    return robot, jumpbot.jump(robot, passive(s[1:]), 0.25,
                               ground=Ground(restitution=e, mu=mu, contact=contact),
                               actuation=Actuation(servo=False, joint_stops=False),
                               start=drop(robot, s, sd, 0.05, v), solver=TIGHT)


def _close(a, b, tol=1e-9, floor=0.0):
    a, b = np.asarray(a, float), np.asarray(b, float)
    scale = max(float(np.max(np.abs(b))), floor)
    return np.max(np.abs(a - b)) <= tol * scale


def _check_impacts(robot, tr, contact, e, mu=None):
    """Every touchdown / bounce of tr recomputed from its pre-event state."""
    fallback = {ev.t for ev in tr.events if ev.kind == "friction_fallback"}
    done = 0
    for ev in tr.events:
        if ev.kind not in ("touchdown", "bounce"):
            continue
        i, j = around(tr, ev.t)
        assert tr.phase[i] == "flight"
        th, om, v = tr.theta[i], tr.omega[i], tr.com_vel[i]
        assert th.tolist() == tr.theta[j].tolist()                 # the posture stays
        vf = foot_velocity(robot, th, om, v)
        assert vf[1] < 0
        plastic = jumpbot.impact(robot, th, om, v, 0.0, "sticking")
        if ev.kind == "touchdown" and ev.phase_after == "stance":
            # the foot comes to rest: plastic sticking
            want_om, want_v = plastic.omega_plus, plastic.com_vel_plus
            want_imp = plastic.impulse
        elif ev.kind == "touchdown":
            # sticking impossible (beyond mu, or the ground would pull): plastic frictionless,
            # then the tip slides (or, unpressed, flies on)
            fr = jumpbot.impact(robot, th, om, v, 0.0, "frictionless")
            want_om, want_v, want_imp = fr.omega_plus, fr.com_vel_plus, fr.impulse
        elif contact == "frictionless" or ev.t in fallback:
            fr = jumpbot.impact(robot, th, om, v, e, "frictionless")
            want_om, want_v, want_imp = fr.omega_plus, fr.com_vel_plus, fr.impulse
        else:                                # Poisson: (1 + e) times the plastic impulse
            want_om = om + (1 + e) * (plastic.omega_plus - om)
            want_v = v + (1 + e) * (plastic.com_vel_plus - v)
            want_imp = (1 + e) * plastic.impulse
        assert _close(tr.omega[j], want_om, floor=np.max(np.abs(om))), (ev, tr.omega[j], want_om)
        assert _close(tr.com_vel[j], want_v, floor=np.max(np.abs(v)))
        imp = (ev.data["impulse_x"], ev.data["impulse_y"])
        assert _close(imp, want_imp), (imp, want_imp)
        assert _close(imp, robot.total_mass * (tr.com_vel[j] - v))   # linear momentum
        # the foot tip's velocity after
        vf_after = foot_velocity(robot, th, tr.omega[j], tr.com_vel[j])
        if ev.kind == "touchdown" and ev.phase_after == "stance":
            assert np.max(np.abs(vf_after)) <= 1e-9 * abs(vf[1])
            assert tr.phase[j] in ("stance", "flight")              # flight: lifts off at once
        elif ev.kind == "touchdown":
            assert abs(vf_after[1]) <= 1e-9 * abs(vf[1])
        elif contact == "frictionless" or ev.t in fallback:
            assert abs(vf_after[1] + e * vf[1]) <= 1e-9 * abs(vf[1])
            assert abs(imp[0]) <= 1e-12 * abs(imp[1])
        else:
            assert np.max(np.abs(vf_after + e * vf)) <= 1e-9 * np.max(np.abs(vf))
        # energy: never gained, and what the event reports
        ke0, ke1 = tr.kinetic_energy[i], tr.kinetic_energy[j]
        assert ke1 <= ke0 * (1 + 1e-12)
        assert abs(ev.data["energy_lost"] - (ke0 - ke1)) <= 1e-9 * ke0 + 1e-15
        done += 1
    return done


@pytest.mark.parametrize("e", [0.0, 0.3, 0.6])
@pytest.mark.parametrize("contact", ["sticking", "frictionless"])
@pytest.mark.parametrize("name", ["paper", "humanoid4"])
def test_touchdown_matches_impact_map(name, contact, e):
    robot, tr = _drop_run(name, contact, e)
    kinds = [ev.kind for ev in tr.events]
    assert kinds[0] == ("touchdown" if e == 0.0 else "bounce"), kinds
    assert _check_impacts(robot, tr, contact, e) >= 1


@pytest.mark.parametrize("name, e, after", [("paper", 0.3, "flight"), ("paper", 0.0, "slide"),
                                           ("humanoid4", 0.0, "slide")])
def test_sticking_beyond_friction_falls_back_to_frictionless(name, e, after):
    """mu = 0.05: the sticking impulse is outside the cone; the frictionless map with e is
    used (a bounce), or for e = 0 the plastic frictionless map, and the tip slides."""
    robot, tr = _drop_run(name, "sticking", e, mu=0.05)
    kinds = [ev.kind for ev in tr.events]
    assert kinds[0] == "friction_fallback", kinds
    first = next(ev for ev in tr.events if ev.kind in ("touchdown", "bounce"))
    assert first.phase_after == after
    assert _check_impacts(robot, tr, "sticking", e) >= 1


# --------------------------------------------------------------------------------------
# 4. lift-off
# --------------------------------------------------------------------------------------

def test_liftoff_normal_force_changes_sign(humanoid_jump):
    tr = humanoid_jump
    ev = next(e for e in tr.events if e.kind == "liftoff")
    assert ev.phase_before == "flat"
    i, j = around(tr, ev.t)
    weight = HUMANOID.total_mass * HUMANOID.gravity

    def Fy(k):
        fd = jumpbot.forward_dynamics(HUMANOID, "flat", tr.theta[k], tr.omega[k], tr.tau[k])
        # the kernel's own ground force at that sample agrees
        assert np.max(np.abs(fd.ground_force - tr.ground_force[k])) <= 1e-9 * weight
        return fd.ground_force[1]

    before = i - 1
    assert tr.t[before] < ev.t and tr.phase[before] == "flat"
    assert ev.t - tr.t[before] < 2e-3
    assert Fy(before) > 1e-3 * weight                     # pressing, a millisecond before
    assert abs(Fy(i)) <= 1e-9 * weight                    # ~0 at the event
    assert Fy(i) <= 0.0                                   # located just past the crossing
    # the COM moves on: its velocity is continuous, the event reports it
    assert np.max(np.abs(tr.com_vel[j] - tr.com_vel[i])) <= 1e-12 * np.abs(tr.com_vel[i]).max()
    assert np.max(np.abs(tr.com_pos[j] - tr.com_pos[i])) <= 1e-12
    assert _close([ev.data[k] for k in ("com_x", "com_y", "com_vx", "com_vy")],
                  np.r_[tr.com_pos[j], tr.com_vel[j]], tol=1e-12)
    assert tr.phase[j] == "flight" and tr.com_vel[j, 1] > 0


# --------------------------------------------------------------------------------------
# 5. Zeno
# --------------------------------------------------------------------------------------

def _check_zeno(robot, tr, e):
    g = robot.gravity
    # a touchdown is found GROUND_SKIN (1e-10 m) below the ground: the first fall is that
    # much longer, every speed 5e-10 relative higher (it moves the bounce times by up to
    # 9e-10 s at e = 0.8: counted here, so the times can be held to 1e-9 s)
    t0 = math.sqrt(2 * (ZENO_H0 + GROUND_SKIN) / g)
    v0 = g * t0
    zs = jumpbot.jumps.ZENO_SPEED
    # bounces while the rebound speed e^k v0 is above the Zeno speed
    K = 0
    while e ** (K + 1) * v0 > zs:
        K += 1
    assert abs(math.log(zs / v0) / math.log(e) - round(math.log(zs / v0) / math.log(e))) > 1e-3
    bounces = [ev for ev in tr.events if ev.kind == "bounce"]
    zeno = [ev for ev in tr.events if ev.kind == "zeno"]
    assert len(bounces) == K and len(zeno) == 1
    assert zeno[0].data["bounces"] == K
    assert tr.summary.bounces == K
    k = np.arange(1, K + 1)
    t_k = t0 + 2 * t0 * (e - e ** k) / (1 - e)         # t0 + 2 t0 (e + .. + e^(k-1))
    assert np.max(np.abs([ev.t for ev in bounces] - t_k)) <= 1e-9
    # the K+1-th impact is the last one resolved: the Zeno event at its time
    assert abs(zeno[0].t - (t0 + 2 * t0 * (e - e ** (K + 1)) / (1 - e))) <= 1e-9
    t_acc = t0 * (1 + e) / (1 - e)
    assert abs(zeno[0].data["accumulation_time"] / t_acc - 1) <= 1e-6
    assert abs(zeno[0].data["rebound_speed"] / (e ** (K + 1) * v0) - 1) <= 1e-6
    for ev in bounces:
        assert abs(ev.data["foot_vy_after"] + e * ev.data["foot_vy_before"]) <= 1e-12
    # then stance to the end of the run, the rod still upright and at rest
    assert tr.status == "duration reached"
    assert tr.phase[-1] == "stance"
    assert np.all(tr.phase[tr.t > zeno[0].t] == "stance")
    assert abs(tr.theta[-1, 0] - math.pi / 2) <= 1e-9
    assert np.max(np.abs(tr.com_vel[-1])) <= 1e-9


@pytest.mark.parametrize("e", [0.3, 0.5, 0.8])
def test_zeno_straight_chain(zeno_runs, e):
    _check_zeno(ROD2, zeno_runs[e], e)


@pytest.mark.parametrize("e", [0.3, 0.5, 0.8])
def test_zeno_rod_one_link(e):
    tr = zeno_drop(ROD, e)
    assert tr.q.shape == (len(tr.t), 0)
    _check_zeno(ROD, tr, e)


def test_bouncing_drop_ends_in_stance_under_event_cap(bouncing_drop):
    tr = bouncing_drop
    assert tr.status == "duration reached"
    assert tr.phase[-1] == "stance"
    kinds = [e.kind for e in tr.events]
    assert kinds.count("zeno") == 1 and kinds.count("bounce") >= 5
    assert len(kinds) < 100


def test_without_zeno_rule_the_run_still_ends():
    """zeno_speed = 0: the bounces shrink until the event locator cannot separate them (a
    touchdown found ~1e-12 s after a bounce, the foot still rising): the run ends there, or
    at the event cap, never in an endless loop, and never by the Zeno rule."""
    try:
        tr = upright_paper_drop(0.5, max_events=100, zeno_speed=0.0)
    except SimulationError as exc:
        assert "event limit" in str(exc)
        return
    kinds = [e.kind for e in tr.events]
    assert "zeno" not in kinds
    assert tr.status.startswith("ended: impact_failed"), tr.status
    assert kinds.count("bounce") >= 10 and len(kinds) < 100


# --------------------------------------------------------------------------------------
# 6. energy bookkeeping
# --------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def paper_jump():
    return jumpbot.jump(PAPER, jumpbot.default_program(PAPER), solver=TIGHT)


@pytest.fixture(scope="module")
def uncertain_jump(humanoid_program):
    return jumpbot.jump(HUMANOID, humanoid_program, actuation=Actuation(uncertainty="default"),
                        solver=TIGHT)


RUNS = ["humanoid_jump", "paper_jump", "bouncing_drop", "uncertain_jump"]


@pytest.mark.parametrize("run", RUNS)
def test_energy_balance(run, request):
    tr = request.getfixturevalue(run)
    scale = energy_scale(tr)
    assert np.max(np.abs(tr.energy_balance)) <= 1e-6 * scale, \
        (np.max(np.abs(tr.energy_balance)), scale)
    # each impact's loss is logged with its event
    lost = sum(e.data.get("energy_lost", 0.0) for e in tr.events)
    assert abs(tr.loss_impact[-1] - lost) <= 1e-9 * scale
    if run == "uncertain_jump":    # joint friction: well above the balance's tolerance
        assert tr.loss_friction[-1] > 10 * 1e-6 * scale
    if run == "bouncing_drop":
        assert tr.loss_impact[-1] > 0.1 * scale


PAPER_SLIDE_BUG = (
    "paper default jump, t = 0.391584 s: heel strike -> flat slide -> roll (centre of pressure "
    "-0.121 m) -> slide with F_x = +mu F_y (sigma = +1, kept from the flat slide) while the "
    "tip slides at +3.8e-4 m/s in +x: the friction does positive work (loss_friction falls "
    "by 1.0e-8 J in 12.5 us) until 'fell' at 0.391597 s")


@pytest.mark.parametrize("run", [
    "humanoid_jump",
    "paper_jump",   # was a strict xfail (PAPER_SLIDE_BUG), fixed in kernels/jump.py 815aa31
    "bouncing_drop", "uncertain_jump"])
def test_losses_never_decrease(run, request):
    """Friction (joints, sliding foot), impacts and the stops' dampers only take energy."""
    tr = request.getfixturevalue(run)
    scale = energy_scale(tr)
    for name in ("loss_friction", "loss_impact", "loss_stops"):
        d = np.diff(getattr(tr, name))
        assert d.min() >= -1e-12 * scale, (name, d.min(), tr.t[np.argmin(d)])


# --------------------------------------------------------------------------------------
# 7. bad input
# --------------------------------------------------------------------------------------

def _one_line(exc_info, *words):
    msg = str(exc_info.value)
    assert "\n" not in msg, msg
    for w in words:
        assert w in msg, msg
    return msg


STEP2 = {"kind": "step", "target": [0.5, 0.3]}


@pytest.mark.parametrize("until, words", [
    ({"trigger": "bounce"}, ("trigger", "'bounce'", "stages[1]")),
    ({"trigger": "event", "event": "landed"}, ("event", "'landed'", "stages[1]")),
])
def test_bad_program_dict(until, words):
    d = {"name": "bad", "stages": [{"reference": STEP2, "until": until},
                                   {"reference": STEP2}]}
    with pytest.raises(InputError) as exc:
        JumpProgram.from_dict(d)
    _one_line(exc, *words)


@pytest.mark.parametrize("kw, word", [
    ({"mu": -0.1}, "mu"),
    ({"restitution": 1.5}, "restitution"),
    ({"contact": "glue"}, "contact"),
])
def test_bad_jump_numbers(kw, word):
    with pytest.raises(InputError) as exc:
        jumpbot.jump(PAPER, passive((0.0, 0.0)), 0.1, start="stance", ground=Ground(**kw))
    _one_line(exc, word)


def test_flight_start_below_ground():
    s = np.array([1.0, 0.4, -0.2])
    start = drop(PAPER, s, np.zeros(3), -0.01)
    with pytest.raises(InputError) as exc:
        jumpbot.jump(PAPER, passive(s[1:]), 0.1, start=start)
    _one_line(exc, "below the ground")


def test_program_stuck_in_first_stage(humanoid_program):
    q_stand = humanoid_program.stages[1].reference.target        # the program's standing pose
    prog = JumpProgram((Stage(StepReference(q_stand), Switch("event", event="liftoff"),
                              name="wait for take-off"),
                        Stage(StepReference(q_stand), name="after")), name="stuck")
    with pytest.raises(InputError) as exc:
        jumpbot.jump(HUMANOID, prog, 0.2, start=FlatState(q_stand, np.zeros(len(q_stand))))
    _one_line(exc, "stage 1", "wait for take-off", "liftoff")


# --------------------------------------------------------------------------------------
# 8. random frictionless drops
# --------------------------------------------------------------------------------------

@settings(max_examples=12, deadline=None)
@given(e=st.floats(0.0, 0.9),
       height=st.floats(0.005, 0.2),
       angles=st.tuples(*[st.floats(0.6, math.pi - 0.6)] * 3),
       rates=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
       com_vel=st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 0.5)))
def test_random_frictionless_drops(e, height, angles, rates, com_vel):
    # every link points up and turns by less than 0.3 rad before the first impact (at most
    # 0.27 s of flight): the foot tip lands first
    th = np.array(angles)
    s = np.r_[th[0], np.diff(th)]
    sd = np.r_[rates[0], np.diff(rates)]
    tr = jumpbot.jump(PAPER, passive(s[1:]), 0.3,
                      ground=Ground(restitution=e, mu=None, contact="frictionless"),
                      actuation=Actuation(servo=False, joint_stops=False),
                      start=drop(PAPER, s, sd, height, com_vel), solver=TIGHT)
    impacts = 0
    for ev in tr.events:
        if ev.kind not in ("touchdown", "bounce"):
            continue
        # a touchdown ends at rest (plastic sticking, into stance) or, where sticking would
        # need the ground to pull, after the plastic frictionless map: normal speed 0 both ways.
        # Floors: 1e-14 m/s, 1e-15 J (a foot that grazes the ground at ~1e-12 m/s)
        i, j = around(tr, ev.t)
        vf = foot_velocity(PAPER, tr.theta[i], tr.omega[i], tr.com_vel[i])
        vf_after = foot_velocity(PAPER, tr.theta[j], tr.omega[j], tr.com_vel[j])
        want = 0.0 if ev.kind == "touchdown" else -e * vf[1]
        assert vf[1] < 0
        assert abs(vf_after[1] - want) <= 1e-9 * abs(vf[1]) + 1e-14
        assert tr.kinetic_energy[j] <= tr.kinetic_energy[i] * (1 + 1e-12)
        assert ev.data["energy_lost"] >= -1e-12
        assert abs(ev.data["energy_lost"] - (tr.kinetic_energy[i] - tr.kinetic_energy[j])) \
            <= 1e-9 * tr.kinetic_energy[i] + 1e-15          # J (drops that barely move)
        assert abs(ev.data["foot_vy_before"] - vf[1]) <= 1e-9 * abs(vf[1]) + 1e-14
        assert abs(ev.data["foot_vy_after"] - want) <= 1e-9 * abs(vf[1]) + 1e-14
        impacts += 1
    assert impacts >= 1, [ev.kind for ev in tr.events]
