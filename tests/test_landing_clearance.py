"""best_landing_posture's clearance: the foot tip really lands first."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

import jumpbot
from jumpbot import kinematics

ROBOT = jumpbot.load_robot("paper")


def test_clearance_keeps_every_joint_above_the_foot_tip_and_costs_impulse():
    free = jumpbot.best_landing_posture(ROBOT, [0.0, -1.0], 0.0, popsize=15, maxiter=80)
    clear = 0.05
    held = jumpbot.best_landing_posture(ROBOT, [0.0, -1.0], 0.0, clearance=clear,
                                        popsize=15, maxiter=80)
    pts = kinematics.joint_positions(ROBOT, held.theta)
    assert np.all(pts[1:, 1] - pts[0, 1] >= clear - 1e-9)
    # a constraint can only make the optimum worse (or equal)
    assert held.objective_value >= free.objective_value - 1e-12
    # and the impact map gives the reported impulse back
    again = jumpbot.impact(ROBOT, held.theta, held.omega, [0.0, -1.0])
    assert_allclose(again.impulse, held.impulse, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("bad", [-0.1, float("nan"), "x"])
def test_bad_clearance_is_a_one_line_input_error(bad):
    with pytest.raises(jumpbot.InputError, match="clearance") as info:
        jumpbot.best_landing_posture(ROBOT, [0.0, -1.0], 0.0, clearance=bad)
    assert "\n" not in str(info.value)
