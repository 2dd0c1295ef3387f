"""Invariants of the impact map (hypothesis): what any rigid-body impact at the foot tip must do.

Each quantity is recomputed here from the kinematics (link COM positions and velocities),
not read back from the kernel: angular momentum about the contact point, kinetic energy,
each link's linear and angular momentum balance with the joint impulses.
"""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

import jumpbot
from jumpbot.impact_map import impact
from jumpbot.kinematics import (
    foot_velocity,
    joint_positions,
    link_com_positions,
    link_com_velocities,
)
from jumpbot.quantities import kinetic_energy

SETTINGS = settings(max_examples=40, deadline=None)
ALGEBRA = 1e-10


@st.composite
def cases(draw, model=None):
    n = draw(st.integers(1, 6))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    links = []
    for i in range(n):
        length = rng.uniform(0.05, 0.6)
        mass = rng.uniform(0.05, 5.0)
        links.append({"name": f"l{i}", "length": length, "com_ratio": rng.uniform(0, 1),
                      "mass": mass, "inertia": mass * length**2 * rng.uniform(0.01, 0.2)})
    robot = jumpbot.robot_from_dict({"name": "r", "links": links,
                                     "joints": [{"name": f"j{i}"} for i in range(n - 1)]})
    theta = rng.uniform(-np.pi, np.pi, n)
    omega = rng.normal(0, 3, n)
    v = rng.normal(0, 1.5, 2)
    vf = foot_velocity(robot, theta, omega, v)
    v[1] -= vf[1] + draw(st.floats(0.01, 5.0))  # the foot tip moves into the ground
    m = draw(st.sampled_from(["frictionless", "sticking"])) if model is None else model
    e = draw(st.floats(0.0, 1.0)) if m == "frictionless" else 0.0
    return robot, theta, omega, v, e, m


def _cross(a, b):
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _momentum_about_foot(robot, theta, omega, com_vel):
    """Angular momentum about the (momentary) foot-tip point, from the link kinematics."""
    vf = foot_velocity(robot, theta, omega, com_vel)
    c = link_com_positions(robot, theta)  # foot tip at the origin
    vc = link_com_velocities(robot, theta, omega, vf)
    return float(np.sum(robot.inertias * omega + robot.masses * _cross(c, vc)))


@SETTINGS
@given(cases())
def test_angular_momentum_about_contact_unchanged(case):
    robot, theta, omega, v, e, model = case
    r = impact(robot, theta, omega, v, e, model)
    before = _momentum_about_foot(robot, theta, omega, v)
    after = _momentum_about_foot(robot, theta, r.omega_plus, r.com_vel_plus)
    scale = np.sum(robot.inertias) + robot.total_mass * np.sum(robot.lengths) ** 2
    assert_allclose(after, before, rtol=0, atol=ALGEBRA * scale * (1 + np.abs(omega).max()
                                                                   + np.abs(v).max()))


@SETTINGS
@given(cases())
def test_foot_velocity_after(case):
    robot, theta, omega, v, e, model = case
    r = impact(robot, theta, omega, v, e, model)
    vf_minus = foot_velocity(robot, theta, omega, v)
    vf_plus = foot_velocity(robot, theta, r.omega_plus, r.com_vel_plus)
    tol = ALGEBRA * (1 + np.abs(omega).max() * robot.lengths.sum() + np.abs(v).max())
    assert_allclose(r.foot_vel_minus, vf_minus, rtol=0, atol=tol)
    assert_allclose(r.foot_vel_plus, vf_plus, rtol=0, atol=tol)
    if model == "frictionless":
        assert_allclose(vf_plus[1], -e * vf_minus[1], rtol=0, atol=tol)
        assert r.impulse[0] == 0.0 and r.impulse[1] > 0
    else:
        assert_allclose(vf_plus, [0.0, 0.0], rtol=0, atol=tol)


@SETTINGS
@given(cases())
def test_energy_never_gained_and_kept_at_e1(case):
    robot, theta, omega, v, e, model = case
    r = impact(robot, theta, omega, v, e, model)
    k0 = kinetic_energy(robot, theta, omega, v)
    k1 = kinetic_energy(robot, theta, r.omega_plus, r.com_vel_plus)
    assert_allclose([r.kinetic_energy_before, r.kinetic_energy_after], [k0, k1],
                    rtol=1e-10, atol=1e-12 * k0)
    assert k1 <= k0 * (1 + 1e-12)
    assert -1e-12 <= r.energy_loss_fraction <= 1 + 1e-12
    if model == "frictionless":
        # K- - K+ = (1 - e^2) m_eff v_n^2 / 2 for a normal impulse
        lost = 0.5 * (1 - e**2) * r.effective_mass * r.foot_vel_minus[1] ** 2
        assert_allclose(k0 - k1, lost, rtol=1e-9, atol=1e-12 * k0)


@SETTINGS
@given(cases(model="frictionless"))
def test_elastic_keeps_energy(case):
    robot, theta, omega, v, _, _ = case
    r = impact(robot, theta, omega, v, 1.0)
    k0 = kinetic_energy(robot, theta, omega, v)
    k1 = kinetic_energy(robot, theta, r.omega_plus, r.com_vel_plus)
    assert_allclose(k1, k0, rtol=1e-10, atol=0)


@SETTINGS
@given(cases(model="frictionless"))
def test_frictionless_keeps_tangential_com_velocity(case):
    robot, theta, omega, v, e, _ = case
    r = impact(robot, theta, omega, v, e)
    assert_allclose(r.com_vel_plus[0], v[0], rtol=1e-14, atol=1e-14)


@SETTINGS
@given(cases())
def test_joint_impulses_balance_each_link(case):
    """Link i: m_i dv_i = R_{i-1} - R_i and I_i domega_i = the moment of those impulses
    about its COM (R_0 = the ground impulse at the foot tip, R_n = 0): no impulsive torque
    passes through the joints (finite motor torques)."""
    robot, theta, omega, v, e, model = case
    r = impact(robot, theta, omega, v, e, model)
    n = robot.n
    vf0 = foot_velocity(robot, theta, omega, v)
    vf1 = foot_velocity(robot, theta, r.omega_plus, r.com_vel_plus)
    dv = (link_com_velocities(robot, theta, r.omega_plus, vf1)
          - link_com_velocities(robot, theta, omega, vf0))
    R = np.concatenate([r.impulse[None], r.joint_impulses, np.zeros((1, 2))])  # (n+1, 2)
    P = joint_positions(robot, theta)  # P_1..P_{n+1}
    c = link_com_positions(robot, theta)
    scale = np.abs(r.impulse).max()
    for i in range(n):
        assert_allclose(robot.masses[i] * dv[i], R[i] - R[i + 1], rtol=0, atol=1e-10 * scale)
        moment = _cross(P[i] - c[i], R[i]) - _cross(P[i + 1] - c[i], R[i + 1])
        assert_allclose(robot.inertias[i] * (r.omega_plus[i] - omega[i]), moment, rtol=0,
                        atol=1e-10 * scale * robot.lengths.sum())
