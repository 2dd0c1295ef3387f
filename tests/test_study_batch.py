"""Batch runs equal the same runs made one by one; failing samples are rows, not crashes."""

from __future__ import annotations

import math

import numpy as np
import pytest

import jumpbot
from jumpbot import ControllerSettings, Plant, Solver, track
from jumpbot.options import Actuation
from jumpbot.sim.tracking import Case
from jumpbot.studies import TrackRun, parse_study, run_chunk, track_batch
from jumpbot.studies.scenarios import SCENARIOS
from jumpbot.uncertainty import Uncertainty, parse_uncertainty
from jumpbot.options import Ground

DURATION = 1.5
CASES = [
    TrackRun(ControllerSettings("hybrid", Kp=2.0, Kv=1.0),
             Uncertainty(mass=1.15, inertia=0.85, payload=0.01, viscous=0.002, coulomb=0.005)),
    TrackRun(ControllerSettings("computed_torque", Kp=25.0, Kv=10.0),
             Uncertainty(mass=0.8, inertia=1.2), q0=(0.6, 0.3)),
    TrackRun(ControllerSettings("hybrid", Kp=9.0, Kv=6.0, Gamma=2.0, riccati="hinf",
                                attenuation=0.5), Uncertainty(mass=(1.1, 0.9, 1.2))),
    TrackRun(ControllerSettings("pd", Kp=3.0, Kv=0.3), Uncertainty()),
]


@pytest.mark.parametrize("threads", [1, 2])
def test_batch_equals_track_one_by_one(threads):
    robot = jumpbot.load_robot("paper")
    res = track_batch(robot, CASES, "paper", DURATION, "flat", servo=True, threads=threads)
    for b, run in enumerate(CASES):
        tr = track(robot, run.controller, "paper", DURATION, Plant("flat"), Case(q0=run.q0),
                   actuation=Actuation(servo=True, joint_stops=False,
                                       uncertainty=run.uncertainty))
        assert res.message(b) is None
        ns = res.n_saved[b]
        assert ns == tr.t.size
        np.testing.assert_allclose(res.q[b, :ns], tr.q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.q_d[b, :ns], tr.q_d, rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.tau[b, :ns], tr.tau, rtol=0, atol=1e-9)
        np.testing.assert_allclose(res.tau_command[b, :ns], tr.tau_command, rtol=0, atol=1e-9)
        assert res.steps[b] == tr.info["steps"]


def test_study_metrics_equal_the_trajectory_metrics():
    study = parse_study({
        "scenario": "track", "samples": 3, "seed": 4, "chunk_size": 3,
        "fixed": {"controller": "hybrid", "duration": DURATION, "uncertainty": "default"},
        "vary": {"mass": {"range": [0.8, 1.2]}, "Kp": {"values": [2.0, 6.0]}}})
    df = run_chunk(study, 0)
    robot = jumpbot.load_robot("paper")
    assert df["sample"].tolist() == [0, 1, 2] and df["error"].isna().all()
    for _, row in df.iterrows():
        unc = parse_uncertainty(f"default,mass={row['mass']!r}")
        # the study's default: output samples from the steps' dense output
        tr = track(robot, ControllerSettings("hybrid", Kp=row["Kp"], Kv=1.0), "paper",
                   DURATION, Plant("flat"),
                   actuation=Actuation(servo=True, joint_stops=False, uncertainty=unc),
                   solver=Solver(dense_output=True))
        half = DURATION / 2
        assert row["rms"] == pytest.approx(math.sqrt(np.mean(tr.rms_error() ** 2)),
                                           rel=0, abs=1e-9)
        assert row["rms_second_half"] == pytest.approx(
            math.sqrt(np.mean(tr.rms_error(half) ** 2)), rel=0, abs=1e-9)
        assert row["rms_second_half_worst_joint"] == pytest.approx(
            tr.rms_error(half).max(), rel=0, abs=1e-9)
        assert row["max_error"] == pytest.approx(np.abs(tr.error).max(), rel=0, abs=1e-9)
        assert row["final_error"] == pytest.approx(tr.final_error().max(), rel=0, abs=1e-9)
        assert row["peak_torque"] == pytest.approx(tr.max_abs_torque().max(), rel=0, abs=1e-9)
        assert row["saturated_fraction"] == pytest.approx(
            tr.time_any_saturated() / DURATION, rel=0, abs=1e-9)
        assert row["steps"] == tr.info["steps"]


def test_a_failing_sample_is_a_row_with_its_error():
    # com = 1.9 moves the thigh's COM ratio (0.6) past 1: the study file is refused up
    # front (its end points are checked) ...
    spec = {"scenario": "track", "chunk_size": 4,
            "fixed": {"controller": "computed_torque", "duration": 1.0, "Kp": 400.0,
                      "Kv": 40.0},
            "vary": {"com": {"values": [1.0, 1.9, 1.2]}}}
    with pytest.raises(jumpbot.InputError, match="COM ratio"):
        parse_study(spec)
    # ... and a sample that still fails is a row with its error, the others run
    scen = SCENARIOS["track"]
    fixed = scen.check_fixed("t", spec["fixed"])
    rows = scen.run(fixed, [{"com": 1.0}, {"com": 1.9}, {"com": 1.2}], ("rms", "steps"))
    assert [r["error"] is None for r in rows] == [True, False, True]
    assert "COM ratio" in rows[1]["error"] and not rows[1]["valid"]
    assert math.isnan(rows[1]["rms"]) and rows[2]["rms"] > 0
    # an integration that stops (the step cap) is a row too, through run_chunk
    short = run_chunk(parse_study({**spec, "fixed": {**spec["fixed"], "max_steps": 10},
                                   "vary": {"mass": {"values": [1.0, 1.1]}}}), 0)
    assert short["error"].str.contains("step limit reached at t =").all()
    assert not short["valid"].any() and short["rms"].isna().all()


def test_impact_chunk_matches_the_impact_map_and_records_no_impact():
    study = parse_study({
        "scenario": "impact", "chunk_size": 10,
        "fixed": {"model": "frictionless"},
        "vary": {"com_vy": {"values": [-1.0, 0.5, -2.0]},
                 "restitution": {"values": [0.0, 0.5]}}})
    df = run_chunk(study, 0)
    robot = jumpbot.load_robot("paper")
    for _, row in df.iterrows():
        if row["com_vy"] > 0:  # the foot moves away from the ground: no impact, a row
            assert "impact" in row["error"] and not row["valid"]
            continue
        r = jumpbot.impact(robot, [0.8, 1.2, 1.5], [0.3, -0.2, 0.1], [0.1, row["com_vy"]],
                           restitution=row["restitution"])
        assert row["impulse_normal"] == pytest.approx(r.impulse[1], rel=1e-12)
        assert row["peak_joint_impulse"] == pytest.approx(r.peak_joint_impulse, rel=1e-12)
    assert df["error"].notna().sum() == 2


def test_batch_rejects_a_solver_it_cannot_run():
    with pytest.raises(jumpbot.InputError, match="compiled path"):
        track_batch("paper", CASES[:1], duration=0.1, solver=Solver(method="DOP853"))


def test_jump_chunk_matches_jump():
    study = parse_study({"scenario": "jump", "chunk_size": 2,
                         "fixed": {"duration": 0.3, "output_rate": 500.0},
                         "vary": {"restitution": {"values": [0.0, 0.4]}}})
    df = run_chunk(study, 0, threads=2)
    assert df["sample"].tolist() == [0, 1]
    for _, row in df.iterrows():
        tr = jumpbot.jump("paper", duration=0.3, ground=Ground(restitution=row["restitution"]),
                          solver=Solver(t_eval=np.linspace(0, 0.3, 151)))
        if row["error"] is not None:  # a failing jump is a row with jump's own message
            assert not row["valid"]
            continue
        j = tr.summary.as_dict()
        for k in ("apex_height", "jump_distance", "peak_ground_impulse", "bounces"):
            want = math.nan if j[k] is None else float(j[k])
            assert row[k] == pytest.approx(want, nan_ok=True, rel=1e-12, abs=1e-15)
        assert row["violations"] == len(tr.validity)
        assert row["valid"] == (not tr.validity)
