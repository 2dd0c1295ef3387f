"""Compiled (numba) right-hand side and integrator of a tracking simulation.

Everything a built-in tracking run needs inside the integration loop lives here, so that
one step costs no Python: the joint-space terms of the plant and of the controller's
model (built on :func:`.chain.chain_terms_into`), the fuzzy basis, the three built-in control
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

Parameters: one :class:`Params` (a named tuple, numba type :data:`PARAMS`), built by
:func:`pack` from a few grouped inputs (the plant, the controller's model, its :class:`Law`,
the plant's :class:`Joints`, the reference program) and read only here; the outputs of each
evaluation come back by name (:func:`read_aux`, :func:`aux_series`, :func:`plant_response`).
Inside, the controller's matrices, vectors and flags sit in the slots named by the ``M_*``,
``V_*``, ``S_*`` and ``I_*`` constants: :func:`control_law` reads them, and
:mod:`.jump` builds its own (mats, vecs, ints) for it in the same slots. The closed loop is a
system of the event-locating integrator of :mod:`.dopri` (:func:`rhs`, :func:`guard`,
:func:`reset`): its guards are the reference program's switch triggers (:mod:`.references`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import NamedTuple

import numba as nb
import numpy as np
from numba import types

from . import dopri
from . import references as refs
from . import servo as _servo
from .chain import chain_terms_into, cholesky_solve

_JIT = dict(cache=True, fastmath=False, error_model="numpy")

PD, COMPUTED_TORQUE, HYBRID = 0, 1, 2
MF_SIG_DOWN, MF_GAUSS, MF_SIG_UP = 0, 1, 2

# -- the slots of (mats, vecs, ints), read by number nowhere else -------------------------
# mats: the plant's and the model's inertia coefficients K, the law's gains and matrices
M_PLANT_K, M_MODEL_K, M_KP, M_KV, M_P, M_GAMMA_INV = range(6)
# vecs: link inertias I and gravity weights gb of the plant and the model, joint friction,
# servo limits, the scalars (S_*), the fuzzy sets, the joint stops, the exact friction's
# vector (Coulomb limits c, holding torques, the right-hand side's memo: see _fric_*)
(V_PLANT_I, V_PLANT_GB, V_MODEL_I, V_MODEL_GB, V_VISC, V_COUL, V_STALL, V_W0, V_SCALARS,
 V_MF_KIND, V_MF_CENTER, V_MF_SLOPE, V_STOP_LOWER, V_STOP_UPPER, V_STOP_K, V_STOP_C,
 V_FRICTION) = range(17)
# vecs[V_SCALARS]: theta_1 of the flat plant, the tanh width of the smoothed Coulomb term,
# the projection radius and band of W, the compensator's sign, the robust gain
S_FOOT_ANGLE, S_COULOMB_WIDTH, S_W_MAX, S_W_BAND, S_SIGN, S_ROBUST_GAIN = range(6)
# ints: links n, link 1 held (lo), the law, servo on, adaptation on, fuzzy sets R, joint
# stops on, exact Coulomb friction on
I_N, I_LO, I_LAW, I_SERVO, I_ADAPT, I_R, I_STOPS, I_EXACT = range(8)
# aux: nine series of m numbers, in this order (read_aux)
AUX_FIELDS = ("tau_command", "tau", "qdd", "rho_hat", "a_c", "q_d", "qd_d", "qdd_d",
              "tau_net")
(A_TAU_COMMAND, A_TAU, A_QDD, A_RHO_HAT, A_A_C, A_Q_D, A_QD_D, A_QDD_D,
 A_TAU_NET) = range(len(AUX_FIELDS))
N_AUX = len(AUX_FIELDS)


class Params(NamedTuple):
    """The closed loop's parameters (numba type :data:`PARAMS`), built by :func:`pack`.

    Attributes
    ----------
    mats : 6 matrices, slots ``M_*``
    vecs : 17 vectors, slots ``V_*``
    ints : (8,) int64, slots ``I_*``
    ws : scratch of :func:`workspace_size` numbers (nothing is allocated in a step)
    aux : (N_AUX m,) the last evaluation's outputs (:func:`read_aux`)
    ref_table, ref_index : the reference program (:func:`.references.pack`)
    ref_switch : its switch state (the segment now running, :func:`.references.new_switch_state`)
    """

    mats: tuple
    vecs: tuple
    ints: np.ndarray
    ws: np.ndarray
    aux: np.ndarray
    ref_table: np.ndarray
    ref_index: np.ndarray
    ref_switch: np.ndarray


class Aux(NamedTuple):
    """What the closed loop computes besides the state's rates, each (m,) or (N, m).

    tau_command, tau : N m, the controller's command and the torque the servo delivers;
    qdd : rad/s^2, the joint accelerations; rho_hat, a_c : the compensator's estimate of the
    uncertainty (eq. 30) and its acceleration (eq. 29; zeros without one); q_d, qd_d, qdd_d :
    the reference; tau_net : N m, the net torque of each joint on the links (tau less
    friction, a stuck joint's holding torque, plus the stop's).
    """

    tau_command: np.ndarray
    tau: np.ndarray
    qdd: np.ndarray
    rho_hat: np.ndarray
    a_c: np.ndarray
    q_d: np.ndarray
    qd_d: np.ndarray
    qdd_d: np.ndarray
    tau_net: np.ndarray


def read_aux(aux, m: int) -> Aux:
    """The named series of ``aux`` (N_AUX m,) or (N, N_AUX m) (views, no copies)."""
    aux = np.asarray(aux)
    return Aux(*(aux[..., k * m:(k + 1) * m] for k in range(N_AUX)))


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
def take(ws, o, k):
    """The next k entries of the scratch array ``ws`` from offset ``o`` (a view), and the
    offset after them: the kernels carve their work arrays out of one scratch array this
    way, so that a step allocates nothing."""
    return ws[o:o + k], o + k


@nb.njit(inline="always", **_JIT)
def carve(ws, n):
    """The work arrays of one evaluation of the closed loop, views into the scratch ``ws``:
    (s, sd (n), qr, vr, ar, tau_ff, rho_hat, a_c, tau_cmd, tau, tau_net, tau_stop (n - 1),
    sdd (n), the rest of ws for the plant). Shared by tracking and the whole-jump kernel."""
    m = n - 1
    o = 0
    s, o = take(ws, o, n)
    sd, o = take(ws, o, n)
    qr, o = take(ws, o, m)
    vr, o = take(ws, o, m)
    ar, o = take(ws, o, m)
    ff, o = take(ws, o, m)
    rho_hat, o = take(ws, o, m)
    a_c, o = take(ws, o, m)
    tau_cmd, o = take(ws, o, m)
    tau, o = take(ws, o, m)
    tnet, o = take(ws, o, m)
    tstop, o = take(ws, o, m)
    sdd, o = take(ws, o, n)
    return s, sd, qr, vr, ar, ff, rho_hat, a_c, tau_cmd, tau, tnet, tstop, sdd, ws[o:]


@nb.njit(**_JIT)
def workspace_size(n, R):
    """Length of the scratch array :func:`evaluate` needs for n links and R fuzzy sets."""
    return 9 * (n + 1) * (n + 1) + 43 * n + 4 * n * R + 64


@nb.njit(**_JIT)
def terms_into(s, sd, K, I, gb, lo, Mq, bq, Ms, bs, w):
    """:func:`joint_terms` with its work arrays carved from the scratch array ``w`` (at
    least workspace_size(n, 0) numbers; nothing is allocated): fills Ms (n, n), bs (n,) in
    s coordinates and Mq (m, m), bq (m,) in joint space from s, sd (n,) and the chain's
    K, I, gb (:func:`.chain.chain_terms_into`); ``lo`` as in the module's docstring."""
    n = s.shape[0]
    theta = w[0:n]
    omega = w[n:2 * n]
    r = w[2 * n:3 * n]
    tau0 = w[3 * n:4 * n - 1]
    M = w[4 * n:4 * n + n * n].reshape((n, n))
    o = 4 * n + n * n + (n + 1) * (n + 1)
    C = w[4 * n + n * n:o].reshape((n + 1, n + 1))
    cs = w[o:o + n]
    sn = w[o + n:o + 2 * n]
    theta[0] = s[0]
    omega[0] = sd[0]
    for i in range(1, n):
        theta[i] = theta[i - 1] + s[i]
        omega[i] = omega[i - 1] + sd[i]
    for i in range(n - 1):
        tau0[i] = 0.0
    chain_terms_into(theta, omega, tau0, 0.0, K, I, gb, M, r, cs, sn)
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
    terms_into(s, sd, K, I, gb, lo, Mq, bq, Ms, bs, np.empty(workspace_size(n, 0)))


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
    torques tnet (m,) and the terms of :func:`terms_into` (Mq, bq with link 1 held when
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


# the exact friction's vector vecs[V_FRICTION] (m joints, ny = len(y)): the Coulomb limits
# c (m), the stuck joints' holding torques (m), the memo of the last evaluation (its time,
# a valid flag, its state: 2 + ny) and a scratch dy for the guards' own evaluations (ny)
@nb.njit(inline="always", **_JIT)
def _fric_size(m, ny):
    return 2 * m + 2 + 2 * ny


@nb.njit(inline="always", **_JIT)
def _fric_holds(fv, m):
    """The stuck joints' holding torques (m,) of the last evaluation (0 for the others)."""
    return fv[m:2 * m]


@nb.njit(inline="always", **_JIT)
def _fric_scratch(fv, m, ny):
    o = 2 * m + 2 + ny
    return fv[o:o + ny]


@nb.njit(inline="always", **_JIT)
def _memo_store(t, y, fv, m):
    o = 2 * m
    fv[o] = t
    fv[o + 1] = 1.0
    for i in range(y.shape[0]):
        fv[o + 2 + i] = y[i]


@nb.njit(inline="always", **_JIT)
def _memo_clear(fv, m):
    """The right-hand side changed (a reference switch): the memo is not valid."""
    fv[2 * m + 1] = 0.0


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
    ``ws``: scratch of length workspace_size(n, R). mats, vecs, ints: the law's slots
    (``M_MODEL_K`` .. ``M_GAMMA_INV``, ``V_MODEL_I``, ``V_MODEL_GB``, ``V_SCALARS`` ..
    ``V_MF_SLOPE``, ``I_N``, ``I_LO``, ``I_LAW``, ``I_ADAPT``, ``I_R``); the other slots are
    not read.
    """
    n = ints[I_N]
    lo = ints[I_LO]
    ckind = ints[I_LAW]
    R_ = ints[I_R]
    m = n - 1
    Kmo, Kp, Kv, P, Ginv = mats[M_MODEL_K], mats[M_KP], mats[M_KV], mats[M_P], mats[M_GAMMA_INV]
    Imo, gbmo = vecs[V_MODEL_I], vecs[V_MODEL_GB]
    sc = vecs[V_SCALARS]
    o = 0
    e, o = take(ws, o, m)
    ed, o = take(ws, o, m)
    v, o = take(ws, o, m)
    tmp, o = take(ws, o, m)
    yB, o = take(ws, o, m)
    gy, o = take(ws, o, m)
    bq, o = take(ws, o, m)
    bs, o = take(ws, o, n)
    z0, o = take(ws, o, n)
    x, o = take(ws, o, 2 * m)
    zeta, o = take(ws, o, R_)
    GW, o = take(ws, o, m * R_)
    GW = GW.reshape((m, R_))
    Mq, o = take(ws, o, m * m)
    Mq = Mq.reshape((m, m))
    Ms, o = take(ws, o, n * n)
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
            terms_into(s, z0, Kmo, Imo, gbmo, lo, Mq, bq, Ms, bs, wt)
        _mv_into(Kp, e, v)
        _mv_into(Kv, ed, tmp)
        for i in range(m):
            tau_cmd[i] = bq[i] - v[i] - tmp[i]
        return
    terms_into(s, sd, Kmo, Imo, gbmo, lo, Mq, bq, Ms, bs, wt)
    _mv_into(Kv, ed, v)
    _mv_into(Kp, e, tmp)
    for i in range(m):
        v[i] = ar[i] - v[i] - tmp[i]                  # eq. 26 bracket
    if ckind == HYBRID:
        for i in range(m):
            x[i] = e[i]
            x[m + i] = ed[i]
        fuzzy_basis(x, vecs[V_MF_KIND], vecs[V_MF_CENTER], vecs[V_MF_SLOPE], zeta)
        _mv_into(P, x, yB, m)                         # B^T P x
        for i in range(m):
            acc = 0.0
            for j in range(R_):
                acc += W[i, j] * zeta[j]
            rho_hat[i] = acc                          # eq. 30
            a_c[i] = -sc[S_SIGN] * (acc + sc[S_ROBUST_GAIN] * yB[i])  # tau_c = -M rho_hat (eq. 29)
            v[i] += a_c[i]
        # adaptive law dW/dt = Gamma^-1 B^T P x zeta^T with a smooth projection
        if ints[I_ADAPT] == 1:
            _mv_into(Ginv, yB, gy)
            nW2 = 0.0
            inner = 0.0
            for i in range(m):
                for j in range(R_):
                    dW[i, j] = gy[i] * zeta[j]
                    nW2 += W[i, j] * W[i, j]
                    inner += W[i, j] * dW[i, j]
            Wmax, band = sc[S_W_MAX], sc[S_W_BAND]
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
def _plant(y, s, sd, tau_cmd, mats, vecs, ints, ws, tau, tstop, tnet, sdd):
    """The plant's side of the loop, for the compiled integrator and the SciPy path alike:
    the joints (:func:`joint_torques`: servo limits, friction, stops), with exact Coulomb
    friction the modes in y's last m entries (a sliding joint gets c_i against its motion,
    a stuck one is locked and its holding torque stored), and the accelerations sdd (n,) of
    the plant's chain. Fills tau, tstop, tnet (m,), sdd; ``ws``: scratch."""
    n = ints[I_N]
    lo = ints[I_LO]
    m = n - 1
    joint_torques(s, sd, tau_cmd, ints[I_SERVO], vecs[V_STALL], vecs[V_W0], vecs[V_VISC],
                  vecs[V_COUL], vecs[V_SCALARS][S_COULOMB_WIDTH], ints[I_STOPS],
                  vecs[V_STOP_LOWER], vecs[V_STOP_UPPER], vecs[V_STOP_K], vecs[V_STOP_C],
                  tau, tstop, tnet)
    exact = ints[I_EXACT]
    fv = vecs[V_FRICTION]
    mo = y.shape[0] - m    # the friction modes' slots in y (exact Coulomb friction)
    stuck = False
    if exact == 1:         # vecs[V_COUL] is zero then: joint_torques added viscous only
        for i in range(m):
            md = y[mo + i]
            if md == 0.0:
                stuck = True
            elif md != NO_COULOMB:
                tnet[i] -= fv[i] * md          # sliding: c_i against the motion
    o = 0
    bq, o = take(ws, o, m)
    bs, o = take(ws, o, n)
    Mq, o = take(ws, o, m * m)
    Mq = Mq.reshape((m, m))
    Ms, o = take(ws, o, n * n)
    Ms = Ms.reshape((n, n))
    terms_into(s, sd, mats[M_PLANT_K], vecs[V_PLANT_I], vecs[V_PLANT_GB], lo, Mq, bq, Ms, bs,
               ws[o:])
    if stuck:
        _stuck_accelerations(lo, tnet, bq, bs, Mq, Ms, sdd, y[mo:mo + m], _fric_holds(fv, m),
                             ws[o:])
    else:
        plant_accelerations(lo, tnet, bq, bs, Mq, Ms, sdd)
        if exact == 1:
            hold = _fric_holds(fv, m)
            for i in range(m):
                hold[i] = 0.0


@nb.njit(inline="always", **_JIT)
def evaluate(t, y, dy, P):
    """Right-hand side dy = f(t, y) of the closed loop with parameters P (:class:`Params`);
    the outputs of :class:`Aux` go to P.aux (:func:`read_aux`). Nothing is allocated: the
    work arrays come from P.ws."""
    mats, vecs, ints, ws = P.mats, P.vecs, P.ints, P.ws
    n = ints[I_N]
    lo = ints[I_LO]
    R_ = ints[I_R]
    m = n - 1
    # carve the scratch array; the control law and then the plant use what is left
    s, sd, qr, vr, ar, ff, rho_hat, a_c, tau_cmd, tau, tnet, tstop, sdd, rest = carve(ws, n)
    for i in range(n):
        s[i] = y[i]
        sd[i] = y[n + i]
    if lo == 1:
        s[0] = vecs[V_SCALARS][S_FOOT_ANGLE]
        sd[0] = 0.0
    refs.evaluate(P.ref_table, P.ref_index, P.ref_switch, t, qr, vr, ar)
    hff = refs.feedforward(P.ref_table, P.ref_index, P.ref_switch, t, ff)
    # ---- controller (its own model) ----
    nz = m * R_
    W = y[2 * n:2 * n + nz].reshape((m, R_))
    dW = dy[2 * n:2 * n + nz].reshape((m, R_))
    control_law(s, sd, W, qr, vr, ar, ff, hff, mats, vecs, ints, rest, tau_cmd, dW, rho_hat,
                a_c)
    # ---- plant: servo, friction, joint stops and the chain ----
    _plant(y, s, sd, tau_cmd, mats, vecs, ints, rest, tau, tstop, tnet, sdd)
    for i in range(n):
        dy[i] = sd[i]
        dy[n + i] = sdd[i]
    if lo == 1:
        dy[0] = 0.0
        dy[n] = 0.0
    for k in range(2 * n + nz, y.shape[0]):
        dy[k] = 0.0
    exact = ints[I_EXACT]
    fv = vecs[V_FRICTION]
    if exact == 1:
        _memo_store(t, y, fv, m)
    hold = _fric_holds(fv, m)
    aux = P.aux
    for i in range(m):
        aux[A_TAU_COMMAND * m + i] = tau_cmd[i]
        aux[A_TAU * m + i] = tau[i]
        aux[A_QDD * m + i] = sdd[i + 1]
        aux[A_RHO_HAT * m + i] = rho_hat[i]
        aux[A_A_C * m + i] = a_c[i]
        aux[A_Q_D * m + i] = qr[i]
        aux[A_QD_D * m + i] = vr[i]
        aux[A_QDD_D * m + i] = ar[i]
        # the net joint torque on the links: delivered - friction (a stuck joint's hold) + stop
        aux[A_TAU_NET * m + i] = tnet[i] - (hold[i] if exact == 1 else 0.0)


# -- the closed loop as a system of the integrator (kernels/dopri.py) ---------------------
PARAMS = types.NamedTuple((types.UniTuple(dopri.f8m, 6), types.UniTuple(dopri.f8a, 17),
                           dopri.i8a, dopri.f8a, dopri.f8a, dopri.f8a, dopri.i8a, dopri.f8a),
                          Params)
"""The numba type of :class:`Params` (what :func:`pack` returns)."""
_SIG, _GUARD_SIG, _RESET_SIG = dopri.system_signatures(PARAMS)
_RHS = types.FunctionType(_SIG)
"""The type of :func:`rhs` handed to the functions that need the right-hand side: an
indirect call, so that the closed loop's code is compiled once, in :func:`rhs`
(kernels/dopri.py)."""


@nb.njit(_SIG, **_JIT)
def rhs(t, y, dy, P):
    """:func:`evaluate` compiled: the one copy of the closed loop's code."""
    evaluate(t, y, dy, P)


@nb.njit(inline="always", **_JIT)
def _holds(t, y, P, f):
    """The holding torques of the stuck joints at (t, y) (P's friction vector), evaluating
    the right-hand side f unless its last evaluation was at exactly (t, y)."""
    m = P.ints[I_N] - 1
    fv = P.vecs[V_FRICTION]
    if not _memo_hit(t, y, fv, m):
        f(t, y, _fric_scratch(fv, m, y.shape[0]), P)
    return _fric_holds(fv, m)


@nb.njit(_GUARD_SIG, **_JIT)
def guard(t, y, g, P, f):
    """The reference program's switch triggers (on the joint angles y[1:n]); with exact
    Coulomb friction one more guard per joint after them: mode x qd while it slides (the
    rate reaching 0) and c - |holding torque| while it is stuck (the holding torque reaching
    the friction limit); both fire on the way down."""
    n = P.ints[I_N]
    refs.triggers(P.ref_table, P.ref_index, P.ref_switch, t, y[1:n], g, 0)
    if P.ints[I_EXACT] == 1:
        m = n - 1
        G0 = P.ref_index[0] - 1
        mo = y.shape[0] - m
        fv = P.vecs[V_FRICTION]
        hold = _fric_holds(fv, m)
        for i in range(m):
            if y[mo + i] == 0.0:
                hold = _holds(t, y, P, f)
                break
        for i in range(m):
            md = y[mo + i]
            if md == NO_COULOMB:
                g[G0 + i] = 1.0
            elif md == 0.0:
                g[G0 + i] = fv[i] - abs(hold[i])
            else:
                g[G0 + i] = md * y[n + 1 + i]


@nb.njit(types.void(dopri.f8, dopri.f8a, PARAMS, _RHS), **_JIT)
def settle_friction(t, y, P, f):
    """Make the friction modes in y consistent at (t, y): a stuck joint whose holding torque
    exceeds its Coulomb limit c_i slides, in the direction of that torque (the one that
    exceeds it most first, then the rest again, as one release changes the others' holding
    torques). Joints without Coulomb friction get NO_COULOMB."""
    m = P.ints[I_N] - 1
    fv = P.vecs[V_FRICTION]
    mo = y.shape[0] - m
    for i in range(m):
        if fv[i] == 0.0:
            y[mo + i] = NO_COULOMB
    for _ in range(m + 1):
        hold = _holds(t, y, P, f)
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
def reset(t, y, i, P, f):
    """Trigger i < G0 starts segment i + 1 of the reference program. With exact Coulomb
    friction, guard G0 + j is joint j's: a sliding joint whose rate reached 0 sticks (its
    rate set to exactly 0) unless holding it needs more than c_j, then it slides the other
    way; a stuck joint whose holding torque reached c_j slides in its direction. The run
    goes on."""
    n = P.ints[I_N]
    m = n - 1
    G0 = P.ref_index[0] - 1
    if i < G0:
        refs.capture(P.ref_table, P.ref_index, P.ref_switch, i + 1, t, y[1:n], y[n + 1:2 * n])
        refs.switch(P.ref_switch, i + 1, t)
        _memo_clear(P.vecs[V_FRICTION], m)
        return 0
    j = i - G0
    mo = y.shape[0] - m
    if y[mo + j] == 0.0:
        hold = _holds(t, y, P, f)
        y[mo + j] = 1.0 if hold[j] > 0.0 else -1.0
    else:
        y[n + 1 + j] = 0.0
        y[mo + j] = 0.0
    settle_friction(t, y, P, f)
    return 0


# -- building the parameters (Python) -----------------------------------------------------
def _c(a, dtype=float):  # fresh writable C arrays: one numba type for every case
    return np.array(a, dtype=dtype, order="C", copy=True)


class Law(NamedTuple):
    """A built-in control law's numbers (what ``Controller.compiled_law()`` gives, as keys).

    law : PD, COMPUTED_TORQUE or HYBRID
    Kp, Kv : (m, m) gains
    P : (2m, 2m), Gamma_inv : (m, m)
        The hybrid law's Riccati solution and inverse adaptation gain (zeros otherwise).
    basis : None or (kinds, centers, slopes), each (R,)
        The fuzzy sets of the hybrid law's compensator (R = 0 without one).
    W_max, W_band : the projection radius of the adaptive weights and its smoothing band
    compensator_sign : +1 or -1;  robust_gain : the Riccati solution's robust term
    adapt : whether the weights adapt
    """

    law: int
    Kp: np.ndarray
    Kv: np.ndarray
    P: np.ndarray
    Gamma_inv: np.ndarray
    basis: tuple | None
    W_max: float
    W_band: float
    compensator_sign: float
    robust_gain: float
    adapt: bool

    @classmethod
    def static(cls, code: int, Kp, Kv) -> Law:
        """A law with gains only (no compensator, no state): PD or COMPUTED_TORQUE."""
        m = np.shape(Kp)[0]
        return cls(law=code, Kp=Kp, Kv=Kv, P=np.zeros((2 * m, 2 * m)),
                   Gamma_inv=np.zeros((m, m)), basis=None, W_max=1.0, W_band=0.0,
                   compensator_sign=1.0, robust_gain=0.0, adapt=False)


class Joints(NamedTuple):
    """The plant's joints, between the command and the links (:func:`joint_torques`).

    visc, coul : (m,) joint friction visc qd + coul tanh(qd / coulomb_velocity), N m s/rad
        and N m. With ``coulomb_velocity`` = 0, exact Coulomb friction instead: a joint
        slides with c_i against its motion or sticks while holding it needs at most c_i, the
        switches events of the integrator (:func:`guard`, :func:`reset`; the modes, 1 or -1
        sliding that way, 0 stuck, NO_COULOMB without, are the state's last m entries).
    stall, no_load_speed : (m,) servo limits (inf: none), N m and rad/s
    servo : whether the servo limits apply
    stops : None, or (lower, upper, k, c), (m,) each: the joint stops
        (:func:`jumpbot.joint_stops.stop_arrays`)
    """

    visc: np.ndarray
    coul: np.ndarray
    coulomb_velocity: float
    stall: np.ndarray
    no_load_speed: np.ndarray
    servo: bool = False
    stops: tuple | None = None

    @classmethod
    def ideal(cls, m: int) -> Joints:
        """m joints without friction, servo limits or stops."""
        return cls(np.zeros(m), np.zeros(m), 1.0, np.full(m, np.inf), np.full(m, np.inf))


def pack(plant, model, law, joints: Joints, reference) -> Params:
    """The closed loop's parameters (:class:`Params`); this function owns the layout.

    Parameters
    ----------
    plant, model : JointSpaceModel
        The true robot's and the controller's :class:`jumpbot.control.JointSpaceModel`
        (their ``arrays()``; the plant's ``lo``, 1 flat foot with theta_1 held, 0 link 1
        free and unactuated, and ``foot_angle``).
    law : Law or a mapping with its fields (``Controller.compiled_law()``)
    joints : Joints
    reference : (R, Ri) of :func:`jumpbot.kernels.references.pack`
    """
    law = Law(**law) if isinstance(law, Mapping) else law
    Kpl, Ipl, gbpl = plant.arrays()
    Kmo, Imo, gbmo = model.arrays()
    n = Kpl.shape[0]
    m = n - 1
    R = 0 if (law.law != HYBRID or not law.basis) else len(law.basis[0])
    kinds, centers, slopes = law.basis if R else (np.zeros(1), np.zeros(1), np.ones(1))
    stall = np.where(np.isfinite(joints.stall), joints.stall, 1e300)
    w0 = np.where(np.isfinite(joints.no_load_speed), joints.no_load_speed, 1e300)
    exact = joints.coulomb_velocity == 0.0
    # exact friction: joint_torques's smoothed term gets coul = 0 (and any finite width)
    scalars = np.zeros(6)
    scalars[S_FOOT_ANGLE] = plant.foot_angle
    scalars[S_COULOMB_WIDTH] = 1.0 if exact else joints.coulomb_velocity
    scalars[S_W_MAX], scalars[S_W_BAND] = law.W_max, law.W_band
    scalars[S_SIGN], scalars[S_ROBUST_GAIN] = law.compensator_sign, law.robust_gain
    mats = [None] * 6
    mats[M_PLANT_K], mats[M_MODEL_K] = Kpl, Kmo
    mats[M_KP], mats[M_KV], mats[M_P], mats[M_GAMMA_INV] = law.Kp, law.Kv, law.P, law.Gamma_inv
    stops = joints.stops
    lower, upper, kst, cst = (np.full(m, -1e300), np.full(m, 1e300), np.zeros(m),
                              np.zeros(m)) if stops is None else stops
    ny = 2 * n + m * R + m
    fric = np.zeros(_fric_size(m, ny))
    coul = joints.coul
    if exact:
        fric[:m] = coul                     # the Coulomb limits c
        coul = np.zeros(m)                  # joint_torques then adds the viscous part only
    vecs = [None] * 17
    vecs[V_PLANT_I], vecs[V_PLANT_GB], vecs[V_MODEL_I], vecs[V_MODEL_GB] = Ipl, gbpl, Imo, gbmo
    vecs[V_VISC], vecs[V_COUL], vecs[V_STALL], vecs[V_W0] = joints.visc, coul, stall, w0
    vecs[V_SCALARS] = scalars
    vecs[V_MF_KIND], vecs[V_MF_CENTER], vecs[V_MF_SLOPE] = kinds, centers, slopes
    vecs[V_STOP_LOWER], vecs[V_STOP_UPPER], vecs[V_STOP_K], vecs[V_STOP_C] = lower, upper, kst, cst
    vecs[V_FRICTION] = fric
    ints = np.zeros(8, dtype=np.int64)
    ints[I_N], ints[I_LO], ints[I_LAW] = n, plant.lo, law.law
    ints[I_SERVO], ints[I_ADAPT], ints[I_R] = int(joints.servo), int(law.adapt), R
    ints[I_STOPS], ints[I_EXACT] = int(stops is not None), int(exact)
    Rr, Ri = reference
    return Params(tuple(_c(a) for a in mats), tuple(_c(a) for a in vecs), ints,
                  np.zeros(workspace_size(n, R)), np.zeros(N_AUX * m), _c(Rr),
                  _c(Ri, np.int64), refs.new_switch_state())


def unused_reference(m: int):
    """A reference program for a pack whose reference is never evaluated (the law of a
    Python controller's model, the plant of the SciPy path): the paper's preset."""
    return refs.pack(m, [(refs.PAPER, np.zeros(3))], [])


def stack_aux(rows, m: int) -> Aux:
    """The :class:`Aux` series (N, m) each of N rows (each an :class:`Aux` of (m,) arrays)."""
    if not rows:
        return Aux(*(np.zeros((0, m)) for _ in AUX_FIELDS))
    return Aux(*(np.array(col, dtype=float).reshape(len(rows), m) for col in zip(*rows)))


def n_joints(P: Params) -> int:
    """m, the joints of the closed loop's chain."""
    return int(P.ints[I_N]) - 1


def n_weights(P: Params) -> int:
    """R, the fuzzy sets of the law's compensator (0 without one): W is (m, R)."""
    return int(P.ints[I_R])


def exact_friction(P: Params) -> bool:
    """Whether the plant has exact Coulomb friction (the state ends in m friction modes)."""
    return bool(P.ints[I_EXACT])


def n_triggers(P: Params) -> int:
    """Number of guards of the closed loop (the reference program's triggers, then with
    exact Coulomb friction one per joint)."""
    return reference_triggers(P) + n_joints(P) * int(exact_friction(P))


def reference_triggers(P: Params) -> int:
    """Number of the reference program's triggers (the first guards)."""
    return int(P.ref_index[0]) - 1


def directions(P: Params) -> np.ndarray:
    """Each guard's crossing direction (all -1: on the way down)."""
    out = np.full(n_triggers(P), -1, dtype=np.int64)
    refs.trigger_directions(P.ref_index, out, 0)
    return out


def restart(P: Params) -> None:
    """Put the reference program back at its first segment (before a run)."""
    P.ref_switch[:] = refs.new_switch_state()


def solve(P: Params, y0, t_eval, rtol, atol, max_steps, max_events, interpolate=False):
    """Integrate the closed loop (see :func:`jumpbot.kernels.dopri.solver`).

    With exact Coulomb friction (:class:`Joints` ``coulomb_velocity`` = 0) y0 ends in m
    friction-mode slots (their values are ignored: the modes start from y0's joint rates,
    a joint at rest stuck unless holding it needs more than its c_i), and the guards are
    checked at the integrator's stages (dopri ``samples`` = 0), where the holding torques
    are the stage's own evaluation. ``interpolate``: see :func:`jumpbot.kernels.dopri.solver`
    (output samples from the steps' dense output instead of steps landing on each)."""
    restart(P)
    G = n_triggers(P)
    samples = dopri.EVENT_SAMPLES
    if exact_friction(P):
        y0 = np.array(y0, dtype=float)
        m = n_joints(P)
        n = m + 1
        _memo_clear(P.vecs[V_FRICTION], m)
        mo = y0.shape[0] - m
        for i in range(m):
            w = y0[n + 1 + i]
            y0[mo + i] = 0.0 if w == 0.0 else float(np.sign(w))
        settle_friction(float(t_eval[0]), y0, P, rhs)
        samples = 0
    return dopri.solver(PARAMS)(rhs, guard, reset, y0, t_eval, rtol, atol, 0.0,
                                int(max_steps), directions(P), np.zeros(G, dtype=np.int64),
                                int(max_events), samples, int(bool(interpolate)), P)


@nb.njit(dopri.f8m(_RHS, dopri.f8a, dopri.f8m, PARAMS, dopri.f8a, dopri.i8a), **_JIT)
def _aux_series(f, t, Y, P, ev_t, ev_i):
    m = P.ints[I_N] - 1
    out = np.empty((t.shape[0], N_AUX * m))
    dy = np.empty(Y.shape[1])
    k = 0
    G0 = P.ref_index[0] - 1
    for i in range(t.shape[0]):
        while k < ev_t.shape[0] and ev_t[k] <= t[i]:
            if ev_i[k] < G0:     # friction events change y's modes, not P
                refs.switch(P.ref_switch, ev_i[k] + 1, ev_t[k])
            k += 1
        f(t[i], Y[i], dy, P)
        out[i] = P.aux
    return out


def aux_series(t, Y, P: Params, ev_t, ev_i) -> Aux:
    """The :class:`Aux` series (N, m) each at every saved state (t (N,), Y (N, len(y))),
    with the reference program switched at the events (ev_t, ev_i of :func:`solve`)."""
    restart(P)
    out = _aux_series(rhs, np.ascontiguousarray(t, dtype=float), np.ascontiguousarray(Y),
                      P, np.ascontiguousarray(ev_t, dtype=float),
                      np.ascontiguousarray(ev_i, dtype=np.int64))
    return read_aux(out, n_joints(P))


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
    control_law(s, sd, W, qr, vr, ar, ff, False, P.mats, P.vecs, P.ints, P.ws, tau, dW,
                rho_hat, a_c)


def control_output(P: Params, s, sd, W, q_d, qd_d, qdd_d):
    """The control law of the pack ``P`` at one state, from Python (the SciPy path).

    Returns (tau (m,), W_dot (m, R), rho_hat (m,), a_c (m,)).
    """
    m = len(s) - 1
    R = n_weights(P)
    c = np.ascontiguousarray
    out = np.zeros((3, m)), np.zeros((m, R))
    W = c(np.asarray(W, dtype=float).reshape(m, R))
    _control_output(c(s, dtype=float), c(sd, dtype=float), W, c(q_d, dtype=float),
                    c(qd_d, dtype=float), c(qdd_d, dtype=float), P, out[0][0], out[1],
                    out[0][1], out[0][2])
    return out[0][0], out[1], out[0][1], out[0][2]


@nb.njit(**_JIT)
def _plant_response(y, s, sd, tau_cmd, P, tau, tnet, sdd):
    m = tau.shape[0]
    tstop = np.zeros(m)
    _plant(y, s, sd, tau_cmd, P.mats, P.vecs, P.ints, P.ws, tau, tstop, tnet, sdd)


def plant_response(P: Params, y, s, sd, tau_cmd):
    """The plant of the pack ``P`` driven by the command ``tau_cmd`` (m,), from Python (the
    SciPy path): the same joints and chain as the compiled loop (:func:`_plant`).

    y is the state (its last m entries are read only with exact Coulomb friction); s, sd
    (n,) = (theta_1, q) and rates, theta_1 the foot angle on the flat plant. Returns (tau
    (m,) delivered, tau_net (m,) on the links, sdd (n,) the accelerations of s).
    """
    m = len(s) - 1
    c = np.ascontiguousarray
    tau, tnet, sdd = np.zeros(m), np.zeros(m), np.zeros(m + 1)
    _plant_response(c(y, dtype=float), c(s, dtype=float), c(sd, dtype=float),
                    c(tau_cmd, dtype=float), P, tau, tnet, sdd)
    return tau, tnet, sdd
