"""The free flight of the chain as a compiled system for :mod:`.dopri` (eq. 5).

Constant joint torques.

State y = (s, com_pos, sd, com_vel) with s = (theta_1, q_1..q_{n-1}) (jumpbot.state's
FlightState layout); guard 0 is the foot tip's height (the touchdown guard).
Parameters (GENERIC): p = (g, K (n*w), I (n), b (w), tau (n-1)), ip = (n, w); built by
:func:`params`. w = n, or w = 2n with off-line COMs: K = [K | N] and b = [b | b']
(:meth:`jumpbot.Robot.chain_arrays`, :attr:`jumpbot.Robot.barycentric_pairs`).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from . import dopri
from .chain import chain_terms, cholesky_solve

_SIG, _GUARD_SIG, _RESET_SIG = dopri.system_signatures(dopri.GENERIC)
_JIT = dict(cache=True, fastmath=False, error_model="numpy")


def params(robot, tau=None) -> tuple[np.ndarray, np.ndarray]:
    """The (p, ip) of ``robot`` for this system, with constant joint torques ``tau`` (N m)."""
    tau = np.zeros(robot.n - 1) if tau is None else np.asarray(tau, dtype=float)
    K, I, _ = robot.chain_arrays("flight")
    p = np.concatenate([[robot.gravity], K.ravel(), I, robot.barycentric_pairs, tau])
    return np.ascontiguousarray(p), np.array([robot.n, K.shape[1]], dtype=np.int64)


@nb.njit(_SIG, **_JIT)
def rhs(t, y, dy, P):
    p, ip = P
    n = ip[0]
    w = ip[1]
    K = p[1:1 + n * w].reshape((n, w))
    I = p[1 + n * w:1 + n * w + n]
    theta = np.empty(n)
    omega = np.empty(n)
    theta[0] = y[0]
    omega[0] = y[n + 2]
    for i in range(1, n):
        theta[i] = theta[i - 1] + y[i]
        omega[i] = omega[i - 1] + y[n + 2 + i]
    M = np.empty((n, n))
    r = np.empty(n)
    tau = p[1 + n * w + n + w:1 + n * w + 2 * n + w - 1]
    chain_terms(theta, omega, tau, 0.0, K, I, np.zeros(n), 0, M, r)
    cholesky_solve(M, r, 0)                     # absolute accelerations alpha (eq. 5)
    o = n + 2
    for i in range(n + 2):
        dy[i] = y[o + i]                        # positions' rates
    dy[o] = r[0]
    for i in range(1, n):
        dy[o + i] = r[i] - r[i - 1]             # joint accelerations
    dy[o + n] = 0.0
    dy[o + n + 1] = -p[0]                       # the COM falls freely


@nb.njit(_GUARD_SIG, **_JIT)
def guard(t, y, g, P, f):
    """g[0] = the foot tip's height: y_cm - sum_j (b_j sin(theta_j) + b'_j cos(theta_j))."""
    p, ip = P
    n = ip[0]
    w = ip[1]
    b = p[1 + n * w + n:1 + n * w + n + w]
    th = 0.0
    yf = y[n + 1]
    for j in range(n):
        th = th + y[j] if j > 0 else y[0]
        yf -= b[j] * np.sin(th)
        if w > n:
            yf -= b[n + j] * np.cos(th)
    g[0] = yf


@nb.njit(_RESET_SIG, **_JIT)
def stop(t, y, i, P, f):
    """Every event ends the run."""
    return 1


@nb.njit(_RESET_SIG, **_JIT)
def go_on(t, y, i, P, f):
    """An event is recorded and the run goes on (the chain passes through the ground)."""
    return 0
