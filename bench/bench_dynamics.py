"""Flight forward dynamics on ``paper``: jumpbot vs Pinocchio ``aba`` vs MuJoCo ``mj_forward``.

Two measurements in one run, all from Python (issue 2's speed targets):

1. one state, every documented call form against its Pinocchio equivalent:
   ``jumpbot.dynamics.flight.accelerations`` and ``jumpbot.forward_dynamics(robot, "flight",
   ...)`` with and without ``com_vel`` against ``pin.aba(model, data, q, v, tau)`` (and
   ``mujoco.mj_forward(model, data)``, state written beforehand, for scale); the pinned
   stance against ``pin.forwardDynamics(model, data, q, v, tau, J, gamma)``, Pinocchio's
   contact solve with the foot tip's 2-row Jacobian handed to it (constant for this model,
   whose base is at the foot tip; drift gamma = 0); the flat foot against ``pin.aba`` of a
   fixed-base model of links 2..n (link 1 welded to the ground), the issue's target; and,
   for scale, against the Pinocchio call that returns what the flat call returns (the
   accelerations and the ground's force and torque on the foot): ``pin.forwardDynamics``
   on the floating-base model with link 1's pose held (3 rows: x, y, angle; no drift),
   its ``lambda_c`` the ground force and torque. timeit, best of REPEAT
   runs (the contenders' runs interleaved, calls per run calibrated to >= 0.2 s), in
   microseconds per call. Target: jumpbot / Pinocchio <= 1.0 on every line.
2. a batch of 100,000 random states: one jumpbot batch call against a Python loop of
   ``pin.aba`` over the same states (q, v, tau prepared beforehand, outside the timing),
   and a loop of ``mj_forward`` for scale; the accelerations of jumpbot and Pinocchio are
   compared (max abs difference). Target: jumpbot at least 10 x faster than the loop.

The models come from tests/reference (Pinocchio's planar floating base at the foot tip and
the MJCF chain). Threads are left as they are; numba's thread count is reported.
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

import mujoco  # noqa: E402
import numba  # noqa: E402
import numpy as np  # noqa: E402
import pinocchio as pin  # noqa: E402

import jumpbot  # noqa: E402
from jumpbot.dynamics import flight  # noqa: E402
from tests.reference import mujoco_model as mm  # noqa: E402
from tests.reference import pinocchio_model as pm  # noqa: E402

REPEAT = 9  # timing runs; the best is kept
BATCH_REPEAT = 5
BATCH = 100_000
SINGLE_TARGET = 1.0  # jumpbot / Pinocchio, at most
BATCH_TARGET = 10.0  # Pinocchio loop / jumpbot batch, at least


def interleaved_best(stmts, number=None, repeat=REPEAT):
    """Best time per call (s) of each callable, the timing runs interleaved round-robin.

    Interleaving puts every contender under the same machine load (other processes on a
    shared box shift all of them alike), and the best run is the least disturbed one.
    ``number=None`` calibrates the calls per run with ``Timer.autorange`` (runs of at least
    0.2 s), which also bounds the time a pathologically slow contender can take.
    """
    timers = [timeit.Timer(s) for s in stmts]
    numbers = [number or t.autorange()[0] for t in timers]
    best = [float("inf")] * len(stmts)
    for _ in range(repeat):
        for i, t in enumerate(timers):
            best[i] = min(best[i], t.timeit(numbers[i]) / numbers[i])
    return best, numbers


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def main() -> int:
    robot = jumpbot.load_robot("paper")
    n = robot.n
    pmodel, pdata = pm.build_model(robot)
    mmodel, mdata = mm.build_free(robot)
    rng = np.random.default_rng(2)

    # -- 1. one state -------------------------------------------------------------------------
    theta = rng.uniform(-np.pi, np.pi, n)
    omega = rng.uniform(-10, 10, n)
    tau = rng.uniform(-1.0, 1.0, n - 1)
    q, v = pm.to_pinocchio(theta, omega, (0.1, 0.2), (0.3, -0.4))
    tau_pin = np.concatenate([np.zeros(3), tau])
    mm.set_state(mmodel, mdata, q, v, tau_pin)

    # warm up (numba loads its cache / compiles on the first call) and cross-check
    alpha = flight.accelerations(robot, theta, omega, tau)[0]
    alpha_top = jumpbot.forward_dynamics(robot, "flight", theta, omega, tau).alpha
    alpha_pin = pm.absolute_rates(pin.aba(pmodel, pdata, q, v, tau_pin))
    mujoco.mj_forward(mmodel, mdata)
    alpha_mj = np.cumsum(mdata.qacc[2:])
    single_diff = max(np.max(np.abs(alpha - alpha_pin)), np.max(np.abs(alpha_top - alpha_pin)),
                      np.max(np.abs(alpha_mj - alpha_pin)))

    # pinned stance: the foot tip held (J = [I_2 0], constant here; no drift)
    com_vel = np.array([0.3, -0.4])
    J2 = np.zeros((2, n + 2))
    J2[0, 0] = J2[1, 1] = 1.0
    gamma = np.zeros(2)
    qs, vs = pm.to_pinocchio(theta, omega)
    st = jumpbot.forward_dynamics(robot, "stance", theta, omega, tau)
    a_st = pin.forwardDynamics(pmodel, pdata, qs, vs, tau_pin, J2, gamma)
    stance_diff = max(np.max(np.abs(st.alpha - pm.absolute_rates(a_st))),
                      np.max(np.abs(st.ground_force - pdata.lambda_c)))
    # flat foot: links 2..n on a fixed base
    th_f, om_f = theta.copy(), omega.copy()
    th_f[0] = om_f[0] = 0.0
    fmodel, fdata = pm.fixed_base_model(robot, 0.0)
    qf = np.ascontiguousarray(np.diff(th_f))
    vf = np.ascontiguousarray(np.diff(om_f))
    fl = jumpbot.forward_dynamics(robot, "flat", th_f, om_f, tau)
    flat_diff = np.max(np.abs(fl.alpha[1:] - np.cumsum(pin.aba(fmodel, fdata, qf, vf, tau))))
    # the same outputs from Pinocchio: link 1 held on the floating-base model
    J3 = np.zeros((3, n + 2))
    J3[0, 0] = J3[1, 1] = J3[2, 2] = 1.0
    gamma3 = np.zeros(3)
    qh, vh = pm.to_pinocchio(th_f, om_f)
    a_h = pin.forwardDynamics(pmodel, pdata, qh, vh, tau_pin, J3, gamma3)
    held_diff = max(np.max(np.abs(fl.alpha - pm.absolute_rates(a_h))),
                    np.max(np.abs(fl.ground_force - pdata.lambda_c[:2])),
                    abs(float(fl.ground_torque) - float(pdata.lambda_c[2])))
    fd = jumpbot.forward_dynamics
    fd(robot, "flight", theta, omega, tau, com_vel=com_vel)

    times, numbers = interleaved_best([
        lambda: flight.accelerations(robot, theta, omega, tau),
        lambda: fd(robot, "flight", theta, omega, tau),
        lambda: fd(robot, "flight", theta, omega, tau, com_vel=com_vel),
        lambda: pin.aba(pmodel, pdata, q, v, tau_pin),
        lambda: mujoco.mj_forward(mmodel, mdata),
        lambda: fd(robot, "stance", theta, omega, tau),
        lambda: pin.forwardDynamics(pmodel, pdata, qs, vs, tau_pin, J2, gamma),
        lambda: fd(robot, "flat", th_f, om_f, tau),
        lambda: pin.aba(fmodel, fdata, qf, vf, tau),
        lambda: pin.forwardDynamics(pmodel, pdata, qh, vh, tau_pin, J3, gamma3),
    ])
    t_jb, t_top, t_topv, t_pin, t_mj, t_st, t_pst, t_fl, t_pfl, t_phl = \
        (1e6 * t for t in times)

    # -- 2. a batch ---------------------------------------------------------------------------
    TH = rng.uniform(-np.pi, np.pi, (BATCH, n))
    OM = rng.uniform(-10, 10, (BATCH, n))
    TA = rng.uniform(-1.0, 1.0, (BATCH, n - 1))
    Q = np.concatenate([np.zeros((BATCH, 2)), TH[:, :1], np.diff(TH, axis=1)], axis=1)
    V = np.concatenate([np.zeros((BATCH, 2)), OM[:, :1], np.diff(OM, axis=1)], axis=1)
    T = np.concatenate([np.zeros((BATCH, 3)), TA], axis=1)
    Q, V, T = (np.ascontiguousarray(x) for x in (Q, V, T))
    Qs, Vs, Ts = list(Q), list(V), list(T)  # row views made once, outside the timing

    flight.accelerations(robot, TH[:10], OM[:10], TA[:10])  # warm up the batch kernel
    out_pin = np.empty((BATCH, n + 2))

    def pin_loop():
        aba = pin.aba
        for i in range(BATCH):
            out_pin[i] = aba(pmodel, pdata, Qs[i], Vs[i], Ts[i])

    def mj_loop():
        fwd = mujoco.mj_forward
        for i in range(BATCH):
            mdata.qpos[:] = Qs[i]
            mdata.qvel[:] = Vs[i]
            mdata.qfrc_applied[:] = Ts[i]
            fwd(mmodel, mdata)

    (tb_jb, tb_pin), _ = interleaved_best(
        [lambda: flight.accelerations(robot, TH, OM, TA), pin_loop], 1, BATCH_REPEAT)
    tb_mj = interleaved_best([mj_loop], 1, 1)[0][0]
    alpha_b = flight.accelerations(robot, TH, OM, TA)[0]
    alpha_b_pin = np.cumsum(out_pin[:, 2:], axis=1)
    batch_diff = float(np.max(np.abs(alpha_b - alpha_b_pin)))
    batch_rel = batch_diff / float(np.max(np.abs(alpha_b_pin)))

    # -- report -------------------------------------------------------------------------------
    r_jb, r_top, r_topv = t_jb / t_pin, t_top / t_pin, t_topv / t_pin
    r_st, r_fl = t_st / t_pst, t_fl / t_pfl
    speedup = tb_pin / tb_jb
    singles = {"flight.accelerations": r_jb, "forward_dynamics flight": r_top,
               "flight with com_vel": r_topv, "stance": r_st, "flat": r_fl}
    ok_single = all(r <= SINGLE_TARGET for r in singles.values())
    ok_batch = speedup >= BATCH_TARGET and batch_rel < 1e-9
    print(f"robot paper (n = {n}); numba threads {numba.get_num_threads()}; "
          f"cpus {os.cpu_count()}; Python {platform.python_version()}; "
          f"Pinocchio {pin.__version__}; MuJoCo {mujoco.__version__}; numba {numba.__version__}")
    print()
    print(f"1. one forward-dynamics call per phase (best of {REPEAT} interleaved runs of "
          f"{min(numbers):,}..{max(numbers):,} calls)")
    print(f"   {'call':<60} {'us/call':>9} {'ratio':>7}  target")

    def tgt(r):
        return f"<= {SINGLE_TARGET:.1f}  {verdict(r <= SINGLE_TARGET)}"

    rows = [
        ("flight: jumpbot.dynamics.flight.accelerations", t_jb, r_jb, tgt(r_jb)),
        ('flight: jumpbot.forward_dynamics(robot, "flight", ...)', t_top, r_top, tgt(r_top)),
        ('flight: forward_dynamics(..., com_vel=v)', t_topv, r_topv, tgt(r_topv)),
        ("flight: pinocchio.aba(model, data, q, v, tau)", t_pin, 1.0, ""),
        ("flight: mujoco.mj_forward(model, data)  (state preset)", t_mj, t_mj / t_pin, ""),
        ('stance: forward_dynamics(robot, "stance", ...)', t_st, r_st, tgt(r_st)),
        ("stance: pin.forwardDynamics(model, data, q, v, tau, J, 0)", t_pst, 1.0, ""),
        ('flat:   forward_dynamics(robot, "flat", ...)', t_fl, r_fl, tgt(r_fl)),
        ("flat:   pin.aba of the fixed-base model of links 2..n", t_pfl, 1.0, ""),
        ("flat:   pin.forwardDynamics, link 1 held (the same outputs)", t_phl, t_phl / t_pfl,
         f"(flat / this: {t_fl / t_phl:.2f})"),
    ]
    for name, t, r, tg in rows:
        print(f"   {name:<60} {t:9.3f} {r:7.2f}  {tg}")
    print("   (ratios: flight / pin.aba, stance / pin.forwardDynamics, flat / fixed-base aba)")
    print(f"   max |alpha - alpha_pin| flight {single_diff:.2e}, stance {stance_diff:.2e} "
          f"(alpha and ground force), flat {flat_diff:.2e} (held: {held_diff:.2e})")
    print()
    print(f"2. a batch of {BATCH:,} random states (best of {BATCH_REPEAT}, interleaved)")
    print(f"   {'call':<52} {'s':>9} {'speed-up':>10}  target")
    print(f"   {'jumpbot flight.accelerations (one batch call)':<52} {tb_jb:9.4f} "
          f"{speedup:9.1f}x  >= {BATCH_TARGET:.0f}x  {verdict(ok_batch)}")
    print(f"   {'Python loop of pin.aba':<52} {tb_pin:9.4f} {1.0:9.1f}x")
    print(f"     (per state: jumpbot {tb_jb / BATCH * 1e9:.0f} ns, "
          f"pin.aba {tb_pin / BATCH * 1e9:.0f} ns)")
    print(f"   {'Python loop of mj_forward (state writes included)':<52} {tb_mj:9.4f} "
          f"{tb_pin / tb_mj:9.1f}x")
    print(f"   max |alpha_jumpbot - alpha_pin| = {batch_diff:.2e} rad/s^2 "
          f"(relative to max |alpha|: {batch_rel:.1e})")
    print()
    print(f"   single-state target {verdict(ok_single)}: jumpbot / Pinocchio = "
          + ", ".join(f"{k} {r:.2f}" for k, r in singles.items())
          + f"; batch target {verdict(ok_batch)}: {speedup:.0f}x")
    for k, r in singles.items():
        if r > SINGLE_TARGET:
            print(f"   FAIL: {k} single call {r:.2f} x its Pinocchio equivalent "
                  f"(target <= {SINGLE_TARGET:.1f})")
    ok_single = ok_single and max(stance_diff, flat_diff, held_diff) < 1e-9
    strict = os.environ.get("JUMPBOT_BENCH_STRICT", "") == "1"
    return 1 if strict and not (ok_single and ok_batch) else 0


if __name__ == "__main__":
    sys.exit(main())
