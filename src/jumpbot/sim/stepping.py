"""SciPy's integrators stepped by hand: solve_ivp with a step cap, a guard, and what was
computed before a failure kept.

Used by the simulations' Python path (a Python controller, reference or torque function);
the compiled path is :mod:`jumpbot.kernels.dopri`.
"""

from __future__ import annotations

import numpy as np
import scipy.integrate as si
from scipy.optimize import brentq

__all__ = ["solve_ivp_stepwise", "RhsFailure"]


class RhsFailure(Exception):
    """Raised by a right-hand side that cannot go on (a non-finite value); carries ``t``."""

    def __init__(self, message, t):
        super().__init__(message)
        self.t = t


def solve_ivp_stepwise(rhs, y0, t_eval, method, solver, guard=None, terminal=True):
    """Step a SciPy OdeSolver from t_eval[0] to t_eval[-1], sampling its dense output at t_eval.

    ``method`` names SciPy's solver class (e.g. "DOP853"); ``solver`` (a
    :class:`jumpbot.options.Solver`) gives its rtol and atol and the step cap (max_steps).

    ``guard(t, y) -> float``, optional: an event where it crosses zero downwards, located
    with Brent's method on the step's dense output; with ``terminal`` the run stops there,
    else the run goes on and the first such time is returned.
    Returns (T, Y, nfev, steps, message or None, t_fail, t_event or None); on a terminal
    event the last sample is the event.
    """
    cls = getattr(si, method)
    rtol, atol, max_steps = solver.rtol, solver.atol, int(solver.max_steps)
    T, Y = [float(t_eval[0])], [np.array(y0, dtype=float)]
    k, steps, ode = 1, 0, None
    g_old = guard(t_eval[0], y0) if guard is not None else None
    t_first = None
    try:
        ode = cls(rhs, float(t_eval[0]), y0, float(t_eval[-1]), rtol=rtol, atol=atol)
        while ode.status == "running":
            if steps >= max_steps:
                return (np.array(T), np.array(Y), ode.nfev, steps,
                        f"more than {max_steps} steps", float(ode.t), None)
            t_old = ode.t
            msg = ode.step()
            steps += 1
            if ode.status == "failed":
                return np.array(T), np.array(Y), ode.nfev, steps, msg, float(t_old), None
            if not np.all(np.isfinite(ode.y)):
                return (np.array(T), np.array(Y), ode.nfev, steps,
                        "the state became non-finite (NaN/inf)", float(t_old), None)
            dense = ode.dense_output()
            t_hit = None
            if guard is not None:
                g_new = guard(ode.t, ode.y)
                if g_old > 0.0 and g_new <= 0.0:
                    t_hit = brentq(lambda s, d=dense: guard(s, d(s)), t_old, ode.t,
                                   xtol=1e-14, rtol=4 * np.finfo(float).eps)
                g_old = g_new
            if t_hit is not None and not terminal:
                t_first = t_hit if t_first is None else t_first
                t_hit = None
            t_end = ode.t if t_hit is None else t_hit
            while k < len(t_eval) and t_eval[k] <= t_end:
                T.append(float(t_eval[k]))
                Y.append(dense(t_eval[k]))
                k += 1
            if t_hit is not None:
                if T[-1] < t_hit:
                    T.append(float(t_hit))
                    Y.append(dense(t_hit))
                return np.array(T), np.array(Y), ode.nfev, steps, None, None, float(t_hit)
    except RhsFailure as exc:
        return (np.array(T), np.array(Y), getattr(ode, "nfev", 0), steps, str(exc), exc.t,
                None)
    return np.array(T), np.array(Y), ode.nfev, steps, None, None, t_first
