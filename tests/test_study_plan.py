"""The `plan` study scenario: one jump plan per sample through the study machinery, each
row the plan's own numbers (recomputed here by jumpbot.planning.plan), a failing solve a
row with its error, and bad settings refused before any work."""

from __future__ import annotations

import math

import pytest

pytest.importorskip("casadi")

import jumpbot  # noqa: E402
from jumpbot.errors import InputError  # noqa: E402
from jumpbot.planning import PlanSolver, plan  # noqa: E402
from jumpbot.planning.collocation import Mesh  # noqa: E402
from jumpbot.studies.scenarios import SCENARIOS  # noqa: E402
from jumpbot.studies.spec import parse_study  # noqa: E402

MESH = [8, 3, 4]   # coarse: a few seconds a solve
SCEN = SCENARIOS["plan"]


def _fixed(**kw):
    return SCEN.check_fixed("test", {"mesh": MESH, "replay": False, **kw})


def test_rows_are_the_plans_of_the_scaled_servos():
    fixed = _fixed()
    rows = [{"stall": 0.9}, {"stall": 1.2, "speed": 1.1}]
    out = SCEN.run(fixed, rows, SCEN.metrics)
    paper = jumpbot.load_robot("paper")
    heights = []
    for row, res in zip(rows, out, strict=True):
        assert res["error"] is None and res["valid"], res
        robot = SCEN.build(fixed, row)["robot"]
        for j0, j in zip(paper.joints, robot.joints, strict=True):
            assert j.actuator.stall_torque == pytest.approx(
                j0.actuator.stall_torque * row["stall"], rel=1e-15)
            assert j.actuator.no_load_speed == pytest.approx(
                j0.actuator.no_load_speed * row.get("speed", 1.0), rel=1e-15)
        p = plan(robot, "height", solver=PlanSolver(mesh=Mesh(*MESH), progress=False))
        assert res["jump_height"] == pytest.approx(p.jump_height, rel=1e-6)
        assert res["apex"] == pytest.approx(p.apex, rel=1e-9)
        assert res["work_bound"] == pytest.approx(p.work_bound, rel=1e-9)
        assert res["servo_work"] <= res["work_bound"]
        assert math.isnan(res["replayed_apex"])           # replay off
        heights.append(res["jump_height"])
    assert heights[1] > heights[0]                         # stronger servos jump higher


def test_replayed_rows_carry_the_replay_error():
    out = SCEN.run(_fixed(replay=True), [{"stall": 1.0}], SCEN.metrics)[0]
    assert out["error"] is None, out
    assert out["violations"] >= 0 and out["valid"] == (out["violations"] == 0)
    assert out["replay_apex_error"] == pytest.approx(
        (out["replayed_apex"] - out["apex"]) / out["apex"], rel=1e-9, abs=1e-12)


def test_an_unreachable_apex_is_a_row_with_its_error():
    out = SCEN.run(_fixed(), [{"apex": 0.6}], SCEN.metrics)[0]
    assert out["valid"] is False and "0.6" in out["error"] and "\n" not in out["error"]
    assert math.isnan(out["jump_height"])


@pytest.mark.parametrize("fixed, words", [
    ({"mesh": [8, 3]}, "fixed.mesh"),
    ({"mesh": [8, 3, 1]}, "fixed.mesh"),
    ({"objective": "soft"}, "fixed.objective"),
    ({"speed": 1.0}, "unknown setting"),
])
def test_bad_plan_settings_are_one_line(fixed, words):
    with pytest.raises(InputError) as exc:
        SCEN.check_fixed("study.toml", fixed)
    assert words in str(exc.value) and "\n" not in str(exc.value)


def test_a_plan_study_file_parses_and_refuses_bad_ranges():
    study = parse_study({"scenario": "plan", "fixed": {"mesh": MESH},
                         "vary": {"stall": {"values": [0.9, 1.1]}}})
    assert study.scenario == "plan" and len(study.table()) == 2
    with pytest.raises(InputError, match="stall"):
        parse_study({"scenario": "plan", "vary": {"stall": {"values": [0.0, 1.0]}}})


def test_a_replay_that_does_not_fly_is_said(monkeypatch):
    # a replay that ends before lift-off (plans replay since their tables are the plan's
    # own interpolant, so the run is cut short here): the row keeps the plan's numbers and
    # says why it is not valid
    from jumpbot.planning.plan import Plan

    replay = Plan.replay
    plans = []

    def short(self, **kw):
        plans.append(self)
        return replay(self, duration=0.01, require_progress=False, **kw)

    monkeypatch.setattr(Plan, "replay", short)
    out = SCEN.run(_fixed(replay=True), [{"stall": 0.9}], SCEN.metrics)[0]
    (p,) = plans
    paper = jumpbot.load_robot("paper")
    assert [j.actuator.stall_torque for j in p.robot.joints] == pytest.approx(
        [0.9 * j.actuator.stall_torque for j in paper.joints], rel=1e-15)
    for k in ("jump_height", "apex", "flight_time", "servo_work", "work_bound"):
        assert out[k] == getattr(p, k), k
    # the plan flies: its rise is the ballistic v_y^2 / 2 g of its lift-off COM velocity
    assert p.jump_height == pytest.approx(p.liftoff_com_vel[1] ** 2 / (2 * paper.gravity),
                                          rel=1e-9)
    assert p.jump_height > 0.01
    assert out["valid"] is False and out["error"].startswith("replay: no flight (")
    assert math.isnan(out["replayed_apex"])
