"""best_landing_posture's clearance: the foot tip really lands first."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot import kinematics

ROBOT = jumpbot.load_robot("paper")


def test_clearance_keeps_every_joint_above_the_foot_tip_and_costs_impulse():
    quick = jumpbot.PostureSearch(popsize=15, maxiter=80)
    free = jumpbot.best_landing_posture(ROBOT, [0.0, -1.0], 0.0, clearance=0.0, search=quick)
    clear = 0.05
    held = jumpbot.best_landing_posture(ROBOT, [0.0, -1.0], 0.0, clearance=clear, search=quick)
    pts = kinematics.joint_positions(ROBOT, held.theta)
    assert np.all(pts[1:, 1] - pts[0, 1] >= clear - 1e-9)
    # a constraint can only make the optimum worse (or equal)
    assert held.objective_value >= free.objective_value - 1e-12
    assert held.clearance == clear
    # with no clearance the rigid optimum is a second point on the ground (lying flat)
    pts0 = kinematics.joint_positions(ROBOT, free.theta)
    assert np.min(pts0[1:, 1] - pts0[0, 1]) < 1e-6
    # and the impact map gives the reported impulse back
    again = jumpbot.impact(ROBOT, held.theta, held.omega, [0.0, -1.0])
    assert_allclose(again.impulse, held.impulse, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("bad", [-0.1, float("nan"), "x"])
def test_bad_clearance_is_a_one_line_input_error(bad):
    with pytest.raises(jumpbot.InputError, match="clearance") as info:
        jumpbot.best_landing_posture(ROBOT, [0.0, -1.0], 0.0, clearance=bad)
    assert "\n" not in str(info.value)


def test_default_clearance_is_five_percent_of_the_chain_and_shared_with_the_study():
    from jumpbot.landing import default_clearance
    from jumpbot.shock import Touchdowns, case_table

    c = default_clearance(ROBOT)
    assert c == pytest.approx(0.05 * (0.06 + 0.11 + 0.16))
    res = jumpbot.best_landing_posture(ROBOT, [0.0, -1.0], 0.0,
                                       search=jumpbot.PostureSearch(popsize=15, maxiter=80))
    pts = kinematics.joint_positions(ROBOT, res.theta)
    assert np.all(pts[1:, 1] - pts[0, 1] >= c - 1e-9)
    q = np.stack(np.meshgrid(np.linspace(-1.5, 1.5, 7), np.linspace(-1.5, 1.5, 7)), -1)
    table, _ = case_table(ROBOT, "posture", "frictionless",
                          Touchdowns(0.8, q.reshape(-1, 2), 0.0, [0.0, -1.0], 0.0))
    assert (table["tip_margin"] >= c - 1e-12).all()
