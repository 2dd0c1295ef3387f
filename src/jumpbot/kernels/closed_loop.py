"""Compiled (numba) right-hand side and integrator of a tracking simulation.

Everything a built-in tracking run needs inside the integration loop lives here, so that
one step costs no Python: the joint-space terms of the plant and of the controller's
model (built on :func:`.chain.chain_terms`), the fuzzy basis, the three built-in control
laws, the reference program (:mod:`.references`), friction, the servo limits and an embedded
Dormand-Prince 5(4) integrator with events (:mod:`.dopri`). The control laws are written
only here (:func:`control_law`); the Python controllers of :mod:`jumpbot.control` call it
for the SciPy path, whose plant is :class:`jumpbot.control.JointSpaceModel` (checked against
Pinocchio); tests/test_tracking.py checks this integrator against ``scipy.integrate.solve_ivp``
(DOP853) on that Python right-hand side.

Coordinates. s = (theta_1, q_1, ..., q_{n-1}) with theta = E s, E the n x n lower-triangular
matrix of ones (theta_i = theta_1 + q_1 + ... + q_{i-1}). In s the absolute-angle equations
M alpha + h + G = S^T tau become  M_s s'' + b_s = (0, tau)  with M_s = E^T M E and
b_s = E^T (h + G), because S E = [0 | I]. ``lo = 1`` holds theta_1 (flat foot): the
joint-space terms are the lower-right block. ``lo = 0`` (pinned stance, flight: link 1 is a
passive, unactuated coordinate) eliminates theta_1'' from the first row, giving the
Schur complement  M_q = M_qq - M_q1 M_11^-1 M_1q,  b_q = b_q - M_q1 M_11^-1 b_1.

Parameters: one tuple of type :data:`PARAMS`, built and laid out by :func:`pack` (nothing
outside this module indexes into it). The closed loop is a system of the event-locating
integrator of :mod:`.dopri` (:func:`rhs`, :func:`guard`, :func:`reset`): its guards are the
reference program's switch triggers (:mod:`.references`).
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba import types

from . import dopri
from . import references as refs
from . import servo as _servo
from .chain import chain_terms, cholesky_solve

_JIT = dict(cache=True, fastmath=False, error_model="numpy")

PD, COMPUTED_TORQUE, HYBRID = 0, 1, 2
MF_SIG_DOWN, MF_GAUSS, MF_SIG_UP = 0, 1, 2


@nb.njit(**_JIT)
def _mv_into(A, x, out, r0=0):
    """out = A[r0:, :] @ x without BLAS (tiny matrices)."""
    for i in range(out.shape[0]):
        acc = 0.0
        for j in range(x.shape[0]):
            acc += A[r0 + i, j] * x[j]
        out[i] = acc


@nb.njit(**_JIT)
def _mv(A, x, r0=0):
    """(A[r0:, :] @ x) without BLAS (tiny matrices)."""
    out = np.zeros(A.shape[0] - r0)
    _mv_into(A, x, out, r0)
    return out


@nb.njit(**_JIT)
def _take(ws, o, k):
    """The next k entries of the scratch array, and the new offset."""
    return ws[o:o + k], o + k


@nb.njit(**_JIT)
def workspace_size(n, R):
    """Length of the scratch array :func:`evaluate` needs."""
    return 9 * (n + 1) * (n + 1) + 43 * n + 4 * n * R + 64


@nb.njit(**_JIT)
def _terms_ws(s, sd, K, I, gb, lo, Mq, bq, Ms, bs, w):
    """joint_terms on the scratch array w (no allocation)."""
    n = s.shape[0]
    theta = w[0:n]
    omega = w[n:2 * n]
    r = w[2 * n:3 * n]
    tau0 = w[3 * n:4 * n - 1]
    M = w[4 * n:4 * n + n * n].reshape((n, n))
    C = w[4 * n + n * n:4 * n + n * n + (n + 1) * (n + 1)].reshape((n + 1, n + 1))
    theta[0] = s[0]
    omega[0] = sd[0]
    for i in range(1, n):
        theta[i] = theta[i - 1] + s[i]
        omega[i] = omega[i - 1] + sd[i]
    for i in range(n - 1):
        tau0[i] = 0.0
    chain_terms(theta, omega, tau0, 0.0, K, I, gb, 0, M, r)
    # suffix sums: (E^T M E)_ab = sum_{i>=a, j>=b} M_ij ; (E^T x)_a = sum_{i>=a} x_i
    for a in range(n + 1):
        C[a, n] = 0.0
        C[n, a] = 0.0
    for a in range(n - 1, -1, -1):
        for b in range(n - 1, -1, -1):
            C[a, b] = M[a, b] + C[a + 1, b] + C[a, b + 1] - C[a + 1, b + 1]
    acc = 0.0
    for a in range(n - 1, -1, -1):
        acc += -r[a]
        bs[a] = acc
        for b in range(n):
            Ms[a, b] = C[a, b]
    m = n - 1
    for i in range(m):
        bq[i] = bs[i + 1]
        for j in range(m):
            Mq[i, j] = Ms[i + 1, j + 1]
    if lo == 0:
        for i in range(m):
            f = Ms[i + 1, 0] / Ms[0, 0]
            bq[i] -= f * bs[0]
            for j in range(m):
                Mq[i, j] -= f * Ms[0, j + 1]


@nb.njit(**_JIT)
def joint_terms(s, sd, K, I, gb, lo, Mq, bq, Ms, bs):
    """Fill Ms (n x n), bs (n) in s coordinates and Mq, bq (n-1) in joint space."""
    n = s.shape[0]
    _terms_ws(s, sd, K, I, gb, lo, Mq, bq, Ms, bs, np.empty(workspace_size(n, 0)))


@nb.njit(**_JIT)
def _log_mu(kind, c, a, x):
    if kind == MF_GAUSS:
        return -a * (x - c) * (x - c)
    z = a * (x - c)
    if kind == MF_SIG_DOWN:
        z = -z
    # log(1 / (1 + exp(-z))), stable for large |z|
    if z > 0:
        return -np.log1p(np.exp(-z))
    return z - np.log1p(np.exp(z))


@nb.njit(**_JIT)
def fuzzy_basis(x, kind, center, a, out):
    """zeta_j = prod_i mu_j(x_i) / sum_k prod_i mu_k(x_i), computed in log space."""
    R = kind.shape[0]
    lmax = -np.inf
    for j in range(R):
        s = 0.0
        for i in range(x.shape[0]):
            s += _log_mu(int(kind[j]), center[j], a[j], x[i])
        out[j] = s
        if s > lmax:
            lmax = s
    tot = 0.0
    for j in range(R):
        out[j] = np.exp(out[j] - lmax)
        tot += out[j]
    for j in range(R):
        out[j] /= tot


@nb.njit(**_JIT)
def servo_clip(tau, w, stall, w0):
    """The delivered torque: the command clipped to the servo's limits (:mod:`.servo`)."""
    return min(max(tau, _servo.lower(w, stall, w0)), _servo.upper(w, stall, w0))


@nb.njit(inline="always", **_JIT)
def joint_torques(s, sd, tau_cmd, servo, stall, w0, visc, coul, eps, stops, lower, upper, kst,
                  cst, tau, tstop, tnet):
    """The plant's joints (the one definition, for tracking and whole jumps): the delivered
    torque tau (the command through the servo limits when ``servo`` = 1), joint friction
    visc qd + coul tanh(qd / eps) against it and, with ``stops`` = 1, the joint stops'
    spring and damper beyond the limits (:mod:`jumpbot.joint_stops`); tnet = tau - friction
    + tau_stop is what acts on the links. s, sd (n,) = (theta_1, q) and rates; tau_cmd, tau,
    tstop, tnet (m,). Returns (friction power, stop damper power, stop spring energy)."""
    p_fric = 0.0
    p_stop = 0.0
    e_stop = 0.0
    for i in range(s.shape[0] - 1):
        w = sd[1 + i]
        tau[i] = tau_cmd[i]
        if servo == 1:
            tau[i] = servo_clip(tau_cmd[i], w, stall[i], w0[i])
        fr = visc[i] * w + coul[i] * np.tanh(w / eps)
        ts = 0.0
        if stops == 1:
            dhi = s[1 + i] - upper[i]
            dlo = lower[i] - s[1 + i]
            if dhi > 0.0:
                ts = -kst[i] * dhi - cst[i] * w
                e_stop += 0.5 * kst[i] * dhi * dhi
                p_stop += cst[i] * w * w
            elif dlo > 0.0:
                ts = kst[i] * dlo - cst[i] * w
                e_stop += 0.5 * kst[i] * dlo * dlo
                p_stop += cst[i] * w * w
        tstop[i] = ts
        tnet[i] = tau[i] - fr + ts
        p_fric += fr * w
    return p_fric, p_stop, e_stop


@nb.njit(inline="always", **_JIT)
def plant_accelerations(lo, tnet, bq, bs, Mq, Ms, sdd):
    """The plant's accelerations sdd (n,) in s = (theta_1, q) from the net joint
    torques tnet (m,) and the terms of :func:`_terms_ws` (Mq, bq with link 1 held when
    ``lo`` = 1; Ms, bs of the whole chain otherwise, link 1 unactuated). Returns the torque
    the ground must give link 1 to hold it (lo = 1; the theta_1 row's residual, read before
    Mq is factored in place), else 0."""
    m = tnet.shape[0]
    n = m + 1
    tg = 0.0
    if lo == 1:
        for i in range(m):
            sdd[i + 1] = tnet[i] - bq[i]
        sdd[0] = 0.0
        tg = bs[0]
        cholesky_solve(Mq, sdd[1:], 0)
        for j in range(n):
            tg += Ms[0, j] * sdd[j]
    else:
        sdd[0] = -bs[0]
        for i in range(m):
            sdd[i + 1] = tnet[i] - bs[i + 1]
        cholesky_solve(Ms, sdd, 0)
    return tg


NO_COULOMB = 2.0
"""Friction mode of a joint without Coulomb friction (exact friction, see :func:`pack`)."""


@nb.njit(**_JIT)
def _stuck_accelerations(lo, tnet, bq, bs, Mq, Ms, sdd, modes, hold, w):
    """:func:`plant_accelerations` with the joints whose mode is 0 (stuck by Coulomb
    friction) locked: their rows and columns of the mass matrix replaced by the identity,
    so their accelerations are 0 and the others' follow from the reduced system; hold (m,)
    gets, for each locked joint, the friction torque that holds it, the residual of its own
    row (tnet - b - M sdd)_i (0 for the others). w: scratch of (n + 1)^2 numbers."""
    m = tnet.shape[0]
    n = m + 1
    if lo == 1:
        N, k0, A, r = m, 0, Mq, sdd[1:]
        sdd[0] = 0.0
        for i in range(m):
            r[i] = tnet[i] - bq[i]
    else:
        N, k0, A, r = n, 1, Ms, sdd
        r[0] = -bs[0]
        for i in range(m):
            r[i + 1] = tnet[i] - bs[i + 1]
    Mc = w[:N * N].reshape((N, N))
    rc = w[N * N:N * N + N]
    for i in range(N):
        rc[i] = r[i]
        for j in range(N):
            Mc[i, j] = A[i, j]
    for i in range(m):
        if modes[i] == 0.0:
            k = k0 + i
            for j in range(N):
                A[k, j] = 0.0
                A[j, k] = 0.0
            A[k, k] = 1.0
            r[k] = 0.0
    cholesky_solve(A, r, 0)
    for i in range(m):
        hold[i] = 0.0
        if modes[i] == 0.0:
            k = k0 + i
            acc = rc[k]
            for j in range(N):
                acc -= Mc[k, j] * r[j]
            hold[i] = acc


@nb.njit(inline="always", **_JIT)
def _memo_store(t, y, fv, m):
    o = 2 * m
    fv[o] = t
    fv[o + 1] = 1.0
    for i in range(y.shape[0]):
        fv[o + 2 + i] = y[i]


@nb.njit(inline="always", **_JIT)
def _memo_hit(t, y, fv, m):
    """True when fv's holding torques are :func:`evaluate`'s for exactly (t, y) (the guards
    at the integrator's stages reuse the stage's own evaluation)."""
    o = 2 * m
    if fv[o + 1] != 1.0 or fv[o] != t:
        return False
    for i in range(y.shape[0]):
        if fv[o + 2 + i] != y[i]:
            return False
    return True


@nb.njit(inline="always", **_JIT)
def control_law(s, sd, W, qr, vr, ar, ff, hff, mats, vecs, ints, ws, tau_cmd, dW, rho_hat,
                a_c):
    """The built-in control laws, on the controller's own model (the one definition).

    s, sd (n,): (theta_1, q) and rates; W (m, R): adaptive weights (R = 0 without);
    qr, vr, ar (m,): the reference; ff (m,), hff: the reference's feed-forward torque and
    whether it has one now (:func:`..references.feedforward`; the PD law uses it in place
    of its gravity compensation). Fills tau_cmd, dW (m, R), rho_hat, a_c (m,).
    ``ws``: scratch of length workspace_size(n, R).
    """
    n = ints[0]
    lo = ints[1]
    ckind = ints[2]
    R_ = ints[5]
    m = n - 1
    Kmo, Kp, Kv, P, Ginv = mats[1], mats[2], mats[3], mats[4], mats[5]
    Imo, gbmo = vecs[2], vecs[3]
    sc = vecs[8]
    o = 0
    e, o = _take(ws, o, m)
    ed, o = _take(ws, o, m)
    v, o = _take(ws, o, m)
    tmp, o = _take(ws, o, m)
    yB, o = _take(ws, o, m)
    gy, o = _take(ws, o, m)
    bq, o = _take(ws, o, m)
    bs, o = _take(ws, o, n)
    z0, o = _take(ws, o, n)
    x, o = _take(ws, o, 2 * m)
    zeta, o = _take(ws, o, R_)
    GW, o = _take(ws, o, m * R_)
    GW = GW.reshape((m, R_))
    Mq, o = _take(ws, o, m * m)
    Mq = Mq.reshape((m, m))
    Ms, o = _take(ws, o, n * n)
    Ms = Ms.reshape((n, n))
    wt = ws[o:]
    for i in range(m):
        e[i] = s[1 + i] - qr[i]
        ed[i] = sd[1 + i] - vr[i]
        rho_hat[i] = 0.0
        a_c[i] = 0.0
    if ckind == PD:
        # PD + gravity compensation: tau = G_q(q) - Kp e - Kv e'; with a feed-forward
        # torque (a plan's) tau = tau_ff - Kp e - Kv e'
        if hff:
            for i in range(m):
                bq[i] = ff[i]
        else:
            for i in range(n):
                z0[i] = 0.0
            _terms_ws(s, z0, Kmo, Imo, gbmo, lo, Mq, bq, Ms, bs, wt)
        _mv_into(Kp, e, v)
        _mv_into(Kv, ed, tmp)
        for i in range(m):
            tau_cmd[i] = bq[i] - v[i] - tmp[i]
        return
    _terms_ws(s, sd, Kmo, Imo, gbmo, lo, Mq, bq, Ms, bs, wt)
    _mv_into(Kv, ed, v)
    _mv_into(Kp, e, tmp)
    for i in range(m):
        v[i] = ar[i] - v[i] - tmp[i]                  # eq. 26 bracket
    if ckind == HYBRID:
        for i in range(m):
            x[i] = e[i]
            x[m + i] = ed[i]
        fuzzy_basis(x, vecs[9], vecs[10], vecs[11], zeta)
        _mv_into(P, x, yB, m)                         # B^T P x
        for i in range(m):
            acc = 0.0
            for j in range(R_):
                acc += W[i, j] * zeta[j]
            rho_hat[i] = acc                          # eq. 30
            a_c[i] = -sc[4] * (acc + sc[5] * yB[i])   # tau_c = -M rho_hat (eq. 29)
            v[i] += a_c[i]
        # adaptive law dW/dt = Gamma^-1 B^T P x zeta^T with a smooth projection
        if ints[4] == 1:
            _mv_into(Ginv, yB, gy)
            nW2 = 0.0
            inner = 0.0
            for i in range(m):
                for j in range(R_):
                    dW[i, j] = gy[i] * zeta[j]
                    nW2 += W[i, j] * W[i, j]
                    inner += W[i, j] * dW[i, j]
            Wmax, band = sc[2], sc[3]
            if inner > 0.0 and nW2 > band * band:
                c = min(1.0, (nW2 - band * band) / (Wmax * Wmax - band * band))
                den = 0.0
                for i in range(m):
                    for j in range(R_):
                        acc = 0.0
                        for k in range(m):
                            acc += Ginv[i, k] * W[k, j]
                        GW[i, j] = acc
                        den += W[i, j] * acc
                f = c * inner / den
                for i in range(m):
                    for j in range(R_):
                        dW[i, j] -= f * GW[i, j]
        else:
            for i in range(m):
                for j in range(R_):
                    dW[i, j] = 0.0
    _mv_into(Mq, v, tau_cmd)
    for i in range(m):
        tau_cmd[i] += bq[i]


@nb.njit(inline="always", **_JIT)
def evaluate(t, y, dy, aux, mats, vecs, ints, ws, R, Ri, sw):
    """Right-hand side dy = f(t, y) and aux = (tau_cmd, tau, qdd, rho_hat, a_c, q_d, qd_d,
    qdd_d, tau_net), each (m,), tau_net the net torque of each joint on the links (tau less
    friction, a stuck joint's holding torque, plus the stop's); the reference program
    (R, Ri, sw) of :mod:`.references`.

    ``ws`` is scratch space of length workspace_size(n, R) (nothing is allocated here).
    """
    n = ints[0]
    lo = ints[1]
    R_ = ints[5]
    m = n - 1
    Kpl = mats[0]
    Ipl, gbpl = vecs[0], vecs[1]
    visc, coul, stall, w0 = vecs[4], vecs[5], vecs[6], vecs[7]
    sc = vecs[8]
    # carve the scratch array; the control law and then the plant use what is left
    o = 0
    s, o = _take(ws, o, n)
    sd, o = _take(ws, o, n)
    qr, o = _take(ws, o, m)
    vr, o = _take(ws, o, m)
    ar, o = _take(ws, o, m)
    ff, o = _take(ws, o, m)
    rho_hat, o = _take(ws, o, m)
    a_c, o = _take(ws, o, m)
    tau_cmd, o = _take(ws, o, m)
    tau, o = _take(ws, o, m)
    tnet, o = _take(ws, o, m)
    tstop, o = _take(ws, o, m)
    sdd, o = _take(ws, o, n)
    rest = ws[o:]
    for i in range(n):
        s[i] = y[i]
        sd[i] = y[n + i]
    if lo == 1:
        s[0] = sc[0]
        sd[0] = 0.0
    refs.evaluate(R, Ri, sw, t, qr, vr, ar)
    hff = refs.feedforward(R, Ri, sw, t, ff)
    # ---- controller (its own model) ----
    nz = m * R_
    W = y[2 * n:2 * n + nz].reshape((m, R_))
    dW = dy[2 * n:2 * n + nz].reshape((m, R_))
    control_law(s, sd, W, qr, vr, ar, ff, hff, mats, vecs, ints, rest, tau_cmd, dW, rho_hat,
                a_c)
    # ---- servo, friction and the joint stops (plant side) ----
    joint_torques(s, sd, tau_cmd, ints[3], stall, w0, visc, coul, sc[1], ints[6], vecs[12],
                  vecs[13], vecs[14], vecs[15], tau, tstop, tnet)
    exact = ints[7]
    fv = vecs[16]
    mo = y.shape[0] - m    # the friction modes' slots in y (exact Coulomb friction)
    stuck = False
    if exact == 1:         # coul (vecs[5]) is zero then: joint_torques added viscous only
        for i in range(m):
            md = y[mo + i]
            if md == 0.0:
                stuck = True
            elif md != NO_COULOMB:
                tnet[i] -= fv[i] * md          # sliding: c_i against the motion
    # ---- plant ----
    o = 0
    bq, o = _take(rest, o, m)
    bs, o = _take(rest, o, n)
    Mq, o = _take(rest, o, m * m)
    Mq = Mq.reshape((m, m))
    Ms, o = _take(rest, o, n * n)
    Ms = Ms.reshape((n, n))
    _terms_ws(s, sd, Kpl, Ipl, gbpl, lo, Mq, bq, Ms, bs, rest[o:])
    if stuck:
        _stuck_accelerations(lo, tnet, bq, bs, Mq, Ms, sdd, y[mo:mo + m], fv[m:2 * m],
                             rest[o:])
    else:
        plant_accelerations(lo, tnet, bq, bs, Mq, Ms, sdd)
        if exact == 1:
            for i in range(m):
                fv[m + i] = 0.0
    for i in range(n):
        dy[i] = sd[i]
        dy[n + i] = sdd[i]
    if lo == 1:
        dy[0] = 0.0
        dy[n] = 0.0
    for k in range(2 * n + nz, y.shape[0]):
        dy[k] = 0.0
    if exact == 1:
        _memo_store(t, y, fv, m)
    for i in range(m):
        aux[i] = tau_cmd[i]
        aux[m + i] = tau[i]
        aux[2 * m + i] = sdd[i + 1]
        aux[3 * m + i] = rho_hat[i]
        aux[4 * m + i] = a_c[i]
        aux[5 * m + i] = qr[i]
        aux[6 * m + i] = vr[i]
        aux[7 * m + i] = ar[i]
        # the net joint torque on the links: delivered - friction (a stuck joint's hold) + stop
        aux[8 * m + i] = tnet[i] - (fv[m + i] if exact == 1 else 0.0)


# -- the closed loop as a system of the integrator (kernels/dopri.py) ---------------------
PARAMS = types.Tuple((types.UniTuple(dopri.f8m, 6), types.UniTuple(dopri.f8a, 17), dopri.i8a,
                      dopri.f8a, dopri.f8a, dopri.f8a, dopri.i8a, dopri.f8a))
"""(mats, vecs, ints, ws, aux, R, Ri, sw): see :func:`pack`."""
_SIG, _RESET_SIG = dopri.system_signatures(PARAMS)
N_AUX = 9  # aux holds 9 series of m numbers (see evaluate)


@nb.njit(_SIG, **_JIT)
def rhs(t, y, dy, P):
    evaluate(t, y, dy, P[4], P[0], P[1], P[2], P[3], P[5], P[6], P[7])


@nb.njit(inline="always", **_JIT)
def _holds(t, y, P):
    """The holding torques of the stuck joints at (t, y) (P's friction vector), evaluating
    the right-hand side unless its last evaluation was at exactly (t, y)."""
    m = P[2][0] - 1
    fv = P[1][16]
    if not _memo_hit(t, y, fv, m):
        o = 2 * m + 2 + y.shape[0]
        evaluate(t, y, fv[o:o + y.shape[0]], P[4], P[0], P[1], P[2], P[3], P[5], P[6], P[7])
    return fv[m:2 * m]


@nb.njit(_SIG, **_JIT)
def guard(t, y, g, P):
    """The reference program's switch triggers (on the joint angles y[1:n]); with exact
    Coulomb friction one more guard per joint after them: mode x qd while it slides (the
    rate reaching 0) and c - |holding torque| while it is stuck (the holding torque reaching
    the friction limit); both fire on the way down."""
    n = P[2][0]
    refs.triggers(P[5], P[6], P[7], t, y[1:n], g, 0)
    if P[2][7] == 1:
        m = n - 1
        G0 = P[6][0] - 1
        mo = y.shape[0] - m
        fv = P[1][16]
        hold = fv[m:2 * m]
        for i in range(m):
            if y[mo + i] == 0.0:
                hold = _holds(t, y, P)
                break
        for i in range(m):
            md = y[mo + i]
            if md == NO_COULOMB:
                g[G0 + i] = 1.0
            elif md == 0.0:
                g[G0 + i] = fv[i] - abs(hold[i])
            else:
                g[G0 + i] = md * y[n + 1 + i]


@nb.njit(**_JIT)
def settle_friction(t, y, P):
    """Make the friction modes in y consistent at (t, y): a stuck joint whose holding torque
    exceeds its Coulomb limit c_i slides, in the direction of that torque (the one that
    exceeds it most first, then the rest again, as one release changes the others' holding
    torques). Joints without Coulomb friction get NO_COULOMB."""
    m = P[2][0] - 1
    fv = P[1][16]
    mo = y.shape[0] - m
    for i in range(m):
        if fv[i] == 0.0:
            y[mo + i] = NO_COULOMB
    for _ in range(m + 1):
        hold = _holds(t, y, P)
        worst, k = 0.0, -1
        for i in range(m):
            if y[mo + i] == 0.0:
                excess = abs(hold[i]) - fv[i]
                if excess > worst:
                    worst, k = excess, i
        if k < 0:
            return
        y[mo + k] = 1.0 if hold[k] > 0.0 else -1.0


@nb.njit(_RESET_SIG, **_JIT)
def reset(t, y, i, P):
    """Trigger i < G0 starts segment i + 1 of the reference program. With exact Coulomb
    friction, guard G0 + j is joint j's: a sliding joint whose rate reached 0 sticks (its
    rate set to exactly 0) unless holding it needs more than c_j, then it slides the other
    way; a stuck joint whose holding torque reached c_j slides in its direction. The run
    goes on."""
    n = P[2][0]
    m = n - 1
    G0 = P[6][0] - 1
    if i < G0:
        refs.capture(P[5], P[6], P[7], i + 1, t, y[1:n], y[n + 1:2 * n])
        refs.switch(P[7], i + 1, t)
        P[1][16][2 * m + 1] = 0.0     # the right-hand side changed: no memo
        return 0
    j = i - G0
    mo = y.shape[0] - m
    if y[mo + j] == 0.0:
        hold = _holds(t, y, P)
        y[mo + j] = 1.0 if hold[j] > 0.0 else -1.0
    else:
        y[n + 1 + j] = 0.0
        y[mo + j] = 0.0
    settle_friction(t, y, P)
    return 0


def _c(a, dtype=float):  # fresh writable C arrays: one numba type for every case
    return np.array(a, dtype=dtype, order="C", copy=True)


def pack(*, plant, model, lo, law, Kp, Kv, P, Gamma_inv, basis, W_max, W_band,
         compensator_sign, robust_gain, adapt, visc, coul, coulomb_velocity, stall,
         no_load_speed, servo, foot_angle, reference, stops=None):
    """The closed loop's parameters (type :data:`PARAMS`); this function owns the layout.

    plant, model : (K, I, gb) of the true robot and of the controller's model
    lo : 1 flat foot (theta_1 held), 0 link 1 free and unactuated
    law : PD, COMPUTED_TORQUE or HYBRID; Kp, Kv (m, m); P (2m, 2m) and Gamma_inv (m, m)
        of the hybrid law (zeros otherwise); basis = (kinds, centers, slopes) of the fuzzy
        sets (R of them; R = 0 without a compensator)
    visc, coul (m,) joint friction: visc qd + coul tanh(qd / coulomb_velocity); with
        ``coulomb_velocity`` = 0 exact Coulomb friction instead: a joint slides with
        c_i against its motion or sticks while holding it needs at most c_i, the switches
        events of the integrator (:func:`guard`, :func:`reset`; the modes, 1 or -1
        sliding that way, 0 stuck, NO_COULOMB without, are the state's last m entries)
    stall, no_load_speed (m,) servo limits (inf: none)
    reference : (R, Ri) of :func:`jumpbot.kernels.references.pack`
    stops : None, or (lower, upper, k, c) (m,) each: the joint stops in the plant
        (:func:`jumpbot.joint_stops.stop_arrays`)
    """
    Kpl, Ipl, gbpl = plant
    Kmo, Imo, gbmo = model
    n = Kpl.shape[0]
    R = 0 if (law != HYBRID or not basis) else len(basis[0])
    kinds, centers, slopes = basis if R else (np.zeros(1), np.zeros(1), np.ones(1))
    stall = np.where(np.isfinite(stall), stall, 1e300)
    w0 = np.where(np.isfinite(no_load_speed), no_load_speed, 1e300)
    exact = coulomb_velocity == 0.0
    # exact friction: joint_torques's smoothed term gets coul = 0 (and any finite width)
    scalars = [foot_angle, 1.0 if exact else coulomb_velocity, W_max, W_band,
               compensator_sign, robust_gain]
    mats = tuple(_c(a) for a in (Kpl, Kmo, Kp, Kv, P, Gamma_inv))
    m = n - 1
    lower, upper, kst, cst = (np.full(m, -1e300), np.full(m, 1e300), np.zeros(m),
                              np.zeros(m)) if stops is None else stops
    ny = 2 * n + m * R + m
    fric = np.zeros(2 * m + 2 + 2 * ny)     # c (m), holding torques (m), memo, scratch
    if exact:
        fric[:m] = coul
        coul = np.zeros(m)                  # joint_torques then adds the viscous part only
    vecs = tuple(_c(a) for a in (Ipl, gbpl, Imo, gbmo, visc, coul, stall, w0, scalars,
                                 kinds, centers, slopes, lower, upper, kst, cst, fric))
    ints = np.array([n, lo, law, int(servo), int(adapt), R, int(stops is not None),
                     int(exact)], dtype=np.int64)
    ws = np.zeros(workspace_size(n, R))
    aux = np.zeros(N_AUX * (n - 1))
    Rr, Ri = reference
    return (mats, vecs, ints, ws, aux, _c(Rr), _c(Ri, np.int64), refs.new_switch_state())


def n_triggers(P) -> int:
    """Number of guards of the closed loop (the reference program's triggers, then with
    exact Coulomb friction one per joint)."""
    return reference_triggers(P) + (int(P[2][0]) - 1) * int(P[2][7])


def reference_triggers(P) -> int:
    """Number of the reference program's triggers (the first guards)."""
    return int(P[6][0]) - 1


def directions(P) -> np.ndarray:
    out = np.full(n_triggers(P), -1, dtype=np.int64)
    refs.trigger_directions(P[6], out, 0)
    return out


def restart(P) -> None:
    """Put the reference program back at its first segment (before a run)."""
    P[7][:] = refs.new_switch_state()


def solve(P, y0, t_eval, rtol, atol, max_steps, max_events, interpolate=False):
    """Integrate the closed loop (see :func:`jumpbot.kernels.dopri.solver`).

    With exact Coulomb friction (``coulomb_velocity`` = 0 in :func:`pack`) y0 ends in m
    friction-mode slots (their values are ignored: the modes start from y0's joint rates,
    a joint at rest stuck unless holding it needs more than its c_i), and the guards are
    checked at the integrator's stages (dopri ``samples`` = 0), where the holding torques
    are the stage's own evaluation. ``interpolate``: see :func:`jumpbot.kernels.dopri.solver`
    (output samples from the steps' dense output instead of steps landing on each)."""
    restart(P)
    G = n_triggers(P)
    samples = dopri.EVENT_SAMPLES
    if P[2][7] == 1:
        y0 = np.array(y0, dtype=float)
        m = int(P[2][0]) - 1
        n = m + 1
        P[1][16][2 * m + 1] = 0.0
        mo = y0.shape[0] - m
        for i in range(m):
            w = y0[n + 1 + i]
            y0[mo + i] = 0.0 if w == 0.0 else float(np.sign(w))
        settle_friction(float(t_eval[0]), y0, P)
        samples = 0
    return dopri.solver(PARAMS)(rhs, guard, reset, y0, t_eval, rtol, atol, 0.0,
                                int(max_steps), directions(P), np.zeros(G, dtype=np.int64),
                                int(max_events), samples, int(bool(interpolate)), P)


@nb.njit(**_JIT)
def _aux_series(t, Y, P, ev_t, ev_i):
    m = P[2][0] - 1
    out = np.empty((t.shape[0], N_AUX * m))
    dy = np.empty(Y.shape[1])
    k = 0
    for i in range(t.shape[0]):
        while k < ev_t.shape[0] and ev_t[k] <= t[i]:
            if ev_i[k] < P[6][0] - 1:     # friction events change y's modes, not P
                refs.switch(P[7], ev_i[k] + 1, ev_t[k])
            k += 1
        evaluate(t[i], Y[i], dy, P[4], P[0], P[1], P[2], P[3], P[5], P[6], P[7])
        out[i] = P[4]
    return out


def aux_series(t, Y, P, ev_t, ev_i):
    """aux of :func:`evaluate` at every saved state, (len(t), 9 m): (tau_cmd, tau, qdd,
    rho_hat, a_c, q_d, qd_d, qdd_d, tau_net), with the reference program switched at the
    events."""
    restart(P)
    return _aux_series(np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(Y),
                       P, np.ascontiguousarray(ev_t, dtype=float),
                       np.ascontiguousarray(ev_i, dtype=np.int64))


def reference_samples(reference, t, m):
    """The program's (q_d, qd_d, qdd_d) at the times t (no switching: segment 0)."""
    R, Ri = reference
    sw = refs.new_switch_state()
    out = np.empty((3, len(t), m))
    for k, tk in enumerate(np.asarray(t, dtype=float)):
        refs.evaluate(R, Ri, sw, tk, out[0, k], out[1, k], out[2, k])
    return out[0], out[1], out[2]


@nb.njit(**_JIT)
def _control_output(s, sd, W, qr, vr, ar, P, tau, dW, rho_hat, a_c):
    ff = np.zeros(qr.shape[0])
    control_law(s, sd, W, qr, vr, ar, ff, False, P[0], P[1], P[2], P[3], tau, dW, rho_hat,
                a_c)


def control_output(P, s, sd, W, q_d, qd_d, qdd_d):
    """The control law of the pack ``P`` at one state, from Python (the SciPy path).

    Returns (tau (m,), W_dot (m, R), rho_hat (m,), a_c (m,)).
    """
    m = len(s) - 1
    R = int(P[2][5])
    c = np.ascontiguousarray
    out = np.zeros((3, m)), np.zeros((m, R))
    W = c(np.asarray(W, dtype=float).reshape(m, R))
    _control_output(c(s, dtype=float), c(sd, dtype=float), W, c(q_d, dtype=float),
                    c(qd_d, dtype=float), c(qdd_d, dtype=float), P, out[0][0], out[1],
                    out[0][1], out[0][2])
    return out[0][0], out[1], out[0][1], out[0][2]
