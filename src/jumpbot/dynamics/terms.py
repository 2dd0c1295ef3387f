"""Vectorised terms of the chain's equations of motion in absolute angles.

The mass matrix, velocity terms, Coriolis matrix and gravity torques, for a batch of
states (batch axes lead: theta, omega are (..., n)). Nothing here restates the formulas:
:func:`_chain_terms` runs the compiled kernels' one definition of the chain terms
(:func:`jumpbot.kernels.chain.chain_terms_core`, paper eq. 2, 5, 9, 10) over the batch
(:func:`jumpbot.kernels.chain.chain_terms_batch`).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..kernels.chain import chain_terms_batch


def batch_shape(**arrays: np.ndarray) -> tuple[int, ...]:
    """The broadcast of the arrays' leading (batch) axes, or an InputError naming the shapes."""
    try:
        return np.broadcast_shapes(*(a.shape[:-1] for a in arrays.values()))
    except ValueError:
        raise InputError("batch shapes do not match: "
                         + ", ".join(f"{k} {a.shape}" for k, a in arrays.items())
                         + " (the axes before the last must broadcast)") from None


def _chain_terms(K, I, gb, theta, omega):
    """M (..., n, n) and r = -h - G (..., n) of :func:`jumpbot.kernels.chain.chain_terms_core`
    (no torques), for theta and omega (..., n) that broadcast. K is (n, n) or [K | N]
    (n, 2n) and gb (n,) or [gb | gs] (2n,) (:meth:`jumpbot.Robot.chain_arrays`)."""
    th, om = np.asarray(theta, float), np.asarray(omega, float)
    if th.shape != om.shape:
        th, om = np.broadcast_arrays(th, om)
    n = th.shape[-1]
    shape = th.shape[:-1]
    # (B, n) C-contiguous float64 throughout: one compiled specialisation
    th = np.ascontiguousarray(th).reshape(-1, n)
    om = np.ascontiguousarray(om).reshape(-1, n)
    M, r = np.empty((th.shape[0], n, n)), np.empty((th.shape[0], n))
    chain_terms_batch(th, om, np.ascontiguousarray(K, float), np.ascontiguousarray(I, float),
                      np.ascontiguousarray(gb, float), M, r)
    return M.reshape(shape + (n, n)), r.reshape(shape + (n,))


def mass_matrix(K: np.ndarray, I: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """M_jk = I_j delta_jk + K_jk cos(theta_j - theta_k) [+ N_jk sin(theta_j - theta_k)],
    (..., n, n); K is (n, n) or [K | N] (n, 2n) (:meth:`jumpbot.Robot.chain_arrays`)."""
    n = theta.shape[-1]
    return _chain_terms(K, I, np.zeros(n), theta, np.zeros(n))[0]


def velocity_terms(K: np.ndarray, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """h_j = sum_k (K_jk sin(theta_j - theta_k) - N_jk cos(theta_j - theta_k)) omega_k^2, (..., n)."""
    n = theta.shape[-1]
    return -_chain_terms(K, np.zeros(n), np.zeros(n), theta, omega)[1]


def coriolis_matrix(K: np.ndarray, theta: np.ndarray, omega: np.ndarray) -> np.ndarray:
    """C with C omega = h and dM/dt - 2C skew-symmetric:
    C_jk = (K_jk sin(theta_j - theta_k) - N_jk cos(theta_j - theta_k)) omega_k; column k of
    the coefficients is h at the unit rate e_k."""
    theta = np.asarray(theta, float)
    n = theta.shape[-1]
    # h at the n unit rates at once: a trailing axis of n copies of each state
    th = np.repeat(theta[..., None, :], n, axis=-2)
    A = velocity_terms(K, th, np.broadcast_to(np.eye(n), th.shape))   # (..., k, j)
    return np.swapaxes(A, -1, -2) * np.asarray(omega)[..., None, :]


def gravity_torques(gb: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """G_j = gb_j cos(theta_j) [- gs_j sin(theta_j)], (..., n); gb is (n,) or [gb | gs] (2n,)."""
    n = theta.shape[-1]
    return -_chain_terms(np.zeros((n, n)), np.zeros(n), gb, theta, np.zeros(n))[1]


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
