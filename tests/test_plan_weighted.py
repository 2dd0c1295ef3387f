"""Issue 9: the objectives weighted together, and the landing's joint impulses (the shock
study's second measure) in the planner, checked against jumpbot.impact_map."""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

import jumpbot
from jumpbot.errors import InputError
from jumpbot.planning import Mesh, PlanSolver, Target, plan
from jumpbot.planning.collocation import joint_impulses
from jumpbot.planning.equations import phase_functions
from jumpbot.state import s_to_theta

COARSE = Mesh(8, 3, 4)
QUIET = PlanSolver(progress=False)
COARSE_QUIET = PlanSolver(mesh=COARSE, progress=False)


@pytest.mark.parametrize("name", ["paper", "humanoid4"])
def test_joint_impulses_match_the_impact_map(name):
    robot = jumpbot.load_robot(name)
    n = robot.n
    P = phase_functions(robot)
    s, sd, vc = ca.SX.sym("s", n), ca.SX.sym("sd", n), ca.SX.sym("vc", 2)
    _, sdp, _ = P.impact(s, sd, vc)
    R = ca.Function("R", [s, sd, vc], [ca.horzcat(*joint_impulses(P, robot, s, sd, vc, sdp))])
    rng = np.random.default_rng(3)
    done = 0
    for _ in range(60):
        s0 = np.r_[rng.uniform(0.0, 0.6), rng.uniform(-1.0, 1.0, n - 1)
                   + np.r_[1.3, np.zeros(n - 2)]]
        sd0 = rng.normal(0.0, 2.0, n)
        v = np.array([rng.normal(0, 0.5), -rng.uniform(0.5, 2.0)])
        try:
            ref = jumpbot.impact(robot, s_to_theta(s0), s_to_theta(sd0), v, 0.0, "sticking")
        except InputError:      # the foot tip not moving into the ground
            continue
        got = np.array(R(s0, sd0, v)).T
        np.testing.assert_allclose(got, ref.joint_impulses,
                                   atol=1e-10 * max(1.0, np.abs(ref.joint_impulses).max()))
        done += 1
    assert done >= 20


@pytest.fixture(scope="module")
def soft_pair():
    ground = plan("paper", Target("soft", apex=0.172), solver=COARSE_QUIET)
    joints = plan("paper", Target("weighted", weights={"joint_impulse": 1.0}, apex=0.172),
                  solver=COARSE_QUIET)
    return ground, joints


def test_each_soft_landing_is_softest_by_its_own_measure(soft_pair):
    """Each optimum is at least as soft as the other by its own measure (to 1 %: for paper,
    whose 10 g foot passes nearly the whole ground impulse on to the ankle, the two
    optima are 0.1 % apart, and each carries its small regularisation)."""
    ground, joints = soft_pair
    for p in (ground, joints):
        assert p.solver["success"] and p.apex >= 0.172 - 1e-6
        assert p.landing_joint_impulses.shape == (p.robot.n - 1, 2)
    gi = [float(np.sum(p.landing_impulse ** 2)) for p in (ground, joints)]
    ji = [float(np.sum(p.landing_joint_impulses ** 2)) for p in (ground, joints)]
    assert gi[0] <= gi[1] * 1.01
    assert ji[1] <= ji[0] * 1.01


def test_the_plans_joint_impulses_are_the_impact_maps(soft_pair):
    _, p = soft_pair
    vc = p.liftoff_com_vel - np.array([0.0, p.robot.gravity * p.flight_time])
    ref = jumpbot.impact(p.robot, s_to_theta(p.s[-1]), s_to_theta(p.sd[-1]), vc, 0.0, "sticking")
    np.testing.assert_allclose(p.landing_joint_impulses, ref.joint_impulses, rtol=1e-6,
                               atol=1e-9)
    np.testing.assert_allclose(p.landing_impulse, ref.impulse, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("term", ["impulse", "joint_impulse"])
def test_height_against_impulse_trades_off(term):
    """More weight on a landing term: a softer landing by that measure and a lower jump."""
    plans = [plan("paper", Target("weighted", weights={"height": 1.0, term: w}),
                  solver=COARSE_QUIET) for w in (0.0, 30.0)]
    assert all(p.solver["success"] for p in plans)
    measure = [float(np.sum((p.landing_impulse if term == "impulse"
                             else p.landing_joint_impulses) ** 2)) for p in plans]
    assert measure[1] < measure[0]
    assert plans[1].jump_height < plans[0].jump_height


@pytest.mark.parametrize("weights, words", [
    (None, "needs a dict"), ({}, "needs a dict"), ({"apex": 1.0}, "not a term"),
    ({"height": -1.0}, ">= 0"), ({"height": float("nan")}, ">= 0"),
    ({"height": 0.0}, "at least one")])
def test_bad_weights(weights, words):
    with pytest.raises(InputError, match=words):
        plan("paper", Target("weighted", weights=weights), solver=QUIET)


def test_weights_only_for_the_weighted_objective():
    with pytest.raises(InputError, match="weights"):
        plan("paper", Target("height", weights={"height": 1.0}), solver=QUIET)


def _cli(*args):
    import subprocess
    import sys
    return subprocess.run([sys.executable, "-m", "jumpbot", "plan", "--robot", "paper",
                           "--quiet", *args], capture_output=True, text=True)


@pytest.mark.parametrize("args", [["--objective", "weighted", "--weights", "height=x"],
                                  ["--objective", "weighted"],
                                  ["--objective", "height", "--weights", "height=1"],
                                  ["--objective", "weighted", "--weights", "apex=1"]])
def test_cli_weights_usage_errors_exit_2(tmp_path, args):
    r = _cli(*args, "--out", str(tmp_path / "p"))
    assert r.returncode == 2, r.stderr
    assert "weights" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "p").exists()


def test_cli_weighted_plan_writes_its_joint_impulses(tmp_path):
    import json
    r = _cli("--objective", "weighted", "--weights", "height=1,joint_impulse=30",
             "--mesh", "8,3,4", "--no-replay", "--out", str(tmp_path / "p"))
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "p" / "plan.json").read_text())
    assert summary["objective"] == "weighted"
    assert summary["settings"]["weights"] == {"height": 1.0, "joint_impulse": 30.0}
    assert len(summary["landing_joint_impulses_N_s"]) == 2
