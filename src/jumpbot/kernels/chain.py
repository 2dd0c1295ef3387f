"""Compiled kernels (numba) of the planar chain's equations of motion in absolute link angles.

Why by hand: Pinocchio and MuJoCo compute these for any tree, but from Python every call
pays their binding overhead and they have no batch entry point; a serial planar chain
collapses into a few constant matrices per robot (kernels.packs), so a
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


@nb.njit(inline="always", **_JIT)
def chain_terms_core(theta, omega, tau, tau_ground, K, I, gb, gs, go, off, offg, M, r, c, s):
    """The one definition of M and r (eq. 2, 5, 9, 10) for one state, into M (n, n), r (n,).

    With ``off`` K is [K | N] (n, 2n) and N_jk is read at K[j, n + k]; with ``offg``
    gravity's sin part gs_j is read at gs[go + j] (off-line COMs). Without them the
    arithmetic is the zero-offset one, operation for operation. c, s (n,): scratch for the
    link cosines and sines.

    Its Python source (``chain_terms_core.py_func``) is also an entry point: it uses only
    ``np.cos``/``np.sin``, indexing and arithmetic, so :func:`jumpbot.planning.equations.symbolic`
    runs it on CasADi symbols to build the planner's equations from this same definition.
    """
    n = theta.shape[0]
    # one cos/sin per link; the differences follow from the angle-difference identities
    for j in range(n):
        c[j] = np.cos(theta[j])
        s[j] = np.sin(theta[j])
    for j in range(n):
        acc = 0.0
        for k in range(n):
            cd = c[j] * c[k] + s[j] * s[k]          # cos(theta_j - theta_k)
            sd = s[j] * c[k] - c[j] * s[k]          # sin(theta_j - theta_k)
            M[j, k] = K[j, k] * cd
            acc += K[j, k] * sd * omega[k] * omega[k]
            if off:
                M[j, k] += K[j, n + k] * sd
                acc -= K[j, n + k] * cd * omega[k] * omega[k]
        M[j, j] += I[j]
        r[j] = -acc - gb[j] * c[j]
        if offg:
            r[j] += gs[go + j] * s[j]
    for i in range(n - 1):
        r[i] -= tau[i]
        r[i + 1] += tau[i]
    r[0] += tau_ground


@nb.njit(**_JIT)
def chain_terms_into(theta, omega, tau, tau_ground, K, I, gb, M, r, c, s):
    """chain_terms with caller-owned scratch c, s (n,) for the link cosines and sines.

    K (n, n) and gb (n,), or with off-line COMs the extended layout K = [K | N] (n, 2n)
    and gb = [gb | gs] (2n,) (:meth:`jumpbot.Robot.chain_arrays`); a gb of n entries
    means G_j = gb_j cos(theta_j) alone (flight: zeros), whatever K is.
    """
    n = theta.shape[0]
    chain_terms_core(theta, omega, tau, tau_ground, K, I, gb, gb, n, K.shape[1] == 2 * n,
           gb.shape[0] == 2 * n, M, r, c, s)


@nb.njit(**_JIT)
def chain_terms(theta, omega, tau, tau_ground, K, I, gb, lo, M, r):
    """Fill M (n x n) and r = S^T tau + e_1 tau_ground - h - G (n,) for one state.

    ``lo`` is accepted for symmetry with :func:`cholesky_solve`; all n rows are filled.
    """
    n = theta.shape[0]
    chain_terms_into(theta, omega, tau, tau_ground, K, I, gb, M, r, np.empty(n), np.empty(n))


@nb.njit(**_JIT)
def chain_terms_batch(theta, omega, K, I, gb, M, r):
    """M (B, n, n) and r = -h - G (B, n) of B states (theta, omega (B, n)), no torques:
    :func:`chain_terms_core` state by state (the batch API of :mod:`jumpbot.dynamics.terms`).
    K, I, gb as in :func:`chain_terms_into`."""
    B, n = theta.shape
    c = np.empty(n)
    s = np.empty(n)
    tau = np.zeros(max(n - 1, 0))
    off = K.shape[1] == 2 * n
    offg = gb.shape[0] == 2 * n
    for b in range(B):
        chain_terms_core(theta[b], omega[b], tau, 0.0, K, I, gb, gb, n, off, offg, M[b], r[b],
                         c, s)


@nb.njit(inline="always", **_JIT)
def cholesky_factor(A, o, n, lo):
    """The one Cholesky factorisation of jumpbot's kernels, in place on a flat array.

    A[o + i n + j] is the n x n symmetric positive definite matrix, row-major; only its
    lower triangle is read, from row and column ``lo`` on. Afterwards the lower triangle
    holds L (M = L L^T) with 1 / L_jj on the diagonal (a multiply per use instead of a
    divide). Offsets instead of views: no array is created in the caller's inner loop.
    """
    for j in range(lo, n):
        d = A[o + j * n + j]
        for k in range(lo, j):
            d -= A[o + j * n + k] * A[o + j * n + k]
        d = 1.0 / np.sqrt(d)
        A[o + j * n + j] = d
        for i in range(j + 1, n):
            x = A[o + i * n + j]
            for k in range(lo, j):
                x -= A[o + i * n + k] * A[o + j * n + k]
            A[o + i * n + j] = x * d


@nb.njit(inline="always", **_JIT)
def cholesky_substitute(A, o, n, x, ox, sx, lo):
    """Solve L L^T y = b in place for b = x[ox + i sx], i = lo..n-1 (A from cholesky_factor)."""
    for i in range(lo, n):
        v = x[ox + i * sx]
        for k in range(lo, i):
            v -= A[o + i * n + k] * x[ox + k * sx]
        x[ox + i * sx] = v * A[o + i * n + i]
    for i in range(n - 1, lo - 1, -1):
        v = x[ox + i * sx]
        for k in range(i + 1, n):
            v -= A[o + k * n + i] * x[ox + k * sx]
        x[ox + i * sx] = v * A[o + i * n + i]


@nb.njit(**_JIT)
def cholesky_solve(M, r, lo):
    """Solve M[lo:, lo:] x = r[lo:] in place (x left in r[lo:]); M (n, n) C-contiguous,
    symmetric positive definite, overwritten by its factor."""
    n = r.shape[0]
    A = M.reshape(n * n)
    cholesky_factor(A, 0, n, lo)
    cholesky_substitute(A, 0, n, r, 0, 1, lo)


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


_f8_1d = nb.types.Array(nb.float64, 1, "A", readonly=True)  # inputs: writable ones convert
_f8_1d_c = nb.types.Array(nb.float64, 1, "C")
_f8_2d_ro = nb.types.Array(nb.float64, 2, "C", readonly=True)

# The single-state fast paths below write into an ``out`` array the caller allocates:
# numba boxes an array it allocated itself into a new NumPy array at about 0.4 us a call,
# where an array passed in costs about 0.04 us more in the dispatch and the caller's
# np.empty about 0.1 us.


@nb.njit(**_JIT)
def _flight_into(theta, omega, tau, KI, out):
    n = KI.shape[0]
    _check_single(theta, omega, tau, n)
    if out.shape[0] != n:
        raise ValueError("wrong output size")
    W = np.empty(n * n + 3 * n)  # one allocation (about 40 ns each) for all the scratch
    M = W[:n * n].reshape((n, n))
    z = W[n * n:n * n + n]
    z[:] = 0.0
    w = KI.shape[1]  # [K | I] or, with off-line COMs, [K | N | I]
    chain_terms_into(theta, omega, tau, 0.0, KI[:, :w - 1], KI[:, w - 1], z, M, out,
                     W[n * n + n:n * n + 2 * n], W[n * n + 2 * n:])
    cholesky_solve(M, out, 0)
    for j in range(n):
        if not np.isfinite(out[j]):
            raise ValueError("non-finite result")


@nb.njit(nb.void(_f8_1d, _f8_1d, _f8_1d, _f8_2d_ro, _f8_1d_c), **_JIT)
def flight_alpha_into(theta, omega, tau, KI, out):
    """Flight accelerations of one float64 state (eq. 5) into ``out`` (n,); KI = [K | I].

    The single-state fast path: sizes and finiteness are checked here (a ValueError with
    a fixed message; the Python caller re-checks to name the field), so the Python side
    does no per-call work beyond the dispatch.
    """
    _flight_into(theta, omega, tau, KI, out)


@nb.njit(nb.void(_f8_1d, _f8_1d, _f8_1d, _f8_1d, _f8_2d_ro, _f8_1d_c), **_JIT)
def flight_alpha_v_into(theta, omega, tau, com_vel, KI, out):
    """:func:`flight_alpha_into` that also checks a COM velocity (2,) (finite; unused)."""
    if com_vel.shape[0] != 2:
        raise ValueError("wrong com_vel size")
    if not (np.isfinite(com_vel[0]) and np.isfinite(com_vel[1])):
        raise ValueError("non-finite com_vel")
    _flight_into(theta, omega, tau, KI, out)


@nb.njit(**_JIT)
def stance_core(theta, omega, tau, tau_ground, K, I, gb, gs, b, bp, o, off, lo, out, W):
    """Pinned (lo = 0) or flat-foot (lo = 1) stance of one state (eq. 10) into ``out``.

    ``out``: alpha (n), COM acceleration (2), the ground's torque on link 1 (1); W:
    scratch, n * n + 4 n. With ``off`` (off-line COMs) K is [K | N], gs_j = gs[o + j],
    b'_j = bp[o + j], and the whole COM is sum_j b_j u_j + b'_j u'_j.

    Like :func:`chain_terms_core`, its Python source is the planner's entry point
    (:mod:`jumpbot.planning.equations`), with ``chain_terms_core`` and ``cholesky_solve``
    rebound to their CasADi versions.
    """
    n = theta.shape[0]
    M = W[:n * n].reshape((n, n))
    r = W[n * n:n * n + n]
    M0 = W[n * n + n:n * n + 2 * n]
    cs = W[n * n + 2 * n:n * n + 3 * n]
    sn = W[n * n + 3 * n:n * n + 4 * n]
    chain_terms_core(theta, omega, tau, tau_ground, K, I, gb, gs, o, off, off, M, r, cs, sn)
    r0 = r[0]
    for k in range(n):
        M0[k] = M[0, k]
    cholesky_solve(M, r, lo)
    for k in range(lo):
        r[k] = 0.0
    ax = 0.0
    ay = 0.0
    for j in range(n):
        w2 = omega[j] * omega[j]
        ax += b[j] * (-sn[j] * r[j] - cs[j] * w2)
        ay += b[j] * (cs[j] * r[j] - sn[j] * w2)
        if off:
            ax += bp[o + j] * (sn[j] * w2 - cs[j] * r[j])
            ay -= bp[o + j] * (sn[j] * r[j] + cs[j] * w2)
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


@nb.njit(**_JIT)
def _stance_one(theta, omega, tau, tau_ground, K, I, gb, b, lo, out, W):
    """:func:`stance_core` on K, gb, b in the kernels' layout: (n, n), (n,), (n,), or with
    off-line COMs [K | N] (n, 2n), [gb | gs] (2n,), [b | b'] (2n,)."""
    n = theta.shape[0]
    stance_core(theta, omega, tau, tau_ground, K, I, gb, gb, b, b, n, K.shape[1] == 2 * n, lo,
                 out, W)


FOOT_TOL = 1e-9  # the flat phase's foot: |theta_1 mod pi| and |omega_1| at most this


@nb.njit(nb.void(_f8_1d, _f8_1d, _f8_1d, _f8_2d_ro, nb.int64, _f8_1d_c), **_JIT)
def stance_into(theta, omega, tau, CS, lo, out):
    """One pinned (lo = 0) or flat-foot (lo = 1) stance state, checked, into ``out`` (n + 6).

    CS (n + 1, n + 3) is [K^s | I | gb | b] with a last row (m, g, actuated pivot 1/0,
    off-line COMs 1/0); with off-line COMs (n + 1, 2n + 5) [K^s | N^s | I | gb | b | gs | b']:
    :attr:`jumpbot.kernels.packs.RobotPacks.stance_CS`. With an actuated pivot the pinned
    stance's ``tau`` has n entries, the ground torque first. ``out``: alpha (n), com_acc
    (2), ground torque on link 1, ground force (2), centre of pressure (flat; nan when the
    normal force is not positive, and in pinned stance). Sizes, finiteness and (lo = 1)
    the foot held flat are checked: a ValueError with a fixed message, and the Python
    caller's checked path names the problem.
    """
    n = CS.shape[0] - 1
    m = CS[n, 0]
    g = CS[n, 1]
    act = lo == 0 and CS[n, 2] != 0.0
    nt = n if act else n - 1
    if tau.shape[0] != nt or out.shape[0] != n + 6:
        raise ValueError("wrong torque size")
    if act:
        tau_g = tau[0]
        _check_single(theta, omega, tau[1:], n)
    else:
        tau_g = 0.0
        _check_single(theta, omega, tau, n)
    if not np.isfinite(tau_g):
        raise ValueError("non-finite torque")
    if lo == 1:
        t1 = (theta[0] + FOOT_TOL) % np.pi - FOOT_TOL
        if n < 2 or not (abs(t1) <= FOOT_TOL and abs(omega[0]) <= FOOT_TOL):
            raise ValueError("foot not flat")
    C = CS[:n]
    ta = tau[1:] if act else tau
    W = np.empty(n * n + 4 * n)
    off = CS[n, 3] != 0.0
    w = 2 * n if off else n  # [K^s | I | gb | b], or [K^s | N^s | I | gb | b | gs | b']
    stance_core(theta, omega, ta, tau_g, C[:, :w], C[:, w], C[:, w + 1],
                 C[:, w + 3 if off else w + 1], C[:, w + 2], C[:, w + 4 if off else w + 2], 0,
                 off, lo, out, W)
    out[n + 3] = m * out[n]
    out[n + 4] = m * (out[n + 1] + g)
    for j in range(n + 5):
        if not np.isfinite(out[j]):
            raise ValueError("non-finite result")
    fn = out[n + 4]
    out[n + 5] = out[n + 2] / fn if lo == 1 and fn > 0.0 else np.nan


@nb.njit(**_JIT)
def stance_out(theta, omega, tau, tau_ground, K, I, gb, b, lo):
    """One pinned (lo=0) or flat-foot (lo=1) stance state: (alpha, com_acc, ground torque)."""
    n = theta.shape[0]
    out = np.empty(n + 3)
    _stance_one(theta, omega, tau, tau_ground, K, I, gb, b, lo, out, np.empty(n * n + 4 * n))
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
    B, n = theta.shape
    W = np.empty(n * n + 4 * n)
    for i in range(c * _CHUNK, min(B, (c + 1) * _CHUNK)):
        _stance_one(theta[i], omega[i], tau[i], tau_ground[i], K, I, gb, b, lo, out[i], W)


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
