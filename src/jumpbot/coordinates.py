"""The paper's generalized coordinates and the absolute description, and the maps between them.

Absolute description (used by every kernel): link angles ``theta`` (n,), counter-clockwise
from +x; rates ``omega`` (n,); COM position ``com_pos`` and velocity ``com_vel`` (2,).

The paper's coordinates (../shared/spec/reading-notes.md, "Coordinates"):

* joint angles ``q_b = (q_1..q_{n-1})``, ``q_i = theta_{i+1} - theta_i``;
* ``q_n`` = the absolute orientation of **link 1 (the foot)**: ``q_n = theta_1``;
* flight: ``q_f = (q_b, q_n, x_cm, y_cm)`` (n+2 entries);
* stance: ``q_s = (q_b, q_n)`` (n entries), the foot tip at the origin.

So ``theta = T @ q_s`` with ``theta_i = q_n + sum_{k<i} q_k`` (:func:`angle_map`).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ._checks import as_vector
from .model import Robot

__all__ = [
    "angle_map",
    "to_flight_coordinates",
    "from_flight_coordinates",
    "to_stance_coordinates",
    "from_stance_coordinates",
]


@lru_cache(maxsize=64)
def _T(n: int) -> np.ndarray:
    T = np.zeros((n, n))
    for i in range(n):
        T[i, :i] = 1.0
        T[i, n - 1] = 1.0
    T.setflags(write=False)
    return T


def angle_map(n: int) -> np.ndarray:
    """T (n, n) with ``theta = T @ q_s``, q_s = (q_1..q_{n-1}, q_n); constant, invertible."""
    return _T(n)


def to_stance_coordinates(robot: Robot, theta, omega=None):
    """(q_s, qd_s) from (theta, omega); ``qd_s`` is None when ``omega`` is None."""
    theta = as_vector("theta", theta, robot.n)
    q = np.concatenate([np.diff(theta, axis=-1), theta[..., :1]], axis=-1)
    if omega is None:
        return q, None
    omega = as_vector("omega", omega, robot.n)
    return q, np.concatenate([np.diff(omega, axis=-1), omega[..., :1]], axis=-1)


def from_stance_coordinates(robot: Robot, q_s, qd_s=None):
    """(theta, omega) from (q_s, qd_s); ``omega`` is None when ``qd_s`` is None."""
    T = angle_map(robot.n)
    theta = as_vector("q_s", q_s, robot.n) @ T.T
    if qd_s is None:
        return theta, None
    return theta, as_vector("qd_s", qd_s, robot.n) @ T.T


def to_flight_coordinates(robot: Robot, theta, omega, com_pos, com_vel):
    """(q_f, qd_f), each (..., n+2) [rad, .., rad, m, m], from the absolute description."""
    q_s, qd_s = to_stance_coordinates(robot, theta, omega)
    r = as_vector("com_pos", com_pos, 2)
    v = as_vector("com_vel", com_vel, 2)
    batch = np.broadcast_shapes(q_s.shape[:-1], qd_s.shape[:-1], r.shape[:-1], v.shape[:-1])

    def lead(a):  # broadcast the leading (batch) axes only
        return np.broadcast_to(a, batch + a.shape[-1:])

    q_f = np.concatenate([lead(q_s), lead(r)], axis=-1)
    qd_f = np.concatenate([lead(qd_s), lead(v)], axis=-1)
    return q_f, qd_f


def from_flight_coordinates(robot: Robot, q_f, qd_f):
    """(theta, omega, com_pos, com_vel) from (q_f, qd_f)."""
    n = robot.n
    q_f = as_vector("q_f", q_f, n + 2)
    qd_f = as_vector("qd_f", qd_f, n + 2)
    theta, omega = from_stance_coordinates(robot, q_f[..., :n], qd_f[..., :n])
    return theta, omega, q_f[..., n:], qd_f[..., n:]
