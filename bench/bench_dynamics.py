"""Flight forward dynamics on ``paper``: jumpbot vs Pinocchio ``aba`` vs MuJoCo ``mj_forward``.

Two measurements in one run, all from Python (issue 2's speed targets):

1. one state: ``jumpbot.dynamics.flight.accelerations`` and the top-level
   ``jumpbot.forward_dynamics(robot, "flight", ...)`` against ``pin.aba(model, data, q, v,
   tau)`` and ``mujoco.mj_forward(model, data)`` (state written beforehand; qacc is the
   result). timeit, best of REPEAT runs (the contenders' runs interleaved, calls per run
   calibrated to >= 0.2 s), in microseconds per call.
   Target: jumpbot / Pinocchio <= 1.0.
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

REPEAT = 7  # timing runs; the best is kept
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

    times, numbers = interleaved_best([
        lambda: flight.accelerations(robot, theta, omega, tau),
        lambda: jumpbot.forward_dynamics(robot, "flight", theta, omega, tau),
        lambda: pin.aba(pmodel, pdata, q, v, tau_pin),
        lambda: mujoco.mj_forward(mmodel, mdata),
    ])
    t_jb, t_top, t_pin, t_mj = (1e6 * t for t in times)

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
    r_jb, r_top = t_jb / t_pin, t_top / t_pin
    speedup = tb_pin / tb_jb
    ok_single = r_jb <= SINGLE_TARGET
    ok_batch = speedup >= BATCH_TARGET and batch_rel < 1e-9
    print(f"robot paper (n = {n}); numba threads {numba.get_num_threads()}; "
          f"cpus {os.cpu_count()}; Python {platform.python_version()}; "
          f"Pinocchio {pin.__version__}; MuJoCo {mujoco.__version__}; numba {numba.__version__}")
    print()
    print(f"1. one flight forward-dynamics call (best of {REPEAT} interleaved runs of "
          f"{min(numbers):,}..{max(numbers):,} calls)")
    print(f"   {'call':<52} {'us/call':>9} {'/ pin.aba':>10}  target")
    rows = [
        ("jumpbot.dynamics.flight.accelerations", t_jb, f"{r_jb:10.2f}",
         f"<= {SINGLE_TARGET:.1f}  {verdict(ok_single)}"),
        ('jumpbot.forward_dynamics(robot, "flight", ...)', t_top, f"{r_top:10.2f}",
         f"<= {SINGLE_TARGET:.1f}  {verdict(r_top <= SINGLE_TARGET)}"),
        ("pinocchio.aba(model, data, q, v, tau)", t_pin, f"{1.0:10.2f}", ""),
        ("mujoco.mj_forward(model, data)  (state preset)", t_mj, f"{t_mj / t_pin:10.2f}", ""),
    ]
    for name, t, r, tgt in rows:
        print(f"   {name:<52} {t:9.3f} {r}  {tgt}")
    print(f"   max |alpha - alpha_pin| over the calls above: {single_diff:.2e} rad/s^2")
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
    print(f"   single-state target {verdict(ok_single)}: jumpbot / Pinocchio = {r_jb:.2f} "
          f"(top-level API {r_top:.2f}); batch target {verdict(ok_batch)}: {speedup:.0f}x")
    strict = os.environ.get("JUMPBOT_BENCH_STRICT", "") == "1"
    return 1 if strict and not (ok_single and ok_batch) else 0


if __name__ == "__main__":
    sys.exit(main())
