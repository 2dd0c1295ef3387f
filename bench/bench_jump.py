"""Whole jumps of ``paper``: jumpbot against ``mujoco.rollout``, and a batch of 1,000 jumps.

Two measurements in one run (issue 8):

1. one jump, ``jumpbot.jump("paper", duration=1.0, require_progress=False)``, timed warm
   (a first call loads the numba cache, reported apart), best of REPEAT runs interleaved
   with MuJoCo's. The run may end early on a terminal event (with the default friction
   ``paper`` slips during push-off): the simulated time it covers is ``traj.t[-1]``.
   MuJoCo: the MJCF of :func:`jumpbot.robot_files.to_mjcf` (planar root at the foot tip,
   one motor per joint, a floor plane that every link's capsule touches: a floor is added
   here only if the file lacks one) at ``opt.timestep = 1e-4``, started from the jump's
   first state (foot flat, lifted by the capsule radius so it rests on the floor, at rest)
   and driven open loop by the jump's own joint torques (linearly interpolated onto the
   0.1 ms grid, the last one held after ``traj.t[-1]``); ``rollout.rollout`` over the span
   jumpbot covered and over 1 s (10,000 steps). Target: jumpbot / MuJoCo over the same
   span <= 1.0. The same jump is also timed with the program built beforehand (the call
   above builds :func:`jumpbot.default_program` each time) on the default output grid
   (1000 samples/s) and on a coarse one (``Solver(t_eval=linspace(0, 1, 101))``), with
   the wall time split into building the program, integrating (the compiled, ``nogil``
   solver), assembling the Trajectory, the validity check, the jump summary and the rest
   (timers wrapped round those functions for one extra run of each).
2. 1,000 jumps in one ``jumpbot.jump_many(robot, runs, workers=w)`` call, w = 1 and 2
   (duration 1 s, ``require_progress=False``). What varies: the program, one of PROGRAMS
   (``default_program`` with different ``crouch`` and ``extend_time``: each takes seconds
   to build, so a few are built and reused), and per run the ground friction ``mu``
   (0.6..2.0, every tenth run unlimited) and the ``restitution`` (0..0.5): every run
   differs. CPU use from ``os.times`` (user + system over wall: 2.0 = both cores busy).
   Target: wall(workers=1) / wall(workers=2) >= 1.3, with identical results. Both passes
   time the nogil solver inside them: its share of the one-thread wall time bounds the
   speed-up (Amdahl; the rest of jump() holds the GIL), and in the two-thread pass the time
   both threads spent inside it at once shows whether it really lets go of the GIL. The
   machine's other load (printed) lowers the speed-up: the other engineers' tests share
   the two cores.

Run alone as ``python bench/bench_jump.py``; ``bench/run.py`` runs it with the rest.
"""

from __future__ import annotations

import os
import re
import statistics
import sys
import threading
import time
from contextlib import contextmanager
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import jumpbot  # noqa: E402
import jumpbot.jumps as _jumps  # noqa: E402
import jumpbot.kernels.jump as _kjump  # noqa: E402
import jumpbot.sim.jump as _simjump  # noqa: E402
from jumpbot.sim import validity as _validity  # noqa: E402
from jumpbot.sim.tracking import Solver  # noqa: E402

ROBOT = "paper"
DURATION = 1.0
DT_MJ = 1e-4
REPEAT = 3              # best of, for the single jump (interleaved with MuJoCo)
N_BATCH = 1000
PROGRAMS = [(0.8, None), (0.6, None), (0.8, 0.15), (0.5, 0.2)]  # (crouch, extend_time)
TARGET_RATIO = 1.0
TARGET_SPEEDUP = 1.3


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


# --------------------------------------------------------------------------------------
# timers wrapped round the stages of jumpbot.jump (one extra, profiled run)
# --------------------------------------------------------------------------------------

_STAGES = [  # (label, module, attribute)
    ("program", _jumps, "default_program"),
    ("integrate", _kjump, "solve"),
    ("assemble", _simjump, "_assemble"),
    ("validity", _validity, "check"),
    ("summary", _simjump, "jump_summary"),
]


@contextmanager
def stage_timers(only=None):
    """Wrap the stages' functions; yields {label: [(start, end, thread id), ...]}
    (list appends are atomic, so this is safe in jump_many's threads)."""
    acc = {label: [] for label, _, _ in _STAGES if only is None or label in only}
    saved = []
    for label, mod, attr in _STAGES:
        if label not in acc:
            continue
        fn = getattr(mod, attr)
        saved.append((mod, attr, fn))

        def timed(*a, _fn=fn, _out=acc[label], **kw):
            t0 = time.perf_counter()
            try:
                return _fn(*a, **kw)
            finally:
                _out.append((t0, time.perf_counter(), threading.get_ident()))

        setattr(mod, attr, timed)
    try:
        yield acc
    finally:
        for mod, attr, fn in saved:
            setattr(mod, attr, fn)


def busy(intervals) -> float:
    return sum(b - a for a, b, _ in intervals)


def overlap(intervals) -> float:
    """Seconds during which two different threads were both inside a timed call."""
    by = {}
    for a, b, tid in intervals:
        by.setdefault(tid, []).append((a, b))
    if len(by) < 2:
        return 0.0
    ev = sorted([(a, 1) for a, _, _ in intervals] + [(b, -1) for _, b, _ in intervals])
    inside, last, total = 0, 0.0, 0.0   # a thread is inside one call at a time
    for t, d in ev:
        if inside >= 2:
            total += t - last
        inside += d
        last = t
    return total


# --------------------------------------------------------------------------------------
# MuJoCo
# --------------------------------------------------------------------------------------

def mujoco_model(robot):
    """MjModel of the robot's MJCF at a 0.1 ms step; (model, whether a floor was added)."""
    xml = robot.to_mjcf()
    added = False
    if not re.search(r'<geom[^>]*type="plane"', xml):
        xml = xml.replace("<worldbody>", '<worldbody>\n    <geom name="bench_floor" '
                          'type="plane" size="0 0 1" zaxis="0 1 0" contype="1" '
                          'conaffinity="1"/>', 1)
        added = True
    model = mujoco.MjModel.from_xml_string(xml)
    model.opt.timestep = DT_MJ
    return model, added


def mujoco_start(robot, model, traj):
    """Full physics state of the jump's first sample: qpos = (x_tip, y_tip, theta_1, q)."""
    data = mujoco.MjData(model)
    radius = 0.02 * min(lk.length for lk in robot.links)   # to_mjcf's capsule radius
    data.qpos[:] = np.r_[traj.foot_pos[0, 0], traj.foot_pos[0, 1] + radius, traj.theta[0, 0],
                         traj.q[0]]
    data.qvel[:] = 0.0
    mujoco.mj_forward(model, data)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    state = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, state, spec)
    return data, state


def mujoco_controls(traj, nstep):
    """The jump's applied torques on the 0.1 ms grid, (1, nstep, nu); held after t[-1]."""
    t = np.arange(nstep) * DT_MJ
    tt, keep = np.unique(traj.t, return_index=True)  # event samples repeat a time
    u = np.stack([np.interp(t, tt, traj.tau[keep, k]) for k in range(traj.tau.shape[1])], 1)
    return np.ascontiguousarray(u[None])


def contact_steps(model, state, control):
    """Steps (of the rollout's) with at least one contact, stepping a fresh MjData."""
    d = mujoco.MjData(model)
    mujoco.mj_setState(model, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    n = 0
    for u in control[0]:
        d.ctrl[:] = u
        mujoco.mj_step(model, d)
        n += d.ncon > 0
    return n


# --------------------------------------------------------------------------------------
# 1. one jump
# --------------------------------------------------------------------------------------

def one_jump(robot):
    t0 = time.perf_counter()
    traj = jumpbot.jump(ROBOT, duration=DURATION, require_progress=False)
    cold = time.perf_counter() - t0
    t_end = float(traj.t[-1])
    program = jumpbot.default_program(ROBOT)
    coarse = Solver(t_eval=np.linspace(0.0, DURATION, 101))
    variants = {  # label: the call
        'jump("paper") as in the issue': lambda: jumpbot.jump(
            ROBOT, duration=DURATION, require_progress=False),
        "program built beforehand, 1000/s grid": lambda: jumpbot.jump(
            robot, program, duration=DURATION, require_progress=False),
        "program built beforehand, 101-point grid": lambda: jumpbot.jump(
            robot, program, duration=DURATION, require_progress=False, solver=coarse),
    }
    for f in variants.values():  # warm every path once (the coarse grid's too)
        tr = f()
        # the steps land on the output times, so another grid moves the events a little
        assert abs(float(tr.t[-1]) - t_end) < 1e-6, (tr.t[-1], t_end)

    model, added = mujoco_model(robot)
    mdata, s0 = mujoco_start(robot, model, traj)
    n_span = max(1, int(round(t_end / DT_MJ)))
    n_full = int(round(DURATION / DT_MJ))
    u_span, u_full = mujoco_controls(traj, n_span), mujoco_controls(traj, n_full)
    rollout.rollout(model, mdata, s0, u_span)  # warm

    best = {k: float("inf") for k in variants}
    best_mj = {"span": float("inf"), "1s": float("inf")}
    walls = {k: [] for k in variants}
    for _ in range(REPEAT):
        for k, f in variants.items():
            t0 = time.perf_counter()
            tr = f()
            dt = time.perf_counter() - t0
            best[k] = min(best[k], dt)
            walls[k].append(tr.info["wall_time_s"])
        for k, u in (("span", u_span), ("1s", u_full)):
            t0 = time.perf_counter()
            st, _ = rollout.rollout(model, mdata, s0, u)
            best_mj[k] = min(best_mj[k], time.perf_counter() - t0)
    assert np.all(np.isfinite(st)), "MuJoCo rollout diverged"
    ncontact = contact_steps(model, s0, u_full)

    # breakdown: one more run of each variant with timers round the stages
    rows = []
    for k, f in variants.items():
        with stage_timers() as acc:
            t0 = time.perf_counter()
            tr = f()
            total = time.perf_counter() - t0
        parts = {label: busy(v) for label, v in acc.items()}
        parts["other"] = total - sum(parts.values())
        rows.append((k, total, parts, len(tr.t)))

    print(f"1. one jump of {ROBOT!r}, duration {DURATION:g} s, require_progress=False "
          f"(best of {REPEAT}, interleaved)")
    print(f"   jumpbot: {traj.status}; simulated span t[-1] = {t_end:.4f} s; "
          f"{traj.info['steps']} steps, {traj.info['nfev']} rhs calls; events: "
          + ", ".join(f"{e.kind} {e.t:.3f}" for e in traj.events))
    print(f"   jumpbot cold start (numba cache load + one jump): {cold:.2f} s, not counted")
    print(f"   MuJoCo {mujoco.__version__}: to_mjcf model "
          f"({'floor added by the bench' if added else 'its own floor plane'}), "
          f"nq {model.nq}, nu {model.nu}, step {DT_MJ * 1e3:g} ms, open-loop jumpbot torques; "
          f"contact in {ncontact} of {n_full} steps")
    print(f"   {'call':<48} {'span s':>7} {'wall s':>9} {'jb/mj':>7}  target")
    headline = 'jump("paper") as in the issue'
    for k in variants:
        r = best[k] / best_mj["span"]
        tgt = (f"<= {TARGET_RATIO:g}  {verdict(r <= TARGET_RATIO)}" if k == headline
               else "(info)")
        print(f"   {'jumpbot ' + k:<48} {t_end:7.4f} {best[k]:9.4f} {r:7.2f}  {tgt}")
    print(f"   {'mujoco.rollout, same span (%d steps)' % n_span:<48} {t_end:7.4f} "
          f"{best_mj['span']:9.4f} {1.0:7.2f}")
    print(f"   {'mujoco.rollout, 1 s (%d steps)' % n_full:<48} {DURATION:7.4f} "
          f"{best_mj['1s']:9.4f}")
    print("   (jb/mj: jumpbot's wall time over MuJoCo's for the same simulated span; "
          f"jumpbot's over MuJoCo's 1 s: {best[headline] / best_mj['1s']:.2f})")
    print("   breakdown of one profiled run (s); info['wall_time_s'] (median of the timed "
          "runs) excludes validity + summary:")
    labels = [label for label, _, _ in _STAGES] + ["other"]
    print(f"   {'call':<42} {'samples':>7} {'total':>7} " + " ".join(f"{x:>9}" for x in labels)
          + f" {'wall_time_s':>11}")
    for k, total, parts, ns in rows:
        print(f"   {k:<42} {ns:>7d} {total:7.4f} "
              + " ".join(f"{parts[x]:9.4f}" for x in labels)
              + f" {statistics.median(walls[k]):11.4f}")
    ratio = best[headline] / best_mj["span"]
    return ratio <= TARGET_RATIO, ratio, {k: best[k] for k in variants}, best_mj, t_end


# --------------------------------------------------------------------------------------
# 2. 1,000 jumps
# --------------------------------------------------------------------------------------

def batch(robot):
    t0 = time.perf_counter()
    # land_check off: these squats are the programs, as given (not the ones that land)
    progs = [jumpbot.default_program(robot, crouch=c, extend_time=te, land_check=False)
             for c, te in PROGRAMS]
    t_build = time.perf_counter() - t0
    runs = []
    for i in range(N_BATCH):
        runs.append({"program": progs[i % len(progs)],
                     "ground": jumpbot.Ground(
                         mu=None if i % 10 == 9 else 0.6 + 1.4 * i / (N_BATCH - 1),
                         restitution=round((i * 0.37) % 0.5, 6))})
    common = dict(duration=DURATION, require_progress=False)
    # warm every path (numba compiles lazily, e.g. at a run's first touchdown): 1 in 20
    jumpbot.jump_many(robot, runs[::20], workers=1, **common)

    res = {}
    for w in (1, 2):
        with stage_timers(only={"integrate"}) as acc:
            c0, t0 = os.times(), time.perf_counter()
            out = jumpbot.jump_many(robot, runs, workers=w, **common)
            wall, c1 = time.perf_counter() - t0, os.times()
        cpu = (c1.user - c0.user) + (c1.system - c0.system)
        res[w] = (wall, cpu, out, acc["integrate"])
    out1, out2 = res[1][2], res[2][2]
    errors = sum(isinstance(o, Exception) for o in out1)
    same = all(type(a) is type(b) and (isinstance(a, Exception) or
                                        float(a.t[-1]) == float(b.t[-1]))
               for a, b in zip(out1, out2))
    ends = {}
    sim_time = 0.0
    for o in out1:
        if isinstance(o, Exception):
            key = type(o).__name__
        else:
            key = o.status.split(" at ")[0]
            sim_time += float(o.t[-1])
        ends[key] = ends.get(key, 0) + 1
    speedup = res[1][0] / res[2][0]
    f_par = busy(res[1][3]) / res[1][0]   # the nogil solver's share of one thread's wall time
    both = overlap(res[2][3])             # time both threads were inside the solver at once
    amdahl = 1.0 / ((1.0 - f_par) + f_par / 2.0)
    p_meas = 2.0 * (1.0 - 1.0 / speedup)   # Amdahl's parallel fraction from the speed-up
    ok = speedup >= TARGET_SPEEDUP

    print(f"2. {N_BATCH:,} jumps in one jumpbot.jump_many call, duration {DURATION:g} s")
    print(f"   varied: program ({len(progs)} default_program(crouch, extend_time) = "
          + ", ".join(f"({c:g}, {te if te is not None else 'auto'})" for c, te in PROGRAMS)
          + f", built in {t_build:.1f} s, not counted), mu 0.6..2.0 (every 10th unlimited), "
          "restitution 0..0.5")
    print(f"   outcomes: " + ", ".join(f"{k} {v}" for k, v in sorted(ends.items()))
          + f"; simulated {sim_time:.1f} s in all; workers=2 results "
          + ("identical to workers=1" if same else "DIFFER from workers=1"))
    print(f"   {'call':<28} {'wall s':>8} {'cpu s':>8} {'cpu/wall':>8} {'per jump ms':>11} "
          f"{'speed-up':>8}  target")
    for w in (1, 2):
        wall, cpu, _, _ = res[w]
        tgt = f">= {TARGET_SPEEDUP:g}x  {verdict(ok)}" if w == 2 else ""
        print(f"   {'jump_many workers=%d' % w:<28} {wall:8.2f} {cpu:8.2f} {cpu / wall:8.2f} "
              f"{wall / N_BATCH * 1e3:11.2f} {res[1][0] / wall:7.2f}x  {tgt}")
    print(f"   the nogil solver is {f_par:.0%} of the one-thread wall time (the rest, "
          f"assembling, validity and Python glue, holds the GIL): Amdahl's bound on 2 "
          f"threads {amdahl:.2f}x; the measured {speedup:.2f}x means a parallel fraction of "
          f"{p_meas:.0%}")
    print(f"   workers=2: both threads inside the solver at once for {both:.2f} s of "
          f"{busy(res[2][3]):.2f} s solver time ({both / max(busy(res[2][3]), 1e-12):.0%}; "
          "0 would mean the solver holds the GIL)")
    return ok and same and errors == 0, speedup


def main() -> int:
    robot = jumpbot.load_robot(ROBOT)
    print(f"Whole-jump benchmark: {ROBOT!r}, jumpbot vs mujoco.rollout, and jump_many "
          f"on {os.cpu_count()} CPUs (load average now "
          + " ".join(f"{x:.2f}" for x in os.getloadavg()) + ")")
    ok1, ratio, _, _, _ = one_jump(robot)
    print()
    ok2, speedup = batch(robot)
    print()
    print(f"   single jump target {verdict(ok1)}: jumpbot / mujoco.rollout over the same span "
          f"= {ratio:.2f} (target <= {TARGET_RATIO:g}); batch target {verdict(ok2)}: "
          f"speed-up {speedup:.2f}x on 2 workers (target >= {TARGET_SPEEDUP:g}x)")
    strict = os.environ.get("JUMPBOT_BENCH_STRICT", "") == "1"
    return 1 if strict and not (ok1 and ok2) else 0


if __name__ == "__main__":
    sys.exit(main())
