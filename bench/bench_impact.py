"""Touchdown impact on ``paper``: jumpbot vs Pinocchio ``impulseDynamics``, from Python.

Two measurements in one run (issue 3's speed targets):

1. one state: ``jumpbot.impact(robot, theta, omega, com_vel, e)``, frictionless,
   against ``pin.impulseDynamics(model, data, q, v, J, e)`` with the 1-row normal Jacobian
   of the foot tip computed beforehand (Pinocchio is given J for free; the row "with its
   Jacobian" adds ``computeJointJacobians`` + ``getFrameJacobian``, what a caller has to do
   for a state-dependent contact), and the sticking model against the 2-row J. timeit,
   best of REPEAT interleaved runs of NUMBER calls, microseconds per call.
   Target: jumpbot / impulseDynamics <= 1.0.
2. a batch of 100,000 random touchdowns: one jumpbot batch call against a Python loop of
   ``impulseDynamics`` over the same states (q, v prepared beforehand, outside the timing);
   the post-impact rates are compared. Target: jumpbot at least 10 x faster.

The model comes from tests/reference/pinocchio_model.py (planar floating base at the foot
tip). Run alone as ``python bench/bench_impact.py``; ``bench/run.py`` runs it with the rest.
"""

from __future__ import annotations

import os
import platform
import sys
import timeit
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import numba  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

import jumpbot  # noqa: E402
from jumpbot.impact_map import impact  # noqa: E402
from jumpbot.kinematics import foot_velocity  # noqa: E402
from tests.reference import pinocchio_model as pm  # noqa: E402

NUMBER = 20_000
REPEAT = 9
BATCH = 100_000
BATCH_REPEAT = 5
SINGLE_TARGET = 1.0
BATCH_TARGET = 10.0


def interleaved_best(stmts, number, repeat):
    """Best time per call (s) of each callable, the runs interleaved round-robin."""
    best = [float("inf")] * len(stmts)
    timers = [timeit.Timer(s) for s in stmts]
    for _ in range(repeat):
        for i, t in enumerate(timers):
            best[i] = min(best[i], t.timeit(number) / number)
    return best


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def touchdowns(rng, robot, size):
    theta = rng.uniform(0.2, np.pi - 0.2, (size, robot.n))
    omega = rng.normal(0.0, 2.0, (size, robot.n))
    v = rng.normal(0.0, 1.0, (size, 2))
    vf = foot_velocity(robot, theta, omega, v)
    v[:, 1] -= vf[:, 1] + rng.uniform(0.1, 3.0, size)  # the foot tip moves into the ground
    return theta, omega, v


def main() -> int:
    robot = jumpbot.load_robot("paper")
    n = robot.n
    model, data = pm.build_model(robot)
    fid = model.getFrameId("foot_tip")
    rng = np.random.default_rng(3)
    e = 0.4

    # -- 1. one state -------------------------------------------------------------------------
    th, om, v = (x[0].copy() for x in touchdowns(rng, robot, 1))
    q, vq = pm.to_pinocchio(th, om, (0.0, 0.0), foot_velocity(robot, th, om, v))
    pin.computeJointJacobians(model, data, q)
    J2 = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[:2].copy()
    J1 = J2[1:2].copy()

    def pin_with_jacobian():
        pin.computeJointJacobians(model, data, q)
        Jn = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)[1:2]
        return pin.impulseDynamics(model, data, q, vq, Jn, e, 0.0)

    r = impact(robot, th, om, v, e)  # warm up (numba loads its cache)
    rs = impact(robot, th, om, v, 0.0, "sticking")
    dq = pin.impulseDynamics(model, data, q, vq, J1, e, 0.0)
    diff1 = float(np.max(np.abs(r.omega_plus - np.cumsum(dq[2:]))))
    dq2 = pin.impulseDynamics(model, data, q, vq, J2, 0.0, 0.0)
    diff1 = max(diff1, float(np.max(np.abs(rs.omega_plus - np.cumsum(dq2[2:])))))

    t_jb, t_pin, t_pinj, t_jbs, t_pins = (1e6 * t for t in interleaved_best([
        lambda: impact(robot, th, om, v, e),
        lambda: pin.impulseDynamics(model, data, q, vq, J1, e, 0.0),
        pin_with_jacobian,
        lambda: impact(robot, th, om, v, 0.0, "sticking"),
        lambda: pin.impulseDynamics(model, data, q, vq, J2, 0.0, 0.0),
    ], NUMBER, REPEAT))

    # -- 2. a batch ---------------------------------------------------------------------------
    TH, OM, V = touchdowns(rng, robot, BATCH)
    VF = foot_velocity(robot, TH, OM, V)
    Q = np.concatenate([np.zeros((BATCH, 2)), TH[:, :1], np.diff(TH, axis=1)], axis=1)
    VQ = np.concatenate([VF, OM[:, :1], np.diff(OM, axis=1)], axis=1)
    Qs, VQs = list(np.ascontiguousarray(Q)), list(np.ascontiguousarray(VQ))
    # J of this model's foot tip does not depend on q (the base is at the tip): one J for all
    out_pin = np.empty((BATCH, n + 2))
    impact(robot, TH[:10], OM[:10], V[:10], e)  # warm up the batch kernel

    def pin_loop():
        f = pin.impulseDynamics
        for i in range(BATCH):
            out_pin[i] = f(model, data, Qs[i], VQs[i], J1, e, 0.0)

    tb_jb, tb_pin = interleaved_best([lambda: impact(robot, TH, OM, V, e), pin_loop], 1,
                                     BATCH_REPEAT)
    rb = impact(robot, TH, OM, V, e)
    ref = np.cumsum(out_pin[:, 2:], axis=1)
    batch_rel = float(np.max(np.abs(rb.omega_plus - ref)) / np.max(np.abs(ref)))

    # -- report -------------------------------------------------------------------------------
    ratio, ratio_s = t_jb / t_pin, t_jbs / t_pins
    speedup = tb_pin / tb_jb
    ok_single = ratio <= SINGLE_TARGET
    ok_batch = speedup >= BATCH_TARGET and batch_rel < 1e-9
    print(f"robot paper (n = {n}); numba threads {numba.get_num_threads()}; "
          f"cpus {os.cpu_count()}; Python {platform.python_version()}; "
          f"Pinocchio {pin.__version__}; numba {numba.__version__}")
    print()
    print(f"1. one impact (best of {REPEAT} x {NUMBER:,} calls, interleaved)")
    print(f"   {'call':<58} {'us/call':>8} {'ratio':>7}  target")
    rows = [
        ("jumpbot impact(robot, theta, omega, com_vel, e)", t_jb, ratio,
         f"<= {SINGLE_TARGET:.1f}  {verdict(ok_single)}"),
        ("pin.impulseDynamics(model, data, q, v, J_n, e)  (J given)", t_pin, 1.0, ""),
        ("pin: computeJointJacobians + getFrameJacobian + impulseDyn.", t_pinj, t_pinj / t_pin,
         ""),
        ("jumpbot impact(..., model='sticking')", t_jbs, ratio_s,
         f"<= {SINGLE_TARGET:.1f}  {verdict(ratio_s <= SINGLE_TARGET)}"),
        ("pin.impulseDynamics(model, data, q, v, J (2 rows), 0)", t_pins, 1.0, ""),
    ]
    for name, t, rr, tgt in rows:
        print(f"   {name:<58} {t:8.3f} {rr:7.2f}  {tgt}")
    print(f"   jumpbot vs Pinocchio with its Jacobian: {t_jb / t_pinj:.2f}")
    print(f"   max |omega+ - omega+_pin| over the states above: {diff1:.1e} rad/s")
    print()
    print(f"2. a batch of {BATCH:,} random touchdowns (best of {BATCH_REPEAT}, interleaved)")
    print(f"   {'call':<58} {'s':>8} {'speed-up':>8}  target")
    print(f"   {'jumpbot impact (one batch call)':<58} {tb_jb:8.4f} {speedup:7.1f}x  "
          f">= {BATCH_TARGET:.0f}x  {verdict(ok_batch)}")
    print(f"   {'Python loop of pin.impulseDynamics':<58} {tb_pin:8.4f} {1.0:7.1f}x")
    print(f"     (per state: jumpbot {tb_jb / BATCH * 1e9:.0f} ns, "
          f"impulseDynamics {tb_pin / BATCH * 1e9:.0f} ns)")
    print(f"   max |omega+ - omega+_pin| / max |omega+_pin| = {batch_rel:.1e}")
    print()
    print(f"   single-state target {verdict(ok_single)}: jumpbot / impulseDynamics = {ratio:.2f} "
          f"(sticking {ratio_s:.2f}); batch target {verdict(ok_batch)}: {speedup:.0f}x")
    strict = os.environ.get("JUMPBOT_BENCH_STRICT", "") == "1"
    return 1 if strict and not (ok_single and ok_batch) else 0


if __name__ == "__main__":
    sys.exit(main())
