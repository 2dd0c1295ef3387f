"""Studies at scale (issue 10): the Section 4 hybrid case under random uncertainty, many runs.

What is timed, in one run of this script, on the same samples:

1. a serial loop of :func:`jumpbot.track` (the baseline) over the first SERIAL samples;
2. the same samples in one :func:`jumpbot.studies.track_batch` call on 2 threads (the
   compiled solver per sample, releasing the GIL), checked equal to the loop to 1e-9;
3. the whole study of RUNS samples through ``jumpbot.studies.run_study``: a LocalCluster of
   2 worker processes, chunks of CHUNK samples, each chunk a Parquet file (start-up of the
   cluster included; the first chunk on each worker loads numba's disk cache).

The case: ``paper``, hybrid controller (K_p = 2, K_v = 1, Q = 10, Gamma = 8), the paper's
reference, flat foot, servo limits on, 20 s, default tolerances (rtol 1e-9); masses and
inertias x U(0.8, 1.2), payload U(0, 0.02) kg, joint viscous friction U(0, 0.004) N m s/rad
and Coulomb friction U(0, 0.01) N m, drawn at random with seed 0. The Coulomb friction is
exact (``coulomb_velocity = 0``: stick and slip as events) and the output samples come from
the steps' dense output (the study's default), in the study, the batch and the serial loop
alike; the same runs with the smoothed law (tanh, 0.01 rad/s) landing a step on every
sample, the setting before, are timed on the serial loop's samples for comparison. The
target: 10,000 such runs in at most 20 s on this 2-core machine (issue 25; issue 10's was
120 s, met at about 100 s: the 20 s is not met yet, and the verdict says so); RUNS is 10,000
with ``JUMPBOT_BENCH_STUDY_RUNS=10000`` (about 100 s here), else 200 and the time of 10,000 is
projected (printed as such): the study's fixed part (its wall time less its runs at the
median chunk's rate, two at a time: the cluster's start-up, the first chunks loading
numba's cache, scheduling, files) once, and 10,000 runs at that rate.

Run alone as ``python bench/bench_study.py``; ``bench/run.py`` runs it with the rest.
"""

from __future__ import annotations

import dataclasses
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

import jumpbot  # noqa: E402
from jumpbot import ControllerSettings, Plant, Solver, track  # noqa: E402
from jumpbot.options import Actuation  # noqa: E402
from jumpbot.sim.tracking import Case  # noqa: E402
from jumpbot.studies import parse_study, run_study, track_batch  # noqa: E402
from jumpbot.studies.scenarios import SCENARIOS  # noqa: E402

RUNS = int(os.environ.get("JUMPBOT_BENCH_STUDY_RUNS", "200"))
SERIAL = 8
CHUNK = 25
TARGET_RUNS, TARGET_S = 10_000, 20.0
STUDY = {
    "scenario": "track", "samples": RUNS, "seed": 0, "sampling": "random",
    "chunk_size": CHUNK, "metrics": ["rms_second_half", "peak_torque", "steps"],
    "fixed": {"controller": "hybrid", "duration": 20.0, "servo": True,
              "uncertainty": "coulomb_velocity=0", "dense_output": True},
    "vary": {"mass": {"range": [0.8, 1.2]}, "inertia": {"range": [0.8, 1.2]},
             "payload": {"range": [0.0, 0.02]}, "viscous": {"range": [0.0, 0.004]},
             "coulomb": {"range": [0.0, 0.01]}},
}
SOURCE = """scenario = "track"  # bench/bench_study.py (the same as its STUDY dict)\n"""


def verdict(ok: bool) -> str:
    return "PASS" if ok else "FAIL"


def main() -> int:
    print(f"Study benchmark (issue 10): hybrid Section 4 case, 20 s runs, random uncertainty, "
          f"on {os.cpu_count()} CPUs (load average now "
          + " ".join(f"{x:.2f}" for x in os.getloadavg()) + ")")
    study = parse_study(STUDY, source="bench_study")
    scen = SCENARIOS["track"]
    table = study.table()
    rows = [dict(r) for r in table.drop(columns="sample").iloc[:SERIAL].to_dict("records")]
    runs = [scen.build(study.fixed, r) for r in rows]
    robot = jumpbot.load_robot("paper")
    # warm: load the numba cache for both paths
    servo = Actuation(servo=True, joint_stops=False)
    dense = Solver(dense_output=True)
    track(robot, ControllerSettings("hybrid"), "paper", 0.1, actuation=servo)
    track_batch(robot, runs[:1], "paper", 0.1, servo=True)

    t0 = time.perf_counter()
    serial = [track(robot, r.controller, "paper", 20.0, Plant("flat"), Case(q0=r.q0),
                    actuation=dataclasses.replace(servo, uncertainty=r.uncertainty),
                    solver=dense) for r in runs]
    t_serial = (time.perf_counter() - t0) / SERIAL
    t0 = time.perf_counter()
    batch = track_batch(robot, runs, "paper", 20.0, servo=True, solver=dense, threads=2)
    t_batch = (time.perf_counter() - t0) / SERIAL
    t0 = time.perf_counter()
    smooth = [track(robot, r.controller, "paper", 20.0, Plant("flat"), Case(q0=r.q0),
                    actuation=dataclasses.replace(servo, uncertainty=dataclasses.replace(
                        r.uncertainty, coulomb_velocity=0.01))) for r in runs]
    t_smooth = (time.perf_counter() - t0) / SERIAL
    smooth_steps = np.mean([tr.info["steps"] for tr in smooth])
    same = all(np.max(np.abs(batch.q[b, :tr.t.size] - tr.q)) <= 1e-9
               for b, tr in enumerate(serial))
    steps = batch.steps.mean()

    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        res = run_study(study, Path(tmp) / "study", workers=2, source_text=SOURCE)
        t_study = time.perf_counter() - t0
    measured = RUNS >= TARGET_RUNS
    # the projection keeps the fixed part once: the runs at the median chunk's rate, two at
    # a time, scale with their number; the rest of the study's wall time (the cluster's
    # start-up, the first chunk on each worker loading numba's cache, scheduling, files)
    # does not
    chunk_wall = res.results.groupby("chunk")["chunk_wall_time_s"].first().to_numpy()
    rate = float(np.median(chunk_wall)) / CHUNK / 2
    fixed = max(t_study - RUNS * rate, 0.0)
    projected = t_study if measured else fixed + TARGET_RUNS * rate
    per_study = projected / TARGET_RUNS
    ok = same and projected <= TARGET_S and res.failed == 0

    print(f"   {'path':<52} {'runs':>6} {'wall s':>9} {'s per run':>10} {'vs loop':>8}")
    print(f"   {'serial loop, smoothed friction, steps on the grid':<52} {SERIAL:6d} "
          f"{t_smooth * SERIAL:9.2f} {t_smooth:10.4f} {t_serial / t_smooth:8.2f}")
    print(f"   {'serial loop of jumpbot.track':<52} {SERIAL:6d} {t_serial * SERIAL:9.2f} "
          f"{t_serial:10.4f} {1.0:8.2f}")
    print(f"   {'track_batch, 2 threads (same runs, equal to 1e-9: ' + str(same) + ')':<52} "
          f"{SERIAL:6d} {t_batch * SERIAL:9.2f} {t_batch:10.4f} {t_serial / t_batch:8.2f}")
    print(f"   {'run_study, LocalCluster 2 workers, chunks of %d' % CHUNK:<52} {RUNS:6d} "
          f"{t_study:9.2f} {t_study / RUNS:10.4f} {t_serial * RUNS / t_study:8.2f}")
    chunk_t = chunk_wall / CHUNK
    print(f"   mean accepted steps per 20 s run: {steps:.0f} (smoothed friction, steps on the "
          f"grid: {smooth_steps:.0f}); failed samples: {res.failed}; "
          f"inside the workers {np.median(chunk_t):.4f} s per run (median chunk; first "
          f"chunks {chunk_t[0]:.4f}, {chunk_t[1] if chunk_t.size > 1 else float('nan'):.4f}),"
          f" the rest is the cluster's start-up and the machine's other load")
    what = ("measured" if measured else
            f"projected from {RUNS} runs: {fixed:.1f} s of start-up, cache loads and files "
            f"once, then {1e3 * rate:.1f} ms a run, the median chunk's on 2 workers")
    print(f"   {TARGET_RUNS:,} runs: {projected:.0f} s ({what}); target <= {TARGET_S:g} s "
          f"{verdict(projected <= TARGET_S)}; speed-up of the study over the serial loop "
          f"{t_serial / per_study:.2f}x {verdict(t_serial / per_study > 1.0)}")
    strict = os.environ.get("JUMPBOT_BENCH_STRICT", "") == "1"
    return 1 if strict and not ok else 0


if __name__ == "__main__":
    sys.exit(main())
