"""Flat-foot stance (paper.md Section 4's set-up): link 1 held along the ground.

The foot tip is at the origin and link 1 lies on the ground, theta_1 = 0 (foot pointing
+x) or pi (pointing -x), omega_1 = 0. What moves is the fixed-base chain of links 2..n
about the ankle, driven by the n-1 joint torques. The ground holds the foot with a force
and a torque; the torque, divided by the normal force, gives the centre of pressure.
"""

from __future__ import annotations

import numpy as np

from .._checks import as_vector
from ..errors import InputError
from ..kernels import chain as _kernels
from ..kernels.packs import packs
from ..model import Robot
from . import terms as _terms
from .stance import inverse_dynamics as stance_inverse
from .stance import solve_contact

__all__ = [
    "check_state",
    "mass_matrix",
    "velocity_terms",
    "gravity_torques",
    "accelerations",
    "inverse_dynamics",
]

_FOOT_TOL = _kernels.FOOT_TOL
_empty = np.empty
_stance_into = _kernels.stance_into


def check_state(robot: Robot, theta, omega) -> tuple[np.ndarray, np.ndarray]:
    """Validate a flat-foot state: n >= 2, theta_1 in {0, pi} (mod 2 pi), omega_1 = 0."""
    if robot.n < 2:
        raise InputError(f"robot {robot.name!r} has a single link: with the foot held flat "
                         "nothing is left to move (the flat phase needs n >= 2 links)")
    theta = as_vector("theta", theta, robot.n)
    omega = as_vector("omega", omega, robot.n)
    t1 = np.mod(theta[..., 0] + _FOOT_TOL, np.pi) - _FOOT_TOL
    if np.any(np.abs(t1) > _FOOT_TOL):
        bad = theta[..., 0].flat[int(np.argmax(np.abs(t1)))]
        raise InputError(f"theta[0] = {bad}: the flat phase needs the foot on the ground, "
                         "theta_1 = 0 or pi")
    if np.any(np.abs(omega[..., 0]) > _FOOT_TOL):
        bad = omega[..., 0].flat[int(np.argmax(np.abs(omega[..., 0])))]
        raise InputError(f"omega[0] = {bad}: the flat phase holds the foot still, omega_1 = 0")
    return theta, omega


def mass_matrix(robot: Robot, theta) -> np.ndarray:
    """Fixed-base mass matrix of links 2..n about the ankle, (..., n-1, n-1), kg m^2."""
    theta = as_vector("theta", theta, robot.n)
    K, I, _ = robot.chain_arrays("stance")
    n = robot.n
    K = K[1:, 1:] if K.shape[1] == n else np.hstack([K[1:, 1:n], K[1:, n + 1:]])
    return _terms.mass_matrix(K, I[1:], theta[..., 1:])


def velocity_terms(robot: Robot, theta, omega) -> np.ndarray:
    """Centrifugal terms of links 2..n, (..., n-1), N m."""
    theta, omega = check_state(robot, theta, omega)
    return _terms.velocity_terms(robot.chain_arrays("stance")[0], theta, omega)[..., 1:]


def gravity_torques(robot: Robot, theta) -> np.ndarray:
    """Gravity torques on links 2..n, (..., n-1), N m."""
    theta = as_vector("theta", theta, robot.n)
    return _terms.gravity_torques(robot.chain_arrays("stance")[2], theta)[..., 1:]


def accelerations(robot: Robot, theta, omega, tau):
    """Forward dynamics with the foot flat.

    Returns
    -------
    alpha : (..., n) rad/s^2 (alpha_1 = 0)
    com_acc : (..., 2) m/s^2
    ground_force : (..., 2) N, on the robot
    center_of_pressure : (...,) m, x of the centre of pressure measured from the foot tip
        along the ground (world x: the foot spans [0, l_1] for theta_1 = 0, [-l_1, 0] for
        pi); ``nan`` where the normal force is not positive (the foot would lift).
    ground_torque : (...,) N m, the torque of the ground on the foot about the foot tip
    """
    try:
        # single float64 state: one compiled call that checks sizes, finiteness and the
        # foot (anything else, or anything wrong, takes the checked path below)
        if theta.ndim == 1:
            p = packs(robot)
            n = p.n
            out = _empty(n + 6)
            _stance_into(theta, omega, tau, p.stance_CS, 1, out)
            return out[:n], out[n:n + 2], out[n + 3:n + 5], out[n + 5], out[n + 2]
    except (AttributeError, TypeError, ValueError):
        pass
    theta, omega = check_state(robot, theta, omega)
    alpha, com_acc, force, ground_torque = solve_contact(robot, theta, omega, tau, lo=1)
    fn = force[..., 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        cop = np.where(fn > 0, ground_torque / np.where(fn > 0, fn, 1.0), np.nan)
    return alpha, com_acc, force, cop, ground_torque


def inverse_dynamics(robot: Robot, theta, omega, alpha):
    """Joint torques that produce the accelerations ``alpha[..., 1:]`` of links 2..n.

    ``alpha[..., 0]`` is ignored (the foot is held). Returns ``tau`` (..., n-1) N m, the
    torque of the ground on the foot about the foot tip (...,) N m and the ground force
    on the robot (..., 2) N.
    """
    theta, omega = check_state(robot, theta, omega)
    alpha = as_vector("alpha", alpha, robot.n)
    _terms.batch_shape(theta=theta, omega=omega, alpha=alpha)
    alpha = alpha.copy()
    alpha[..., 0] = 0.0
    return stance_inverse(robot, theta, omega, alpha)
