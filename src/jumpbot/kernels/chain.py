"""Compiled kernels (numba) of the planar chain's equations of motion in absolute link angles.

Why by hand: Pinocchio and MuJoCo compute these for any tree, but from Python every call
pays their binding overhead and they have no batch entry point; a serial planar chain
collapses into a few constant matrices per robot (model.Robot's cached properties), so a
compiled loop over a batch is both simpler and faster. Every result here is checked
against Pinocchio, MuJoCo and a SymPy derivation in tests/.

Formulation (../shared/guide/style.md section 5; paper eq. 2, 5, 9, 10): with absolute
angles theta, rates omega and u(t) = (cos t, sin t),

    M_jk(theta) = I_j delta_jk + K_jk cos(theta_j - theta_k)            (eq. 2 / eq. 9)
    h_j         = sum_k K_jk sin(theta_j - theta_k) omega_k^2            (H_f qd_f, H_s qd_s)
    G_j         = gb_j cos(theta_j)      gb = m g b in stance, 0 in flight (G_s)
    M alpha + h + G = S^T tau (+ e_1 tau_ground)                          (eq. 5 / eq. 10)

K is the flight coefficient matrix (about the COM) or the stance one (about the foot tip).
``lo`` = 1 locks link 1 (flat foot): its row is dropped and its residual is the torque the
ground must supply to hold the foot.
"""

from __future__ import annotations

import numba as nb
import numpy as np

_JIT = dict(cache=True, fastmath=False, error_model="numpy")


@nb.njit(**_JIT)
def chain_terms_into(theta, omega, tau, tau_ground, K, I, gb, M, r, c, s):
    """chain_terms with caller-owned scratch c, s (n,) for the link cosines and sines."""
    n = theta.shape[0]
    # one cos/sin per link; the differences follow from the angle-difference identities
    for j in range(n):
        c[j] = np.cos(theta[j])
        s[j] = np.sin(theta[j])
    for j in range(n):
        acc = 0.0
        for k in range(n):
            M[j, k] = K[j, k] * (c[j] * c[k] + s[j] * s[k])
            acc += K[j, k] * (s[j] * c[k] - c[j] * s[k]) * omega[k] * omega[k]
        M[j, j] += I[j]
        r[j] = -acc - gb[j] * c[j]
    for i in range(n - 1):
        r[i] -= tau[i]
        r[i + 1] += tau[i]
    r[0] += tau_ground


@nb.njit(**_JIT)
def chain_terms(theta, omega, tau, tau_ground, K, I, gb, lo, M, r):
    """Fill M (n x n) and r = S^T tau + e_1 tau_ground - h - G (n,) for one state.

    ``lo`` is accepted for symmetry with :func:`cholesky_solve`; all n rows are filled.
    """
    n = theta.shape[0]
    chain_terms_into(theta, omega, tau, tau_ground, K, I, gb, M, r, np.empty(n), np.empty(n))


@nb.njit(**_JIT)
def cholesky_solve(M, r, lo):
    """Solve M[lo:, lo:] x = r[lo:] in place (x left in r[lo:]); M symmetric positive definite."""
    n = r.shape[0]
    for j in range(lo, n):
        for k in range(lo, j):
            M[j, j] -= M[j, k] * M[j, k]
        M[j, j] = np.sqrt(M[j, j])
        for i in range(j + 1, n):
            for k in range(lo, j):
                M[i, j] -= M[i, k] * M[j, k]
            M[i, j] /= M[j, j]
    for i in range(lo, n):
        for k in range(lo, i):
            r[i] -= M[i, k] * r[k]
        r[i] /= M[i, i]
    for i in range(n - 1, lo - 1, -1):
        for k in range(i + 1, n):
            r[i] -= M[k, i] * r[k]
        r[i] /= M[i, i]


@nb.njit(**_JIT)
def _check_single(theta, omega, tau, n):
    """Sizes and finiteness of one state for the checked single-state kernels.

    Raises a ValueError with a fixed message; the Python caller then takes its checked
    path, which names the field.
    """
    if theta.shape[0] != n or omega.shape[0] != n or tau.shape[0] != n - 1:
        raise ValueError("wrong state size")
    for i in range(n):
        if not (np.isfinite(theta[i]) and np.isfinite(omega[i])):
            raise ValueError("non-finite state")
    for i in range(n - 1):
        if not np.isfinite(tau[i]):
            raise ValueError("non-finite torque")


_f8_1d = nb.types.Array(nb.float64, 1, "A")
_f8_2d_ro = nb.types.Array(nb.float64, 2, "C", readonly=True)


@nb.njit(_f8_1d(_f8_1d, _f8_1d, _f8_1d, _f8_2d_ro), **_JIT)
def flight_alpha_checked(theta, omega, tau, KI):
    """Flight accelerations of one float64 state (eq. 5); K and I packed as KI = [K | I] (n, n+1).

    The single-state fast path: sizes and finiteness are checked here (a ValueError with
    a fixed message; the Python caller re-checks to name the field), so the Python side
    does no per-call work beyond the dispatch.
    """
    n = KI.shape[0]
    _check_single(theta, omega, tau, n)
    M = np.empty((n, n))
    r = np.empty(n)
    chain_terms(theta, omega, tau, 0.0, KI[:, :n], KI[:, n], np.zeros(n), 0, M, r)
    cholesky_solve(M, r, 0)
    for j in range(n):
        if not np.isfinite(r[j]):
            raise ValueError("non-finite result")
    return r


@nb.njit(**_JIT)
def _stance_one(theta, omega, tau, tau_ground, K, I, gb, b, lo, out):
    # out: alpha (n), com_acc (2), ground torque on link 1 (1)
    n = theta.shape[0]
    M = np.empty((n, n))
    r = np.empty(n)
    chain_terms(theta, omega, tau, tau_ground, K, I, gb, lo, M, r)
    r0 = r[0]
    M0 = np.empty(n)
    for k in range(n):
        M0[k] = M[0, k]
    cholesky_solve(M, r, lo)
    for k in range(lo):
        r[k] = 0.0
    ax = 0.0
    ay = 0.0
    for j in range(n):
        c = np.cos(theta[j])
        s = np.sin(theta[j])
        w2 = omega[j] * omega[j]
        ax += b[j] * (-s * r[j] - c * w2)
        ay += b[j] * (c * r[j] - s * w2)
        out[j] = r[j]
    out[n] = ax
    out[n + 1] = ay
    # the torque of the ground on link 1: the input one for a pinned foot (zero for a
    # passive pivot), the residual of the locked row for a flat foot
    res = tau_ground
    if lo == 1:
        res = -r0
        for k in range(1, n):
            res += M0[k] * r[k]
    out[n + 2] = res


@nb.njit(_f8_1d(_f8_1d, _f8_1d, _f8_1d, nb.float64, _f8_2d_ro, nb.float64, nb.float64,
                nb.int64), **_JIT)
def stance_out_checked(theta, omega, tau, tau_ground, C, m, g, lo):
    """One stance state, checked like :func:`flight_alpha_checked`; C = [K^s | I | gb | b].

    Returns (n + 5,): alpha (n), com_acc (2), ground torque on link 1, ground force (2).
    """
    n = C.shape[0]
    _check_single(theta, omega, tau, n)
    if not np.isfinite(tau_ground):
        raise ValueError("non-finite torque")
    out = np.empty(n + 5)
    _stance_one(theta, omega, tau, tau_ground, C[:, :n], C[:, n], C[:, n + 1], C[:, n + 2],
                lo, out)
    out[n + 3] = m * out[n]
    out[n + 4] = m * (out[n + 1] + g)
    for j in range(n + 5):
        if not np.isfinite(out[j]):
            raise ValueError("non-finite result")
    return out


@nb.njit(**_JIT)
def stance_out(theta, omega, tau, tau_ground, K, I, gb, b, lo):
    """One pinned (lo=0) or flat-foot (lo=1) stance state: (alpha, com_acc, ground torque)."""
    n = theta.shape[0]
    out = np.empty(n + 3)
    _stance_one(theta, omega, tau, tau_ground, K, I, gb, b, lo, out)
    return out


_CHUNK = 256  # states per work item: scratch arrays are allocated once per chunk


@nb.njit(**_JIT)
def _flight_chunk(theta, omega, tau, K, I, out, c):
    B, n = theta.shape
    M = np.empty((n, n))
    r = np.empty(n)
    z = np.zeros(n)
    cs = np.empty(n)
    sn = np.empty(n)
    for b in range(c * _CHUNK, min(B, (c + 1) * _CHUNK)):
        chain_terms_into(theta[b], omega[b], tau[b], 0.0, K, I, z, M, r, cs, sn)
        cholesky_solve(M, r, 0)
        for j in range(n):
            out[b, j] = r[j]


@nb.njit(**_JIT)
def _stance_chunk(theta, omega, tau, tau_ground, K, I, gb, b, lo, out, c):
    B = theta.shape[0]
    for i in range(c * _CHUNK, min(B, (c + 1) * _CHUNK)):
        _stance_one(theta[i], omega[i], tau[i], tau_ground[i], K, I, gb, b, lo, out[i])


# Two builds of each batch loop, serial and threaded, as separate functions: numba's disk
# cache is keyed by the function, so one function compiled twice would share one entry.
@nb.njit(**_JIT)
def _flight_serial(theta, omega, tau, K, I):
    out = np.empty(theta.shape)
    for c in range((theta.shape[0] + _CHUNK - 1) // _CHUNK):
        _flight_chunk(theta, omega, tau, K, I, out, c)
    return out


@nb.njit(parallel=True, **_JIT)
def _flight_parallel(theta, omega, tau, K, I):
    out = np.empty(theta.shape)
    for c in nb.prange((theta.shape[0] + _CHUNK - 1) // _CHUNK):
        _flight_chunk(theta, omega, tau, K, I, out, c)
    return out


@nb.njit(**_JIT)
def _stance_serial(theta, omega, tau, tau_ground, K, I, gb, b, lo):
    out = np.empty((theta.shape[0], theta.shape[1] + 3))
    for c in range((theta.shape[0] + _CHUNK - 1) // _CHUNK):
        _stance_chunk(theta, omega, tau, tau_ground, K, I, gb, b, lo, out, c)
    return out


@nb.njit(parallel=True, **_JIT)
def _stance_parallel(theta, omega, tau, tau_ground, K, I, gb, b, lo):
    out = np.empty((theta.shape[0], theta.shape[1] + 3))
    for c in nb.prange((theta.shape[0] + _CHUNK - 1) // _CHUNK):
        _stance_chunk(theta, omega, tau, tau_ground, K, I, gb, b, lo, out, c)
    return out


# Threads pay off only for large batches: below PARALLEL_MIN_BATCH the serial build runs.
PARALLEL_MIN_BATCH = 2000


def flight_alpha_batch(theta, omega, tau, K, I):
    """Batch flight accelerations (B, n); threaded for large B."""
    f = _flight_parallel if theta.shape[0] >= PARALLEL_MIN_BATCH else _flight_serial
    return f(theta, omega, tau, K, I)


def stance_out_batch(theta, omega, tau, tau_ground, K, I, gb, b, lo):
    """Batch stance outputs (B, n + 3); threaded for large B."""
    f = _stance_parallel if theta.shape[0] >= PARALLEL_MIN_BATCH else _stance_serial
    return f(theta, omega, tau, tau_ground, K, I, gb, b, lo)
