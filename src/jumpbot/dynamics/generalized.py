"""The paper's matrices in its own coordinates: D_f, H_f, G_f (eq. 2-5), D_s, H_s, G_s (eq. 9-10).

These are linear changes of variables of the absolute-angle terms (theta = T q_s, see
:mod:`jumpbot.coordinates`): ``D = T^T M T``, ``H qd = T^T h``, ``G = T^T G_theta``, and the
joint torques enter as ``Gamma = (tau_1..tau_{n-1}, tau_ground)`` because ``T^T S^T = [I; 0]``.
"""

from __future__ import annotations

import numpy as np

from .._checks import as_vector
from ..coordinates import angle_map, from_flight_coordinates, from_stance_coordinates
from ..model import Robot
from . import flight, stance

__all__ = [
    "flight_mass_matrix",
    "flight_coriolis",
    "flight_gravity",
    "flight_generalized_forces",
    "flight_forward_dynamics",
    "stance_mass_matrix",
    "stance_coriolis",
    "stance_gravity",
    "stance_forward_dynamics",
    "foot_jacobian",
]


def _congruence(T: np.ndarray, M: np.ndarray) -> np.ndarray:
    return np.einsum("ji,...jk,kl->...il", T, M, T)


def flight_mass_matrix(robot: Robot, q_f) -> np.ndarray:
    """D_f(q_b) = blockdiag(M(q_b), m I_2), (..., n+2, n+2) (eq. 2)."""
    n = robot.n
    q_f = as_vector("q_f", q_f, n + 2)
    theta, _ = from_stance_coordinates(robot, q_f[..., :n])
    D = np.zeros(q_f.shape[:-1] + (n + 2, n + 2))
    D[..., :n, :n] = _congruence(angle_map(n), flight.mass_matrix(robot, theta))
    D[..., n, n] = D[..., n + 1, n + 1] = robot.total_mass
    return D


def flight_coriolis(robot: Robot, q_f, qd_f) -> np.ndarray:
    """H_f(q_b, qd_f) qd_f, (..., n+2): the Coriolis and centrifugal terms of eq. 5."""
    theta, omega, _, _ = from_flight_coordinates(robot, q_f, qd_f)
    h = flight.velocity_terms(robot, theta, omega) @ angle_map(robot.n)
    return np.concatenate([h, np.zeros(h.shape[:-1] + (2,))], axis=-1)


def flight_gravity(robot: Robot, q_f) -> np.ndarray:
    """G_f = (0, ..., 0, m g), (..., n+2) (eq. 3-5)."""
    q_f = as_vector("q_f", q_f, robot.n + 2)
    G = np.zeros(q_f.shape)
    G[..., -1] = robot.total_mass * robot.gravity
    return G


def flight_generalized_forces(robot: Robot, tau) -> np.ndarray:
    """Gamma_f = (tau_1..tau_{n-1}, 0, 0, 0), (..., n+2) (eq. 4)."""
    tau = as_vector("tau", tau, robot.n - 1)
    return np.concatenate([tau, np.zeros(tau.shape[:-1] + (3,))], axis=-1)


def flight_forward_dynamics(robot: Robot, q_f, qd_f, tau) -> np.ndarray:
    """qdd_f solving eq. 5, (..., n+2)."""
    D = flight_mass_matrix(robot, q_f)
    rhs = flight_generalized_forces(robot, tau) - flight_coriolis(robot, q_f, qd_f) \
        - flight_gravity(robot, q_f)
    return np.linalg.solve(D, rhs[..., None])[..., 0]


def stance_mass_matrix(robot: Robot, q_s) -> np.ndarray:
    """D_s(q_b) = M + m J_cm^T J_cm in q_s, (..., n, n) (eq. 9)."""
    theta, _ = from_stance_coordinates(robot, q_s)
    return _congruence(angle_map(robot.n), stance.mass_matrix(robot, theta))


def stance_coriolis(robot: Robot, q_s, qd_s) -> np.ndarray:
    """H_s(q_b, qd_s) qd_s, (..., n) (eq. 10)."""
    theta, omega = from_stance_coordinates(robot, q_s, qd_s)
    return stance.velocity_terms(robot, theta, omega) @ angle_map(robot.n)


def stance_gravity(robot: Robot, q_s) -> np.ndarray:
    """G_s = d(m g y_cm)/d q_s, (..., n) (eq. 10)."""
    theta, _ = from_stance_coordinates(robot, q_s)
    return stance.gravity_torques(robot, theta) @ angle_map(robot.n)


def stance_forward_dynamics(robot: Robot, q_s, qd_s, tau, tau_ground=0.0) -> np.ndarray:
    """qdd_s solving eq. 10 with Gamma_s = (tau_1..tau_{n-1}, tau_ground), (..., n)."""
    tau = as_vector("tau", tau, robot.n - 1)
    Gamma = np.concatenate([tau, np.broadcast_to(np.asarray(tau_ground, float),
                                                 tau.shape[:-1])[..., None]], axis=-1)
    rhs = Gamma - stance_coriolis(robot, q_s, qd_s) - stance_gravity(robot, q_s)
    return np.linalg.solve(stance_mass_matrix(robot, q_s), rhs[..., None])[..., 0]


def foot_jacobian(robot: Robot, q_f) -> np.ndarray:
    """J of eq. 12: d(foot tip)/d q_f, (..., 2, n+2); ``v_foot = J @ qd_f``."""
    from ..kinematics import com_jacobian

    n = robot.n
    q_f = as_vector("q_f", q_f, n + 2)
    theta, _ = from_stance_coordinates(robot, q_f[..., :n])
    Jc = com_jacobian(robot, theta) @ angle_map(n)
    eye = np.broadcast_to(np.eye(2), Jc.shape[:-1] + (2,))
    return np.concatenate([-Jc, eye], axis=-1)
