"""Invariants of the equations of motion as hypothesis property tests (issue 2).

Over the built-in robots and random valid chains (n = 1..6, built with
``jumpbot.robot_from_dict``):

* flight, stance and flat mass matrices are symmetric positive definite, and at least as
  stiff as diag(I) (the rest is a Gram matrix of the link offsets);
* the kinetic energy 1/2 omega^T M omega equals the sum over links of 1/2 m_i |v_i|^2 +
  1/2 I_i omega_i^2 computed from the link velocities (a definition nobody here wrote
  differently);
* dM/dt - 2C is skew-symmetric (dM/dt by a central finite difference along omega), C omega
  = h, and h is the Lagrangian bias dM/dt omega - 1/2 d(omega^T M omega)/d theta;
* zero-torque flight keeps the energy, the angular momentum about the COM (eq. 6) and a
  parabolic COM (solve_ivp DOP853, rtol 1e-10, atol 1e-12); passive pinned stance keeps
  kinetic + m g y_cm; with constant joint torques the energy grows by tau . (q - q_0);
* batch results equal single results; inverse dynamics inverts forward dynamics;
* the paper-coordinate forms of :mod:`jumpbot.dynamics.generalized` agree with the
  absolute-angle accelerations after mapping; D_f = blockdiag(M, m I_2).

Tolerances (explicit everywhere): ALGEBRA for identities evaluated in floating point,
FD for central differences (h = 1e-6: truncation ~h^2, rounding ~eps/h), INTEGRATION for
drift of an adaptive DOP853 run at rtol 1e-10 over ~0.4 s.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

import jumpbot
from jumpbot import coordinates, kinematics
from jumpbot.dynamics import flat, flight, generalized, stance

ALGEBRA = 1e-11  # relative, for identities between floating-point expressions
FD = 1e-6  # relative, for central finite differences with step H
H = 1e-6
INTEGRATION = 1e-7  # relative drift of an invariant over an integrated trajectory

BUILTINS = {name: jumpbot.load_robot(name) for name in ("paper", "humanoid4")}

_ONE_LINK = jumpbot.robot_from_dict({
    "name": "rod", "links": [{"name": "rod", "length": 1.0, "com_ratio": 0.5, "mass": 1.0,
                              "inertia": 1.0 / 12.0}]})


@pytest.mark.parametrize("phase", ["flight", "stance"])
def test_one_link_forward_dynamics(phase):
    """A rod pinned at one end (stance) swings with I_pivot alpha = -m g a cos(theta); in
    flight it spins freely (alpha = 0)."""
    rod = _ONE_LINK
    theta, omega = 0.3, 1.0
    fd = jumpbot.forward_dynamics(rod, phase, [theta], [omega], [])
    if phase == "flight":
        assert_allclose(fd.alpha, [0.0], rtol=0, atol=1e-15)
    else:
        a = 0.5
        I_pivot = 1.0 / 12.0 + a**2
        assert_allclose(fd.alpha, [-9.81 * a * np.cos(theta) / I_pivot], rtol=1e-13, atol=0)
    batch = jumpbot.forward_dynamics(rod, phase, np.full((2, 1), theta), np.full((2, 1), omega),
                                     np.zeros((2, 0)))
    assert_allclose(batch.alpha, np.broadcast_to(fd.alpha, (2, 1)), rtol=1e-14, atol=1e-15)


# --------------------------------------------------------------------------------------
# strategies
# --------------------------------------------------------------------------------------

def _pos(lo: float, hi: float):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


@st.composite
def random_chains(draw, n_min: int = 1, n_max: int = 6):
    """A valid random chain: n links with lengths, COM ratios, masses, inertias in broad
    ranges, the COMs of about half the links off their joint lines (com_offset)."""
    n = draw(st.integers(n_min, n_max))
    links = []
    for i in range(n):
        length = draw(_pos(0.05, 1.0))
        mass = draw(_pos(0.05, 10.0))
        # inertia between a thin rod's tenth and twice a rod's: realistic, never degenerate
        rod = mass * length**2 / 12.0
        links.append({
            "name": f"link{i + 1}",
            "length": length,
            "com_ratio": draw(_pos(0.0, 1.0)),
            "mass": mass,
            "inertia": rod * draw(_pos(0.1, 2.0)),
            # the COM off the joint-to-joint line (com_offset) in about half the links
            "com_offset": draw(st.one_of(st.just(0.0), _pos(-0.3, 0.3).filter(
                lambda f: abs(f) >= 1e-12))) * length,
        })
    joints = [{"name": f"joint{i + 1}"} for i in range(n - 1)]
    return jumpbot.robot_from_dict({
        "name": f"random{n}", "gravity": draw(_pos(0.0, 20.0)), "links": links, "joints": joints,
    })


def robots(n_min: int = 1):
    builtins = st.sampled_from([r for r in BUILTINS.values() if r.n >= n_min])
    return st.one_of(builtins, random_chains(n_min=n_min))


@st.composite
def robot_states(draw, n_min: int = 1, speed: float = 5.0, torque: float = 1.0):
    """(robot, theta, omega, tau): angles in [-pi, pi], rates in [-speed, speed] rad/s,
    torques scaled to the robot's weight times its size so that every robot feels them."""
    robot = draw(robots(n_min))
    n = robot.n
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    theta = rng.uniform(-np.pi, np.pi, n)
    omega = rng.uniform(-speed, speed, n)
    scale = robot.total_mass * max(robot.gravity, 1.0) * float(np.sum(robot.lengths))
    tau = torque * scale * rng.uniform(-1.0, 1.0, n - 1)
    return robot, theta, omega, tau


def _flat_state(robot, theta, omega, pointing_back: bool):
    theta = theta.copy()
    omega = omega.copy()
    theta[..., 0] = np.pi if pointing_back else 0.0
    omega[..., 0] = 0.0
    return theta, omega


def _scale(a) -> float:
    return float(np.max(np.abs(a))) + 1e-300


# --------------------------------------------------------------------------------------
# mass matrices
# --------------------------------------------------------------------------------------

def _assert_spd(M: np.ndarray, floor: float) -> None:
    assert_allclose(M, np.swapaxes(M, -1, -2), rtol=0, atol=ALGEBRA * _scale(M))
    eig = np.linalg.eigvalsh(M)
    # M = diag(I) + (a Gram matrix), so its smallest eigenvalue is at least min(I)
    assert eig.min() >= floor * (1 - 1e-9) - ALGEBRA * _scale(M), (eig, floor)
    np.linalg.cholesky(M)


@settings(max_examples=30, deadline=None)
@given(robot_states())
def test_mass_matrices_symmetric_positive_definite(args):
    robot, theta, omega, _ = args
    _assert_spd(flight.mass_matrix(robot, theta), robot.inertias.min())
    _assert_spd(stance.mass_matrix(robot, theta), robot.inertias.min())
    if robot.n >= 2:
        th, _ = _flat_state(robot, theta, omega, pointing_back=False)
        _assert_spd(flat.mass_matrix(robot, th), robot.inertias[1:].min())
    # the paper's D_f (eq. 2) and D_s (eq. 9) in q_f / q_s
    q_s, _ = coordinates.to_stance_coordinates(robot, theta)
    q_f = np.concatenate([q_s, [0.3, -0.2]])
    D_f = generalized.flight_mass_matrix(robot, q_f)
    assert_allclose(D_f, D_f.T, rtol=0, atol=ALGEBRA * _scale(D_f))
    assert np.linalg.eigvalsh(D_f).min() > 0
    D_s = generalized.stance_mass_matrix(robot, q_s)
    assert_allclose(D_s, D_s.T, rtol=0, atol=ALGEBRA * _scale(D_s))
    assert np.linalg.eigvalsh(D_s).min() > 0


def _link_kinetic_energy(robot, theta, omega, foot_vel):
    """sum_i 1/2 m_i |v_i|^2 + 1/2 I_i omega_i^2 from the link COM velocities."""
    v = kinematics.link_com_velocities(robot, theta, omega, foot_vel=foot_vel)
    return 0.5 * np.sum(robot.masses * np.sum(v**2, axis=-1) + robot.inertias * omega**2, -1)


def _link_angular_momentum_com(robot, theta, omega, foot_vel):
    """sum_i m_i (r_i - r_cm) x (v_i - v_cm) + I_i omega_i, from the link COMs."""
    r = kinematics.link_com_positions(robot, theta)
    v = kinematics.link_com_velocities(robot, theta, omega, foot_vel=foot_vel)
    rc = np.einsum("i,...id->...d", robot.masses, r) / robot.total_mass
    vc = np.einsum("i,...id->...d", robot.masses, v) / robot.total_mass
    dr, dv = r - rc[..., None, :], v - vc[..., None, :]
    cross = dr[..., 0] * dv[..., 1] - dr[..., 1] * dv[..., 0]
    return np.sum(robot.masses * cross + robot.inertias * omega, axis=-1)


@settings(max_examples=30, deadline=None)
@given(robot_states(), st.tuples(_pos(-3, 3), _pos(-3, 3)))
def test_mass_matrices_give_the_link_kinetic_energy(args, com_vel):
    robot, theta, omega, _ = args
    com_vel = np.array(com_vel)
    foot_vel = kinematics.foot_velocity(robot, theta, omega, com_vel)
    T_links = _link_kinetic_energy(robot, theta, omega, foot_vel)
    assert_allclose(jumpbot.kinetic_energy(robot, theta, omega, com_vel), T_links,
                    rtol=ALGEBRA, atol=1e-300)
    # flight: m |v_cm|^2 / 2 + omega^T M omega / 2 (eq. 2)
    M = flight.mass_matrix(robot, theta)
    T_f = 0.5 * omega @ M @ omega + 0.5 * robot.total_mass * com_vel @ com_vel
    assert_allclose(T_f, T_links, rtol=ALGEBRA, atol=1e-300)
    # stance: the foot tip at rest, omega^T M_s omega / 2 (eq. 9)
    T_s = _link_kinetic_energy(robot, theta, omega, np.zeros(2))
    assert_allclose(0.5 * omega @ stance.mass_matrix(robot, theta) @ omega, T_s,
                    rtol=ALGEBRA, atol=1e-300)
    assert_allclose(stance.kinetic_energy(robot, theta, omega), T_s, rtol=ALGEBRA, atol=1e-300)
    assert_allclose(jumpbot.kinetic_energy(robot, theta, omega), T_s, rtol=ALGEBRA, atol=1e-300)
    # angular momentum about the COM (eq. 6) against the link-level definition
    L = _link_angular_momentum_com(robot, theta, omega, foot_vel)
    assert_allclose(jumpbot.angular_momentum_com(robot, theta, omega), L,
                    rtol=ALGEBRA, atol=ALGEBRA * _scale(M) * _scale(omega))


# --------------------------------------------------------------------------------------
# Coriolis matrices: dM/dt - 2C skew, C omega = h, h the Lagrangian bias
# --------------------------------------------------------------------------------------

def _dM_dt(mass_matrix, robot, theta, omega):
    return (mass_matrix(robot, theta + H * omega) - mass_matrix(robot, theta - H * omega)) / (2 * H)


def _lagrangian_bias(mass_matrix, robot, theta, omega):
    """dM/dt omega - 1/2 d(omega^T M omega)/d theta, both by central differences."""
    n = robot.n
    grad = np.empty(n)
    for j in range(n):
        e = np.zeros(n)
        e[j] = H
        grad[j] = (omega @ mass_matrix(robot, theta + e) @ omega
                   - omega @ mass_matrix(robot, theta - e) @ omega) / (2 * H)
    return _dM_dt(mass_matrix, robot, theta, omega) @ omega - 0.5 * grad


@pytest.mark.parametrize("module", [flight, stance], ids=["flight", "stance"])
@settings(max_examples=25, deadline=None)
@given(args=robot_states())
def test_dM_minus_2C_skew_symmetric(module, args):
    robot, theta, omega, _ = args
    M = module.mass_matrix(robot, theta)
    C = module.coriolis_matrix(robot, theta, omega)
    N = _dM_dt(module.mass_matrix, robot, theta, omega) - 2 * C
    scale = _scale(M) * _scale(omega)
    assert_allclose(N, -N.T, rtol=0, atol=FD * scale)
    # analytic dM/dt: d/dt [I_j delta_jk + K_jk cos(theta_j - theta_k)
    #                       + N_jk sin(theta_j - theta_k)]  (N: off-line COMs)
    K = robot.flight_inertia_coeffs if module is flight else robot.stance_inertia_coeffs
    Nk = robot.flight_skew_coeffs if module is flight else robot.stance_skew_coeffs
    d = theta[:, None] - theta[None, :]
    dM = (-K * np.sin(d) + Nk * np.cos(d)) * (omega[:, None] - omega[None, :])
    assert_allclose(dM - 2 * C, -(dM - 2 * C).T, rtol=0, atol=ALGEBRA * scale)
    h = module.velocity_terms(robot, theta, omega)
    assert_allclose(C @ omega, h, rtol=0, atol=ALGEBRA * scale * _scale(omega))
    assert_allclose(h, _lagrangian_bias(module.mass_matrix, robot, theta, omega),
                    rtol=0, atol=FD * scale * _scale(omega))


@settings(max_examples=25, deadline=None)
@given(robot_states())
def test_stance_gravity_is_the_potential_gradient(args):
    robot, theta, _, _ = args
    G = stance.gravity_torques(robot, theta)
    n = robot.n
    grad = np.empty(n)
    for j in range(n):
        e = np.zeros(n)
        e[j] = H
        grad[j] = (jumpbot.potential_energy(robot, theta + e)
                   - jumpbot.potential_energy(robot, theta - e)) / (2 * H)
    scale = robot.total_mass * robot.gravity * float(np.sum(robot.lengths)) + 1e-300
    assert_allclose(G, grad, rtol=0, atol=FD * scale)


# --------------------------------------------------------------------------------------
# conservation along integrated motions
# --------------------------------------------------------------------------------------

def _integrate(rhs, y0, t_end):
    sol = solve_ivp(rhs, (0.0, t_end), y0, method="DOP853", rtol=1e-10, atol=1e-12,
                    dense_output=False, t_eval=np.linspace(0.0, t_end, 9))
    assert sol.success, sol.message
    return sol


def _flight_rhs(robot, tau):
    n = robot.n

    def rhs(t, y):
        theta, omega, vel = y[:n], y[n:2 * n], y[2 * n + 2:]
        fd = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
        return np.concatenate([omega, fd.alpha, vel, fd.com_acc])

    return rhs


def _flight_energy(robot, y):
    n = robot.n
    theta, omega, pos, vel = y[:n], y[n:2 * n], y[2 * n:2 * n + 2], y[2 * n + 2:]
    return (jumpbot.kinetic_energy(robot, theta, omega, vel)
            + jumpbot.potential_energy(robot, theta, pos))


@settings(max_examples=15, deadline=None)
@given(robot_states(speed=4.0), st.tuples(_pos(-2, 2), _pos(-2, 2), _pos(0, 1), _pos(-2, 2)))
def test_zero_torque_flight_conserves_energy_momentum_and_parabola(args, com):
    robot, theta0, omega0, _ = args
    n = robot.n
    pos0, vel0 = np.array(com[:2]), np.array(com[2:])
    y0 = np.concatenate([theta0, omega0, pos0, vel0])
    t_end = 0.4
    sol = _integrate(_flight_rhs(robot, np.zeros(n - 1)), y0, t_end)
    E0 = _flight_energy(robot, y0)
    T_rot0 = 0.5 * omega0 @ flight.mass_matrix(robot, theta0) @ omega0
    # energy scale: rotational + translational kinetic + the potential swing over the run
    E_scale = (T_rot0 + 0.5 * robot.total_mass * vel0 @ vel0
               + robot.total_mass * robot.gravity * (1.0 + robot.gravity * t_end**2) + 1e-12)
    L0 = jumpbot.angular_momentum_com(robot, theta0, omega0)
    L_scale = np.sqrt(2 * T_rot0 * np.linalg.eigvalsh(flight.mass_matrix(robot, theta0)).max())
    g = np.array([0.0, -robot.gravity])
    for t, y in zip(sol.t, sol.y.T):
        theta, omega, pos, vel = y[:n], y[n:2 * n], y[2 * n:2 * n + 2], y[2 * n + 2:]
        assert_allclose(_flight_energy(robot, y), E0, rtol=0, atol=INTEGRATION * E_scale)
        assert_allclose(jumpbot.angular_momentum_com(robot, theta, omega), L0,
                        rtol=0, atol=INTEGRATION * L_scale + 1e-14)
        # the same momentum from the link velocities, with the foot's velocity from the COM's
        foot_vel = kinematics.foot_velocity(robot, theta, omega, vel)
        assert_allclose(_link_angular_momentum_com(robot, theta, omega, foot_vel), L0,
                        rtol=0, atol=INTEGRATION * L_scale + 1e-14)
        # the COM on the parabola r0 + v0 t + g t^2 / 2
        assert_allclose(pos, pos0 + vel0 * t + 0.5 * g * t**2, rtol=0, atol=1e-9)
        assert_allclose(vel, vel0 + g * t, rtol=0, atol=1e-9)
        # and the total linear momentum of the links is m v_cm
        v_links = kinematics.link_com_velocities(robot, theta, omega, foot_vel=foot_vel)
        assert_allclose(robot.masses @ v_links, robot.total_mass * vel, rtol=ALGEBRA,
                        atol=ALGEBRA * robot.total_mass * (1 + _scale(vel)))


def _stance_rhs(robot, tau):
    n = robot.n

    def rhs(t, y):
        fd = jumpbot.forward_dynamics(robot, "stance", y[:n], y[n:], tau)
        return np.concatenate([y[n:], fd.alpha])

    return rhs


def _stance_energy(robot, y):
    n = robot.n
    return jumpbot.kinetic_energy(robot, y[:n], y[n:]) + jumpbot.potential_energy(robot, y[:n])


@settings(max_examples=15, deadline=None)
@given(robot_states(speed=4.0))
def test_passive_pinned_stance_conserves_energy(args):
    robot, theta0, omega0, _ = args
    n = robot.n
    y0 = np.concatenate([theta0, omega0])
    t_end = 0.4
    sol = _integrate(_stance_rhs(robot, np.zeros(n - 1)), y0, t_end)
    E0 = _stance_energy(robot, y0)
    E_scale = (jumpbot.kinetic_energy(robot, theta0, omega0)
               + robot.total_mass * robot.gravity * float(np.sum(robot.lengths)) + 1e-12)
    for y in sol.y.T:
        assert_allclose(_stance_energy(robot, y), E0, rtol=0, atol=INTEGRATION * E_scale)
        # also with the foot-tip-at-rest energy evaluated through the stance module
        assert_allclose(stance.kinetic_energy(robot, y[:n], y[n:])
                        + stance.potential_energy(robot, y[:n]), E0,
                        rtol=0, atol=INTEGRATION * E_scale)


@pytest.mark.parametrize("phase", ["flight", "stance"])
@settings(max_examples=10, deadline=None)
@given(args=robot_states(n_min=2, speed=3.0, torque=0.2))
def test_constant_torques_do_work_tau_dot_dq(phase, args):
    """Work-energy theorem with constant joint torques: E(t) - E(0) = tau . (q(t) - q(0)).

    q = S theta are the joint angles; this pins the sign and the placement of S^T tau.
    """
    robot, theta0, omega0, tau = args
    n = robot.n
    if phase == "flight":
        y0 = np.concatenate([theta0, omega0, [0.0, 0.5], [0.3, 1.0]])
        sol = _integrate(_flight_rhs(robot, tau), y0, 0.3)
        energy = _flight_energy
    else:
        y0 = np.concatenate([theta0, omega0])
        sol = _integrate(_stance_rhs(robot, tau), y0, 0.3)
        energy = _stance_energy
    E0 = energy(robot, y0)
    S = robot.joint_selector
    work = np.array([tau @ (S @ (y[:n] - theta0)) for y in sol.y.T])
    # relative to the largest energy in play (light links can be spun up a lot)
    scale = (abs(E0) + np.abs(work).max() + float(np.abs(tau).sum()) * 2 * np.pi
             + robot.total_mass * robot.gravity * float(np.sum(robot.lengths)))
    for y, w in zip(sol.y.T, work):
        assert_allclose(energy(robot, y) - E0, w, rtol=0, atol=INTEGRATION * scale)


# --------------------------------------------------------------------------------------
# batch == single
# --------------------------------------------------------------------------------------

def _batch(rng, robot, shape, flat_foot=False):
    n = robot.n
    theta = rng.uniform(-np.pi, np.pi, shape + (n,))
    omega = rng.uniform(-3, 3, shape + (n,))
    tau = rng.uniform(-0.5, 0.5, shape + (n - 1,))
    if flat_foot:
        theta[..., 0] = rng.choice([0.0, np.pi], shape)
        omega[..., 0] = 0.0
    return theta, omega, tau


def _compare(batched, single_fn, shape, rtol=1e-12):
    for idx in np.ndindex(*shape):
        single = single_fn(idx)
        if single is None:
            assert batched is None
            continue
        assert_allclose(batched[idx], single, rtol=rtol, atol=rtol * (_scale(single) + 1e-30))


@pytest.mark.parametrize("shape", [(5,), (2, 3)], ids=["5", "2x3"])
@pytest.mark.parametrize("phase", ["flight", "stance", "flat"])
@settings(max_examples=15, deadline=None)
@given(robot=robots(n_min=1), seed=st.integers(0, 2**32 - 1))
def test_batch_forward_dynamics_equals_single(shape, phase, robot, seed):
    if phase == "flat" and robot.n < 2:
        return
    rng = np.random.default_rng(seed)
    theta, omega, tau = _batch(rng, robot, shape, flat_foot=phase == "flat")
    out = jumpbot.forward_dynamics(robot, phase, theta, omega, tau)
    assert out.alpha.shape == shape + (robot.n,)
    assert out.com_acc.shape == shape + (2,)

    def single(idx):
        return jumpbot.forward_dynamics(robot, phase, theta[idx], omega[idx], tau[idx])

    singles = {idx: single(idx) for idx in np.ndindex(*shape)}
    for field in ("alpha", "com_acc", "ground_force", "center_of_pressure", "ground_torque"):
        _compare(getattr(out, field), lambda idx: getattr(singles[idx], field), shape)
    # one torque vector broadcast against a batch of states
    out_b = jumpbot.forward_dynamics(robot, phase, theta, omega, tau[(0,) * len(shape)])
    for idx in np.ndindex(*shape):
        one = jumpbot.forward_dynamics(robot, phase, theta[idx], omega[idx],
                                       tau[(0,) * len(shape)])
        assert_allclose(out_b.alpha[idx], one.alpha, rtol=1e-12, atol=1e-12 * _scale(one.alpha))


@pytest.mark.parametrize("shape", [(5,), (2, 3)], ids=["5", "2x3"])
@settings(max_examples=15, deadline=None)
@given(robot=robots(n_min=2), seed=st.integers(0, 2**32 - 1))
def test_batch_matrices_and_energies_equal_single(shape, robot, seed):
    rng = np.random.default_rng(seed)
    theta, omega, _ = _batch(rng, robot, shape)
    com_pos = rng.uniform(-1, 1, shape + (2,))
    com_vel = rng.uniform(-1, 1, shape + (2,))
    th_flat, om_flat, _ = _batch(rng, robot, shape, flat_foot=True)
    cases = {
        "flight.mass_matrix": (flight.mass_matrix(robot, theta),
                               lambda i: flight.mass_matrix(robot, theta[i])),
        "stance.mass_matrix": (stance.mass_matrix(robot, theta),
                               lambda i: stance.mass_matrix(robot, theta[i])),
        "flat.mass_matrix": (flat.mass_matrix(robot, th_flat),
                             lambda i: flat.mass_matrix(robot, th_flat[i])),
        "flight.coriolis": (flight.coriolis_matrix(robot, theta, omega),
                            lambda i: flight.coriolis_matrix(robot, theta[i], omega[i])),
        "stance.coriolis": (stance.coriolis_matrix(robot, theta, omega),
                            lambda i: stance.coriolis_matrix(robot, theta[i], omega[i])),
        "kinetic_flight": (jumpbot.kinetic_energy(robot, theta, omega, com_vel),
                           lambda i: jumpbot.kinetic_energy(robot, theta[i], omega[i], com_vel[i])),
        "kinetic_stance": (jumpbot.kinetic_energy(robot, theta, omega),
                           lambda i: jumpbot.kinetic_energy(robot, theta[i], omega[i])),
        "potential_flight": (jumpbot.potential_energy(robot, theta, com_pos),
                             lambda i: jumpbot.potential_energy(robot, theta[i], com_pos[i])),
        "potential_stance": (jumpbot.potential_energy(robot, theta),
                             lambda i: jumpbot.potential_energy(robot, theta[i])),
        "angular_momentum": (jumpbot.angular_momentum_com(robot, theta, omega),
                             lambda i: jumpbot.angular_momentum_com(robot, theta[i], omega[i])),
        "D_s": (generalized.stance_mass_matrix(robot, theta),
                lambda i: generalized.stance_mass_matrix(robot, theta[i])),
    }
    for name, (batched, single_fn) in cases.items():
        assert np.shape(batched)[:len(shape)] == shape, name
        _compare(batched, single_fn, shape)


# --------------------------------------------------------------------------------------
# inverse dynamics inverts forward dynamics
# --------------------------------------------------------------------------------------

def _tol(robot, alpha):
    """Absolute tolerance on torques (N m) for a round trip: the size of the terms involved."""
    M = stance.mass_matrix(robot, np.zeros(robot.n))
    return ALGEBRA * (_scale(M) * (_scale(alpha) + 25.0)
                      + robot.total_mass * max(robot.gravity, 1.0) * float(np.sum(robot.lengths)))


@settings(max_examples=25, deadline=None)
@given(robot_states(n_min=1))
def test_inverse_inverts_forward_in_flight(args):
    robot, theta, omega, tau = args
    fd = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
    inv = jumpbot.inverse_dynamics(robot, "flight", theta, omega, fd.alpha)
    atol = _tol(robot, fd.alpha)
    assert_allclose(inv.tau, tau, rtol=0, atol=atol)
    assert_allclose(inv.base_torque, 0.0, rtol=0, atol=atol)
    assert_allclose(inv.base_force, 0.0, rtol=0, atol=ALGEBRA * robot.total_mass * 10)
    inv2 = jumpbot.inverse_dynamics(robot, "flight", theta, omega, fd.alpha, com_acc=fd.com_acc)
    assert_allclose(inv2.base_force, 0.0, rtol=0, atol=ALGEBRA * robot.total_mass * 10)


@settings(max_examples=25, deadline=None)
@given(robot_states(n_min=1), st.integers(0, 2**32 - 1))
def test_inverse_inverts_forward_in_stance(args, seed):
    robot, theta, omega, tau = args
    fd = jumpbot.forward_dynamics(robot, "stance", theta, omega, tau)
    inv = jumpbot.inverse_dynamics(robot, "stance", theta, omega, fd.alpha)
    atol = _tol(robot, fd.alpha)
    assert_allclose(inv.tau, tau, rtol=0, atol=atol)
    assert_allclose(inv.base_torque, 0.0, rtol=0, atol=atol)
    assert_allclose(inv.base_force, fd.ground_force, rtol=0,
                    atol=ALGEBRA * robot.total_mass * (robot.gravity + 100 * _scale(fd.com_acc)))
    # the other way round: any alpha, reached with the pivot torque the inverse asks for
    alpha = np.random.default_rng(seed).uniform(-20, 20, robot.n)
    inv = jumpbot.inverse_dynamics(robot, "stance", theta, omega, alpha)
    actuated = dataclasses.replace(robot, stance_pivot="actuated")
    fd2 = jumpbot.forward_dynamics(actuated, "stance", theta, omega,
                                   np.concatenate([[inv.base_torque], inv.tau]))
    assert_allclose(fd2.alpha, alpha, rtol=1e-9, atol=1e-9)
    assert_allclose(fd2.ground_torque, inv.base_torque, rtol=0, atol=0)
    assert_allclose(fd2.ground_force, inv.base_force, rtol=1e-9,
                    atol=1e-9 * robot.total_mass * (robot.gravity + 1))


@settings(max_examples=25, deadline=None)
@given(robot_states(n_min=2), st.booleans(), st.integers(0, 2**32 - 1))
def test_inverse_inverts_forward_flat(args, back, seed):
    robot, theta, omega, tau = args
    theta, omega = _flat_state(robot, theta, omega, back)
    fd = jumpbot.forward_dynamics(robot, "flat", theta, omega, tau)
    assert fd.alpha[0] == 0.0
    inv = jumpbot.inverse_dynamics(robot, "flat", theta, omega, fd.alpha)
    atol = _tol(robot, fd.alpha)
    assert_allclose(inv.tau, tau, rtol=0, atol=atol)
    assert_allclose(inv.base_torque, fd.ground_torque, rtol=0, atol=atol)
    assert_allclose(inv.base_force, fd.ground_force, rtol=0,
                    atol=ALGEBRA * robot.total_mass * (robot.gravity + 100 * _scale(fd.com_acc)))
    alpha = np.random.default_rng(seed).uniform(-20, 20, robot.n)
    inv = jumpbot.inverse_dynamics(robot, "flat", theta, omega, alpha)
    fd2 = jumpbot.forward_dynamics(robot, "flat", theta, omega, inv.tau)
    assert_allclose(fd2.alpha[1:], alpha[1:], rtol=1e-9, atol=1e-9)
    assert fd2.alpha[0] == 0.0


# --------------------------------------------------------------------------------------
# the paper's coordinates (eq. 2-5, 9-10) against the absolute-angle dynamics
# --------------------------------------------------------------------------------------

@settings(max_examples=25, deadline=None)
@given(robot_states(n_min=1), st.tuples(_pos(-2, 2), _pos(0, 2), _pos(-2, 2), _pos(-2, 2)))
def test_generalized_flight_agrees_with_absolute(args, com):
    robot, theta, omega, tau = args
    n = robot.n
    pos, vel = np.array(com[:2]), np.array(com[2:])
    # q_f = (q_b, q_n, x_cm, y_cm) built by hand (to_flight_coordinates is tested, and its
    # single-state bug shown, in test_kinematics.py)
    q_s, qd_s = coordinates.to_stance_coordinates(robot, theta, omega)
    q_f, qd_f = np.r_[q_s, pos], np.r_[qd_s, vel]
    D_f = generalized.flight_mass_matrix(robot, q_f)
    m = robot.total_mass
    # block diagonal, m I_2 in the COM block (eq. 2)
    assert_allclose(D_f[:n, n:], 0.0, rtol=0, atol=0)
    assert_allclose(D_f[n:, :n], 0.0, rtol=0, atol=0)
    assert_allclose(D_f[n:, n:], m * np.eye(2), rtol=1e-15, atol=0)
    # the kinetic energy in q_f is the coordinate-free one
    assert_allclose(0.5 * qd_f @ D_f @ qd_f, _link_kinetic_energy(
        robot, theta, omega, kinematics.foot_velocity(robot, theta, omega, vel)),
        rtol=ALGEBRA, atol=1e-300)
    # H_f qd_f is the Lagrangian bias in q_f
    def D_of(_, q):
        return generalized.flight_mass_matrix(robot, q)
    Hq = generalized.flight_coriolis(robot, q_f, qd_f)
    scale = _scale(D_f) * _scale(qd_f) ** 2
    assert_allclose(Hq, _lagrangian_bias_q(D_of, q_f, qd_f), rtol=0, atol=FD * scale)
    # G_f = (0, ..., 0, m g)
    G = generalized.flight_gravity(robot, q_f)
    assert_allclose(G, np.r_[np.zeros(n + 1), m * robot.gravity], rtol=1e-15, atol=0)
    # qdd_f mapped back: alpha = T qdd_s, r_cm'' = qdd_f[n:]
    qdd_f = generalized.flight_forward_dynamics(robot, q_f, qd_f, tau)
    fd = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau)
    T = coordinates.angle_map(n)
    assert_allclose(T @ qdd_f[:n], fd.alpha, rtol=1e-9, atol=1e-9 * (1 + _scale(fd.alpha)))
    assert_allclose(qdd_f[n:], fd.com_acc, rtol=1e-12, atol=1e-12)
    # D_f qdd_f + H_f qd_f + G_f = Gamma_f (eq. 5) with jumpbot's accelerations
    qdd_from_abs = np.r_[np.linalg.solve(T, fd.alpha), fd.com_acc]
    lhs = D_f @ qdd_from_abs + Hq + G
    Gamma = generalized.flight_generalized_forces(robot, tau)
    assert_allclose(Gamma, np.r_[tau, 0.0, 0.0, 0.0], rtol=0, atol=0)
    assert_allclose(lhs, Gamma, rtol=0, atol=_tol(robot, fd.alpha) * 10)


def _lagrangian_bias_q(D_of, q, qd):
    """dD/dt qd - 1/2 d(qd^T D qd)/dq in any coordinates, central differences."""
    k = q.shape[-1]
    dD = (D_of(None, q + H * qd) - D_of(None, q - H * qd)) / (2 * H)
    grad = np.empty(k)
    for j in range(k):
        e = np.zeros(k)
        e[j] = H
        grad[j] = (qd @ D_of(None, q + e) @ qd - qd @ D_of(None, q - e) @ qd) / (2 * H)
    return dD @ qd - 0.5 * grad


@settings(max_examples=25, deadline=None)
@given(robot_states(n_min=1), _pos(-0.5, 0.5))
def test_generalized_stance_agrees_with_absolute(args, tau_ground):
    robot, theta, omega, tau = args
    n = robot.n
    q_s, qd_s = coordinates.to_stance_coordinates(robot, theta, omega)
    D_s = generalized.stance_mass_matrix(robot, q_s)
    assert_allclose(0.5 * qd_s @ D_s @ qd_s, _link_kinetic_energy(robot, theta, omega, np.zeros(2)),
                    rtol=ALGEBRA, atol=1e-300)
    # D_s = M + m J_cm^T J_cm in q_s (eq. 9), with J_cm = d f_cm / d q_s by differences
    Jq = np.empty((2, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = H
        th_p, _ = coordinates.from_stance_coordinates(robot, q_s + e)
        th_m, _ = coordinates.from_stance_coordinates(robot, q_s - e)
        Jq[:, j] = (kinematics.com_position(robot, th_p) - kinematics.com_position(robot, th_m)) / (2 * H)
    T = coordinates.angle_map(n)
    M_q = T.T @ flight.mass_matrix(robot, theta) @ T
    assert_allclose(D_s, M_q + robot.total_mass * Jq.T @ Jq, rtol=0, atol=FD * _scale(D_s))

    def D_of(_, q):
        return generalized.stance_mass_matrix(robot, q)

    Hq = generalized.stance_coriolis(robot, q_s, qd_s)
    assert_allclose(Hq, _lagrangian_bias_q(D_of, q_s, qd_s), rtol=0,
                    atol=FD * _scale(D_s) * _scale(qd_s) ** 2)
    # G_s = d(m g y_cm)/d q_s
    G = generalized.stance_gravity(robot, q_s)
    grad = np.empty(n)
    for j in range(n):
        e = np.zeros(n)
        e[j] = H
        grad[j] = (jumpbot.potential_energy(robot, coordinates.from_stance_coordinates(robot, q_s + e)[0])
                   - jumpbot.potential_energy(robot, coordinates.from_stance_coordinates(robot, q_s - e)[0])
                   ) / (2 * H)
    assert_allclose(G, grad, rtol=0,
                    atol=FD * robot.total_mass * robot.gravity * float(np.sum(robot.lengths)) + 1e-300)
    # passive pivot: qdd_s mapped back equals the absolute-angle stance accelerations
    qdd_s = generalized.stance_forward_dynamics(robot, q_s, qd_s, tau)
    fd = jumpbot.forward_dynamics(robot, "stance", theta, omega, tau)
    assert_allclose(T @ qdd_s, fd.alpha, rtol=1e-9, atol=1e-9 * (1 + _scale(fd.alpha)))
    # an actuated pivot: the ground torque is the last entry of Gamma_s, the first of tau
    qdd_s = generalized.stance_forward_dynamics(robot, q_s, qd_s, tau, tau_ground=tau_ground)
    actuated = dataclasses.replace(robot, stance_pivot="actuated")
    fd = jumpbot.forward_dynamics(actuated, "stance", theta, omega, np.r_[tau_ground, tau])
    assert_allclose(T @ qdd_s, fd.alpha, rtol=1e-9, atol=1e-9 * (1 + _scale(fd.alpha)))
