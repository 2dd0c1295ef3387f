"""Compiled (numba) kernels of the touchdown impact map; the formulas are in jumpbot.impact_map.

One state by a lean scalar kernel (:func:`impact_one_frictionless`, :func:`impact_one_sticking`),
a batch in parallel in blocks of ``W`` states computed lane by lane (:func:`run_batch`).
The per-robot constants are packed by :func:`build_pack` (this module owns the layout);
:mod:`jumpbot.kernels.packs` caches one pack per robot.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .chain import cholesky_factor, cholesky_substitute

_JIT = dict(cache=True, fastmath=False, error_model="numpy")

# status codes of the kernel: a plain touchdown, a non-finite input, the foot not moving into
# the ground, wrong sizes, a restitution outside [0, 1] (single-state kernel), a non-finite
# result from finite inputs (numbers so large that the impact overflows)
OK, NONFINITE, SEPARATING, SHAPE, RESTITUTION, OVERFLOW = 0, 1, 2, 3, 4, 5


# -- the result row of one impact (result_size(n) floats) --------------------------------
# row[0:n] omega_plus (rad/s); every other part at n + its offset:
COM_VEL_PLUS = 0             # (2,) m/s, the COM velocity after
IMPULSE = 2                  # (2,) N s, the ground's impulse on the robot (F_t, F_n)
FOOT_VEL_MINUS = 4           # (2,) m/s, the foot tip's velocity before
FOOT_VEL_PLUS = 6            # (2,) m/s, and after
KINETIC_ENERGY_BEFORE = 8    # J
KINETIC_ENERGY_AFTER = 9     # J
EFFECTIVE_MASS = 10          # kg, 1 / (n^T A n)
REQUIRED_FRICTION = 11       # |F_t| / F_n
FEASIBLE = 12                # 1.0 or 0.0
MODEL = 13                   # the model code
JOINT_IMPULSES = 14          # (n - 1, 2) N s, row j: link j on link j + 1 through joint j


def result_size(n: int) -> int:
    """Length of one result row (n rates, 14 named entries, n - 1 joint impulses of 2)."""
    return 3 * n + 12


@nb.njit(inline="always", **_JIT)
def peak_joint_impulse(out, o, n):
    """The largest ``|R_j|`` (N s) of the result row at ``out[o:]`` (0.0 for n = 1)."""
    peak = 0.0
    for j in range(n - 1):
        r = np.hypot(out[o + n + JOINT_IMPULSES + 2 * j], out[o + n + JOINT_IMPULSES + 2 * j + 1])
        if r > peak:
            peak = r
    return peak


# -- compiled kernels ----------------------------------------------------------------------
# sin and cos: numba's np.sin/np.cos. A hand-written branch-free fdlibm sincos was tried
# here and removed: on the 100,000-state batch (bench/bench_impact.py's states, paper,
# 2-core machine, best of 10-25 interleaved runs) it bought 1.0-1.06x on the lane-blocked
# path (2 threads 17.4 vs 18.4 ms, 1 thread 14.8 vs 15.8 ms) and 1.0x on the per-state one,
# under the 1.3x that would pay for its 40 lines. The lane-blocked batch path
# (_impact_block) stays: 1.6-1.9x over a plain loop of _impact_core (2 threads 17.4 vs
# 33.2 ms; 1 thread 14.8 vs 24.1 ms). Its Cholesky is written lane by lane (8 states at
# once), so it cannot be kernels.chain.cholesky_solve, which factors one matrix.
_FAST = {"contract", "arcp", "nsz"}  # FMA contraction and reciprocals; never assumes no-NaN


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST)
def _impact_core(TH, OM, VV, r, P, e, mu, code, OUT):
    """One impact. ``P`` holds the robot's constants and, at its end, scratch space (see
    :func:`_pack`); everything is indexed by offset (no array views: no reference counting
    in the inner loop). TH, OM (B*n), VV (B*2) and OUT (B*(3n+12)) are flat arrays of a
    batch of B states; this one is state ``r``: no array view per state, so no reference
    counting (atomic, and contended between threads) in the loop. Sizes are checked by the
    callers. Returns a status code."""
    n = int(P[0])
    tr = r * n
    vr = r * 2
    orow = r * (3 * n + 12)
    m = P[1]
    oI = 2  # I_j (n)
    ob = oI + n  # b_j (n)
    oK = ob + n  # K_jk (n * n)
    od = oK + n * n  # d_ik = c_ik - b_k (n * n)
    om = od + n * n  # m_i (n)
    oM = om + n  # scratch: M, then its Cholesky factor L (n * n)
    oX = oM + n * n  # scratch: X = M^-1 J_cm^T (n * 2)
    oc = oX + 2 * n  # scratch: cos theta_j (n)
    os = oc + n  # scratch: sin theta_j (n)
    # off-line COMs (the pack is longer): b'_j (n), e_i (n), N_jk (n * n) after the scratch
    off = P.shape[0] > os + n
    obp = os + n
    oe = obp + n
    oN = oe + n
    fin = VV[vr + 0] + VV[vr + 1]
    for j in range(n):
        t = TH[tr + j]
        fin += t + OM[tr + j]
        P[oc + j] = np.cos(t)
        P[os + j] = np.sin(t)
    if not np.isfinite(fin):
        return 1
    # foot-tip velocity before: v_cm - J_cm omega, J_cm columns b_j u'(theta_j) (eq. 12)
    vfx = VV[vr + 0]
    vfy = VV[vr + 1]
    for j in range(n):
        vfx += P[ob + j] * P[os + j] * OM[tr + j]
        vfy -= P[ob + j] * P[oc + j] * OM[tr + j]
        if off:  # J_cm's columns gain -b'_j u(theta_j)
            vfx += P[obp + j] * P[oc + j] * OM[tr + j]
            vfy += P[obp + j] * P[os + j] * OM[tr + j]
    OUT[orow + n + 4] = vfx
    OUT[orow + n + 5] = vfy
    if not vfy < 0.0:
        return 2
    # M(theta) (eq. 2) and the kinetic energy before
    # (the lower triangle only: M is symmetric, and the Cholesky factor reads no more)
    ke = 0.5 * m * (VV[vr + 0] * VV[vr + 0] + VV[vr + 1] * VV[vr + 1])
    for j in range(n):
        wj = OM[tr + j]
        s = 0.0
        for k in range(j):
            Mjk = P[oK + j * n + k] * (P[oc + j] * P[oc + k] + P[os + j] * P[os + k])
            if off:
                Mjk += P[oN + j * n + k] * (P[os + j] * P[oc + k] - P[oc + j] * P[os + k])
            P[oM + j * n + k] = Mjk
            s += Mjk * OM[tr + k]
        Mjj = P[oK + j * n + j] + P[oI + j]
        P[oM + j * n + j] = Mjj
        ke += wj * s + 0.5 * Mjj * wj * wj
    # X = M^-1 J_cm^T (Cholesky, kernels/chain.py); the frictionless impulse is normal, so
    # only X's normal column (X is stored interleaved: column c at oX + c, stride 2)
    cholesky_factor(P, oM, n, 0)
    for c in range(1 if code == 0 else 0, 2):
        for i in range(n):
            P[oX + 2 * i + c] = P[ob + i] * (P[oc + i] if c == 1 else -P[os + i])
            if off:
                P[oX + 2 * i + c] -= P[obp + i] * (P[os + i] if c == 1 else P[oc + i])
        cholesky_substitute(P, oM, n, P, oX + c, 2, 0)
    # A = J D^-1 J^T = I_2 / m + J_cm X (eq. 21's n^T J D^-1 J^T n in its 2 x 2 form)
    a00 = 1.0 / m
    a01 = 0.0
    a11 = 1.0 / m
    for j in range(n):
        jx = -P[ob + j] * P[os + j]
        jy = P[ob + j] * P[oc + j]
        if off:
            jx -= P[obp + j] * P[oc + j]
            jy -= P[obp + j] * P[os + j]
        a01 += jx * P[oX + 2 * j + 1]
        a11 += jy * P[oX + 2 * j + 1]
        if code != 0:
            a00 += jx * P[oX + 2 * j]
    if code == 0:  # frictionless, eq. 21: lambda = -(1+e) n^T J x- / (n^T A n)
        Fx = 0.0
        Fy = -(1.0 + e) * vfy / a11
    else:  # sticking: A F = -J x-
        det = a00 * a11 - a01 * a01
        Fx = -(a11 * vfx - a01 * vfy) / det
        Fy = -(-a01 * vfx + a00 * vfy) / det
    # x+ = x- + D^-1 J^T F (eq. 22): v_cm+ = v_cm- + F/m, omega+ = omega- - X F
    OUT[orow + n] = VV[vr + 0] + Fx / m
    OUT[orow + n + 1] = VV[vr + 1] + Fy / m
    for j in range(n):
        dw = P[oX + 2 * j + 1] * Fy
        if code != 0:
            dw += P[oX + 2 * j] * Fx
        OUT[orow + j] = OM[tr + j] - dw
    OUT[orow + n + 2] = Fx
    OUT[orow + n + 3] = Fy
    vpx = vfx + a00 * Fx + a01 * Fy
    vpy = vfy + a01 * Fx + a11 * Fy
    OUT[orow + n + 6] = vpx
    OUT[orow + n + 7] = vpy
    OUT[orow + n + 8] = ke
    # the work of the impulse: K+ - K- = F . (v_foot- + v_foot+) / 2
    OUT[orow + n + 9] = ke + 0.5 * (Fx * (vfx + vpx) + Fy * (vfy + vpy))
    OUT[orow + n + 10] = 1.0 / a11
    if code == 0:
        OUT[orow + n + 11] = 0.0
        OUT[orow + n + 12] = 1.0
    else:
        ft = abs(Fx)
        OUT[orow + n + 11] = ft / Fy if Fy > 0.0 else np.inf
        ok = Fy > 0.0
        if mu >= 0.0 and ft > mu * Fy:
            ok = False
        OUT[orow + n + 12] = 1.0 if ok else 0.0
    OUT[orow + n + 13] = code
    # joint impulses: R_j = sum_{i > j} m_i dv_i, dv_i = dv_cm + sum_k d_ik u'(theta_k) domega_k
    # with d_ik = l_k - b_k (k < i), a_i - b_i (k = i), -b_k (k > i): prefix sums, O(n).
    # X's scratch now holds u'(theta_k) domega_k.
    gx = 0.0
    gy = 0.0
    for k in range(n):
        dw = OUT[orow + k] - OM[tr + k]
        P[oX + 2 * k] = -P[os + k] * dw
        P[oX + 2 * k + 1] = P[oc + k] * dw
        gx += P[ob + k] * P[oX + 2 * k]
        gy += P[ob + k] * P[oX + 2 * k + 1]
    if off:  # and the perpendicular offsets: - sum_k f_ik u(theta_k) domega_k, f_ik =
        # e_i delta_ik - b'_k; u(theta_k) domega_k = (X[2k + 1], -X[2k])
        for k in range(n):
            gx -= P[obp + k] * P[oX + 2 * k + 1]
            gy += P[obp + k] * P[oX + 2 * k]
    px = 0.0  # sum_{k < i} l_k u'(theta_k) domega_k
    py = 0.0
    for i in range(n):  # dv_i, kept in the cs scratch (no longer needed)
        ai = P[od + i * n + i] + P[ob + i]
        P[oc + i] = Fx / m + px + ai * P[oX + 2 * i] - gx
        P[os + i] = Fy / m + py + ai * P[oX + 2 * i + 1] - gy
        if off:
            P[oc + i] -= P[oe + i] * P[oX + 2 * i + 1]
            P[os + i] += P[oe + i] * P[oX + 2 * i]
        if i + 1 < n:
            li = P[od + (i + 1) * n + i] + P[ob + i]
            px += li * P[oX + 2 * i]
            py += li * P[oX + 2 * i + 1]
    rx = 0.0
    ry = 0.0
    for i in range(n - 1, 0, -1):
        rx += P[om + i] * P[oc + i]
        ry += P[om + i] * P[os + i]
        OUT[orow + n + 12 + 2 * i] = rx
        OUT[orow + n + 13 + 2 * i] = ry
    return _row_status(OUT, orow, n)


@nb.njit(inline="always", cache=True, error_model="numpy")
def _row_status(OUT, orow, n):
    """OK, or OVERFLOW where a result of the row is not finite (the required friction may be
    inf: it is, where the sticking impulse's normal part is not positive)."""
    acc = 0.0
    for j in range(n + 11):
        acc += OUT[orow + j] * 0.0  # nan for any inf or nan
    for j in range(n + 12, 3 * n + 12):
        acc += OUT[orow + j] * 0.0
    if OUT[orow + n + 11] != np.inf:
        acc += OUT[orow + n + 11] * 0.0
    return 0 if acc == 0.0 else 5


_IN = nb.types.Array(nb.float64, 1, "C", readonly=True)  # writable inputs convert; a
# Trajectory's rows (read-only) would otherwise miss this path for the batch kernel's
_SIG1 = nb.int64(_IN, _IN, _IN, nb.float64[::1], nb.float64, nb.float64[::1])


@nb.njit(_SIG1, **_JIT)
def impact_one_frictionless(theta, omega, v, pack, e, out):
    """One frictionless impact (the single-state fast path). Status 0 ok, 1 non-finite,
    2 foot not moving into the ground, 3 wrong sizes, 4 restitution outside [0, 1]; every
    status but 0 and 2 sends the caller to the checked path, which names the problem."""
    n = int(pack[0])
    if theta.shape[0] != n or omega.shape[0] != n or v.shape[0] != 2 \
            or out.shape[0] != 3 * n + 12:
        return 3
    if not (0.0 <= e <= 1.0):
        return 4  # RESTITUTION
    return _impact_core(theta, omega, v, 0, pack, e, -1.0, 0, out)


@nb.njit(_SIG1, **_JIT)
def impact_one_sticking(theta, omega, v, pack, mu, out):
    """One sticking impact (``mu`` < 0: no friction limit; the caller passes -1 for None
    and sends a user's negative mu to the checked path); status codes as above."""
    n = int(pack[0])
    if theta.shape[0] != n or omega.shape[0] != n or v.shape[0] != 2 \
            or out.shape[0] != 3 * n + 12:
        return 3
    return _impact_core(theta, omega, v, 0, pack, 0.0, mu, 1, out)


_W = 8  # states per block in the batch kernel (one AVX-512 register of float64)


@nb.njit(cache=True, error_model="numpy", fastmath=_FAST)
def _impact_block(TH, OM, VV, r0, P, S, E, MU, code, OUT):
    """_impact_core for the _W states r0..r0+_W-1 at once, lane by lane (structure of
    arrays in the scratch S, shape (rows, _W)): the independent states fill the pipeline
    and the lanes vectorise, where one state alone is a long chain of dependent operations.
    Returns False, having written nothing final, when a state of the block is not a plain
    approaching touchdown (non-finite, or the foot not moving into the ground): the caller
    then runs the block state by state, which reports each state's status."""
    n = int(P[0])
    m = P[1]
    size = 3 * n + 12
    oI = 2
    ob = oI + n
    oK = ob + n
    od = oK + n * n
    om = od + n * n
    rc = 0  # rows of S: cos theta_j, sin theta_j, M (lower), X, then per-state scalars
    rs = n
    rM = 2 * n
    rX = rM + n * n
    q = rX + 2 * n
    # q + 0 vfx, 1 vfy, 2 ke, 3 a00, 4 a01, 5 a11, 6 Fx, 7 Fy, 8 check
    for w in range(_W):
        S[q + 8, w] = VV[(r0 + w) * 2] + VV[(r0 + w) * 2 + 1]
        S[q + 0, w] = VV[(r0 + w) * 2]
        S[q + 1, w] = VV[(r0 + w) * 2 + 1]
        S[q + 2, w] = 0.5 * m * (VV[(r0 + w) * 2] ** 2 + VV[(r0 + w) * 2 + 1] ** 2)
    for j in range(n):
        bj = P[ob + j]
        for w in range(_W):
            t = TH[(r0 + w) * n + j]
            wj = OM[(r0 + w) * n + j]
            s = np.sin(t)
            c = np.cos(t)
            S[rc + j, w] = c
            S[rs + j, w] = s
            S[q + 0, w] += bj * s * wj
            S[q + 1, w] -= bj * c * wj
            S[q + 8, w] += t + wj
    ok = True
    for w in range(_W):
        if not (np.isfinite(S[q + 8, w]) and S[q + 1, w] < 0.0):
            ok = False
    if not ok:
        return False
    # M (lower triangle) and the kinetic energy
    for j in range(n):
        for k in range(j + 1):
            Kjk = P[oK + j * n + k]
            extra = P[oI + j] if k == j else 0.0
            for w in range(_W):
                Mjk = Kjk * (S[rc + j, w] * S[rc + k, w] + S[rs + j, w] * S[rs + k, w]) + extra
                S[rM + j * n + k, w] = Mjk
                wj = OM[(r0 + w) * n + j]
                wk = OM[(r0 + w) * n + k]
                S[q + 2, w] += (0.5 if k == j else 1.0) * Mjk * wj * wk
    # Cholesky, the diagonal holding 1 / L_jj
    for j in range(n):
        for k in range(j):
            for w in range(_W):
                S[rM + j * n + j, w] -= S[rM + j * n + k, w] ** 2
        for w in range(_W):
            S[rM + j * n + j, w] = 1.0 / np.sqrt(S[rM + j * n + j, w])
        for i in range(j + 1, n):
            for k in range(j):
                for w in range(_W):
                    S[rM + i * n + j, w] -= S[rM + i * n + k, w] * S[rM + j * n + k, w]
            for w in range(_W):
                S[rM + i * n + j, w] *= S[rM + j * n + j, w]
    # X = M^-1 J_cm^T (the normal column only for the frictionless model)
    for col in range(1 if code == 0 else 0, 2):
        for i in range(n):
            bi = P[ob + i]
            for w in range(_W):
                S[rX + 2 * i + col, w] = bi * (S[rc + i, w] if col == 1 else -S[rs + i, w])
            for k in range(i):
                for w in range(_W):
                    S[rX + 2 * i + col, w] -= S[rM + i * n + k, w] * S[rX + 2 * k + col, w]
            for w in range(_W):
                S[rX + 2 * i + col, w] *= S[rM + i * n + i, w]
        for i in range(n - 1, -1, -1):
            for k in range(i + 1, n):
                for w in range(_W):
                    S[rX + 2 * i + col, w] -= S[rM + k * n + i, w] * S[rX + 2 * k + col, w]
            for w in range(_W):
                S[rX + 2 * i + col, w] *= S[rM + i * n + i, w]
    # A = I/m + J_cm X, the impulse
    for w in range(_W):
        S[q + 3, w] = 1.0 / m
        S[q + 4, w] = 0.0
        S[q + 5, w] = 1.0 / m
    for j in range(n):
        bj = P[ob + j]
        for w in range(_W):
            jx = -bj * S[rs + j, w]
            jy = bj * S[rc + j, w]
            S[q + 4, w] += jx * S[rX + 2 * j + 1, w]
            S[q + 5, w] += jy * S[rX + 2 * j + 1, w]
            if code != 0:
                S[q + 3, w] += jx * S[rX + 2 * j, w]
    for w in range(_W):
        vfx = S[q + 0, w]
        vfy = S[q + 1, w]
        a00 = S[q + 3, w]
        a01 = S[q + 4, w]
        a11 = S[q + 5, w]
        if code == 0:
            Fx = 0.0
            Fy = -(1.0 + E[r0 + w]) * vfy / a11
        else:
            det = a00 * a11 - a01 * a01
            Fx = -(a11 * vfx - a01 * vfy) / det
            Fy = -(-a01 * vfx + a00 * vfy) / det
        S[q + 6, w] = Fx
        S[q + 7, w] = Fy
        o = (r0 + w) * size
        OUT[o + n] = VV[(r0 + w) * 2] + Fx / m
        OUT[o + n + 1] = VV[(r0 + w) * 2 + 1] + Fy / m
        OUT[o + n + 2] = Fx
        OUT[o + n + 3] = Fy
        OUT[o + n + 4] = vfx
        OUT[o + n + 5] = vfy
        vpx = vfx + a00 * Fx + a01 * Fy
        vpy = vfy + a01 * Fx + a11 * Fy
        OUT[o + n + 6] = vpx
        OUT[o + n + 7] = vpy
        OUT[o + n + 8] = S[q + 2, w]
        OUT[o + n + 9] = S[q + 2, w] + 0.5 * (Fx * (vfx + vpx) + Fy * (vfy + vpy))
        OUT[o + n + 10] = 1.0 / a11
        if code == 0:
            OUT[o + n + 11] = 0.0
            OUT[o + n + 12] = 1.0
        else:
            ft = abs(Fx)
            OUT[o + n + 11] = ft / Fy if Fy > 0.0 else np.inf
            okf = Fy > 0.0
            if MU[r0 + w] >= 0.0 and ft > MU[r0 + w] * Fy:
                okf = False
            OUT[o + n + 12] = 1.0 if okf else 0.0
        OUT[o + n + 13] = code
        # row q + 8 now checks the results: 0 while they are finite, nan otherwise (the
        # required friction may be inf: then F_n <= 0, and F is checked)
        S[q + 8, w] = (Fx + Fy + vpx + vpy + S[q + 2, w] + OUT[o + n + 9] + OUT[o + n + 10]
                       + a00 + a01) * 0.0
    # omega+, and u'(theta_k) domega_k into X's rows (as in _impact_core)
    for j in range(n):
        for w in range(_W):
            dw = S[rX + 2 * j + 1, w] * S[q + 7, w]
            if code != 0:
                dw += S[rX + 2 * j, w] * S[q + 6, w]
            S[q + 8, w] += dw * 0.0
            OUT[(r0 + w) * size + j] = OM[(r0 + w) * n + j] - dw
            S[rX + 2 * j, w] = S[rs + j, w] * dw  # = -sin * domega (domega = -dw)
            S[rX + 2 * j + 1, w] = -S[rc + j, w] * dw
    # joint impulses by prefix sums; g = sum_k b_k u' domega, p = sum_{k<i} l_k u' domega
    for w in range(_W):
        S[q + 0, w] = 0.0
        S[q + 1, w] = 0.0
        S[q + 3, w] = 0.0
        S[q + 4, w] = 0.0
    for k in range(n):
        bk = P[ob + k]
        for w in range(_W):
            S[q + 0, w] += bk * S[rX + 2 * k, w]
            S[q + 1, w] += bk * S[rX + 2 * k + 1, w]
    for i in range(n):  # dv_i into the cos/sin rows
        ai = P[od + i * n + i] + P[ob + i]
        li = P[od + (i + 1) * n + i] + P[ob + i] if i + 1 < n else 0.0
        for w in range(_W):
            dvx = S[q + 6, w] / m + S[q + 3, w] + ai * S[rX + 2 * i, w] - S[q + 0, w]
            dvy = S[q + 7, w] / m + S[q + 4, w] + ai * S[rX + 2 * i + 1, w] - S[q + 1, w]
            S[q + 3, w] += li * S[rX + 2 * i, w]
            S[q + 4, w] += li * S[rX + 2 * i + 1, w]
            S[rc + i, w] = dvx
            S[rs + i, w] = dvy
    for w in range(_W):
        S[q + 6, w] = 0.0
        S[q + 7, w] = 0.0
    for i in range(n - 1, 0, -1):
        mi = P[om + i]
        for w in range(_W):
            S[q + 6, w] += mi * S[rc + i, w]
            S[q + 7, w] += mi * S[rs + i, w]
            S[q + 8, w] += (S[q + 6, w] + S[q + 7, w]) * 0.0
            o = (r0 + w) * size
            OUT[o + n + 12 + 2 * i] = S[q + 6, w]
            OUT[o + n + 13 + 2 * i] = S[q + 7, w]
    return True


@nb.njit(inline="always", **_JIT)
def _impact_range(TH, OM, VV, pack, e, mu, code, OUT, status, n, lo, hi):
    """States lo..hi-1 of a batch, in blocks of _W lanes where it can (zero-offset robots)."""
    P = pack.copy()  # private scratch space per chunk
    S = np.empty((4 * n + n * n + 9, _W))
    # off-line COMs: state by state (the lane-blocked path is the zero-offset one)
    off = pack.shape[0] > 2 + 7 * n + 3 * n * n
    i = lo
    while i + _W <= hi and not off:
        if _impact_block(TH, OM, VV, i, P, S, e, mu, code, OUT):
            for k in range(i, i + _W):  # the block's check row: 0 where all is finite
                status[k] = OK if S[4 * n + n * n + 8, k - i] == 0.0 else OVERFLOW
        else:
            for k in range(i, i + _W):
                status[k] = _impact_core(TH, OM, VV, k, P, e[k], mu[k], code, OUT)
        i += _W
    for k in range(i, hi):
        status[k] = _impact_core(TH, OM, VV, k, P, e[k], mu[k], code, OUT)


@nb.njit(parallel=True, **_JIT)
def _impact_batch(theta, omega, v, pack, e, mu, code, out, status, nchunk):
    B, n = theta.shape
    if n != int(pack[0]) or omega.shape[1] != n or v.shape[1] != 2:
        status[:] = 3
        return
    TH, OM, VV = theta.reshape(B * n), omega.reshape(B * n), v.reshape(B * 2)
    OUT = out.reshape(B * out.shape[1])
    for c in nb.prange(nchunk):
        _impact_range(TH, OM, VV, pack, e, mu, code, OUT, status, n, c * B // nchunk,
                      (c + 1) * B // nchunk)


@nb.njit(**_JIT)
def _impact_batch_serial(theta, omega, v, pack, e, mu, code, out, status, nchunk):
    """:func:`_impact_batch` without threads, for batches too small to share: waking numba's
    thread pool costs more than a few impacts (milliseconds on a loaded machine)."""
    B, n = theta.shape
    if n != int(pack[0]) or omega.shape[1] != n or v.shape[1] != 2:
        status[:] = 3
        return
    TH, OM, VV = theta.reshape(B * n), omega.reshape(B * n), v.reshape(B * 2)
    _impact_range(TH, OM, VV, pack, e, mu, code, out.reshape(B * out.shape[1]), status, n, 0, B)


SERIAL_MAX_BATCH = 64  # batches up to this size run without threads


def run_batch(theta, omega, v, pack, e, mu, code, out, status):
    """Call the batch kernel with one fixed argument type (C-contiguous, writable float64),
    so that numba compiles it once (and caches it) whatever views the caller has."""
    args = [np.require(a, np.float64, ["C", "W"]) for a in (theta, omega, v, e, mu)]
    nchunk = max(1, min(theta.shape[0] // 64, 4 * nb.get_num_threads()))
    kernel = _impact_batch_serial if theta.shape[0] <= SERIAL_MAX_BATCH else _impact_batch
    kernel(args[0], args[1], args[2], pack, args[3], args[4], code, out, status, nchunk)




def build_pack(robot) -> np.ndarray:
    """The impact kernels' constants of one robot, in the layout :func:`_impact_core` reads.

    (n, m, I (n), b (n), K (n*n), d = c - b (n*n), m_i (n)), then n*n + 4n of scratch that
    the single-state kernel writes (under the GIL: it is compiled without ``nogil``; the
    batch kernel copies the pack per chunk); with off-line COMs, then b' (n), e (n) and
    N (n*n) of the flight mass matrix (a longer pack is what tells the kernel).
    """
    n = robot.n
    b = robot.barycentric_offsets
    d = robot.com_offsets - b[None, :]
    parts = [[n, robot.total_mass], robot.inertias, b, robot.flight_inertia_coeffs.ravel(),
             d.ravel(), robot.masses, np.zeros(n * n + 4 * n)]
    if robot.has_com_offset:
        parts += [robot.barycentric_perpendicular_offsets, robot.perpendicular_offsets,
                  robot.flight_skew_coeffs.ravel()]
    return np.concatenate(parts)
