"""Dormand-Prince 5(4) with step-size control, dense output and event location (numba).

Why by hand: SciPy's ``solve_ivp`` calls a Python right-hand side at every stage, which
costs more than the whole closed-loop model of a small chain; no well-kept library offers
a compiled explicit Runge-Kutta with events that numba code can call. This one is the
method of SciPy's ``RK45`` (the same tableau, error estimate and 4th-order dense output),
checked against ``solve_ivp`` in tests/test_events.py.

A *system* is three compiled functions of the same parameter object ``P`` (any numba
type; :func:`solver` compiles the integrator once per type, cached on disk):

``rhs(t, y, dy, P)``             fills dy = f(t, y);
``guard(t, y, g, P, rhs)``       fills the G guard values g (G may be 0);
``reset(t, y, i, P, rhs) -> a``  called at an event of guard i with y the state there; it
                                 may change y in place (a bounce) and P's arrays (a switch
                                 of reference); a = 0 goes on, a = 1 stops the run.

``guard`` and ``reset`` are handed the system's own ``rhs`` (a first-class function: an
indirect call) for the guards and events that need the right-hand side (a contact force),
so that its code is compiled once, in ``rhs``: numba links a directly called function's
code into its caller and optimises it again there, and the right-hand side is most of a
system's code.

Event location: after every accepted step, each guard is sampled on the dense output at
``samples`` equal sub-intervals (:data:`EVENT_SAMPLES` by default; so two crossings inside
one step are found as long as they are more than h / samples apart), and the first
bracketed crossing is refined by the Illinois method to :data:`EVENT_TOL` seconds. With
``samples`` = 0 the guards are evaluated at the step's own stages instead (the states the
Runge-Kutta stages evaluate the right-hand side on, at c = 0, 1/5, 3/10, 4/5, 8/9 and 1,
just after each stage's call: a system whose guards need its right-hand side can reuse that
evaluation), and only a step where some guard changes sign along them is sampled on its
dense output as above (with :data:`EVENT_SAMPLES`); so the stages' spacing sets which
double crossings inside one step are seen. A guard *crosses* in direction
+1 from g < 0 to g >= 0, in direction -1 from g > 0 to g <= 0 (0: either). The event time
returned is the bracket's end past the crossing, so a run restarted there does not find
the same crossing again, and the guards' start values there are taken a 1e-6 step past
it, so a guard left at zero by a reset counts with the sign it moves to. Terminal guards
stop the run; others call ``reset`` and restart the integration at the event. At most
``max_events`` events are taken.

Output: the state at every ``t_eval`` and every event's time, guard, and state before and
after its reset. With ``interpolate`` = 0 the steps land on each output time (as SciPy's
``t_eval`` does not: a sample is never interpolated), so a dense output grid costs steps;
with 1 the steps go their own way and the samples inside a step come from its 4th-order
dense output (the one SciPy's ``t_eval`` uses; its error is of the order of the step's
local error), only the last output time is a step's end.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba import types

__all__ = ["solver", "GENERIC", "EVENT_SAMPLES", "EVENT_TOL", "STATUS", "OK", "TERMINAL"]

_JIT = dict(cache=True, fastmath=False, error_model="numpy")

EVENT_SAMPLES = 8
"""Sub-intervals per step on which the guards are sampled."""
EVENT_TOL = 1e-12
"""Width (s) of the bracket the Illinois iteration stops at."""

OK, COLLAPSED, NONFINITE, STEP_LIMIT, TERMINAL, EVENT_CAP = 0, 1, 2, 3, 4, 5
STATUS = {OK: "end reached", COLLAPSED: "step size collapsed",
          NONFINITE: "the state became non-finite (NaN/inf)", STEP_LIMIT: "step limit reached",
          TERMINAL: "stopped at a terminal event", EVENT_CAP: "event limit reached"}

f8, i8 = types.float64, types.int64
f8a = types.Array(f8, 1, "C")
f8m = types.Array(f8, 2, "C")
i8a = types.Array(i8, 1, "C")

GENERIC = types.Tuple((f8a, i8a))
"""The parameter type of small systems: (float parameters, integer parameters)."""

# Dormand-Prince 5(4) tableau, error weights and dense-output coefficients (as scipy's RK45)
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
_P = np.array([
    [1.0, -8048581381 / 2820520608, 8663915743 / 2820520608, -12715105075 / 11282082432],
    [0.0, 0.0, 0.0, 0.0],
    [0.0, 131558114200 / 32700410799, -68118460800 / 10900136933, 87487479700 / 32700410799],
    [0.0, -1754552775 / 470086768, 14199869525 / 1410260304, -10690763975 / 1880347072],
    [0.0, 127303824393 / 49829197408, -318862633887 / 49829197408,
     701980252875 / 199316789632],
    [0.0, -282668133 / 205662961, 2019193451 / 616988883, -1453857185 / 822651844],
    [0.0, 40617522 / 29380423, -110615467 / 29380423, 69997945 / 29380423],
])


@nb.njit(**_JIT)
def dense(y, K, h, theta, out):
    """The 4th-order interpolant of one step: out = y(t + theta h), theta in [0, 1]."""
    ny = y.shape[0]
    q0 = theta
    q1 = theta * theta
    q2 = q1 * theta
    q3 = q2 * theta
    for i in range(ny):
        acc = 0.0
        for k in range(7):
            acc += K[k, i] * (_P[k, 0] * q0 + _P[k, 1] * q1 + _P[k, 2] * q2 + _P[k, 3] * q3)
        out[i] = y[i] + h * acc


@nb.njit(**_JIT)
def _crosses(ga, gb, d):
    if d >= 0 and ga < 0.0 and gb >= 0.0:
        return True
    if d <= 0 and ga > 0.0 and gb <= 0.0:
        return True
    return False


def _solve(rhs, guard, reset, y0, t_eval, rtol, atol, h0, max_steps, direction, terminal,
           max_events, samples, interpolate, P):
    ny = y0.shape[0]
    nt = t_eval.shape[0]
    G = direction.shape[0]
    Y = np.full((nt, ny), np.nan)
    Y[0] = y0
    ev_t = np.zeros(max_events)
    ev_i = np.zeros(max_events, dtype=np.int64)
    ev_y = np.zeros((max_events, ny))
    ev_y_after = np.zeros((max_events, ny))
    n_ev = 0
    K = np.empty((7, ny))
    y = y0.copy()
    t = t_eval[0]
    rhs(t, y, K[0], P)
    nfev = 1
    naccept = 0
    nreject = 0
    g0 = np.zeros(G)   # guards at the start of the step
    gs = np.zeros(G)   # at the last sample
    gn = np.zeros(G)   # at the next sample
    gr = np.zeros(G)   # scratch for the root finder
    at_stages = samples <= 0
    GS = np.zeros((7, G))  # samples = 0: the guards at the stages' states
    if at_stages:
        samples = EVENT_SAMPLES
    if G > 0:
        guard(t, y, g0, P, rhs)
    h = h0
    if h <= 0.0:  # SciPy's initial step heuristic (simplified)
        d0 = 0.0
        d1 = 0.0
        for i in range(ny):
            sc0 = atol + rtol * abs(y[i])
            d0 += (y[i] / sc0) ** 2
            d1 += (K[0, i] / sc0) ** 2
        d0 = np.sqrt(d0 / ny)
        d1 = np.sqrt(d1 / ny)
        h = 1e-6 if (d0 < 1e-5 or d1 < 1e-5) else 0.01 * d0 / d1
        h = min(h, 0.1)
    ytmp = np.empty(ny)
    ynew = np.empty(ny)
    ys = np.empty(ny)
    it = 1
    while it < nt:
        # interpolate: the steps aim at the last output time only, and the samples they pass
        # come from the dense output; else each sample is a step's end
        t_next = t_eval[nt - 1] if interpolate else t_eval[it]
        if naccept + nreject >= max_steps:
            return (Y, it, STEP_LIMIT, t, y, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev,
                    naccept, nreject)
        hmin = 16.0 * np.finfo(np.float64).eps * max(1.0, abs(t))
        last = False
        hs = h
        if t + hs >= t_next - hmin:
            hs = t_next - t
            last = True
        elif hs < hmin:  # the motion needs steps below round-off (an exploding state)
            return (Y, it, COLLAPSED, t, y, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev,
                    naccept, nreject)
        for st in range(1, 7):
            for i in range(ny):
                acc = 0.0
                for j in range(st):
                    acc += _A[st, j] * K[j, i]
                ytmp[i] = y[i] + hs * acc
            rhs(t + _C[st] * hs, ytmp, K[st], P)
            if at_stages and G > 0 and st != 5:  # stage 5 (c = 1) is the lower-order end
                guard(t + _C[st] * hs, ytmp, GS[st], P, rhs)
        for i in range(ny):
            ynew[i] = ytmp[i]
        nfev += 6
        err = 0.0
        finite = True
        for i in range(ny):
            if not np.isfinite(ynew[i]) or not np.isfinite(K[6, i]):
                finite = False
                break
            acc = 0.0
            for j in range(7):
                acc += _E[j] * K[j, i]
            scl = atol + rtol * max(abs(y[i]), abs(ynew[i]))
            err += (hs * acc / scl) ** 2
        if not finite:
            nreject += 1
            h = 0.25 * hs
            if h < hmin:
                return (Y, it, NONFINITE, t, y, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev,
                        naccept, nreject)
            continue
        err = np.sqrt(err / ny)
        if err > 1.0:
            nreject += 1
            h = hs * max(0.2, 0.9 * err ** -0.2)
            if h < hmin:
                return (Y, it, COLLAPSED, t, y, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev,
                        naccept, nreject)
            continue
        naccept += 1
        # ---- events: the first crossing on the step's dense output ----
        hit = -1
        t_hit = 0.0
        scan = G > 0
        if G > 0 and at_stages:
            # a sign change along the stages (c = 0, 1/5, 3/10, 4/5, 8/9, 1) calls for the
            # dense-output scan; else the step's end values are the guards at ynew
            scan = False
            for i in range(G):
                prev = g0[i]
                for st in (1, 2, 3, 4, 6):
                    if _crosses(prev, GS[st, i], direction[i]):
                        scan = True
                    prev = GS[st, i]
                gn[i] = GS[6, i]
        if scan:
            for i in range(G):
                gs[i] = g0[i]
            ta = 0.0
            for s in range(1, samples + 1):
                tb = s / samples
                if s == samples:
                    guard(t + hs, ynew, gn, P, rhs)
                else:
                    dense(y, K, hs, tb, ys)
                    guard(t + tb * hs, ys, gn, P, rhs)
                best = 2.0
                for i in range(G):
                    if _crosses(gs[i], gn[i], direction[i]):
                        # Illinois on [ta, tb]: fa before, fb past the crossing
                        a, b, fa, fb = ta, tb, gs[i], gn[i]
                        side = 0
                        for _ in range(200):
                            if (b - a) * hs <= EVENT_TOL or fb == 0.0:
                                break
                            c = b - fb * (b - a) / (fb - fa)
                            if not (a < c < b):
                                c = 0.5 * (a + b)
                            dense(y, K, hs, c, ys)
                            guard(t + c * hs, ys, gr, P, rhs)
                            fc = gr[i]
                            if _crosses(fa, fc, direction[i]) or (fc == 0.0):
                                b, fb = c, fc
                                if side == -1:
                                    fa *= 0.5
                                side = -1
                            else:
                                a, fa = c, fc
                                if side == 1:
                                    fb *= 0.5
                                side = 1
                        if b < best:
                            best = b
                            hit = i
                if hit >= 0:
                    t_hit = best
                    break
                ta = tb
                for i in range(G):
                    gs[i] = gn[i]
        if hit >= 0:
            t_ev = t + t_hit * hs
            if t_hit >= 1.0:
                t_ev = t + hs
            while it < nt and t_eval[it] <= t_ev:
                if t_eval[it] == t + hs:
                    Y[it] = ynew
                else:
                    dense(y, K, hs, (t_eval[it] - t) / hs, Y[it])
                it += 1
            if t_hit >= 1.0:
                for i in range(ny):
                    ys[i] = ynew[i]
            else:
                dense(y, K, hs, t_hit, ys)
            ev_t[n_ev] = t_ev
            ev_i[n_ev] = hit
            for i in range(ny):
                ev_y[n_ev, i] = ys[i]
            action = 1
            if terminal[hit] == 0:
                action = reset(t_ev, ys, hit, P, rhs)
            for i in range(ny):
                ev_y_after[n_ev, i] = ys[i]
                y[i] = ys[i]
            n_ev += 1
            t = t_ev
            if action != 0:
                return (Y, it, TERMINAL, t, y, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev,
                        naccept, nreject)
            if n_ev >= max_events:
                return (Y, it, EVENT_CAP, t, y, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev,
                        naccept, nreject)
            rhs(t, y, K[0], P)
            nfev += 1
            # the guards' start values just past the event (an Euler look-ahead of
            # 1e-6 steps): a guard that sits at 0 after a reset takes the sign it moves to,
            # so a bounce shorter than one step is still seen coming back
            for i in range(ny):
                ys[i] = y[i] + 1e-6 * hs * K[0, i]
            guard(t + 1e-6 * hs, ys, g0, P, rhs)
            h = hs
            continue
        # ---- accept the whole step ----
        t_new = t_next if last else t + hs
        if interpolate:
            while it < nt - 1 and t_eval[it] < t_new:
                dense(y, K, hs, (t_eval[it] - t) / hs, Y[it])
                it += 1
        t = t_new
        for i in range(ny):
            y[i] = ynew[i]
            K[0, i] = K[6, i]
        for i in range(G):
            g0[i] = gn[i]
        fac = 10.0 if err == 0.0 else min(10.0, 0.9 * err ** -0.2)
        hn = hs * fac
        if not last or hn > h:
            h = hn
        if last:
            Y[it] = y
            it += 1
        elif interpolate and t_eval[it] == t:
            Y[it] = y
            it += 1
    return (Y, it, OK, t, y, ev_t, ev_i, ev_y, ev_y_after, n_ev, nfev, naccept, nreject)


def signature(P):
    """The integrator's numba signature for systems whose parameters have type ``P``."""
    rhs_sig, guard_sig, reset_sig = system_signatures(P)
    out = types.Tuple((f8m, i8, i8, f8, f8a, f8a, i8a, f8m, f8m, i8, i8, i8, i8))
    return out(types.FunctionType(rhs_sig), types.FunctionType(guard_sig),
               types.FunctionType(reset_sig), f8a, f8a, f8, f8, f8, i8, i8a, i8a, i8, i8, i8, P)


_SOLVERS: dict = {}


def solver(P):
    """The integrator compiled (and cached on disk) for parameters of numba type ``P``.

    Returns ``solve(rhs, guard, reset, y0, t_eval, rtol, atol, h0, max_steps, direction,
    terminal, max_events, samples, interpolate, P)`` -> ``(Y, n_saved, status, t_end, y_end,
    ev_t, ev_i, ev_y, ev_y_after, n_events, nfev, naccept, nreject)``. ``samples``: the
    guards' sub-intervals per step, :data:`EVENT_SAMPLES` unless a system's guards are
    costly; 0: checked at the step's stages (the module's docstring). ``interpolate`` 1: the
    output times inside a step come from its dense output and never shorten a step, 0: every
    output time is a step's end. ``Y[:n_saved]`` holds the states at ``t_eval[:n_saved]``,
    rows past them are NaN. ``h0 <= 0`` picks the first step.
    ``rhs``, ``guard`` and ``reset`` must be compiled with the signatures of
    :func:`system_signatures`.
    """
    s = _SOLVERS.get(P)
    if s is None:
        # nogil: runs of different parameter objects can go on in parallel threads
        s = _SOLVERS[P] = nb.njit(signature(P), nogil=True, **_JIT)(_solve)
    return s


def system_signatures(P):
    """The numba signatures (rhs, guard, reset) of a system whose parameters have type
    ``P``: ``void(float64, float64[::1], float64[::1], P)``, the same with the rhs as a
    last argument, and ``int64(float64, float64[::1], int64, P, rhs)``."""
    rhs_sig = types.void(f8, f8a, f8a, P)
    rhs_t = types.FunctionType(rhs_sig)
    return rhs_sig, types.void(f8, f8a, f8a, P, rhs_t), i8(f8, f8a, i8, P, rhs_t)
