"""Flight phase (paper.md Section 2.1, eq. 1-6): the free chain under gravity, in absolute angles.

State: link angles ``theta`` (..., n) rad, rates ``omega`` (..., n) rad/s, COM position and
velocity (..., 2) m, m/s. Rotation and translation decouple (eq. 2): the COM falls freely
(r_cm'' = (0, -g)) and ``M(theta) alpha + h(theta, omega) = S^T tau``, with M the rotational
block of D_f about the COM. For the paper's q_f coordinates see :mod:`jumpbot.dynamics.generalized`.
"""

from __future__ import annotations

import numpy as np

from .._checks import as_vector, broadcast_batch
from ..errors import InputError
from ..kernels import chain as _kernels
from ..kernels.packs import packs
from ..model import Robot
from . import terms as _terms

_empty = np.empty
_flight_into = _kernels.flight_alpha_into

__all__ = [
    "mass_matrix",
    "velocity_terms",
    "coriolis_matrix",
    "accelerations",
    "inverse_dynamics",
    "kinetic_energy",
    "potential_energy",
    "angular_momentum_com",
]


def mass_matrix(robot: Robot, theta) -> np.ndarray:
    """Rotational mass matrix about the COM, (..., n, n), kg m^2 (eq. 2's M in absolute angles)."""
    theta = as_vector("theta", theta, robot.n)
    return _terms.mass_matrix(*robot.chain_arrays("flight")[:2], theta)


def velocity_terms(robot: Robot, theta, omega) -> np.ndarray:
    """Centrifugal terms h(theta, omega), (..., n), N m (eq. 5's H_f qd_f)."""
    theta = as_vector("theta", theta, robot.n)
    omega = as_vector("omega", omega, robot.n)
    return _terms.velocity_terms(robot.chain_arrays("flight")[0], theta, omega)


def coriolis_matrix(robot: Robot, theta, omega) -> np.ndarray:
    """C(theta, omega) with C omega = h and dM/dt - 2C skew-symmetric, (..., n, n)."""
    theta = as_vector("theta", theta, robot.n)
    omega = as_vector("omega", omega, robot.n)
    return _terms.coriolis_matrix(robot.chain_arrays("flight")[0], theta, omega)


def accelerations(robot: Robot, theta, omega, tau) -> tuple[np.ndarray, np.ndarray]:
    """Forward dynamics in flight: absolute angular accelerations and COM acceleration.

    Parameters
    ----------
    theta, omega : (..., n) rad, rad/s
    tau : (..., n-1) N m, joint torques

    Returns
    -------
    alpha : (..., n) rad/s^2
    com_acc : (..., 2) m/s^2, always (0, -g)
    """
    try:
        # single float64 state: one compiled call that also checks sizes and finiteness
        # (theta.ndim first: a batch would cost numba ~50 us to refuse)
        if theta.ndim == 1:
            p = packs(robot)
            out = _empty(p.n)
            _flight_into(theta, omega, tau, p.flight_KI, out)
            return out, robot.free_fall_acceleration
    except (AttributeError, TypeError, ValueError):
        pass  # lists, other dtypes, bad values: the general path below checks and names them
    n = robot.n
    theta = as_vector("theta", theta, n)
    omega = as_vector("omega", omega, n)
    tau = as_vector("tau", tau, n - 1)
    batch, (th, om, ta) = broadcast_batch(theta=theta, omega=omega, tau=tau)
    alpha = _kernels.flight_alpha_batch(th, om, ta, *robot.chain_arrays("flight")[:2])
    if not np.isfinite(alpha).all():
        raise InputError("flight dynamics overflowed (a non-finite result): the state's numbers "
                         "are too large")
    com_acc = np.broadcast_to(np.array([0.0, -robot.gravity]), batch + (2,)).copy()
    return alpha.reshape(batch + (n,)), com_acc


def inverse_dynamics(robot: Robot, theta, omega, alpha, com_acc=None):
    """Torques that produce ``alpha`` in flight.

    Returns
    -------
    tau : (..., n-1) N m, joint torques
    residual_torque : (...,) N m, external torque still needed about the COM (zero when
        ``alpha`` is reachable in flight: the angular momentum about the COM is conserved)
    residual_force : (..., 2) N, external force still needed, ``m (com_acc + g y)``
        (zero for free fall); ``com_acc`` defaults to free fall.
    """
    theta = as_vector("theta", theta, robot.n)
    omega = as_vector("omega", omega, robot.n)
    alpha = as_vector("alpha", alpha, robot.n)
    if com_acc is None:
        _terms.batch_shape(theta=theta, omega=omega, alpha=alpha)
    else:
        com_acc = as_vector("com_acc", com_acc, 2)
        _terms.batch_shape(theta=theta, omega=omega, alpha=alpha, com_acc=com_acc)
    K, I, _ = robot.chain_arrays("flight")
    Q = np.einsum("...jk,...k->...j", _terms.mass_matrix(K, I, theta), alpha)
    Q = Q + _terms.velocity_terms(K, theta, omega)
    tau, residual = _terms.link_to_joint_torques(Q)
    a = np.array([0.0, -robot.gravity]) if com_acc is None else com_acc
    force = robot.total_mass * (a + np.array([0.0, robot.gravity]))
    force = np.broadcast_to(force, np.broadcast_shapes(residual.shape, force.shape[:-1])
                            + (2,)).copy()
    return tau, residual, force


def kinetic_energy(robot: Robot, theta, omega, com_vel) -> np.ndarray:
    """K_f = m |v_cm|^2 / 2 + omega^T M omega / 2 (eq. 2), J, shape (...)."""
    v = as_vector("com_vel", com_vel, 2)
    omega = as_vector("omega", omega, robot.n)
    M = mass_matrix(robot, theta)
    rot = 0.5 * np.einsum("...j,...jk,...k->...", omega, M, omega)
    return rot + 0.5 * robot.total_mass * np.sum(v**2, axis=-1)


def potential_energy(robot: Robot, com_pos) -> np.ndarray:
    """P_f = m g y_cm (eq. 3), J, shape (...)."""
    r = as_vector("com_pos", com_pos, 2)
    return robot.total_mass * robot.gravity * r[..., 1]


def angular_momentum_com(robot: Robot, theta, omega) -> np.ndarray:
    """Angular momentum about the whole-body COM (eq. 6's M_cm), kg m^2/s, shape (...).

    ``sum_j (M omega)_j``: the derivative of K_f with respect to the orientation rate.
    """
    omega = as_vector("omega", omega, robot.n)
    return np.einsum("...jk,...k->...", mass_matrix(robot, theta), omega)
