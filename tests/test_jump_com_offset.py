"""Whole jumps (jumpbot.jump, kernels/jump.py) of robots whose links' centres of mass lie off
the joint-to-joint lines (``com_offset``), against what is checked independently elsewhere.

1. phases: along whole jumps of paper and humanoid4 with offsets on every link (flat foot,
   roll onto the tip, pinned stance, slides, flight, touchdown, heel strike), every grid
   sample's joint accelerations, ground force and centre of pressure are those of
   :func:`jumpbot.forward_dynamics` (checked against Pinocchio and MuJoCo with offsets in
   tests/test_com_offset.py, test_vs_*.py) for the sample's state and delivered torques,
   to 1e-9; while the foot is on the ground (stance, flat, slide) the foot tip that
   jumpbot.kinematics computes from the integrated COM stays on it; a slide's friction is
   sigma mu F_y; the energy balance of the whole jump closes;
2. free flight: humanoid4 with offsets thrown up tumbling, no torque, against Pinocchio's aba
   (planar free root, DOP853 at rtol 1e-12): COM, foot tip, angles, rates, angular momentum
   about the COM to 1e-9; its energy and angular momentum about the COM constant to 1e-11
   of their scale;
3. touchdown: every touchdown / bounce of drops of both robots (sticking and frictionless,
   e = 0, 0.3, 0.6, and a friction fallback into a slide) recomputed by jumpbot.impact from
   the event's state before the reset (tests/test_jumps.py's checks: velocities after,
   impulse, foot-tip velocity after, energy);
4. com_offset = 0: the robot's own jump is unchanged (numbers of the jumps of paper and
   humanoid4 recorded before off-line COMs entered the kernel), and a robot with tiny
   offsets (1e-9 of the lengths) jumps as the zero-offset one, to 1e-6;
5. a torso-down MJCF file with off-line COMs jumps from the command line
   (``--robot FILE --contact-body``) as ``jumpbot.jump`` jumps the robot read from it; with
   an uncertainty the jump is that of the perturbed plant, offsets kept.
"""

from __future__ import annotations

import dataclasses
import json
import math
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

import jumpbot
from jumpbot.kinematics import foot_from_com, foot_velocity
from jumpbot.references import CaptureReference
from jumpbot.state import FlightState, s_to_theta
from tests.reference import pinocchio_model as pm
from tests.test_jumps import TIGHT, _check_impacts, drop, flight_segments, momentum_scale, passive
from jumpbot.options import Actuation, Ground


def with_offsets(name, fractions):
    """Built-in robot ``name`` with link i's COM ``fractions[i] * length_i`` off its line."""
    r = jumpbot.load_robot(name)
    links = tuple(dataclasses.replace(lk, com_offset=f * lk.length)
                  for lk, f in zip(r.links, fractions, strict=True))
    return dataclasses.replace(r, name=f"{name}_offset", links=links)


PAPER_OFF = with_offsets("paper", (0.05, -0.12, 0.2))
HUMANOID_OFF = with_offsets("humanoid4", (0.1, -0.06, 0.08, -0.15))
ROBOTS = {"paper": PAPER_OFF, "humanoid4": HUMANOID_OFF}


def _scale(a):
    return max(float(np.max(np.abs(a))), 1.0)


# --------------------------------------------------------------------------------------
# 1. every phase of a whole jump against jumpbot.forward_dynamics
# --------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def whole_jumps():
    """The default program's jump of each robot (no stops: the delivered servo torque is the
    whole joint torque), and of paper with mu = 0.3 (it slides)."""
    # the deepest squats (land_check off): their jumps roll, slide and strike the heel
    runs = {name: jumpbot.jump(r, jumpbot.default_program(r, land_check=False),
                               actuation=Actuation(joint_stops=False), solver=TIGHT)
            for name, r in ROBOTS.items()}
    runs["paper_mu"] = jumpbot.jump(PAPER_OFF,
                                    jumpbot.default_program(PAPER_OFF,
                                                                      land_check=False),
                                    ground=Ground(mu=0.3), actuation=Actuation(joint_stops=False),
                                    solver=TIGHT)
    # humanoid4's jump lands flat-footed: its pinned stance from a drop on the toe
    runs["humanoid4_drop"] = _drop_run("humanoid4", "sticking", 0.0)[1]
    return runs


def _robot_of(key):
    return ROBOTS[key.split("_")[0]]


PHASES = {"paper": ("flight", "stance", "flat"), "humanoid4": ("flight", "flat"),
          "paper_mu": ("flight", "stance", "flat"), "humanoid4_drop": ("flight", "stance")}


@pytest.mark.parametrize("key", list(PHASES))
def test_every_phase_agrees_with_forward_dynamics(whole_jumps, key):
    robot, tr = _robot_of(key), whole_jumps[key]
    qdd_scale = _scale(tr.qdd)
    f_scale = robot.total_mass * robot.gravity
    checked = dict.fromkeys(("flight", "stance", "flat"), 0)
    for i, ph in enumerate(tr.phase):
        if ph not in checked:
            continue
        th, om, tau = tr.theta[i], tr.omega[i], tr.tau[i]
        res = jumpbot.forward_dynamics(robot, ph, th, om, tau)
        dq = np.diff(res.alpha)
        assert np.max(np.abs(tr.qdd[i] - dq)) <= 1e-9 * qdd_scale, (i, ph, tr.qdd[i], dq)
        if ph != "flight":
            assert np.max(np.abs(tr.ground_force[i] - res.ground_force)) <= 1e-9 * f_scale, \
                (i, ph, tr.ground_force[i], res.ground_force)
        if ph == "flat" and res.ground_force[1] > 1e-3 * f_scale:
            assert abs(tr.center_of_pressure[i] - res.center_of_pressure) <= \
                1e-9 * robot.lengths[0], (i, tr.center_of_pressure[i], res.center_of_pressure)
        checked[ph] += 1
    assert all(checked[ph] >= 5 for ph in PHASES[key]), checked


@pytest.mark.parametrize("key", list(PHASES))
def test_the_foot_stays_on_the_ground_and_the_energy_balance_closes(whole_jumps, key):
    robot, tr = _robot_of(key), whole_jumps[key]
    contact = np.isin(tr.phase, ("stance", "flat", "slide"))
    assert contact.any() and (tr.phase == "flight").any()
    # the foot tip from the integrated base point (the COM in flight and slides) through
    # jumpbot.kinematics: on the ground while in contact, at rest unless it slides
    assert np.max(np.abs(tr.foot_pos[contact, 1])) <= 1e-9, np.max(np.abs(tr.foot_pos[contact, 1]))
    pinned = np.isin(tr.phase, ("stance", "flat"))
    assert np.max(np.abs(tr.foot_vel[pinned])) <= 1e-9
    slide = tr.phase == "slide"
    if key == "paper_mu":
        assert slide.sum() >= 5
        # the tip slides with its vertical velocity zero and F_x = +-mu F_y
        assert np.max(np.abs(tr.foot_vel[slide, 1])) <= 1e-9 * _scale(tr.foot_vel[slide, 0])
        Fx, Fy = tr.ground_force[slide, 0], tr.ground_force[slide, 1]
        assert np.allclose(np.abs(Fx), 0.3 * np.abs(Fy), rtol=1e-12, atol=1e-12)
        # ... against the sliding (the direction chosen from the tip's acceleration)
        # (where the ground pushes: at a lift-off's instant F_y crosses 0 by round-off,
        # -2e-11 N, and F_x = sigma mu F_y with it)
        vx = tr.foot_vel[slide, 0]
        moving = (np.abs(vx) > 1e-6) & (Fy > 1e-9 * np.abs(Fy).max())
        assert moving.sum() >= 3 and np.all(Fx[moving] * vx[moving] < 0)
    # E(t) - E(0) = servo work - friction, impact and stop losses (the slides' friction
    # power is -F_x v_tip with the tip's velocity through the off-line COMs)
    E = tr.kinetic_energy + tr.potential_energy + tr.stop_energy
    bal = E - E[0] - (tr.work_servo.sum(axis=1) - tr.loss_friction - tr.loss_impact
                      - tr.loss_stops - tr.loss_sliding)
    scale = float(np.max(np.abs(E)) + np.max(np.sum(np.abs(tr.work_servo), axis=1)))
    assert np.max(np.abs(bal)) <= 1e-6 * scale, (np.max(np.abs(bal)), scale)
    # every event: the COM does not jump (the base point changes between the COM and the
    # foot tip at touchdowns, lift-offs, slides and sticks); a touchdown finds the foot tip
    # (from the integrated COM through jumpbot.kinematics) on the ground
    for ev in tr.events:
        idx = np.flatnonzero(tr.t == ev.t)
        if idx.size < 2:
            continue
        i, j = idx[0], idx[-1]
        # (a contact event is found GROUND_SKIN = 1e-10 m below the ground, and the tip
        # set on it)
        assert np.max(np.abs(tr.com_pos[j] - tr.com_pos[i])) <= 1e-9, (ev, tr.com_pos[[i, j]])
        if ev.kind in ("touchdown", "bounce"):
            assert abs(tr.foot_pos[i, 1]) <= 1e-9, (ev, tr.foot_pos[i])
    # flight: the COM's parabola, the angular momentum about the COM constant
    for seg in flight_segments(tr):
        H = tr.angular_momentum_com[seg]
        i0 = seg[0]
        assert np.ptp(H) <= 1e-10 * momentum_scale(robot, tr.theta[i0], tr.omega[i0],
                                                   tr.com_pos[i0], tr.com_vel[i0])


# --------------------------------------------------------------------------------------
# 2. free flight against Pinocchio; energy and momentum
# --------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def free_flight():
    s0 = np.array([0.6, 1.0, -0.8, 0.5])
    sd0 = np.array([2.0, -3.0, 4.0, -2.5])
    start = FlightState(s0, np.array([0.1, 2.0]), sd0, np.array([0.7, 1.5]))
    tr = jumpbot.jump(HUMANOID_OFF, passive(s0[1:]), 0.5,
                      actuation=Actuation(servo=False, joint_stops=False), start=start,
                      solver=dataclasses.replace(TIGHT, dense_output=False))
    return start, tr


def test_free_flight_matches_pinocchio(free_flight):
    start, tr = free_flight
    robot = HUMANOID_OFF
    assert set(tr.phase) == {"flight"} and np.max(np.abs(tr.tau)) == 0.0
    assert np.ptp(tr.q, axis=0).min() > 0.5
    model, data = pm.build_model(robot)
    th0, om0 = s_to_theta(start.s), s_to_theta(start.sd)
    q0, v0 = pm.to_pinocchio(th0, om0, foot_from_com(robot, th0, start.com_pos),
                             foot_velocity(robot, th0, om0, start.com_vel))
    nq = model.nq
    zero = np.zeros(nq)
    sol = solve_ivp(lambda t, x: np.r_[x[nq:], pin.aba(model, data, x[:nq], x[nq:], zero)],
                    (0.0, tr.t[-1]), np.r_[q0, v0], method="DOP853", rtol=1e-12, atol=1e-13,
                    dense_output=True)
    assert sol.success
    X = sol.sol(tr.t).T
    com, vcom, H = [], [], []
    for x in X:
        q, v = x[:nq], x[nq:]
        com.append(pin.centerOfMass(model, data, q, v)[:2].copy())
        vcom.append(data.vcom[0][:2].copy())
        H.append(pin.computeCentroidalMomentum(model, data, q, v).angular[2])
    com, vcom, H = np.array(com), np.array(vcom), np.array(H)
    theta, omega = np.cumsum(X[:, 2:nq], axis=1), np.cumsum(X[:, nq + 2:], axis=1)
    for mine, ref in ((tr.com_pos, com), (tr.com_vel, vcom), (tr.theta, theta),
                      (tr.omega, omega), (tr.angular_momentum_com, H),
                      (tr.foot_pos, X[:, :2]), (tr.foot_vel, X[:, nq:nq + 2])):
        assert np.max(np.abs(mine - ref)) <= 1e-9 * _scale(ref), np.max(np.abs(mine - ref))


def test_free_flight_conserves_energy_and_momentum(free_flight):
    _, tr = free_flight
    E = tr.kinetic_energy + tr.potential_energy
    scale = float(np.max(tr.kinetic_energy) + np.max(np.abs(tr.potential_energy)))
    assert np.ptp(E) <= 1e-11 * scale, (np.ptp(E), scale)
    H = tr.angular_momentum_com
    i0 = 0
    ms = momentum_scale(HUMANOID_OFF, tr.theta[i0], tr.omega[i0], tr.com_pos[i0], tr.com_vel[i0])
    assert np.ptp(H) <= 1e-11 * ms, (np.ptp(H), ms)
    # the COM falls freely: its velocity changes by -g t
    np.testing.assert_allclose(tr.com_vel[:, 1] - tr.com_vel[0, 1],
                               -HUMANOID_OFF.gravity * (tr.t - tr.t[0]), rtol=0, atol=1e-10)


# --------------------------------------------------------------------------------------
# 3. touchdown impacts against jumpbot.impact
# --------------------------------------------------------------------------------------

DROPS = {"paper": ((0.2, -0.3), (1.0, -1.5, 1.0), (0.3, -0.5)),
         "humanoid4": ((0.1, -0.2, 0.15), (0.5, -1.0, 0.8, 0.3), (0.3, -0.5))}
FOOT_ANGLES = {0.0: 0.5, 0.3: 1.0, 0.6: 1.4}


def _drop_run(name, contact, e, mu=None):
    robot = ROBOTS[name]
    q, sd, v = DROPS[name]
    th1 = FOOT_ANGLES[e]
    s = np.r_[th1, math.pi / 2 - th1 + q[0], q[1:]]
    return robot, jumpbot.jump(robot, passive(s[1:]), 0.25,
                               ground=Ground(restitution=e, mu=mu, contact=contact),
                               actuation=Actuation(servo=False, joint_stops=False),
                               start=drop(robot, s, sd, 0.05, v), solver=TIGHT)


@pytest.mark.parametrize("e", [0.0, 0.3, 0.6])
@pytest.mark.parametrize("contact", ["sticking", "frictionless"])
@pytest.mark.parametrize("name", ["paper", "humanoid4"])
def test_touchdown_matches_impact_map(name, contact, e):
    robot, tr = _drop_run(name, contact, e)
    kinds = [ev.kind for ev in tr.events]
    assert kinds[0] == ("touchdown" if e == 0.0 else "bounce"), kinds
    assert _check_impacts(robot, tr, contact, e) >= 1


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
def test_touchdown_beyond_friction_slides(name):
    """mu = 0.05: the sticking impulse is outside the cone; the plastic frictionless map,
    then a slide whose tip stays on the ground."""
    robot, tr = _drop_run(name, "sticking", 0.0, mu=0.05)
    kinds = [ev.kind for ev in tr.events]
    assert kinds[:3] == ["friction_fallback", "touchdown", "slide"], kinds
    assert _check_impacts(robot, tr, "sticking", 0.0) >= 1
    slide = tr.phase == "slide"
    assert slide.sum() >= 5
    assert np.max(np.abs(tr.foot_pos[slide, 1])) <= 1e-9
    assert np.max(np.abs(tr.foot_vel[slide, 1])) <= 1e-9 * _scale(tr.foot_vel[slide, 0])


# --------------------------------------------------------------------------------------
# 4. com_offset = 0: unchanged
# --------------------------------------------------------------------------------------

# Recorded with the kernel before off-line COMs (commit ac77032, the default program's
# jump with TIGHT): (liftoff time s, apex height m, theta at the end, impact loss J).
# The new kernel reproduced every array of 22 zero-offset jumps bit for bit (flat, roll,
# stance, slide, flight, bounces, heel strike; see the commit); 1e-10 here leaves room for
# another libm. paper's end angles were recorded again when the state gained a slot (the
# ground's sliding loss): the integrator's error norm is a mean over the state's
# components, so its steps moved and the end angles with them, by 7e-10 rad. They and its
# impact loss were recorded again when the heel strike became unilateral (the landing now
# rocks onto the heel and ends with ``slip`` at 0.61 s, where it ended ``tipped`` at
# 0.393 s); lift-off and apex, before the landing, kept their records. The end angles
# again when the heel could slide (HEEL_SLIDE: the heel slides at 0.61 s instead of
# ending the run with ``slip``, and the robot falls at 0.669 s), and again with its impact
# loss when a struck heel was put on the ground instead of GROUND_SKIN (1e-10 m) below it.
BEFORE = {
    "paper": (0.28317215738663715, 0.15964337896971356,
              (-1.0168876412375192, -9.09394781700712e-10, 0.5848018017596037),
              0.030535353428087587),
    "humanoid4": (0.35884390884074274, 0.910287171390908,
                  (0.0, 2.0684344704900175, 1.4396777717180584, 1.4876794065182142),
                  6.4384419442839995),
}


def _program_as_recorded(robot):
    """The default program as it was when BEFORE was recorded: its landing stages kept the
    joints' rates at the impacts and no stage had a CoP margin (both came later, issues 8
    and 22), and its squat was the deepest within the joint limits (``land_check=False``)."""
    prog = jumpbot.default_program(robot, land_check=False)
    st = []
    for s in prog.stages:
        r = s.reference
        if isinstance(r, CaptureReference):
            s = dataclasses.replace(s, reference=CaptureReference(r.target, r.duration, True))
        st.append(dataclasses.replace(s, cop_margin=None))
    return dataclasses.replace(prog, stages=tuple(st))


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
def test_zero_offset_jump_is_unchanged(name):
    robot = jumpbot.load_robot(name)
    assert not robot.has_com_offset
    tr = jumpbot.jump(robot, _program_as_recorded(robot), solver=TIGHT)
    t_lift, apex, theta_end, loss = BEFORE[name]
    lift = next(e.t for e in tr.events if e.kind == "liftoff")
    assert abs(lift - t_lift) <= 1e-10
    assert abs(tr.summary.apex_height - apex) <= 1e-10
    # the end angles come after the landing's rocking, which carries round-off far: the
    # default program's push-off table itself (SciPy's integration and SLSQP) differs in
    # its last digit between machines, and paper's end angles by 3.6e-10 rad with it
    # (measured on a second machine), so 1e-9 here
    np.testing.assert_allclose(tr.theta[-1], theta_end, rtol=0, atol=1e-9)
    # the impact loss is the worst-conditioned of the four: on humanoid4 masses changed by a
    # relative 1e-14 move it by 3.5e-9 J of 6.44 J (measured), so round-off in the impact map
    # shows at 1e-9; a real change of the physics moves it by far more than 1e-8
    assert abs(tr.loss_impact[-1] - loss) <= 1e-8 * max(1.0, loss)


def test_tiny_offsets_jump_as_none():
    """The extended layout (K | N, gb | gs, rho and phi) with offsets of 1e-9 of the lengths
    gives the zero-offset jump to 1e-6: the offset path reduces to the plain one."""
    robot = jumpbot.load_robot("humanoid4")
    tiny = with_offsets("humanoid4", (1e-9, -1e-9, 1e-9, -1e-9))
    assert tiny.has_com_offset
    runs = [jumpbot.jump(r, jumpbot.default_program(robot), 0.8, solver=TIGHT)
            for r in (robot, tiny)]
    a, b = runs
    assert [e.kind for e in a.events] == [e.kind for e in b.events]
    for ea, eb in zip(a.events, b.events, strict=True):
        assert abs(ea.t - eb.t) <= 1e-6
    n = min(len(a.t), len(b.t))
    same_t = a.t[:n] == b.t[:n]
    for f in ("theta", "com_pos", "ground_force"):
        x, y = getattr(a, f)[:n][same_t], getattr(b, f)[:n][same_t]
        assert np.max(np.abs(x - y)) <= 1e-6 * _scale(x), f


# --------------------------------------------------------------------------------------
# 5. a robot file with off-line COMs, on the command line; refusals
# --------------------------------------------------------------------------------------

def test_cli_jumps_a_torso_down_file_with_offsets(tmp_path):
    from tests.test_robot_files_reroot import _toe, torso_down

    rng = np.random.default_rng(13)     # the root hinge about +z: not mirrored
    text, signs = torso_down(PAPER_OFF, rng, "mjcf")
    assert signs[0] > 0
    # paper's servos (the default program needs their torque-speed line): gear x ctrlrange
    # = the stall torque, and jumpbot's numeric for the no-load speed
    motors = "".join(f'<motor joint="{j.name}" gear="2" ctrlrange="-0.53935 0.53935"/>'
                     for j in PAPER_OFF.joints)
    speeds = "".join(f'<numeric name="no_load_speed:{j.name}" data="8.055"/>'
                     for j in PAPER_OFF.joints)
    text = text.replace("</mujoco>", f"<custom>{speeds}</custom><actuator>{motors}</actuator>"
                                     "</mujoco>")
    path = tmp_path / "leg.xml"
    path.write_text(text)
    body, point = _toe(PAPER_OFF)
    robot = jumpbot.load_robot(path, contact=(body, point))
    assert robot.has_com_offset and robot.file_map.rerooted
    assert [j.actuator for j in robot.joints] == [j.actuator for j in PAPER_OFF.joints]
    np.testing.assert_allclose(robot.perpendicular_offsets, PAPER_OFF.perpendicular_offsets,
                               rtol=1e-11)
    out = tmp_path / "out"
    r = subprocess.run([sys.executable, "-m", "jumpbot", "jump", "--robot", str(path),
                        "--contact-body", f"{body}:{','.join(repr(x) for x in point)}",
                        "--duration", "0.6", "--no-gif", "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "jump of" in r.stdout and "apex height" in r.stdout
    summary = json.loads((out / "summary.json").read_text())
    tr = jumpbot.jump(robot, None, 0.6)
    assert summary["status"] == tr.status
    assert [e["kind"] for e in summary["events"]] == [e.kind for e in tr.events]
    for k in ("apex_height", "liftoff_time", "jump_distance", "peak_ground_force"):
        assert getattr(tr.summary, k) is not None, k           # it did take off
        assert summary[k] == pytest.approx(getattr(tr.summary, k), rel=1e-12, abs=1e-12), k


def test_an_uncertain_offset_robot_jumps_its_true_plant():
    """With an uncertainty the plant is Uncertainty.apply's robot, offsets kept (it used to
    drop them, so such jumps were refused): every phase agrees with forward_dynamics of that
    robot (no friction in this uncertainty: the delivered torque is the joint torque)."""
    from jumpbot.uncertainty import parse_uncertainty

    spec = "mass=1.15,inertia=0.9,payload=0.01"
    tr = jumpbot.jump(PAPER_OFF, jumpbot.default_program(PAPER_OFF),
                      actuation=Actuation(joint_stops=False, uncertainty=spec), solver=TIGHT)
    true = parse_uncertainty(spec).apply(PAPER_OFF)
    assert true.has_com_offset
    assert true.perpendicular_offsets[0] == PAPER_OFF.perpendicular_offsets[0]
    checked = dict.fromkeys(("flight", "stance", "flat"), 0)
    for i, ph in enumerate(tr.phase):
        if ph not in checked:
            continue
        res = jumpbot.forward_dynamics(true, ph, tr.theta[i], tr.omega[i], tr.tau[i])
        assert np.max(np.abs(tr.qdd[i] - np.diff(res.alpha))) <= 1e-9 * _scale(tr.qdd)
        checked[ph] += 1
    assert checked["flight"] >= 5 and checked["flat"] >= 5, checked


# --------------------------------------------------------------------------------------
# 6. the kernel's tip accelerations (the slide's friction direction, the Zeno rule)
# --------------------------------------------------------------------------------------

def _kernel_state(robot, phase, s, sd, sigma=1.0):
    """(P, y) of the jump kernel for one state (tests/test_jump_slide.py's layout); the
    base point is the COM with the foot tip at the origin and at rest."""
    from jumpbot import jumps as J
    from jumpbot.kernels import jump as K
    from jumpbot.kinematics import com_position, com_velocity
    from jumpbot.references import StepReference
    from jumpbot.sim.jump import kernel_parameters

    m, n = robot.n - 1, robot.n
    prog = J.JumpProgram((J.Stage(StepReference(tuple(s[1:]))),))
    P = kernel_parameters(robot, prog, phase, np.r_[0.0, s[1:]], ground=Ground(mu=0.6),
                          actuation=Actuation(servo=False, joint_stops=False))
    y = np.zeros(K.n_state(n, 0))
    y[:n], y[n:2 * n] = s, sd
    theta, omega = s_to_theta(s), s_to_theta(sd)
    y[2 * n:2 * n + 2] = com_position(robot, theta)
    y[2 * n + 2:2 * n + 4] = com_velocity(robot, theta, omega)
    K.set_slide_sign(P, sigma)
    return P, y


def _tip_acc(robot, y, P):
    """The foot tip's acceleration from the kernel's own right-hand side (COM acceleration
    and joint accelerations) through jumpbot.kinematics: independent of the kernel's
    COM <-> tip arithmetic."""
    from jumpbot.kernels import jump as K
    from jumpbot.kinematics import com_acceleration

    n = robot.n
    dy = np.zeros_like(y)
    K.evaluate(0.0, y, dy, P)
    theta, omega = s_to_theta(y[:n]), s_to_theta(y[n:2 * n])
    alpha = np.cumsum(dy[n:2 * n])
    return dy[2 * n + 2:2 * n + 4] - com_acceleration(robot, theta, omega, alpha)


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
@pytest.mark.parametrize("sigma", [1.0, -1.0])
def test_kernel_tip_accelerations(name, sigma):
    """The sliding tip's horizontal acceleration (which picks the friction's direction at a
    slide's start) and the flying tip's vertical one (the Zeno rule, a foot driven back
    into the ground) as the kernel computes them, against the tip's acceleration through
    jumpbot.kinematics, to 1e-10."""
    from jumpbot.kernels import jump as K

    robot = ROBOTS[name]
    n = robot.n
    rng = np.random.default_rng(17)
    for _ in range(3):
        s = np.r_[rng.uniform(0.3, 1.2), rng.uniform(-0.8, 0.8, n - 1)]
        sd = rng.uniform(-2.0, 2.0, n)
        P, y = _kernel_state(robot, K.SLIDE, s, sd, sigma)
        want = _tip_acc(robot, y, P)
        assert abs(want[1]) <= 1e-10 * _scale(want)                # the slide holds it down
        assert abs(K._tip_acceleration_x(0.0, y, P, K.rhs) - want[0]) <= 1e-10 * _scale(want)
        P, y = _kernel_state(robot, K.FLIGHT, s, sd)
        want = _tip_acc(robot, y, P)
        th, om = s_to_theta(s), s_to_theta(sd)
        got = K._tip_normal_acc_flight(0.0, y, P, th, om, K.rhs)
        assert abs(got - want[1]) <= 1e-10 * _scale(want), (got, want)
