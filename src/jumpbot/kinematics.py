"""Positions, velocities and Jacobians of the chain's points, in absolute link angles.

Every function takes a batch of states (leading axes) as readily as one state.
Shapes: ``theta``, ``omega`` are (..., n) in rad and rad/s; points are (..., 2) in m;
the base of the chain is given either by the foot tip position (stance, default the
origin) or, in flight, by the whole-body COM (see :func:`foot_from_com`).
"""

from __future__ import annotations

import numpy as np

from ._checks import as_vector
from .model import Robot

__all__ = [
    "joint_positions",
    "link_com_positions",
    "com_position",
    "foot_from_com",
    "com_velocity",
    "foot_velocity",
    "link_com_velocities",
    "com_jacobian",
    "com_acceleration",
    "foot_jacobian",
]


def _u(theta: np.ndarray) -> np.ndarray:
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


def _du(theta: np.ndarray) -> np.ndarray:
    return np.stack([-np.sin(theta), np.cos(theta)], axis=-1)


def _point(name: str, value: object | None) -> np.ndarray:
    return np.zeros(2) if value is None else as_vector(name, value, 2)


def joint_positions(robot: Robot, theta, foot=None) -> np.ndarray:
    """The n+1 chain points P_1 (foot tip), P_2 (joint 1), ..., P_{n+1} (top end), (..., n+1, 2)."""
    theta = as_vector("theta", theta, robot.n)
    steps = robot.lengths[:, None] * _u(theta)  # (..., n, 2)
    pts = np.cumsum(steps, axis=-2)
    pts = np.concatenate([np.zeros_like(pts[..., :1, :]), pts], axis=-2)
    return pts + _point("foot", foot)[..., None, :]


def _perp(robot: Robot, theta: np.ndarray, x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """x + w_j u'(theta_j) per link (the off-line COM part), or x itself without com_offset."""
    return x + w[:, None] * _du(theta) if robot.has_com_offset else x


def _com_arms(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """b_j u(theta_j) + b'_j u'(theta_j), (..., n, 2): link j's share of the COM offset."""
    return _perp(robot, theta, robot.barycentric_offsets[:, None] * _u(theta),
                 robot.barycentric_perpendicular_offsets)


def _com_offset(robot: Robot, theta: np.ndarray) -> np.ndarray:
    """sum_j b_j u(theta_j) + b'_j u'(theta_j), (..., 2): the COM from the foot tip."""
    x = np.einsum("j,...jd->...d", robot.barycentric_offsets, _u(theta))
    if robot.has_com_offset:
        x = x + np.einsum("j,...jd->...d", robot.barycentric_perpendicular_offsets, _du(theta))
    return x


def link_com_positions(robot: Robot, theta, foot=None) -> np.ndarray:
    """Each link's COM, (..., n, 2): ``P_1 + sum_j c_ij u(theta_j) + e_i u'(theta_i)``."""
    theta = as_vector("theta", theta, robot.n)
    x = np.einsum("ij,...jd->...id", robot.com_offsets, _u(theta))
    return _perp(robot, theta, x, robot.perpendicular_offsets) + _point("foot", foot)[..., None, :]


def com_position(robot: Robot, theta, foot=None) -> np.ndarray:
    """The whole-body COM r_cm, (..., 2): ``P_1 + sum_j b_j u(theta_j) + b'_j u'(theta_j)``
    (eq. 7 as f_cm)."""
    theta = as_vector("theta", theta, robot.n)
    return _com_offset(robot, theta) + _point("foot", foot)


def foot_from_com(robot: Robot, theta, com) -> np.ndarray:
    """The foot tip P_1 given the COM position (flight), (..., 2)."""
    theta = as_vector("theta", theta, robot.n)
    return as_vector("com", com, 2) - _com_offset(robot, theta)


def com_jacobian(robot: Robot, theta) -> np.ndarray:
    """d r_cm / d theta with the foot tip fixed, (..., 2, n): columns b_j u'(theta_j) -
    b'_j u(theta_j) (J_cm of eq. 8)."""
    theta = as_vector("theta", theta, robot.n)
    J = robot.barycentric_offsets[:, None] * _du(theta)
    if robot.has_com_offset:
        J = J - robot.barycentric_perpendicular_offsets[:, None] * _u(theta)
    return np.swapaxes(J, -1, -2)


def com_acceleration(robot: Robot, theta, omega, alpha, foot_acc=None) -> np.ndarray:
    """COM acceleration, (..., 2), for a foot tip accelerating at ``foot_acc`` (default at
    rest): ``J_cm alpha - sum_j omega_j^2 (b_j u(theta_j) + b'_j u'(theta_j))``."""
    theta = as_vector("theta", theta, robot.n)
    omega = as_vector("omega", omega, robot.n)
    alpha = as_vector("alpha", alpha, robot.n)
    a = np.einsum("...dj,...j->...d", com_jacobian(robot, theta), alpha)
    a = a - np.einsum("...jd,...j->...d", _com_arms(robot, theta), omega**2)
    return a + _point("foot_acc", foot_acc)


def com_velocity(robot: Robot, theta, omega, foot_vel=None) -> np.ndarray:
    """COM velocity, (..., 2), for a foot tip moving at ``foot_vel`` (default at rest)."""
    omega = as_vector("omega", omega, robot.n)
    return np.einsum("...dj,...j->...d", com_jacobian(robot, theta), omega) + _point("foot_vel", foot_vel)


def foot_velocity(robot: Robot, theta, omega, com_vel) -> np.ndarray:
    """Foot-tip velocity in flight from the COM velocity, (..., 2): ``v_cm - J_cm omega``."""
    omega = as_vector("omega", omega, robot.n)
    return as_vector("com_vel", com_vel, 2) - np.einsum(
        "...dj,...j->...d", com_jacobian(robot, theta), omega)


def link_com_velocities(robot: Robot, theta, omega, foot_vel=None) -> np.ndarray:
    """Each link's COM velocity, (..., n, 2), for a foot tip moving at ``foot_vel``."""
    theta = as_vector("theta", theta, robot.n)
    omega = as_vector("omega", omega, robot.n)
    v = np.einsum("ij,...jd,...j->...id", robot.com_offsets, _du(theta), omega)
    if robot.has_com_offset:  # d/dt e_i u'(theta_i) = -e_i omega_i u(theta_i)
        v = v - (robot.perpendicular_offsets * omega)[..., None] * _u(theta)
    return v + _point("foot_vel", foot_vel)[..., None, :]


def foot_jacobian(robot: Robot, theta) -> np.ndarray:
    """Foot-tip Jacobian in the flight coordinates x = (x_cm, y_cm, theta_1..theta_n), (..., 2, n+2).

    ``v_foot = J @ (v_cm, omega)`` with ``J = [I_2, -J_cm]`` (the paper's J of eq. 12 in
    absolute angles; :mod:`jumpbot.coordinates` maps it to q_f).
    """
    Jc = com_jacobian(robot, theta)
    eye = np.broadcast_to(np.eye(2), Jc.shape[:-1] + (2,))
    return np.concatenate([eye, -Jc], axis=-1)
