"""Compiled (numba) kernels of the touchdown impact map; the formulas are in jumpbot.impact_map.

The map is written once, in plain Python, for ``_LANES`` states at once, lane by lane:
:func:`approach` (the foot tip's velocity before), :func:`response` (the impulse and
everything after it: the state, the energies, the joint impulses) and :func:`friction`
(the friction the impulse needs). :func:`_compile` builds two compiled versions from that
one source: one state (``_LANES = 1``; the single-state API and the whole-jump kernel) and
blocks of :data:`BLOCK` states whose independent lanes fill the pipeline and vectorise
(the batch kernel, :func:`run_batch`). Both do the same arithmetic, operation for
operation, so a state's numbers do not depend on the path that computed them.
:mod:`jumpbot.planning.equations` runs :func:`approach` and :func:`response` on CasADi
symbols for the planner's touchdown.

Two layouts belong to this module: the per-robot constants (:func:`build_pack`;
:mod:`jumpbot.kernels.packs` caches one pack per robot) and the result row of one impact
(:func:`result_size` floats; the n post-impact rates, then the named parts at
``n + COM_VEL_PLUS``, ``n + IMPULSE``, ...).
"""

from __future__ import annotations

import types

import numba as nb
import numpy as np

_JIT = dict(cache=True, fastmath=False, error_model="numpy")
_FAST = {"contract", "arcp", "nsz"}  # FMA contraction and reciprocals; never assumes no-NaN

# status codes of the kernel: a plain touchdown, a non-finite input, the foot not moving into
# the ground, wrong sizes, a restitution outside [0, 1] (single-state kernel), a non-finite
# result from finite inputs (numbers so large that the impact overflows)
OK, NONFINITE, SEPARATING, SHAPE, RESTITUTION, OVERFLOW = 0, 1, 2, 3, 4, 5

# the contact models (the ``code`` argument and the result's MODEL entry)
FRICTIONLESS, STICKING = 0, 1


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


# -- the pack of one robot and the scratch of the lanes ---------------------------------------
@nb.njit(inline="always", **_JIT)
def _pack_offsets(n):
    """Offsets in the pack (see :func:`build_pack`): I, b, K, d, m_i, b', e, N, its end."""
    oI = 3
    ob = oI + n
    oK = ob + n
    od = oK + n * n
    om = od + n * n
    obp = om + n
    oe = obp + n
    oN = oe + n
    return oI, ob, oK, od, om, obp, oe, oN, oN + n * n


def build_pack(robot) -> np.ndarray:
    """The impact kernels' constants of one robot, in the layout :func:`approach` reads.

    (n, m, off-line COMs 1/0, I (n), b (n), K (n*n), d = c - b (n*n), m_i (n), b' (n),
    e (n), N (n*n)). b', e and N (the flight mass matrix's off-line terms) are zeros, and
    unread, for a robot whose centres of mass lie on the links' lines. Read only: the
    kernels' scratch is separate (:func:`one_state_scratch`, or the batch's own).
    """
    n = robot.n
    b = robot.barycentric_offsets
    d = robot.com_offsets - b[None, :]
    off = bool(robot.has_com_offset)
    zero = np.zeros(n)
    parts = [[n, robot.total_mass, 1.0 if off else 0.0], robot.inertias, b,
             robot.flight_inertia_coeffs.ravel(), d.ravel(), robot.masses,
             robot.barycentric_perpendicular_offsets if off else zero,
             robot.perpendicular_offsets if off else zero,
             robot.flight_skew_coeffs.ravel() if off else np.zeros(n * n)]
    return np.concatenate(parts)


# The scratch S (scratch_rows(n), _LANES), a column per state: cos theta_j (n rows), sin
# theta_j (n), M and then its Cholesky factor (n * n), X = M^-1 J_cm^T (2 n, interleaved:
# column c of row i at 2 i + c), then a row for each per-state number below (at 4 n + n * n
# + its index).
(_VFX, _VFY, _KE, _A00, _A01, _A11, _FX, _FY, _CHECK, _E, _MU,
 _GX, _GY, _PX, _PY, _RX, _RY) = range(17)


@nb.njit(inline="always", **_JIT)
def scratch_rows(n):
    """Rows of the scratch (its length for one lane)."""
    return 4 * n + n * n + 17


_LANES = 1  # states computed at once by the source below; _compile makes the block version


# -- the map, in plain Python (paper.md eq. 12-22) --------------------------------------------
def approach(TH, OM, VV, r0, P, S, OUT):
    """cos and sin of every link and the foot tip's velocity before, of the states r0 ..
    r0 + _LANES - 1 (eq. 12: v_foot- = v_cm - J_cm omega, J_cm's columns b_j u'(theta_j)).

    TH, OM (B*n), VV (B*2) and OUT (B*result_size(n)) are flat arrays of a batch of B
    states: no array view per state, so no reference counting (atomic, and contended
    between threads) in the loop. P is the pack, S the scratch (scratch_rows(n), _LANES):
    2-D (a flat scratch with offsets measured 1.2x slower in the blocks). The check
    row sums the inputs: it is not finite where an input is not. Writes FOOT_VEL_MINUS."""
    L = _LANES
    n = int(P[0])
    _, ob, _, _, _, obp, _, _, _ = _pack_offsets(n)
    off = P[2] != 0.0
    oc = 0  # rows: cos theta_j
    os = n  # sin theta_j
    q = 4 * n + n * n
    vfx, vfy, chk = q + _VFX, q + _VFY, q + _CHECK
    for w in range(L):
        r = r0 + w
        S[chk, w] = VV[2 * r] + VV[2 * r + 1]
        S[vfx, w] = VV[2 * r]
        S[vfy, w] = VV[2 * r + 1]
    for j in range(n):
        bj = P[ob + j]
        bpj = P[obp + j]
        for w in range(L):
            t = TH[(r0 + w) * n + j]
            wj = OM[(r0 + w) * n + j]
            c = np.cos(t)
            s = np.sin(t)
            S[oc + j, w] = c
            S[os + j, w] = s
            S[chk, w] += t + wj
            S[vfx, w] += bj * s * wj
            S[vfy, w] -= bj * c * wj
        if off:  # J_cm's columns gain -b'_j u(theta_j)
            for w in range(L):
                wj = OM[(r0 + w) * n + j]
                S[vfx, w] += bpj * S[oc + j, w] * wj
                S[vfy, w] += bpj * S[os + j, w] * wj
    for w in range(L):
        o = (r0 + w) * (3 * n + 12) + n
        OUT[o + FOOT_VEL_MINUS] = S[vfx, w]
        OUT[o + FOOT_VEL_MINUS + 1] = S[vfy, w]


def cholesky_lanes(S, oM, n):
    """Each lane's M = L L^T in place (the lower triangle of S[oM + j n + k, w]),
    1 / L_jj on the diagonal: the arithmetic of :func:`jumpbot.kernels.chain.cholesky_factor`
    (which factors one matrix), lane by lane."""
    L = _LANES
    for j in range(n):
        djj = oM + j * n + j
        for k in range(j):
            for w in range(L):
                S[djj, w] -= S[oM + (j * n + k), w] * S[oM + (j * n + k), w]
        for w in range(L):
            S[djj, w] = 1.0 / np.sqrt(S[djj, w])
        for i in range(j + 1, n):
            dij = oM + i * n + j
            for k in range(j):
                for w in range(L):
                    S[dij, w] -= S[oM + (i * n + k), w] * S[oM + (j * n + k), w]
            for w in range(L):
                S[dij, w] *= S[djj, w]


def substitute_lanes(S, oM, n, oX, col):
    """Solve L L^T y = b in place, b = column ``col`` of X (S[oX + 2 i + col, w]),
    L from :func:`cholesky_lanes`: :func:`jumpbot.kernels.chain.cholesky_substitute`'s
    arithmetic, lane by lane."""
    L = _LANES
    for i in range(n):
        xi = oX + 2 * i + col
        for k in range(i):
            for w in range(L):
                S[xi, w] -= S[oM + (i * n + k), w] * S[oX + (2 * k + col), w]
        for w in range(L):
            S[xi, w] *= S[oM + (i * n + i), w]
    for i in range(n - 1, -1, -1):
        xi = oX + 2 * i + col
        for k in range(i + 1, n):
            for w in range(L):
                S[xi, w] -= S[oM + (k * n + i), w] * S[oX + (2 * k + col), w]
        for w in range(L):
            S[xi, w] *= S[oM + (i * n + i), w]


def response(TH, OM, VV, r0, P, S, code, OUT):
    """The impulse and the state after, of the states r0 .. r0 + _LANES - 1 (after
    :func:`approach`, whose foot velocities and cos/sin it reads from the scratch).

    In the flight coordinates x = (v_cm, omega), D = blockdiag(m I_2, M(theta)) (eq. 2),
    J = [I_2, -J_cm] and A = J D^-1 J^T = I_2 / m + J_cm X, X = M^-1 J_cm^T:

    * frictionless (``code`` FRICTIONLESS, eq. 21): F = (0, -(1 + e) v_foot,n- / A_11),
      e from the scratch's _E row;
    * sticking (STICKING): A F = -v_foot- (plastic: the foot tip stops);

    then x+ = x- + D^-1 J^T F (eq. 22): v_cm+ = v_cm- + F / m, omega+ = omega- - X F; the
    foot tip's velocity after, v_foot- + A F; the kinetic energies (K+ - K- is the work of
    the impulse, F . (v_foot- + v_foot+) / 2); the joint impulses R_j = sum_{i > j} m_i dv_i.
    Writes every part of OUT's rows but REQUIRED_FRICTION and FEASIBLE (:func:`friction`).
    The check row becomes nan where a result is not finite.
    """
    L = _LANES
    n = int(P[0])
    m = P[1]
    oI, ob, oK, od, om, obp, oe, oN, _ = _pack_offsets(n)
    off = P[2] != 0.0
    size = 3 * n + 12
    oc = 0  # cos theta_j; later dv_j's x part
    os = n  # sin theta_j; later dv_j's y part
    oM = os + n
    oX = oM + n * n
    q = oX + 2 * n
    ke, chk = q + _KE, q + _CHECK
    a00, a01, a11, fx, fy = q + _A00, q + _A01, q + _A11, q + _FX, q + _FY
    # M(theta) (eq. 2; the lower triangle, all the Cholesky factor reads) and the kinetic
    # energy before, 1/2 m v^2 + sum_j omega_j (sum_{k<j} M_jk omega_k + 1/2 M_jj omega_j)
    for w in range(L):
        vx = VV[2 * (r0 + w)]
        vy = VV[2 * (r0 + w) + 1]
        S[ke, w] = 0.5 * m * (vx * vx + vy * vy)
    for j in range(n):
        for k in range(j):
            Kjk = P[oK + j * n + k]
            Njk = P[oN + j * n + k]
            mjk = oM + j * n + k
            for w in range(L):
                Mjk = Kjk * (S[oc + j, w] * S[oc + k, w] + S[os + j, w] * S[os + k, w])
                if off:
                    Mjk += Njk * (S[os + j, w] * S[oc + k, w] - S[oc + j, w] * S[os + k, w])
                S[mjk, w] = Mjk
                S[ke, w] += Mjk * OM[(r0 + w) * n + j] * OM[(r0 + w) * n + k]
        Mjj = P[oK + j * n + j] + P[oI + j]
        for w in range(L):
            wj = OM[(r0 + w) * n + j]
            S[oM + (j * n + j), w] = Mjj
            S[ke, w] += 0.5 * Mjj * wj * wj
    # X = M^-1 J_cm^T; the frictionless impulse is normal, so only X's normal column
    cholesky_lanes(S, oM, n)
    for col in range(1 if code == FRICTIONLESS else 0, 2):
        for i in range(n):
            bi = P[ob + i]
            bpi = P[obp + i]
            xi = oX + 2 * i + col
            for w in range(L):
                S[xi, w] = bi * (S[oc + i, w] if col == 1 else -S[os + i, w])
            if off:
                for w in range(L):
                    S[xi, w] -= bpi * (S[os + i, w] if col == 1 else S[oc + i, w])
        substitute_lanes(S, oM, n, oX, col)
    # A = I_2 / m + J_cm X (eq. 21's n^T J D^-1 J^T n in its 2 x 2 form)
    for w in range(L):
        S[a00, w] = 1.0 / m
        S[a01, w] = 0.0
        S[a11, w] = 1.0 / m
    for j in range(n):
        bj = P[ob + j]
        bpj = P[obp + j]
        for w in range(L):
            jx = -bj * S[os + j, w]
            jy = bj * S[oc + j, w]
            S[a01, w] += jx * S[oX + (2 * j + 1), w]
            S[a11, w] += jy * S[oX + (2 * j + 1), w]
            if code != FRICTIONLESS:
                S[a00, w] += jx * S[oX + 2 * j, w]
        if off:  # J_cm's column j gains -b'_j u(theta_j)
            for w in range(L):
                jx = -bpj * S[oc + j, w]
                jy = -bpj * S[os + j, w]
                S[a01, w] += jx * S[oX + (2 * j + 1), w]
                S[a11, w] += jy * S[oX + (2 * j + 1), w]
                if code != FRICTIONLESS:
                    S[a00, w] += jx * S[oX + 2 * j, w]
    # the impulse, and what follows from it
    for w in range(L):
        vfx = S[q + _VFX, w]
        vfy = S[q + _VFY, w]
        A00 = S[a00, w]
        A01 = S[a01, w]
        A11 = S[a11, w]
        if code == FRICTIONLESS:  # eq. 21: lambda = -(1+e) n^T J x- / (n^T A n)
            Fx = 0.0
            Fy = -(1.0 + S[q + _E, w]) * vfy / A11
        else:  # sticking: A F = -J x-
            det = A00 * A11 - A01 * A01
            Fx = -(A11 * vfx - A01 * vfy) / det
            Fy = -(-A01 * vfx + A00 * vfy) / det
        S[fx, w] = Fx
        S[fy, w] = Fy
        o = (r0 + w) * size + n
        OUT[o + COM_VEL_PLUS] = VV[2 * (r0 + w)] + Fx / m
        OUT[o + COM_VEL_PLUS + 1] = VV[2 * (r0 + w) + 1] + Fy / m
        OUT[o + IMPULSE] = Fx
        OUT[o + IMPULSE + 1] = Fy
        vpx = vfx + A00 * Fx + A01 * Fy
        vpy = vfy + A01 * Fx + A11 * Fy
        OUT[o + FOOT_VEL_PLUS] = vpx
        OUT[o + FOOT_VEL_PLUS + 1] = vpy
        OUT[o + KINETIC_ENERGY_BEFORE] = S[ke, w]
        # the work of the impulse: K+ - K- = F . (v_foot- + v_foot+) / 2
        kp = S[ke, w] + 0.5 * (Fx * (vfx + vpx) + Fy * (vfy + vpy))
        OUT[o + KINETIC_ENERGY_AFTER] = kp
        OUT[o + EFFECTIVE_MASS] = 1.0 / A11
        OUT[o + MODEL] = code
        S[chk, w] = (Fx + Fy + vpx + vpy + kp + OUT[o + EFFECTIVE_MASS]) * 0.0
    # omega+ = omega- - X F; X's rows then hold u'(theta_k) domega_k, and g = sum_k b_k
    # u'(theta_k) domega_k. The joint impulses: R_j = sum_{i > j} m_i dv_i, dv_i = dv_cm +
    # sum_k d_ik u'(theta_k) domega_k with d_ik = l_k - b_k (k < i), a_i - b_i (k = i), -b_k
    # (k > i): prefix sums, O(n), with p = sum_{k<i} l_k u'(theta_k) domega_k.
    gx, gy, px, py = q + _GX, q + _GY, q + _PX, q + _PY
    rx, ry = q + _RX, q + _RY
    for w in range(L):
        S[gx, w] = 0.0
        S[gy, w] = 0.0
        S[px, w] = 0.0
        S[py, w] = 0.0
        S[rx, w] = 0.0
        S[ry, w] = 0.0
    for k in range(n):
        bk = P[ob + k]
        for w in range(L):
            dw = S[oX + (2 * k + 1), w] * S[fy, w]
            if code != FRICTIONLESS:
                dw += S[oX + 2 * k, w] * S[fx, w]
            S[chk, w] += dw * 0.0
            OUT[(r0 + w) * size + k] = OM[(r0 + w) * n + k] - dw
            S[oX + 2 * k, w] = S[os + k, w] * dw  # = -sin * domega (domega = -dw)
            S[oX + (2 * k + 1), w] = -S[oc + k, w] * dw
            S[gx, w] += bk * S[oX + 2 * k, w]
            S[gy, w] += bk * S[oX + (2 * k + 1), w]
    if off:  # and the perpendicular offsets: - sum_k f_ik u(theta_k) domega_k, f_ik =
        # e_i delta_ik - b'_k; u(theta_k) domega_k = (X[2k + 1], -X[2k])
        for k in range(n):
            bpk = P[obp + k]
            for w in range(L):
                S[gx, w] -= bpk * S[oX + (2 * k + 1), w]
                S[gy, w] += bpk * S[oX + 2 * k, w]
    for i in range(n):  # dv_i into the cos/sin rows (no longer needed)
        ai = P[od + i * n + i] + P[ob + i]
        ei = P[oe + i]
        for w in range(L):
            S[oc + i, w] = S[fx, w] / m + S[px, w] + ai * S[oX + 2 * i, w] \
                - S[gx, w]
            S[os + i, w] = S[fy, w] / m + S[py, w] + ai * S[oX + (2 * i + 1), w] \
                - S[gy, w]
        if off:
            for w in range(L):
                S[oc + i, w] -= ei * S[oX + (2 * i + 1), w]
                S[os + i, w] += ei * S[oX + 2 * i, w]
        if i + 1 < n:
            li = P[od + (i + 1) * n + i] + P[ob + i]
            for w in range(L):
                S[px, w] += li * S[oX + 2 * i, w]
                S[py, w] += li * S[oX + (2 * i + 1), w]
    for i in range(n - 1, 0, -1):
        mi = P[om + i]
        for w in range(L):
            S[rx, w] += mi * S[oc + i, w]
            S[ry, w] += mi * S[os + i, w]
            S[chk, w] += (S[rx, w] + S[ry, w]) * 0.0
            o = (r0 + w) * size + n + JOINT_IMPULSES + 2 * (i - 1)
            OUT[o] = S[rx, w]
            OUT[o + 1] = S[ry, w]


def friction(S, n, r0, code, OUT):
    """REQUIRED_FRICTION (|F_t| / F_n; inf where F_n <= 0) and FEASIBLE of the states'
    rows, the friction limit from the scratch's _MU row (< 0: none)."""
    L = _LANES
    q = 4 * n + n * n
    for w in range(L):
        o = (r0 + w) * (3 * n + 12) + n
        if code == FRICTIONLESS:
            OUT[o + REQUIRED_FRICTION] = 0.0
            OUT[o + FEASIBLE] = 1.0
        else:
            mu = S[q + _MU, w]
            Fy = OUT[o + IMPULSE + 1]
            ft = abs(OUT[o + IMPULSE])
            OUT[o + REQUIRED_FRICTION] = ft / Fy if Fy > 0.0 else np.inf
            ok = Fy > 0.0
            if mu >= 0.0 and ft > mu * Fy:
                ok = False
            OUT[o + FEASIBLE] = 1.0 if ok else 0.0


def lanes(TH, OM, VV, r0, P, S, code, OUT):
    """The map of states r0 .. r0 + _LANES - 1, their restitution and friction limit
    already in the scratch's _E and _MU rows. Returns False, having written only
    FOOT_VEL_MINUS, where a state is not a plain approaching touchdown (a non-finite input,
    or the foot tip not moving into the ground): the block's caller then runs its states
    one by one, and the one-state caller reads the scratch to name the reason. Afterwards
    the check row is 0.0 where every result is finite."""
    L = _LANES
    n = int(P[0])
    q = 4 * n + n * n
    approach(TH, OM, VV, r0, P, S, OUT)
    ok = True
    for w in range(L):
        if not (np.isfinite(S[q + _CHECK, w]) and S[q + _VFY, w] < 0.0):
            ok = False
    if not ok:
        return False
    response(TH, OM, VV, r0, P, S, code, OUT)
    friction(S, n, r0, code, OUT)
    return True


# -- the compiled versions ------------------------------------------------------------------
def _compile(source, lanes_, inline, **replace):
    """``source`` compiled for ``lanes_`` states at once: the same code object with
    ``_LANES`` (a compile-time constant for numba) and the functions it calls replaced. The
    name gets the lane count: numba's cache files are named by it."""
    g = {**source.__globals__, "_LANES": lanes_, **replace}
    f = types.FunctionType(source.__code__, g, f"{source.__name__}_{lanes_}")
    f.__qualname__ = f"{source.__qualname__}_{lanes_}"
    opts = dict(cache=True, error_model="numpy", fastmath=_FAST)
    return nb.njit(inline="always", **opts)(f) if inline else nb.njit(**opts)(f)


def _lanes_kernel(lanes_):
    # the block's parts inline into it (one call of eight states); one lane's are separate
    # functions, each compiled once (inlined at numba's level, they cost most of its compile)
    inline = lanes_ > 1
    solve = {"cholesky_lanes": _compile(cholesky_lanes, lanes_, inline),
             "substitute_lanes": _compile(substitute_lanes, lanes_, inline)}
    parts = {"approach": _compile(approach, lanes_, inline),
             "response": _compile(response, lanes_, inline, **solve),
             "friction": _compile(friction, lanes_, inline)}
    return _compile(lanes, lanes_, False, **parts)


BLOCK = 8  # states per block of the batch kernel (one AVX-512 register of float64)
_impact_1 = _lanes_kernel(1)
_impact_block = _lanes_kernel(BLOCK)


@nb.njit(inline="always", **_JIT)
def _one(TH, OM, VV, r, P, S, e, mu, code, OUT):
    """State r of a batch alone (scratch S (scratch_rows(n), 1)). Returns its status."""
    q = 4 * int(P[0]) + int(P[0]) ** 2
    S[q + _E, 0] = e
    S[q + _MU, 0] = mu
    if not _impact_1(TH, OM, VV, r, P, S, code, OUT):
        return NONFINITE if not np.isfinite(S[q + _CHECK, 0]) else SEPARATING
    return OK if S[q + _CHECK, 0] == 0.0 else OVERFLOW


_IN = nb.types.Array(nb.float64, 1, "C", readonly=True)  # writable inputs convert; a
# Trajectory's rows (read-only) would otherwise miss this path for the batch kernel's
@nb.njit(inline="always", **_JIT)
def _single(theta, omega, v, pack, S, code, e, mu, out):
    n = int(pack[0])
    if theta.shape[0] != n or omega.shape[0] != n or v.shape[0] != 2 \
            or out.shape[0] != 3 * n + 12 or S.shape[0] != scratch_rows(n):
        return SHAPE
    if not (0.0 <= e <= 1.0):
        return RESTITUTION
    return _one(theta, omega, v, 0, pack, S, e, mu, code, out)


_SCRATCH = nb.float64[:, ::1]
_SIG1 = nb.int64(_IN, _IN, _IN, nb.float64[::1], _SCRATCH, nb.int64, nb.float64, nb.float64,
                 nb.float64[::1])


def one_state_scratch(n: int) -> np.ndarray:
    """The scratch of the single-state kernel, (scratch_rows(n), 1): one per robot (its
    packs) or per run; the kernel writes it (under the GIL: it is compiled without
    ``nogil``), so threads do not share one."""
    return np.zeros((scratch_rows(n), 1))


@nb.njit(_SIG1, **_JIT)
def impact_one(theta, omega, v, pack, scratch, code, e, mu, out):
    """One impact (the single-state fast path) into the result row ``out``, with the
    caller's ``scratch`` (:func:`one_state_scratch`): ``code`` FRICTIONLESS (restitution
    ``e``; ``mu`` unused) or STICKING (plastic: ``e`` = 0; ``mu`` < 0: no friction limit,
    the public caller passes -1 for None and sends a user's negative mu to the checked
    path). One entry point for both maps, so that the map's code is compiled once. Status
    OK, NONFINITE, SEPARATING (the foot not moving into the ground), SHAPE (wrong sizes),
    RESTITUTION (e outside [0, 1]) or OVERFLOW; every status but OK and SEPARATING sends the public caller to the checked
    path, which names the problem."""
    return _single(theta, omega, v, pack, scratch, code, e, mu, out)


# -- a batch --------------------------------------------------------------------------------
@nb.njit(inline="always", **_JIT)
def _impact_range(TH, OM, VV, pack, e, mu, code, OUT, status, n, lo, hi):
    """States lo..hi-1 of a batch, in blocks of BLOCK lanes where they are plain
    touchdowns, otherwise one by one."""
    S = np.empty((scratch_rows(n), BLOCK))  # private scratch per chunk
    S1 = np.empty((scratch_rows(n), 1))
    q = 4 * n + n * n
    i = lo
    while i + BLOCK <= hi:
        for w in range(BLOCK):
            S[q + _E, w] = e[i + w]
            S[q + _MU, w] = mu[i + w]
        if _impact_block(TH, OM, VV, i, pack, S, code, OUT):
            for w in range(BLOCK):
                status[i + w] = OK if S[q + _CHECK, w] == 0.0 else OVERFLOW
        else:
            for k in range(i, i + BLOCK):
                status[k] = _one(TH, OM, VV, k, pack, S1, e[k], mu[k], code, OUT)
        i += BLOCK
    for k in range(i, hi):
        status[k] = _one(TH, OM, VV, k, pack, S1, e[k], mu[k], code, OUT)


@nb.njit(parallel=True, **_JIT)
def _impact_batch(theta, omega, v, pack, e, mu, code, out, status, nchunk):
    B, n = theta.shape
    if n != int(pack[0]) or omega.shape[1] != n or v.shape[1] != 2:
        status[:] = SHAPE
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
        status[:] = SHAPE
        return
    TH, OM, VV = theta.reshape(B * n), omega.reshape(B * n), v.reshape(B * 2)
    _impact_range(TH, OM, VV, pack, e, mu, code, out.reshape(B * out.shape[1]), status, n, 0, B)


SERIAL_MAX_BATCH = 64  # batches up to this size run without threads


def run_batch(theta, omega, v, pack, e, mu, code, out, status):
    """The impacts of a batch: theta, omega (B, n), v (B, 2), e and mu (B,), ``code`` the
    model; writes the rows of ``out`` (B, result_size(n)) and ``status`` (B,) (int64).

    One fixed argument type (C-contiguous, writable float64), so that numba compiles the
    kernel once (and caches it) whatever views the caller has."""
    args = [np.require(a, np.float64, ["C", "W"]) for a in (theta, omega, v, e, mu)]
    nchunk = max(1, min(theta.shape[0] // 64, 4 * nb.get_num_threads()))
    kernel = _impact_batch_serial if theta.shape[0] <= SERIAL_MAX_BATCH else _impact_batch
    kernel(args[0], args[1], args[2], pack, args[3], args[4], code, out, status, nchunk)
