"""Benchmark: paper.md Section 4's four tracking runs, jumpbot vs solve_ivp + Pinocchio.

The four runs (20 s each, flat foot, q_d = (sin(t/10), cos(t/10)), q(0) = (1, 0)):
ct_exact, ct_uncertain, hybrid_uncertain (servo limits on) and hybrid_unlimited.

Reference implementation: scipy.integrate.solve_ivp(RK45, rtol=1e-8, atol=1e-10) with a
Python right-hand side on Pinocchio (crba + nle of the nominal model for the controller,
aba of the true model for the plant), on a fixed-base Pinocchio chain of links 2..n built
here from the link parameters; the fuzzy basis, the adaptive law, friction and servo
limits are re-implemented here in NumPy. jumpbot: ``jumpbot.track`` (compiled
Dormand-Prince 5(4), its defaults rtol 1e-9, atol 1e-11), timed warm (numba cache loaded by a first
call, reported separately).

Accuracy: for ct_exact the error of each against the analytic solution of
e'' + K_v e' + K_p e = 0; for every case the largest difference between the two joint
trajectories. Target: jumpbot's total time <= 0.1 x the reference's, at equal or better
accuracy. Run alone: ``python bench/bench_tracking.py``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin
import scipy.linalg
from scipy.integrate import solve_ivp

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import jumpbot  # noqa: E402
from jumpbot import track  # noqa: E402
from jumpbot.options import Actuation  # noqa: E402
from jumpbot.sim.tracking import Case  # noqa: E402
from jumpbot.uncertainty import DEFAULT_UNCERTAINTY  # noqa: E402

DURATION = 20.0
KP, KV, GAMMA, WMAX = 2.0, 1.0, 8.0, 50.0
T_EVAL = np.linspace(0.0, DURATION, 2001)
CASES = {  # name: (controller, uncertain, servo limits)
    "ct_exact": ("computed_torque", False, True),
    "ct_uncertain": ("computed_torque", True, True),
    "hybrid_uncertain": ("hybrid", True, True),
    "hybrid_unlimited": ("hybrid", True, False),
}


def flat_model(robot):
    """Fixed-base Pinocchio chain of links 2..n: link 1 lies along +x, the ankle at (l_1, 0)."""
    model = pin.Model()
    jid, offset = 0, np.array([robot.links[0].length, 0.0, 0.0])
    for lk in robot.links[1:]:
        jid = model.addJoint(jid, pin.JointModelRZ(), pin.SE3(np.eye(3), offset), "rz")
        model.appendBodyToJoint(jid, pin.Inertia(lk.mass, np.array([lk.com_ratio * lk.length,
                                                                      0.0, 0.0]),
                                                 np.diag([lk.inertia] * 3)), pin.SE3.Identity())
        offset = np.array([lk.length, 0.0, 0.0])
    model.gravity.linear = np.array([0.0, -robot.gravity, 0.0])
    return model, model.createData()


def memberships(x):
    """The paper's seven sets (Section 4, squares restored) at inputs x (k,) -> (k, 7)."""
    x = x[:, None]
    return np.hstack([1 / (1 + np.exp(5 * (x + 0.6))), np.exp(-5 * (x + 0.4) ** 2),
                      np.exp(-5 * (x + 0.2) ** 2), np.exp(-0.5 * x**2),
                      np.exp(-5 * (x - 0.2) ** 2), np.exp(-5 * (x - 0.4) ** 2),
                      1 / (1 + np.exp(-5 * (x - 0.6)))])


def reference_rhs(robot, controller, uncertain, servo):
    nom_m, nom_d = flat_model(robot)
    unc = DEFAULT_UNCERTAINTY if uncertain else None
    true = unc.apply(robot) if uncertain else robot
    pl_m, pl_d = flat_model(true)
    visc, coul = (unc.friction(2) if uncertain else (np.zeros(2), np.zeros(2)))
    eps = DEFAULT_UNCERTAINTY.coulomb_velocity
    stall = np.array([j.actuator.stall_torque for j in robot.joints])
    w0 = np.array([j.actuator.no_load_speed for j in robot.joints])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [-KP * np.eye(2), -KV * np.eye(2)]])
    B = np.vstack([np.zeros((2, 2)), np.eye(2)])
    P = scipy.linalg.solve_continuous_are(A, B, 10 * np.eye(4), np.eye(2))
    Gi = np.eye(2) / GAMMA

    def rhs(t, y):
        q, qd, W = y[:2], y[2:4], y[4:].reshape(2, 7)
        qr = np.array([np.sin(t / 10), np.cos(t / 10)])
        vr = np.array([np.cos(t / 10), -np.sin(t / 10)]) / 10
        ar = -qr / 100
        e, ed = q - qr, qd - vr
        v = ar - KV * ed - KP * e
        dW = np.zeros((2, 7))
        if controller == "hybrid":
            x = np.r_[e, ed]
            p = memberships(x).prod(axis=0)
            zeta = p / p.sum()
            yB = P[2:] @ x
            v = v - W @ zeta
            dW = np.outer(Gi @ yB, zeta)
            n2, inner = np.sum(W * W), np.sum(W * dW)
            band = 0.9 * WMAX
            if inner > 0 and n2 > band**2:
                c = min(1.0, (n2 - band**2) / (WMAX**2 - band**2))
                GW = Gi @ W
                dW = dW - c * inner / np.sum(W * GW) * GW
        M = pin.crba(nom_m, nom_d, q)
        M = np.triu(M) + np.triu(M, 1).T
        tau = M @ v + pin.nonLinearEffects(nom_m, nom_d, q, qd)
        if servo:
            line = stall * np.clip(1 - np.abs(qd) / w0, 0, 1)
            tau = np.clip(tau, np.where(qd < 0, -line, -stall), np.where(qd > 0, line, stall))
        tnet = tau - visc * qd - coul * np.tanh(qd / eps)
        qdd = pin.aba(pl_m, pl_d, q, qd, tnet)
        return np.r_[qd, qdd, dW.ravel()]

    return rhs


def analytic(t, e0, ed0):
    A = np.array([[0.0, 1.0], [-KP, -KV]])
    return np.array([scipy.linalg.expm(A * s)[0] @ np.vstack([e0, ed0]) for s in t])


def main() -> int:
    robot = jumpbot.load_robot("paper")
    y0 = np.r_[1.0, 0.0, 0.0, 0.0, np.zeros(14)]
    t0 = time.perf_counter()
    track(robot, "hybrid", duration=0.1)  # load the numba cache
    cold = time.perf_counter() - t0

    rows, t_jb, t_ref = [], 0.0, 0.0
    acc = {}
    for name, (ctrl, uncertain, servo) in CASES.items():
        t0 = time.perf_counter()
        tr = track(robot, jumpbot.ControllerSettings(ctrl, Kp=KP, Kv=KV, Gamma=GAMMA), "paper",
                   DURATION, case=Case(q0=[1.0, 0.0]),
                   actuation=Actuation(servo=servo, joint_stops=False,
                                       uncertainty=DEFAULT_UNCERTAINTY if uncertain else None),
                   solver=jumpbot.Solver(t_eval=T_EVAL))
        dt_jb = time.perf_counter() - t0
        rhs = reference_rhs(robot, ctrl, uncertain, servo)
        t0 = time.perf_counter()
        sol = solve_ivp(rhs, (0.0, DURATION), y0, method="RK45", rtol=1e-8, atol=1e-10,
                        t_eval=T_EVAL)
        dt_ref = time.perf_counter() - t0
        assert sol.success, sol.message
        diff = np.abs(tr.q - sol.y[:2].T).max()
        t_jb += dt_jb
        t_ref += dt_ref
        rows.append((name, dt_jb, tr.info["nfev"], dt_ref, sol.nfev, diff))
        if name == "ct_exact":
            e_ref = sol.y[:2].T - tr.q_d
            e_an = analytic(T_EVAL, e_ref[0], -np.array([0.1, 0.0]))
            acc = {"jumpbot": np.abs(tr.error - e_an).max(),
                   "reference": np.abs(e_ref - e_an).max()}

    print("Tracking benchmark: paper Section 4, four runs of 20 s (flat foot, 2 joints)")
    print(f"jumpbot cold start (numba cache load + one short run): {cold:.2f} s, not counted")
    print(f"{'case':<18} {'jumpbot s':>10} {'nfev':>8} {'pin+RK45 s':>11} {'nfev':>8} "
          f"{'max|dq| rad':>12}")
    for name, a, na, b, nb, d in rows:
        print(f"{name:<18} {a:>10.3f} {na:>8d} {b:>11.3f} {nb:>8d} {d:>12.2e}")
    ratio = t_jb / t_ref
    print(f"{'total':<18} {t_jb:>10.3f} {'':>8} {t_ref:>11.3f}")
    print(f"accuracy vs the analytic computed-torque solution (ct_exact): jumpbot "
          f"{acc['jumpbot']:.2e} rad, solve_ivp RK45 rtol 1e-8 + Pinocchio "
          f"{acc['reference']:.2e} rad")
    ok = ratio <= 0.1 and acc["jumpbot"] <= acc["reference"]
    print(f"ratio jumpbot / reference = {ratio:.4f} (target <= 0.1, accuracy equal or better): "
          f"{'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
