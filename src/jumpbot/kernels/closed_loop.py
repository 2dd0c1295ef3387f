"""Compiled (numba) right-hand side and integrator of a tracking simulation.

Everything a built-in tracking run needs inside the integration loop lives here, so that
one step costs no Python: the joint-space terms of the plant and of the controller's
model (built on ``jumpbot.dynamics._kernels.chain_terms``), the fuzzy basis, the three
built-in control laws, the reference presets, friction, the servo limits and an embedded
Dormand-Prince 5(4) integrator with step-size control. The Python classes in
:mod:`jumpbot.control` and :mod:`jumpbot.tracking` compute the same quantities with NumPy;
tests/test_tracking.py checks this integrator against ``scipy.integrate.solve_ivp``
(DOP853) on the Python right-hand side.

Coordinates. s = (theta_1, q_1, ..., q_{n-1}) with theta = E s, E the n x n lower-triangular
matrix of ones (theta_i = theta_1 + q_1 + ... + q_{i-1}). In s the absolute-angle equations
M alpha + h + G = S^T tau become  M_s s'' + b_s = (0, tau)  with M_s = E^T M E and
b_s = E^T (h + G), because S E = [0 | I]. ``lo = 1`` holds theta_1 (flat foot): the
joint-space terms are the lower-right block. ``lo = 0`` (pinned stance, flight: link 1 is a
passive, unactuated coordinate) eliminates theta_1'' from the first row, giving the
Schur complement  M_q = M_qq - M_q1 M_11^-1 M_1q,  b_q = b_q - M_q1 M_11^-1 b_1.

Packed parameters (built by ``jumpbot.tracking._pack``):
mats = (K_plant, K_model, Kp, Kv, P, Gamma_inv) (2-D arrays);
vecs = (I_plant, gb_plant, I_model, gb_model, visc, coulomb, stall, speed0,
        ref_params, scalars, mf_kind, mf_center, mf_a) (1-D arrays);
ints = (n, lo, controller kind, reference kind, servo on, adapt on, n_rules).
scalars = (theta1, coulomb_eps, W_max, W_band, comp_sign, robust_gain).
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .chain import chain_terms, cholesky_solve

_JIT = dict(cache=True, fastmath=False, error_model="numpy")

PD, COMPUTED_TORQUE, HYBRID = 0, 1, 2
REF_PAPER, REF_STEP, REF_SQUAT = 0, 1, 2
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
    return 8 * (n + 1) * (n + 1) + 40 * n + 4 * n * R + 64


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
def reference(kind, p, t, m, qd, vd, ad):
    """Preset references (see jumpbot.tracking): fill q_d, qd_d, qdd_d (m,)."""
    if kind == REF_PAPER:
        # p = (amplitude, rate, phase step): q_d,i = A sin(w t + i phase)
        A, w, ph = p[0], p[1], p[2]
        for i in range(m):
            arg = w * t + i * ph
            qd[i] = A * np.sin(arg)
            vd[i] = A * w * np.cos(arg)
            ad[i] = -A * w * w * np.sin(arg)
    elif kind == REF_STEP:
        # p = (t_step, before (m), after (m))
        after = t >= p[0]
        for i in range(m):
            qd[i] = p[1 + m + i] if after else p[1 + i]
            vd[i] = 0.0
            ad[i] = 0.0
    else:
        # squat: p = (period, stand (m), crouch (m)); s = (1 - cos(2 pi t / T)) / 2
        w = 2.0 * np.pi / p[0]
        sv = 0.5 * (1.0 - np.cos(w * t))
        sdv = 0.5 * w * np.sin(w * t)
        sddv = 0.5 * w * w * np.cos(w * t)
        for i in range(m):
            d = p[1 + m + i] - p[1 + i]
            qd[i] = p[1 + i] + d * sv
            vd[i] = d * sdv
            ad[i] = d * sddv


@nb.njit(**_JIT)
def servo_clip(tau, w, stall, w0):
    """Box |tau| <= stall and, while driving (tau w > 0), |tau| <= stall (1 - |w| / w0)."""
    upper = stall
    lower = -stall
    if w > 0:
        upper = stall * max(0.0, 1.0 - w / w0)
    elif w < 0:
        lower = -stall * max(0.0, 1.0 + w / w0)
    return min(max(tau, lower), upper)


@nb.njit(**_JIT)
def evaluate(t, y, dy, aux, mats, vecs, ints, ws):
    """Right-hand side dy = f(t, y) and aux = (tau_cmd, tau, qdd, rho_hat, a_c), each (m,).

    ``ws`` is scratch space of length workspace_size(n, R) (nothing is allocated here).
    """
    n = ints[0]
    lo = ints[1]
    ckind = ints[2]
    R = ints[6]
    m = n - 1
    Kpl, Kmo, Kp, Kv, P, Ginv = mats[0], mats[1], mats[2], mats[3], mats[4], mats[5]
    Ipl, gbpl, Imo, gbmo = vecs[0], vecs[1], vecs[2], vecs[3]
    visc, coul, stall, w0 = vecs[4], vecs[5], vecs[6], vecs[7]
    refp, sc = vecs[8], vecs[9]
    # carve the scratch array
    o = 0
    s, o = _take(ws, o, n)
    sd, o = _take(ws, o, n)
    qr, o = _take(ws, o, m)
    vr, o = _take(ws, o, m)
    ar, o = _take(ws, o, m)
    e, o = _take(ws, o, m)
    ed, o = _take(ws, o, m)
    v, o = _take(ws, o, m)
    tmp, o = _take(ws, o, m)
    rho_hat, o = _take(ws, o, m)
    a_c, o = _take(ws, o, m)
    tau_cmd, o = _take(ws, o, m)
    tau, o = _take(ws, o, m)
    tnet, o = _take(ws, o, m)
    yB, o = _take(ws, o, m)
    gy, o = _take(ws, o, m)
    bq, o = _take(ws, o, m)
    bs, o = _take(ws, o, n)
    sdd, o = _take(ws, o, n)
    x, o = _take(ws, o, 2 * m)
    zeta, o = _take(ws, o, R)
    GW, o = _take(ws, o, m * R)
    GW = GW.reshape((m, R))
    Mq, o = _take(ws, o, m * m)
    Mq = Mq.reshape((m, m))
    Ms, o = _take(ws, o, n * n)
    Ms = Ms.reshape((n, n))
    wt = ws[o:]
    for i in range(n):
        s[i] = y[i]
        sd[i] = y[n + i]
    if lo == 1:
        s[0] = sc[0]
        sd[0] = 0.0
    q = s[1:]
    qdot = sd[1:]
    reference(ints[3], refp, t, m, qr, vr, ar)
    for i in range(m):
        e[i] = q[i] - qr[i]
        ed[i] = qdot[i] - vr[i]
        rho_hat[i] = 0.0
        a_c[i] = 0.0
    # ---- controller (its own model) ----
    nz = 0
    if ckind == PD:
        # PD + gravity compensation: tau = G_q(q) - Kp e - Kv e'
        for i in range(n):
            sdd[i] = 0.0
        _terms_ws(s, sdd, Kmo, Imo, gbmo, lo, Mq, bq, Ms, bs, wt)
        _mv_into(Kp, e, v)
        _mv_into(Kv, ed, tmp)
        for i in range(m):
            tau_cmd[i] = bq[i] - v[i] - tmp[i]
    else:
        _terms_ws(s, sd, Kmo, Imo, gbmo, lo, Mq, bq, Ms, bs, wt)
        _mv_into(Kv, ed, v)
        _mv_into(Kp, e, tmp)
        for i in range(m):
            v[i] = ar[i] - v[i] - tmp[i]                  # eq. 26 bracket
        if ckind == HYBRID:
            for i in range(m):
                x[i] = e[i]
                x[m + i] = ed[i]
            fuzzy_basis(x, vecs[10], vecs[11], vecs[12], zeta)
            W = y[2 * n:2 * n + m * R].reshape((m, R))
            _mv_into(P, x, yB, m)                         # B^T P x
            for i in range(m):
                acc = 0.0
                for j in range(R):
                    acc += W[i, j] * zeta[j]
                rho_hat[i] = acc                          # eq. 30
                a_c[i] = -sc[4] * (acc + sc[5] * yB[i])   # tau_c = -M rho_hat (eq. 29)
                v[i] += a_c[i]
            # adaptive law dW/dt = Gamma^-1 B^T P x zeta^T with a smooth projection
            dW = dy[2 * n:2 * n + m * R].reshape((m, R))
            if ints[5] == 1:
                _mv_into(Ginv, yB, gy)
                nW2 = 0.0
                inner = 0.0
                for i in range(m):
                    for j in range(R):
                        dW[i, j] = gy[i] * zeta[j]
                        nW2 += W[i, j] * W[i, j]
                        inner += W[i, j] * dW[i, j]
                Wmax, band = sc[2], sc[3]
                if inner > 0.0 and nW2 > band * band:
                    c = min(1.0, (nW2 - band * band) / (Wmax * Wmax - band * band))
                    den = 0.0
                    for i in range(m):
                        for j in range(R):
                            acc = 0.0
                            for k in range(m):
                                acc += Ginv[i, k] * W[k, j]
                            GW[i, j] = acc
                            den += W[i, j] * acc
                    f = c * inner / den
                    for i in range(m):
                        for j in range(R):
                            dW[i, j] -= f * GW[i, j]
            else:
                for i in range(m):
                    for j in range(R):
                        dW[i, j] = 0.0
            nz = m * R
        _mv_into(Mq, v, tau_cmd)
        for i in range(m):
            tau_cmd[i] += bq[i]
    # ---- servo and friction (plant side) ----
    eps = sc[1]
    for i in range(m):
        tau[i] = tau_cmd[i]
        if ints[4] == 1:
            tau[i] = servo_clip(tau_cmd[i], qdot[i], stall[i], w0[i])
        tnet[i] = tau[i] - visc[i] * qdot[i] - coul[i] * np.tanh(qdot[i] / eps)
    # ---- plant ----
    _terms_ws(s, sd, Kpl, Ipl, gbpl, lo, Mq, bq, Ms, bs, wt)
    if lo == 1:
        for i in range(m):
            sdd[i + 1] = tnet[i] - bq[i]
        sdd[0] = 0.0
        cholesky_solve(Mq, sdd[1:], 0)
    else:
        sdd[0] = -bs[0]
        for i in range(m):
            sdd[i + 1] = tnet[i] - bs[i + 1]
        cholesky_solve(Ms, sdd, 0)
    for i in range(n):
        dy[i] = sd[i]
        dy[n + i] = sdd[i]
    if lo == 1:
        dy[0] = 0.0
        dy[n] = 0.0
    for k in range(2 * n + nz, y.shape[0]):
        dy[k] = 0.0
    for i in range(m):
        aux[i] = tau_cmd[i]
        aux[m + i] = tau[i]
        aux[2 * m + i] = sdd[i + 1]
        aux[3 * m + i] = rho_hat[i]
        aux[4 * m + i] = a_c[i]


# Dormand-Prince 5(4) tableau (as scipy's RK45)
_C = np.array([0.0, 1 / 5, 3 / 10, 4 / 5, 8 / 9, 1.0, 1.0])
_A = np.array([
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1 / 5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3 / 40, 9 / 40, 0.0, 0.0, 0.0, 0.0],
    [44 / 45, -56 / 15, 32 / 9, 0.0, 0.0, 0.0],
    [19372 / 6561, -25360 / 2187, 64448 / 6561, -212 / 729, 0.0, 0.0],
    [9017 / 3168, -355 / 33, 46732 / 5247, 49 / 176, -5103 / 18656, 0.0],
    [35 / 384, 0.0, 500 / 1113, 125 / 192, -2187 / 6784, 11 / 84],
])
_E = np.array([-71 / 57600, 0.0, 71 / 16695, -71 / 1920, 17253 / 339200, -22 / 525, 1 / 40])


@nb.njit(**_JIT)
def integrate(y0, t_eval, rtol, atol, h0, max_steps, mats, vecs, ints):
    """Dormand-Prince 5(4) from t_eval[0], landing exactly on every t_eval.

    Returns (Y (len(t_eval), ny), status, t_last, n_saved, nfev, naccept, nreject);
    status 0 ok, 1 step size collapsed, 2 non-finite state, 3 step limit.
    """
    ny = y0.shape[0]
    m = ints[0] - 1
    nt = t_eval.shape[0]
    Y = np.full((nt, ny), np.nan)
    Y[0] = y0
    aux = np.empty(5 * m)
    k = np.empty((7, ny))
    y = y0.copy()
    t = t_eval[0]
    ws = np.zeros(workspace_size(ints[0], ints[6]))
    evaluate(t, y, k[0], aux, mats, vecs, ints, ws)
    nfev = 1
    naccept = 0
    nreject = 0
    h = h0
    if h <= 0.0:
        # scipy's initial step heuristic (simplified)
        sc0 = atol + rtol * np.abs(y)
        d0 = np.sqrt(np.mean((y / sc0) ** 2))
        d1 = np.sqrt(np.mean((k[0] / sc0) ** 2))
        h = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h = min(h, 0.1)
    ytmp = np.empty(ny)
    ynew = np.empty(ny)
    status = 0
    for it in range(1, nt):
        t_next = t_eval[it]
        while t < t_next:
            if naccept + nreject >= max_steps:
                return Y, 3, t, it, nfev, naccept, nreject
            hmin = 16.0 * np.finfo(np.float64).eps * max(1.0, abs(t))
            last = False
            hs = h
            if t + hs >= t_next - hmin:
                hs = t_next - t
                last = True
            for st in range(1, 7):
                for i in range(ny):
                    acc = 0.0
                    for j in range(st):
                        acc += _A[st, j] * k[j, i]
                    ytmp[i] = y[i] + hs * acc
                evaluate(t + _C[st] * hs, ytmp, k[st], aux, mats, vecs, ints, ws)
                if st == 6:
                    for i in range(ny):
                        ynew[i] = ytmp[i]
            nfev += 6
            err = 0.0
            finite = True
            for i in range(ny):
                if not np.isfinite(ynew[i]) or not np.isfinite(k[6, i]):
                    finite = False
                    break
                acc = 0.0
                for j in range(7):
                    acc += _E[j] * k[j, i]
                scl = atol + rtol * max(abs(y[i]), abs(ynew[i]))
                err += (hs * acc / scl) ** 2
            if not finite:
                nreject += 1
                h = 0.25 * hs
                if h < hmin:
                    return Y, 2, t, it, nfev, naccept, nreject
                continue
            err = np.sqrt(err / ny)
            if err <= 1.0:
                t = t_next if last else t + hs
                for i in range(ny):
                    y[i] = ynew[i]
                    k[0, i] = k[6, i]
                naccept += 1
                fac = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** -0.2)
                hn = hs * fac
                if not last or hn > h:
                    h = hn
            else:
                nreject += 1
                h = hs * max(0.2, 0.9 * err ** -0.2)
                if h < hmin:
                    return Y, 1, t, it, nfev, naccept, nreject
        Y[it] = y
    return Y, status, t, nt, nfev, naccept, nreject


@nb.njit(**_JIT)
def aux_series(t, Y, mats, vecs, ints):
    """aux of :func:`evaluate` at every saved state, (len(t), 5 (n-1))."""
    m = ints[0] - 1
    out = np.empty((t.shape[0], 5 * m))
    dy = np.empty(Y.shape[1])
    ws = np.zeros(workspace_size(ints[0], ints[6]))
    for i in range(t.shape[0]):
        evaluate(t[i], Y[i], dy, out[i], mats, vecs, ints, ws)
    return out
