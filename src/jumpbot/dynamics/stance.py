"""Pinned stance (paper.md Section 2.2, eq. 7-10): the foot tip fixed at the origin, no slip.

The chain turns about the foot tip; link 1 is free to rotate about it (a passive pivot)
unless the robot file says ``stance_pivot = "actuated"``, in which case the torque
arguments take n entries, the first acting from the ground on link 1.
``M_s(theta) alpha + h_s + G_s = S^T tau (+ e_1 tau_ground)``; the ground reaction force on
the robot is ``m (r_cm'' + g y)``.
"""

from __future__ import annotations

import numpy as np

from .._checks import as_vector, broadcast_batch
from ..errors import InputError
from ..kernels import chain as _kernels
from ..kernels.packs import packs
from ..kinematics import com_acceleration, com_position
from ..model import Robot
from . import terms as _terms

_empty = np.empty
_stance_into = _kernels.stance_into

__all__ = [
    "mass_matrix",
    "velocity_terms",
    "coriolis_matrix",
    "gravity_torques",
    "accelerations",
    "inverse_dynamics",
    "kinetic_energy",
    "potential_energy",
    "angular_momentum_foot",
]


def mass_matrix(robot: Robot, theta) -> np.ndarray:
    """Mass matrix about the foot tip, (..., n, n), kg m^2 (eq. 9's D_s in absolute angles)."""
    theta = as_vector("theta", theta, robot.n)
    return _terms.mass_matrix(*robot.chain_arrays("stance")[:2], theta)


def velocity_terms(robot: Robot, theta, omega) -> np.ndarray:
    """Centrifugal terms h_s, (..., n), N m (eq. 10's H_s qd_s)."""
    theta = as_vector("theta", theta, robot.n)
    omega = as_vector("omega", omega, robot.n)
    return _terms.velocity_terms(robot.chain_arrays("stance")[0], theta, omega)


def coriolis_matrix(robot: Robot, theta, omega) -> np.ndarray:
    """C_s with C_s omega = h_s and dM_s/dt - 2 C_s skew-symmetric, (..., n, n)."""
    theta = as_vector("theta", theta, robot.n)
    omega = as_vector("omega", omega, robot.n)
    return _terms.coriolis_matrix(robot.chain_arrays("stance")[0], theta, omega)


def gravity_torques(robot: Robot, theta) -> np.ndarray:
    """G_s = d(m g y_cm)/d theta = m g b_j cos(theta_j), (..., n), N m (eq. 10)."""
    theta = as_vector("theta", theta, robot.n)
    return _terms.gravity_torques(robot.chain_arrays("stance")[2], theta)


def split_torques(robot: Robot, tau) -> tuple[np.ndarray, np.ndarray]:
    """Joint torques (..., n-1) and the ground torque on link 1 (...,) from the stance ``tau``."""
    n = robot.n
    if robot.stance_pivot == "actuated":
        tau = as_vector("tau", tau, n)
        return tau[..., 1:], tau[..., 0]
    tau = as_vector("tau", tau, n - 1)
    return tau, np.zeros(tau.shape[:-1])


def accelerations(robot: Robot, theta, omega, tau, *, _lo: int = 0):
    """Forward dynamics in pinned stance.

    Parameters
    ----------
    theta, omega : (..., n) rad, rad/s
    tau : (..., n-1) N m (n entries with an actuated pivot, the ground torque first)

    Returns
    -------
    alpha : (..., n) rad/s^2
    com_acc : (..., 2) m/s^2
    ground_force : (..., 2) N, the force of the ground on the robot at the foot tip
    """
    alpha, com_acc, force, _ = solve_contact(robot, theta, omega, tau, lo=0)
    return alpha, com_acc, force


def solve_contact(robot: Robot, theta, omega, tau, lo: int):
    """(alpha, com_acc, ground_force, ground torque on link 1); ``lo`` = 1 locks link 1."""
    try:
        # single float64 state: one compiled call that checks sizes and finiteness itself
        # (theta.ndim first: a batch would cost numba ~50 us to refuse)
        if theta.ndim == 1:
            p = packs(robot)
            n = p.n
            out = _empty(n + 6)
            _stance_into(theta, omega, tau, p.stance_CS, lo, out)
            return out[:n], out[n:n + 2], out[n + 3:n + 5], out[n + 2]
    except (AttributeError, TypeError, ValueError):
        pass  # lists, other dtypes, bad values: the general path below checks and names them
    n = robot.n
    theta = as_vector("theta", theta, n)
    omega = as_vector("omega", omega, n)
    if lo == 1:
        tau_j = as_vector("tau", tau, n - 1)
        tau_g = np.zeros(tau_j.shape[:-1])
    else:
        tau_j, tau_g = split_torques(robot, tau)
    batch, (th, om, ta, tg) = broadcast_batch(theta=theta, omega=omega, tau=tau_j,
                                              tau_ground=tau_g[..., None])
    args = (*robot.chain_arrays("stance"), robot.barycentric_pairs, lo)
    if th.shape[0] == 1 and not batch:
        out = _kernels.stance_out(th[0], om[0], ta[0], float(tg[0, 0]), *args)[None]
    else:
        out = _kernels.stance_out_batch(th, om, ta, np.ascontiguousarray(tg[:, 0]), *args)
    if not np.isfinite(out).all():
        raise InputError("stance dynamics overflowed (a non-finite result): the state's "
                         "numbers are too large")
    out = out.reshape(batch + (n + 3,))
    alpha = out[..., :n]
    com_acc = out[..., n:n + 2]
    force = robot.total_mass * (com_acc + np.array([0.0, robot.gravity]))
    return alpha, com_acc, force, out[..., n + 2]


def inverse_dynamics(robot: Robot, theta, omega, alpha):
    """Torques that produce ``alpha`` in pinned stance.

    Returns
    -------
    tau : (..., n-1) N m, joint torques
    ground_torque : (...,) N m, the torque the ground must exert on link 1 (zero for a
        motion a passive pivot allows)
    ground_force : (..., 2) N, the force of the ground on the robot
    """
    theta = as_vector("theta", theta, robot.n)
    omega = as_vector("omega", omega, robot.n)
    alpha = as_vector("alpha", alpha, robot.n)
    _terms.batch_shape(theta=theta, omega=omega, alpha=alpha)
    K, I, gb = robot.chain_arrays("stance")
    Q = np.einsum("...jk,...k->...j", _terms.mass_matrix(K, I, theta), alpha)
    Q = Q + _terms.velocity_terms(K, theta, omega) + _terms.gravity_torques(gb, theta)
    tau, ground_torque = _terms.link_to_joint_torques(Q)
    acc = com_acceleration(robot, theta, omega, alpha)
    force = robot.total_mass * (acc + np.array([0.0, robot.gravity]))
    return tau, ground_torque, force


def kinetic_energy(robot: Robot, theta, omega) -> np.ndarray:
    """K_s = omega^T M_s omega / 2 (eq. 9), J, shape (...)."""
    omega = as_vector("omega", omega, robot.n)
    return 0.5 * np.einsum("...j,...jk,...k->...", omega, mass_matrix(robot, theta), omega)


def potential_energy(robot: Robot, theta) -> np.ndarray:
    """m g y_cm with the foot tip at the origin, J, shape (...)."""
    theta = as_vector("theta", theta, robot.n)
    return robot.total_mass * robot.gravity * com_position(robot, theta)[..., 1]


def angular_momentum_foot(robot: Robot, theta, omega) -> np.ndarray:
    """Angular momentum about the (fixed) foot tip, kg m^2/s, shape (...)."""
    omega = as_vector("omega", omega, robot.n)
    return np.einsum("...jk,...k->...", mass_matrix(robot, theta), omega)
