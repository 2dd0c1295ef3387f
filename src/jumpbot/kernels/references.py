"""Reference trajectories as data: the one definition of every reference law (numba).

A reference is a *program* of segments; segment 0 runs from t = 0, segment k >= 1 starts
when its trigger fires (a guard of the closed-loop system, :mod:`.closed_loop`), and each
segment is evaluated at its local time t - t_start. The Python classes of
:mod:`jumpbot.references` only pack their numbers with :func:`pack`; evaluating one from
Python calls :func:`evaluate` too, so a law is written once.

Layout (built by :func:`pack`, read only here):

``R``  float64: the segments' parameters one after the other, then per segment k >= 1 its
       trigger value;
``Ri`` int64: (S, m, then per segment: kind, offset into R, trigger kind, trigger joint,
       trigger direction, offset of the trigger value);
``sw`` float64 (2,): the run's switch state (active segment, its start time), changed by
       :func:`switch` at an event.

Kinds and their parameters (m joints):

PAPER   (A, w, phase): q_d,i = A sin(w t + i phase)
STEP    (t_step, before (m), after (m))
SQUAT   (period, stand (m), crouch (m)): stand + (crouch - stand)(1 - cos(2 pi t / T)) / 2
TABLE   (N, F, times (N), q_d (N*m), qd_d (N*m), qdd_d (N*m), then with F = 1 tau_ff
        (N*m)): the quintic Hermite interpolant of the samples, so qd_d and qdd_d are
        exactly its derivatives (held constant outside [times[0], times[-1]]: q_d at the
        end value, rates zero); tau_ff, a feed-forward torque (N m) joined linearly
        between the samples and none outside them (:func:`feedforward`)
CAPTURE (T, target (m), q0 (m), v0 (m), a0 (m), keep): the quintic from the joints' own
        angles q0 and rates v0 at the instant the segment starts, and the acceleration a0
        the previous segment asked for then (all written by :func:`capture`), to ``target``
        at rest after T s, held afterwards (a NaN target: back to q0); keep = 0 starts from
        q0 at rest instead (v0 = a0 = 0), for a segment that starts at an impact
"""

from __future__ import annotations

import numba as nb
import numpy as np

_JIT = dict(cache=True, fastmath=False, error_model="numpy")

PAPER, STEP, SQUAT, TABLE, CAPTURE = 0, 1, 2, 3, 4
KINDS = {"paper": PAPER, "step": STEP, "squat": SQUAT, "table": TABLE, "capture": CAPTURE}
TRIGGER_TIME, TRIGGER_JOINT, TRIGGER_EVENT = 0, 1, 2
EVENTS = {"liftoff": 0, "touchdown": 1, "landing": 2, "apex": 3, "flat": 4}
"""Events of a whole jump a segment may start at (TRIGGER_EVENT; the code in the joint field):
the foot leaving the ground, the foot's every touchdown (its tip, or its heel first), the
landing (the foot staying on the ground after a flight), the COM's apex and the foot coming
down flat (a heel or tip strike, or the end of its rocking). Only the jump simulation
(:mod:`.jump`) fires them."""
_HEAD, _ROW = 2, 6  # Ri: (S, m), then 6 numbers per segment


def pack(m: int, segments, triggers) -> tuple[np.ndarray, np.ndarray]:
    """(R, Ri) of a program.

    segments : list of (kind, params) with kind one of KINDS' values, params a 1-D array
    triggers : list of (trigger kind, joint index, direction, value), one per segment k >= 1
    """
    if len(triggers) != len(segments) - 1:
        raise ValueError("one trigger per segment after the first")
    R, Ri = [], [len(segments), m]
    off = 0
    params = [np.asarray(p, dtype=float).ravel() for _, p in segments]
    total = sum(p.size for p in params)
    for k, ((kind, _), p) in enumerate(zip(segments, params, strict=True)):
        R.append(p)
        if k == 0:
            tk, tj, td, tv = TRIGGER_TIME, 0, 0, 0.0
        else:
            tk, tj, td, tv = triggers[k - 1]
        Ri += [kind, off, tk, tj, td, total + max(k - 1, 0)]
        off += p.size
    R.append(np.array([t[3] for t in triggers], dtype=float))
    return (np.ascontiguousarray(np.concatenate(R) if R else np.zeros(0)),
            np.array(Ri, dtype=np.int64))


def new_switch_state() -> np.ndarray:
    """(active segment 0, start time 0)."""
    return np.zeros(2)


@nb.njit(inline="always", **_JIT)
def _bracket(p, ot, N, t):
    """(lo, hi) with times[lo] <= t < times[hi] (times = p[ot:ot + N], bisection)."""
    lo = 0
    hi = N - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if p[ot + mid] <= t:
            lo = mid
        else:
            hi = mid
    return lo, hi


@nb.njit(**_JIT)
def _table(p, o, t, m, qd, vd, ad):
    # p[o:]: N, F, times (N), q_d (N*m), qd_d (N*m), qdd_d (N*m) [, tau_ff (N*m)];
    # indexed, not sliced (no array views in the inner loop)
    N = int(p[o])
    ot = o + 2
    oq = ot + N
    ov = oq + N * m
    oa = ov + N * m
    if t <= p[ot] or t >= p[ot + N - 1]:
        k = 0 if t <= p[ot] else N - 1
        for i in range(m):
            qd[i] = p[oq + k * m + i]
            vd[i] = p[ov + k * m + i] if t == p[ot + k] else 0.0
            ad[i] = p[oa + k * m + i] if t == p[ot + k] else 0.0
        return
    lo, hi = _bracket(p, ot, N, t)
    h = p[ot + hi] - p[ot + lo]
    s = (t - p[ot + lo]) / h
    s2 = s * s
    s3 = s2 * s
    s4 = s3 * s
    s5 = s4 * s
    # quintic Hermite basis on [0, 1] (value, slope, curvature at both ends) and derivatives
    H = (1 - 10 * s3 + 15 * s4 - 6 * s5, s - 6 * s3 + 8 * s4 - 3 * s5,
         0.5 * s2 - 1.5 * s3 + 1.5 * s4 - 0.5 * s5, 10 * s3 - 15 * s4 + 6 * s5,
         -4 * s3 + 7 * s4 - 3 * s5, 0.5 * s3 - s4 + 0.5 * s5)
    dH = (-30 * s2 + 60 * s3 - 30 * s4, 1 - 18 * s2 + 32 * s3 - 15 * s4,
          s - 4.5 * s2 + 6 * s3 - 2.5 * s4, 30 * s2 - 60 * s3 + 30 * s4,
          -12 * s2 + 28 * s3 - 15 * s4, 1.5 * s2 - 4 * s3 + 2.5 * s4)
    ddH = (-60 * s + 180 * s2 - 120 * s3, -36 * s + 96 * s2 - 60 * s3,
           1 - 9 * s + 18 * s2 - 10 * s3, 60 * s - 180 * s2 + 120 * s3,
           -24 * s + 84 * s2 - 60 * s3, 3 * s - 12 * s2 + 10 * s3)
    for i in range(m):
        c0 = p[oq + lo * m + i]
        c1 = h * p[ov + lo * m + i]
        c2 = h * h * p[oa + lo * m + i]
        c3 = p[oq + hi * m + i]
        c4 = h * p[ov + hi * m + i]
        c5 = h * h * p[oa + hi * m + i]
        qd[i] = c0 * H[0] + c1 * H[1] + c2 * H[2] + c3 * H[3] + c4 * H[4] + c5 * H[5]
        vd[i] = (c0 * dH[0] + c1 * dH[1] + c2 * dH[2] + c3 * dH[3] + c4 * dH[4]
                 + c5 * dH[5]) / h
        ad[i] = (c0 * ddH[0] + c1 * ddH[1] + c2 * ddH[2] + c3 * ddH[3] + c4 * ddH[4]
                 + c5 * ddH[5]) / (h * h)


@nb.njit(**_JIT)
def feedforward(R, Ri, sw, t, ff):
    """The active segment's feed-forward torque at time t into ff (m,): True where it has
    one (a TABLE with tau_ff, t within its samples), else False with ff zero."""
    o = _HEAD + _ROW * int(sw[0])
    m = Ri[1]
    for i in range(m):
        ff[i] = 0.0
    if Ri[o] != TABLE:
        return False
    p = R
    b = Ri[o + 1]
    N = int(p[b])
    if p[b + 1] == 0.0:
        return False
    ot = b + 2
    tl = t - sw[1]
    if tl < p[ot] or tl > p[ot + N - 1]:
        return False
    lo, hi = _bracket(p, ot, N, tl)
    w = (tl - p[ot + lo]) / (p[ot + hi] - p[ot + lo])
    of = ot + N + 3 * N * m
    for i in range(m):
        ff[i] = (1.0 - w) * p[of + lo * m + i] + w * p[of + hi * m + i]
    return True


@nb.njit(**_JIT)
def _capture_law(p, o, t, m, qd, vd, ad):
    T = p[o]
    tau = min(max(t, 0.0), T)
    s = tau / T
    for i in range(m):
        q0 = p[o + 1 + m + i]
        v0 = p[o + 1 + 2 * m + i]
        a0 = p[o + 1 + 3 * m + i]
        # q = q0 + v0 tau + a0 tau^2 / 2 + A s^3 + B s^4 + C s^5 (s = tau / T), at rest at T
        qf = p[o + 1 + i]
        if np.isnan(qf):  # no target: back to the captured angle
            qf = q0
        D = qf - q0 - v0 * T - 0.5 * a0 * T * T
        V = -(v0 + a0 * T) * T
        W = -a0 * T * T
        A = 10.0 * D - 4.0 * V + 0.5 * W
        B = -15.0 * D + 7.0 * V - W
        C = 6.0 * D - 3.0 * V + 0.5 * W
        qd[i] = q0 + v0 * tau + 0.5 * a0 * tau * tau + A * s**3 + B * s**4 + C * s**5
        vd[i] = v0 + a0 * tau + (3 * A * s**2 + 4 * B * s**3 + 5 * C * s**4) / T
        ad[i] = a0 + (6 * A * s + 12 * B * s**2 + 20 * C * s**3) / (T * T)
        if t >= T:
            vd[i] = 0.0
            ad[i] = 0.0


@nb.njit(**_JIT)
def capture(R, Ri, sw, k, t, q, v):
    """Segment k is about to start at t (``sw`` still holds the segment before it) with the
    joints at q, rates v: a CAPTURE segment keeps them and the acceleration the segment
    before asked for at t (or, with its keep flag 0, q at rest). Call before
    :func:`switch`."""
    o = _HEAD + _ROW * k
    if Ri[o] != CAPTURE:
        return
    m = Ri[1]
    off = Ri[o + 1]
    qr = np.empty(m)
    vr = np.empty(m)
    ar = np.empty(m)
    evaluate(R, Ri, sw, t, qr, vr, ar)
    keep = R[off + 1 + 4 * m] != 0.0
    for i in range(m):
        R[off + 1 + m + i] = q[i]
        R[off + 1 + 2 * m + i] = v[i] if keep else 0.0
        R[off + 1 + 3 * m + i] = ar[i] if keep else 0.0


@nb.njit(inline="always", **_JIT)
def law(kind, p, o, t, m, qd, vd, ad):
    """One reference law at time t, its parameters at p[o:]: fill q_d, qd_d, qdd_d (m,)."""
    if kind == PAPER:
        A, w, ph = p[o], p[o + 1], p[o + 2]
        for i in range(m):
            arg = w * t + i * ph
            qd[i] = A * np.sin(arg)
            vd[i] = A * w * np.cos(arg)
            ad[i] = -A * w * w * np.sin(arg)
    elif kind == STEP:
        after = t >= p[o]
        for i in range(m):
            qd[i] = p[o + 1 + m + i] if after else p[o + 1 + i]
            vd[i] = 0.0
            ad[i] = 0.0
    elif kind == SQUAT:
        w = 2.0 * np.pi / p[o]
        sv = 0.5 * (1.0 - np.cos(w * t))
        sdv = 0.5 * w * np.sin(w * t)
        sddv = 0.5 * w * w * np.cos(w * t)
        for i in range(m):
            d = p[o + 1 + m + i] - p[o + 1 + i]
            qd[i] = p[o + 1 + i] + d * sv
            vd[i] = d * sdv
            ad[i] = d * sddv
    elif kind == CAPTURE:
        _capture_law(p, o, t, m, qd, vd, ad)
    else:
        _table(p, o, t, m, qd, vd, ad)


@nb.njit(inline="always", **_JIT)
def evaluate(R, Ri, sw, t, qd, vd, ad):
    """The program's active segment at time t (local time t - its start)."""
    o = _HEAD + _ROW * int(sw[0])
    law(Ri[o], R, Ri[o + 1], t - sw[1], Ri[1], qd, vd, ad)


@nb.njit(**_JIT)
def triggers(R, Ri, sw, t, q, g, g0):
    """Fill g[g0 + k - 1] for the triggers of segments k = 1..S-1: armed only while segment
    k - 1 is active (else a constant that never crosses)."""
    S = Ri[0]
    k_on = int(sw[0])
    for k in range(1, S):
        o = _HEAD + _ROW * k
        d = Ri[o + 4]
        if k - 1 != k_on:
            g[g0 + k - 1] = -1.0 if d > 0 else 1.0
            continue
        v = R[Ri[o + 5]]
        if Ri[o + 2] == TRIGGER_EVENT:  # fired by the jump's resets (fire_event), not a guard
            g[g0 + k - 1] = -1.0 if d > 0 else 1.0
        elif Ri[o + 2] == TRIGGER_TIME:
            g[g0 + k - 1] = (t - sw[1]) - v
        else:
            g[g0 + k - 1] = q[Ri[o + 3]] - v


@nb.njit(**_JIT)
def trigger_directions(Ri, out, g0):
    """The directions of the triggers' guards (time triggers: +1)."""
    for k in range(1, Ri[0]):
        o = _HEAD + _ROW * k
        out[g0 + k - 1] = 1 if Ri[o + 2] == TRIGGER_TIME else Ri[o + 4]


@nb.njit(**_JIT)
def next_on_event(Ri, sw, code):
    """The segment that event ``code`` (:data:`EVENTS`) starts now (the next one, if it
    waits for this event), or -1. The caller switches to it."""
    k = int(sw[0]) + 1
    if k >= Ri[0]:
        return -1
    o = _HEAD + _ROW * k
    if Ri[o + 2] == TRIGGER_EVENT and Ri[o + 3] == code:
        return k
    return -1


@nb.njit(**_JIT)
def switch(sw, k, t):
    """Segment k starts at time t."""
    sw[0] = k
    sw[1] = t
