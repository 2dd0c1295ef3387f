"""Links whose centre of mass lies off the joint-to-joint line (``com_offset``), in the paths
the reference suites (tests/test_vs_*.py, which run on the offset chains of
tests/reference/chains.py too) do not reach: the robot file's field, the joint-space model
of the controllers against Pinocchio, the closed loop (compiled against SciPy's DOP853 on
the Pinocchio-checked model), the compiled flight integrator and its touchdown guard, the
kinematics, and the shock study.

A wrong N (the sin part of the mass matrix), gravity's sin part or an offset dropped from
the impact map or a COM/tip conversion fails these (checked by mutating a scratch copy).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
import jumpbot.sim.flight
from jumpbot.control import JointSpaceModel
from jumpbot.errors import RobotFileError
from tests.reference import pinocchio_model as pm
from tests.reference.chains import offset_robots, random_state
from tests.reference.tolerance import close
from tests.test_control import _chain_model
from tests.tracking_helpers import track

pin = pytest.importorskip("pinocchio")

OFFSET = dict(offset_robots())


def paper_with_offsets(offsets=(0.004, -0.01, 0.02)):
    d = jumpbot.load_robot("paper").to_dict()
    for lk, e in zip(d["links"], offsets, strict=True):
        lk["com_offset"] = e
    return jumpbot.robot_from_dict(d, source="paper+offsets")


PAPER_OFF = paper_with_offsets()


# -- the robot file ---------------------------------------------------------------------------

def test_toml_com_offset_is_optional_and_round_trips(tmp_path):
    text = jumpbot.model.builtin_robot_text("paper").replace(
        "com_ratio = 0.4\n", "com_ratio = 0.4\ncom_offset = -0.01\n", 1)
    path = tmp_path / "leg.toml"
    path.write_text(text)
    robot = jumpbot.load_robot(path)
    assert [lk.com_offset for lk in robot.links] == [0.0, -0.01, 0.0]
    assert robot.has_com_offset and not jumpbot.load_robot("paper").has_com_offset
    assert jumpbot.robot_from_dict(robot.to_dict()) == robot
    assert "com_offset" not in jumpbot.load_robot("paper").to_dict()["links"][0]


@pytest.mark.parametrize("value", ["nan", '"a"', "inf", "1e-320"])
def test_toml_com_offset_refused_in_one_line(tmp_path, value):
    text = jumpbot.model.builtin_robot_text("paper").replace(
        "com_ratio = 0.4\n", f"com_ratio = 0.4\ncom_offset = {value}\n", 1)
    path = tmp_path / "leg.toml"
    path.write_text(text)
    with pytest.raises(RobotFileError) as exc:
        jumpbot.load_robot(path)
    msg = str(exc.value)
    assert "\n" not in msg and "links[2]" in msg and "com_offset" in msg


def test_offset_coefficients_from_their_definitions():
    """K, N, b, b' of model.py against sums over the links' COM offsets."""
    for robot in (PAPER_OFF, *OFFSET.values()):
        m, n = robot.masses, robot.n
        c = np.asarray(robot.com_offsets)
        e = np.diag(robot.perpendicular_offsets)
        close(robot.stance_inertia_coeffs, c.T @ (m[:, None] * c) + e.T @ (m[:, None] * e),
              floor=1.0)
        close(robot.stance_skew_coeffs, c.T @ (m[:, None] * e) - e.T @ (m[:, None] * c),
              floor=1.0)
        d, f = c - robot.barycentric_offsets, e - robot.barycentric_perpendicular_offsets
        close(robot.flight_inertia_coeffs, d.T @ (m[:, None] * d) + f.T @ (m[:, None] * f),
              floor=1.0)
        close(robot.flight_skew_coeffs, d.T @ (m[:, None] * f) - f.T @ (m[:, None] * d),
              floor=1.0)
        assert robot.chain_arrays("stance")[0].shape == (n, 2 * n)


# -- kinematics -------------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(OFFSET))
def test_kinematics_against_pinocchio(name):
    robot = OFFSET[name]
    model, data = pm.build_model(robot)
    rng = np.random.default_rng(4)
    for _ in range(3):
        theta, omega, _ = random_state(rng, robot)
        foot, foot_vel = rng.uniform(-1, 1, 2), rng.uniform(-1, 1, 2)
        q, v = pm.to_pinocchio(theta, omega, foot, foot_vel)
        pin.forwardKinematics(model, data, q, v)
        pin.centerOfMass(model, data, q, v)
        close(jumpbot.kinematics.com_position(robot, theta, foot), data.com[0][:2], floor=1.0)
        close(jumpbot.kinematics.com_velocity(robot, theta, omega, foot_vel),
              data.vcom[0][:2], floor=1.0)
        close(jumpbot.kinematics.foot_from_com(robot, theta, data.com[0][:2]), foot, floor=1.0)
        vl = jumpbot.kinematics.link_com_velocities(robot, theta, omega, foot_vel)
        for i in range(robot.n):
            lever = model.inertias[i + 3].lever
            com_i = data.oMi[i + 3].act(lever)
            close(jumpbot.kinematics.link_com_positions(robot, theta, foot)[i], com_i[:2],
                  floor=1.0)
            vi = data.v[i + 3]  # in the joint's frame
            close(vl[i], (data.oMi[i + 3].rotation @ (vi.linear + np.cross(vi.angular,
                                                                            lever)))[:2],
                  floor=1.0)
        J = pin.jacobianCenterOfMass(model, data, q)  # d com / d (x, y, theta_1, q..)
        Jabs = J[:2, 2:] @ np.linalg.inv(np.tril(np.ones((robot.n, robot.n))))
        close(jumpbot.kinematics.com_jacobian(robot, theta), Jabs, floor=1.0)


# -- the joint-space model of the controllers --------------------------------------------------

@pytest.mark.parametrize("plant", ["flat", "stance", "flight"])
@pytest.mark.parametrize("name", ["paper", "offset3"])
def test_joint_space_model_against_pinocchio(plant, name):
    robot = PAPER_OFF if name == "paper" else OFFSET[name]
    m = robot.n - 1
    if plant == "flight":
        model, data = pm.build_model(robot)
    else:
        _, model = _chain_model(robot, 1 if plant == "flat" else 0)
        data = model.createData()
    jm = JointSpaceModel(robot, plant)
    rng = np.random.default_rng(9)
    for _ in range(4):
        q, qd, tau = rng.uniform(-1, 1, m), rng.uniform(-2, 2, m), rng.uniform(-0.5, 0.5, m)
        th1, w1 = rng.uniform(-1, 1, 2)
        pre = [0.3, -0.2] if plant == "flight" else []
        base = [] if plant == "flat" else [th1]
        pq = np.r_[pre, base, q]
        pv = np.r_[[0.1, 0.4] if pre else [], [w1] if base else [], qd]
        if plant == "flat":
            M = pin.crba(model, data, pq)
            M = np.triu(M) + np.triu(M, 1).T
            Mq, bq = jm.terms(q, qd)
            close(Mq, M, floor=1.0)
            close(bq, pin.rnea(model, data, pq, pv, np.zeros(m)), floor=1.0)
            qdd, _ = jm.accelerations(q, qd, tau)
            close(qdd, pin.aba(model, data, pq, pv, tau), floor=1.0)
            continue
        a = pin.aba(model, data, pq, pv, np.r_[np.zeros(len(pre)), 0.0, tau])
        qdd, a1 = jm.accelerations(q, qd, tau, base=(th1, w1))
        close(qdd, a[-m:], floor=1.0)
        close(a1, a[-m - 1], floor=1.0)
        # computed torque: q'' = v exactly, whatever the base does
        v = rng.uniform(-3, 3, m)
        Mq, bq = jm.terms(q, qd, base=(th1, w1))
        a = pin.aba(model, data, pq, pv, np.r_[np.zeros(len(pre)), 0.0, Mq @ v + bq])
        close(a[-m:], v, floor=1.0)


# -- closed loops --------------------------------------------------------------------------------

@pytest.mark.parametrize("controller, plant", [("computed_torque", "stance"),
                                               ("hybrid", "flat"), ("pd", "flight")])
def test_tracking_compiled_matches_dop853_with_offsets(controller, plant):
    kw = dict(reference="paper", duration=0.5, plant=plant, servo=False, base0=(0.2, 0.0),
              t_eval=np.linspace(0, 0.5, 51), rtol=1e-12, atol=1e-14)
    if controller == "pd":
        kw.update(Kp=[0.5, 0.2], Kv=[0.05, 0.02])
    a = track(PAPER_OFF, controller, method="compiled", **kw)
    b = track(PAPER_OFF, controller, method="DOP853", **kw)
    assert a.info["method"].startswith("compiled")
    # both integrators at rtol 1e-12 (their difference shrinks with the tolerance: pd in
    # flight, base 2.6e-7 at rtol 1e-10, 2.4e-11 at 1e-12)
    assert_allclose(a.q, b.q, rtol=0, atol=1e-11)
    assert_allclose(a.tau, b.tau, rtol=0, atol=1e-10)
    assert_allclose(a.base, b.base, rtol=0, atol=1e-9)


def test_computed_torque_exact_model_with_offsets_follows_the_error_ode():
    import scipy.linalg

    tr = track(PAPER_OFF, "computed_torque", "paper", 3.0, "flat", q0=[1.0, 0.0],
                       Kp=2, Kv=1, servo=False, t_eval=np.linspace(0, 3, 31))
    A = np.array([[0.0, 1.0], [-2.0, -1.0]])
    e0 = tr.q[0] - tr.q_d[0]
    ed0 = tr.qd[0] - tr.qd_d[0]
    want = np.array([scipy.linalg.expm(A * s)[0] @ np.vstack([e0, ed0]) for s in tr.t])
    assert_allclose(tr.q - tr.q_d, want, atol=1e-7)


# -- the compiled flight integrator ------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(OFFSET))
def test_zero_torque_flight_with_offsets_conserves_energy_and_lands_on_the_tip(name):
    robot = OFFSET[name]
    rng = np.random.default_rng(2)
    theta, omega, _ = random_state(rng, robot)
    omega = omega / 5
    com = jumpbot.kinematics.com_position(robot, theta, (0.0, 0.5 + 2 * robot.lengths.sum()))
    tr = jumpbot.sim.flight.simulate_flight(
        robot, (theta, omega, com, (0.3, 1.0)), 3.0, stop_at_touchdown=True,
        solver=dataclasses.replace(jumpbot.sim.flight.FLIGHT_SOLVER, method="compiled"))
    E = tr.kinetic_energy + tr.potential_energy
    assert np.ptp(E) <= 1e-7 * max(abs(E).max(), 1.0)
    assert_allclose(tr.angular_momentum_com, tr.angular_momentum_com[0], rtol=1e-7,
                    atol=1e-9)
    td = [ev for ev in tr.events if ev.kind == "touchdown"]
    assert td, "no touchdown"
    # at the event the foot tip (from the COM, with the perpendicular offsets) is at y = 0
    foot = jumpbot.kinematics.foot_from_com(robot, tr.theta[-1], tr.com_pos[-1])
    assert abs(foot[1]) < 1e-9 * robot.lengths.sum()


@pytest.mark.parametrize("name", sorted(OFFSET))
def test_joint_impulses_are_the_momentum_change_of_the_links_above(name):
    """R_j = sum_{i > j} m_i (v_i+ - v_i-): the links' COM velocities before and after the
    touchdown (the kinematics, checked against Pinocchio above)."""
    robot = OFFSET[name]
    rng = np.random.default_rng(6)
    for model in ("frictionless", "sticking"):
        theta, omega, _ = random_state(rng, robot)
        v_cm = np.array([0.3, -2.0 - 5.0 * np.abs(omega).max() * robot.lengths.sum()])
        imp = jumpbot.impact(robot, theta, omega, v_cm, 0.0, model=model)
        before = jumpbot.kinematics.link_com_velocities(
            robot, theta, omega, jumpbot.kinematics.foot_velocity(robot, theta, omega, v_cm))
        after = jumpbot.kinematics.link_com_velocities(robot, theta, imp.omega_plus,
                                                       imp.foot_vel_plus)
        dp = robot.masses[:, None] * (after - before)
        close(dp.sum(axis=0), imp.impulse, floor=1.0)
        above = np.cumsum(dp[::-1], axis=0)[::-1][1:]
        close(imp.joint_impulses, above, floor=1.0)


# -- the shock study -----------------------------------------------------------------------------

def test_shock_study_impulses_against_pinocchio():
    """Rows of the shock study of a robot with off-line COMs against the impulse of
    Pinocchio's contact Jacobian and mass matrix (frictionless with restitution, sticking)."""
    from jumpbot import shock

    robot = PAPER_OFF
    table = shock.run_study(robot, quick=True).table
    model, data = pm.build_model(robot)
    fid = model.getFrameId("foot_tip")
    rng = np.random.default_rng(1)
    n = robot.n
    for i in rng.choice(len(table), 12, replace=False):
        row = table.iloc[int(i)]
        theta = np.array([row[f"theta_{j + 1}"] for j in range(n)])
        omega = np.full(n, row["omega"])
        v_cm = np.array([row["com_vx"], row["com_vy"]])
        tip_vel = jumpbot.kinematics.foot_velocity(robot, theta, omega, v_cm)
        q, v = pm.to_pinocchio(theta, omega, (0.0, 0.0), tip_vel)
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:2]
        A = J @ np.linalg.solve(M, J.T)
        if row["model"] == "sticking":
            lam = np.linalg.solve(A, -J @ v)
        else:
            lam = np.array([0.0, -(1 + row["restitution"]) * (J[1] @ v) / A[1, 1]])
        close([row["impulse_t"], row["impulse_n"]], lam, floor=1e-6)


# -- the uncertain plant keeps the offsets ------------------------------------------------------

@pytest.mark.parametrize("payload", [0.0, 0.02])
def test_uncertain_plant_keeps_the_offsets_and_adds_the_payload_in_the_plane(payload):
    """Uncertainty.apply on an offset robot: the plant's whole-body COM and kinetic energy
    (foot tip at rest) are the nominal links' scaled by mass, plus the payload as a point
    mass on the top link's line, computed here from the nominal geometry (it used to drop
    the offsets and simulate another robot)."""
    from jumpbot.kinematics import (
        com_position,
        joint_positions,
        link_com_positions,
        link_com_velocities,
    )
    from jumpbot.quantities import kinetic_energy
    from jumpbot.uncertainty import Uncertainty

    nom = PAPER_OFF
    mass = (1.1, 0.9, 1.2)
    unc = Uncertainty(mass=mass, inertia=(0.8, 1.1, 1.05), payload=payload, payload_at=0.7)
    true = unc.apply(nom)
    assert np.all(true.perpendicular_offsets[:-1] == nom.perpendicular_offsets[:-1])
    rng = np.random.default_rng(5)
    for _ in range(5):
        th, om = rng.uniform(-np.pi, np.pi, 3), rng.uniform(-3, 3, 3)
        c = link_com_positions(nom, th)                 # (n, 2), foot tip at the origin
        v = link_com_velocities(nom, th, om)
        m = nom.masses * np.array(mass)
        pts = joint_positions(nom, th)                  # (n + 1, 2): the top end last
        p = pts[-2] + 0.7 * (pts[-1] - pts[-2])         # the payload, on the top link's line
        # the payload's velocity: the top link turns at om[-1] (absolute rates) about its
        # lower joint, whose velocity is the top COM's less om x (c - joint)
        rc, rp = c[-1] - pts[-2], p - pts[-2]
        vj = v[-1] - om[-1] * np.array([-rc[1], rc[0]])
        vp = vj + om[-1] * np.array([-rp[1], rp[0]])
        M = m.sum() + payload
        com = (m @ c + payload * p) / M
        assert_allclose(com_position(true, th), com, rtol=0, atol=1e-14)
        inertia = nom.inertias * np.array((0.8, 1.1, 1.05))
        ke = 0.5 * (m @ (v ** 2).sum(axis=1) + inertia @ om ** 2 + payload * vp @ vp)
        assert_allclose(kinetic_energy(true, th, om), ke, rtol=1e-13)
