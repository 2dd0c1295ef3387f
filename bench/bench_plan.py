"""Solve time of the ``paper`` height plan: Ipopt cold, Ipopt warm-started, SciPy SLSQP.

All three solve the same transcription (jumpbot.planning.collocation.build: Hermite-Simpson,
the default mesh), with the same CasADi functions for the objective, the constraints and
their exact first derivatives (SLSQP takes the dense Jacobians; Ipopt also the exact
Hessian of the Lagrangian):

1. Ipopt cold: from the planner's own first guess.
2. Ipopt warm: from the plan of a neighbouring problem (the servos' stall torque 5 % lower),
   primal and dual (Ipopt's warm_start_init_point).
3. SciPy SLSQP (what a user would try first): from the same first guess as 1, up to
   SLSQP_MAXITER iterations (each one a dense least-squares subproblem of all the
   constraints: seconds; uncapped it ran past 500 s without converging), so the line shows
   the time per iteration and how far it got.

Reported: wall time, iterations, status and the jump height reached (a solver that stops
early shows it here). No target: the numbers are the result. Run alone as
``python bench/bench_plan.py``; ``bench/run.py`` runs it with the rest.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT / "src") not in sys.path:
    sys.path.insert(0, str(ROOT / "src"))

import casadi as ca  # noqa: E402
import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

import jumpbot  # noqa: E402
from jumpbot.model import Actuator  # noqa: E402
from jumpbot.planning import collocation as col  # noqa: E402

SLSQP_MAXITER = 30


def _jump_height(prob, x):
    return float(dict(zip(prob.names, prob.unpack(x), strict=True))["jump_height"])


def _weaker(robot, factor):
    joints = tuple(dataclasses.replace(j, actuator=Actuator(j.actuator.stall_torque * factor,
                                                            j.actuator.no_load_speed))
                   for j in robot.joints)
    return dataclasses.replace(robot, joints=joints)


def main() -> int:
    robot = jumpbot.load_robot("paper")
    target, quiet = col.Target("height"), col.PlanSolver(progress=False)
    prob = col.build(robot, target, quiet)
    print(f"paper height plan: {prob.x0.size} variables, {prob.lbg.size} constraints "
          f"(mesh {prob.mesh})")
    x, info = col.solve(prob, quiet)
    print(f"  Ipopt cold   {info['solve_time_s']:7.2f} s  {info['iterations']:4d} iterations  "
          f"{info['status']:28s} jump height {1e3 * _jump_height(prob, x):.3f} mm")
    near = col.build(_weaker(robot, 0.95), target, quiet)
    xn, infn = col.solve(near, quiet)
    xw, infw = col.solve(prob, quiet, x0=xn, lam_x0=infn["lam_x"], lam_g0=infn["lam_g"])
    print(f"  Ipopt warm   {infw['solve_time_s']:7.2f} s  {infw['iterations']:4d} iterations  "
          f"{infw['status']:28s} jump height {1e3 * _jump_height(prob, xw):.3f} mm "
          "(from the plan with 5 % less stall torque)")
    # SLSQP on the same functions
    w, g = prob.nlp["x"], prob.nlp["g"]
    f = ca.Function("f", [w], [prob.nlp["f"], ca.gradient(prob.nlp["f"], w)])
    G = ca.Function("G", [w], [g, ca.jacobian(g, w)])
    eq = prob.lbg == prob.ubg
    lo_ok = np.isfinite(prob.lbg) & ~eq
    hi_ok = np.isfinite(prob.ubg) & ~eq

    def fun(z):
        v, d = f(z)
        return float(v), np.array(d).ravel()

    def cons_eq(z):
        return np.array(G(z)[0]).ravel()[eq] - prob.lbg[eq]

    def jac_eq(z):
        return np.array(G(z)[1])[eq]

    def cons_in(z):
        gv = np.array(G(z)[0]).ravel()
        return np.r_[gv[lo_ok] - prob.lbg[lo_ok], prob.ubg[hi_ok] - gv[hi_ok]]

    def jac_in(z):
        J = np.array(G(z)[1])
        return np.vstack([J[lo_ok], -J[hi_ok]])

    t0 = time.perf_counter()
    r = minimize(fun, prob.x0, jac=True, method="SLSQP",
                 bounds=list(zip(prob.lbx, prob.ubx, strict=True)),
                 constraints=[{"type": "eq", "fun": cons_eq, "jac": jac_eq},
                              {"type": "ineq", "fun": cons_in, "jac": jac_in}],
                 options={"maxiter": SLSQP_MAXITER, "ftol": 1e-10})
    dt = time.perf_counter() - t0
    gv = np.array(G(r.x)[0]).ravel()
    viol = float(np.max(np.r_[0.0, prob.lbg - gv, gv - prob.ubg]))
    print(f"  SciPy SLSQP  {dt:7.2f} s  {r.nit:4d} iterations  "
          f"{('ok' if r.success else 'failed: ' + r.message)[:28]:28s} jump height "
          f"{1e3 * _jump_height(prob, r.x):.3f} mm (constraint violation {viol:.2g}; "
          f"{dt / max(r.nit, 1):.2f} s per iteration, capped at {SLSQP_MAXITER}: Ipopt's "
          f"{info['iterations']} iterations would take it "
          f"{info['iterations'] * dt / max(r.nit, 1):.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
