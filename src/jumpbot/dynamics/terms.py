"""Vectorised (NumPy) terms of the chain's equations of motion in absolute angles.

The same formulas as the compiled kernels in ``jumpbot/kernels/chain.py`` (see its docstring), for the
quantities that are matrices rather than accelerations: mass matrix, velocity terms,
Coriolis matrix, gravity torques. Batch axes lead: theta, omega are (..., n).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError


def batch_shape(**arrays: np.ndarray) -> tuple[int, ...]:
    """The broadcast of the arrays' leading (batch) axes, or an InputError naming the shapes."""
    try:
        return np.broadcast_shapes(*(a.shape[:-1] for a in arrays.values()))
    except ValueError:
        raise InputError("batch shapes do not match: "
                         + ", ".join(f"{k} {a.shape}" for k, a in arrays.items())
                         + " (the axes before the last must broadcast)") from None


def diff(theta: np.ndarray) -> np.ndarray:
    """theta_j - theta_k, (..., n, n)."""
    return theta[..., :, None] - theta[..., None, :]


def _split(K: np.ndarray, n: int):
    """(K, N or None) of the kernels' layout: K (n, n), or [K | N] (n, 2n) with off-line COMs."""
    return (K, None) if K.shape[-1] == n else (K[..., :n], K[..., n:])


def mass_matrix(K: np.ndarray, I: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """M_jk = I_j delta_jk + K_jk cos(theta_j - theta_k) [+ N_jk sin(theta_j - theta_k)],
    (..., n, n); K is (n, n) or [K | N] (n, 2n) (:meth:`jumpbot.Robot.chain_arrays`)."""
    K, N = _split(K, theta.shape[-1])
    d = diff(theta)
    M = K * np.cos(d) + np.diag(I)
    return M if N is None else M + N * np.sin(d)


def _velocity_coeffs(K: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """K_jk sin(theta_j - theta_k) [- N_jk cos(theta_j - theta_k)], (..., n, n)."""
    K, N = _split(K, theta.shape[-1])
    d = diff(theta)
    A = K * np.sin(d)
    return A if N is None else A - N * np.cos(d)


def velocity_terms(K: np.ndarray, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """h_j = sum_k (K_jk sin(theta_j - theta_k) - N_jk cos(theta_j - theta_k)) omega_k^2, (..., n)."""
    return np.einsum("...jk,...k->...j", _velocity_coeffs(K, theta), omega**2)


def coriolis_matrix(K: np.ndarray, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """C with C omega = h and dM/dt - 2C skew-symmetric:
    C_jk = (K_jk sin(theta_j - theta_k) - N_jk cos(theta_j - theta_k)) omega_k."""
    return _velocity_coeffs(K, theta) * omega[..., None, :]


def gravity_torques(gb: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """G_j = gb_j cos(theta_j) [- gs_j sin(theta_j)], (..., n); gb is (n,) or [gb | gs] (2n,)."""
    n = theta.shape[-1]
    if gb.shape[-1] == n:
        return gb * np.cos(theta)
    return gb[:n] * np.cos(theta) - gb[n:] * np.sin(theta)


def joint_to_link_torques(tau: np.ndarray, n: int) -> np.ndarray:
    """S^T tau: tau_i acts +1 on link i+1 and -1 on link i, (..., n-1) -> (..., n)."""
    Q = np.zeros(tau.shape[:-1] + (n,))
    Q[..., :-1] -= tau
    Q[..., 1:] += tau
    return Q


def link_to_joint_torques(Q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Invert S^T: the joint torques tau (..., n-1) and the residual torque on link 1 (...,).

    Rows 2..n of ``S^T tau + e_1 tau_1ext = Q`` read Q_j = tau_{j-1} - tau_j (tau_n = 0), so
    tau_i = sum_{k>i} Q_k; row 1 leaves ``tau_1ext = sum_k Q_k``, the external torque the
    motion needs on link 1 on top of the joints (zero when the joints alone produce it).
    """
    rev = np.cumsum(Q[..., ::-1], axis=-1)[..., ::-1]
    return rev[..., 1:], rev[..., 0]
